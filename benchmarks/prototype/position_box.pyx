# cython: boundscheck=False, wraparound=False, cdivision=True, language_level=3
"""Prototype (issue 12, item 3): PositionLimit.compute_bounds as one compiled call.

Not part of shellguide: built and measured by benchmarks/prototype/measure.py to weigh a
compiled piece (docs/performance.md). Same operations as the NumPy code in
shellguide/limits/position.py, element by element, with the C library's sqrt and hypot
(which NumPy's ufuncs call too).
"""
from libc.math cimport sqrt, hypot, isfinite, INFINITY, isnan


def position_box(const double[::1] q, const double[::1] qdot_prev, double dt,
                 const double[::1] q_min,
                 const double[::1] q_max, const double[::1] a_max, double gain,
                 bint return_inside,
                 double[::1] lower, double[::1] upper):
    cdef Py_ssize_t j, n = q.shape[0]
    cdef double up, lo, a_dt, v, brake_up, brake_lo, step_up, step_lo, u, l, d
    for j in range(n):
        up = q_max[j] - q[j]
        lo = q_min[j] - q[j]
        a_dt = a_max[j] * dt
        d = up if up >= 0.0 else 0.0  # np.maximum(up, 0): nan propagates
        if isnan(up):
            d = up
        v = hypot(a_dt, sqrt(2.0 * a_max[j] * d)) - a_dt
        brake_up = v if v >= 0.0 else 0.0  # np.fmax(v, 0): nan -> 0
        d = -lo if -lo >= 0.0 else 0.0
        if isnan(lo):
            d = -lo
        v = hypot(a_dt, sqrt(2.0 * a_max[j] * d)) - a_dt
        brake_lo = -(v if v >= 0.0 else 0.0)
        step_up = gain * up / dt
        step_lo = gain * lo / dt
        if up >= 0.0:
            if not (step_up >= qdot_prev[j] - a_dt or isnan(step_up)):
                step_up = qdot_prev[j] - a_dt
        if lo <= 0.0:
            if not (step_lo <= qdot_prev[j] + a_dt or isnan(step_lo)):
                step_lo = qdot_prev[j] + a_dt
        u = step_up if (step_up <= brake_up or isnan(step_up)) else brake_up
        l = step_lo if (step_lo >= brake_lo or isnan(step_lo)) else brake_lo
        if q[j] > q_max[j] and not (l <= u or isnan(l)):
            l = u
        if q[j] < q_min[j] and not (u >= l or isnan(u)):
            u = l
        if not return_inside:
            if q[j] > q_max[j] and not (u >= 0.0 or isnan(u)):
                u = 0.0
            if q[j] < q_min[j] and not (l <= 0.0 or isnan(l)):
                l = 0.0
        if not isfinite(q_max[j]) or not isfinite(q[j]):
            u = INFINITY
        if not isfinite(q_min[j]) or not isfinite(q[j]):
            l = -INFINITY
        upper[j] = u
        lower[j] = l
