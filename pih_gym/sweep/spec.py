"""Sweep files: algorithms × envs × hyperparameter search spaces × seeds → a list of trials.

A sweep file is YAML (read with ``yaml.SafeLoader``, never evaluated)::

    name: ppo_lr                       # optional, a label for the summary
    algorithms: [ppo]                  # or: ppo: {hyperparams_file: F, hyperparams: {…}}
    envs:                              # env ids, or mappings {id: ..., kwargs: {...}}
      - id: pih_gym/PegInHole-v0
        kwargs: {max_episode_s: 15}
    seeds: [0, 1, 2, 3, 4]             # or an integer N: seeds 0 … N-1
    total_timesteps: 500000            # optional: the hyperparameter YAML's n_timesteps
    n_envs: 2                          # optional: the hyperparameter YAML's n_envs
    hyperparams:                       # overrides of every algorithm's YAML section
      learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      n_epochs: {grid: [5, 10]}
    num_samples: 1                     # draws of the random dimensions per grid point
    search_seed: 0                     # seed of those draws
    resources: {cpus: 2}               # Ray CPUs per trial
    training: {checkpoint_freq: 20000, keep_checkpoints: 2, eval_freq: 20000}
    evaluation: {grid: paper, trials: 1, seed: 0, env_kwargs: {}, baselines: [analytic]}

A **search space** is a mapping with exactly one of these keys, anywhere inside ``hyperparams``
(also nested, e.g. ``policy_kwargs: {net_arch: {choice: [[64, 64], [256, 256]]}}``) or inside an
env's ``kwargs``:

* ``grid: [v1, v2, …]`` — every value (Cartesian product over all grid dimensions);
* ``choice: [v1, v2, …]`` — one value drawn uniformly per sample;
* ``uniform: [low, high]`` — a float drawn uniformly per sample;
* ``loguniform: [low, high]`` — a float whose logarithm is uniform (``0 < low < high``).

Random dimensions are drawn ``num_samples`` times per grid point; draw ``j`` of a dimension
comes from ``SeedSequence([search_seed, j, crc32(path)])``, so it does not depend on the other
dimensions, the algorithm or the env, and a sweep file always expands to the same trials. Drawn
floats are rounded to 4 significant digits (the value in a trial's name is the value it uses).

A trial's **name** — its run directory inside the sweep's ``--out`` — is
``<algo>_<env>[_<env kwarg>=<value>…][_<search dimension>=<value>…]_seed<seed>``, e.g.
``ppo_PegInHole-v0_learning_rate=0.0003_seed0``; the name without ``_seed<seed>`` is the trial's
*group*, over which ``pih-gym sweep-report`` averages. Constant hyperparameters are not in the
name (they are in the run's ``config.yml``). Baselines listed under ``evaluation.baselines`` get
one evaluation-only trial per env and seed (``analytic_PegInHole-v0_seed0``), evaluated on the
same offsets with the same episode seeds as the trained policies.

YAML 1.1 reads ``1e-4`` (no dot) as a string; this loader reads it as the float it looks like.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pih_gym.config import lists_to_tuples
from pih_gym.envs.registry import peg_for_env_id
from pih_gym.sweep.space import find_dimensions, substitute

TOP_KEYS = ("name", "algorithms", "envs", "seeds", "total_timesteps", "n_envs", "hyperparams",
            "num_samples", "search_seed", "resources", "training", "evaluation")
ALGORITHM_KEYS = ("hyperparams_file", "hyperparams")
ENV_KEYS = ("id", "kwargs")
RESOURCE_KEYS = ("cpus",)
TRAINING_KEYS = ("checkpoint_freq", "keep_checkpoints", "eval_freq", "eval_offsets_mm")
EVALUATION_KEYS = ("grid", "offsets_mm", "trials", "seed", "env_kwargs", "baselines")
MAX_NAME_CHARS = 150
"""Longer trial names keep their start and get a hash of the whole name (file-name limits)."""


class _SweepLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``1e-4`` / ``5E+5`` (no dot) as floats."""


_SweepLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def _plain(value: Any) -> Any:
    """JSON-safe copy (tuples → lists), for files and comparisons."""
    return json.loads(json.dumps(value))


# ----------------------------------------------------------------------------- trials
@dataclass(frozen=True)
class TrialSpec:
    """One trial: a training run (``kind="train"``) or a baseline's evaluation
    (``kind="baseline"``); written to ``sweep_plan.json`` and into the trial's result."""

    name: str
    """Run directory name inside the sweep directory (see the module docstring)."""
    group: str
    """``name`` without ``_seed<seed>``: the seeds of one group are aggregated together."""
    kind: str
    """``"train"`` or ``"baseline"``."""
    algorithm: str
    """``ppo``/``sac``, or the baseline's name (:data:`pih_gym.policies.BASELINES`)."""
    env_id: str
    env_kwargs: dict[str, Any]
    """Env keywords of training and evaluation (search values substituted)."""
    seed: int
    """Training seed (:attr:`pih_gym.training.TrainConfig.seed`); the evaluation's episode
    seeds start at ``evaluation['seed'] + seed``."""
    varied: dict[str, Any]
    """The search-dimension values of this trial, by dotted path (env kwargs prefixed
    ``env.``): the hyperparameter column of the report."""
    hyperparams: dict[str, Any] = field(default_factory=dict)
    """Overrides of the algorithm's YAML section (a given key replaces the YAML's value)."""
    hyperparams_file: str | None = None
    """Hyperparameter YAML (None: ``training/hyperparams/<algo>.yml``)."""
    total_timesteps: int | None = None
    n_envs: int | None = None
    training: dict[str, Any] = field(default_factory=dict)
    """TrainConfig options: checkpoint_freq, keep_checkpoints, eval_freq, eval_offsets_m."""
    evaluation: dict[str, Any] = field(default_factory=dict)
    """Final evaluation: ``offsets_mm``, ``trials``, ``seed``, ``env_kwargs``."""
    cpus: float = 1.0
    """Ray CPUs reserved for the trial (its final evaluation uses ``int(cpus)`` processes)."""

    def to_dict(self) -> dict[str, Any]:
        return _plain({f: getattr(self, f) for f in self.__dataclass_fields__})

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrialSpec:
        values = {k: copy.deepcopy(v) for k, v in data.items() if k in cls.__dataclass_fields__}
        values["env_kwargs"] = {k: lists_to_tuples(v) for k, v in values["env_kwargs"].items()}
        return cls(**values)

    @property
    def evaluation_seed(self) -> int:
        """Base of the final evaluation's episode seeds: same for every trial of a seed, so
        policies (and the baselines) are compared on the same episodes."""
        return int(self.evaluation.get("seed", 0)) + self.seed

    def train_config(self):
        """The :class:`~pih_gym.training.TrainConfig` of a training trial (its YAML section,
        the overrides, the budget, the seed, the training options)."""
        from pih_gym.training.config import resolve_config

        if self.kind != "train":
            raise ValueError(f"trial {self.name!r} is a {self.kind} trial, it does not train")
        options = dict(self.training)
        if "eval_offsets_m" in options:
            options["eval_offsets_m"] = tuple(tuple(float(v) for v in o)
                                              for o in options["eval_offsets_m"])
        return resolve_config(self.algorithm, self.env_id,
                              hyperparams_file=self.hyperparams_file,
                              overrides=self.hyperparams, env_kwargs=self.env_kwargs,
                              n_envs=self.n_envs, total_timesteps=self.total_timesteps,
                              seed=self.seed, **options)


def _name_value(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "x".join(_name_value(v) for v in value)
    if isinstance(value, dict):
        return "-".join(f"{k}{_name_value(v)}" for k, v in value.items())
    return str(value)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.=+-]", "-", text)


def _group_name(parts: Sequence[str]) -> str:
    name = _safe("_".join(parts))
    if len(name) > MAX_NAME_CHARS:
        digest = hashlib.sha1(name.encode()).hexdigest()[:10]
        name = f"{name[:MAX_NAME_CHARS - 11]}_{digest}"
    return name


def env_short_name(env_id: str) -> str:
    """``pih_gym/PegInHole-v0`` → ``PegInHole-v0``."""
    return env_id.rsplit("/", 1)[-1]


# ----------------------------------------------------------------------------- the file
@dataclass(frozen=True)
class AlgorithmEntry:
    name: str
    hyperparams: dict[str, Any]
    """Top-level ``hyperparams`` with the algorithm's own on top (raw, search spaces kept)."""
    hyperparams_file: str | None = None


@dataclass(frozen=True)
class EnvEntry:
    env_id: str
    kwargs: dict[str, Any]
    """Raw, search spaces kept."""


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep file (:func:`load_sweep`, :func:`parse_sweep`)."""

    name: str
    algorithms: tuple[AlgorithmEntry, ...]
    envs: tuple[EnvEntry, ...]
    seeds: tuple[int, ...]
    total_timesteps: int | None = None
    """Agent steps per trial (None: the hyperparameter YAML's ``n_timesteps``)."""
    n_envs: int | None = None
    num_samples: int = 1
    search_seed: int = 0
    cpus_per_trial: float = 1.0
    training: dict[str, Any] = field(default_factory=dict)
    evaluation: dict[str, Any] = field(default_factory=dict)
    """``offsets_mm`` (resolved from ``grid``), ``trials``, ``seed``, ``env_kwargs``."""
    baselines: tuple[str, ...] = ()
    source: str = "sweep"
    """The file (for messages)."""
    text: str = ""
    """The file's text, copied into the sweep directory."""

    def trials(self) -> list[TrialSpec]:
        """Every trial, in order: algorithm, env, grid point, sample, seed; then the baselines
        (env, env grid point, seed)."""
        trials: list[TrialSpec] = []
        for algo in self.algorithms:
            for env_index, env in enumerate(self.envs):
                trials.extend(self._expand(algo, env_index, env))
        for baseline in self.baselines:
            for env_index, env in enumerate(self.envs):
                trials.extend(self._expand(None, env_index, env, baseline=baseline))
        seen: dict[str, int] = {}
        for index, trial in enumerate(trials):
            if trial.name in seen:
                raise ValueError(f"{self.source}: trials {seen[trial.name]} and {index} have the "
                                 f"same name {trial.name!r} (identical settings; drawn values "
                                 "are rounded to 4 digits)")
            seen[trial.name] = index
        return trials

    def _expand(self, algo: AlgorithmEntry | None, env_index: int, env: EnvEntry,
                baseline: str | None = None) -> list[TrialSpec]:
        env_dims = find_dimensions(env.kwargs, f"envs[{env_index}].kwargs")
        hp_dims = find_dimensions(algo.hyperparams, "hyperparams") if algo else []
        # Env dimensions are labelled env.<path>: they never collide with a hyperparameter.
        labelled = [(f"env.{d.key}", d) for d in env_dims] + [(d.key, d) for d in hp_dims]
        grid = [(label, d) for label, d in labelled if not d.random]
        random = [(label, d) for label, d in labelled if d.random]
        samples = self.num_samples if random else 1
        out = []
        for point in itertools.product(*(d.values for _, d in grid)):
            fixed = {label: value for (label, _), value in zip(grid, point, strict=True)}
            for sample in range(samples):
                drawn = {label: d.draw(self.search_seed, sample, label) for label, d in random}
                chosen = {**fixed, **drawn}
                env_values = {d.path: chosen[f"env.{d.key}"] for d in env_dims}
                hp_values = {d.path: chosen[d.key] for d in hp_dims}
                env_kwargs = {k: lists_to_tuples(v) for k, v in
                              substitute(env.kwargs, env_values).items()}
                parts = [baseline or algo.name, env_short_name(env.env_id)]
                parts += [f"{k}={_name_value(v)}" for k, v in env_kwargs.items()]
                parts += [f"{d.key}={_name_value(chosen[d.key])}" for d in hp_dims]
                group = _group_name(parts)
                varied = {label: chosen[label] for label, _ in labelled}
                for seed in self.seeds:
                    common = {"name": f"{group}_seed{seed}", "group": group,
                              "env_id": env.env_id, "env_kwargs": env_kwargs, "seed": seed,
                              "varied": _plain(varied), "evaluation": dict(self.evaluation),
                              "cpus": self.cpus_per_trial}
                    if algo is None:
                        out.append(TrialSpec(kind="baseline", algorithm=str(baseline),
                                             **common))
                    else:
                        out.append(TrialSpec(
                            kind="train", algorithm=algo.name,
                            hyperparams=substitute(algo.hyperparams, hp_values),
                            hyperparams_file=algo.hyperparams_file,
                            total_timesteps=self.total_timesteps, n_envs=self.n_envs,
                            training=dict(self.training), **common))
        return out

    def validate_trials(self) -> list[TrialSpec]:
        """:meth:`trials`, each training trial's TrainConfig built (unknown hyperparameters or
        env keywords raise here, naming the trial) and each baseline checked."""
        from pih_gym.evaluation import check_policies

        trials = self.trials()
        checked: set[str] = set()
        for trial in trials:
            if trial.group in checked:
                continue
            checked.add(trial.group)
            try:
                if trial.kind == "train":
                    trial.train_config()
                else:
                    check_policies([trial.algorithm], [peg_for_env_id(trial.env_id)],
                                   evaluation_env_kwargs(trial))
            except (ValueError, FileNotFoundError) as exc:
                raise ValueError(f"{self.source}: trial {trial.name!r}: {exc}") from None
        return trials


def interface_keys(env_id: str) -> frozenset[str]:
    """Env keywords that define a policy's interface (action mode and ranges, observation
    flags, agent rate): a trained model brings its own (``env_kwargs.json``), a baseline its
    action mode."""
    from pih_gym.training.config import OPTIONAL_INTERFACE_KEYS, policy_env_kwargs

    return frozenset(policy_env_kwargs(env_id, {})) | set(OPTIONAL_INTERFACE_KEYS)


def evaluation_env_kwargs(trial: TrialSpec) -> dict[str, Any]:
    """Env keywords of a trial's final evaluation: the trial's task conditions (its env kwargs
    without the policy-interface keys), then ``evaluation.env_kwargs`` on top."""
    keys = interface_keys(trial.env_id)
    kwargs = {k: v for k, v in trial.env_kwargs.items() if k not in keys}
    extra = trial.evaluation.get("env_kwargs") or {}
    kwargs.update({k: lists_to_tuples(v) for k, v in extra.items()})
    return kwargs


# ----------------------------------------------------------------------------- parsing
def _mapping(value: Any, where: str, allowed: Sequence[str]) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{where} must be a mapping, got {value!r}")
    unknown = [str(k) for k in value if k not in allowed]
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(repr(k) for k in unknown)} "
                         f"(allowed: {', '.join(allowed)})")
    return dict(value)


def _int_at_least(value: Any, where: str, low: int) -> int:
    if not _is_int(value) or value < low:
        raise ValueError(f"{where} must be an integer >= {low}, got {value!r}")
    return int(value)


def _offsets_mm(value: Any, where: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list) or not value:
        raise ValueError(f"{where} must be a non-empty list of [dx, dy] in mm, got {value!r}")
    out = []
    for item in value:
        if not (isinstance(item, list) and len(item) == 2 and all(_is_number(v) for v in item)):
            raise ValueError(f"{where} entries must be [dx, dy] in mm, got {item!r}")
        out.append((float(item[0]), float(item[1])))
    return tuple(out)


def _algorithms(value: Any, top_hyperparams: dict[str, Any], source: str, base_dir: Path
                ) -> tuple[AlgorithmEntry, ...]:
    from pih_gym.training.config import ALGOS

    if isinstance(value, str):
        value = [value]
    if isinstance(value, list):
        value = {name: None for name in value}
    if not isinstance(value, dict) or not value:
        raise ValueError(f"{source}: algorithms must be a list of names ({', '.join(ALGOS)}) or "
                         f"a mapping name -> {{hyperparams_file, hyperparams}}, got {value!r}")
    entries = []
    for name, options in value.items():
        if name not in ALGOS:
            raise ValueError(f"{source}: algorithms: unknown algorithm {name!r} "
                             f"(choose from {', '.join(ALGOS)})")
        options = _mapping(options, f"{source}: algorithms.{name}", ALGORITHM_KEYS)
        own = options.get("hyperparams") or {}
        if not isinstance(own, dict):
            raise ValueError(f"{source}: algorithms.{name}.hyperparams must be a mapping, "
                             f"got {own!r}")
        hp = {**copy.deepcopy(top_hyperparams), **copy.deepcopy(own)}
        find_dimensions(hp, f"{source}: algorithms.{name}.hyperparams")  # validates them
        path = options.get("hyperparams_file")
        if path is not None:
            resolved = base_dir / path if isinstance(path, str) else None
            if resolved is None or not resolved.is_file():
                raise ValueError(f"{source}: algorithms.{name}.hyperparams_file: no such file "
                                 f"{path!r} (relative paths are relative to the sweep file)")
            path = str(resolved.resolve())
        entries.append(AlgorithmEntry(name, hp, path))
    return tuple(entries)


def _envs(value: Any, source: str) -> tuple[EnvEntry, ...]:
    import pih_gym

    if value is None:
        value = [pih_gym.ENV_IDS[0]]
    if isinstance(value, (str, dict)):
        value = [value]
    if not isinstance(value, list) or not value:
        raise ValueError(f"{source}: envs must be a list of env ids or {{id, kwargs}} mappings, "
                         f"got {value!r}")
    entries = []
    for index, item in enumerate(value):
        where = f"{source}: envs[{index}]"
        if isinstance(item, str):
            item = {"id": item}
        item = _mapping(item, where, ENV_KEYS)
        env_id = item.get("id")
        if env_id not in pih_gym.ENV_IDS:
            raise ValueError(f"{where}.id must be one of {pih_gym.ENV_IDS}, got {env_id!r}")
        kwargs = item.get("kwargs") or {}
        if not isinstance(kwargs, dict):
            raise ValueError(f"{where}.kwargs must be a mapping, got {kwargs!r}")
        find_dimensions(kwargs, f"{where}.kwargs")
        entries.append(EnvEntry(env_id, dict(kwargs)))
    return tuple(entries)


def _seeds(value: Any, source: str) -> tuple[int, ...]:
    if value is None:
        value = [0]
    if _is_int(value):
        value = list(range(_int_at_least(value, f"{source}: seeds", 1)))
    if not isinstance(value, list) or not value:
        raise ValueError(f"{source}: seeds must be a list of integers >= 0 or a count, "
                         f"got {value!r}")
    for seed in value:
        _int_at_least(seed, f"{source}: seeds entries", 0)
    if len(set(value)) != len(value):
        raise ValueError(f"{source}: seeds must be distinct, got {value!r}")
    return tuple(value)


def _training(value: Any, source: str) -> dict[str, Any]:
    where = f"{source}: training"
    options = _mapping(value, where, TRAINING_KEYS)
    out: dict[str, Any] = {}
    for key, low in (("checkpoint_freq", 1), ("keep_checkpoints", 1), ("eval_freq", 0)):
        if key in options:
            out[key] = _int_at_least(options[key], f"{where}.{key}", low)
    if "eval_offsets_mm" in options:
        offsets = _offsets_mm(options["eval_offsets_mm"], f"{where}.eval_offsets_mm")
        out["eval_offsets_m"] = tuple((1e-3 * dx, 1e-3 * dy) for dx, dy in offsets)
    return out


def _evaluation(value: Any, source: str) -> tuple[dict[str, Any], tuple[str, ...]]:
    from pih_gym.evaluation import grid_locations
    from pih_gym.policies import BASELINES

    where = f"{source}: evaluation"
    options = _mapping(value, where, EVALUATION_KEYS)
    if "grid" in options and "offsets_mm" in options:
        raise ValueError(f"{where}: give grid or offsets_mm, not both")
    if "offsets_mm" in options:
        offsets = _offsets_mm(options["offsets_mm"], f"{where}.offsets_mm")
    else:
        grid = options.get("grid", "paper")
        try:
            offsets = grid_locations(grid)
        except ValueError as exc:
            raise ValueError(f"{where}.grid: {exc}") from None
    env_kwargs = options.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"{where}.env_kwargs must be a mapping, got {env_kwargs!r}")
    if find_dimensions(env_kwargs, f"{where}.env_kwargs"):
        raise ValueError(f"{where}.env_kwargs cannot hold search spaces")
    baselines = options.get("baselines") or []
    if isinstance(baselines, str):
        baselines = [baselines]
    for name in baselines:
        if name not in BASELINES:
            raise ValueError(f"{where}.baselines: unknown baseline {name!r} "
                             f"(choose from {', '.join(BASELINES)})")
    evaluation = {
        "offsets_mm": [list(o) for o in offsets],
        "trials": _int_at_least(options.get("trials", 1), f"{where}.trials", 1),
        "seed": _int_at_least(options.get("seed", 0), f"{where}.seed", 0),
        "env_kwargs": dict(env_kwargs),
    }
    return evaluation, tuple(dict.fromkeys(baselines))


def parse_sweep(data: Any, source: str = "sweep", text: str = "",
                base_dir: str | Path = ".") -> SweepSpec:
    """A :class:`SweepSpec` from a sweep file's YAML data; ``ValueError`` naming the key (and
    value) for anything it cannot use. ``base_dir``: where relative ``hyperparams_file`` paths
    start (the sweep file's directory). Trials are not validated here
    (:meth:`SweepSpec.validate_trials` does, with SB3 and the env configs)."""
    top = _mapping(data, source, TOP_KEYS)
    if "algorithms" not in top:
        raise ValueError(f"{source}: algorithms is required (e.g. algorithms: [ppo])")
    hyperparams = top.get("hyperparams") or {}
    if not isinstance(hyperparams, dict):
        raise ValueError(f"{source}: hyperparams must be a mapping, got {hyperparams!r}")
    resources = _mapping(top.get("resources"), f"{source}: resources", RESOURCE_KEYS)
    cpus = resources.get("cpus", 1)
    if not _is_number(cpus) or cpus <= 0:
        raise ValueError(f"{source}: resources.cpus must be a number > 0, got {cpus!r}")
    total = top.get("total_timesteps")
    if total is not None:
        if _is_number(total) and float(total).is_integer():  # 5e5 reads as a float
            total = int(total)
        total = _int_at_least(total, f"{source}: total_timesteps", 1)
    n_envs = top.get("n_envs")
    if n_envs is not None:
        n_envs = _int_at_least(n_envs, f"{source}: n_envs", 1)
    name = top.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise ValueError(f"{source}: name must be a non-empty string, got {name!r}")
    evaluation, baselines = _evaluation(top.get("evaluation"), source)
    return SweepSpec(
        name=name,
        algorithms=_algorithms(top["algorithms"], hyperparams, source, Path(base_dir)),
        envs=_envs(top.get("envs"), source),
        seeds=_seeds(top.get("seeds"), source),
        total_timesteps=total, n_envs=n_envs,
        num_samples=_int_at_least(top.get("num_samples", 1), f"{source}: num_samples", 1),
        search_seed=_int_at_least(top.get("search_seed", 0), f"{source}: search_seed", 0),
        cpus_per_trial=float(cpus),
        training=_training(top.get("training"), source),
        evaluation=evaluation, baselines=baselines, source=source, text=text)


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (every trial's config built once)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"sweep file not found: {str(path)!r}")
    text = path.read_text()
    try:
        data = yaml.load(text, Loader=_SweepLoader)  # a SafeLoader: no Python objects
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML: {exc}") from None
    spec = parse_sweep(data, str(path), text, base_dir=path.parent)
    spec.validate_trials()
    return spec
