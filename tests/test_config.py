"""Config validation: every constrained field refuses a bad value, naming field and value."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pih_gym.config import (
    AdmittanceConfig,
    ControllerConfig,
    JointControlConfig,
    SceneConfig,
    SensorConfig,
    substeps_per_tick,
)

BAD = [
    (SceneConfig, "peg_diameter_m", 0.0),
    (SceneConfig, "peg_diameter_m", math.nan),
    (SceneConfig, "clearance_m", -1e-6),
    (SceneConfig, "hole_depth_m", -0.01),
    (SceneConfig, "chamfer_m", 0.05),
    (SceneConfig, "friction", -0.1),
    (SceneConfig, "timestep_s", 0.0),
    (SceneConfig, "ccd_tolerance", 1e-6),
    (SceneConfig, "pad_count", 2),
    (SceneConfig, "pad_radius_m", 0.006),
    (SceneConfig, "hole_tilt_rad", (0.5, 0.0)),
    (SceneConfig, "hole_offset_m", (math.inf, 0.0)),
    (SensorConfig, "force_noise_std_n", -1.0),
    (AdmittanceConfig, "mass", (1.0, 1.0, 0.0, 1.0, 1.0, 1.0)),
    (AdmittanceConfig, "damping", (50.0, -1.0, 50.0, 5.0, 5.0, 5.0)),
    (AdmittanceConfig, "mass", (1.0, 1.0, 1.0)),
    (JointControlConfig, "kp", (600.0,) * 5 + (math.nan,)),
    (JointControlConfig, "filter_cutoff_hz", 0.0),
    (JointControlConfig, "mode", "pid"),
    (JointControlConfig, "torque_limits_nm", (1.0,) * 5 + (-1.0,)),
    (ControllerConfig, "sampling_time_s", -0.001),
    (ControllerConfig, "tare_ticks", 0),
]


@pytest.mark.parametrize(("cls", "field", "value"), BAD, ids=[f"{c.__name__}.{f}={v!r}"
                                                             for c, f, v in BAD])
def test_bad_value_raises_naming_field(cls, field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(cls(), **{field: value})


def test_defaults_carry_paper_values():
    joint = JointControlConfig()
    assert joint.kp == (600.0,) * 6 and joint.kd == (50.0,) * 6
    assert joint.nominal_inertia == (2.0, 1.0, 0.8, 0.25, 0.15, 0.05)
    assert joint.torque_limits_nm == (68.5, 73.0, 27.5, 12.9, 11.0, 7.4)
    assert joint.velocity_limits_rad_s == (1.70, 1.59, 2.12, 2.26, 2.65, 4.56)
    adm = AdmittanceConfig()
    assert adm.mass == (1.0,) * 6 and adm.damping == (50.0, 50.0, 50.0, 5.0, 5.0, 5.0)
    assert ControllerConfig().sampling_time_s == 0.001
    scene = SceneConfig()
    assert scene.peg_diameter_m == 0.020 and scene.clearance_m == 40e-6
    assert scene.hole_radius_m == pytest.approx(0.01002)


def test_substeps_follow_from_timestep():
    assert substeps_per_tick(5e-4, 1e-3) == 2
    assert substeps_per_tick(1e-3, 1e-3) == 1
    assert substeps_per_tick(2e-4, 1e-3) == 5
    with pytest.raises(ValueError, match="does not divide"):
        substeps_per_tick(3e-4, 1e-3)
    with pytest.raises(ValueError, match="does not divide"):
        substeps_per_tick(2e-3, 1e-3)


def test_command_line_assignments_parse_json_without_eval():
    from pih_gym.config import lists_to_tuples, parse_assignments

    parsed = parse_assignments(["friction=0.2", "action_mode=paper", "offset=[1, [2, 3]]",
                                "flag=true", "code=__import__('os')"], "--env-kwargs")
    assert parsed == {"friction": 0.2, "action_mode": "paper", "offset": [1, [2, 3]],
                      "flag": True, "code": "__import__('os')"}
    assert lists_to_tuples(parsed["offset"]) == (1, (2, 3))
    section = parse_assignments(['scene={"hole_offset_m": [0.001, 0]}'], "--env-kwargs")
    assert lists_to_tuples(section["scene"]) == {"hole_offset_m": (0.001, 0)}
    with pytest.raises(ValueError, match="--env-kwargs entries must be key=value"):
        parse_assignments(["friction"], "--env-kwargs")


# The env's flat keyword options (``gymnasium.make`` kwargs → nested configs): each bad value
# raises at construction with a message naming the option (or its nested field) and the value.
ENV_BAD = [
    ("diagonal", (500.0, 500.0, 0.0, 50.0, 50.0, 50.0), "diagonal"),   # non-positive stiffness
    ("diagonal", (500.0, 500.0, math.nan, 50.0, 50.0, 50.0), "diagonal"),
    ("clearance_m", -1e-6, "clearance_m"),                              # peg larger than hole
    ("clearance_m", math.nan, "clearance_m"),
    ("peg_diameter_m", -0.02, "peg_diameter_m"),
    ("timestep_s", 3e-4, "timestep_s"),                                 # does not divide Ts
    ("timestep_s", 2e-3, "timestep_s"),
    ("sampling_time_s", 0.0, "sampling_time_s"),
    ("action_mode", "full", "mode"),
    ("hole_depth_m", 0.005, "hole_depth_m"),                            # shorter than success
    ("success_depth_m", 0.5, "success_depth_m"),
    ("friction", math.nan, "friction"),
    ("friction", -0.1, "friction"),
    ("max_episode_s", 0.0, "max_episode_s"),
    ("max_episode_s", 0.01, "max_episode_s"),                           # < one agent step
    ("control_steps_per_action", 0, "control_steps_per_action"),
    ("control_steps_per_action", 2.5, "control_steps_per_action"),
    ("approach_speed_m_s", -0.005, "approach_speed_m_s"),
    ("start_height_m", math.nan, "start_height_m"),
    ("max_force_n", 0.0, "max_force_n"),
    ("lost_distance_m", -1.0, "lost_distance_m"),
    ("reward_progress", math.nan, "progress"),
    ("reward_force", -1.0, "force"),
    ("hole_offset_half_range_m", math.inf, "hole_offset_half_range_m"),
    ("friction_range", (0.3, 0.1), "friction_range"),
    ("friction_range", (math.nan, 0.1), "friction_range"),
    ("clearance_range_m", (-1e-6, 1e-5), "clearance_range_m"),
    ("hole_tilt_std_rad", math.nan, "hole_tilt_std_rad"),
    ("bias_std_n", -1.0, "bias_std_n"),
    ("sensor.force_noise_std_n", -0.1, "force_noise_std_n"),
    ("randomization.force_noise_std_n", -0.1, "force_noise_std_n"),
    ("controller.joint.filter_cutoff_hz", 0.0, "filter_cutoff_hz"),      # two levels down
    ("coupling_range", 0.0, "coupling_range"),
    ("translational_range", math.nan, "translational_range"),
    ("symmetric_margin", 1.0, "symmetric_margin"),
    ("translational_diagonal", (200.0, 100.0), "translational_diagonal"),
    ("observe_velocity", "yes", "observe_velocity"),
]


@pytest.mark.parametrize(("option", "value", "field"), ENV_BAD,
                         ids=[f"{o}={v!r}" for o, v, _ in ENV_BAD])
def test_bad_env_option_raises_naming_field_and_value(option, value, field):
    from pih_gym.envs.config import PegInHoleConfig

    with pytest.raises(ValueError) as error:
        PegInHoleConfig.from_kwargs(**{option: value})
    message = str(error.value)
    assert field in message
    shown = [value, *value] if isinstance(value, tuple) else [value]  # a pair may name one end
    assert any(repr(v) in message for v in shown), message


def test_unknown_grid_and_unknown_option_are_named():
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.evaluation import grid_locations

    with pytest.raises(ValueError, match=r"'papr'.*dense.*paper"):
        grid_locations("papr")
    with pytest.raises(ValueError, match="frictoin"):
        PegInHoleConfig.from_kwargs(frictoin=0.2)


# ----------------------------------------------------------------------------- overrides
# The dataclass tree is enumerated here, independently of pih_gym.overrides: every field must
# be reachable by its qualified name, and by its flat name when no other field shares it.
def _tree(node, prefix=()):
    """(path, value, is_section) of every node of a config tree, depth first."""
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        section = dataclasses.is_dataclass(value)
        yield (*prefix, f.name), value, section
        if section:
            yield from _tree(value, (*prefix, f.name))


def _leaves(config):
    return {path: value for path, value, section in _tree(config) if not section}


def _default():
    from pih_gym.envs.config import PegInHoleConfig

    return PegInHoleConfig()


#: Fields the generic perturbation below cannot change (strings, None, the peg's pairs).
CHANGED_VALUE = {
    ("action", "mode"): "paper",
    ("controller", "joint", "mode"): "computed_torque",
    ("scene", "peg_diameter_m"): 0.030,
    ("randomization", "friction_range"): (0.1, 0.2),
    ("randomization", "clearance_range_m"): (30e-6, 50e-6),
    ("randomization", "force_noise_std_n"): 0.3,
    ("scene", "contact_time_constant_s"): 0.002,
    ("force_budget_n",): 150.0,
    ("randomization", "force_budget_range_n"): (50.0, 100.0),
    ("reward", "budget_excess_shape"): "saturating",
    ("scene", "face_pads"): "disc",
    ("scene", "face_finish"): "turned",
    ("scene", "plate_finish"): "ground",
    ("scene", "contact_roughness_m"): 2e-6,
    ("scene", "peg_edge_break_m"): 2e-4,
    ("scene", "face_form"): "dish",
    ("scene", "face_form_depth_m"): 1e-6,
    ("randomization", "face_form_depth_range_m"): (0.0, 1e-6),
    ("scene", "wrist_joint_friction_nm"): (0.3, 1.0, 3.3),
    ("scene", "wrist_gear_stiffness_nm_rad"): (8.1e3, 8.1e3),
    ("scene", "wrist_gear_lost_motion_rad"): 2.9e-4,
    ("scene", "wrist_gear_slip_torque_nm"): 0.48,
    ("reward", "force_convex_scale_n"): 100.0,
    ("action", "residual_entries"): ("k_y_rx", "k_x_ry"),
    ("action", "residual_base"): tuple(float(v) for v in range(1, 37)),
    ("stiffness_filter", "k_max_rate_per_s"): 2.0,
    ("stiffness_schedule", "schedule_entries"): ("k_x_ry",),
    ("stiffness_schedule", "schedule_lever_m"): 0.009,
    ("stiffness_schedule", "schedule_delta_set_m"): 0.006,
    ("insertion_depth_m",): 0.02,
    ("insertion_stiffness",): "diagonal",
}
#: Fields that need another one set with them: the budget's uses need a budget; the machined
#: face's fields need the disc of pads (and their partners).
_DISC = {("scene", "face_pads"): "disc"}
NEEDS = {
    **{path: {("force_budget_n",): 150.0} for path in (
        ("randomization", "force_budget_range_n"), ("stop_over_budget",),
        ("observe_force_budget",), ("reward", "force_convex"))},
    ("insertion_stiffness",): {("insertion_depth_m",): 0.02},
    ("scene", "face_finish"): {**_DISC, ("scene", "plate_finish"): "ground"},
    ("scene", "plate_finish"): {**_DISC, ("scene", "face_finish"): "turned"},
    ("scene", "contact_roughness_m"): _DISC,
    ("scene", "peg_edge_break_m"): _DISC,
    ("scene", "face_form"): _DISC,
    ("scene", "face_form_depth_m"): {**_DISC, ("scene", "face_form"): "dish"},
    ("randomization", "face_form_depth_range_m"): {**_DISC, ("scene", "face_form"): "dish"},
    **{("scene", name): {("scene", "wrist_gear_stiffness_nm_rad"): (8.1e3, 8.1e3)}
       for name in ("wrist_gear_lost_motion_rad", "wrist_gear_slip_torque_nm")},
}
#: Other fields an override changes too: the peg takes the paper's clearance of that peg, and
#: the fields of NEEDS.
ALSO_CHANGES = {("scene", "peg_diameter_m"): {("scene", "clearance_m")},
                **{path: set(needed) for path, needed in NEEDS.items()}}


def _candidates(value):
    """Valid-looking alternatives of a default value, first the likeliest."""
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, int):
        return [value + 1]
    if isinstance(value, float):
        return [v for v in (2 * value, 0.5 * value, 1.1 * value, value + 1.0, value + 0.1,
                            value + 1e-3) if v != value]
    if isinstance(value, tuple):
        return [(v, *value[1:]) for v in _candidates(value[0])]
    raise AssertionError(f"no alternative for {value!r}: add it to CHANGED_VALUE")


def _override_each_leaf():
    """(path, value, config) for every leaf: the first alternative value the config accepts."""
    from pih_gym.envs.config import PegInHoleConfig

    out = []
    for path, default in _leaves(_default()).items():
        values = [CHANGED_VALUE[path]] if path in CHANGED_VALUE else _candidates(default)
        for value in values:
            needed = {".".join(p): v for p, v in NEEDS.get(path, {}).items()}
            try:
                config = PegInHoleConfig.from_kwargs(**{".".join(path): value}, **needed)
            except ValueError:
                continue
            out.append((path, value, config))
            break
        else:
            raise AssertionError(f"no override of {'.'.join(path)} was accepted: {values}")
    return out


def test_the_tree_has_the_fields_this_test_knows():
    leaves = _leaves(_default())
    assert len(leaves) == 115
    assert ("controller", "joint", "filter_cutoff_hz") in leaves  # two levels down
    assert set(CHANGED_VALUE) <= set(leaves)


def test_every_field_is_reachable_by_its_qualified_name_and_only_it_changes():
    default = _leaves(_default())
    for path, value, config in _override_each_leaf():
        leaves = _leaves(config)
        assert leaves[path] == value
        changed = {p for p in default if leaves[p] != default[p]}
        assert changed == {path} | ALSO_CHANGES.get(path, set()), path


def test_every_unique_flat_name_is_the_same_override_and_shared_ones_are_refused():
    from collections import defaultdict

    from pih_gym.envs.config import PegInHoleConfig

    by_name = defaultdict(list)
    for path, _, _ in _tree(_default()):
        by_name[path[-1]].append(".".join(path))
    shared = {name for name, paths in by_name.items() if len(paths) > 1}
    assert shared == {"mode", "force_noise_std_n"}
    for path, value, config in _override_each_leaf():
        if path[-1] in shared:
            with pytest.raises(ValueError, match="ambiguous") as error:
                PegInHoleConfig.from_kwargs(**{path[-1]: value})
            assert all(repr(q) in str(error.value) for q in by_name[path[-1]])
        else:
            needed = {p[-1]: v for p, v in NEEDS.get(path, {}).items()}
            assert PegInHoleConfig.from_kwargs(**{path[-1]: value}, **needed) == config, path


def test_sections_take_a_config_object_or_a_dict_of_their_fields():
    from pih_gym.config import JointControlConfig, SceneConfig
    from pih_gym.envs.config import PegInHoleConfig

    base = PegInHoleConfig()
    config = PegInHoleConfig.from_kwargs(scene={"friction": 0.2, "chamfer_m": 1e-4})
    assert config == dataclasses.replace(
        base, scene=dataclasses.replace(base.scene, friction=0.2, chamfer_m=1e-4))
    config = PegInHoleConfig.from_kwargs(controller={"joint": {"filter_cutoff_hz": 15.0},
                                                     "admittance.mass": (2.0,) * 6,
                                                     "mode": "computed_torque"})
    assert config.controller.joint.filter_cutoff_hz == 15.0
    assert config.controller.joint.mode == "computed_torque"  # unique inside controller
    assert config.controller.admittance.mass == (2.0,) * 6
    assert config.controller.sampling_time_s == base.controller.sampling_time_s
    # a section object replaces the section; field overrides apply on top of it
    config = PegInHoleConfig.from_kwargs(scene=SceneConfig(friction=0.3, chamfer_m=2e-4),
                                         friction=0.25)
    assert (config.scene.friction, config.scene.chamfer_m) == (0.25, 2e-4)
    joint = JointControlConfig(filter_cutoff_hz=3.0)
    assert PegInHoleConfig.from_kwargs(joint=joint).controller.joint is joint
    assert PegInHoleConfig.from_kwargs(sensor={"force_noise_std_n": 0.3}).sensor.force_noise_std_n \
        == 0.3


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"scene": None}, r"'scene' is the 'scene' section: give a SceneConfig or a dict"),
    ({"controller": 3}, r"ControllerConfig or a dict of its fields.*got 3"),
    ({"controller": {"joint": "fast"}}, r"'controller\.joint' section.*got 'fast'"),
    ({"scene": _default().sensor}, r"give a SceneConfig.*SensorConfig"),
    ({"friction": 0.2, "scene": {"friction": 0.3}}, r"'scene\.friction' is given twice"),
    ({"friction": 0.2, "scene.friction": 0.3}, r"given twice: as 'friction' and as"),
    ({"action_mode": "paper", "action.mode": "paper"}, "given twice"),
    ({"frictoin": 0.2}, r"unknown PegInHole option 'frictoin'; did you mean 'friction'"),
    ({"controller.joint.filter_cutof_hz": 1.0},
     r"did you mean 'controller\.joint\.filter_cutoff_hz'"),
    ({"scene": {"frction": 0.2}}, r"'frction' in 'scene'; did you mean 'friction'"),
    ({"scene": {1: 0.2}}, "names must be strings, got 1"),
    ({"mode": "paper"}, r"'mode' is ambiguous: it names 'action\.mode' or "
                        r"'controller\.joint\.mode'"),
    ({"force_noise_std_n": 0.3}, r"'randomization\.force_noise_std_n' or "
                                 r"'sensor\.force_noise_std_n'"),
    ({"scene.friction.x": 0.2}, "unknown PegInHole option 'scene.friction.x'"),
])
def test_bad_overrides_are_refused_with_the_fix(kwargs, message):
    from pih_gym.envs.config import PegInHoleConfig

    with pytest.raises(ValueError, match=message):
        PegInHoleConfig.from_kwargs(**kwargs)


def test_the_overrides_the_repo_uses_keep_working():
    from pih_gym.envs.config import PegInHoleConfig, override_names

    config = PegInHoleConfig.from_kwargs(
        peg_diameter_m=0.030, clearance_m=420e-6, friction=0.25, action_mode="paper",
        control_steps_per_action=25, reward_progress=50.0, reward_failure=0.0,
        filter_cutoff_hz=15.0, diagonal=(400.0,) * 3 + (40.0,) * 3, torque_noise_std_nm=0.0,
        hole_offset_half_range_m=0.0, max_episode_s=60.0)
    assert (config.scene.peg_diameter_m, config.scene.clearance_m) == (0.030, 420e-6)
    assert config.action.mode == "paper" and config.reward.progress == 50.0
    assert config.reward.failure == 0.0 and config.controller.joint.filter_cutoff_hz == 15.0
    assert config.max_episode_steps == 2400
    names = override_names()
    assert {"action_mode", "reward_success", "scene.friction", "friction",
            "controller.joint.filter_cutoff_hz", "filter_cutoff_hz"} <= set(names)
    assert "mode" not in names and "force_noise_std_n" not in names


def test_overrides_of_a_config_keep_its_other_fields():
    # PegInHoleEnv(config, **kwargs) passes the config's top-level fields, then the kwargs
    from pih_gym.envs.config import PegInHoleConfig

    custom = PegInHoleConfig.from_kwargs(chamfer_m=2e-4, filter_cutoff_hz=15.0, friction=0.3)
    top = {f.name: getattr(custom, f.name) for f in dataclasses.fields(custom)}
    config = PegInHoleConfig.from_kwargs(**{**top, "friction": 0.2})
    assert config == custom.with_overrides(friction=0.2)
    assert (config.scene.chamfer_m, config.scene.friction) == (2e-4, 0.2)
    assert config.controller.joint.filter_cutoff_hz == 15.0


# ----------------------------------------------------------------------------- peg ↔ clearance
def test_the_peg_brings_the_papers_clearance_unless_one_is_given():
    from pih_gym.envs.config import PAPER_CLEARANCES_M, PegInHoleConfig, paper_clearance_m

    assert dict(PAPER_CLEARANCES_M) == {0.020: 40e-6, 0.030: 420e-6}
    assert PegInHoleConfig.from_kwargs(peg_diameter_m=0.030).scene.clearance_m == 420e-6
    assert PegInHoleConfig.from_kwargs(**{"scene.peg_diameter_m": 0.030}).scene.clearance_m \
        == 420e-6
    assert PegInHoleConfig.from_kwargs(scene={"peg_diameter_m": 0.030}).scene.clearance_m \
        == 420e-6
    thirty = PegInHoleConfig.from_kwargs(peg_diameter_m=0.030)
    assert thirty.with_overrides(peg_diameter_m=0.020).scene.clearance_m == 40e-6
    given = PegInHoleConfig.from_kwargs(peg_diameter_m=0.030, clearance_m=100e-6)
    assert given.scene.clearance_m == 100e-6
    # the same diameter again is no change of peg: a custom clearance stays
    assert given.with_overrides(peg_diameter_m=0.030).scene.clearance_m == 100e-6
    odd = PegInHoleConfig.from_kwargs(peg_diameter_m=0.025, clearance_m=100e-6)
    assert odd.scene.peg_diameter_m == 0.025
    with pytest.raises(ValueError, match=r"peg_diameter_m=0\.025 is not one of the paper's "
                                         r"pegs.*give its clearance_m"):
        PegInHoleConfig.from_kwargs(peg_diameter_m=0.025)
    assert paper_clearance_m(0.02) == 40e-6
    with pytest.raises(ValueError, match=r"peg_diameter_m must be > 0, got -0\.02"):
        paper_clearance_m(-0.02)


def test_env_overrides_apply_on_top_of_the_given_config_not_the_defaults():
    """``PegInHoleEnv(config, scene={...})`` changes the named fields of ``config``'s scene and
    keeps its others (it used to rebuild the section from the defaults)."""
    from pih_gym.envs.config import PegInHoleConfig
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    base = PegInHoleConfig().with_overrides(peg_diameter_m=0.03, friction=0.2)
    config = PegInHoleEnv.resolve_config(base, scene={"hole_depth_m": 0.025})
    assert config.scene.hole_depth_m == 0.025
    assert (config.scene.peg_diameter_m, config.scene.clearance_m, config.scene.friction) == (
        0.03, 420e-6, 0.2)
    assert PegInHoleEnv.resolve_config(base) is base
    assert PegInHoleEnv.resolve_config(None, friction=0.3).scene.friction == 0.3


def test_contact_time_constant_reaches_the_compiled_model_and_is_validated():
    from pih_gym.config import SceneConfig
    from pih_gym.sim.plant import Plant

    default, soft = Plant(SceneConfig()), Plant(SceneConfig(contact_time_constant_s=0.003))
    assert default.model.npair > 0
    assert np.all(default.model.pair_solref[:, 0] == 2 * SceneConfig().timestep_s)
    assert np.all(soft.model.pair_solref[:, 0] == 0.003)
    assert np.all(soft.model.pair_solref[:, 1] == 1.0)
    with pytest.raises(ValueError, match=r"contact_time_constant_s must be at least 2 · "
                                         r"timestep_s = 0.001 s"):
        SceneConfig(contact_time_constant_s=5e-4)
