"""Small fixed-size maths of the control tick, compiled with numba: rotation exp/log and a 6×6
linear solve with two right-hand sides.

These replace ``pin.exp3``, ``pin.log3`` and ``np.linalg.solve`` inside the compiled tick, where
a Python call per operation would cost more than the arithmetic. They write into output
arrays and allocate nothing. ``tests/test_kinematics.py`` checks them against Pinocchio and
numpy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Below this angle [rad] exp/log use their Taylor series (the closed forms lose precision).
SMALL_ANGLE_RAD = 1e-6


@numba.njit(cache=True)
def rotation_exp(r, out):
    """``exp([r]×)`` (3, 3) of a rotation vector ``r`` (3,) [rad] (Rodrigues), into ``out``."""
    theta2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    theta = math.sqrt(theta2)
    if theta < SMALL_ANGLE_RAD:
        a = 1.0 - theta2 / 6.0  # sin θ / θ
        b = 0.5 - theta2 / 24.0  # (1 − cos θ) / θ²
    else:
        a = math.sin(theta) / theta
        b = (1.0 - math.cos(theta)) / theta2
    x, y, z = r[0], r[1], r[2]
    out[0, 0] = 1.0 - b * (y * y + z * z)
    out[0, 1] = -a * z + b * x * y
    out[0, 2] = a * y + b * x * z
    out[1, 0] = a * z + b * x * y
    out[1, 1] = 1.0 - b * (x * x + z * z)
    out[1, 2] = -a * x + b * y * z
    out[2, 0] = -a * y + b * x * z
    out[2, 1] = a * x + b * y * z
    out[2, 2] = 1.0 - b * (x * x + y * y)


@numba.njit(cache=True)
def rotation_error(target, current, out):
    """``log(R_target R_currentᵀ)`` (3,) [rad], world axes, into ``out`` (as
    :func:`pih_gym.control.robot_model.rotation_error`)."""
    e = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            e[i, j] = (target[i, 0] * current[j, 0] + target[i, 1] * current[j, 1]
                       + target[i, 2] * current[j, 2])
    vx = e[2, 1] - e[1, 2]  # vee(E − Eᵀ) = 2 sin θ · axis
    vy = e[0, 2] - e[2, 0]
    vz = e[1, 0] - e[0, 1]
    cos_theta = 0.5 * (e[0, 0] + e[1, 1] + e[2, 2] - 1.0)
    sin_theta = 0.5 * math.sqrt(vx * vx + vy * vy + vz * vz)
    theta = math.atan2(sin_theta, cos_theta)
    if cos_theta > -0.9:
        # θ / (2 sin θ), its series below SMALL_ANGLE_RAD.
        factor = 0.5 + theta * theta / 12.0 if theta < SMALL_ANGLE_RAD else \
            0.5 * theta / sin_theta
        out[0] = factor * vx
        out[1] = factor * vy
        out[2] = factor * vz
        return
    # Near π the axis comes from the symmetric part: (E + Eᵀ)/2 − cos θ I = (1 − cos θ) a aᵀ.
    k = 0
    for i in range(1, 3):
        if e[i, i] > e[k, k]:
            k = i
    one_minus_cos = 1.0 - cos_theta
    ak = math.sqrt(max(0.0, (e[k, k] - cos_theta) / one_minus_cos))
    axis = np.empty(3)
    for i in range(3):
        axis[i] = ak if i == k else 0.5 * (e[k, i] + e[i, k]) / (one_minus_cos * ak)
    if axis[0] * vx + axis[1] * vy + axis[2] * vz < 0.0:
        theta = -theta
    for i in range(3):
        out[i] = theta * axis[i]


@numba.njit(cache=True)
def _lu_solve_in_place(a, b):
    """Gaussian elimination with partial pivoting on ``a`` (n, n) and ``b`` (n, m), both
    overwritten; ``b`` becomes the solution. Returns False (and stops) at a zero pivot."""
    n = a.shape[0]
    m = b.shape[1]
    for col in range(n):
        pivot = col
        for row in range(col + 1, n):
            if abs(a[row, col]) > abs(a[pivot, col]):
                pivot = row
        if a[pivot, col] == 0.0:
            return False
        if pivot != col:
            for k in range(n):
                a[col, k], a[pivot, k] = a[pivot, k], a[col, k]
            for k in range(m):
                b[col, k], b[pivot, k] = b[pivot, k], b[col, k]
        for row in range(col + 1, n):
            f = a[row, col] / a[col, col]
            if f != 0.0:
                for k in range(col + 1, n):
                    a[row, k] -= f * a[col, k]
                for k in range(m):
                    b[row, k] -= f * b[col, k]
    for col in range(n - 1, -1, -1):
        for k in range(m):
            acc = b[col, k]
            for j in range(col + 1, n):
                acc -= a[col, j] * b[j, k]
            b[col, k] = acc / a[col, col]
    return True


@numba.njit(cache=True)
def solve(matrix, rhs, out):
    """``out`` (n, m) = ``matrix⁻¹ rhs`` (LU, partial pivoting). A singular ``matrix`` gets the
    damped least-squares answer ``(AᵀA + λI)⁻¹ Aᵀ b`` with ``λ = 1e-9 · tr(AᵀA) / n`` (close to
    the minimum-norm least-squares solution, like ``np.linalg.lstsq`` with a small ``rcond``).
    Returns False in that case."""
    n = matrix.shape[0]
    a = matrix.copy()
    out[:, :] = rhs
    if _lu_solve_in_place(a, out):
        return True
    m = rhs.shape[1]
    normal = np.empty((n, n))
    trace = 0.0
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += matrix[k, i] * matrix[k, j]
            normal[i, j] = acc
        trace += normal[i, i]
    for i in range(n):
        normal[i, i] += 1e-9 * max(trace, 1e-300) / n
        for j in range(m):
            acc = 0.0
            for k in range(n):
                acc += matrix[k, i] * rhs[k, j]
            out[i, j] = acc
    _lu_solve_in_place(normal, out)
    return False
