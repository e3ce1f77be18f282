"""Which plate surface each face pad and edge capsule meets, chosen every control tick.

A disc face (``SceneConfig.face_pads="disc"``) has ~80–130 pads and a ring of 48 capsules at
its edge break; pairing each with every plate box (v0's way) would cost ~10 µs of collision
checks per physics step and, where the hole's ring boxes overlap, count one pad's contact two
to four times. Instead each element has a few contact pairs, *slots*
(:func:`pih_gym.sim.scene.pad_slot_count`, :func:`~pih_gym.sim.scene.edge_slot_count`), whose
plate geom (``MjModel.pair_geom2``) is set before each control tick from where the element's
centre stands over the plate (plate frame, x, y):

* outside the square opening of the plate's frame (``|x|`` or ``|y|`` > its half-size): the
  frame box on that side;
* inside it: the ring box of the hole sector the centre is over (box ``i`` at yaw ``2πi/n``
  covers the angles within ``π/n`` of it); with a chamfer, that sector's chamfer box; an edge
  capsule (1.3 mm long) also gets the neighbouring sector's boxes, which it may straddle;
* a plate with no hole: its one box.

The boxes' top faces are coplanar, so an element changing box changes nothing in its contact;
each box reaches past its region, so a centre always stands over its box. The choice lags the
physics by at most one control tick (1 ms, under 1 µm of motion at the task's speeds).

An element whose lowest point stands more than ``CULL_HEIGHT_MARGIN_M`` above the plate's top
plane (every plate box lies below it) has all its slots parked, and so has a slot whose element
stands as far clear of the slot's box along one of the box's axes (:func:`_clear_of_box`: a pad
over the hole is clear of its sector's rim box, an element in the hole of the rim and chamfer
boxes above it; under random stiffness, whose fast slides grow the margins, it parks 70 % of
the slots the height test leaves: 265 → 79 a step on the 20 mm peg). The wall cylinder keeps one
pair per plate geom, but a pair whose plate box cannot reach the peg within the next tick
points at the parked geom too (:func:`update_pairs`): a separating-axis test of the plate box
against the peg's box (its radius plus ``CULL_SIDE_MARGIN_M`` around, from
``CULL_BOTTOM_MARGIN_M`` above the face up). Both margins grow by twice the tool's motion over
the last tick. The pairs parked cannot touch: the contacts, and so the physics, are those of
every pair checked (tested bit for bit, through a drop into the hole).
"""

from __future__ import annotations

import math

import mujoco
import numba
import numpy as np

from pih_gym.config import SceneConfig
from pih_gym.sim.scene import (
    HOLDER_END_Z_M,
    PAD_PARK_GEOM,
    PLATE_BODY,
    TOOL_BODY,
    edge_slot_count,
    frame_opening_half_m,
    pad_slot_count,
    tip_offset_in_tool_m,
)

#: The peg box's margin around the peg's radius [m] in :func:`update_pairs`.
CULL_SIDE_MARGIN_M = 5e-4
#: An element (face pad or edge capsule) whose lowest point stands more than this [m] (plus
#: twice the tool's motion over the last tick) above the plate's top plane has its slots
#: parked: it cannot reach a plate box within the next tick.
CULL_HEIGHT_MARGIN_M = 2e-5
#: Height of the peg box's bottom above the face [m]: below the wall cylinder's lowest point
#: (0.1 mm or the edge break up), above the face's rough-contact penetration (2.5 σ ≤ 12 µm
#: for the roughest pair), so that a face pressed on the plate parks the wall's pairs.
CULL_BOTTOM_MARGIN_M = 2.5e-5


# Layout of the int64 table the kernel reads (:meth:`PadSlots._table`): scalars, then arrays.
_TOOL, _PLATE, _SECTORS, _PLAIN, _PARK, _NELEMENTS, _NSIDE, _NCHAMFER = range(8)
_HEADER = 8
#: Per element (a face pad or an edge capsule): geom, kind (0 pad, 1 capsule), 4 pairs (−1:
#: none).
_ROW = 6
# The float64 table: frame half-size, the peg box's centre (3) and half sizes (3) in the tool
# frame, the tool position at the last update (3); then per element its radius, half-length
# and axis (3, tool frame; a sphere's: 0).
_FRAME_HALF, _PEG_CENTRE, _PEG_HALF, _LAST_TOOL, _ELEMENT_FLOATS = 0, 1, 4, 7, 10
_FROW = 5


@numba.njit(cache=True)
def _assign(geom_pos, xpos, xmat, geom_xpos, geom_xmat, geom_size, pair_geom2, table, floats,
            lift):
    """Each element's slots (module docstring); ``table``/``floats``: :meth:`PadSlots._table`.
    A face pad: the box under it, then (with a chamfer) its sector's chamfer box. An edge
    capsule: the box under its middle, the neighbouring sector's ring box (the one nearer its
    middle's angle: it may straddle the two), then the two sectors' chamfer boxes. An element
    whose lowest point stands more than ``lift`` [m] above the plate's top plane (every plate
    box lies below it) has all its slots parked."""
    tool, plate, sectors = table[_TOOL], table[_PLATE], table[_SECTORS]
    plain, park, n = table[_PLAIN], table[_PARK], table[_NELEMENTS]
    n_side, n_chamfer = table[_NSIDE], table[_NCHAMFER]
    rows = _HEADER
    ring = rows + n * _ROW
    chamfer = ring + sectors
    frame = chamfer + n_chamfer
    frame_half = floats[_FRAME_HALF]
    rt = xmat[tool]
    rp = xmat[plate]
    for i in range(n):
        row = rows + i * _ROW
        p = geom_pos[table[row]]
        w0 = xpos[tool, 0] + rt[0] * p[0] + rt[1] * p[1] + rt[2] * p[2] - xpos[plate, 0]
        w1 = xpos[tool, 1] + rt[3] * p[0] + rt[4] * p[1] + rt[5] * p[2] - xpos[plate, 1]
        w2 = xpos[tool, 2] + rt[6] * p[0] + rt[7] * p[1] + rt[8] * p[2] - xpos[plate, 2]
        x = rp[0] * w0 + rp[3] * w1 + rp[6] * w2
        y = rp[1] * w0 + rp[4] * w1 + rp[7] * w2
        z = rp[2] * w0 + rp[5] * w1 + rp[8] * w2
        f = _ELEMENT_FLOATS + i * _FROW
        a0, a1, a2 = floats[f + 2], floats[f + 3], floats[f + 4]
        axis_z = (rp[2] * (rt[0] * a0 + rt[1] * a1 + rt[2] * a2)
                  + rp[5] * (rt[3] * a0 + rt[4] * a1 + rt[5] * a2)
                  + rp[8] * (rt[6] * a0 + rt[7] * a1 + rt[8] * a2))
        lowest = z - floats[f] - floats[f + 1] * abs(axis_z)
        g0, g1, g2, g3 = park, park, park, park
        if lowest > lift:
            pass  # clear of every plate box: all parked
        elif plain >= 0:
            g0 = plain
        elif abs(x) > frame_half:
            g0 = table[frame] if x > 0.0 else table[frame + 1]
        elif abs(y) > frame_half:
            g0 = table[frame + 2] if y > 0.0 else table[frame + 3]
        else:
            turns = math.atan2(y, x) * sectors / (2.0 * math.pi)
            sector = int(round(turns)) % sectors  # noqa: RUF046
            nearer = (sector + (1 if turns - round(turns) > 0.0 else -1)) % sectors
            g0 = table[ring + sector]
            if table[row + 1] == 0:  # a face pad
                if n_chamfer > 0:
                    g1 = table[chamfer + sector]
            else:
                g1 = table[ring + nearer]
                if n_chamfer > 0:
                    g2 = table[chamfer + sector]
                    g3 = table[chamfer + nearer]
        # the element's centre and axis in world axes, for the test against each slot's box
        c0, c1, c2 = w0 + xpos[plate, 0], w1 + xpos[plate, 1], w2 + xpos[plate, 2]
        u0 = rt[0] * a0 + rt[1] * a1 + rt[2] * a2
        u1 = rt[3] * a0 + rt[4] * a1 + rt[5] * a2
        u2 = rt[6] * a0 + rt[7] * a1 + rt[8] * a2
        for k, g in enumerate((g0, g1, g2, g3)):
            pair = table[row + 2 + k]
            if pair < 0:
                continue
            if g != park and _clear_of_box(c0, c1, c2, u0, u1, u2, floats[f], floats[f + 1],
                                           geom_xpos[g], geom_xmat[g], geom_size[g], lift):
                g = park
            pair_geom2[pair] = g
    return frame + 4, n_side


@numba.njit(cache=True)
def _clear_of_box(c0, c1, c2, u0, u1, u2, radius, half, box_pos, box_mat, box_half, margin):
    """Whether a capsule (centre ``c``, unit axis ``u``, ``radius``, ``half``-length; a sphere:
    ``half`` 0) stands more than ``margin`` [m] clear of a box (centre ``box_pos``, axes the
    columns of the row-major ``box_mat``, half sizes ``box_half``) along one of the box's
    axes: the capsule's extent along that axis is its centre's ± (radius + half · |u·axis|),
    so a gap there is a separating axis, and the two cannot touch."""
    t0, t1, t2 = c0 - box_pos[0], c1 - box_pos[1], c2 - box_pos[2]
    for k in range(3):
        e0, e1, e2 = box_mat[k], box_mat[3 + k], box_mat[6 + k]
        centre = t0 * e0 + t1 * e1 + t2 * e2
        reach = radius + half * abs(u0 * e0 + u1 * e1 + u2 * e2)
        if abs(centre) > box_half[k] + reach + margin:
            return True
    return False


@numba.njit(cache=True)
def _separated(c0, c1, c2, a, ea0, ea1, ea2, d, b, eb):
    """Whether two boxes are separated (the separating-axis test's 15 axes): box A with centre
    ``c``, axes the *columns* of the 3×3 row-major ``a`` (9), half sizes ``ea``; box B with
    centre ``d`` (3), axes the columns of ``b`` (9), half sizes ``eb`` (3)."""
    ea = (ea0, ea1, ea2)
    t0, t1, t2 = d[0] - c0, d[1] - c1, d[2] - c2
    r00 = a[0] * b[0] + a[3] * b[3] + a[6] * b[6]
    r01 = a[0] * b[1] + a[3] * b[4] + a[6] * b[7]
    r02 = a[0] * b[2] + a[3] * b[5] + a[6] * b[8]
    r10 = a[1] * b[0] + a[4] * b[3] + a[7] * b[6]
    r11 = a[1] * b[1] + a[4] * b[4] + a[7] * b[7]
    r12 = a[1] * b[2] + a[4] * b[5] + a[7] * b[8]
    r20 = a[2] * b[0] + a[5] * b[3] + a[8] * b[6]
    r21 = a[2] * b[1] + a[5] * b[4] + a[8] * b[7]
    r22 = a[2] * b[2] + a[5] * b[5] + a[8] * b[8]
    r = ((r00, r01, r02), (r10, r11, r12), (r20, r21, r22))
    eps = 1e-12
    q = ((abs(r00) + eps, abs(r01) + eps, abs(r02) + eps),
         (abs(r10) + eps, abs(r11) + eps, abs(r12) + eps),
         (abs(r20) + eps, abs(r21) + eps, abs(r22) + eps))
    ta = (t0 * a[0] + t1 * a[3] + t2 * a[6], t0 * a[1] + t1 * a[4] + t2 * a[7],
          t0 * a[2] + t1 * a[5] + t2 * a[8])
    for i in range(3):
        if abs(ta[i]) > ea[i] + eb[0] * q[i][0] + eb[1] * q[i][1] + eb[2] * q[i][2]:
            return True
    for j in range(3):
        tb = ta[0] * r[0][j] + ta[1] * r[1][j] + ta[2] * r[2][j]
        if abs(tb) > ea[0] * q[0][j] + ea[1] * q[1][j] + ea[2] * q[2][j] + eb[j]:
            return True
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = ea[i1] * q[i2][j] + ea[i2] * q[i1][j]
            rb = eb[j1] * q[i][j2] + eb[j2] * q[i][j1]
            if abs(ta[i2] * r[i1][j] - ta[i1] * r[i2][j]) > ra + rb:
                return True
    return False


@numba.njit(cache=True)
def update_pairs(geom_pos, xpos, xmat, geom_xpos, geom_xmat, geom_size, pair_geom2, table,
                 floats, cull):
    """The elements' slots, then (``cull``) the side pairs: each of the wall's pairs points
    at its plate geom if that box may touch the peg's box within the next tick, else at the
    parked geom (module docstring); without ``cull`` every side pair at its plate geom.
    Returns how many side pairs are active."""
    park, tool = table[_PARK], table[_TOOL]
    motion = 0.0
    for k in range(3):
        motion += (xpos[tool, k] - floats[_LAST_TOOL + k]) ** 2
        floats[_LAST_TOOL + k] = xpos[tool, k]
    grow = 2.0 * math.sqrt(motion)
    lift = CULL_HEIGHT_MARGIN_M + grow if cull else np.inf
    side, n_side = _assign(geom_pos, xpos, xmat, geom_xpos, geom_xmat, geom_size, pair_geom2,
                           table, floats, lift)
    if not cull:
        for k in range(n_side):
            pair_geom2[table[side + k]] = table[side + n_side + k]
        return n_side
    rt = xmat[tool]
    pc = floats[_PEG_CENTRE:_PEG_CENTRE + 3]
    c0 = xpos[tool, 0] + rt[0] * pc[0] + rt[1] * pc[1] + rt[2] * pc[2]
    c1 = xpos[tool, 1] + rt[3] * pc[0] + rt[4] * pc[1] + rt[5] * pc[2]
    c2 = xpos[tool, 2] + rt[6] * pc[0] + rt[7] * pc[1] + rt[8] * pc[2]
    h0 = floats[_PEG_HALF] + grow
    h1 = floats[_PEG_HALF + 1] + grow
    h2 = floats[_PEG_HALF + 2] + grow
    active = 0
    for k in range(n_side):
        g = table[side + n_side + k]
        if _separated(c0, c1, c2, rt, h0, h1, h2, geom_xpos[g], geom_xmat[g], geom_size[g]):
            pair_geom2[table[side + k]] = park
        else:
            pair_geom2[table[side + k]] = g
            active += 1
    return active


class PadSlots:
    """The slots and the side pairs of one plant's model and data
    (:func:`update_pairs` bound to them); :meth:`update` before each control tick's
    physics."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, scene: SceneConfig) -> None:
        self.model, self.data = model, data
        names = [model.geom(g).name or "" for g in range(model.ngeom)]
        elements = [(g, 0, pad_slot_count(scene)) for g, name in enumerate(names)
                    if name.startswith("peg_pad")]
        elements += [(g, 1, edge_slot_count(scene)) for g, name in enumerate(names)
                     if name.startswith("peg_edge")]
        self._pad_geoms = np.array([g for g, kind, _ in elements if kind == 0], dtype=np.int64)
        rows = []
        for g, kind, slots in elements:
            pairs = [model.pair(f"{names[g]}_s{k}").id for k in range(slots)]
            rows.append([g, kind, *pairs, *[-1] * (4 - slots)])
        self._tool = model.body(TOOL_BODY).id
        n = scene.hole_segments
        if scene.with_hole:
            ring_name = "hole_rim" if scene.chamfer_m > 0.0 else "hole_wall"
            ring = [model.geom(f"{ring_name}{i}").id for i in range(n)]
            chamfer = ([model.geom(f"hole_chamfer{i}").id for i in range(n)]
                       if scene.chamfer_m > 0.0 else [])
            frame = [model.geom(f"frame_{s}").id for s in ("px", "nx", "py", "ny")]
            plain = -1
        else:
            ring, chamfer, frame = [0] * n, [], [0] * 4
            plain = model.geom("plate_top").id
        # The wall cylinder's pairs, each with its plate geom.
        slotted = {p for row in rows for p in row[2:] if p >= 0}
        side_pairs = [j for j in range(model.npair) if j not in slotted]
        side_geoms = model.pair_geom2[side_pairs].tolist()
        self._table = np.array([
            self._tool, model.body(PLATE_BODY).id, n, plain, model.geom(PAD_PARK_GEOM).id,
            len(rows), len(side_pairs), len(chamfer),
            *np.ravel(rows), *ring, *chamfer, *frame, *side_pairs, *side_geoms], dtype=np.int64)
        tip_z = tip_offset_in_tool_m(scene)
        bottom, top = tip_z - CULL_BOTTOM_MARGIN_M, HOLDER_END_Z_M
        side_half = scene.peg_radius_m + CULL_SIDE_MARGIN_M
        element_floats = []
        for g, kind, _ in elements:
            rho, half = float(model.geom_size[g][0]), 0.0
            axis = np.zeros(3)
            if kind == 1:  # a capsule: its half-length and its axis (its z) in the tool frame
                half = float(model.geom_size[g][1])
                rotation = np.zeros(9)
                mujoco.mju_quat2Mat(rotation, model.geom_quat[g])
                axis = rotation.reshape(3, 3)[:, 2]
            element_floats += [rho, half, *axis]
        self._floats = np.array([frame_opening_half_m(scene), 0.0, 0.0, 0.5 * (top + bottom),
                                 side_half, side_half, 0.5 * (bottom - top), 0.0, 0.0, 0.0,
                                 *element_floats])
        self.cull = True
        """Park the side pairs that cannot touch (False: check every pair, for tests)."""
        self._bind()

    def _bind(self) -> None:
        self._geom_pos = self.model.geom_pos
        self._xpos, self._xmat = self.data.xpos, self.data.xmat
        self._geom_xpos, self._geom_xmat = self.data.geom_xpos, self.data.geom_xmat
        self._geom_size = self.model.geom_size
        self._pair_geom2 = self.model.pair_geom2
        self._floats[_LAST_TOOL:_LAST_TOOL + 3] = self._xpos[self._tool]

    def __getstate__(self) -> dict:
        """Without the model and data: the plant that owns them calls :meth:`rebind`."""
        return {k: v for k, v in self.__dict__.items()
                if k not in ("model", "data", "_geom_pos", "_xpos", "_xmat", "_geom_xpos",
                             "_geom_xmat", "_geom_size", "_pair_geom2")}

    def rebind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Point at another copy of the same model and data (an unpickled plant)."""
        self.model, self.data = model, data
        self._bind()

    @property
    def pad_geoms(self) -> np.ndarray:
        """Geom ids of the face pads."""
        return self._pad_geoms

    def update(self) -> None:
        """Each pad's slots to the plate surfaces under it now (needs current kinematics)."""
        update_pairs(self._geom_pos, self._xpos, self._xmat, self._geom_xpos, self._geom_xmat,
                     self._geom_size, self._pair_geom2, self._table, self._floats, self.cull)
