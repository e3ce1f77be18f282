"""The v1 write-up's numbers are the committed data's: ``docs/learned/v1/claims.py`` recomputes
two claims of its README from the held-out CSVs, and the README and ``claims.md`` say what it
computes (no simulation; the CSVs are in the repository)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
V1 = ROOT / "docs" / "learned" / "v1"


def _module(name: str):
    spec = importlib.util.spec_from_file_location(f"v1_{name}", V1 / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def claims():
    module = _module("claims")
    return module, module.load()


def _flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


def test_the_success_ratio_is_the_pooled_rates_ratio_with_a_ci_around_it(claims):
    module, results = claims
    for group in module.GROUPS:
        estimate, (mine, n, theirs, m) = module.success_ratio(results, group, 30)
        assert (n, m) == (270, 90)  # three seeds × 90 pooled episodes, the design's 90
        assert estimate.point == pytest.approx((mine / n) / (theirs / m), rel=1e-12)
        assert estimate.low < estimate.point < estimate.high and estimate.members == 3


def test_the_readme_states_the_computed_30mm_ratios_and_15s_share(claims):
    module, results = claims
    readme = _flat((V1 / "README.md").read_text())
    guide = _flat((ROOT / "docs" / "guide" / "results.md").read_text())
    ppo, _ = module.success_ratio(results, "ppo_residual", 30)
    sac, _ = module.success_ratio(results, "sac_residual", 30)
    said = f"PPO and SAC insert {ppo.point:.2f}× and {sac.point:.2f}× as often as the design"
    assert said in readme and said in guide
    assert f"(CIs {ppo.low:.2f}–{ppo.high:.2f} and {sac.low:.2f}–{sac.high:.2f};" in readme
    assert "2.4–2.6×" not in readme + guide and "~90 %" not in readme
    seven = module.off_diagonal_counts(results, "analytic:delta_set_mm=7", 20)
    assert seven["off"] == 50 and seven["diagonal"] == 40
    failed = seven["diagonal"] - seven["diagonal_inserted"]
    assert f"{failed} of {seven['diagonal']} still fail" in readme
    shares = {policy: round(100 * c["off_15s"] / c["off"]) for policy in module.DESIGNS
              if (c := module.off_diagonal_counts(results, policy, 20))}
    assert f"inserts {seven['off_15s']} of {seven['off']} within 15 s " \
           f"({shares['analytic:delta_set_mm=7']} %; the 6 mm design " \
           f"{shares['analytic:delta_set_mm=6']} %, the paper's 5 mm design " \
           f"{shares['analytic']} %;" in readme


def test_claims_md_is_what_the_script_writes(claims):
    module, results = claims
    assert (V1 / "claims.md").read_text() == module.markdown(results)
