"""The ``pih-gym`` command line as a newcomer meets it: every ``--help`` shows the defaults and
describes its sub-command, every option has a help text, and the commands that would silently
mix runs (an evaluation ``--out`` holding an earlier one, a model on a peg it never saw) refuse
with the fix."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pih_gym.cli import command_parsers, main

PRETRAINED_PPO = Path(__file__).resolve().parents[1] / "training" / "pretrained" / "ppo_paper_20mm"
FAST = ["--trials", "1", "--env-kwargs", "max_episode_s=0.1", "--quiet"]


def _options_without_help(text: str) -> list[str]:
    """Options of a ``--help`` text that have no help: an option line with nothing after its
    invocation, followed by another option (or nothing) rather than an indented help line."""
    lines = text.splitlines()
    bare = []
    for i, line in enumerate(lines):
        if re.match(r"^  -", line) and not re.search(r"\S\s{2,}\S", line.strip()):
            following = lines[i + 1] if i + 1 < len(lines) else ""
            if not re.match(r"^\s{6,}\S", following) or re.match(r"^  -", following):
                bare.append(line.strip())
    return bare


@pytest.mark.parametrize("name", sorted(command_parsers()))
def test_every_sub_command_describes_itself_and_helps_every_option(name):
    parser = command_parsers()[name]
    text = parser.format_help()
    assert parser.description and len(parser.description.split()) > 10, name
    assert _options_without_help(text) == [], f"pih-gym {name} --help:\n{text}"
    assert "(default: None)" not in text and "(default: False)" not in text


@pytest.mark.parametrize(("name", "shown"), [
    ("evaluate", ["peg diameters [mm] (default: [20, 30])", "(default: paper)",
                  "episodes per location (default: 5)", "(default: ['analytic', 'rcc'])"]),
    ("soak", ["(default: 10000)", "(default: 0.5)",
              "simulated seconds per episode: short on purpose"]),
    ("curves", ["(default: 50)"]),
    ("video", ["(default: analytic)", "(default: 2)"]),
    ("train", ["(default: 20000)", "(default: 0 for a new run)"]),
])
def test_help_shows_the_defaults_once(name, shown):
    text = " ".join(command_parsers()[name].format_help().split())  # unwrapped
    for needle in shown:
        assert text.count(needle) == 1, (needle, text)


def test_evaluate_refuses_an_out_holding_an_earlier_evaluation_and_overwrite_cleans_it(
        tmp_path, capsys):
    out = tmp_path / "eval"
    assert main(["evaluate", "--policy", "rcc", "--peg", "20", *FAST, "--out", str(out)]) == 0
    assert (out / "heatmap_rcc_20mm.png").is_file()
    (out / "notes.txt").write_text("mine")
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:  # refused before any episode runs
        main(["evaluate", "--policy", "analytic", "--peg", "20", *FAST, "--out", str(out)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "holds an earlier evaluation" in err and "--overwrite" in err, err
    assert "results.csv" in err
    assert main(["evaluate", "--policy", "analytic", "--peg", "20", *FAST, "--out", str(out),
                 "--overwrite"]) == 0
    names = {p.name for p in out.iterdir()}
    assert not any("rcc" in name for name in names), names  # no stale file of another policy
    assert {"heatmap_analytic_20mm.png", "results.csv", "command.json", "notes.txt"} <= names
    assert "rcc" not in (out / "results.csv").read_text()


def test_evaluate_refuses_a_saved_model_on_a_peg_it_never_saw(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:  # --peg defaults to 20 30
        main(["evaluate", "--policy", "analytic", str(PRETRAINED_PPO), *FAST,
              "--out", str(tmp_path / "a")])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "trained on the 20 mm peg" in err and "--peg 20" in err and "--any-peg" in err, err
    assert not (tmp_path / "a").exists()  # a refused command leaves nothing behind


def test_a_refused_overwrite_run_keeps_the_earlier_evaluation(tmp_path, capsys):
    out = tmp_path / "eval"
    assert main(["evaluate", "--policy", "rcc", "--peg", "20", *FAST, "--out", str(out)]) == 0
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(SystemExit):  # fails before any episode: nothing deleted yet
        main(["evaluate", "--policy", str(PRETRAINED_PPO), *FAST, "--out", str(out),
              "--overwrite"])
    assert sorted(p.name for p in out.iterdir()) == before
