"""Search spaces of a sweep file: ``grid``, ``choice``, ``uniform``, ``loguniform``.

A search-space dimension is a mapping with exactly one key of :data:`SEARCH_KINDS`, found at
any depth of a tree of plain YAML values (:func:`find_dimensions`); a trial's tree is the tree
with every dimension's mapping replaced by one value (:func:`substitute`). Draw ``j`` of a
random dimension comes from ``SeedSequence([search_seed, j, crc32(dotted path)])``
(:meth:`Dimension.draw`): it depends on nothing else, so a sweep file always expands to the
same trials.
"""

from __future__ import annotations

import copy
import json
import math
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

SEARCH_KINDS = ("grid", "choice", "uniform", "loguniform")
"""Keys that make a mapping a search-space dimension."""
SIGNIFICANT_DIGITS = 4
"""Drawn floats are rounded to this many significant digits."""


def _is_number(value: Any) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


@dataclass(frozen=True)
class Dimension:
    """One search-space dimension at ``path`` (keys from the top of ``hyperparams`` or of an
    env's ``kwargs``)."""

    path: tuple[str, ...]
    kind: str
    """One of :data:`SEARCH_KINDS`."""
    values: tuple[Any, ...]
    """The values (``grid``, ``choice``) or ``(low, high)`` (``uniform``, ``loguniform``)."""

    @property
    def key(self) -> str:
        return ".".join(self.path)

    @property
    def random(self) -> bool:
        return self.kind != "grid"

    def draw(self, search_seed: int, sample: int, label: str | None = None) -> Any:
        """Draw ``sample`` of this (random) dimension: a function of the seed, the sample index
        and the label only (default: the dotted path; env dimensions use ``env.<path>``)."""
        name = self.key if label is None else label
        entropy = [int(search_seed), int(sample), zlib.crc32(name.encode())]
        rng = np.random.default_rng(np.random.SeedSequence(entropy))
        if self.kind == "choice":
            return copy.deepcopy(self.values[int(rng.integers(len(self.values)))])
        low, high = self.values
        if self.kind == "uniform":
            value = float(rng.uniform(low, high))
        else:
            value = float(math.exp(rng.uniform(math.log(low), math.log(high))))
        return float(f"{value:.{SIGNIFICANT_DIGITS}g}")


def _dimension(path: tuple[str, ...], spec: Mapping[str, Any], where: str) -> Dimension:
    kinds = [k for k in spec if k in SEARCH_KINDS]
    label = f"{where}.{'.'.join(path)}"
    if len(spec) != 1:
        raise ValueError(f"{label}: a search space is a mapping with exactly one of "
                         f"{', '.join(SEARCH_KINDS)}; got keys {', '.join(map(str, spec))}")
    kind = kinds[0]
    values = spec[kind]
    if not isinstance(values, list) or not values:
        raise ValueError(f"{label}: {kind} needs a non-empty list, got {values!r}")
    if kind in ("uniform", "loguniform"):
        if len(values) != 2 or not all(_is_number(v) for v in values) or \
                not values[0] < values[1]:
            raise ValueError(f"{label}: {kind} needs [low, high] with low < high, "
                             f"got {values!r}")
        if kind == "loguniform" and values[0] <= 0:
            raise ValueError(f"{label}: loguniform needs 0 < low < high, got {values!r}")
        values = [float(v) for v in values]
    elif kind in ("grid", "choice"):
        for value in values:
            if isinstance(value, dict) and any(k in SEARCH_KINDS for k in value):
                raise ValueError(f"{label}: {kind} values cannot be search spaces themselves")
        if kind == "grid" and len({json.dumps(v, sort_keys=True) for v in values}) != \
                len(values):
            raise ValueError(f"{label}: grid values must be distinct, got {values!r}")
    return Dimension(path, kind, tuple(values))


def find_dimensions(tree: Mapping[str, Any], where: str,
                    prefix: tuple[str, ...] = ()) -> list[Dimension]:
    """Every search space inside ``tree`` (depth first, file order); ``where`` names the tree
    in error messages (``hyperparams``, ``envs[0].kwargs``)."""
    found = []
    for key, value in tree.items():
        path = (*prefix, str(key))
        if isinstance(value, dict) and any(k in SEARCH_KINDS for k in value):
            found.append(_dimension(path, value, where))
        elif isinstance(value, dict):
            found.extend(find_dimensions(value, where, path))
    return found


def substitute(tree: Mapping[str, Any], values: Mapping[tuple[str, ...], Any]) -> dict[str, Any]:
    """A deep copy of ``tree`` with each dimension's mapping replaced by its value."""
    out = copy.deepcopy(dict(tree))
    for path, value in values.items():
        node = out
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = copy.deepcopy(value)
    return out
