"""Atomic checkpoints and model publishing: a process killed at any moment leaves the newest
complete checkpoint loadable.

Layout of ``RUN_DIR/checkpoints/``::

    step_000000020480/        one complete checkpoint (a directory, renamed into place whole)
        model.zip             SB3 ``model.save``
        vecnormalize.pkl      ``VecNormalize.save`` (when the run normalises)
        replay_buffer.pkl     SAC's replay buffer (off-policy algorithms)
        env_kwargs.json       the policy's env keywords (so the directory is a loadable model
        model.json            for ``pih-gym evaluate`` / ``load_policy`` as it is)
        checkpoint.json       completion marker, written last: step, file sizes, model meta
    latest                    name of the newest checkpoint (a convenience, written atomically)

Write protocol (:meth:`CheckpointManager.save`): every file goes into a fresh temporary directory
``.tmp-step_N-<pid>-<id>`` beside the checkpoints, each file is fsync-ed, the marker is written
and fsync-ed last, the temporary directory is fsync-ed and renamed to ``step_N`` (one atomic
``rename``), the parent is fsync-ed, then ``latest`` is replaced atomically and old checkpoints
are pruned (renamed to ``.trash-…`` first, then deleted). Readers never trust a name alone:
:meth:`CheckpointManager.newest` returns the highest step whose marker parses and whose files
all exist with the recorded sizes, so an interrupted write, prune or pointer update can never
be picked. Leftover temporary and trash entries (dot-names) are removed when a manager is created.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pih_gym.artifacts import (
    ENV_KWARGS_FILE,
    MODEL_FILE,
    MODEL_META_FILE,
    REPLAY_BUFFER_FILE,
    VECNORMALIZE_FILE,
)

CHECKPOINTS_DIR = "checkpoints"
MARKER_FILE = "checkpoint.json"
LATEST_FILE = "latest"
_STEP_DIR = re.compile(r"^step_(\d+)$")


# ----------------------------------------------------------------------------- primitives
def _fsync_path(path: Path) -> None:
    """fsync a file or a directory (so a rename inside it is durable)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _rename(src: Path, dst: Path) -> None:
    """``os.replace``: atomic on POSIX for files and for a directory onto a missing name."""
    os.replace(src, dst)


def durable_replace(src: str | Path, dst: str | Path) -> Path:
    """Move the finished file ``src`` over ``dst`` (same directory) for good: fsync ``src``,
    rename it atomically, fsync the directory. Readers of ``dst`` see the old or the new file,
    never a partial one, also after a crash. Returns ``dst``."""
    src, dst = Path(src), Path(dst)
    _fsync_path(src)
    _rename(src, dst)
    _fsync_path(dst.parent)
    return dst


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Write ``path`` through ``write(tmp_path)`` into a temporary name in the same directory,
    then :func:`durable_replace` it over ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        write(tmp)
        return durable_replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text))


def atomic_write_json(path: str | Path, data: Any) -> Path:
    return atomic_write_text(path, json.dumps(data, indent=1, sort_keys=False) + "\n")


def _write_json(path: Path, data: Any) -> None:
    path.write_text(json.dumps(data, indent=1) + "\n")


# ----------------------------------------------------------------------------- checkpoints
@dataclass(frozen=True)
class Checkpoint:
    """A complete checkpoint directory."""

    path: Path
    step: int
    meta: dict[str, Any]

    @property
    def model_path(self) -> Path:
        return self.path / MODEL_FILE

    @property
    def vecnormalize_path(self) -> Path | None:
        path = self.path / VECNORMALIZE_FILE
        return path if path.is_file() else None

    @property
    def replay_buffer_path(self) -> Path | None:
        path = self.path / REPLAY_BUFFER_FILE
        return path if path.is_file() else None


def read_checkpoint(path: str | Path) -> Checkpoint | None:
    """The checkpoint in ``path`` if it is complete (marker parses, names this step, every file
    listed exists with its recorded size), else None."""
    path = Path(path)
    match = _STEP_DIR.match(path.name)
    if match is None:
        return None
    try:
        marker = json.loads((path / MARKER_FILE).read_text())
        files = marker["files"]
        if int(marker["step"]) != int(match.group(1)) or MODEL_FILE not in files:
            return None
        for name, size in files.items():
            if (path / name).stat().st_size != int(size):
                return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return Checkpoint(path, int(marker["step"]), dict(marker.get("model", {})))


class CheckpointManager:
    """Writes and finds the atomic checkpoints of one run directory (one writer at a time)."""

    def __init__(self, run_dir: str | Path, keep: int = 2) -> None:
        if not isinstance(keep, int) or keep < 1:
            raise ValueError(f"keep must be an integer >= 1, got {keep!r}")
        self.root = Path(run_dir) / CHECKPOINTS_DIR
        self.keep = keep
        self.root.mkdir(parents=True, exist_ok=True)
        self.clean_stale()

    @staticmethod
    def name(step: int) -> str:
        return f"step_{int(step):012d}"

    def clean_stale(self) -> None:
        """Remove the temporary and trash entries of interrupted writes and prunes (every
        dot-name in the checkpoints directory is one of ours)."""
        for entry in self.root.iterdir():
            if entry.name.startswith("."):
                shutil.rmtree(entry, ignore_errors=True) if entry.is_dir() else \
                    entry.unlink(missing_ok=True)

    def complete(self) -> list[Checkpoint]:
        """Complete checkpoints, oldest first."""
        found = (read_checkpoint(p) for p in self.root.iterdir() if _STEP_DIR.match(p.name))
        return sorted((c for c in found if c is not None), key=lambda c: c.step)

    def newest(self) -> Checkpoint | None:
        """The complete checkpoint with the highest step (None if there is none)."""
        complete = self.complete()
        return complete[-1] if complete else None

    def save(self, model: Any, vecnormalize: Any | None = None, *,
             meta: Mapping[str, Any] | None = None,
             env_kwargs: Mapping[str, Any] | None = None,
             replay_buffer: bool = False) -> Checkpoint:
        """Checkpoint ``model`` at ``model.num_timesteps`` (a no-op returning the existing one if
        a complete checkpoint of that step exists: nothing has changed since)."""
        step = int(model.num_timesteps)
        final = self.root / self.name(step)
        existing = read_checkpoint(final)
        if existing is not None:
            return existing
        tmp = self.root / f".tmp-{final.name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        try:
            model.save(tmp / MODEL_FILE)
            if vecnormalize is not None:
                vecnormalize.save(tmp / VECNORMALIZE_FILE)
            if replay_buffer:
                model.save_replay_buffer(tmp / REPLAY_BUFFER_FILE)
            model_meta = {**dict(meta or {}), "num_timesteps": step}
            _write_json(tmp / MODEL_META_FILE, model_meta)
            if env_kwargs is not None:
                _write_json(tmp / ENV_KWARGS_FILE, dict(env_kwargs))
            files = {}
            for entry in sorted(tmp.iterdir()):
                _fsync_path(entry)
                files[entry.name] = entry.stat().st_size
            _write_json(tmp / MARKER_FILE, {"step": step, "files": files, "model": model_meta})
            _fsync_path(tmp / MARKER_FILE)
            _fsync_path(tmp)
            if final.exists():  # an incomplete directory of this step (not readable above)
                self._trash(final)
            _rename(tmp, final)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        _fsync_path(self.root)
        atomic_write_text(self.root / LATEST_FILE, final.name + "\n")
        self.prune()
        checkpoint = read_checkpoint(final)
        assert checkpoint is not None, f"checkpoint {final} unreadable right after writing"
        return checkpoint

    def prune(self) -> None:
        """Delete all but the newest ``keep`` complete checkpoints."""
        for checkpoint in self.complete()[:-self.keep]:
            self._trash(checkpoint.path)

    def _trash(self, path: Path) -> None:
        trash = self.root / f".trash-{path.name}-{uuid.uuid4().hex[:8]}"
        _rename(path, trash)
        _fsync_path(self.root)
        shutil.rmtree(trash, ignore_errors=True)


def publish_model(model: Any, vecnormalize: Any | None, target_dir: str | Path, *,
                  meta: Mapping[str, Any], env_kwargs: Mapping[str, Any]) -> Path:
    """Write ``model.zip`` with ``vecnormalize.pkl``, ``env_kwargs.json`` and ``model.json``
    into ``target_dir`` (the layout of :mod:`pih_gym.artifacts`, which
    :func:`pih_gym.policies.load_policy` reads), each file atomically, ``model.zip`` last.
    Returns the model path."""
    target = Path(target_dir)
    target.mkdir(parents=True, exist_ok=True)
    atomic_write_json(target / ENV_KWARGS_FILE, dict(env_kwargs))
    atomic_write_json(target / MODEL_META_FILE,
                      {**dict(meta), "num_timesteps": int(model.num_timesteps)})
    if vecnormalize is not None:
        atomic_write(target / VECNORMALIZE_FILE, lambda tmp: vecnormalize.save(tmp))
    else:
        (target / VECNORMALIZE_FILE).unlink(missing_ok=True)
    # model.save appends ".zip" to a path without it: give the temporary name the suffix.
    tmp = target / f".model.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}.zip"
    try:
        model.save(tmp)
        return durable_replace(tmp, target / MODEL_FILE)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
