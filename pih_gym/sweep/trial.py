"""One trial of a sweep, without Ray: train (or resume) its run, evaluate the final model, write
the result into the run directory.

A trial's run directory ``SWEEP_DIR/<trial name>/`` is an ordinary training run directory
(``training/README.md``: config.yml, checkpoints/, eval/evaluations.npz, logs/, model.zip, …)
plus::

    evaluation/results.csv   the final model on the sweep's offsets (pih_gym.evaluation columns)
    evaluation/summary.md    the same as tables
    sweep_result.json        the trial spec and its metrics; written last, atomically: a trial
                             is finished exactly when this file exists
    sweep_error.txt          the traceback of the last failed attempt (removed on success)

A baseline trial's directory holds only ``evaluation/`` and the two sweep files.

:func:`run_trial` is idempotent: a finished trial returns its stored metrics; a run with a
published ``model.zip`` is only evaluated; a run with a complete checkpoint continues from the
newest one (``pih_gym.training.run.train(..., resume=True)``: timestep counter, VecNormalize
statistics and replay buffer intact); a directory without a complete checkpoint (killed before
its step-0 checkpoint) holds nothing to resume and is started again.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import shutil
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pih_gym.envs.registry import env_config, peg_for_env_id
from pih_gym.sweep.spec import TrialSpec, evaluation_env_kwargs

RESULT_FILE = "sweep_result.json"
ERROR_FILE = "sweep_error.txt"
EVALUATION_DIR = "evaluation"


def read_result(run_dir: str | Path) -> dict[str, Any] | None:
    """``sweep_result.json`` of a finished trial, or None."""
    try:
        data = json.loads((Path(run_dir) / RESULT_FILE).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "metrics" in data else None


def spec_difference(stored: dict[str, Any], spec: TrialSpec) -> list[str]:
    """The fields in which a stored trial spec differs from ``spec`` (both values)."""
    current = spec.to_dict()
    keys = dict.fromkeys([*stored, *current])
    return [f"{k}: stored {stored.get(k)!r}, requested {current.get(k)!r}" for k in keys
            if stored.get(k) != current.get(k)]


def finished_result(run_dir: str | Path, spec: TrialSpec) -> dict[str, Any] | None:
    """The stored result when the trial is finished with this very spec; ``ValueError`` when a
    result for another spec sits in the directory (another sweep file wrote it)."""
    result = read_result(run_dir)
    if result is None:
        return None
    diffs = spec_difference(result.get("trial", {}), spec)
    if diffs:
        raise ValueError(f"{run_dir} holds a finished trial of the same name with other "
                         f"settings ({'; '.join(diffs)}); use another --out or remove it")
    return result


def episode_metrics(results: Sequence[Any]) -> dict[str, Any]:
    """Success rate, mean insertion time of the successful episodes [s] (None without one) and
    mean peak force [N] of a trial's evaluation episodes."""
    times = [r.insertion_time_s for r in results if r.success]
    return {
        "episodes": len(results),
        "successes": sum(bool(r.success) for r in results),
        "success_rate": sum(bool(r.success) for r in results) / len(results),
        "insertion_time_s": float(sum(times) / len(times)) if times else None,
        "max_force_n": float(sum(r.max_force_n for r in results) / len(results)),
    }


def _train(spec: TrialSpec, run_dir: Path, argv: Sequence[str]) -> dict[str, Any]:
    """Train (or continue) the trial's run until it has a published model."""
    from pih_gym.training.checkpoints import CheckpointManager
    from pih_gym.training.run import train

    config = spec.train_config()
    resumable = run_dir.is_dir() and (run_dir / "config.yml").is_file() and \
        CheckpointManager(run_dir).newest() is not None
    if run_dir.is_dir() and not resumable:
        shutil.rmtree(run_dir)  # killed before its first checkpoint: nothing to continue
    result = train(config, run_dir, resume=resumable, argv=list(argv), progress_bar=False,
                   verbose=0)
    return {"resumed_from_timesteps": result.start_timesteps if resumable else None,
            "num_timesteps": result.num_timesteps}


def run_trial(spec: TrialSpec, sweep_dir: str | Path, *, argv: Sequence[str] = ()
              ) -> dict[str, Any]:
    """Run one trial into ``sweep_dir / spec.name`` (see the module docstring) and return its
    result (``sweep_result.json``: ``trial``, ``metrics``, ``training``, ``finished``)."""
    from pih_gym.artifacts import MODEL_FILE, MODEL_META_FILE
    from pih_gym.evaluation import evaluate, summary_markdown, write_results_csv
    from pih_gym.training.checkpoints import atomic_write_json

    run_dir = Path(sweep_dir) / spec.name
    done = finished_result(run_dir, spec)
    if done is not None:
        return done
    start = time.perf_counter()
    try:
        training: dict[str, Any] = {}
        if spec.kind == "train":
            model = run_dir / MODEL_FILE
            if not (model.is_file() and (run_dir / MODEL_META_FILE).is_file()):
                training = _train(spec, run_dir, argv)
            policy = str(model)
        else:
            run_dir.mkdir(parents=True, exist_ok=True)
            policy = spec.algorithm
        offsets = [tuple(o) for o in spec.evaluation["offsets_mm"]]
        env_kwargs = evaluation_env_kwargs(spec)
        # A sweep evaluates at its task's own horizon (the env's 15 s unless its kwargs say),
        # not the paper-grid evaluation's: its trials are compared with each other.
        env_kwargs.setdefault("max_episode_s", env_config(spec.env_id, env_kwargs).max_episode_s)
        episodes = evaluate([policy], pegs=(peg_for_env_id(spec.env_id),), locations=offsets,
                            trials=int(spec.evaluation.get("trials", 1)),
                            seed=spec.evaluation_seed, env_kwargs=env_kwargs,
                            workers=max(1, min(int(spec.cpus), len(offsets))), progress=False,
                            record_location=None)
        out = run_dir / EVALUATION_DIR
        out.mkdir(parents=True, exist_ok=True)
        write_results_csv(episodes, out / "results.csv")
        (out / "summary.md").write_text(summary_markdown(
            episodes, title=f"Sweep trial {spec.name}: final evaluation"))
        result = {
            "trial": spec.to_dict(),
            "metrics": episode_metrics(episodes),
            "training": training,
            "evaluation_seed": spec.evaluation_seed,
            "wall_s": round(time.perf_counter() - start, 3),
            "finished": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        }
        (run_dir / ERROR_FILE).unlink(missing_ok=True)
        atomic_write_json(run_dir / RESULT_FILE, result)  # the finished marker, last
        return result
    except BaseException:
        try:
            run_dir.mkdir(parents=True, exist_ok=True)
            (run_dir / ERROR_FILE).write_text(traceback.format_exc())
        except OSError:
            pass
        raise


def tune_metrics(result: dict[str, Any]) -> dict[str, float]:
    """The numeric metrics Ray Tune records (NaN for an undefined insertion time)."""
    metrics = result["metrics"]
    return {k: (math.nan if metrics[k] is None else float(metrics[k]))
            for k in ("success_rate", "insertion_time_s", "max_force_n", "episodes")}


def read_error(run_dir: str | Path) -> str | None:
    """The last line of the trial's ``sweep_error.txt`` (``Type: message``), or None."""
    try:
        lines = [line for line in (Path(run_dir) / ERROR_FILE).read_text().splitlines()
                 if line.strip()]
    except OSError:
        return None
    return lines[-1].strip() if lines else None
