"""Locate the package's MJCF assets, installed (``pih_gym/assets``) or in a source checkout."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def asset_path(name: str) -> Path:
    """Path of an asset file such as ``"arm.xml"``; raises ``FileNotFoundError`` naming it.

    A built wheel carries the top-level ``assets/`` folder as ``pih_gym/assets`` (see
    ``pyproject.toml``); an editable install or a plain checkout finds it beside the package.
    """
    packaged = resources.files("pih_gym") / "assets" / name
    candidates = [Path(str(packaged)), Path(__file__).resolve().parent.parent / "assets" / name]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(
        f"pih_gym asset {name!r} not found (looked in: {', '.join(map(str, candidates))})"
    )
