"""Configuration of the PegInHole environment (frozen dataclasses, validated on construction)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from pih_gym import stiffness as st
from pih_gym.config import ControllerConfig, SceneConfig, SensorConfig, substeps_per_tick
from pih_gym.envs.actions import ActionScaling
from pih_gym.overrides import ConfigTree, Overrides, apply_overrides, resolve_overrides
from pih_gym.sim.face import MAX_FORM_DEPTH_M
from pih_gym.validation import (
    integer_at_least,
    non_negative,
    ordered_pair,
    positive,
    true_or_false,
)


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the reward terms; each term is also returned as ``info["reward_<term>"]``.

    ``progress`` and ``success`` use the true hole position (privileged); ``force`` and
    ``time`` use only what the robot measures.
    """

    progress: float = 100.0
    """Per metre of decrease of the distance-to-goal ``lateral error + max(0, d* − depth)``."""
    success: float = 10.0
    """Once, when the insertion depth reaches the success depth."""
    force: float = 0.01
    """Per newton by which the peak tip force of the step exceeds ``force_threshold_n``."""
    force_threshold_n: float = 30.0
    """The step-peak tip force above which the ``force`` term charges [N]."""
    time: float = 0.01
    """Per agent step (a constant cost of time)."""
    failure: float = 10.0
    """Once, when the episode ends in failure (force limit, divergence, tip lost). Without it
    ending an episode early is a way out of the time and force costs: PPO trained without it
    learned to fail within ~1.6 s (training/README.md)."""
    budget: float = 20.0
    """Times the growth, in the step, of the episode's peak measured tip force beyond the force
    budget F_max (``PegInHoleConfig.force_budget_n``), relative to F_max and bounded by
    ``budget_excess_cap`` (``budget_excess_shape``): an episode pays
    ``budget × min(cap, (peak − F_max) / F_max)`` by default in all
    for its highest peak, at the steps that raise it. Not per step, and bounded: a cost that
    can grow with the time spent in contact, or with an impact the policy cannot foresee,
    makes leaving the hole (a failure) cheaper than trying (``docs/learned/offdiag_budget``).
    An episode 10 % over its budget pays 2; 0 without a budget."""
    budget_excess_cap: float = 1.0
    """The bound on the relative excess the budget term charges: at most ``budget × cap`` per
    episode (20 at twice the budget with ``"capped"``). Keep it below ``failure``'s weight
    over ``budget`` where leaving the hole must never pay."""
    over_budget: float = 0.0
    """Per agent step whose measured peak exceeds the force budget: this × the step's charged
    relative excess (``budget_excess_shape`` of (step peak − F_max) / F_max), the episode's
    total bounded by ``over_budget_bound``. The ``budget`` term charges only the episode's
    highest peak, so after one hard impact further ones are free: a policy trained with it
    alone learned to hop the peg across the surface, every landing an impact
    (``docs/learned/offdiag_gentle``). 0: off."""
    over_budget_bound: float = 25.0
    """The most the ``over_budget`` term charges in one episode (reward units). With
    ``budget × budget_excess_cap`` and the time cost it must stay below ``failure`` where
    leaving the hole must never pay."""
    slide: float = 0.0
    """Per metre the tip slides laterally in contact beyond ``slide_speed_m_s`` (what the
    robot knows: the tip position from the measured joints, in contact when the step's peak
    measured force exceeds ``slide_contact_force_n``): a step that moves the tip Δ in the
    horizontal plane pays ``slide × max(0, Δ − slide_speed_m_s × dt)``, the episode's total
    bounded by ``slide_bound``. The budget terms charge an impact after it happened; the
    learned policies' worst impacts come as they cross the hole fast
    (``docs/learned/offdiag_gentle``), and this charges the speed itself. 0: off."""
    slide_speed_m_s: float = 0.010
    """The lateral speed in contact [m/s] the ``slide`` term allows without cost. Over the
    paper grid the analytic design's travel beyond 10 mm/s is a third of a learned policy's;
    beyond 5 mm/s its long slides cost as much as the policy's fast ones
    (``training/sweeps/ppo_offdiag_slide.yaml``)."""
    slide_contact_force_n: float = 5.0
    """A step counts as in contact for the ``slide`` term when its peak measured tip force
    exceeds this [N] (the sensor's noise is 0.05 N)."""
    slide_bound: float = 25.0
    """The most the ``slide`` term charges in one episode (reward units); with the other
    bounded costs it must stay below ``failure`` where leaving the hole must never pay."""
    force_convex: float = 0.0
    """Per agent step, this × ((peak − F₀)⁺ / F₀)^``force_convex_power``, with peak the
    step's measured peak tip force and F₀ ``force_convex_scale_n`` (None: the episode's force
    budget). Uncapped and convex: a 600 N impact costs four times a 300 N one's excess squared
    — meant for fixed-horizon episodes (``end_on_failure=False``), where a failure is no way
    out of it (:func:`pih_gym.envs.terms.convex_force_cost`). 0: off."""
    force_convex_scale_n: float | None = None
    """F₀ of ``force_convex`` [N]; None: the episode's force budget F_max (then the env needs
    ``force_budget_n``)."""
    force_convex_power: float = 2.0
    """The exponent of ``force_convex`` (≥ 1: convex)."""
    budget_excess_shape: str = "capped"
    """How the relative excess e = (peak − F_max) / F_max is charged, both bounded by
    ``budget_excess_cap`` c: ``"capped"``, min(c, e): every peak beyond F_max × (1 + c) costs
    the same, so a 2 kN impact is no worse than a 300 N one at F_max = 150 N;
    ``"saturating"``, c·e / (c + e): the same slope at F_max, half the bound at e = c, and
    still growing beyond it (c = 1: 0.5 at twice the budget, 0.75 at four times, 0.91 at 11
    times)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name not in ("budget_excess_shape", "force_convex_scale_n"):
                non_negative(f.name, getattr(self, f.name))
        if self.force_convex_scale_n is not None:
            positive("force_convex_scale_n", self.force_convex_scale_n)
        if not self.force_convex_power >= 1.0:
            raise ValueError(f"reward.force_convex_power must be >= 1 (convex), got "
                             f"{self.force_convex_power!r}")
        if self.budget_excess_shape not in BUDGET_EXCESS_SHAPES:
            raise ValueError(f"reward.budget_excess_shape must be one of "
                             f"{', '.join(BUDGET_EXCESS_SHAPES)}, got "
                             f"{self.budget_excess_shape!r}")

    def budget_charge(self, excess: float) -> float:
        """The charged relative excess for a relative excess ``excess`` ≥ 0 (see
        ``budget_excess_shape``); the budget term pays ``budget`` times its growth."""
        cap = self.budget_excess_cap
        if self.budget_excess_shape == "capped":
            return min(excess, cap)
        return cap * excess / (cap + excess) if cap > 0 else 0.0


BUDGET_EXCESS_SHAPES = ("capped", "saturating")


#: The largest per-episode misalignment spread (``hole_tilt_std_rad``) [rad].
MAX_TILT_STD_RAD = 0.02


@dataclass(frozen=True)
class RandomizationConfig:
    """Per-episode randomisation, drawn from the env's seeded RNG (all off by default but the
    hole position error, which is the paper's task)."""

    hole_offset_half_range_m: float = 0.005
    """Hole position error uniform in ±this square in x and y [m] (paper: ±5 mm)."""
    friction_range: tuple[float, float] | None = None
    """μ uniform in this range; None: the scene's friction."""
    clearance_range_m: tuple[float, float] | None = None
    """Diametral clearance uniform in this range (a part tolerance) [m]; None: the scene's. The
    plant is rebuilt for each new clearance (~25 ms)."""
    hole_tilt_std_rad: float = 0.0
    """Standard deviation of the hole tilt about x and y [rad]."""
    force_noise_std_n: float | None = None
    """Overrides the sensor's force noise; torque noise is this × 0.02 m."""
    bias_std_n: float = 0.0
    """Per-episode sensor force bias, normal with this std [N] (torque bias × 0.02 m)."""
    face_form_depth_range_m: tuple[float, float] | None = None
    """Depth of the face's dome or dish (``scene.face_form``) uniform in this range per episode
    [m] (a fresh part each episode; ``docs/fidelity/parts.md``: a lathe's facing leaves a dish
    of up to 0.02 mm per 300 mm of diameter); None: the scene's ``face_form_depth_m``."""
    force_budget_range_n: tuple[float, float] | None = None
    """Per-episode force budget F_max uniform in this range [N] (drawn after every other
    randomisation, so the others' draws do not change); None: ``force_budget_n``. With
    ``observe_force_budget``, one policy learns to serve every budget in the range."""

    def __post_init__(self) -> None:
        non_negative("hole_offset_half_range_m", self.hole_offset_half_range_m)
        non_negative("hole_tilt_std_rad", self.hole_tilt_std_rad)
        if self.hole_tilt_std_rad > MAX_TILT_STD_RAD:
            raise ValueError(f"hole_tilt_std_rad={self.hole_tilt_std_rad!r} exceeds "
                             f"{MAX_TILT_STD_RAD} rad (a misalignment, not a tilted plate)")
        non_negative("bias_std_n", self.bias_std_n)
        if self.force_noise_std_n is not None:
            non_negative("force_noise_std_n", self.force_noise_std_n)
        if self.clearance_range_m is not None:
            ordered_pair("clearance_range_m", self.clearance_range_m)
        if self.friction_range is not None:
            ordered_pair("friction_range", self.friction_range)
        if self.face_form_depth_range_m is not None:
            ordered_pair("face_form_depth_range_m", self.face_form_depth_range_m)
        if self.force_budget_range_n is not None:
            ordered_pair("force_budget_range_n", self.force_budget_range_n)
            positive("force_budget_range_n", self.force_budget_range_n[0])


@dataclass(frozen=True)
class StiffnessFilterConfig:
    """A filter on K inside the 1 kHz loop (:mod:`pih_gym.control.stiffness_law`), off by
    default: the K an action sets is then the agent's *target*, and the applied K follows it
    tick by tick. Without it K jumps every agent step (50 ms), and a non-symmetric K switched
    that fast can do circulatory work on the peg."""

    k_time_constant_s: float = 0.0
    """Time constant τ [s] of a first-order filter of every entry of K towards the target
    (gain 1 − exp(−Ts/τ) per tick); 0: none."""
    k_max_rate_per_s: float | None = None
    """The largest rate of change of each entry, in its action range per second (a coupling
    entry of range ±5000 N/rad at 2 /s moves at most 10 N/rad per 1 ms tick); None: none."""

    def __post_init__(self) -> None:
        non_negative("stiffness_filter.k_time_constant_s", self.k_time_constant_s)
        if self.k_max_rate_per_s is not None:
            positive("stiffness_filter.k_max_rate_per_s", self.k_max_rate_per_s)

    @property
    def active(self) -> bool:
        return self.k_time_constant_s > 0.0 or self.k_max_rate_per_s is not None


@dataclass(frozen=True)
class StiffnessScheduleConfig:
    """The entry schedule in the 1 kHz loop (:mod:`pih_gym.control.stiffness_law`), off by
    default: the scheduled entries of the K set are multiplied by
    ``s = clip(l_set / l̂, l_set / r, schedule_scale_max)``, with l̂ = ``|τ_xy| / f_z`` the contact's
    lever measured by the controller in contact (f_z ≥ ``schedule_contact_force_n``; held out
    of contact) and ``l_set = l(schedule_delta_set_m)`` the centre-of-pressure distance the
    analytic design is made for (:func:`pih_gym.stiffness.scheduled_scale`). The policy
    ``analytic:scheduled`` is the paper's design with it."""

    scheduled: bool = False
    """Whether the 1 kHz entry schedule runs (False: K is the agent's, unscheduled)."""
    schedule_delta_set_m: float | None = None
    """δ_set [m] whose lever l(δ_set) the schedule holds the push to (the design's own); None:
    the env's ``design_delta_set_m`` (5 mm on v0 and v1, 5√2 mm on v2)."""
    schedule_entries: tuple[str, ...] = ("k_x_ry", "k_y_rx")
    """The entries scaled (:data:`pih_gym.stiffness.ENTRY_NAMES`): the paper's two cross terms."""
    schedule_contact_force_n: float = 2.0
    """Measured f_z [N] from which the lever is estimated (the sensor's noise is 0.05 N; the
    approach presses with ~10 N)."""
    schedule_scale_max: float = 1.0
    """The largest scale: 1 never makes the cross terms stronger than the K set (at errors
    beyond δ_set the lever is shorter than l_set and s would exceed 1)."""
    schedule_lever_m: float | None = None
    """l_set [m]; None: the theory's l(``schedule_delta_set_m``) (uniform pressure on the face
    left on the plate, :func:`pih_gym.stiffness.centre_of_pressure_distance`). Give the lever
    the controller measures at the design's error to hold the push at the simulated contact's
    (``docs/learned/scheduled/``: the modelled face rests on its pad ring)."""

    def __post_init__(self) -> None:
        true_or_false("stiffness_schedule.scheduled", self.scheduled)
        if self.schedule_delta_set_m is not None:
            positive("stiffness_schedule.schedule_delta_set_m", self.schedule_delta_set_m)
        positive("stiffness_schedule.schedule_contact_force_n", self.schedule_contact_force_n)
        positive("stiffness_schedule.schedule_scale_max", self.schedule_scale_max)
        if self.schedule_lever_m is not None:
            positive("stiffness_schedule.schedule_lever_m", self.schedule_lever_m)
        entries = self.schedule_entries
        if isinstance(entries, str) or not entries:
            raise ValueError(f"stiffness_schedule.schedule_entries must be a non-empty list of "
                             f"entry names, got {entries!r}")
        for name in entries:
            st.entry_index(name)
        if len(set(entries)) != len(entries):
            raise ValueError(f"stiffness_schedule.schedule_entries names an entry twice: "
                             f"{entries!r}")


INSERTION_STIFFNESS = ("policy", "diagonal")
"""The values of :attr:`PegInHoleConfig.insertion_stiffness`."""

OBSERVATION_OPTIONS = ("observe_step_wrench", "observe_previous_action")
"""Boolean observation flags for what the agent step measured and did (beside
``frame_stack``); each appends what its field's docstring says."""


@dataclass(frozen=True)
class PegInHoleConfig:
    """Everything a PegInHole episode depends on. Defaults: the paper's 20 mm peg, 40 µm
    clearance, ±5 mm position error, diagonal [500 500 500 50 50 50], ΔL = 20 mm."""

    scene: SceneConfig = field(default_factory=lambda: SceneConfig(friction=0.1))
    """Physical scene; friction 0.1 by default (the paper gives no value for its experiment;
    its design assumes μ = 0 and its simulation used 0.4)."""
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    sensor: SensorConfig = field(
        default_factory=lambda: SensorConfig(force_noise_std_n=0.05, torque_noise_std_nm=0.002)
    )
    """Wrist sensor: white noise of 0.05 N and 0.002 N·m per channel (a small 6-axis sensor's
    resolution), so repeated trials at one location differ, as on a real robot."""
    action: ActionScaling = field(default_factory=ActionScaling)
    reward: RewardConfig = field(default_factory=RewardConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    control_steps_per_action: int = 50
    """Controller ticks per agent step: 50 × 1 ms → the agent acts at 20 Hz."""
    max_episode_s: float = 15.0
    """Time limit of an episode [s] (truncation). The command reaches ΔL after 4.4 s; the
    paper's insertions took tens of seconds on the real robot."""
    command_depth_m: float = 0.020
    """ΔL: the vertical command goes this far below the (nominal) plate surface [m]."""
    start_height_m: float = 0.002
    """Tip height above the surface at reset [m]."""
    approach_speed_m_s: float = 0.005
    """Speed of the vertical command [m/s]. At 10 mm/s the first impact (~100 N for a few ms)
    kicks the 1 kg admittance mass off the plate; 5 mm/s lands within ~15 N."""
    success_depth_m: float = 0.010
    """Insertion depth (tip below the true hole's surface, inside the hole) counted a success."""
    insertion_depth_m: float | None = None
    """The insertion phase's command depth below the believed (nominal) surface [m]: once the
    peg has dropped in (``drop_in_depth_m``), the command goes on down from where it is, at
    the approach speed, to this depth (never shallower than ``command_depth_m``), so that the
    search press ΔL no longer decides how deep the peg is driven. None (v0, v1): one command,
    ``command_depth_m``, for both phases. v2: 0.020, the paper's "maximum command depth"
    (``docs/fidelity/readings.md``). Must exceed ``success_depth_m``."""
    drop_in_depth_m: float = 0.001
    """With an insertion phase: the drop-in is detected when the tip measured by the encoders
    (the controller's forward kinematics) is this far below the believed surface [m], checked
    after every agent step. Default 1 mm: above any search-phase dip (edge breaks 0.2 mm, tilt),
    below the success depth."""
    insertion_stiffness: str = "policy"
    """K in the insertion phase: ``"policy"`` (the action's K throughout, as in the paper's
    experiment: one matrix) or ``"diagonal"`` (after the drop-in only the action's diagonal:
    no cross term pushes the peg against the hole's wall). Needs ``insertion_depth_m``."""
    design_delta_set_m: float = 0.005
    """δ_set [m] of the env's analytic design: the ``analytic`` and ``symmetric`` baselines and
    ``analytic:scheduled`` build on it unless their name gives ``delta_set_mm``. v0, v1:
    5 mm (the per-axis error); v2: 5√2 mm, the grid's "maximum possible error"
    (``docs/fidelity/readings.md``). Range (0, r + R)."""
    max_force_n: float = 100.0
    """Safety limit [N]: the episode fails when the measured tip force, averaged over one agent
    step, exceeds it (impacts of a few ms are reported in ``info["max_force_n"]``)."""
    lost_distance_m: float = 0.025
    """Failure when the tip is this far laterally from the true hole axis [m]."""
    hunting_force_error_n: float = 5.0
    """Force error assumed for the hunting width in ``info`` (paper Sec. II-E) [N]."""
    observe_velocity: bool = False
    """Append the tip twist (6) to the observation."""
    observe_stiffness: bool = False
    """Append the current K (21 upper-triangular entries, scaled) to the observation."""
    force_budget_n: float | None = None
    """Force budget F_max [N]: the peak measured tip force (over an agent step's ticks, impacts
    included) the policy should stay under. Raising the episode's peak above it costs the
    ``budget`` reward term; a step whose peak is above it is counted in
    ``info["over_budget_steps"]``, and with ``stop_over_budget`` ends the episode as a
    failure. None: no budget. Unlike ``max_force_n`` (the safety limit on the step's mean
    force, which stays) it is a task condition: ``reset(options={"force_budget_n": …})`` sets
    it for one episode, ``randomization.force_budget_range_n`` draws it."""
    stop_over_budget: bool = False
    """End the episode as a failure when a step's peak force exceeds the budget (a real cell's
    protective stop), besides the ``budget`` reward term."""
    observe_force_budget: bool = False
    """Append the episode's force budget F_max / 100 N to the observation (last entry), so that
    one policy can serve several budgets (the force-threshold conditioning of FORGE, Noseworthy
    et al. 2024); needs ``force_budget_n``."""
    observe_step_wrench: bool = False
    """Append the wrench over the agent step's ticks: its mean (6) and, per component, the value
    of largest magnitude (6), scaled as the wrench. The wrench entries 0–5 are the last tick's
    only; the reward charges the step's peak."""
    observe_previous_action: bool = False
    """Append the previous agent step's action, clipped to [-1, 1] (zeros after a reset)."""
    frame_stack: int = 1
    """Observe the last ``frame_stack`` observations (each as the flags above make it),
    oldest first; after a reset every frame is the reset's."""
    end_on_failure: bool = True
    """End the episode on a failure (force limit, tip lost; see the env's docstring). False:
    fixed-horizon episodes, a failure is charged once (``reward.failure``) and the episode
    goes on to success or the time limit (a physics divergence still ends it), so leaving the
    hole is no way out of the force costs and they need no cap (``reward.force_convex``)."""
    stiffness_filter: StiffnessFilterConfig = field(default_factory=StiffnessFilterConfig)
    stiffness_schedule: StiffnessScheduleConfig = field(default_factory=StiffnessScheduleConfig)

    def __post_init__(self) -> None:
        integer_at_least("control_steps_per_action", self.control_steps_per_action, 1)
        substeps_per_tick(self.scene.timestep_s, self.controller.sampling_time_s)
        for name in ("max_episode_s", "command_depth_m", "start_height_m", "approach_speed_m_s",
                     "success_depth_m", "max_force_n", "lost_distance_m"):
            positive(name, getattr(self, name))
        non_negative("hunting_force_error_n", self.hunting_force_error_n)
        positive("drop_in_depth_m", self.drop_in_depth_m)
        positive("design_delta_set_m", self.design_delta_set_m)
        if self.insertion_stiffness not in INSERTION_STIFFNESS:
            raise ValueError(f"insertion_stiffness must be one of {INSERTION_STIFFNESS}, got "
                             f"{self.insertion_stiffness!r}")
        if self.insertion_depth_m is not None:
            positive("insertion_depth_m", self.insertion_depth_m)
            if not self.insertion_depth_m > self.success_depth_m:
                raise ValueError(f"insertion_depth_m={self.insertion_depth_m!r} must exceed "
                                 f"success_depth_m={self.success_depth_m!r}: the insertion "
                                 "command must drive the peg past the success depth")
            if not self.drop_in_depth_m < self.success_depth_m:
                raise ValueError(f"drop_in_depth_m={self.drop_in_depth_m!r} must be below "
                                 f"success_depth_m={self.success_depth_m!r}")
        elif self.insertion_stiffness != "policy":
            raise ValueError(f"insertion_stiffness={self.insertion_stiffness!r} needs an "
                             "insertion phase: set insertion_depth_m")
        if self.success_depth_m >= self.scene.hole_depth_m:
            raise ValueError(f"success_depth_m={self.success_depth_m} must be smaller than "
                             f"hole_depth_m={self.scene.hole_depth_m}")
        for name in ("observe_velocity", "observe_stiffness", "stop_over_budget",
                     "observe_force_budget", *OBSERVATION_OPTIONS, "end_on_failure"):
            true_or_false(name, getattr(self, name))
        integer_at_least("frame_stack", self.frame_stack, 1)
        if self.reward.force_convex > 0 and self.reward.force_convex_scale_n is None \
                and self.force_budget_n is None:
            raise ValueError("reward.force_convex > 0 with force_convex_scale_n=None charges "
                             "the excess over the force budget: set force_budget_n, or "
                             "reward.force_convex_scale_n")
        if self.action.mode == "residual":
            object.__setattr__(self, "action", self.action.with_residual_base(
                st.analytic_design_for_peg(self.action.residual_delta_set_m,
                                           self.scene.peg_radius_m, self.scene.hole_radius_m,
                                           self.command_depth_m, self.action.diagonal)))
        if self.force_budget_n is not None:
            positive("force_budget_n", self.force_budget_n)
        else:
            uses = [name for name, used in (
                ("observe_force_budget", self.observe_force_budget),
                ("stop_over_budget", self.stop_over_budget),
                ("randomization.force_budget_range_n",
                 self.randomization.force_budget_range_n is not None)) if used]
            if uses:
                raise ValueError(f"{', '.join(uses)} needs a force budget: set force_budget_n "
                                 f"(the nominal F_max [N], which an evaluation uses)")
        if self.randomization.face_form_depth_range_m is not None:
            if self.scene.face_form == "flat":
                raise ValueError("randomization.face_form_depth_range_m needs scene.face_form "
                                 "'dome' or 'dish'")
            if self.randomization.face_form_depth_range_m[1] > MAX_FORM_DEPTH_M:
                raise ValueError(f"randomization.face_form_depth_range_m="
                                 f"{self.randomization.face_form_depth_range_m!r} exceeds "
                                 f"{MAX_FORM_DEPTH_M:g} m")
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_s={self.max_episode_s} is shorter than one agent step")

    @property
    def agent_period_s(self) -> float:
        """Agent step ``dt`` [s] = ticks per action × Ts."""
        return self.control_steps_per_action * self.controller.sampling_time_s

    @property
    def max_episode_steps(self) -> int:
        return int(self.max_episode_s / self.agent_period_s + 1e-9)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> PegInHoleConfig:
        """The default config with keyword overrides (:meth:`with_overrides`), e.g.
        ``peg_diameter_m=0.03``, ``friction=0.2``, ``action_mode="paper"``,
        ``control_steps_per_action=25``, ``**{"sensor.force_noise_std_n": 0.3}``."""
        return cls().with_overrides(**kwargs)

    def with_overrides(self, **kwargs: Any) -> PegInHoleConfig:
        """This config with keyword overrides of any field of its tree (:mod:`pih_gym.overrides`).

        * Every field has a qualified name, the field names joined by dots:
          ``"max_episode_s"``, ``"scene.friction"``, ``"controller.joint.filter_cutoff_hz"``,
          ``"reward.success"`` (:func:`override_names` lists them all).
        * Its flat name (``friction``, ``filter_cutoff_hz``) works when no other field shares
          it; two names are shared and must be qualified: ``force_noise_std_n`` (``sensor.`` —
          the white noise — or ``randomization.`` — its per-episode override) and ``mode``
          (``action.mode`` or ``controller.joint.mode``).
        * Aliases: ``action_mode`` for ``action.mode``, ``reward_<term>`` for ``reward.<term>``.
        * A section (``scene``, ``controller``, ``controller.joint``, ``sensor``, …) takes a
          config object of its class, or a dict of its fields (``scene={"friction": 0.2}``).
        * The peg and its clearance go together: an override that changes ``peg_diameter_m``
          without giving ``clearance_m`` takes the paper's clearance of that peg
          (:data:`PAPER_CLEARANCES_M`: 20 mm ↔ 40 µm, 30 mm ↔ 420 µm), so
          ``peg_diameter_m=0.03`` is the paper's 30 mm peg; a diameter the paper does not use
          needs its ``clearance_m``.

        ``ValueError`` for an unknown name (with "did you mean"), an ambiguous flat name
        (listing the qualified ones), a field given twice, or a bad value (naming the field and
        the value)."""
        overrides = resolve_overrides(self, kwargs, aliases=OVERRIDE_ALIASES,
                                      noun="PegInHole option")
        overrides = _pair_clearance_with_peg(self, overrides)
        return apply_overrides(self, overrides)


#: Diameter of each of the paper's pegs [m] → its diametral clearance [m] (paper Sec. III-C).
PAPER_CLEARANCES_M: Mapping[float, float] = MappingProxyType({0.020: 40e-6, 0.030: 420e-6})
#: Older flat spellings of :meth:`PegInHoleConfig.with_overrides` → the qualified names.
OVERRIDE_ALIASES: Mapping[str, str] = MappingProxyType({
    "action_mode": "action.mode",
    **{f"reward_{f.name}": f"reward.{f.name}" for f in dataclasses.fields(RewardConfig)},
})

_PEG, _CLEARANCE = ("scene", "peg_diameter_m"), ("scene", "clearance_m")


def override_names() -> tuple[str, ...]:
    """Every keyword :meth:`PegInHoleConfig.with_overrides` accepts: the qualified name of each
    field and section, the flat names no two fields share, and :data:`OVERRIDE_ALIASES`."""
    return ConfigTree.of(PegInHoleConfig()).spellings(aliases=OVERRIDE_ALIASES)


def paper_clearance_m(peg_diameter_m: float) -> float:
    """The paper's clearance of one of its pegs [m]; ``ValueError`` for another diameter."""
    positive("peg_diameter_m", peg_diameter_m)
    for diameter, clearance in PAPER_CLEARANCES_M.items():
        if math.isclose(peg_diameter_m, diameter, rel_tol=1e-9, abs_tol=0.0):
            return clearance
    pairs = ", ".join(f"{d} m ↔ {c} m" for d, c in PAPER_CLEARANCES_M.items())
    raise ValueError(f"peg_diameter_m={peg_diameter_m!r} is not one of the paper's pegs "
                     f"({pairs}): give its clearance_m too")


def _pair_clearance_with_peg(base: PegInHoleConfig, overrides: Overrides) -> Overrides:
    """Add the paper's clearance when the overrides change the peg but not the clearance."""
    if _PEG not in overrides.fields or _CLEARANCE in overrides.fields:
        return overrides
    scene = overrides.sections.get(("scene",), base.scene)
    diameter = overrides.fields[_PEG]
    if diameter == scene.peg_diameter_m:
        return overrides
    fields = {**overrides.fields, _CLEARANCE: paper_clearance_m(diameter)}
    return dataclasses.replace(overrides, fields=fields)
