"""Scale out: multi-seed training, hyperparameter sweeps and large evaluations on Ray.

* :mod:`~pih_gym.sweep.spec` — the sweep file (algorithms, envs, seeds, search spaces, resources,
  evaluation) and its expansion into named trials; pure Python.
* :mod:`~pih_gym.sweep.trial` — one trial without Ray: train or resume its run
  (:mod:`pih_gym.training`), evaluate the final model (:mod:`pih_gym.evaluation`), write
  ``sweep_result.json``.
* :mod:`~pih_gym.sweep.runner` — ``pih-gym sweep``: the unfinished trials on Ray Tune, the
  summary.
* :mod:`~pih_gym.sweep.report` — ``pih-gym sweep-report``: mean ± 95 % CI over seeds, learning
  curves; pure Python.
* :mod:`~pih_gym.sweep.stats` — the Student t quantile.

Ray is the ``sweep`` extra (``pip install 'pih-gym[sweep]'``) and is imported only by
:mod:`~pih_gym.sweep.runner` and :mod:`pih_gym.execution` (the Ray session, shared with the
evaluation), when a sweep or a ``--ray`` evaluation runs. ``docs/sweeps.md`` describes the
file format and a two-machine cluster.
"""

from __future__ import annotations

from pih_gym.sweep.spec import SweepSpec, TrialSpec, load_sweep, parse_sweep

__all__ = ["SweepSpec", "TrialSpec", "load_sweep", "parse_sweep"]
