"""Keyword overrides of a tree of frozen dataclass configs: strict, complete, unambiguous.

A config tree is a dataclass whose fields are either *fields* (values) or *sections* (fields
whose default is itself a dataclass, e.g. ``PegInHoleConfig.controller.joint``). Every node of
the tree can be named in two spellings:

* its **qualified** name, the field names from the root joined by dots —
  ``"sensor.force_noise_std_n"``, ``"controller.joint.filter_cutoff_hz"``, ``"scene"``; always
  accepted (pass it as ``**{"controller.joint.filter_cutoff_hz": 15.0}``, or
  ``--env-kwargs controller.joint.filter_cutoff_hz=15`` on the command line);
* its **flat** name, the last field name alone — ``"filter_cutoff_hz"`` — when no other node of
  the tree has that name. A flat name two nodes share (``force_noise_std_n`` of the sensor and of
  the randomisation) is refused with a message listing the qualified spellings.

A section takes a config object of its class (it replaces that section, and overrides of its
fields apply on top) or a mapping of its own fields, named relative to the section by the same
rules (``scene={"friction": 0.2}``, ``controller={"joint": {"kp": (400.0,) * 6}}``). Anything
else for a section, an unknown name (answered with the closest spellings, from
:mod:`difflib`) and a node given twice under two spellings raise ``ValueError``.

Values are not converted or checked here: the configs validate themselves when rebuilt
(:func:`dataclasses.replace`), naming the field and the value.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

Path = tuple[str, ...]
ConfigT = TypeVar("ConfigT")


@dataclass(frozen=True)
class ConfigTree:
    """The nodes of a config tree: qualified path → the section's class (None for a field)."""

    nodes: Mapping[Path, type | None]

    @classmethod
    def of(cls, config: Any) -> ConfigTree:
        """The tree of a dataclass instance (sections: fields whose value is a dataclass)."""
        nodes: dict[Path, type | None] = {}

        def walk(node: Any, prefix: Path) -> None:
            for f in dataclasses.fields(node):
                value = getattr(node, f.name)
                path = (*prefix, f.name)
                is_section = dataclasses.is_dataclass(value) and not isinstance(value, type)
                nodes[path] = type(value) if is_section else None
                if is_section:
                    walk(value, path)

        walk(config, ())
        return cls(nodes)

    def below(self, section: Path) -> dict[Path, type | None]:
        """The nodes under ``section`` (``()``: the whole tree), paths relative to it."""
        n = len(section)
        return {path[n:]: kind for path, kind in self.nodes.items()
                if len(path) > n and path[:n] == section}

    def flat_names(self, section: Path = ()) -> dict[str, list[Path]]:
        """Last field name → the relative paths under ``section`` that end in it."""
        names: dict[str, list[Path]] = defaultdict(list)
        for path in self.below(section):
            names[path[-1]].append(path)
        return dict(names)

    def spellings(self, section: Path = (), aliases: Mapping[str, str] | None = None
                  ) -> tuple[str, ...]:
        """Every accepted name under ``section``: qualified, unique flat and the aliases."""
        qualified = {".".join(path) for path in self.below(section)}
        flat = {name for name, paths in self.flat_names(section).items() if len(paths) == 1}
        return tuple(sorted(qualified | flat | set(aliases or {})))


@dataclass(frozen=True)
class Overrides:
    """Resolved overrides: section objects and field values by qualified path, and the
    spelling each was given under (for messages)."""

    sections: Mapping[Path, Any]
    fields: Mapping[Path, Any]
    spelled: Mapping[Path, str]


def resolve_overrides(config: Any, kwargs: Mapping[str, Any], *,
                      aliases: Mapping[str, str] | None = None,
                      noun: str = "option") -> Overrides:
    """Resolve ``kwargs`` against the tree of ``config`` (module docstring); ``aliases`` maps
    extra top-level spellings to qualified names (e.g. ``"action_mode": "action.mode"``);
    ``noun`` names an override in messages. ``ValueError`` for an unknown, ambiguous,
    twice-given or ill-typed override."""
    tree = ConfigTree.of(config)
    aliases = dict(aliases or {})
    for alias, target in aliases.items():
        if tuple(target.split(".")) not in tree.nodes:
            raise ValueError(f"alias {alias!r} names {target!r}, which is not in the tree")
    sections: dict[Path, Any] = {}
    fields: dict[Path, Any] = {}
    spelled: dict[Path, str] = {}

    def name_path(key: Any, section: Path, where: str) -> Path:
        if not isinstance(key, str):
            raise ValueError(f"{noun} names must be strings, got {key!r}{where}")
        below = tree.below(section)
        if not section and key in aliases:
            return tuple(aliases[key].split("."))
        if "." in key:
            relative = tuple(key.split("."))
            if relative in below:
                return (*section, *relative)
        else:
            paths = tree.flat_names(section).get(key, [])
            if len(paths) == 1:
                return (*section, *paths[0])
            if len(paths) > 1:
                qualified = " or ".join(repr(".".join(p)) for p in sorted(paths))
                raise ValueError(f"{noun} {key!r}{where} is ambiguous: it names {qualified}; "
                                 f"give the qualified name")
        known = tree.spellings(section, aliases if not section else None)
        close = difflib.get_close_matches(key, known, n=3, cutoff=0.6)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise ValueError(f"unknown {noun} {key!r}{where}{hint} (the qualified names are the "
                         f"config's field names joined by dots, e.g. 'scene.friction')")

    def assign(path: Path, value: Any, spelling: str) -> None:
        if path in spelled:
            raise ValueError(f"{noun} {'.'.join(path)!r} is given twice: as "
                             f"{spelled[path]!r} and as {spelling!r}")
        spelled[path] = spelling
        section_class = tree.nodes[path]
        if section_class is None:
            fields[path] = value
        elif isinstance(value, section_class):
            sections[path] = value
        elif isinstance(value, Mapping):
            where = f" in {spelling!r}"
            for key, item in value.items():
                child = name_path(key, path, where)
                assign(child, item, f"{spelling}[{key!r}]")
        else:
            example = next(".".join(p) for p, kind in tree.below(path).items() if kind is None)
            raise ValueError(f"{spelling!r} is the {'.'.join(path)!r} section: give a "
                             f"{section_class.__name__} or a dict of its fields (e.g. "
                             f"{{{example!r}: ...}}), got {value!r}")

    for key, value in kwargs.items():
        assign(name_path(key, (), ""), value, key)
    return Overrides(sections, fields, spelled)


def apply_overrides(config: ConfigT, overrides: Overrides) -> ConfigT:
    """``config`` with the section objects put in and the field values set, rebuilt with
    :func:`dataclasses.replace` from the leaves up (each config validates its values)."""
    def rebuild(node: Any, path: Path) -> Any:
        node = overrides.sections.get(path, node)
        changes = {}
        for f in dataclasses.fields(node):
            child = (*path, f.name)
            current = getattr(node, f.name)
            if child in overrides.fields:
                changes[f.name] = overrides.fields[child]
            elif dataclasses.is_dataclass(current) and not isinstance(current, type):
                new = rebuild(current, child)
                if new is not current:
                    changes[f.name] = new
        return dataclasses.replace(node, **changes) if changes else node

    return rebuild(config, ())
