"""Reading conditioning: a first-order low-pass of each shell's reading (issue 20).

Every front-end (simulation, physics, live, view) hands the controller raw shell readings;
:class:`ReadingFilter` runs inside :meth:`shellguide.Controller.step`, after the input gate
has checked and clamped them, so all of them see the same conditioning. It is the
zero-order-hold discretisation of ``tau y' = x - y``:

    y_k = y_{k-1} + alpha (x_k - y_{k-1}),   alpha = 1 - exp(-dt / tau)

continuous in the readings (``y_k`` is an affine function of ``x_k`` with slope ``alpha``),
with a unit step reaching ``1 - exp(-t / tau)`` (63 % after ``tau``). Its state starts at
the shell's neutral reading (zeros: a shell at rest) and returns there when the controller
is reset; a shell whose reading is absent (``None``: not given, non-finite or stale) makes no
demand and its state is forgotten, so a reading that comes back is faded in again from
neutral rather than jumping. ``tau = 0`` turns it off (readings pass unchanged).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

__all__ = ["ReadingFilter"]


class ReadingFilter:
    """First-order low-pass of the shells' readings, one state per shell.

    Parameters
    ----------
    shells
        The shells' names and numbers of DOFs.
    time_constant
        ``tau`` in seconds (``0``: off).
    """

    def __init__(self, shells: Iterable[tuple[str, int]], time_constant: float) -> None:
        if not (math.isfinite(time_constant) and time_constant >= 0.0):
            raise ValueError(f"time_constant must be a finite number >= 0, got {time_constant!r}")
        self.time_constant = float(time_constant)
        self.enabled = self.time_constant > 0.0
        self._sizes = dict(shells)
        self._state: dict[str, list[float]] = {}
        self._dt = -1.0
        self._alpha = 1.0

    def reset(self) -> None:
        """Every shell back to neutral (zeros)."""
        self._state.clear()

    def alpha(self, dt: float) -> float:
        """``1 - exp(-dt / tau)``, the weight of this tick's raw reading (1 when off)."""
        if not self.enabled:
            return 1.0
        if dt != self._dt:
            self._dt, self._alpha = dt, -math.expm1(-dt / self.time_constant)
        return self._alpha

    def apply(self, readings: dict[str, list[float] | None], dt: float) -> None:
        """Replace each present reading in ``readings`` (the gate's Python-float lists) by its
        filtered value, in place; an absent one (``None``) clears that shell's state."""
        if not self.enabled:
            return
        a = self.alpha(dt)
        state = self._state
        for name, value in readings.items():
            if value is None:
                state.pop(name, None)
                continue
            y = state.get(name)
            if y is None:
                y = state[name] = [0.0] * self._sizes.get(name, len(value))
            for k, x in enumerate(value):
                y[k] += a * (x - y[k])
            readings[name] = list(y)
