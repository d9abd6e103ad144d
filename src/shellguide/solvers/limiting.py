"""Bring a closed-form command inside the hard-limit box.

Two policies, chosen by the controller's ``limiter`` parameter:

* ``"clip"``: per-joint clipping to the box, what the paper seems to describe (sec. 6.2:
  "the joints' acceleration and speed are also limited"). It changes the command's direction.
* ``"scale"``: multiply the whole command by the largest single factor ``s`` in [0, 1] that puts
  it inside the box, which keeps its direction; where no such factor exists (the box excludes
  the origin's ray, e.g. right after a fast motion), clip the command scaled by the factor
  its upper-side bounds allow (continuous across the switch).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from shellguide.geometry.constraint import scale_into

__all__ = [
    "LIMITERS",
    "LimiterName",
    "clip_to_box",
    "limit_to_box",
    "limit_to_rows",
    "scale_to_box",
]

Array = NDArray[np.float64]
LIMITERS: tuple[Literal["clip", "scale"], ...] = ("clip", "scale")
#: What was done to bring a command inside the box (``StepInfo.limiter``).
LimiterName = Literal["none", "clip", "scale", "scale->clip"]


def clip_to_box(x: Array, lower: Array, upper: Array, out: Array | None = None) -> Array:
    """Per-joint clipping ``min(max(x, lower), upper)``."""
    return np.asarray(np.clip(x, lower, upper, out=out))


def _scale_bounds(x: Array, lower: Array, upper: Array) -> tuple[float, bool]:
    """``(hi_s, feasible)``: the largest ``s`` in [0, 1] meeting every bound that ``s x``
    approaches from inside, and whether it meets all of them (``lower <= hi_s x <= upper``)."""
    lo_s, hi_s, feasible = 0.0, 1.0, True
    for xj, lj, uj in zip(x.tolist(), lower.tolist(), upper.tolist(), strict=True):
        if xj > 0.0:
            lo_s, hi_s = max(lo_s, lj / xj), min(hi_s, uj / xj)
        elif xj < 0.0:
            lo_s, hi_s = max(lo_s, uj / xj), min(hi_s, lj / xj)
        elif not lj <= 0.0 <= uj:
            feasible = False
    return max(hi_s, 0.0), feasible and lo_s <= hi_s


def scale_factor(x: Array, lower: Array, upper: Array) -> float | None:
    """Largest ``s`` in [0, 1] with ``lower <= s x <= upper``, or ``None`` if there is none."""
    hi_s, feasible = _scale_bounds(x, lower, upper)
    return hi_s if feasible else None


def scale_to_box(x: Array, lower: Array, upper: Array) -> tuple[Array, bool]:
    """Direction-keeping scaling; returns ``(command, scaled)``; ``scaled`` is False on fallback.

    Where no single factor fits (the box excludes the ray through the origin), the command is
    ``clip(hi_s x)``, with ``hi_s`` the factor the upper-side bounds allow: at the switch
    ``hi_s x`` is inside the box, so the command is continuous in ``x`` across it (clipping
    ``x`` itself there jumped: 0.5 rad/s for a 1e-4 change, found in review).
    """
    hi_s, feasible = _scale_bounds(x, lower, upper)
    # Scaling is exact in theory; clip the last ulp so the box holds to the bit.
    return clip_to_box(hi_s * x, lower, upper), feasible


def _clip(x: Array, lower: Array, upper: Array) -> tuple[Array, LimiterName]:
    return clip_to_box(x, lower, upper), "clip"


def _scale(x: Array, lower: Array, upper: Array) -> tuple[Array, LimiterName]:
    y, scaled = scale_to_box(x, lower, upper)
    return y, "scale" if scaled else "scale->clip"


#: The limiters by the name ``ControllerConfig.limiter`` takes.
_LIMITER_FUNCTIONS: dict[str, Callable[[Array, Array, Array], tuple[Array, LimiterName]]] = {
    "clip": _clip,
    "scale": _scale,
}


def limit_to_box(
    x: Array, lower: Array, upper: Array, mode: Literal["clip", "scale"] = "clip"
) -> tuple[Array, LimiterName]:
    """Apply a limiter; returns the command and what was done (``"none"``, ``"clip"``,
    ``"scale"`` or ``"scale->clip"``)."""
    limiter = _LIMITER_FUNCTIONS.get(mode)
    if limiter is None:
        raise ValueError(f"limiter must be one of {LIMITERS}, got {mode!r}")
    if bool(np.all(x >= lower) and np.all(x <= upper)):
        return x.copy(), "none"
    return limiter(x, lower, upper)


def limit_to_rows(x: Array, G: Array, h: Array, rest: Array) -> tuple[Array, bool]:
    """Bring ``x`` (inside the box) into the rows ``G x <= h`` along the segment to ``rest``
    (the box's point closest to rest, which satisfies every row:
    :class:`shellguide.limits.collision.CollisionLimit`): ``rest + s (x - rest)`` with the
    largest ``s`` in [0, 1] (:func:`shellguide.geometry.constraint.scale_into`). Both ends are
    in the box, so the result is too; the direction from ``rest`` is kept and ``s`` is
    continuous in the inputs. Returns ``(command, scaled)``."""
    d = x - rest
    room = np.maximum(h - G @ rest, 0.0)  # >= 0 by the relaxation; rounding clamped
    s = scale_into(d, G, room)
    return rest + d, s < 1.0
