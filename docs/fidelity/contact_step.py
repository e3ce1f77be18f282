"""Commanded rotation step about y, in free space, with the face pressed flat on a plate, and
on the crescent beside a hole 5 mm along +x:
how fast does the true tilt follow the target (command × exp(Δr)) when the face is on a stiff
contact?

    python docs/fidelity/contact_step.py  → contact_step.png, contact_step.json

Diagonal K (the paper's diagonal, no cross terms), 20 mm peg, no hole (a flat plate), μ 0.1,
no sensor noise. The command's orientation steps by 0.5 mrad about y 1 s after the start in
free space (tip 30 mm above the plate), and 8 s after the start when pressed with f_z = 10 N;
the target tilt is the step plus the admittance's own Δr_y (which yields to the contact
moment the step produces).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pih_gym.experiments.contact_step import STEP_RAD
from pih_gym.experiments.contact_step import rotation_step_response as run

HERE = Path(__file__).resolve().parent


def main() -> int:
    free = run(0.030, 1.0)
    pressed = run(0.002, 8.0)
    crescent = run(0.002, 8.0, hole_offset_m=(0.005, 0.0))
    out = {}
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    cases = (("free space", free), ("face pressed on a flat plate", pressed),
             ("face on the crescent, hole 5 mm along +x", crescent))
    for a, (name, r) in zip(ax, cases, strict=True):
        t, dr, tilt = r[:, 0], r[:, 1], r[:, 2]
        base_dr, base_tilt = dr[t < 0].mean(), tilt[t < 0].mean()
        a.plot(t, 1e3 * (dr - base_dr), "C1", label="target tilt: step + admittance Δr_y")
        a.plot(t, 1e3 * (tilt - base_tilt), "C2", label="true tilt about y")
        a.set_ylabel("mrad")
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="lower right")
        final = (t > 2.5)
        err = (tilt - base_tilt) - (dr - base_dr)
        after = t > 0
        # time for the tracking error to fall below 10 % of its largest value after the step
        peak = np.max(np.abs(err[after]))
        late = np.flatnonzero(np.abs(err[after]) > 0.1 * peak)
        settle = float(t[after][late[-1]]) if len(late) else 0.0
        out[name] = {"dr_final_mrad": float(1e3 * (dr[final].mean() - base_dr)),
                     "tilt_final_mrad": float(1e3 * (tilt[final].mean() - base_tilt)),
                     "tracking_error_peak_mrad": float(1e3 * peak),
                     "tracking_error_settle_10pct_s": settle,
                     "fz_n": float(np.mean(r[t < 0, 3])),
                     "contacts": int(np.median(r[:, 5]))}
        a.set_title(f"{name} (f_z {out[name]['fz_n']:.1f} N): target − tilt within 10 % after "
                    f"{settle:.2f} s; after 2.5 s target {out[name]['dr_final_mrad']:.2f}, tilt "
                    f"{out[name]['tilt_final_mrad']:.2f} mrad", fontsize=9)
    ax[2].set_xlabel(f"time after a {1e3 * STEP_RAD:g} mrad step of the commanded orientation "
                     "about y [s]")
    fig.tight_layout()
    fig.savefig(HERE / "contact_step.png", dpi=90)
    (HERE / "contact_step.json").write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
