"""The package's layers, checked on its source (AST), not by convention.

* No module reads another object's private state: ``obj._name`` is allowed only on ``self``,
  ``cls`` and ``super()``; ``from module import _name`` and ``getattr(obj, "_name")`` are
  refused. When a neighbour needs a value it gets a public name.
* The dependency arrows: the controller knows no simulator, stiffness design is pure numpy,
  the envs import no learner, the evaluation does not import the sweep package, the figures do
  not import the experiments that draw them.

``KNOWN`` listed what the review of "One tick path and public layer interfaces" found; that
issue emptied it. An entry may only be added with a comment that argues for it, and must equal
what the source has (an entry fixed and not removed fails too); the one entry since is a
third-party object's (Stable-Baselines3's seed list).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "pih_gym"

#: (module path relative to the package, the offending source text) still to be fixed.
KNOWN: set[tuple[str, str]] = {
    # Stable-Baselines3's VecEnv has no public per-env seed: ``VecEnv.seed(s)`` writes
    # ``_seeds = [s + i …]`` and the next ``reset`` reads it. ``seed_each_env`` writes that list
    # with the run's disjoint per-env seeds (issue 37's independent seed streams). It is a
    # third-party object, not another layer of this package; tests/test_training.py checks the
    # seeds every env is reset with, so a change of SB3's attribute fails there.
    ("training/envs.py", "base._seeds"),
}

#: Module prefix → top-level packages it must not import (the arrows of docs/design.md).
FORBIDDEN_IMPORTS: dict[str, tuple[str, ...]] = {
    "control/": ("mujoco", "pih_gym.sim", "pih_gym.envs", "stable_baselines3", "torch"),
    "stiffness.py": ("mujoco", "pinocchio", "pih_gym.sim", "pih_gym.control", "pih_gym.envs"),
    "envs/": ("mujoco", "stable_baselines3", "torch", "ray"),
    "loop.py": ("mujoco", "stable_baselines3", "torch"),
    "sim/": ("pih_gym.control", "pih_gym.envs", "stable_baselines3", "torch"),
    # the envs' offscreen images: plant-side code, beside sim/ (it reads a plant's model/data)
    "rendering.py": ("pih_gym.control", "pih_gym.envs", "stable_baselines3", "torch"),
    "evaluation": ("pih_gym.sweep",),
    "plots.py": ("pih_gym.experiments",),
}


def _is_private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _private_accesses(tree: ast.AST) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                if _is_private(alias.name):
                    found.add(f"from {node.module} import {alias.name}")
        elif isinstance(node, ast.Attribute) and _is_private(node.attr):
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                continue
            if (isinstance(owner, ast.Call) and isinstance(owner.func, ast.Name)
                    and owner.func.id == "super"):
                continue
            found.add(ast.unparse(node))
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in ("getattr", "setattr", "hasattr") and len(node.args) >= 2
              and isinstance(node.args[1], ast.Constant)
              and isinstance(node.args[1].value, str) and _is_private(node.args[1].value)):
            found.add(ast.unparse(node))
    return found


def _imports(tree: ast.AST) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _forbidden_imports(module: str, tree: ast.AST) -> set[str]:
    found: set[str] = set()
    imported = _imports(tree)
    for prefix, forbidden in FORBIDDEN_IMPORTS.items():
        if not module.startswith(prefix):
            continue
        for name in imported:
            for bad in forbidden:
                if name == bad or name.startswith(bad + "."):
                    found.add(f"import {bad}")
    return found


def _violations() -> set[tuple[str, str]]:
    found: set[tuple[str, str]] = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        module = path.relative_to(PACKAGE).as_posix()
        tree = ast.parse(path.read_text(), filename=str(path))
        found |= {(module, text) for text in _private_accesses(tree)}
        found |= {(module, text) for text in _forbidden_imports(module, tree)}
    return found


def test_no_new_private_access_or_wrong_way_import():
    new = _violations() - KNOWN
    assert not new, ("modules read another object's private state or import against the "
                     f"layers (give the value a public name): {sorted(new)}")


def test_known_list_only_shrinks():
    fixed = KNOWN - _violations()
    assert not fixed, f"fixed, remove from KNOWN in {__file__}: {sorted(fixed)}"


@pytest.mark.parametrize("source, expected", [
    ("env._t0", {"env._t0"}),
    ("self._t0; cls._x; super()._on_step()", set()),
    ("from a.b import _c", {"from a.b import _c"}),
    ("getattr(env, '_approach', None)", {"getattr(env, '_approach', None)"}),
    ("obj.__class__; obj.public", set()),
])
def test_checker_sees_private_access(source, expected):
    assert _private_accesses(ast.parse(source)) == expected


def test_checker_sees_wrong_way_import():
    tree = ast.parse("from stable_baselines3.common.vec_env import VecEnv\nimport numpy")
    assert _forbidden_imports("envs/vector.py", tree) == {"import stable_baselines3"}
    assert _forbidden_imports("training/envs.py", tree) == set()
