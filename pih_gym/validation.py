"""Field validators of the configs and of the numpy design code, one set for the package: each
raises ``ValueError`` naming the field and the bad value.

* Config fields (:mod:`pih_gym.config`, :mod:`pih_gym.envs.config`, :mod:`pih_gym.envs.actions`,
  :mod:`pih_gym.training.config`): :func:`finite`, :func:`positive`, :func:`non_negative`,
  :func:`integer_at_least`, :func:`true_or_false`, :func:`one_of`, :func:`finite_vector`,
  :func:`positive_vector`, :func:`non_negative_vector`, :func:`ordered_pair` return the value
  they checked, unchanged (a frozen config never rewrites a field). A *number* is a finite
  real: Python or numpy ints and floats; ``bool``, strings, ``None``, NaN and ±inf are not.
* Arrays (:mod:`pih_gym.stiffness`): :func:`finite_array`, :func:`square_matrix`,
  :func:`real_scalar`, :func:`positive_array` parse the value into floats and return those.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "finite", "finite_array", "finite_vector", "integer_at_least", "is_number", "non_negative",
    "non_negative_vector", "one_of", "ordered_pair", "positive", "positive_array",
    "positive_vector", "real_scalar", "square_matrix", "true_or_false",
]


def is_number(value: object) -> bool:
    """A finite real number (bools and strings are not)."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)) and bool(np.isfinite(value)))


def finite(name: str, value: Any) -> Any:
    """``value`` if it is a finite number."""
    if not is_number(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


def positive(name: str, value: Any) -> Any:
    """``value`` if it is a finite number > 0."""
    finite(name, value)
    if value <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return value


def non_negative(name: str, value: Any) -> Any:
    """``value`` if it is a finite number >= 0."""
    finite(name, value)
    if value < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return value


def integer_at_least(name: str, value: Any, minimum: int) -> int:
    """``value`` if it is an ``int`` (not a bool) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return value


def true_or_false(name: str, value: Any) -> bool:
    """``value`` if it is a ``bool``."""
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return value


def one_of(name: str, value: Any, choices: Sequence[Any]) -> Any:
    """``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def finite_vector(name: str, value: Any, size: int) -> Any:
    """``value`` if it is a sequence of ``size`` finite numbers (entries named ``name[i]``)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ValueError(f"{name} must be {size} numbers, got {value!r}")
    if len(value) != size:
        raise ValueError(f"{name} must have {size} entries, got {len(value)}: {value!r}")
    for i, v in enumerate(value):
        finite(f"{name}[{i}]", v)
    return value


def positive_vector(name: str, value: Any, size: int = 6) -> Any:
    """``value`` if it is ``size`` finite numbers, each > 0."""
    finite_vector(name, value, size)
    for i, v in enumerate(value):
        positive(f"{name}[{i}]", v)
    return value


def non_negative_vector(name: str, value: Any, size: int = 6) -> Any:
    """``value`` if it is ``size`` finite numbers, each >= 0."""
    finite_vector(name, value, size)
    for i, v in enumerate(value):
        non_negative(f"{name}[{i}]", v)
    return value


def ordered_pair(name: str, value: Any, *, ends: Callable[[str, Any], Any] = non_negative,
                 strict: bool = False) -> Any:
    """``value`` if it is ``(low, high)``, each end passing ``ends`` (named ``name[0]``,
    ``name[1]``; default: finite and >= 0), and ``low <= high`` (``low < high`` if ``strict``)."""
    finite_vector(name, value, 2)
    for i, v in enumerate(value):
        ends(f"{name}[{i}]", v)
    low, high = value
    if low > high or (strict and low == high):
        relation = "<" if strict else "<="
        raise ValueError(f"{name} must be (low, high) with low {relation} high, got {value!r}")
    return value


def finite_array(name: str, value: object, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """``value`` as a float array, if it parses, has ``shape`` (when given) and is finite."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {value!r}") from exc
    if shape is not None and arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()!r}")
    return arr


def square_matrix(name: str, value: object, n: int | None = None) -> np.ndarray:
    """``value`` as a finite square float matrix (``n`` × ``n`` when given)."""
    arr = finite_array(name, value)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise ValueError(f"{name} must be a square matrix, got shape {arr.shape}")
    if n is not None and arr.shape != (n, n):
        raise ValueError(f"{name} must have shape ({n}, {n}), got shape {arr.shape}")
    return arr


def real_scalar(name: str, value: object, *, positive: bool = False,
                nonneg: bool = False) -> float:
    """``value`` as a finite ``float`` (a number or a 0-d array), > 0 if ``positive``, >= 0 if
    ``nonneg``."""
    val = float(finite_array(name, value, shape=()))
    if positive and not val > 0.0:
        raise ValueError(f"{name} must be > 0, got {val!r}")
    if nonneg and not val >= 0.0:
        raise ValueError(f"{name} must be >= 0, got {val!r}")
    return val


def positive_array(name: str, value: object, n: int = 6) -> np.ndarray:
    """``value`` as a float array of ``n`` finite entries, each > 0."""
    arr = finite_array(name, value, shape=(n,))
    if not np.all(arr > 0.0):
        raise ValueError(f"{name} must be > 0 element-wise, got {arr.tolist()!r}")
    return arr
