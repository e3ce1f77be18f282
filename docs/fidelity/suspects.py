"""Paper-grid runs of the analytic design with one physics suspect changed at a time.

Usage (from the worktree root, PYTHONPATH=$PWD):

    python docs/fidelity/suspects.py SUSPECT [--mu 0 0.1] [--peg 20 30] [--out docs/fidelity/runs]

Each suspect is applied inside this process only (monkeypatching the config factory or a scene
constant); no package default changes. The grid, seeds (``evaluate``'s seed 0) and horizon
(60 s) are the same for every suspect, so the tables compare like with like. Writes
``<out>/<suspect>_mu<μ>.csv`` (evaluation.CSV_COLUMNS + outcome) as each μ finishes.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from pih_gym import evaluation
from pih_gym.sim import scene as scene_mod

HORIZON_S = 60.0
#: K1 of joints 4 and 5 the wrist gear suspects trace [N·m/rad] (parts.md: size 17, ratio 50).
GEAR_K1 = (8.1e3, 8.1e3)


def patch_config(transform):
    """Wrap ``PegInHoleEnv.resolve_config`` (what every env's constructor resolves its config
    with) so every env config passes through ``transform``."""
    from pih_gym.envs.peg_in_hole import PegInHoleEnv

    original = PegInHoleEnv.resolve_config

    def resolve_config(config=None, **kwargs):
        return transform(original(config, **kwargs))

    PegInHoleEnv.resolve_config = staticmethod(resolve_config)


def _controller(cfg, **changes):
    return dataclasses.replace(cfg, controller=dataclasses.replace(cfg.controller, **changes))


def _admittance(**changes):
    def transform(cfg):
        adm = dataclasses.replace(cfg.controller.admittance, **changes)
        return _controller(cfg, admittance=adm)
    return transform


def _joint(**changes):
    def transform(cfg):
        joint = dataclasses.replace(cfg.controller.joint, **changes)
        return _controller(cfg, joint=joint)
    return transform


def _critical_rot_damping(cfg):
    """ζ = 1 for the rotational admittance modes: d = 2 sqrt(m k) with the config's diagonal."""
    m = cfg.controller.admittance.mass
    k = cfg.action.diagonal
    damping = tuple(cfg.controller.admittance.damping[:3]) + tuple(
        2.0 * float(np.sqrt(m[i] * k[i])) for i in range(3, 6))
    adm = dataclasses.replace(cfg.controller.admittance, damping=damping)
    return _controller(cfg, admittance=adm)


def _contact_softness(time_constant_s=None, solimp_width_m=None, dmin=None):
    def apply():
        if time_constant_s is not None:
            scene_mod.contact_solref = lambda scene: [time_constant_s, 1.0]
        solimp = list(scene_mod.CONTACT_SOLIMP)
        if solimp_width_m is not None:
            solimp[2] = solimp_width_m
        if dmin is not None:
            solimp[0] = dmin
        scene_mod.CONTACT_SOLIMP = solimp
    return apply


def _joint_friction(frictionloss_nm):
    """Coulomb friction (MuJoCo ``frictionloss``) of the plant's six joints; the controller's
    model does not know it (as on a real arm). Default: 0.05 N·m on every joint."""
    def apply():
        from pih_gym.sim import plant as plant_mod
        original = plant_mod.build_scene_spec

        def build(scene):
            spec = original(scene)
            for j, value in enumerate(frictionloss_nm):
                spec.joint(f"joint{j + 1}").frictionloss = float(value)
            return spec
        plant_mod.build_scene_spec = build
    return apply


def _wrench_filter(cutoff_hz):
    """First-order low-pass of the raw wrist reading (what a sensor's or controller's filter
    does), cutoff ``cutoff_hz``, exact for a held input at the 1 ms tick; the filter state
    starts at the first reading after each plant reset."""
    def apply():
        from pih_gym.sim import batch as batch_mod
        from pih_gym.sim import plant as plant_mod
        alpha = 1.0 - float(np.exp(-2.0 * np.pi * cutoff_hz * 1e-3))
        plant_cls = plant_mod.Plant
        reset, read = plant_cls.reset, plant_cls.read_robot_interface
        batch_read = batch_mod.PlantBatch.read_robot_interface

        def filtered(plant, reading):
            state = getattr(plant, "_diag_lpf", None)
            if state is None:
                plant._diag_lpf = reading.copy()
            else:
                state += alpha * (reading - state)
                reading[:] = state

        def plant_reset(self, *args, **kwargs):
            self._diag_lpf = None
            return reset(self, *args, **kwargs)

        def plant_read(self, q_out, v_out, reading_out):
            read(self, q_out, v_out, reading_out)
            filtered(self, reading_out)

        def batch_read_filtered(self, active, q_out, v_out, reading_out):
            batch_read(self, active, q_out, v_out, reading_out)
            for i in np.flatnonzero(active):
                filtered(self.plants[i], reading_out[i])

        plant_cls.reset = plant_reset
        plant_cls.read_robot_interface = plant_read
        batch_mod.PlantBatch.read_robot_interface = batch_read_filtered
    return apply


#: Coulomb friction of 5 % of the Table I torque limits per joint [N·m].
FRICTION_5PCT = tuple(0.05 * v for v in (68.5, 73.0, 27.5, 12.9, 11.0, 7.4))


def _no_noise(cfg):
    return dataclasses.replace(cfg, sensor=dataclasses.replace(
        cfg.sensor, force_noise_std_n=0.0, torque_noise_std_nm=0.0))


SUSPECTS = {
    # name: (extra env kwargs, config transform or None, scene patch or None, note)
    "baseline": ({}, None, None, "defaults"),
    "rot_zeta1": ({}, _critical_rot_damping, None,
                  "rotational admittance damping 5 -> 2 sqrt(M K) = 14.1 N·m·s/rad (ζ = 1)"),
    "rot_k150": ({"diagonal": [500, 500, 500, 150, 150, 150], "coupling_range": 1e6}, None,
                 None, "rotational diagonal 150 N·m/rad (ζ 0.20), cross compliance unchanged"),
    "rot_k500": ({"diagonal": [500, 500, 500, 500, 500, 500], "coupling_range": 1e6}, None,
                 None, "rotational diagonal 500 N·m/rad (ζ 0.11), cross compliance unchanged"),
    "rot_k500_zeta1": ({"diagonal": [500, 500, 500, 500, 500, 500], "coupling_range": 1e6},
                       _critical_rot_damping, None, "rotational diagonal 500 and ζ = 1"),
    "soft_contact": ({}, None, _contact_softness(time_constant_s=0.005),
                     "contact solref time constant 1 ms -> 5 ms (softer normal)"),
    "dob_15hz": ({}, _joint(filter_cutoff_hz=15.0), None, "observer cutoff 1.5 -> 15 Hz"),
    "dob_5hz": ({}, _joint(filter_cutoff_hz=5.0), None,
                "observer cutoff 1.5 -> 5 Hz (diagnostic: is the y-lag the observer's?)"),
    "accel_ff": ({}, _joint(acceleration_feedforward=True), None,
                 "admittance acceleration fed forward to the joint PD"),
    "joint_gains_x4": ({}, _joint(kp=(2400.0,) * 6, kd=(100.0,) * 6), None,
                       "joint PD Kp 600 -> 2400, Kd 50 -> 100 (ω 49 rad/s, ζ 1)"),
    "no_noise": ({}, _no_noise, None, "sensor noise off"),
    "ik3": ({}, lambda cfg: _controller(cfg, ik_iterations=3), None,
            "3 Newton steps of inverse kinematics per tick instead of 1"),
    "joint_friction": ({}, None, _joint_friction(FRICTION_5PCT),
                       "joint Coulomb friction 0.05 N·m -> 5 % of the Table I torque limits "
                       "(3.4, 3.7, 1.4, 0.65, 0.55, 0.37 N·m)"),
    "wrist_friction": ({"wrist_joint_friction_nm": FRICTION_5PCT[3:]}, None, None,
                       "Coulomb friction of joints 4-6 only at 5 % of their limits"),
    "wrench_lpf_1.5hz": ({}, None, _wrench_filter(1.5),
                         "first-order low-pass of the wrist reading at g = 1.5 Hz"),
    "wrench_lpf_15hz": ({}, None, _wrench_filter(15.0),
                        "first-order low-pass of the wrist reading at 15 Hz"),
    "soft_contact_2ms": ({}, None, _contact_softness(time_constant_s=0.002),
                         "contact solref time constant 1 ms -> 2 ms"),
    "soft_contact_3ms": ({}, None, _contact_softness(time_constant_s=0.003),
                         "contact solref time constant 1 ms -> 3 ms"),
    "computed_torque": ({}, _joint(mode="computed_torque"), None,
                        "computed-torque joint control (full M(q)) instead of diagonal I"),
    # The config option (docs/fidelity/parts.md, "Wrist gear friction": its sourced values).
    **{f"wrist_gear_friction_{value:g}": (
        {"wrist_joint_friction_nm": (value,) * 3}, None, None,
        f"joints 4-6 Coulomb friction 0.05 -> {value:g} N·m (SceneConfig.wrist_joint_friction_nm)")
       for value in (0.3, 1.0, 3.3)},
    # The config option (parts.md, "Wrist gear compliance and lost motion": its traced values).
    "wrist_gear_k1": (
        {"wrist_gear_stiffness_nm_rad": GEAR_K1}, None, None,
        "joints 4-5 gears: K1 0.81e4 N·m/rad at the wrist centre, no lost motion"),
    "wrist_gear_k1_zeta0.1": (
        {"wrist_gear_stiffness_nm_rad": GEAR_K1, "wrist_gear_damping_ratio": 0.1}, None,
        None, "as wrist_gear_k1, the gear modes' damping ratio 0.05 -> 0.1"),
    **{f"wrist_gear_lost_motion_slip{slip:g}": (
        {"wrist_gear_stiffness_nm_rad": GEAR_K1, "wrist_gear_lost_motion_rad": 2.9e-4,
         "wrist_gear_slip_torque_nm": slip}, None, None,
        f"as wrist_gear_k1 with 1 arcmin of lost motion, slip torque {slip:g} N·m")
       for slip in (0.48, 0.0)},
    "wrist_gear_soft_free_play": (
        {"wrist_gear_stiffness_nm_rad": (3.4e3, 3.4e3), "wrist_gear_lost_motion_rad": 2.9e-4},
        None, None, "the range's softest gear (size 14, K1 0.34e4 N·m/rad) with 1 arcmin of "
        "free play: the most the gears can give"),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("suspect", choices=sorted(SUSPECTS))
    parser.add_argument("--mu", type=float, nargs="+", default=[0.0, 0.1])
    parser.add_argument("--peg", type=int, nargs="+", default=[20, 30])
    parser.add_argument("--out", default="docs/fidelity/runs")
    parser.add_argument("--horizon", type=float, default=HORIZON_S)
    args = parser.parse_args(argv)
    extra, transform, scene_patch, note = SUSPECTS[args.suspect]
    if transform is not None:
        patch_config(transform)
    if scene_patch is not None:
        scene_patch()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for mu in args.mu:
        kwargs = {"max_episode_s": args.horizon, "friction": mu, **extra}
        start = time.monotonic()
        results = evaluation.evaluate(["analytic"], pegs=args.peg, grid="paper", trials=1,
                                      seed=0, env_kwargs=kwargs, workers=1, progress=True,
                                      record_location=None, env_version=0)
        path = out / f"{args.suspect}_mu{mu:g}.csv"
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow([*evaluation.CSV_COLUMNS, "outcome"])
            for r in results:
                row = r.csv_row()
                writer.writerow([*(row[c] for c in evaluation.CSV_COLUMNS), r.outcome])
        meta = {"suspect": args.suspect, "note": note, "env_kwargs": kwargs,
                "pegs": args.peg, "grid": "paper", "trials": 1, "seed": 0,
                "command": " ".join(sys.argv), "wall_s": round(time.monotonic() - start, 1)}
        path.with_suffix(".json").write_text(json.dumps(meta, indent=1) + "\n")
        ok = sum(r.success for r in results)
        print(f"{args.suspect} mu={mu:g}: {ok}/{len(results)} inserted "
              f"({meta['wall_s']} s) -> {path}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
