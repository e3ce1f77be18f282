"""Trace one analytic-design episode tick by tick, with the plant's ground truth beside the
controller's view, and summarise what the contact does.

Usage (worktree root, PYTHONPATH=$PWD):

    python docs/fidelity/trace.py --peg 20 --offset -5 -5 --mu 0 [--suspect NAME]
        [--horizon 60] [--out docs/fidelity/traces]

The episode is the evaluation's: same env, same reset seed (``evaluation.episode_seed(0,
location index, 0)``), the same vertical command and K; only the ticks are run here one by one
(``ClosedLoop.tick``, the compiled controller path) so every tick can be recorded. It ends at
success (tip 10 mm deep), at the horizon, or when the env's failure rules would end it (the
50-tick mean force above ``max_force_n``, tip lost). ``--suspect`` applies one of
``suspects.py``'s changes first.

Per tick (``<out>/<name>.npz``, not committed: ~30 MB each): time; command, admittance target
and true tip position in the hole frame; true tip tilt (rotation vector from the start pose);
ΔX and ΔẊ; the measured tip wrench; the true contact wrench about the tip; contact counts,
normal-force sums and centre of pressure of the face pads; pads on the rim edge; wall
contacts; deepest penetration; joint torques, saturation flags, q_cmd − q, the observer's
disturbance estimate.

Offset-frame quantities: ``u`` is the unit vector from the tip to the hole axis (in the hole
plane). ``tau_d = τ_y u_x − τ_x u_y`` is the moment component the design turns into motion
toward the hole (flat-face theory: ``+f_z l(δ)``; resting on the crescent's tips at ``a``:
``−a f_z``); ``theta_d`` the same combination of the tilt (> 0: the hole side of the face
down); ``cop_u`` the face centre of pressure along ``u`` (theory: ``−l``).

Summary (``<out>/<name>.json``): for the part of the episode with the face on the plate
(from 2 s after first contact to the end or to the drop into the hole): tilt amplitude and
dominant frequency, fractions of time per contact state, mean tau_d against f_z l(δ), mean
lateral ΔX against the quasi-static C·F and the theory's drive, x vs y.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import suspects

from pih_gym import stiffness as st
from pih_gym.control.robot_model import rotation_error
from pih_gym.evaluation import episode_seed, grid_locations, make_env
from pih_gym.policies import load_policy

FIELDS = (
    ["t"] + [f"cmd_{a}" for a in "xyz"] + [f"target_{a}" for a in "xyz"]
    + [f"tip_{a}" for a in "xyz"] + [f"tilt_{a}" for a in "xyz"]
    + [f"dX_{a}" for a in ("x", "y", "z", "rx", "ry", "rz")]
    + [f"dV_{a}" for a in ("x", "y", "z", "rx", "ry", "rz")]
    + [f"F_{a}" for a in ("x", "y", "z", "tx", "ty", "tz")]
    + [f"C_{a}" for a in ("x", "y", "z", "tx", "ty", "tz")]
    + ["n_face", "n_edge", "n_wall", "fn_face", "fn_edge", "fn_wall", "n_loaded", "cop_u",
       "cop_v", "cop_span", "edge_fu", "pen"]
    + [f"tau{j}" for j in range(6)] + [f"sat{j}" for j in range(6)]
    + [f"qerr{j}" for j in range(6)] + [f"dob{j}" for j in range(6)]
)
IDX = {name: i for i, name in enumerate(FIELDS)}


def contact_details(model, data, peg_geoms, pad_geoms, tip, hole_pos, hole_rot, u):
    """Per-category contact counts, normal-force sums, the pads' centre of pressure along u
    (and across, v) relative to the tip, the spread of loaded pads along u, the lateral force
    along u from rim-edge contacts, and the deepest penetration. Positions in the hole frame."""
    v = np.array([-u[1], u[0]])
    n_face = n_edge = n_wall = 0
    fn_face = fn_edge = fn_wall = 0.0
    cop = np.zeros(2)
    loaded = []
    edge_fu = 0.0
    pen = 0.0
    frame_force = np.zeros(6)
    wrench = np.zeros(6)  # true contact wrench on the peg about the tip, world axes
    tip_local = hole_rot.T @ (tip - hole_pos)
    for i in range(data.ncon):
        con = data.contact[i]
        g1, g2 = int(con.geom[0]), int(con.geom[1])
        if g1 in peg_geoms:
            peg, sign = g1, -1.0
        elif g2 in peg_geoms:
            peg, sign = g2, 1.0
        else:
            continue
        pen = max(pen, -float(con.dist))
        mujoco.mj_contactForce(model, data, i, frame_force)
        frame = con.frame.reshape(3, 3)
        force = sign * (frame.T @ frame_force[:3])  # world force on the peg
        wrench[:3] += force
        wrench[3:] += np.cross(con.pos - tip, force)
        normal = sign * frame[0]  # contact normal pointing into the peg
        fl = hole_rot.T @ force
        nl = hole_rot.T @ normal
        p = hole_rot.T @ (con.pos - hole_pos) - tip_local  # from the tip, hole frame
        fn = abs(float(frame_force[0]))
        if peg in pad_geoms:
            if abs(nl[2]) > 0.95:
                n_face += 1
                fn_face += fn
                cop += fn * p[:2]
                loaded.append((fn, float(p[:2] @ u)))
            else:
                n_edge += 1
                fn_edge += fn
                edge_fu += float(fl[:2] @ u)
        else:
            n_wall += 1
            fn_wall += fn
    if fn_face > 0:
        cop /= fn_face
        big = [pu for f, pu in loaded if f > 0.05 * fn_face]
        span = (max(big) - min(big)) if big else 0.0
        n_loaded = len(big)
    else:
        cop[:] = np.nan
        span = 0.0
        n_loaded = 0
    return wrench, (n_face, n_edge, n_wall, fn_face, fn_edge, fn_wall, n_loaded,
                    float(cop @ u), float(cop @ v), span, edge_fu, pen)


def run(peg_mm: int, offset_mm: tuple[float, float], mu: float, horizon_s: float,
        suspect: str = "baseline", max_ticks: int | None = None, env_version: int = 0,
        reset_options: dict | None = None):
    extra, transform, scene_patch, _ = suspects.SUSPECTS[suspect]
    if transform is not None:
        suspects.patch_config(transform)
    if scene_patch is not None:
        scene_patch()
    kwargs = {"max_episode_s": horizon_s, "friction": mu, **extra}
    gym_env = make_env("analytic", peg_mm, kwargs, version=env_version)
    env = gym_env.unwrapped
    policy = load_policy("analytic", gym_env)
    locations = grid_locations("paper")
    index = locations.index(tuple(float(v) for v in offset_mm))
    seed = episode_seed(0, index, 0)
    obs, reset_info = gym_env.reset(seed=seed, options={"hole_offset": (1e-3 * offset_mm[0],
                                                                        1e-3 * offset_mm[1]),
                                                        **(reset_options or {})})
    action, _ = policy.predict(obs)
    env.apply_action(action)
    cfg = env.config
    loop = env.loop
    plant, controller = loop.plant, loop.controller
    model, data = plant.model, plant.data
    tool = model.body("tool").id
    peg_geoms = {g for g in range(model.ngeom) if model.geom_bodyid[g] == tool}
    pad_geoms = {g for g in peg_geoms if model.geom(g).name.startswith("peg_pad")}
    hole_pos, hole_rot = plant.hole_pose()
    start_rot = env.approach.rotation
    adm = controller.admittance
    joint = controller.joint
    n_ticks = round(horizon_s / cfg.controller.sampling_time_s)
    if max_ticks is not None:
        n_ticks = min(n_ticks, max_ticks)
    rec = np.full((n_ticks, len(FIELDS)), np.nan)
    scene = cfg.scene
    window = cfg.control_steps_per_action
    force_sum, force_count, outcome, success_t = 0.0, 0, "timeout", None
    k = n_ticks
    for k in range(n_ticks):
        t = loop.time_s - env.episode_start_s
        command = env.approach(t)
        ok = loop.tick(command)
        tip, rot = plant.tip_pose()
        tip_l = hole_rot.T @ (tip - hole_pos)
        lateral_vec = -tip_l[:2]
        u = lateral_vec / max(np.linalg.norm(lateral_vec), 1e-9)
        row = rec[k]
        row[0] = t + cfg.controller.sampling_time_s
        row[1:4] = hole_rot.T @ (command.position - hole_pos)
        row[4:7] = hole_rot.T @ (command.position + adm.displacement[:3] - hole_pos)
        row[7:10] = tip_l
        row[10:13] = rotation_error(rot, start_rot)
        row[13:19] = adm.displacement
        row[19:25] = adm.velocity
        row[25:31] = controller.wrench
        row[31:37], row[37:49] = contact_details(model, data, peg_geoms, pad_geoms, tip,
                                                 hole_pos, hole_rot, u)
        row[49:55] = controller.batch.torques[controller.index]
        row[55:61] = joint.saturated
        row[61:67] = controller.q_cmd - plant.joint_positions()
        row[67:73] = joint.disturbance
        f = float(np.linalg.norm(controller.wrench[:3]))
        force_sum += f
        force_count += 1
        if not ok:
            outcome = "diverged"
            break
        if force_count == window:
            lateral = float(np.hypot(*tip_l[:2]))
            depth = 0.0 if lateral > scene.hole_radius_m else max(0.0, -tip_l[2])
            if depth >= cfg.success_depth_m and lateral < 0.5 * scene.peg_radius_m:
                outcome, success_t = "success", row[0]
                break
            if force_sum / force_count > cfg.max_force_n:
                outcome = "force"
                break
            if lateral > cfg.lost_distance_m:
                outcome = "lost"
                break
            force_sum, force_count = 0.0, 0
    rec = rec[: k + 1]
    info = {"peg_mm": peg_mm, "offset_mm": list(offset_mm), "mu": mu, "suspect": suspect,
            "env_id": gym_env.spec.id if gym_env.spec else None,
            "hole_tilt_rad": [float(v) for v in reset_info["hole_tilt_rad"]],
            "face_form_depth_m": float(reset_info["face_form_depth_m"]),
            "seed": seed, "outcome": outcome, "insertion_time_s": success_t,
            "stiffness": controller.stiffness.tolist(),
            "peg_radius_m": scene.peg_radius_m, "hole_radius_m": scene.hole_radius_m,
            "pad_ring_m": scene.peg_radius_m - scene.pad_radius_m,
            "command_depth_m": cfg.command_depth_m}
    gym_env.close()
    return rec, info


def dominant_frequency(signal: np.ndarray, dt: float, fmin: float = 0.2) -> tuple[float, float]:
    """Frequency [Hz] of the largest FFT peak above ``fmin`` and its amplitude."""
    x = signal - np.mean(signal)
    if len(x) < 16:
        return math.nan, math.nan
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x)))) * 4.0 / len(x)
    freq = np.fft.rfftfreq(len(x), dt)
    keep = freq >= fmin
    i = int(np.argmax(spec[keep]))
    return float(freq[keep][i]), float(spec[keep][i])


def summarise(rec: np.ndarray, info: dict) -> dict:
    """The quantities of the module docstring over the on-plate window."""
    c = IDX
    dt = float(np.median(np.diff(rec[:, c["t"]])))
    r, R = info["peg_radius_m"], info["hole_radius_m"]
    ring = info["pad_ring_m"]
    tip = rec[:, [c["tip_x"], c["tip_y"]]]
    lateral = np.hypot(tip[:, 0], tip[:, 1])
    fn_total = rec[:, c["fn_face"]] + rec[:, c["fn_edge"]] + rec[:, c["fn_wall"]]
    contact = np.flatnonzero(fn_total > 0.5)
    out = dict(info)
    out.pop("stiffness")
    if not len(contact):
        out["note"] = "no contact"
        return out
    first = rec[contact[0], c["t"]]
    in_hole = np.flatnonzero((lateral < R - r + 1e-4) | (rec[:, c["tip_z"]] < -2e-4))
    end = rec[in_hole[0], c["t"]] if len(in_hole) else rec[-1, c["t"]]
    sel = (rec[:, c["t"]] >= first + 2.0) & (rec[:, c["t"]] < end)
    out["first_contact_s"] = float(first)
    out["window_s"] = [float(first + 2.0), float(end)]
    if sel.sum() < 100:
        out["note"] = "window too short"
        return out
    w = rec[sel]
    lat = lateral[sel]
    u = -w[:, [c["tip_x"], c["tip_y"]]] / lat[:, None]
    tau_d = w[:, c["F_ty"]] * u[:, 0] - w[:, c["F_tx"]] * u[:, 1]
    tau_d_true = w[:, c["C_ty"]] * u[:, 0] - w[:, c["C_tx"]] * u[:, 1]
    theta_d = w[:, c["tilt_y"]] * u[:, 0] - w[:, c["tilt_x"]] * u[:, 1]
    fz = w[:, c["F_z"]]
    l_delta = np.array([st.centre_of_pressure_distance(d, r, R) if d > R - r else 0.0
                        for d in lat])
    # contact states of the face
    cop_u = w[:, c["cop_u"]]
    a_ring = (lat**2 + ring**2 - R**2) / (2 * lat)  # where the pad ring crosses the hole edge
    fn_face = w[:, c["fn_face"]]
    none = fn_face < 0.5
    tips = ~none & (cop_u > 0.0)
    back = ~none & (cop_u < -0.85 * ring)
    crescent = ~none & ~tips & ~back
    flat = crescent & (cop_u <= -0.7 * l_delta)  # the theory's state: CoP near −l
    partial = crescent & ~flat  # tilted toward the hole, CoP between −0.7 l and the tip
    f_freq, f_amp = dominant_frequency(theta_d, dt)
    K = np.array(info["stiffness"])
    C = st.compliance(K)
    mean_F = w[:, c["F_x"]:c["F_tz"] + 1].mean(axis=0)
    qs = C @ mean_F
    dX = w[:, c["dX_x"]:c["dX_rz"] + 1]
    drive_u = dX[:, 0] * u[:, 0] + dX[:, 1] * u[:, 1]
    c_cross = abs(C[st.X, st.RY])
    theory_drive = c_cross * fz * l_delta
    out.update({
        "lateral_start_mm": float(1e3 * lat[0]), "lateral_end_mm": float(1e3 * lat[-1]),
        "fz_mean_n": float(fz.mean()),
        "tilt_d_mean_mrad": float(1e3 * theta_d.mean()),
        "tilt_d_std_mrad": float(1e3 * theta_d.std()),
        "tilt_d_p2p_mrad": float(1e3 * (np.percentile(theta_d, 99) - np.percentile(theta_d, 1))),
        "tilt_d_freq_hz": f_freq, "tilt_d_fft_amp_mrad": 1e3 * f_amp,
        "frac_no_face_contact": float(none.mean()), "frac_tips": float(tips.mean()),
        "frac_crescent": float(crescent.mean()), "frac_back_edge": float(back.mean()),
        "frac_flat": float(flat.mean()), "frac_partial": float(partial.mean()),
        "frac_rim_edge_contact": float((w[:, c["n_edge"]] > 0).mean()),
        "frac_wall_contact": float((w[:, c["n_wall"]] > 0).mean()),
        "cop_u_mean_mm": float(1e3 * np.nanmean(cop_u)),
        "minus_l_mean_mm": float(-1e3 * l_delta.mean()),
        "a_ring_mean_mm": float(1e3 * a_ring.mean()),
        "tau_d_mean_nm": float(tau_d.mean()), "tau_d_true_mean_nm": float(tau_d_true.mean()),
        "fz_l_mean_nm": float((fz * l_delta).mean()),
        "moment_fraction": float(tau_d.mean() / (fz * l_delta).mean()),
        "tau_d_std_nm": float(tau_d.std()),
        "drive_u_mean_mm": float(1e3 * drive_u.mean()),
        "theory_drive_mean_mm": float(1e3 * theory_drive.mean()),
        "dX_mean_mm": [float(1e3 * v) for v in dX[:, :3].mean(axis=0)],
        "qs_CF_mm": [float(1e3 * v) for v in qs[:3]],
        "dX_rot_mean_mrad": [float(1e3 * v) for v in dX[:, 3:].mean(axis=0)],
        "tilt_mean_mrad": [float(1e3 * v) for v in w[:, [c["tilt_x"], c["tilt_y"]]].mean(0)],
        "tracking_rot_err_mrad": [
            float(1e3 * v) for v in (w[:, [c["tilt_x"], c["tilt_y"]]]
                                     - w[:, [c["dX_rx"], c["dX_ry"]]]).std(axis=0)],
        "target_minus_tip_mm": [float(1e3 * v) for v in (
            w[:, [c["target_x"], c["target_y"]]] - w[:, [c["tip_x"], c["tip_y"]]]).mean(0)],
        "dX_x_freq_hz": dominant_frequency(dX[:, 0], dt)[0],
        "dX_y_freq_hz": dominant_frequency(dX[:, 1], dt)[0],
        "dX_x_std_mm": float(1e3 * dX[:, 0].std()), "dX_y_std_mm": float(1e3 * dX[:, 1].std()),
        "torque_saturated_frac": float(w[:, c["sat0"]:c["sat5"] + 1].max(axis=1).mean()),
        "max_abs_torque_nm": [float(v) for v in np.abs(w[:, c["tau0"]:c["tau5"] + 1]).max(0)],
        "penetration_max_um": float(1e6 * np.nanmax(w[:, c["pen"]])),
        "penetration_mean_um": float(1e6 * np.nanmean(w[:, c["pen"]])),
        "peak_force_n": float(np.nanmax(np.linalg.norm(rec[:, c["F_x"]:c["F_z"] + 1], axis=1))),
    })
    return out


def resummarise(raw: Path, out: Path) -> None:
    """Rebuild every summary JSON from the per-tick npz files."""
    for path in sorted(raw.glob("*.npz")):
        d = np.load(path)
        rec = d["rec"].astype(float)
        if list(d["fields"]) != FIELDS:
            continue
        summary = summarise(rec, json.loads(str(d["info"])))
        (out / f"{path.stem}.json").write_text(json.dumps(summary, indent=1) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resummarise", action="store_true",
                        help="only rebuild the summaries from the npz files in --raw")
    parser.add_argument("--peg", type=int, default=20)
    parser.add_argument("--offset", type=float, nargs=2, default=[-5.0, -5.0])
    parser.add_argument("--mu", type=float, default=0.0)
    parser.add_argument("--horizon", type=float, default=60.0)
    parser.add_argument("--suspect", default="baseline", choices=sorted(suspects.SUSPECTS))
    parser.add_argument("--out", default="docs/fidelity/traces")
    parser.add_argument("--raw", default="/tmp/diag_traces", help="where the per-tick npz go")
    parser.add_argument("--env-version", type=int, default=0, choices=(0, 1, 2),
                        help="0: the idealised parts of this directory's figures; 1: the "
                             "machined parts (docs/fidelity/parts.md); 2: the machined parts "
                             "under the experiment's readings (docs/fidelity/readings.md)")
    args = parser.parse_args(argv)
    if args.resummarise:
        resummarise(Path(args.raw), Path(args.out))
        return 0
    rec, info = run(args.peg, tuple(args.offset), args.mu, args.horizon, args.suspect,
                    env_version=args.env_version)
    name = (f"{args.suspect}_{args.peg}mm_{args.offset[0]:g}_{args.offset[1]:g}"
            f"_mu{args.mu:g}") + (f"_v{args.env_version}" if args.env_version else "")
    raw = Path(args.raw)
    raw.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(raw / f"{name}.npz", rec=rec.astype(np.float32), fields=np.array(FIELDS),
                        info=json.dumps(info))
    summary = summarise(rec, info)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
