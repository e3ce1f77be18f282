"""``pih-gym sweep``: the trials of a sweep file on Ray Tune, resumable, failures reported.

The sweep expands into a fixed list of trials (:meth:`~pih_gym.sweep.spec.SweepSpec.trials`),
so Ray Tune runs them as one ``grid_search`` over trial specs: Tune schedules each trial onto a
node with ``resources.cpus`` free CPUs (of the local instance, or of the cluster at
``--address``), runs :func:`pih_gym.sweep.trial.run_trial` there and records the outcome;
``max_failures=0``, so a failed trial is reported and the others carry on.

Resume: a trial is finished exactly when its run directory holds ``sweep_result.json``. Before
starting Tune the finished trials are left out (reported as ``finished earlier``); each other
trial continues its run from the newest complete checkpoint. So re-running the same command
after an interruption (Ctrl-C, a lost node, a reboot) runs only what is unfinished, without
Tune's own experiment state (which is kept under ``DIR/tune/attempt_<k>/`` for inspection).

Files in the sweep directory::

    sweep.yaml            the sweep file of the latest invocation
    sweep_plan.json       every trial spec (also the marker a trial checks to see that the
                          directory is shared with the node it runs on)
    sweep_summary.json    per trial: status (finished, finished earlier, failed, unfinished),
    sweep_summary.md      error, run directory, metrics; counts
    <trial name>/         one run directory per trial (pih_gym.sweep.trial)
    tune/attempt_<k>/     Ray Tune's experiment directory of invocation k

With a cluster, ``DIR`` must be one directory shared by every node at the same path (NFS or
similar): trials write their run directories there and the driver reads them.
"""

from __future__ import annotations

import json
import os
import socket
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pih_gym.sweep.spec import SweepSpec, TrialSpec
from pih_gym.sweep.trial import finished_result, read_error, read_result

PLAN_FILE = "sweep_plan.json"
SUMMARY_FILE = "sweep_summary.json"
SUMMARY_MARKDOWN = "sweep_summary.md"
SWEEP_FILE = "sweep.yaml"
TUNE_DIR = "tune"
STATUSES = ("finished", "finished earlier", "failed", "unfinished")
"""``unfinished``: not started, or stopped (Ctrl-C, a lost node) before it finished."""


@dataclass(frozen=True)
class TrialOutcome:
    name: str
    status: str
    """One of :data:`STATUSES`."""
    error: str | None = None
    metrics: dict[str, Any] | None = None


@dataclass(frozen=True)
class SweepOutcome:
    sweep_dir: Path
    trials: tuple[TrialOutcome, ...]

    @property
    def ok(self) -> bool:
        """Every trial finished (now or earlier)."""
        return all(t.status in ("finished", "finished earlier") for t in self.trials)

    def counts(self) -> dict[str, int]:
        return {s: sum(t.status == s for t in self.trials) for s in STATUSES}


def _tune_trainable(config: dict[str, Any]) -> None:
    """One Tune trial: check the sweep directory is visible on this node, run the trial,
    report its metrics."""
    from ray import tune

    from pih_gym.sweep.trial import run_trial, tune_metrics

    sweep_dir = Path(config["sweep_dir"])
    if not (sweep_dir / PLAN_FILE).is_file():
        raise FileNotFoundError(
            f"the sweep directory {sweep_dir} is not visible on node {socket.gethostname()}: "
            "with a cluster, --out must be a directory shared by every node at the same path")
    spec = TrialSpec.from_dict(config["trial"])
    result = run_trial(spec, sweep_dir, argv=config["argv"])
    tune.report(tune_metrics(result))


def _next_attempt(tune_dir: Path) -> str:
    numbers = [int(p.name.split("_")[1]) for p in tune_dir.glob("attempt_*")
               if p.name.split("_")[1].isdigit()]
    return f"attempt_{max(numbers, default=0) + 1}"


def run_sweep(spec: SweepSpec, sweep_dir: str | Path, *, address: str | None = None,
              num_cpus: int | None = None, argv: Sequence[str] = (), verbose: int = 1
              ) -> SweepOutcome:
    """Run every unfinished trial of ``spec`` into ``sweep_dir`` on Ray Tune and write the
    summary (see the module docstring). ``address``: an existing cluster (None: a local
    instance of ``num_cpus`` CPUs, default all of this machine's)."""
    sweep_dir = Path(sweep_dir).resolve()
    trials = spec.trials()
    sweep_dir.mkdir(parents=True, exist_ok=True)
    earlier = {}
    for trial in trials:
        result = finished_result(sweep_dir / trial.name, trial)  # raises on a spec conflict
        if result is not None:
            earlier[trial.name] = result
    (sweep_dir / SWEEP_FILE).write_text(spec.text)
    plan = {"name": spec.name, "source": spec.source, "trials": [t.to_dict() for t in trials]}
    (sweep_dir / PLAN_FILE).write_text(json.dumps(plan, indent=1) + "\n")
    todo = [t for t in trials if t.name not in earlier]
    errors: dict[str, str] = {}
    if todo:
        errors = _run_on_tune(todo, sweep_dir, address, num_cpus, list(argv), verbose)
    outcomes = []
    for trial in trials:
        if trial.name in earlier:
            outcomes.append(TrialOutcome(trial.name, "finished earlier",
                                         metrics=earlier[trial.name]["metrics"]))
            continue
        result = read_result(sweep_dir / trial.name)
        if result is not None:
            outcomes.append(TrialOutcome(trial.name, "finished", metrics=result["metrics"]))
        elif trial.name in errors:
            outcomes.append(TrialOutcome(trial.name, "failed", error=errors[trial.name]))
        else:
            outcomes.append(TrialOutcome(trial.name, "unfinished",
                                         error=read_error(sweep_dir / trial.name)))
    outcome = SweepOutcome(sweep_dir, tuple(outcomes))
    write_summary(outcome, spec)
    return outcome


def _run_on_tune(trials: Sequence[TrialSpec], sweep_dir: Path, address: str | None,
                 num_cpus: int | None, argv: list[str], verbose: int) -> dict[str, str]:
    """Run ``trials`` as one Tune experiment; returns trial name → error of the failed ones."""
    from pih_gym.execution import cluster_cpus, ray_session

    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # the classic, quieter reporter
    with ray_session(address, num_cpus) as ray:
        from ray import tune

        by_cpus: dict[float, list[TrialSpec]] = {}
        for trial in trials:
            by_cpus.setdefault(trial.cpus, []).append(trial)
        if len(by_cpus) != 1:
            raise ValueError(f"trials of one sweep share resources.cpus, got {sorted(by_cpus)}")
        cpus = next(iter(by_cpus))
        if cpus > cluster_cpus(ray):  # Tune would wait for a node that never comes
            raise ValueError(f"resources.cpus = {cpus:g} per trial, but the Ray cluster has "
                             f"{cluster_cpus(ray)} CPUs")
        tune_dir = sweep_dir / TUNE_DIR
        tune_dir.mkdir(exist_ok=True)

        def trial_name(tune_trial: Any) -> str:
            return tune_trial.config["trial"]["name"]

        tuner = tune.Tuner(
            tune.with_resources(_tune_trainable, {"cpu": cpus}),
            param_space={"trial": tune.grid_search([t.to_dict() for t in trials]),
                         "sweep_dir": str(sweep_dir), "argv": argv},
            tune_config=tune.TuneConfig(num_samples=1, trial_name_creator=trial_name,
                                        trial_dirname_creator=trial_name),
            run_config=tune.RunConfig(name=_next_attempt(tune_dir), storage_path=str(tune_dir),
                                      failure_config=tune.FailureConfig(max_failures=0),
                                      verbose=verbose),
        )
        grid = tuner.fit()
        errors = {}
        for result in grid:
            if result.error is None:
                continue
            name = result.config["trial"]["name"]
            errors[name] = read_error(sweep_dir / name) or \
                str(result.error).strip().splitlines()[-1]
    return errors


def write_summary(outcome: SweepOutcome, spec: SweepSpec) -> None:
    """``sweep_summary.json`` and ``sweep_summary.md`` in the sweep directory."""
    data = {"name": spec.name, "source": spec.source, "counts": outcome.counts(),
            "ok": outcome.ok,
            "trials": [{"name": t.name, "status": t.status, "error": t.error,
                        "run_dir": str(outcome.sweep_dir / t.name), "metrics": t.metrics}
                       for t in outcome.trials]}
    (outcome.sweep_dir / SUMMARY_FILE).write_text(json.dumps(data, indent=1) + "\n")
    (outcome.sweep_dir / SUMMARY_MARKDOWN).write_text(summary_markdown(outcome, spec.name))


def summary_markdown(outcome: SweepOutcome, name: str) -> str:
    counts = ", ".join(f"{n} {s}" for s, n in outcome.counts().items() if n)
    lines = [f"# Sweep {name}: {len(outcome.trials)} trials ({counts})", "",
             "| trial | status | success rate | insertion time [s] | error |",
             "|---|---|---|---|---|"]
    for t in outcome.trials:
        rate = time = ""
        if t.metrics:
            rate = f"{t.metrics['successes']}/{t.metrics['episodes']}"
            time = "" if t.metrics["insertion_time_s"] is None else \
                f"{t.metrics['insertion_time_s']:.2f}"
        error = (t.error or "").replace("|", "\\|")
        lines.append(f"| {t.name} | {t.status} | {rate} | {time} | {error} |")
    return "\n".join(lines) + "\n"
