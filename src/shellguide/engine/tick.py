"""The whole default tick compiled: gate, low-pass, box, kinematics, rows, QP, fallback, clip.

One call per tick, :func:`tick` (two buffers laid out by :mod:`shellguide.engine.layout`, the
configuration, the previous command and ``dt``), in the order of
:meth:`shellguide.control.controller.Controller.step`: the input gate (non-finite readings,
range clamping; the Python gate runs instead for anything but the usual call), the readings'
low-pass, the limit box (:mod:`shellguide.engine.box`), the kinematics
(:mod:`shellguide.engine.kinematics`), the task rows (:mod:`shellguide.engine.guidance`),
``H`` and ``g`` (:mod:`shellguide.solvers.qp`), the exact box QP, acceptance, the fallback
chain (damped least squares, clipped; then rest), the clip and the active-bound scan.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)
from shellguide.engine import guidance as gd
from shellguide.engine import layout as ly
from shellguide.engine.box import active_bounds, limit_box
from shellguide.engine.boxqp import dls, solve_box_qp
from shellguide.engine.kinematics import forward_placements, frame_jacobian

RPS = gd.ROWS_PER_SHELL


@njit(cache=True)
def _flag(flags: np.ndarray, code: int, subject: int) -> None:
    n = flags[0]
    flags[1 + 3 * n], flags[2 + 3 * n], flags[3 + 3 * n] = code, subject, 0
    flags[0] = n + 1


@njit(cache=True)
def gate(
    sf: np.ndarray, si: np.ndarray, present: np.ndarray, values: np.ndarray, flags: np.ndarray
) -> None:
    """:class:`shellguide.control.gate.InputGate`'s data checks of raw readings: absent,
    non-finite (no demand) and out-of-range (clamped) readings, flagged per shell."""
    for k in range(present.shape[0]):
        if present[k] == 0:
            _flag(flags, 0, k)
            continue
        if present[k] != 1:
            continue
        r = values[k]
        finite = True
        for d in range(si[k, gd.I_NDOFS]):
            if not math.isfinite(r[d]):
                finite = False
        if not finite:
            present[k] = 0
            _flag(flags, 1, k)
            continue
        clamped = False
        mt, mr = si[k, gd.I_MT], si[k, gd.I_MR]
        if mt > 0:
            norm = abs(r[si[k, gd.I_TINDEX]])
            for m in range(1, mt):
                norm = math.hypot(norm, r[si[k, gd.I_TINDEX + m]])
            limit = sf[k, gd.S_RANGE_T]
            if norm > limit:
                for m in range(mt):
                    r[si[k, gd.I_TINDEX + m]] *= limit / norm
                clamped = True
        limit = sf[k, gd.S_RANGE_R]
        beyond = False
        for m in range(mr):
            if abs(r[si[k, gd.I_RINDEX + m]]) > limit:
                beyond = True
        if beyond:
            for m in range(mr):
                i = si[k, gd.I_RINDEX + m]
                r[i] = min(max(r[i], -limit), limit)
            clamped = True
        if clamped:
            _flag(flags, 4, k)


@njit(cache=True)
def tasks(F: np.ndarray, ints: np.ndarray, q: np.ndarray, cfg: np.ndarray) -> int:
    """Kinematics and every task's rows at ``q``; the bit mask of the active terms."""
    nv, ns, nj = ints[ly.H_NV], ints[ly.H_NS], ints[ly.H_NJ]
    sf = ly.fseg(F, ints, ly.F_SHELL).reshape(ns, gd.SHELL_FLOATS)
    si = ly.iseg(ints, ly.I_SINT).reshape(ns, gd.SHELL_INTS)
    masks = ly.iseg(ints, ly.I_MASK).reshape(ns, 2, nv)
    joints = ly.fseg(F, ints, ly.F_JOINT).reshape(nj, 15)
    jint = ly.iseg(ints, ly.I_JINT).reshape(nj, 3)
    omi = ly.fseg(F, ints, ly.F_OMI).reshape(nj, 12)
    jl = ly.fseg(F, ints, ly.F_JL).reshape(ns, 6, nv)
    place = ly.fseg(F, ints, ly.F_PLACE).reshape(ns, 12)
    values = ly.fseg(F, ints, ly.F_READ).reshape(ns, 6)
    present = ly.iseg(ints, ly.I_PRESENT)
    rows = ly.fseg(F, ints, ly.F_ROWS).reshape(ns * RPS, nv)
    target = ly.fseg(F, ints, ly.F_TGT).reshape(ns, RPS)
    scale = ly.fseg(F, ints, ly.F_SCALE).reshape(ns, RPS)
    active = ly.iseg(ints, ly.I_ACTIVE).reshape(ns, 3)
    ramps = ly.fseg(F, ints, ly.F_RAMPS)
    forward_placements(joints, jint, q, omi)
    for k in range(ns):
        frame_jacobian(joints, jint, omi, si[k, gd.I_PARENT], place[k], jl[k])
        ramps[k] = gd.shell_rows(
            sf[k],
            si[k],
            masks[k],
            jl[k],
            values[k],
            present[k] != 0,
            rows[k * RPS : k * RPS + 6],
            target[k],
            scale[k],
            active[k],
        )
    if ly.iseg(ints, ly.I_OPTS)[ly.O_YIELD]:
        gd.shell_yield(
            cfg[ly.C_YIELD_HIGH],
            cfg[ly.C_YIELD_LOW],
            sf,
            si,
            values,
            present,
            ramps,
            scale,
            active,
            ly.fseg(F, ints, ly.F_EXCESS),
        )
    for k in range(ns):
        active[k, 2] = 0
        if si[k, gd.I_AXIAL_TASK]:
            block = rows[k * RPS : (k + 1) * RPS]
            active[k, 2] = gd.axial_rows(k, sf, si, jl[k], ramps, block, scale[k])
            target[k, 6:9] = 0.0
    mask = 0
    for k in range(ns):
        if active[k, 0]:
            mask |= 1 << si[k, gd.I_BIT_TRANS]
        if active[k, 1]:
            mask |= 1 << si[k, gd.I_BIT_ROT]
        if active[k, 2]:
            mask |= 1 << si[k, gd.I_BIT_AXIAL]
    return mask


@njit(cache=True)
def build_qp(
    F: np.ndarray, ints: np.ndarray, cfg: np.ndarray, H: np.ndarray, g: np.ndarray
) -> None:
    """``H = sum w c J^T J + lambda^2 I`` and ``g = -sum w c J^T t`` over the active rows
    (:meth:`shellguide.solvers.qp.QPSolver.build`), plus the relative damping."""
    nv, ns = ints[ly.H_NV], ints[ly.H_NS]
    sf = ly.fseg(F, ints, ly.F_SHELL).reshape(ns, gd.SHELL_FLOATS)
    si = ly.iseg(ints, ly.I_SINT).reshape(ns, gd.SHELL_INTS)
    rows = ly.fseg(F, ints, ly.F_ROWS).reshape(ns * RPS, nv)
    target = ly.fseg(F, ints, ly.F_TGT).reshape(ns, RPS)
    scale = ly.fseg(F, ints, ly.F_SCALE).reshape(ns, RPS)
    active = ly.iseg(ints, ly.I_ACTIVE).reshape(ns, 3)
    H[:, :] = 0.0
    g[:] = 0.0
    a = np.empty(nv)
    for k in range(ns):
        for part in range(3):
            if not active[k, part]:
                continue
            if part == 0:
                first, count, w = 0, si[k, gd.I_MT], sf[k, gd.S_WEIGHT_T]
            elif part == 1:
                first, count, w = 3, si[k, gd.I_MR], sf[k, gd.S_WEIGHT_R]
            else:
                first, count, w = 6, si[k, gd.I_NUNSENSED], sf[k, gd.S_WEIGHT_AXIAL]
            for r in range(first, first + count):
                s = math.sqrt(w * scale[k, r])
                row = rows[k * RPS + r]
                for c in range(nv):
                    a[c] = row[c] * s
                b = target[k, r] * -s
                for c in range(nv):
                    g[c] += a[c] * b
                    for d in range(nv):
                        H[c, d] += a[c] * a[d]
    extra = cfg[ly.C_QP_DAMPING]
    for c in range(nv):
        H[c, c] += extra
    rho = cfg[ly.C_RHO]
    if rho > 0.0:
        jl = ly.fseg(F, ints, ly.F_JL).reshape(ns, 6, nv)
        value = gd.relative_damping(
            rho, sf, si, jl, rows, scale, active, ly.fseg(F, ints, ly.F_RAMPS)
        )
        for c in range(nv):
            H[c, c] += value


@njit(cache=True)
def _clip_into(x: np.ndarray, box: np.ndarray) -> None:
    for j in range(x.shape[0]):
        x[j] = min(max(x[j], box[0, j]), box[1, j])


@njit(cache=True)
def fallback(
    F: np.ndarray, ints: np.ndarray, cfg: np.ndarray, box: np.ndarray, out: np.ndarray
) -> int:
    """Damped least squares per active shell term, summed (eqs. 9, 25-27), clipped into the
    box: 1 (within the box), 2 (clipped), or 0 (failed: rest)."""
    nv, ns = ints[ly.H_NV], ints[ly.H_NS]
    si = ly.iseg(ints, ly.I_SINT).reshape(ns, gd.SHELL_INTS)
    rows = ly.fseg(F, ints, ly.F_ROWS).reshape(ns * RPS, nv)
    target = ly.fseg(F, ints, ly.F_TGT).reshape(ns, RPS)
    active = ly.iseg(ints, ly.I_ACTIVE).reshape(ns, 3)
    cols = ly.iseg(ints, ly.I_COLS).reshape(ns, 2, nv + 1)
    out[:] = 0.0
    for k in range(ns):
        for part in (1, 0):  # a shell's rotation term, then its translation
            if not active[k, part]:
                continue
            first, count = (0, si[k, gd.I_MT]) if part == 0 else (3, si[k, gd.I_MR])
            block = rows[k * RPS + first : k * RPS + first + count]
            reacting = cols[k, part, 1 : 1 + cols[k, part, 0]]
            if not dls(
                block, target[k, first : first + count], cfg[ly.C_DLS_DAMPING], reacting, out
            ):
                return 0
    inside = True
    for j in range(nv):
        if not math.isfinite(out[j]):
            return 0
        if not (out[j] >= box[0, j] and out[j] <= box[1, j]):
            inside = False
    if inside:
        return 1
    _clip_into(out, box)
    return 2


@njit(cache=True)
def _solve(
    F: np.ndarray,
    ints: np.ndarray,
    cfg: np.ndarray,
    box: np.ndarray,
    out: np.ndarray,
    res: np.ndarray,
) -> None:
    """``H``, ``g`` and the box QP into ``out``; on its failure the fallback chain."""
    nv = ints[ly.H_NV]
    H = ly.fseg(F, ints, ly.F_H).reshape(nv, nv)
    g = ly.fseg(F, ints, ly.F_G)
    x = ly.fseg(F, ints, ly.F_X)
    build_qp(F, ints, cfg, H, g)
    iterations = solve_box_qp(
        H, g, box[0], box[1], x, ly.iseg(ints, ly.I_WORKING), ly.fseg(F, ints, ly.F_WORK)
    )
    res[ly.R_ITERATIONS] = iterations
    if iterations >= 0:
        out[:] = x
    else:
        ly.iseg(ints, ly.I_WORKING)[:] = 0
        x[:] = 0.0
        res[ly.R_STATUS] = 2
        outcome = fallback(F, ints, cfg, box, out)
        res[ly.R_FALLBACK] = 1 if outcome > 0 else 2
        res[ly.R_LIMITER] = 1 if outcome == 2 else 0
        if outcome == 0:
            out[:] = 0.0


@njit(cache=True)
def tick(F: np.ndarray, ints: np.ndarray, q: np.ndarray, qprev: np.ndarray, dt: float) -> int:
    """One tick; the command is left in ``qprev`` (and the F_OUT segment), the diagnostics
    in the I_FLAGS, I_ABOUND and I_OUT segments. Returns the active-term mask."""
    nv, ns = ints[ly.H_NV], ints[ly.H_NS]
    cfg = ly.fseg(F, ints, ly.F_CFG)
    opts = ly.iseg(ints, ly.I_OPTS)
    flags = ly.iseg(ints, ly.I_FLAGS)
    res = ly.iseg(ints, ly.I_OUT)
    sf = ly.fseg(F, ints, ly.F_SHELL).reshape(ns, gd.SHELL_FLOATS)
    si = ly.iseg(ints, ly.I_SINT).reshape(ns, gd.SHELL_INTS)
    values = ly.fseg(F, ints, ly.F_READ).reshape(ns, 6)
    present = ly.iseg(ints, ly.I_PRESENT)
    box = ly.fseg(F, ints, ly.F_BOX).reshape(2, nv)
    each = ly.fseg(F, ints, ly.F_EACH).reshape(3, 2, nv)
    out = ly.fseg(F, ints, ly.F_OUT)
    flags[0] = 0
    if opts[ly.O_PREGATED]:
        q_finite = opts[ly.O_Q_FINITE] == 1
    else:
        gate(sf, si, present, values, flags)
        q_finite = True
        for j in range(q.shape[0]):
            if not math.isfinite(q[j]):
                q_finite = False
        if not q_finite:
            _flag(flags, 6, -1)
    tau = cfg[ly.C_TAU]
    if tau > 0.0:
        gd.low_pass(
            -math.expm1(-dt / tau),
            present,
            values,
            ly.fseg(F, ints, ly.F_FILT).reshape(ns, 6),
            ly.iseg(ints, ly.I_HASSTATE),
            si[:, gd.I_NDOFS],
        )
    has_position = opts[ly.O_HAS_POSITION] == 1
    limit_box(
        ly.fseg(F, ints, ly.F_LIM).reshape(5, nv),
        cfg,
        has_position,
        q,
        qprev,
        dt,
        each,
        box,
        flags,
        cfg[ly.C_CONFLICT_TOL],
    )
    mask = 0
    if q_finite:
        mask = tasks(F, ints, q, cfg)
    else:
        ly.iseg(ints, ly.I_ACTIVE)[:] = 0
        ly.fseg(F, ints, ly.F_RAMPS)[:] = 0.0
    res[ly.R_MASK], res[ly.R_STATUS], res[ly.R_ITERATIONS] = mask, 0, 0
    res[ly.R_FALLBACK], res[ly.R_LIMITER] = 0, 0
    if mask == 0:
        out[:] = 0.0
        res[ly.R_STATUS] = 1
    else:
        _solve(F, ints, cfg, box, out, res)
    _clip_into(out, box)
    qprev[:] = out
    active_bounds(out, box, each, 3 if has_position else 2, ly.iseg(ints, ly.I_ABOUND))
    return mask
