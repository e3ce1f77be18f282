"""Config validation: every constrained field refuses a bad value, naming field and value."""

from __future__ import annotations

import dataclasses
import math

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
