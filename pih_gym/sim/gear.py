"""The wrist gears' slip element: a Coulomb slider with bounded travel, in series with the
gear's torsional spring (``SceneConfig.wrist_gear_*``; ``docs/fidelity/parts.md``, "Wrist gear
compliance and lost motion").

A strain-wave gear has no backlash: its lost motion is the spring's wind-up plus a friction
hysteresis. Each modelled gear is a spring of stiffness K1 [N·m/rad] carrying the torque
``K1 (θ − s)``, θ the gear's twist (link against motor) and ``s`` the slider's angle. The
slider holds while that torque is within its break-away torque τ_s and slides to keep it at
τ_s otherwise, within ``|s| <= b / 2`` (a Prandtl play element). Loaded past τ_s one way and
unloaded, the gear rests ``b / 2`` off; the loop's width at zero torque is ``b``, a gear
catalogue's hysteresis loss.

The plant realises the spring as a MuJoCo hinge whose rest angle (``qpos_spring``) is ``s``,
and calls :func:`slip_step` before each physics step. Plain arrays, no MuJoCo.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True)
def slip_step(qpos, qpos_spring, adr, stiffness, slip_torque, half_travel):
    """Move each gear's slider (``qpos_spring[adr[k]]``) for the twist ``qpos[adr[k]]``:
    ``s ← clip(clip(s, θ − τ_s / K1_k, θ + τ_s / K1_k), −b/2, b/2)``.

    Args:
        qpos, qpos_spring: the plant's joint positions and spring rest angles [rad].
        adr: each gear hinge's address in both arrays (int64).
        stiffness: each gear's K1 [N·m/rad].
        slip_torque: τ_s [N·m], the same for every gear.
        half_travel: b / 2 [rad].
    """
    for k in range(adr.shape[0]):
        theta = qpos[adr[k]]
        reach = slip_torque / stiffness[k]
        s = min(max(qpos_spring[adr[k]], theta - reach), theta + reach)
        qpos_spring[adr[k]] = min(max(s, -half_travel), half_travel)

