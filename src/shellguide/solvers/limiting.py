"""Bring a closed-form command inside the hard-limit box.

Two policies, chosen by the controller's ``limiter`` parameter:

* ``"clip"``: per-joint clipping to the box, what the paper seems to describe (sec. 6.2:
  "the joints' acceleration and speed are also limited"). It changes the command's direction.
* ``"scale"``: multiply the whole command by the largest single factor ``s`` in [0, 1] that puts
  it inside the box, which keeps its direction; where no such factor exists (the box excludes
  the origin's ray, e.g. right after a fast motion), fall back to clipping.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["LIMITERS", "clip_to_box", "limit_to_box", "scale_to_box"]

Array = NDArray[np.float64]
LIMITERS = ("clip", "scale")


def clip_to_box(x: Array, lower: Array, upper: Array, out: Array | None = None) -> Array:
    """Per-joint clipping ``min(max(x, lower), upper)``."""
    return np.asarray(np.clip(x, lower, upper, out=out))


def scale_factor(x: Array, lower: Array, upper: Array) -> float | None:
    """Largest ``s`` in [0, 1] with ``lower <= s x <= upper``, or ``None`` if there is none."""
    lo_s, hi_s = 0.0, 1.0
    for xj, lj, uj in zip(x.tolist(), lower.tolist(), upper.tolist(), strict=True):
        if xj > 0.0:
            lo_s, hi_s = max(lo_s, lj / xj), min(hi_s, uj / xj)
        elif xj < 0.0:
            lo_s, hi_s = max(lo_s, uj / xj), min(hi_s, lj / xj)
        elif not lj <= 0.0 <= uj:
            return None
        if lo_s > hi_s:
            return None
    return hi_s


def scale_to_box(x: Array, lower: Array, upper: Array) -> tuple[Array, bool]:
    """Direction-keeping scaling; returns ``(command, scaled)``; ``scaled`` is False on fallback."""
    s = scale_factor(x, lower, upper)
    if s is None:
        return clip_to_box(x, lower, upper), False
    # Scaling is exact in theory; clip the last ulp so the box holds to the bit.
    return clip_to_box(s * x, lower, upper), True


def limit_to_box(
    x: Array, lower: Array, upper: Array, mode: Literal["clip", "scale"] = "clip"
) -> tuple[Array, str]:
    """Apply a limiter; returns the command and what was done (``"none"``, ``"clip"``,
    ``"scale"`` or ``"scale->clip"``)."""
    inside = bool(np.all(x >= lower) and np.all(x <= upper))
    if inside:
        return x.copy(), "none"
    if mode == "clip":
        return clip_to_box(x, lower, upper), "clip"
    if mode == "scale":
        y, scaled = scale_to_box(x, lower, upper)
        return y, "scale" if scaled else "scale->clip"
    raise ValueError(f"limiter must be one of {LIMITERS}, got {mode!r}")
