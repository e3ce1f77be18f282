"""The changelog states the versioning policy, its newest release is the package's version,
and every registered env id is in it (a new id comes with its entry)."""

from __future__ import annotations

import re
from pathlib import Path

import pih_gym
from pih_gym.envs.registry import ENV_IDS

ROOT = Path(__file__).resolve().parents[1]
CHANGELOG = (ROOT / "CHANGELOG.md").read_text()


def _sections() -> list[str]:
    return re.findall(r"^## (.+)$", CHANGELOG, flags=re.MULTILINE)


def test_the_policy_comes_first_and_bumps_the_env_id_for_physics_or_reward_defaults():
    sections = _sections()
    assert sections[:2] == ["Versioning policy", "Unreleased"], sections
    policy = CHANGELOG.split("## Versioning policy", 1)[1].split("## Unreleased", 1)[0]
    assert "A change of physics or reward defaults bumps the env id's version" in policy


def test_the_newest_release_is_the_package_version():
    releases = [s for s in _sections() if re.fullmatch(r"\d+\.\d+\.\d+", s)]
    assert releases and releases[0] == pih_gym.__version__, releases
    citation = (ROOT / "CITATION.cff").read_text()
    assert f"\nversion: {pih_gym.__version__}\n" in citation


def test_every_registered_env_id_has_an_entry():
    for env_id in ENV_IDS:
        assert f"`{env_id}`" in CHANGELOG, env_id


def test_the_unreleased_v1_machined_parts_are_announced():
    unreleased = CHANGELOG.split("## Unreleased", 1)[1].split("\n## ", 1)[0]
    assert "`pih_gym/PegInHole-v1`" in unreleased and "`pih_gym/PegInHole30-v1`" in unreleased
    assert "machined parts" in unreleased


def test_the_unreleased_v2_readings_are_announced_with_the_fitted_press():
    """The v2 entry names both ids, the readings file and the registry's fitted ΔL."""
    from pih_gym.envs.registry import V2_COMMAND_DEPTH_M

    unreleased = CHANGELOG.split("## Unreleased", 1)[1].split("\n## ", 1)[0]
    assert "`pih_gym/PegInHole-v2`" in unreleased and "`pih_gym/PegInHole30-v2`" in unreleased
    assert "docs/fidelity/readings.md" in unreleased
    assert re.search(rf"search press ΔL\s+of {V2_COMMAND_DEPTH_M * 1e3:g} mm", unreleased)
