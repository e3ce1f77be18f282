"""Run configuration: YAML hyperparameters (rl-baselines3-zoo layout), CLI overrides, config.yml.

The YAML files (``training/hyperparams/{ppo,sac}.yml``) are keyed by env id, one section per env,
as in rl-baselines3-zoo::

    pih_gym/PegInHole-v0:
      policy: MlpPolicy
      n_timesteps: !!float 5e5
      n_envs: 2
      normalize: true
      learning_rate: !!float 3e-4
      policy_kwargs:
        net_arch: [256, 256]

``policy``, ``n_timesteps``, ``n_envs`` and ``normalize`` are the zoo's own keys; every other key
is a keyword of the SB3 algorithm's constructor and is checked against its signature (a typo is
refused by name, not swallowed). Nothing is ``eval()``-ed: ``policy_kwargs`` must be a YAML mapping
(a zoo-style ``"dict(...)"`` string is refused), ``activation_fn`` is a name from
:data:`ACTIVATIONS`, a learning rate or clip range may be a number or the zoo's ``lin_<value>``
(linear decay to 0), ``normalize`` is a boolean or a mapping of :class:`VecNormalize` keywords.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pih_gym.config import lists_to_tuples, parse_assignments
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.envs.registry import ENV_IDS, env_config
from pih_gym.training.envs import LAYOUTS
from pih_gym.training.warm_start import (
    ACTOR_WARMUP_KEY,
    INITIAL_LOG_STD_KEY,
    INITIAL_MEAN_KEY,
    check_warm_start_keys,
    design_action,
)
from pih_gym.validation import integer_at_least, is_number

ALGOS = ("ppo", "sac")
ZOO_KEYS = ("policy", "n_timesteps", "n_envs", "normalize")
"""Zoo keys of a hyperparameter section that are not constructor keywords of the algorithm."""
LAGRANGIAN_KEY = "lagrangian"
"""The section's key of the constrained objective (:mod:`pih_gym.training.lagrangian`)."""
ENV_SEEDS_KEY = "env_seeds"
"""The section's (or ``--params``') key that chooses :attr:`TrainConfig.env_seeds`; it is taken
out of the hyperparameters into that field."""
ENV_SEED_SCHEMES = ("spawn", "offset")
"""How a run seeds its envs (:meth:`TrainConfig.seeds`): ``spawn``, the default of new runs,
a stream per env from ``numpy.random.SeedSequence([seed, start_timesteps]).spawn``, so two
training seeds share no env seed; ``offset``, the scheme of every run before it (all the shipped
models'), env ``i`` seeded ``seed + i`` (evaluation env ``i``: ``seed + 1000 + i``), plus the
start step on a resume, so seeds 0, 1, 2 with 16 envs share 14–15 of their 16 env seeds."""
PIH_KEYS = (INITIAL_MEAN_KEY, INITIAL_LOG_STD_KEY, ACTOR_WARMUP_KEY, LAGRANGIAN_KEY,
            ENV_SEEDS_KEY)
"""pih_gym's own keys of a section, not constructor keywords either
(:mod:`pih_gym.training.warm_start`, :mod:`pih_gym.training.lagrangian`, :data:`ENV_SEEDS_KEY`)."""
UNSUPPORTED_ZOO_KEYS = ("env_wrapper", "callback", "frame_stack", "vec_env_wrapper",
                        "normalize_kwargs", "eval_env_wrapper")
"""Zoo keys that name Python objects to import or evaluate; refused here."""
NOT_HYPERPARAMETERS = ("env", "verbose", "seed", "device", "tensorboard_log",
                       "_init_setup_model", "replay_buffer_class", "rollout_buffer_class",
                       "action_noise", "stats_window_size")
"""Constructor keywords the run sets itself (or that need Python objects)."""
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
VECNORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon")
ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu", "gelu", "silu")
"""Names ``policy_kwargs.activation_fn`` may take (``torch.nn`` classes, also as ``nn.Tanh``)."""

EVAL_OFFSETS_M: tuple[tuple[float, float], ...] = tuple(
    (sx * a * 1e-3, sy * b * 1e-3)
    for a, b in ((3.0, 2.0), (2.0, 3.0)) for sx in (1, -1) for sy in (1, -1)
)
"""Held-out hole position errors of the evaluation callback [m]: (±3, ±2) and (±2, ±3) mm, on
neither the paper's {-5, 0, 5}² grid nor the dense 11 × 11 grid over ±8 mm; every quadrant in
both orientations (the arm reaches along x, so x and y errors are not symmetric)."""

INTERFACE_TOP_KEYS = ("control_steps_per_action", "observe_velocity", "observe_stiffness")
OPTIONAL_INTERFACE_KEYS = ("observe_force_budget", "observe_step_wrench",
                           "observe_previous_action", "frame_stack", "stiffness_filter",
                           "stiffness_schedule")
"""Interface entries written only when they differ from their default (so models saved before
them match as before): the observation flags, the frame stack, and the 1 kHz stiffness law
(what an action's K does between agent steps)."""
RESIDUAL_INTERFACE_KEYS = ("residual_entries", "residual_bounds", "residual_delta_set_m",
                           "residual_base")
"""The action scaling's ``residual`` fields, part of the interface in that mode only."""
CONDITION_KEYS = ("force_budget_n",)
"""Env keywords that ``env_kwargs.json`` carries for a conditioned policy beside its interface:
the nominal force budget of a policy that observes it, the default of an evaluation, which may
give another (so :func:`interface_mismatch` does not compare them)."""


def algo_class(algo: str) -> type:
    """The SB3 class of ``"ppo"`` or ``"sac"``."""
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    return classes[algo]


def default_hyperparams_path(algo: str) -> Path:
    """``training/hyperparams/<algo>.yml`` of the source checkout (or, when packaged,
    ``pih_gym/training/hyperparams/<algo>.yml``); ``FileNotFoundError`` when neither exists."""
    here = Path(__file__).resolve().parent
    candidates = (here.parents[1] / "training" / "hyperparams" / f"{algo}.yml",
                  here / "hyperparams" / f"{algo}.yml")
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f"no default hyperparameters for {algo!r} (looked for "
                            f"{', '.join(str(p) for p in candidates)}); pass --hyperparams FILE")


def read_hyperparams_file(path: str | Path) -> dict[str, Any]:
    """The whole YAML file: a mapping env id → section."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file not found: {str(path)!r}")
    import yaml  # the train extra (imported here: the CLI's parser needs none)

    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict):
        raise ValueError(f"{path} must hold a mapping of env ids to hyperparameters")
    return data


def load_hyperparams(path: str | Path, algo: str, env_id: str) -> dict[str, Any]:
    """The validated section of ``env_id`` in the YAML file (a deep copy: YAML aliases share
    their objects)."""
    data = read_hyperparams_file(path)
    if env_id not in data:
        raise ValueError(f"{path} has no hyperparameters for {env_id!r} (it has: "
                         f"{', '.join(map(str, data)) or 'nothing'})")
    section = data[env_id]
    if not isinstance(section, dict):
        raise ValueError(f"{path}: the section of {env_id!r} must be a mapping")
    section = copy.deepcopy(section)
    validate_hyperparams(algo, section, source=f"{path} [{env_id}]")
    return section


def _schedule_value(key: str, value: Any, source: str) -> float:
    if isinstance(value, str) and value.startswith("lin_"):
        value = value[4:]
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"{source}: {key} must be a number or 'lin_<number>', "
                             f"got {value!r}") from None
    if not is_number(value):
        raise ValueError(f"{source}: {key} must be a number or 'lin_<number>', got {value!r}")
    return float(value)


def _algo_parameters(algo: str) -> dict[str, inspect.Parameter]:
    params = dict(inspect.signature(algo_class(algo).__init__).parameters)
    params.pop("self", None)
    return params


def validate_hyperparams(algo: str, hp: Mapping[str, Any], source: str = "hyperparameters"
                         ) -> None:
    """Raise ``ValueError`` naming the key for anything the run cannot use as given."""
    params = _algo_parameters(algo)
    allowed = (set(params) - set(NOT_HYPERPARAMETERS)) | set(ZOO_KEYS) | set(PIH_KEYS)
    unsupported = sorted(set(hp) & set(UNSUPPORTED_ZOO_KEYS))
    if unsupported:
        raise ValueError(f"{source}: {', '.join(unsupported)} not supported (they name Python "
                         "objects; pih_gym evaluates no strings)")
    unknown = sorted(set(hp) - allowed)
    if unknown:
        raise ValueError(f"{source}: unknown hyperparameter(s) for {algo.upper()}: "
                         f"{', '.join(map(str, unknown))}")
    if hp.get("policy", "MlpPolicy") != "MlpPolicy":
        raise ValueError(f"{source}: policy must be 'MlpPolicy' (Box observations), "
                         f"got {hp['policy']!r}")
    if "n_timesteps" in hp and not (is_number(hp["n_timesteps"]) and hp["n_timesteps"] >= 1):
        raise ValueError(f"{source}: n_timesteps must be a number >= 1, got {hp['n_timesteps']!r}")
    if "n_envs" in hp and not (isinstance(hp["n_envs"], int) and not isinstance(hp["n_envs"], bool)
                               and hp["n_envs"] >= 1):
        raise ValueError(f"{source}: n_envs must be an integer >= 1, got {hp['n_envs']!r}")
    normalize = hp.get("normalize", False)
    if isinstance(normalize, dict):
        bad = sorted(set(normalize) - set(VECNORMALIZE_KEYS))
        if bad:
            raise ValueError(f"{source}: normalize has unknown VecNormalize keyword(s) "
                             f"{', '.join(bad)} (allowed: {', '.join(VECNORMALIZE_KEYS)})")
    elif not isinstance(normalize, bool):
        raise ValueError(f"{source}: normalize must be true/false or a mapping of VecNormalize "
                         f"keywords, got {normalize!r} (strings are not evaluated)")
    for key in SCHEDULE_KEYS:
        if key in hp and hp[key] is not None:
            _schedule_value(key, hp[key], source)
    if "train_freq" in hp:
        freq = hp["train_freq"]
        ok = (isinstance(freq, int) and not isinstance(freq, bool) and freq >= 1) or (
            isinstance(freq, (list, tuple)) and len(freq) == 2 and isinstance(freq[0], int)
            and freq[1] in ("step", "episode"))
        if not ok:
            raise ValueError(f"{source}: train_freq must be an integer or [n, 'step'|'episode'], "
                             f"got {freq!r}")
    check_warm_start_keys(algo, hp, source)
    if ENV_SEEDS_KEY in hp and hp[ENV_SEEDS_KEY] not in ENV_SEED_SCHEMES:
        raise ValueError(f"{source}: {ENV_SEEDS_KEY} must be one of {', '.join(ENV_SEED_SCHEMES)}, "
                         f"got {hp[ENV_SEEDS_KEY]!r}")
    if LAGRANGIAN_KEY in hp:
        from pih_gym.training.lagrangian import check_lagrangian

        check_lagrangian(hp[LAGRANGIAN_KEY], source)
    _validate_policy_kwargs(algo, hp.get("policy_kwargs"), source)


def _validate_policy_kwargs(algo: str, kwargs: Any, source: str) -> None:
    if kwargs is None:
        return
    if isinstance(kwargs, str):
        raise ValueError(f"{source}: policy_kwargs must be a YAML mapping (e.g. net_arch: "
                         f"[64, 64]); strings such as {kwargs!r} are not evaluated")
    if not isinstance(kwargs, dict):
        raise ValueError(f"{source}: policy_kwargs must be a mapping, got {kwargs!r}")
    policy_cls = algo_class(algo).policy_aliases["MlpPolicy"]
    allowed = set(inspect.signature(policy_cls.__init__).parameters) - {
        "self", "observation_space", "action_space", "lr_schedule"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(f"{source}: unknown policy_kwargs for {algo.upper()} MlpPolicy: "
                         f"{', '.join(map(str, unknown))}")
    if "activation_fn" in kwargs:
        _activation(kwargs["activation_fn"], source)
    if "net_arch" in kwargs:
        arch = kwargs["net_arch"]
        layers = list(arch.values()) if isinstance(arch, dict) else [arch]
        for value in layers:
            if not (isinstance(value, list) and all(
                    isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in value)):
                raise ValueError(f"{source}: net_arch must be a list of layer sizes or a mapping "
                                 f"of such lists (pi/vf, pi/qf), got {arch!r}")


def _activation(name: Any, source: str = "policy_kwargs") -> type:
    import torch.nn as nn

    classes = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU,
               "gelu": nn.GELU, "silu": nn.SiLU}
    key = str(name).lower().removeprefix("nn.").replace("leakyrelu", "leaky_relu")
    if not isinstance(name, str) or key not in classes:
        raise ValueError(f"{source}: activation_fn must be one of {', '.join(ACTIVATIONS)}, "
                         f"got {name!r}")
    return classes[key]


class LinearSchedule:
    """The zoo's ``lin_<value>``: ``value × progress_remaining`` (1 → 0 over the run)."""

    def __init__(self, initial_value: float) -> None:
        self.initial_value = float(initial_value)

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial_value

    def __repr__(self) -> str:
        return f"LinearSchedule({self.initial_value})"


def algo_kwargs(algo: str, hp: Mapping[str, Any]) -> dict[str, Any]:
    """Constructor keywords of the SB3 algorithm from a validated section (``policy`` included;
    schedules, activation functions and ``train_freq`` turned into their SB3 objects)."""
    validate_hyperparams(algo, hp)
    kwargs = {k: copy.deepcopy(v) for k, v in hp.items() if k not in ZOO_KEYS + PIH_KEYS}
    kwargs["policy"] = hp.get("policy", "MlpPolicy")
    for key in SCHEDULE_KEYS:
        value = kwargs.get(key)
        if value is None:
            continue
        number = _schedule_value(key, value, "hyperparameters")
        if isinstance(value, str) and value.startswith("lin_"):
            kwargs[key] = LinearSchedule(number)
        else:
            kwargs[key] = number
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    policy_kwargs = kwargs.get("policy_kwargs")
    if policy_kwargs and "activation_fn" in policy_kwargs:
        policy_kwargs["activation_fn"] = _activation(policy_kwargs["activation_fn"])
    return kwargs


def normalize_kwargs(algo: str, hp: Mapping[str, Any]) -> dict[str, Any] | None:
    """:class:`VecNormalize` keywords (obs and reward, ``gamma`` the algorithm's, as in the
    zoo), or None when ``normalize`` is false or absent."""
    normalize = hp.get("normalize", False)
    if normalize is False:
        return None
    kwargs: dict[str, Any] = {"norm_obs": True, "norm_reward": True}
    gamma = hp.get("gamma", _algo_parameters(algo)["gamma"].default)
    kwargs["gamma"] = float(gamma)
    if isinstance(normalize, dict):
        kwargs.update(normalize)
    return kwargs


# ----------------------------------------------------------------------------- env interface
def policy_env_kwargs(env_id: str, env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The env keywords that define a policy's interface — what ``env_kwargs.json`` beside a
    model holds (:func:`pih_gym.policies.policy_env_kwargs` reads it): the action mode and every
    action-scaling range (the action → K map), the observation flags and the agent rate, all from
    the resolved config, so a later change of a default cannot change a saved model's meaning.

    Task conditions (friction, randomisation, reward weights, episode length) are left out: the
    evaluation runs every policy under the same conditions. They are in ``config.yml``."""
    config = env_config(env_id, env_kwargs)
    action = dataclasses.asdict(config.action)
    kwargs: dict[str, Any] = {"action_mode": action.pop("mode")}
    if kwargs["action_mode"] != "residual":
        for key in RESIDUAL_INTERFACE_KEYS:
            action.pop(key)
    kwargs.update(action)
    for key in INTERFACE_TOP_KEYS:
        kwargs[key] = getattr(config, key)
    defaults = PegInHoleConfig()
    for key in OPTIONAL_INTERFACE_KEYS:
        value = getattr(config, key)
        if value != getattr(defaults, key):
            kwargs[key] = dataclasses.asdict(value) if dataclasses.is_dataclass(value) \
                else value
    if config.observe_force_budget:  # the nominal budget: an evaluation's default
        kwargs["force_budget_n"] = config.force_budget_n
    return _plain(kwargs)


def policy_interface(env_id: str, env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """What a trained model must match to run on an env: the env id and
    :func:`policy_env_kwargs` (which fix the action and observation spaces)."""
    return {"env_id": env_id, **policy_env_kwargs(env_id, env_kwargs)}


def interface_mismatch(trained: Mapping[str, Any], requested: Mapping[str, Any],
                       what: str) -> None:
    """``ValueError`` naming every differing interface entry with both values (the
    :data:`CONDITION_KEYS` are not compared)."""
    keys = [k for k in dict.fromkeys([*trained, *requested])
            if k not in CONDITION_KEYS and trained.get(k) != requested.get(k)]
    if not keys:
        return
    main = [k for k in ("env_id", "action_mode") if k not in keys] + keys

    def describe(side: Mapping[str, Any]) -> str:
        return ", ".join(f"{k}={side.get(k)!r}" for k in dict.fromkeys(main))

    raise ValueError(f"{what} was trained for {describe(trained)}; requested "
                     f"{describe(requested)} (differs in: {', '.join(keys)})")


# ----------------------------------------------------------------------------- run config
@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; written to ``RUN_DIR/config.yml``."""

    algo: str
    """``"ppo"`` or ``"sac"``."""
    env_id: str
    """One of :data:`pih_gym.envs.registry.ENV_IDS`."""
    hyperparams: dict[str, Any]
    """The YAML section after CLI overrides (raw YAML values; see :func:`algo_kwargs`)."""
    total_timesteps: int
    """Budget of the run in agent steps, counted from 0 (a resumed run trains the rest)."""
    n_envs: int = 1
    """Parallel training envs, in :attr:`layout`."""
    layout: str = "subproc-batched"
    """Where the training envs run (:data:`~pih_gym.training.envs.LAYOUTS`):
    ``subproc-batched`` (the default), a ``SubprocBatchedVecEnv`` with one worker per CPU (at
    most ``n_envs``), each stepping its envs on one batched loop; ``batched``, one
    ``BatchedPegInHoleVecEnv`` in the learner's process; ``subproc``, single monitored envs in
    ``SubprocVecEnv`` workers when ``n_envs`` > 1 (else ``DummyVecEnv``), the default before
    ``pih-gym bench --training`` measured the batched one at about twice its speed
    (``docs/training_throughput/``). Env ``i`` steps bit for bit the same in every layout and
    worker count (``tests/test_train_layouts.py``); a run's ``config.yml`` without the key
    (written before layouts existed) means ``subproc``."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """``gymnasium.make`` keywords of every training and evaluation env."""
    seed: int = 0
    """Model seed (plus the timestep count on a resume); the envs' seeds derive from it by
    :attr:`env_seeds` (:meth:`seeds`)."""
    hyperparams_file: str | None = None
    checkpoint_freq: int = 20_000
    """Agent steps between atomic checkpoints (taken at the next rollout start)."""
    keep_checkpoints: int = 2
    """Complete checkpoints kept (oldest deleted first); >= 1."""
    eval_freq: int = 20_000
    """Agent steps between evaluations on :attr:`eval_offsets_m` (0: no evaluation)."""
    eval_offsets_m: tuple[tuple[float, float], ...] = EVAL_OFFSETS_M
    """Hole position errors of the evaluation, one episode each [m]."""
    eval_n_envs: int = 1
    """Evaluation envs (the offsets are split among them)."""
    torch_threads: int = 1
    """``torch.set_num_threads`` of the learner (workers always use 1; docs/design.md)."""
    start_method: str = "forkserver"
    """Start method of the ``SubprocVecEnv`` workers (``forkserver`` or ``spawn``)."""
    env_seeds: str = "spawn"
    """How the training and evaluation envs are seeded, one of :data:`ENV_SEED_SCHEMES`:
    ``spawn`` (the default) gives every env of every training seed its own stream; ``offset``
    is the scheme of runs whose ``config.yml`` lacks the key (every shipped model), selected for
    a new run by the hyperparameter ``env_seeds: offset`` (sweep file) or ``--params
    env_seeds=offset``."""

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"algo must be one of {ALGOS}, got {self.algo!r}")
        if self.env_id not in ENV_IDS:
            raise ValueError(f"env must be one of {ENV_IDS}, got {self.env_id!r}")
        for name, low in (("total_timesteps", 1), ("n_envs", 1), ("checkpoint_freq", 1),
                          ("keep_checkpoints", 1), ("eval_freq", 0), ("eval_n_envs", 1),
                          ("torch_threads", 1), ("seed", 0)):
            integer_at_least(name, getattr(self, name), low)
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {self.layout!r}")
        if self.env_seeds not in ENV_SEED_SCHEMES:
            raise ValueError(f"env_seeds must be one of {ENV_SEED_SCHEMES}, "
                             f"got {self.env_seeds!r}")
        if ENV_SEEDS_KEY in self.hyperparams:
            raise ValueError(f"{ENV_SEEDS_KEY} is the field env_seeds, not a hyperparameter "
                             "(resolve_config moves it)")
        if self.start_method not in ("forkserver", "spawn"):
            raise ValueError(f"start_method must be 'forkserver' or 'spawn', "
                             f"got {self.start_method!r}")
        if self.eval_freq and not self.eval_offsets_m:
            raise ValueError("eval_offsets_m must not be empty when eval_freq > 0")
        for offset in self.eval_offsets_m:
            if len(offset) != 2 or not all(is_number(v) for v in offset):
                raise ValueError(f"eval_offsets_m entries must be (dx, dy) in metres, "
                                 f"got {offset!r}")
        if self.eval_freq and len(self.eval_offsets_m) % self.eval_n_envs:
            raise ValueError(f"the {len(self.eval_offsets_m)} evaluation offsets cannot be split "
                             f"evenly among eval_n_envs={self.eval_n_envs} envs")
        validate_hyperparams(self.algo, self.hyperparams, source="hyperparams")
        env_config(self.env_id, self.env_kwargs)  # unknown or invalid env keywords raise here
        self.initial_action()  # a design the action mode cannot express raises here

    def initial_action(self) -> Any:
        """The action a new policy's mean starts at (``hyperparams.initial_mean``), or None."""
        design = self.hyperparams.get(INITIAL_MEAN_KEY)
        return None if design is None else design_action(design, self.env_id, self.env_kwargs)

    # ---------------------------------------------------------------- derived
    @property
    def max_episode_steps(self) -> int:
        return env_config(self.env_id, self.env_kwargs).max_episode_steps

    def seeds(self, start_timesteps: int = 0) -> dict[str, Any]:
        """Seeds of an invocation that starts at ``start_timesteps``: the model's
        (``seed + start_timesteps``), then one reset seed per training env and per evaluation
        env, by :attr:`env_seeds` (:data:`ENV_SEED_SCHEMES`)."""
        base = self.seed + start_timesteps
        if self.env_seeds == "offset":
            train = [base + i for i in range(self.n_envs)]
            evaluation = [base + 1000 + i for i in range(self.eval_n_envs)]
        else:
            train, evaluation = spawned_env_seeds(self.seed, start_timesteps, self.n_envs,
                                                  self.eval_n_envs)
        return {"model": base, "train_envs": train, "eval_envs": evaluation}

    def interface(self) -> dict[str, Any]:
        return policy_interface(self.env_id, self.env_kwargs)

    def to_dict(self) -> dict[str, Any]:
        """``config.yml``: the fields, then derived entries (seeds, interface, full env config)
        that :meth:`from_dict` ignores."""
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        data["seeds"] = self.seeds()
        data["policy_interface"] = self.interface()
        data["env_config"] = dataclasses.asdict(env_config(self.env_id, self.env_kwargs))
        return _plain(data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        names = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in data.items() if k in names}
        values.setdefault("layout", "subproc")  # the only layout before the key existed
        values.setdefault("env_seeds", "offset")  # the only scheme before the key existed
        values["env_kwargs"] = {k: lists_to_tuples(v) for k, v in dict(values.get("env_kwargs") or
                                                               {}).items()}
        if "eval_offsets_m" in values:
            values["eval_offsets_m"] = tuple(tuple(float(x) for x in o)
                                             for o in values["eval_offsets_m"])
        return cls(**values)

    def to_yaml(self) -> str:
        import yaml

        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    @classmethod
    def load(cls, path: str | Path) -> TrainConfig:
        """From a ``config.yml`` (or the run directory holding it)."""
        path = Path(path)
        if path.is_dir():
            path = path / "config.yml"
        if not path.is_file():
            raise FileNotFoundError(f"no run config at {str(path)!r}")
        import yaml

        data = yaml.safe_load(path.read_text())
        if not isinstance(data, dict):
            raise ValueError(f"{path} is not a run config")
        return cls.from_dict(data)


def spawned_env_seeds(seed: int, start_timesteps: int, n_envs: int, eval_n_envs: int
                      ) -> tuple[list[int], list[int]]:
    """The ``spawn`` scheme's reset seeds (integers in [0, 2³²)): ``n_envs`` training envs,
    then ``eval_n_envs`` evaluation envs, each the first word of a child of
    ``SeedSequence([seed, start_timesteps]).spawn(n_envs + eval_n_envs)``, so training seeds
    (and the invocations of a resumed run) draw from their own streams."""
    import numpy as np

    children = np.random.SeedSequence([seed, start_timesteps]).spawn(n_envs + eval_n_envs)
    words = [int(child.generate_state(1)[0]) for child in children]
    return words[:n_envs], words[n_envs:]


def _plain(value: Any) -> Any:
    """JSON/YAML-safe copy: tuples → lists, numpy scalars/arrays → Python."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return value.tolist()
    return value


def resolve_config(algo: str, env_id: str, *, hyperparams_file: str | Path | None = None,
                   overrides: Mapping[str, Any] | None = None,
                   env_kwargs: Mapping[str, Any] | None = None,
                   n_envs: int | None = None, total_timesteps: int | None = None,
                   seed: int = 0, **run_options: Any) -> TrainConfig:
    """A :class:`TrainConfig` from the YAML section of ``env_id`` (the default file when
    ``hyperparams_file`` is None) with CLI overrides on top: ``overrides`` (hyperparameters),
    ``n_envs`` and ``total_timesteps`` (the zoo's ``n_envs`` / ``n_timesteps``)."""
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    path = Path(hyperparams_file) if hyperparams_file is not None else \
        default_hyperparams_path(algo)
    hp = load_hyperparams(path, algo, env_id)
    hp.update(copy.deepcopy(dict(overrides or {})))
    if n_envs is not None:
        hp["n_envs"] = n_envs
    if total_timesteps is not None:
        hp["n_timesteps"] = total_timesteps
    validate_hyperparams(algo, hp, source=f"{path} [{env_id}] with overrides")
    if "n_timesteps" not in hp:
        raise ValueError(f"{path} [{env_id}] has no n_timesteps; pass --total-timesteps")
    n = int(hp.get("n_envs", 1))
    options = dict(run_options)
    if ENV_SEEDS_KEY in hp:
        scheme = hp.pop(ENV_SEEDS_KEY)
        if options.setdefault("env_seeds", scheme) != scheme:
            raise ValueError(f"env_seeds given twice: {options['env_seeds']!r} and, in the "
                             f"hyperparameters, {scheme!r}")
    options.setdefault("eval_n_envs", min(n, 2))
    return TrainConfig(algo=algo, env_id=env_id, hyperparams=hp,
                       total_timesteps=int(hp["n_timesteps"]), n_envs=n,
                       env_kwargs=dict(env_kwargs or {}), seed=seed,
                       hyperparams_file=str(path.resolve()), **options)


def parse_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """``--params key=value`` (or rl-zoo3's ``key:value``) hyperparameter overrides, each value
    JSON when it parses (numbers, booleans, ``null``, lists, objects such as
    ``policy_kwargs={"net_arch": [64, 64]}``), else a string."""
    from pih_gym.cli import normalize_assignments

    return parse_assignments(normalize_assignments(items, "--params"), "--params")
