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
