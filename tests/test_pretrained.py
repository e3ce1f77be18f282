"""Shipped models by name: from the checkout and from an installed wheel."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pih_gym.artifacts import MODEL_FILE, model_file, pretrained_models

ROOT = Path(__file__).resolve().parents[1]
SIDECARS = ("model.zip", "vecnormalize.pkl", "env_kwargs.json", "model.json")


def test_the_checkout_ships_its_models_by_name(tmp_path, monkeypatch):
    shipped = pretrained_models()
    assert {"ppo_paper_20mm", "sac_paper_20mm"} <= set(shipped)
    for name, directory in shipped.items():
        assert directory == ROOT / "training" / "pretrained" / name
        assert model_file(name) == directory / MODEL_FILE
    monkeypatch.chdir(tmp_path)  # a file or directory of the name is what it names
    (tmp_path / "ppo_paper_20mm").mkdir()
    with pytest.raises(FileNotFoundError, match=r"holds no model\.zip"):
        model_file("ppo_paper_20mm")
    with pytest.raises(FileNotFoundError, match="model file not found: 'sub/sac_paper_20mm'"):
        model_file("sub/sac_paper_20mm")  # only a bare name is looked up


def test_an_unknown_policy_lists_the_shipped_models():
    from pih_gym.policies import policy_env_kwargs

    with pytest.raises(ValueError, match=r"a shipped model \(.*ppo_paper_20mm.*\)"):
        policy_env_kwargs("ppo_offdiag_nowhere")


def test_the_wheel_installs_the_shipped_models_and_finds_them_by_name(tmp_path):
    pytest.importorskip("hatchling")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path), str(ROOT)], check=True)
    wheel = next(tmp_path.glob("pih_gym-*.whl"))
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        for name in pretrained_models():
            for sidecar in SIDECARS:
                assert f"pih_gym/pretrained/{name}/{sidecar}" in names, (name, sidecar)
        archive.extractall(site)  # what pip puts in site-packages
    script = ("import pih_gym, pih_gym.artifacts as a, pih_gym.policies as p; "
              "print(pih_gym.__file__); print(a.model_file('ppo_paper_20mm')); "
              "print(p.policy_env_kwargs('ppo_paper_20mm')['action_mode'])")
    env = {**os.environ, "PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, check=True,
                         capture_output=True, text=True).stdout.split("\n")
    package, model, mode = out[:3]
    assert Path(package).is_relative_to(site), package  # the installed copy, not the checkout
    assert Path(model) == site / "pih_gym" / "pretrained" / "ppo_paper_20mm" / MODEL_FILE
    assert mode == "paper"
