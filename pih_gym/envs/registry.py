"""The Gymnasium ids of the PegInHole envs, defined once: their variants, the peg → id map, the
registration and the one "env id + keywords → :class:`~pih_gym.envs.config.PegInHoleConfig`".

* ``pih_gym/PegInHole-v2`` — the paper's 20 mm peg, 40 µm clearance, on machined parts, under
  the readings of the paper's experiment (:data:`EXPERIMENT_READINGS`,
  ``docs/fidelity/readings.md``): the search press :data:`V2_COMMAND_DEPTH_M` (fitted on this
  peg), an insertion phase after the drop-in and the design's δ_set = 5√2 mm. The default of
  the CLI, evaluation, training and sweeps;
* ``pih_gym/PegInHole30-v2`` — the 30 mm peg under the same readings (held out of the fit);
* ``pih_gym/PegInHole-v1``, ``pih_gym/PegInHole30-v1`` — the two pegs on machined parts
  (:data:`MACHINED_PARTS`, ``docs/fidelity/parts.md``) under v0's one reading of each
  experiment quantity (ΔL 20 mm, no insertion phase, δ_set 5 mm), kept bit for bit. The 30 mm
  peg's clearance, 420 µm, follows from the diameter (an override of ``peg_diameter_m``
  without ``clearance_m`` takes the paper's clearance of that peg,
  :data:`pih_gym.envs.config.PAPER_CLEARANCES_M`);
* ``pih_gym/PegInHole-v0``, ``pih_gym/PegInHole30-v0`` — the same pegs on the idealised parts of
  ``docs/fidelity/diagnosis.md`` (the config's defaults), kept bit for bit: every figure and
  model made before v1 reproduces on them.

The horizon of an episode is the config's ``max_episode_s``: the env truncates itself at
``config.max_episode_steps``, so ``gymnasium.make(id, max_episode_s=60)`` runs 60 s and
``env.spec.max_episode_steps`` is the config's; ``gymnasium.make(env.spec)`` adds one
``TimeLimit`` of that same count (never a second). A ``max_episode_steps`` passed to
``gymnasium.make`` adds Gymnasium's own ``TimeLimit``: it can shorten an episode, never
lengthen it past ``max_episode_s``.

``gymnasium.make_vec(id, n, **kwargs)`` gives the batched env
(:class:`~pih_gym.envs.vector.BatchedPegInHole`, :func:`make_batched`), not Gymnasium's generic
``SyncVectorEnv``; ``vectorization_mode="sync"`` or ``"async"`` still asks for those.

Importing this module is cheap (no MuJoCo): the env is imported when the first one is made.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import gymnasium as gym

    from pih_gym.envs.config import PegInHoleConfig

#: The machined parts of the v1 envs (``docs/fidelity/parts.md``, each value with its source):
#: a turned face on a ground plate carried by pads over the whole face with the rough-surface
#: contact, 0.2 mm edge breaks on the peg and the hole, a lathe-faced dish whose depth is drawn
#: per episode, and a peg-to-plate misalignment drawn per episode (0.5 mrad per axis).
MACHINED_PARTS: Mapping[str, Any] = MappingProxyType({
    "face_pads": "disc",
    "pad_radius_m": 2.5e-4,
    "face_finish": "turned",
    "plate_finish": "ground",
    "peg_edge_break_m": 2e-4,
    "chamfer_m": 2e-4,
    "face_form": "dish",
    "hole_tilt_std_rad": 5e-4,
})
#: The largest dish a lathe's facing leaves in tolerance: 0.02 mm per 300 mm of diameter
#: (``parts.md`` [R5]), the upper end of the per-episode depth [m] of each peg.
MAX_DISH_DEPTH_M: Mapping[int, float] = MappingProxyType({20: 0.02e-3 * 20 / 300,
                                                          30: 0.02e-3 * 30 / 300})

#: The readings of the paper's experiment that v2 takes on top of v1's parts
#: (``docs/fidelity/readings.md``, pre-registered with their sources): an insertion phase that
#: commands 20 mm below the surface once the peg has dropped in, the design's δ_set as the
#: grid's largest possible error 5√2 mm (the analytic and symmetric baselines and the
#: residual's design), and a force/rotation action range that holds every reading's design.
#: The search press ΔL (``command_depth_m``) is v2's one calibrated reading, set beside these.
EXPERIMENT_READINGS: Mapping[str, Any] = MappingProxyType({
    "insertion_depth_m": 0.020,
    "design_delta_set_m": 0.005 * math.sqrt(2.0),
    "action.residual_delta_set_m": 0.005 * math.sqrt(2.0),
    "action.coupling_range": 20000.0,
})

#: v2's search press ΔL [m] below the believed surface: the candidate of
#: ``docs/fidelity/readings.md`` with the most insertions of the analytic design on the 20 mm
#: peg's paper grid (``docs/fidelity/readings_map/fit.json``), the 30 mm peg held out.
V2_COMMAND_DEPTH_M = 0.030
#: Everything v2 sets on top of v1's parts: :data:`EXPERIMENT_READINGS` and the fitted ΔL.
V2_READINGS: Mapping[str, Any] = MappingProxyType({
    **EXPERIMENT_READINGS, "command_depth_m": V2_COMMAND_DEPTH_M})

#: Keyword overrides of each registered id on top of :class:`PegInHoleConfig`'s defaults.
ENV_VARIANTS: Mapping[str, Mapping[str, Any]] = MappingProxyType({
    "pih_gym/PegInHole-v0": MappingProxyType({}),
    "pih_gym/PegInHole30-v0": MappingProxyType({"peg_diameter_m": 0.030}),
    "pih_gym/PegInHole-v1": MappingProxyType({
        **MACHINED_PARTS, "face_form_depth_range_m": (0.0, MAX_DISH_DEPTH_M[20])}),
    "pih_gym/PegInHole30-v1": MappingProxyType({
        "peg_diameter_m": 0.030, **MACHINED_PARTS,
        "face_form_depth_range_m": (0.0, MAX_DISH_DEPTH_M[30])}),
    "pih_gym/PegInHole-v2": MappingProxyType({
        **MACHINED_PARTS, "face_form_depth_range_m": (0.0, MAX_DISH_DEPTH_M[20]),
        **V2_READINGS}),
    "pih_gym/PegInHole30-v2": MappingProxyType({
        "peg_diameter_m": 0.030, **MACHINED_PARTS,
        "face_form_depth_range_m": (0.0, MAX_DISH_DEPTH_M[30]), **V2_READINGS}),
})
#: The registered ids, in the order of :data:`ENV_VARIANTS`.
ENV_IDS: tuple[str, ...] = tuple(ENV_VARIANTS)
#: The env versions: 0, the idealised parts (``docs/fidelity/diagnosis.md``); 1, the machined
#: parts (``docs/fidelity/parts.md``); 2, the machined parts under the readings of the paper's
#: experiment (``docs/fidelity/readings.md``, the default from v2 on).
ENV_VERSIONS: tuple[int, ...] = (0, 1, 2)
#: The version the CLI, evaluation, training and sweeps use unless told otherwise.
DEFAULT_ENV_VERSION = 2
#: (peg diameter [mm], version) → the id of its env.
VERSIONED_PEG_ENV_IDS: Mapping[tuple[int, int], str] = MappingProxyType({
    (20, 0): "pih_gym/PegInHole-v0", (30, 0): "pih_gym/PegInHole30-v0",
    (20, 1): "pih_gym/PegInHole-v1", (30, 1): "pih_gym/PegInHole30-v1",
    (20, 2): "pih_gym/PegInHole-v2", (30, 2): "pih_gym/PegInHole30-v2"})
#: Peg diameter [mm] → the id of its env at :data:`DEFAULT_ENV_VERSION` (the paper's two pegs).
PEG_ENV_IDS: Mapping[int, str] = MappingProxyType({
    peg: env_id for (peg, version), env_id in VERSIONED_PEG_ENV_IDS.items()
    if version == DEFAULT_ENV_VERSION})
#: What Gymnasium loads to make one of :data:`ENV_IDS` (:data:`make_peg_in_hole`).
ENTRY_POINT = "pih_gym.envs.registry:make_peg_in_hole"


def _check_env_id(env_id: str) -> None:
    if env_id not in ENV_VARIANTS:
        raise ValueError(f"env must be one of {ENV_IDS}, got {env_id!r}")


def env_config(env_id: str, env_kwargs: Mapping[str, Any] | None = None) -> PegInHoleConfig:
    """The resolved config of ``gymnasium.make(env_id, **env_kwargs)``: the id's variant, then
    ``env_kwargs`` on top (:meth:`PegInHoleConfig.from_kwargs`). ``ValueError`` for an unknown
    id (listing the ids) or a bad override."""
    from pih_gym.envs.config import PegInHoleConfig

    _check_env_id(env_id)
    # The variant first, the keywords on top: a keyword may name a variant's field in any
    # spelling (flat or qualified).
    config = PegInHoleConfig.from_kwargs(**ENV_VARIANTS[env_id])
    return config.with_overrides(**dict(env_kwargs or {})) if env_kwargs else config


def env_id_for_peg(peg_mm: int, version: int | None = None) -> str:
    """The env id of a peg diameter [mm] (20 or 30) at ``version`` (0, 1 or 2; None:
    :data:`DEFAULT_ENV_VERSION`); ``ValueError`` listing the known pegs or versions."""
    if isinstance(peg_mm, bool) or peg_mm not in PEG_ENV_IDS:
        raise ValueError(f"peg must be one of {sorted(PEG_ENV_IDS)} (mm), got {peg_mm!r}")
    version = DEFAULT_ENV_VERSION if version is None else version
    if isinstance(version, bool) or version not in ENV_VERSIONS:
        raise ValueError(f"env version must be one of {ENV_VERSIONS}, got {version!r}")
    return VERSIONED_PEG_ENV_IDS[(peg_mm, version)]


def peg_for_env_id(env_id: str) -> int:
    """The peg diameter [mm] of an env id (the inverse of :func:`env_id_for_peg`);
    ``ValueError`` listing the ids that have a peg."""
    for (peg, _), known in VERSIONED_PEG_ENV_IDS.items():
        if known == env_id:
            return peg
    raise ValueError(f"env must be one of {tuple(VERSIONED_PEG_ENV_IDS.values())}, got "
                     f"{env_id!r}")


def version_of_env_id(env_id: str) -> int:
    """The version of a registered env id (``...-v1`` → 1); ``ValueError`` for another id."""
    _check_env_id(env_id)
    return int(env_id.rsplit("-v", 1)[1])


class TimeLimitedPegInHole:
    """The registered entry point: ``PegInHoleEnv(**kwargs)``, which truncates itself at its
    own config's ``max_episode_steps``; ``env.spec.max_episode_steps`` is that horizon
    (:attr:`PegInHoleEnv.spec`), whatever ``max_episode_s`` or ``control_steps_per_action``
    it was made with. (Registering a fixed ``max_episode_steps`` would cut a longer episode
    short; wrapping a ``TimeLimit`` here would stack a second one under the ``TimeLimit`` that
    ``gymnasium.make(env.spec)`` adds.)"""

    @property
    def metadata(self) -> dict[str, Any]:
        """The env's metadata (``gymnasium.make`` reads the render modes here)."""
        from pih_gym.envs.peg_in_hole import PegInHoleEnv

        return PegInHoleEnv.metadata

    def __call__(self, **kwargs: Any) -> gym.Env:
        from pih_gym.envs.peg_in_hole import PegInHoleEnv

        return PegInHoleEnv(**kwargs)


#: The callable :data:`ENTRY_POINT` names.
make_peg_in_hole = TimeLimitedPegInHole()

#: What ``gymnasium.make_vec`` loads for every id: the batched env (:func:`make_batched`).
VECTOR_ENTRY_POINT = "pih_gym.envs.registry:make_batched"


def make_batched(num_envs: int = 1, *, max_episode_steps: int | None = None,
                 **kwargs: Any) -> gym.vector.VectorEnv:
    """``gymnasium.make_vec(id, num_envs, **kwargs)``: a
    :class:`~pih_gym.envs.vector.BatchedPegInHole` of ``num_envs`` envs on one batched loop
    (bit for bit the envs ``gymnasium.make(id, **kwargs)`` would give, seeds ``seed + i``).
    ``max_episode_steps`` (which ``make_vec`` passes from a spec) may shorten the horizon,
    never lengthen it, as the ``TimeLimit`` of ``gymnasium.make`` does."""
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.envs.vector import BatchedPegInHole

    render = {key: kwargs.pop(key) for key in RENDER_KWARGS if key in kwargs}
    config = PegInHoleConfig.from_kwargs(**kwargs)
    if max_episode_steps is not None:
        if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, int) \
                or max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be an integer >= 1, got "
                             f"{max_episode_steps!r}")
        if max_episode_steps < config.max_episode_steps:
            config = config.with_overrides(
                max_episode_s=max_episode_steps * config.agent_period_s)
    return BatchedPegInHole(num_envs, config, **render)


#: ``gymnasium.make`` keywords that choose the images, not the config.
RENDER_KWARGS = ("render_mode", "width", "height", "camera_name")


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (idempotent), each with the batched vector entry
    point. No fixed ``max_episode_steps``: each env truncates at its config's horizon
    (module docstring)."""
    import gymnasium as gym

    for env_id, kwargs in ENV_VARIANTS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs),
                         vector_entry_point=VECTOR_ENTRY_POINT)
