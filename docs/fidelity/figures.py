"""Figures of the diagnosis from the per-tick traces of ``trace.py`` (``/tmp/diag_traces``).

    python docs/fidelity/figures.py [--raw /tmp/diag_traces]

* ``trace_<name>.png``: one episode — lateral error, the admittance's drive toward the hole
  against the flat-face theory's, the tilt, the moment against f_z l(δ), and a 3 s close-up of
  the contact state (centre of pressure along the offset, loaded pads);
* ``moment_vs_tilt.png``: the contact's moment–tilt characteristic (binned) of several runs,
  with each robot's line τ = k_rot (θ − θ0): the static equilibrium is where they cross.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import itertools

import matplotlib.pyplot as plt
import numpy as np

from pih_gym import stiffness as st

HERE = Path(__file__).resolve().parent


def load(raw: Path, name: str):
    d = np.load(raw / f"{name}.npz")
    rec = d["rec"].astype(float)
    c = {n: i for i, n in enumerate(d["fields"])}
    info = json.loads(str(d["info"]))
    return rec, c, info


def offset_frame(rec, c, info):
    tip = rec[:, [c["tip_x"], c["tip_y"]]]
    lat = np.hypot(tip[:, 0], tip[:, 1])
    u = -tip / np.maximum(lat, 1e-9)[:, None]
    tau_d = rec[:, c["C_ty"]] * u[:, 0] - rec[:, c["C_tx"]] * u[:, 1]
    tau_m = rec[:, c["F_ty"]] * u[:, 0] - rec[:, c["F_tx"]] * u[:, 1]
    theta_d = rec[:, c["tilt_y"]] * u[:, 0] - rec[:, c["tilt_x"]] * u[:, 1]
    drive = rec[:, c["dX_x"]] * u[:, 0] + rec[:, c["dX_y"]] * u[:, 1]
    r, R = info["peg_radius_m"], info["hole_radius_m"]
    l_d = np.array([st.centre_of_pressure_distance(d, r, R) if R - r < d < r + R else 0.0
                    for d in lat])
    return lat, u, tau_d, tau_m, theta_d, drive, l_d


def trace_figure(raw: Path, name: str, zoom: tuple[float, float] | None = None) -> Path:
    rec, c, info = load(raw, name)
    t = rec[:, c["t"]]
    lat, _, tau_d, tau_m, theta_d, drive, l_d = offset_frame(rec, c, info)
    fz = rec[:, c["F_z"]]
    C = st.compliance(np.array(info["stiffness"]))
    cc = abs(C[st.X, st.RY])
    ring = info["pad_ring_m"]
    R = info["hole_radius_m"]
    a_ring = (lat**2 + ring**2 - R**2) / (2 * np.maximum(lat, 1e-9))
    fig, ax = plt.subplots(5, 1, figsize=(10, 13), sharex=False)
    ax[0].plot(t, 1e3 * lat, "k", lw=1, label="true lateral error |tip − hole|")
    ax[0].plot(t, 1e3 * drive, "C0", lw=0.6, label="admittance drive ΔX·u (toward hole)")
    ax[0].plot(t, 1e3 * cc * fz * l_d, "C3", lw=1,
               label="flat-face theory drive |c| f_z l(δ)")
    ax[0].set_ylabel("mm")
    ax[0].set_ylim(-3, 10)
    ax[0].legend(loc="upper right", fontsize=8)
    ax[0].set_title(f"{info['peg_mm']} mm peg, hole error {info['offset_mm']} mm, μ = "
                    f"{info['mu']:g}, suspect {info['suspect']}: {info['outcome']}")
    ax[1].plot(t, 1e3 * theta_d, "C2", lw=0.6, label="true tilt toward the hole θ_d")
    ax[1].plot(t, 1e3 * tau_d / 50.0, "C1", lw=0.6, alpha=0.6,
               label="θ the flat theory wants: f_z l / k_rot (k_rot = 50)")
    ax[1].plot(t, 1e3 * fz * l_d / 50.0, "C3", lw=1, label="f_z l(δ) / 50")
    ax[1].set_ylabel("mrad")
    ax[1].set_ylim(-1.0, 2.0)
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, tau_m, "C0", lw=0.4, label="measured moment toward hole τ_d (controller)")
    ax[2].plot(t, fz * l_d, "C3", lw=1, label="flat-face theory f_z l(δ)")
    ax[2].plot(t, -fz * a_ring, "C4", lw=1, label="resting on the pad ring's tips −a f_z")
    ax[2].set_ylabel("N·m")
    ax[2].set_ylim(-0.05, 0.12)
    ax[2].legend(loc="upper right", fontsize=8)
    for a in ax[:3]:
        a.set_xlabel("time since the approach started [s]")
        a.grid(alpha=0.3)
    if zoom is None:
        end = t[-1]
        zoom = (max(5.0, end - 3.0), end) if end > 8 else (t[0], end)
    z = (t >= zoom[0]) & (t <= zoom[1])
    ax[3].plot(t[z], 1e3 * rec[z, c["cop_u"]], "C0", lw=1, label="face centre of pressure "
               "along u (from the tip)")
    ax[3].plot(t[z], -1e3 * l_d[z], "C3", lw=1, label="theory −l(δ)")
    ax[3].plot(t[z], 1e3 * a_ring[z], "C4", lw=1, label="pad-ring tips a")
    ax[3].set_ylabel("mm")
    ax[3].legend(loc="upper right", fontsize=8)
    ax3b = ax[3].twinx()
    ax3b.plot(t[z], rec[z, c["n_loaded"]], "C7", lw=0.6)
    ax3b.set_ylabel("loaded pads (grey)")
    ax[4].plot(t[z], 1e3 * theta_d[z], "C2", lw=1, label="tilt θ_d [mrad]")
    ax[4].plot(t[z], 1e3 * (rec[z, c["dX_ry"]] * 0 + tau_d[z] / 50.0), "C1", lw=0.8,
               label="true contact moment / 50 [mrad]")
    ax[4].set_ylabel("mrad")
    ax[4].legend(loc="upper left", fontsize=8)
    ax4b = ax[4].twinx()
    ax4b.plot(t[z], 1e6 * rec[z, c["pen"]], "C7", lw=0.8)
    ax4b.set_ylabel("deepest penetration [µm] (grey)")
    for a in ax[3:]:
        a.set_xlabel("time [s] (close-up)")
        a.grid(alpha=0.3)
    fig.tight_layout()
    path = HERE / f"trace_{name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def moment_tilt_figure(raw: Path, names: list[str], labels: list[str]) -> Path:
    fig, ax = plt.subplots(figsize=(9, 6))
    for i, (name, label) in enumerate(zip(names, labels, strict=True)):
        if not (raw / f"{name}.npz").exists():
            continue
        rec, c, info = load(raw, name)
        t = rec[:, c["t"]]
        lat, _, tau_d, _, theta_d, _, l_d = offset_frame(rec, c, info)
        first = t[np.argmax(rec[:, c["fn_face"]] > 0.5)]
        sel = (t > first + 2.0) & (lat > 0.0015) & (rec[:, c["fn_face"]] > 0.5)
        if sel.sum() < 100:
            continue
        th, ta = 1e3 * theta_d[sel], tau_d[sel]
        ref = np.mean(rec[sel, c["F_z"]] * l_d[sel])
        edges = np.arange(-1.0, 2.0, 0.04)
        mid, mean = [], []
        for lo, hi in itertools.pairwise(edges):
            m = (th >= lo) & (th < hi)
            if m.sum() > 20:
                mid.append(0.5 * (lo + hi))
                mean.append(ta[m].mean() / ref)
        k_rot = np.array(info["stiffness"])[3, 3]
        col = f"C{i}"
        ax.plot(mid, mean, "-o", color=col, ms=3,
                label=f"{label} (k_rot {k_rot:g}): mean {ta.mean() / ref:.2f}")
        ax.axvline(np.mean(th), color=col, ls=":", lw=1)
        ax.plot([np.mean(th)], [ta.mean() / ref], "s", color=col, ms=9, mfc="none")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.text(1.0, 1.03, "flat-face theory τ = f_z l(δ)", fontsize=8)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("true tilt toward the hole θ_d [mrad] (0: the start pose)")
    ax.set_ylabel("true contact moment toward the hole / (f_z l(δ))")
    ax.set_title("Moment–tilt characteristic of the face contact (binned; square: the run's "
                 "time mean, dotted: its mean tilt)", fontsize=9)
    ax.set_xlim(-0.6, 1.8)
    ax.set_ylim(-0.5, 1.4)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    path = HERE / "moment_vs_tilt.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _smooth_derivatives(x: np.ndarray, dt: float = 1e-3, n: int = 25):
    box = np.ones(n) / n
    v = np.convolve(np.gradient(np.convolve(x, box, mode="same"), dt), box, mode="same")
    a = np.convolve(np.gradient(v, dt), box, mode="same")
    return v, a


def motion_tilt_figure(raw: Path, names: list[str], labels: list[str]) -> tuple[Path, dict]:
    """The rotational tracking error about y (true tilt − admittance rotation) against the
    tip's x velocity, with a least-squares fit error ≈ b·ẋ + m·ẍ + k·τ_y (+ const) per run;
    returns the figure and the fitted numbers."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    fits = {}
    for i, (name, label) in enumerate(zip(names, labels, strict=True)):
        if not (raw / f"{name}.npz").exists():
            continue
        rec, c, _ = load(raw, name)
        t = rec[:, c["t"]]
        sel = t > 10.0
        w = rec[sel]
        fit = {}
        for k, (tilt, pos, rot, tau) in enumerate((("tilt_y", "tip_x", "dX_ry", "C_ty"),
                                                   ("tilt_x", "tip_y", "dX_rx", "C_tx"))):
            err = w[:, c[tilt]] - w[:, c[rot]]
            v, a = _smooth_derivatives(w[:, c[pos]])
            A = np.column_stack([v, a, w[:, c[tau]], np.ones(len(v))])[200:-200]
            e = err[200:-200]
            coef = np.linalg.lstsq(A, e, rcond=None)[0]
            r2 = 1.0 - np.var(e - A @ coef) / np.var(e)
            motion = np.linalg.lstsq(A[:, [0, 1, 3]], e, rcond=None)[0]
            r2_motion = 1.0 - np.var(e - A[:, [0, 1, 3]] @ motion) / np.var(e)
            fit[tilt] = {"per_velocity_mrad_per_mm_s": float(coef[0]),
                         "per_acceleration_mrad_per_mm_s2": float(coef[1]),
                         "per_moment_mrad_per_nm": float(1e3 * coef[2]), "r2": float(r2),
                         "r2_motion_only": float(r2_motion),
                         "error_std_mrad": float(1e3 * e.std()),
                         "position_std_mm": float(1e3 * w[:, c[pos]].std())}
            stride = slice(200, -200, 20)
            axes[k].plot(1e3 * v[stride], 1e3 * err[stride], ".", ms=1.5, color=f"C{i}",
                         label=f"{label}: std {1e3 * e.std():.2f} mrad, R² (motion) "
                               f"{r2_motion:.2f}")
        fits[label] = fit
    for k, (axis, pos) in enumerate((("y", "x"), ("x", "y"))):
        axes[k].set_xlabel(f"tip velocity along {pos} [mm/s]")
        axes[k].set_ylabel(f"tilt about {axis} − admittance rotation r_{axis} [mrad]")
        axes[k].grid(alpha=0.3)
        axes[k].legend(fontsize=7, markerscale=6)
        axes[k].set_title(f"rotational tracking error about {axis} vs motion along {pos} "
                          "(t > 10 s)", fontsize=9)
    fig.tight_layout()
    path = HERE / "motion_tilt.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path, fits


def realisation_figure(raw: Path, name: str, window: tuple[float, float]) -> tuple[Path, dict]:
    """Commanded admittance rotation Δr against the true tilt, about y and about x, over a
    close-up window, and the phase of tilt relative to Δr at the dominant frequency."""
    rec, c, info = load(raw, name)
    t = rec[:, c["t"]]
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    phases = {}
    w = rec[(t > 10.0)]
    for k, (tilt, rot, axis) in enumerate((("tilt_y", "dX_ry", "y"), ("tilt_x", "dX_rx", "x"))):
        th = w[:, c[tilt]] - w[:, c[tilt]].mean()
        dr = w[:, c[rot]] - w[:, c[rot]].mean()
        win = np.hanning(len(th))
        f = np.fft.rfftfreq(len(th), 1e-3)
        spec_r, spec_t = np.fft.rfft(dr * win), np.fft.rfft(th * win)
        i = int(np.argmax(np.abs(spec_r) * (f > 0.3)))
        g = spec_t[i] / spec_r[i]
        phases[axis] = {"freq_hz": float(f[i]), "gain": float(abs(g)),
                        "phase_deg": float(np.degrees(np.angle(g)))}
        if axis == "y":  # each joint's tracking error q_cmd − q per unit Δr_y (gain, phase)
            for j in range(6):
                q = w[:, c[f"qerr{j}"]] - w[:, c[f"qerr{j}"]].mean()
                gj = np.fft.rfft(q * win)[i] / spec_r[i]
                phases[axis][f"joint{j + 1}_error_per_dr"] = [
                    float(abs(gj)), float(np.degrees(np.angle(gj)))]
        z = (t >= window[0]) & (t <= window[1])
        axes[k].plot(t[z], 1e3 * rec[z, c[rot]], "C1", lw=1.2,
                     label=f"commanded admittance rotation Δr_{axis}")
        axes[k].plot(t[z], 1e3 * rec[z, c[tilt]], "C2", lw=1.2, label=f"true tilt about {axis}")
        axes[k].set_ylabel("mrad")
        axes[k].grid(alpha=0.3)
        axes[k].legend(fontsize=8, loc="upper right")
        axes[k].set_title(f"about {axis}: at {f[i]:.2f} Hz the tilt is {abs(g):.2f} × Δr, "
                          f"phase {np.degrees(np.angle(g)):.0f}°", fontsize=9)
    axes[1].set_xlabel("time since the approach started [s]")
    fig.suptitle(f"{info['peg_mm']} mm peg, hole error {info['offset_mm']} mm, μ = "
                 f"{info['mu']:g}, suspect {info['suspect']}", fontsize=10)
    fig.tight_layout()
    path = HERE / f"realisation_{name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path, phases


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--raw", default="/tmp/diag_traces")
    parser.add_argument("--trace", nargs="*", default=["baseline_20mm_-5_-5_mu0",
                                                       "baseline_20mm_0_5_mu0"])
    args = parser.parse_args(argv)
    raw = Path(args.raw)
    for name in args.trace:
        if (raw / f"{name}.npz").exists():
            print(trace_figure(raw, name))
    runs = ["baseline", "rot_zeta1", "joint_gains_x4", "rot_k500", "soft_contact_3ms",
            "soft_contact"]
    labels = ["baseline (solref 1 ms)", "rot. damping ζ = 1", "joint PD ×4", "k_rot 500",
              "solref 3 ms", "solref 5 ms"]
    print(moment_tilt_figure(raw, [f"{s}_20mm_-5_-5_mu0" for s in runs], labels))
    names = ["baseline_20mm_0_5_mu0", "baseline_20mm_0_5_mu0.1", "baseline_20mm_-5_-5_mu0",
             "joint_gains_x4_20mm_-5_-5_mu0"]
    path, fits = motion_tilt_figure(raw, names, names)
    (HERE / "motion_tilt.json").write_text(json.dumps(fits, indent=1) + "\n")
    print(path)
    phases = {}
    for name in ("baseline_20mm_-5_-5_mu0", "baseline_20mm_0_5_mu0",
                 "joint_gains_x4_20mm_-5_-5_mu0", "rot_k150_20mm_-5_-5_mu0",
                 "dob_15hz_20mm_-5_-5_mu0", "dob_5hz_20mm_-5_-5_mu0", "rot_zeta1_20mm_-5_-5_mu0",
                 "soft_contact_20mm_-5_-5_mu0"):
        if (raw / f"{name}.npz").exists():
            path, phases[name] = realisation_figure(raw, name, (25.0, 28.0))
            print(path)
    (HERE / "realisation_phase.json").write_text(json.dumps(phases, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
