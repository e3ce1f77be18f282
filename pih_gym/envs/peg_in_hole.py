"""``pih_gym/PegInHole-v2`` (and every other id of :mod:`pih_gym.envs.registry`): choose the
off-diagonal stiffness of a 1 kHz admittance controller.

An episode: the hole is placed with a position error (default uniform in ±5 mm), the peg starts
``start_height_m`` above the *nominal* hole, and the command goes straight down to
``command_depth_m`` (ΔL) below the nominal surface — the paper's simple trajectory, no search
(the search phase). With ``insertion_depth_m`` set (v2: 20 mm; v0, v1: None), once the tip the
encoders measure is ``drop_in_depth_m`` below the nominal surface (checked each agent step) the
command goes on down at the approach speed to that depth, never shallower than ΔL (the
insertion phase; ``info["drop_in_time_s"]``), with the policy's K or, with
``insertion_stiffness="diagonal"``, its diagonal.
Every agent step sets K from the action and runs ``control_steps_per_action`` controller ticks.

Observation (float32, clipped to ±10), index by index — all of it what a real robot knows:

===== ===================================================  ==============
0–2   tip force f_x, f_y, f_z (tared, world axes, on peg)  / 10 N
3–5   tip moment τ_x, τ_y, τ_z about the tip               / 1 N·m
6–8   tip position minus the nominal hole centre (world)   / 10 mm
9–11  tip rotation vector from the vertical start pose     / 0.05 rad
12–17 (``observe_velocity``) tip twist v, ω                / 0.05 m/s, 0.5 rad/s
…     (``observe_stiffness``) the 21 upper-triangular K    / their action ranges
…     (``observe_step_wrench``) the wrench's mean over     as the wrench
      the agent step's ticks (6), then per component its
      value of largest magnitude (6)
…     (``observe_previous_action``) the last action,       as given
      clipped to [-1, 1] (zeros after a reset)
last  (``observe_force_budget``) the force budget F_max    / 100 N
===== ===================================================  ==============

With ``frame_stack`` = n > 1 the observation is the last n such frames, oldest first (after a
reset, n copies of the reset's).

Reward = Σ weight × term (:class:`~pih_gym.envs.config.RewardConfig`), each term in
``info["reward_<term>"]``: ``progress`` (privileged: decrease of lateral error + remaining
depth to the success depth), ``success``, ``force`` (measured peak above a threshold), ``time``,
``failure`` (once, when the episode ends in failure), ``budget`` (when there is a force budget
``force_budget_n``: the growth of the episode's measured peak force beyond it, relative to it
and bounded, so an episode pays once for its highest peak, not for the time spent near it),
``over_budget`` (off by default: each step's peak beyond the budget, the episode's total
bounded), ``slide`` (off by default: the tip's lateral travel in contact beyond an allowed
speed, from the measured joints and force; the episode's total bounded), ``force_convex``
(off by default, and then not in ``info``: the step peak's excess over F₀, relative, to a power
≥ 1, uncapped). ``info`` also carries the step's peak and mean measured force and two
constraint costs per step, ``cost_peak_over_budget`` (1 at the step whose peak first passes
the budget) and ``cost_budget_excess`` (the growth of the episode peak's relative excess), so
that an episode's sums are the indicator and the relative excess of its peak over F_max
(:mod:`pih_gym.envs.terms`; the Lagrangian PPO of :mod:`pih_gym.training.lagrangian`).

K: the action sets K at each agent step; with ``stiffness_filter`` (a first-order filter or a
rate limit) or ``stiffness_schedule`` (the entry schedule of ``analytic:scheduled``) the
action's K is the target of a 1 kHz law in the controller (:mod:`pih_gym.control.stiffness_law`).

Termination: success (tip ≥ ``success_depth_m`` into the true hole), failure (measured
force, averaged over the agent step, above ``max_force_n``; physics divergence —
``info["diverged"]`` —; or the tip farther than ``lost_distance_m`` from the hole axis; with
``stop_over_budget``, a step's measured peak above the force budget). With
``end_on_failure=False`` (fixed-horizon episodes) only success and a physics divergence end an
episode; a failure is charged once and the episode goes on.
Every MuJoCo warning of the episode is counted in ``info["mujoco_warnings"]`` (empty if none).
Truncation at ``max_episode_s``, by the env itself and by the registered entry point's
``TimeLimit`` of the same step count (:mod:`pih_gym.envs.registry`), so
``gymnasium.make(id, max_episode_s=60)`` runs 60 s.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from pih_gym import stiffness as st
from pih_gym.control.robot_model import rotation_error
from pih_gym.control.stiffness_law import StiffnessLaw
from pih_gym.control.trajectory import PoseCommand, VerticalApproach
from pih_gym.envs import terms as rt
from pih_gym.envs.config import PegInHoleConfig
from pih_gym.loop import ClosedLoop, TickStats
from pih_gym.rendering import (
    DepthRenderer,
    camera_argument,
    camera_names,
    check_render_size,
    fit_framebuffer,
)

OBS_CLIP = 10.0
_WRENCH_SCALE = np.array([10.0, 10.0, 10.0, 1.0, 1.0, 1.0])
_POSE_SCALE = np.array([0.01, 0.01, 0.01, 0.05, 0.05, 0.05])
_TWIST_SCALE = np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5])
_UPPER = np.triu_indices(6)
REWARD_TERMS = ("progress", "success", "force", "time", "failure", "budget", "over_budget",
                "slide")
FORCE_BUDGET_SCALE_N = 100.0
"""The force budget's observation is F_max / this."""


class PegInHoleEnv(gym.Env):
    """Peg-in-hole with an agent-chosen triangular stiffness. See the module docstring.

    The env is the task on top of a closed loop (dm_control's Physics/Task split): its
    :attr:`loop` (a :class:`~pih_gym.loop.ClosedLoop`, one row of a
    :class:`~pih_gym.loop.BatchedLoop`) owns the plant and the controller and runs the
    ticks; the env sets K from the action (:meth:`apply_action`), and computes reward,
    termination and observation after the ticks (:meth:`finish_step`). :meth:`step` is
    ``apply_action``, the loop's ticks of this row, ``finish_step``; a vector env runs the
    ticks of all its rows at once between the same two hooks.

    Args:
        config: a :class:`PegInHoleConfig` (default: the paper's); keyword overrides apply on
            top of it (:meth:`PegInHoleConfig.with_overrides`: flat, dotted or section names),
            e.g. ``peg_diameter_m=0.03``.
        render_mode: ``"rgb_array"`` (offscreen RGB, ``(height, width, 3)`` uint8),
            ``"depth_array"`` (offscreen depth along the camera axis [m], ``(height, width)``
            float32) or ``"human"`` (MuJoCo's viewer).
        loop: run on this loop row (e.g. a row of a vector env's batch), built for the
            config's scene and controller; default: a loop of its own (a batch of one).
        width, height: size of the offscreen images [pixels], integers in [16, 4096].
        camera_name: the camera of the offscreen images: ``"closeup"`` (the peg and the hole)
            or ``"free"`` (MuJoCo's free camera on the whole scene); ``ValueError`` listing the
            cameras otherwise.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "depth_array", "human"],
                                          "render_fps": 20}
    #: Offscreen image size and camera when ``gym.make`` is given none.
    DEFAULT_RENDER_WIDTH: ClassVar[int] = 480
    DEFAULT_RENDER_HEIGHT: ClassVar[int] = 360
    DEFAULT_CAMERA: ClassVar[str] = "closeup"

    def __init__(
        self,
        config: PegInHoleConfig | None = None,
        render_mode: str | None = None,
        loop: ClosedLoop | None = None,
        *,
        width: int = DEFAULT_RENDER_WIDTH,
        height: int = DEFAULT_RENDER_HEIGHT,
        camera_name: str = DEFAULT_CAMERA,
        **kwargs: Any,
    ) -> None:
        self._spec: gym.envs.registration.EnvSpec | None = None
        self.config = self.resolve_config(config, **kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, "
                             f"got {render_mode!r}")
        self.render_mode = render_mode
        self.width, self.height = check_render_size(width, height)
        self.camera_name = camera_name
        self._depth_renderer: DepthRenderer | None = None
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.config.agent_period_s)}
        cfg = self.config
        if loop is None:
            loop = ClosedLoop.alone(cfg.scene, cfg.controller, cfg.sensor,
                                    stiffness=cfg.action.to_stiffness(np.zeros(cfg.action.size)))
        elif loop.controller_config != cfg.controller or loop.scene != cfg.scene:
            raise ValueError("the loop was not built for this config's controller and scene")
        self.loop = loop
        if camera_name not in (cameras := camera_names(self.loop.plant.model)):
            raise ValueError(f"camera_name must be one of {cameras}, got {camera_name!r}")
        self.action_space = gym.spaces.Box(-1.0, 1.0, (cfg.action.size,), np.float32)
        self._frame_size = 12 + 6 * cfg.observe_velocity + 21 * cfg.observe_stiffness + \
            12 * cfg.observe_step_wrench + cfg.action.size * cfg.observe_previous_action + \
            cfg.observe_force_budget
        size = self._frame_size * cfg.frame_stack
        self.observation_space = gym.spaces.Box(-OBS_CLIP, OBS_CLIP, (size,), np.float32)

        # Start pose: tip above the nominal hole, peg vertical, from the home keyframe.
        self._nominal_hole = np.array(cfg.scene.nominal_hole_position_m)
        robot = self.loop.controller.robot
        _, self._start_rotation = self.loop.start_pose()
        self._start_position = self._nominal_hole + np.array([0.0, 0.0, cfg.start_height_m])
        self._start_q = robot.inverse_kinematics(self._start_position, self._start_rotation,
                                                 self.loop.plant.joint_positions())
        self._k_scale = cfg.action.entry_scales()[_UPPER]
        self._approach: VerticalApproach | None = None
        # The last action's K and the last K's eigenvalues and hunting width: a policy that
        # holds K (the analytic design, RCC) pays for them once, not every agent step.
        self._action_key: bytes | None = None
        self._action_stiffness = np.zeros((6, 6))
        self._summary_key: bytes | None = None
        self._summary: tuple[np.ndarray, float] = (np.zeros(6), 0.0)
        self._reset_episode_state()

    @property
    def spec(self) -> gym.envs.registration.EnvSpec | None:
        """The spec ``gymnasium.make`` gave this env, with ``max_episode_steps`` the config's
        horizon: the env truncates itself there (no ``TimeLimit`` needed), and
        ``gymnasium.make(env.spec)`` adds exactly one ``TimeLimit`` of that same count."""
        return self._spec

    @spec.setter
    def spec(self, value: gym.envs.registration.EnvSpec | None) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=self.config.max_episode_steps)
        self._spec = value

    @staticmethod
    def resolve_config(config: PegInHoleConfig | None = None, **kwargs: Any) -> PegInHoleConfig:
        """The config of ``PegInHoleEnv(config, **kwargs)``: ``config``, or the default, with
        the keyword overrides applied on top of it (:meth:`PegInHoleConfig.with_overrides`:
        flat, dotted or section names)."""
        return (config if config is not None else PegInHoleConfig()).with_overrides(**kwargs)

    # ------------------------------------------------------------------ gym API
    @property
    def dt(self) -> float:
        """Agent period [s]."""
        return self.config.agent_period_s

    @property
    def approach(self) -> VerticalApproach | None:
        """The episode's vertical command of the current phase (None before the first reset);
        its time 0 is :attr:`approach_start_s` (:attr:`episode_start_s` until the drop-in)."""
        return self._approach

    @property
    def approach_start_s(self) -> float:
        """Loop time [s] at which the current phase's :attr:`approach` started: the episode's
        start, or with an insertion phase (``config.insertion_depth_m``) the drop-in."""
        return self._approach_t0

    @property
    def inserting(self) -> bool:
        """Whether the episode is in its insertion phase (the drop-in was detected; always
        False without ``config.insertion_depth_m``)."""
        return self._drop_in_time is not None

    @property
    def episode_start_s(self) -> float:
        """Loop time [s] (``loop.time_s``) at which the episode's approach started: after the
        tare at reset. ``info["sim_time_s"]`` is ``loop.time_s`` minus this."""
        return self._t0

    def commanded_tip_position(self) -> np.ndarray:
        """The current commanded tip position [m] (world, a new array): the approach at the
        episode's time, or the start position above the nominal hole before a reset."""
        if self._approach is None:
            return self._start_position.copy()
        return self._approach(self.loop.time_s - self._approach_t0).position

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"hole_offset", "friction", "hole_tilt", "clearance",
                                  "force_budget_n", "face_form_depth_m"}
        if unknown:
            raise ValueError(f"unknown reset option(s): {sorted(unknown)}")
        cfg, rng = self.config, self.np_random
        rand = cfg.randomization
        if "hole_offset" in options:
            offset = np.asarray(options["hole_offset"], dtype=float)
            if offset.shape != (2,) or not np.all(np.isfinite(offset)):
                raise ValueError(f"hole_offset must be 2 finite values (m), got "
                                 f"{options['hole_offset']!r}")
        else:
            half = rand.hole_offset_half_range_m
            offset = rng.uniform(-half, half, 2)
        offset = offset + np.asarray(cfg.scene.hole_offset_m)
        tilt = np.asarray(cfg.scene.hole_tilt_rad, dtype=float)
        if "hole_tilt" in options:
            tilt = np.asarray(options["hole_tilt"], dtype=float)
        elif rand.hole_tilt_std_rad > 0:
            tilt = tilt + rng.normal(0.0, rand.hole_tilt_std_rad, 2)
        friction = cfg.scene.friction
        if "friction" in options:
            friction = float(options["friction"])
        elif rand.friction_range is not None:
            friction = float(rng.uniform(*rand.friction_range))
        clearance = cfg.scene.clearance_m
        if "clearance" in options:
            clearance = float(options["clearance"])
        elif rand.clearance_range_m is not None:
            clearance = float(rng.uniform(*rand.clearance_range_m))
        if clearance != self.loop.scene.clearance_m:
            self._rebuild(clearance)
        plant = self.loop.plant
        plant.set_hole(offset, tilt)
        plant.set_friction(friction)
        self._configure_sensor(rng)
        self.loop.reset(qpos=self._start_q, seed=int(rng.integers(2**31)))
        budget = self._episode_force_budget(options, rng)  # after every other draw
        face_form_depth = self._episode_face_form(options, rng)  # after the budget's
        self.loop.controller.set_stiffness(cfg.action.to_stiffness(np.zeros(cfg.action.size)))
        self._reset_episode_state()
        self._budget = budget
        self._hole_offset = offset
        self._friction = friction
        self._hole_tilt = tilt
        self._face_form_depth = face_form_depth
        start, _ = self.loop.start_pose()
        # Tare while holding still, then the vertical command starts (time 0 of the approach).
        hold = PoseCommand(start, self._start_rotation)
        for _ in range(cfg.controller.tare_ticks):
            self.loop.tick(hold)
        self._t0 = self.loop.time_s
        self._approach = VerticalApproach(start, self._start_rotation, self._nominal_hole[2],
                                          cfg.command_depth_m, cfg.approach_speed_m_s, 0.0)
        self._approach_t0 = self._t0
        self.loop.set_approach(self._approach, self._t0)
        if cfg.reward.slide > 0.0:
            self._slide_from = self._tip_pose()[0][:2]
        depth, lateral = self._tip_in_hole()
        self._distance = self._distance_to_goal(depth, lateral)
        return self._observation(), self._info(depth, lateral)

    def _episode_face_form(self, options: dict[str, Any], rng: np.random.Generator) -> float:
        """The face's dome or dish depth [m] of this episode: the ``face_form_depth_m`` reset
        option, else a draw from ``randomization.face_form_depth_range_m`` (the last draw of
        a reset: the others come out as without it), else the scene's. Set on the plant."""
        scene, rand = self.config.scene, self.config.randomization
        if "face_form_depth_m" in options:
            depth = float(options["face_form_depth_m"])
        elif rand.face_form_depth_range_m is not None:
            depth = float(rng.uniform(*rand.face_form_depth_range_m))
        else:
            return scene.face_form_depth_m
        self.loop.plant.set_face_form(depth)  # ValueError naming a bad depth or a flat face
        return depth

    def step(self, action: np.ndarray):
        if self._approach is None:
            raise RuntimeError("call reset() before step()")
        self.apply_action(action)
        return self.finish_step(self.loop.run(self.config.control_steps_per_action))

    # ------------------------------------------------------------------ task hooks
    def apply_action(self, action: np.ndarray) -> None:
        """Before an agent step's ticks: set K from the action (validates: NaN/inf raise;
        clips). The action's K is recomputed only when the action's values change, and the
        controller's K is set only when it changes: both give the same bits again, so skipping
        them changes nothing. With a stiffness filter or schedule (the config's
        ``stiffness_filter``, ``stiffness_schedule``) the action's K is the target the
        controller's 1 kHz law follows (:mod:`pih_gym.control.stiffness_law`)."""
        key = np.asarray(action, dtype=float).tobytes()
        if key != self._action_key:
            self._action_stiffness = self.config.action.to_stiffness(action)
            self._action_key = key
            if self.inserting and self.config.insertion_stiffness == "diagonal":
                self._action_stiffness = np.diag(np.diag(self._action_stiffness))
        controller = self.loop.controller
        if not np.array_equal(self._action_stiffness, controller.stiffness_target):
            controller.set_stiffness_target(self._action_stiffness)
        if self.config.observe_previous_action:
            self._previous_action = np.clip(np.asarray(action, dtype=float).reshape(-1),
                                            -1.0, 1.0)

    def finish_step(self, stats: TickStats):
        """After an agent step's ticks (``stats``: the loop's :class:`~pih_gym.loop.TickStats`,
        this env's entry is its loop row's): reward, termination and observation; returns
        ``step``'s 5-tuple. Uses the peak and mean measured tip force [N] over the ticks and
        whether the physics blew up."""
        row = self.loop.index
        peak_force = float(stats.peak_force[row])
        excess_before = self._budget_excess()
        max_before = self._max_force
        mean_force = float(stats.mean_force[row])
        diverged = bool(stats.diverged[row])
        cfg = self.config
        self._steps += 1
        self._max_force = max(self._max_force, peak_force)
        if cfg.observe_step_wrench:
            self._step_wrench = (stats.mean_wrench[row].copy(), stats.peak_wrench[row].copy())
        if cfg.insertion_depth_m is not None and not self.inserting:
            self._detect_drop_in()
        depth, lateral = self._tip_in_hole()
        success = depth >= cfg.success_depth_m and lateral < 0.5 * cfg.scene.peg_radius_m
        over_budget = self._budget is not None and peak_force > self._budget
        self._over_budget_steps += over_budget
        failure = diverged or mean_force > cfg.max_force_n or lateral > cfg.lost_distance_m or \
            (over_budget and cfg.stop_over_budget)
        distance = self._distance_to_goal(depth, lateral)
        w = cfg.reward
        charge_failure = cfg.end_on_failure or not self._failure_paid
        terms = {
            "progress": w.progress * rt.progress(self._distance, distance),
            "success": w.success * rt.success_bonus(success, self._succeeded),
            "force": -w.force * rt.force_excess(peak_force, w.force_threshold_n),
            "time": -w.time,
            "failure": -w.failure * rt.failure_penalty(failure and charge_failure, success),
            "budget": -w.budget * (self._budget_excess() - excess_before),
            "over_budget": -self._over_budget_charge(peak_force),
            "slide": -self._slide_charge(peak_force),
        }
        if w.force_convex > 0.0:  # configured terms only: the default sum is unchanged
            scale = w.force_convex_scale_n if w.force_convex_scale_n is not None else \
                self._budget
            terms["force_convex"] = -w.force_convex * rt.convex_force_cost(
                peak_force, scale, w.force_convex_power)
        self._failure_paid = self._failure_paid or (failure and not success)
        self._distance = distance
        self._succeeded = self._succeeded or success
        self._diverged = diverged
        if success and self._success_time is None:
            self._success_time = self.loop.time_s - self._t0
        reward = float(sum(terms.values()))
        info = self._info(depth, lateral)
        info.update({f"reward_{k}": float(v) for k, v in terms.items()})
        info["failure"] = bool(failure and not success)
        info["step_peak_force_n"] = peak_force
        info["step_mean_force_n"] = mean_force
        info["cost_peak_over_budget"] = rt.first_crossing(max_before, self._max_force,
                                                          self._budget)
        info["cost_budget_excess"] = rt.excess_growth(max_before, self._max_force, self._budget)
        if self.render_mode == "human":
            self.render()
        truncated = self._steps >= cfg.max_episode_steps
        ends = failure if cfg.end_on_failure else diverged
        return self._observation(), reward, bool(success or ends), truncated, info

    def _detect_drop_in(self) -> None:
        """The supervisor of the insertion phase, after an agent step's ticks: when the tip the
        encoders measure (the controller's model at the measured joints) is
        ``drop_in_depth_m`` below the believed surface, the command goes on down from where it
        is, at the approach speed, to ``insertion_depth_m`` (never shallower than ΔL), and with
        ``insertion_stiffness="diagonal"`` the next actions' K keep their diagonal only."""
        cfg = self.config
        surface_z = self._nominal_hole[2]
        if surface_z - self._tip_pose()[0][2] < cfg.drop_in_depth_m:
            return
        now = self.loop.time_s
        self._drop_in_time = now - self._t0
        here = self._approach(now - self._approach_t0).position
        depth = max(cfg.insertion_depth_m, cfg.command_depth_m)
        self._approach = VerticalApproach(here, self._start_rotation, surface_z, depth,
                                          cfg.approach_speed_m_s, 0.0)
        self._approach_t0 = now
        self.loop.set_approach(self._approach, now)
        self._action_key = None  # the next action's K is recomputed for the new phase

    def render(self):
        """``rgb_array``: the camera's RGB image, ``depth_array``: its depth image [m], both of
        the size given at construction (need ``MUJOCO_GL=egl`` or ``osmesa`` when headless);
        ``human``: MuJoCo's viewer, returns None. Without a render mode it warns (naming the
        fix) and returns None, as Gymnasium's MuJoCo envs do."""
        plant = self.loop.plant
        if self.render_mode == "rgb_array":
            fit_framebuffer(plant.model, self.width, self.height)
            return plant.render(self.width, self.height, camera_argument(self.camera_name))
        if self.render_mode == "depth_array":
            if self._depth_renderer is None:
                self._depth_renderer = DepthRenderer()
            return self._depth_renderer.render(plant, self.width, self.height, self.camera_name)
        if self.render_mode == "human":
            self.loop.plant.show()
            return None
        gym.logger.warn('render() was called but the env has no render_mode: make it with '
                        'gym.make(env_id, render_mode="rgb_array") for frames (headless: '
                        'MUJOCO_GL=egl or osmesa) or render_mode="human" for MuJoCo\'s viewer')
        return None

    def close(self) -> None:
        if self._depth_renderer is not None:
            self._depth_renderer.close()
        self.loop.plant.close()

    # ------------------------------------------------------------------ internals
    def _rebuild(self, clearance_m: float) -> None:
        """A new plant for another hole clearance (same robot: the controller row is kept),
        same start."""
        cfg = self.config
        scene = dataclasses.replace(cfg.scene, clearance_m=clearance_m)  # validates the value
        self.close()
        self.loop.replace_plant(scene)

    def _reset_episode_state(self) -> None:
        """The episode's own state at its start (called by :meth:`reset` after the plant, the
        controller and K are reset, and once at construction); also (re)configures the
        controller row's stiffness law for the current scene (:meth:`stiffness_law`)."""
        self.loop.controller.set_stiffness_law(self.stiffness_law())
        self._failure_paid = False
        self._previous_action = np.zeros(self.config.action.size)
        self._step_wrench = (np.zeros(6), np.zeros(6))
        self._frames: list[np.ndarray] = []
        self._steps = 0
        self._max_force = 0.0
        self._budget = self.config.force_budget_n
        self._over_budget_steps = 0
        self._over_budget_paid = 0.0
        self._slide_from = np.zeros(2)
        self._slide_paid = 0.0
        self._succeeded = False
        self._diverged = False
        self._success_time: float | None = None
        self._drop_in_time: float | None = None
        self._t0 = 0.0
        self._approach_t0 = 0.0
        self._hole_offset = np.zeros(2)
        self._friction = self.config.scene.friction
        self._hole_tilt = np.asarray(self.config.scene.hole_tilt_rad, dtype=float)
        self._face_form_depth = self.config.scene.face_form_depth_m

    def stiffness_law(self) -> StiffnessLaw | None:
        """The controller's 1 kHz stiffness law of this config (None: none, the default): the
        ``stiffness_filter`` (gain ``1 − exp(−Ts/τ)``, rate ``k_max_rate_per_s × Ts ×`` each
        entry's action range) and the ``stiffness_schedule`` (``l_set`` and the scale bounds
        from :func:`pih_gym.stiffness.schedule_scale_bounds` on the current scene's peg and
        hole)."""
        cfg = self.config
        f, sch = cfg.stiffness_filter, cfg.stiffness_schedule
        if not (f.active or sch.scheduled):
            return None
        ts = cfg.controller.sampling_time_s
        kwargs: dict[str, Any] = {}
        if f.k_time_constant_s > 0.0:
            kwargs["filter_alpha"] = -float(np.expm1(-ts / f.k_time_constant_s))
        if f.k_max_rate_per_s is not None:
            kwargs["rate"] = f.k_max_rate_per_s * ts * cfg.action.entry_scales()
        if sch.scheduled:
            scene = self.loop.scene
            lever, low, high = st.schedule_scale_bounds(
                cfg.design_delta_set_m if sch.schedule_delta_set_m is None
                else sch.schedule_delta_set_m, scene.peg_radius_m, scene.hole_radius_m,
                sch.schedule_scale_max, sch.schedule_lever_m)
            mask = np.zeros((6, 6), dtype=bool)
            for name in sch.schedule_entries:
                mask[st.entry_index(name)] = True
            kwargs.update(schedule_mask=mask, lever_set_m=lever,
                          contact_force_n=sch.schedule_contact_force_n, scale_min=low,
                          scale_max=high)
        return StiffnessLaw(**kwargs)

    def _charged_excess(self, force: float) -> float:
        """``force`` [N] beyond the budget, relative to it and bounded as
        ``reward.budget_excess_shape`` says (0 without a budget or under it)."""
        return rt.budget_excess(force, self._budget, self.config.reward)

    def _budget_excess(self) -> float:
        """The episode's peak measured force, charged as :meth:`_charged_excess`."""
        return self._charged_excess(self._max_force)

    def _over_budget_charge(self, peak_force: float) -> float:
        """The ``over_budget`` term's cost of a step with measured peak ``peak_force`` [N]
        (≥ 0; 0 under the budget, without one, or once the episode has paid
        ``reward.over_budget_bound``)."""
        charge = rt.over_budget_charge(peak_force, self._budget, self.config.reward,
                                       self._over_budget_paid)
        self._over_budget_paid += charge
        return charge

    def _slide_charge(self, peak_force: float) -> float:
        """The ``slide`` term's cost of the step that just ran, with measured peak
        ``peak_force`` [N] (≥ 0; 0 when the term is off, out of contact, within the allowed
        speed, or once the episode has paid ``reward.slide_bound``). The travel is that of the
        tip position the robot computes from its measured joints, in the horizontal plane."""
        w = self.config.reward
        if w.slide == 0.0:
            return 0.0
        position = self._tip_pose()[0][:2]
        travel = float(np.linalg.norm(position - self._slide_from))
        self._slide_from = position
        charge = rt.slide_charge(travel, peak_force, w, self.config.agent_period_s,
                                 self._slide_paid)
        self._slide_paid += charge
        return charge

    def _episode_force_budget(self, options: dict[str, Any],
                              rng: np.random.Generator) -> float | None:
        """The episode's force budget [N]: ``options["force_budget_n"]``, else a draw from
        ``randomization.force_budget_range_n``, else ``force_budget_n`` (None: no budget)."""
        cfg = self.config
        if "force_budget_n" in options:
            value = options["force_budget_n"]
            if value is None and (cfg.observe_force_budget or cfg.stop_over_budget):
                raise ValueError("force_budget_n=None: this env observes or stops on the "
                                 "budget, so an episode needs one")
            if value is not None:
                try:
                    value = float(value)
                except (TypeError, ValueError):
                    value = float("nan")
                if not np.isfinite(value) or value <= 0:
                    raise ValueError(f"force_budget_n must be a finite number > 0 [N], got "
                                     f"{options['force_budget_n']!r}")
            return value
        if cfg.randomization.force_budget_range_n is not None:
            return float(rng.uniform(*cfg.randomization.force_budget_range_n))
        return cfg.force_budget_n

    def _configure_sensor(self, rng: np.random.Generator) -> None:
        rand = self.config.randomization
        plant = self.loop.plant
        base = self.config.sensor
        noise_f = base.force_noise_std_n if rand.force_noise_std_n is None else \
            rand.force_noise_std_n
        noise_t = base.torque_noise_std_nm if rand.force_noise_std_n is None else \
            0.02 * rand.force_noise_std_n
        bias = np.concatenate([base.force_bias_n, base.torque_bias_nm])
        if rand.bias_std_n > 0:
            bias = bias + rng.normal(0.0, rand.bias_std_n, 6) * np.repeat([1.0, 0.02], 3)
        plant.set_sensor_errors(np.repeat([noise_f, noise_t], 3), bias)

    def _tip_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip pose from the controller's model at the measured joints (what the robot knows)."""
        return self.loop.controller.tip_pose(self.loop.plant.joint_positions())

    def _tip_in_hole(self) -> tuple[float, float]:
        """(insertion depth, lateral error) of the true tip in the true hole frame (privileged)
        [m]: the depth below the surface along the hole axis when the tip is inside the hole
        radius (0 otherwise), and the distance from the axis."""
        tip, _ = self.loop.plant.tip_pose()
        hole, rotation = self.loop.plant.hole_pose()
        local = rotation.T @ (tip - hole)
        lateral = float(np.hypot(local[0], local[1]))
        depth = 0.0 if lateral > self.loop.scene.hole_radius_m else float(max(0.0, -local[2]))
        return depth, lateral

    def _distance_to_goal(self, depth: float, lateral: float) -> float:
        return lateral + max(0.0, self.config.success_depth_m - depth)

    def _observation(self) -> np.ndarray:
        controller = self.loop.controller
        position, rotation = self._tip_pose()
        parts = [
            controller.wrench / _WRENCH_SCALE,
            (position - self._nominal_hole) / _POSE_SCALE[:3],
            rotation_error(rotation, self._start_rotation) / _POSE_SCALE[3:],
        ]
        if self.config.observe_velocity:
            robot = controller.robot
            robot.update(self.loop.plant.joint_positions())
            twist = robot.tip_jacobian() @ self.loop.plant.joint_velocities()
            parts.append(twist / _TWIST_SCALE)
        if self.config.observe_stiffness:
            parts.append(controller.stiffness[_UPPER] / self._k_scale)
        if self.config.observe_step_wrench:
            mean, peak = self._step_wrench
            parts += [mean / _WRENCH_SCALE, peak / _WRENCH_SCALE]
        if self.config.observe_previous_action:
            parts.append(self._previous_action)
        if self.config.observe_force_budget:
            parts.append([self._budget / FORCE_BUDGET_SCALE_N])
        obs = np.concatenate(parts)
        obs = np.nan_to_num(obs, nan=0.0, posinf=OBS_CLIP, neginf=-OBS_CLIP)
        obs = np.clip(obs, -OBS_CLIP, OBS_CLIP).astype(np.float32)
        stack = self.config.frame_stack
        if stack == 1:
            return obs
        self._frames = [*(self._frames or [obs] * stack)[1:], obs]
        return np.concatenate(self._frames)

    def _stiffness_summary(self, k: np.ndarray) -> tuple[np.ndarray, float]:
        """Eigenvalues (a new array) and hunting width [m] of K, recomputed only when K
        changes."""
        key = k.tobytes()
        if key != self._summary_key:
            self._summary = (st.stiffness_eigenvalues(k), self._hunting_width_m(k))
            self._summary_key = key
        eigenvalues, width = self._summary
        return eigenvalues.copy(), width

    def _hunting_width_m(self, k: np.ndarray) -> float:
        """Sec. II-E hunting width of K [m]; inf when K is too ill-conditioned to invert (an
        action scaling with extreme off-diagonal ranges), instead of failing the step."""
        try:
            return st.hunting_width_m(k, self.config.hunting_force_error_n,
                                      self.config.scene.peg_radius_m)
        except ValueError:
            return float("inf")

    def _info(self, depth: float, lateral: float) -> dict[str, Any]:
        """The info dict; ``depth, lateral`` = :meth:`_tip_in_hole` of the current state."""
        k = self.loop.controller.stiffness
        eigenvalues, hunting_width = self._stiffness_summary(k)
        return {
            "is_success": bool(self._succeeded),
            "insertion_depth_m": depth,
            "lateral_error_m": lateral,
            "hole_offset_m": self._hole_offset.copy(),
            "hole_tilt_rad": self._hole_tilt.copy(),
            "face_form_depth_m": self._face_form_depth,
            "friction": self._friction,
            "clearance_m": self.loop.scene.clearance_m,
            "stiffness": k.copy(),
            "stiffness_eigenvalues": eigenvalues,
            "max_force_n": self._max_force,
            "force_budget_n": self._budget,
            "over_budget_steps": self._over_budget_steps,
            "sim_time_s": self.loop.time_s - self._t0,
            "insertion_time_s": self._success_time,
            "drop_in_time_s": self._drop_in_time,
            "hunting_width_m": hunting_width,
            "diverged": bool(self._diverged),
            "mujoco_warnings": self.loop.plant.warning_counts(),
        }
