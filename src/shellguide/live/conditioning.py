"""Conditioning around ``Controller.step``: braking, first-order low-pass filters, the box.

Braking (every watchdog uses it): the command is scaled toward zero by one common factor per
tick, as fast as the acceleration limits allow::

    r = min_j(a_max_j dt / |qdot_j|),    qdot <- qdot - r qdot    (rest once r >= 1)

so every joint changes by at most ``a_max_j dt`` (the joint that limits the deceleration by
exactly that), no joint speeds up or changes sign, and all joints reach rest on the same tick:
the robot slows down along the path it was moving on instead of veering (per-joint braking
would stop the joints one after the other and bend the path). It takes
``max_j |qdot_j| / a_max_j`` seconds (rounded up to whole ticks). (The loop clips each step to
the position-limit box as well: a joint near its limit may need to stop sooner.)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["LowPass", "brake_step", "braking_time", "clip_to_box"]

Array = NDArray[np.float64]


def brake_step(
    qdot: Array, a_max: Array, dt: float, out: Array, v_max: Array | None = None
) -> bool:
    """One braking tick from ``qdot`` into ``out``; whether ``out`` is at rest (all zeros).

    Parameters
    ----------
    qdot
        The previous command (rad/s).
    a_max
        Acceleration limits (rad/s^2, > 0).
    dt
        Tick period (s).
    out
        Where the braked command is written (may be ``qdot`` itself).
    v_max
        Velocity limits: a ``qdot`` beyond them (which the loop never sends) is first clipped
        into them (a non-finite entry to zero), so braking from any state ends within
        ``max_j v_max_j / a_max_j`` (whole ticks): a factor ``1 - a dt / 1e308`` rounds to 1.

    The step subtracts ``ratio * qdot`` (``ratio = min_j a_max_j dt / |qdot_j|``): the joint
    that limits the deceleration loses exactly ``a_max_j dt`` of speed, every other joint the
    same fraction of its own (the direction-preserving common factor).
    """
    src = qdot
    if v_max is not None and not bool(np.all(np.abs(qdot) <= v_max)):
        np.clip(np.nan_to_num(qdot, nan=0.0, posinf=0.0, neginf=0.0), -v_max, v_max, out=out)
        src = out
    speed = np.abs(src)
    moving = speed > 0.0
    if not moving.any():
        out[:] = 0.0
        return True
    with np.errstate(over="ignore"):  # a denormal speed: an infinite ratio, rest
        ratio = float(np.min(a_max[moving] * dt / speed[moving]))
    if ratio >= 1.0:
        out[:] = 0.0  # no -0.0
        return True
    np.subtract(src, src * ratio, out=out)
    return False


def braking_time(qdot: Array, a_max: Array, dt: float) -> float:
    """Seconds :func:`brake_step` needs from ``qdot`` to rest (whole ticks)."""
    t = float(np.max(np.abs(qdot) / a_max)) if qdot.size else 0.0
    return math.ceil(t / dt - 1e-9) * dt


def clip_to_box(x: Array, lower: Array, upper: Array) -> None:
    """Clip ``x`` in place to ``[lower, upper]``."""
    np.maximum(x, lower, out=x)
    np.minimum(x, upper, out=x)


class LowPass:
    """First-order low-pass filter ``y_k = y_{k-1} + alpha (x_k - y_{k-1})``.

    ``alpha = 1 - exp(-2 pi f_c dt)`` (the exact discretisation of ``1 / (1 + s / (2 pi f_c))``
    at a fixed period ``dt``), so the output is a convex combination of the input and the
    previous output: it never leaves a box that contains both.

    Parameters
    ----------
    cutoff
        Cut-off frequency ``f_c`` (Hz, > 0).
    dt
        Filter period (s, > 0).
    size
        Length of the filtered vector.
    """

    def __init__(self, cutoff: float, dt: float, size: int) -> None:
        if not (cutoff > 0 and math.isfinite(cutoff)):
            raise ValueError(f"cut-off must be a finite frequency > 0 Hz, got {cutoff!r}")
        self.cutoff = cutoff
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff * dt)
        self.state = np.zeros(size)

    def reset(self, value: Array | float = 0.0) -> None:
        """Restart from ``value`` (default: zero)."""
        self.state[:] = value

    def update(self, x: Array) -> Array:
        """Filter one sample; returns the filter's state (do not keep the reference)."""
        y = self.state
        y += self.alpha * (x - y)
        return y
