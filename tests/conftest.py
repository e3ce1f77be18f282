"""Shared fixtures and helpers for the physics tests."""

from __future__ import annotations

import numpy as np
import pytest

from pih_gym.config import SceneConfig
from pih_gym.sim.plant import Plant


@pytest.fixture(scope="session")
def plant() -> Plant:
    """A default plant (20 mm peg, hole aligned). Tests that step it must reset it."""
    return Plant(SceneConfig())


def fit_second_order(t: np.ndarray, y: np.ndarray, final: float) -> tuple[float, float]:
    """Least-squares (ω_n [rad/s], ζ) of a unit second-order step response scaled to ``final``.

    Grid search then local refinement; handles under- and over-damped responses.
    """

    def response(w: float, z: float) -> np.ndarray:
        if z < 1.0 - 1e-9:
            wd = w * np.sqrt(1.0 - z * z)
            return 1.0 - np.exp(-z * w * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z)
                                               * np.sin(wd * t))
        if z < 1.0 + 1e-9:
            return 1.0 - np.exp(-w * t) * (1.0 + w * t)
        root = np.sqrt(z * z - 1.0)
        s1, s2 = -w * (z - root), -w * (z + root)
        return 1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)

    def cost(w: float, z: float) -> float:
        return float(np.sum((final * response(w, z) - y) ** 2))

    best = min((cost(w, z), w, z) for w in np.linspace(2, 60, 117)
                for z in np.linspace(0.05, 2.5, 99))
    _, w0, z0 = best
    for scale in (0.02, 0.004):
        grid = [(cost(w, z), w, z) for w in w0 * (1 + scale * np.arange(-10, 11))
                for z in z0 * (1 + scale * np.arange(-10, 11))]
        _, w0, z0 = min(grid)
    return w0, z0
