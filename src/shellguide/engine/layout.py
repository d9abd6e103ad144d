"""Where each array of the compiled tick lives in its two buffers (one float, one int).

numba's dispatch costs about 0.3 us per array argument, so the tick takes two buffers and
finds its arrays in them: the int buffer's header holds, per segment, its offset and size.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from shellguide.engine import _cache  # noqa: F401  (the cache keyed on every engine file)

# Header of the int buffer: dimensions, then the float and int segment tables.
H_NV, H_NS, H_NJ = 0, 1, 2
F_TABLE, I_TABLE, HEADER = 4, 64, 128

# Float segments.
F_JOINT, F_SHELL, F_LIM, F_CFG, F_JL, F_OMI, F_READ, F_FILT = 0, 1, 2, 3, 4, 5, 6, 7
F_BOX, F_EACH, F_H, F_G, F_X, F_ROWS, F_TGT, F_SCALE = 8, 9, 10, 11, 12, 13, 14, 15
F_WORK, F_RAMPS, F_EXCESS, F_PLACE, F_OUT = 16, 17, 18, 19, 20
N_F = 21
# Int segments.
I_JINT, I_SINT, I_MASK, I_PRESENT, I_HASSTATE, I_ACTIVE, I_WORKING = 0, 1, 2, 3, 4, 5, 6
I_FLAGS, I_ABOUND, I_OUT, I_OPTS, I_COLS = 7, 8, 9, 10, 11
N_I = 12

# Fields of the configuration floats (F_CFG).
C_POS_GAIN, C_HOLD_TIME, C_RETURN_INSIDE, C_QP_DAMPING, C_RHO, C_TAU = 0, 1, 2, 3, 4, 5
C_YIELD_HIGH, C_YIELD_LOW, C_DLS_DAMPING, C_CONFLICT_TOL = 6, 7, 8, 9
N_CFG = 16
# Fields of the options (I_OPTS) and of the outputs (I_OUT).
O_HAS_POSITION, O_YIELD, O_PREGATED, O_Q_FINITE = 0, 1, 2, 3
N_OPTS = 8
R_MASK, R_STATUS, R_ITERATIONS, R_FALLBACK, R_LIMITER = 0, 1, 2, 3, 4
N_OUT = 8


def sizes(nv: int, ns: int, nj: int) -> tuple[list[int], list[int]]:
    """The float and int segment sizes of a robot with ``nv`` joints and ``ns`` shells."""
    from shellguide.engine.guidance import ROWS_PER_SHELL, SHELL_FLOATS, SHELL_INTS
    from shellguide.engine.kinematics import JOINT_FLOATS

    f = [0] * N_F
    f[F_JOINT], f[F_SHELL], f[F_LIM], f[F_CFG] = nj * JOINT_FLOATS, ns * SHELL_FLOATS, 5 * nv, N_CFG
    f[F_JL], f[F_OMI], f[F_READ], f[F_FILT] = ns * 6 * nv, nj * 12, ns * 6, ns * 6
    f[F_BOX], f[F_EACH], f[F_H], f[F_G], f[F_X] = 2 * nv, 6 * nv, nv * nv, nv, nv
    f[F_ROWS], f[F_TGT] = ns * ROWS_PER_SHELL * nv, ns * ROWS_PER_SHELL
    f[F_SCALE], f[F_WORK] = ns * ROWS_PER_SHELL, nv + nv * nv + 16
    f[F_RAMPS], f[F_EXCESS], f[F_PLACE], f[F_OUT] = ns, ns, ns * 12, nv
    i = [0] * N_I
    i[I_JINT], i[I_SINT], i[I_MASK], i[I_PRESENT] = nj * 3, ns * SHELL_INTS, ns * 2 * nv, ns
    i[I_HASSTATE], i[I_ACTIVE], i[I_WORKING] = ns, ns * 3, nv
    i[I_FLAGS], i[I_ABOUND] = 1 + 3 * (2 * ns + 2 + 2 * nv), 1 + 9 * nv
    i[I_OUT], i[I_OPTS], i[I_COLS] = N_OUT, N_OPTS, ns * 2 * (nv + 1)
    return f, i


def allocate(nv: int, ns: int, nj: int) -> tuple[np.ndarray, np.ndarray]:
    """Zeroed float and int buffers with their segment tables filled in."""
    f, i = sizes(nv, ns, nj)
    ints = np.zeros(HEADER + sum(i), dtype=np.int64)
    ints[H_NV], ints[H_NS], ints[H_NJ] = nv, ns, nj
    start = 0
    for k, n in enumerate(f):
        ints[F_TABLE + 2 * k], ints[F_TABLE + 2 * k + 1] = start, n
        start += n
    floats = np.zeros(start)
    start = HEADER
    for k, n in enumerate(i):
        ints[I_TABLE + 2 * k], ints[I_TABLE + 2 * k + 1] = start, n
        start += n
    return floats, ints


@njit(cache=True)
def fseg(F: np.ndarray, ints: np.ndarray, k: int) -> np.ndarray:
    """Float segment ``k`` (a 1-D view)."""
    start = ints[F_TABLE + 2 * k]
    return F[start : start + ints[F_TABLE + 2 * k + 1]]


@njit(cache=True)
def iseg(ints: np.ndarray, k: int) -> np.ndarray:
    """Int segment ``k`` (a 1-D view)."""
    start = ints[I_TABLE + 2 * k]
    return ints[start : start + ints[I_TABLE + 2 * k + 1]]


def fview(F: np.ndarray, ints: np.ndarray, k: int) -> np.ndarray:
    """Float segment ``k`` from Python (a view)."""
    start = int(ints[F_TABLE + 2 * k])
    return F[start : start + int(ints[F_TABLE + 2 * k + 1])]


def iview(ints: np.ndarray, k: int) -> np.ndarray:
    """Int segment ``k`` from Python (a view)."""
    start = int(ints[I_TABLE + 2 * k])
    return ints[start : start + int(ints[I_TABLE + 2 * k + 1])]
