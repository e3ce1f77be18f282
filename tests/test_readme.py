"""The README cannot rot: its Python blocks run, and its shell commands parse.

The blocks are read from ``README.md`` itself (not copied here):

* every ```` ```python ```` block runs as written, in a fresh interpreter, without an exception;
* every ``pih-gym …`` command in a ```` ```bash ```` block, and every inline ``pih-gym …`` /
  ``python -m pih_gym.…`` command, is parsed by the real CLI parser (running them all would
  take hours: training, 270-episode evaluations), so a renamed option or sub-command fails here.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from pih_gym.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
_BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.MULTILINE | re.DOTALL)


def _blocks(language: str) -> list[tuple[int, str]]:
    text = README.read_text()
    return [(text.count("\n", 0, m.start()) + 1, m.group(2)) for m in _BLOCK.finditer(text)
            if m.group(1) == language]


def _shell_commands() -> list[tuple[int, str]]:
    """``pih-gym`` commands of the bash blocks (one per ``&&``-joined part)."""
    commands = []
    for line_no, block in _blocks("bash"):
        for offset, line in enumerate(block.splitlines()):
            line = line.split(" #", 1)[0].strip()
            for part in line.split("&&"):
                part = part.strip()
                if part.startswith("pih-gym "):
                    commands.append((line_no + 1 + offset, part))
    return commands


def _inline_commands() -> list[tuple[int, str]]:
    """Inline commands with arguments (a bare ``pih-gym evaluate`` names a sub-command);
    usage brackets ``[--out FILE]`` are taken as given."""
    text = README.read_text()
    found = []
    for m in re.finditer(r"`((?:pih-gym|python -m pih_gym\.)[^`]*)`", text):
        command = m.group(1).replace("[", "").replace("]", "")
        if len(command.split()) > 2:
            found.append((text.count("\n", 0, m.start()) + 1, command))
    return found


def test_readme_has_blocks_to_check():
    assert len(_blocks("python")) >= 1
    assert len(_shell_commands()) >= 5


@pytest.mark.parametrize("line_no, source", _blocks("python"),
                         ids=lambda v: f"line{v}" if isinstance(v, int) else None)
def test_python_block_runs(line_no, source, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    result = subprocess.run([sys.executable, "-c", source], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, (f"README.md block at line {line_no} failed:\n"
                                    f"{result.stderr[-3000:]}")


@pytest.mark.parametrize("line_no, command", _shell_commands() + [
    c for c in _inline_commands() if c[1].startswith("pih-gym ") and "..." not in c[1]
    and "…" not in c[1]], ids=lambda v: f"line{v}" if isinstance(v, int) else None)
def test_cli_command_parses(line_no, command):
    argv = shlex.split(command)[1:]
    try:
        build_parser().parse_args(argv)
    except SystemExit as exc:
        pytest.fail(f"README.md line {line_no}: `{command}` does not parse (exit {exc.code})")


@pytest.mark.parametrize("line_no, command", [c for c in _inline_commands()
                                              if c[1].startswith("python -m pih_gym.")])
def test_python_module_commands_exist(line_no, command):
    module = shlex.split(command)[2]
    import importlib.util

    assert importlib.util.find_spec(module) is not None, (
        f"README.md line {line_no}: `{command}` names a module that does not exist")
