"""An un-pushed shell's own swing: a reading far below another shell's yields (issue 20; QP).

A shell is a sleeve on springs: when the robot accelerates its link, the sleeve lags by
about ``m a / k`` (2-3.5 mm on the paper's link-5 sleeve under trajectory 1's accelerations,
measured in MuJoCo, docs/guidance.md) and its reading says "pushed" although no hand touches
it. A controller that answers readings at full gain answers that swing too, which moves the
link, which swings the sleeve: 36-60 mrad/s of jitter. An observer subtracting ``m a / k``
needs the sleeve's exact mass (0.5x or 1.5x of it made psi worse than no observer).

This term needs no mass. The swing is caused by the motion another shell's push asks for, so
it is small against that push: on trajectory 1 the pushed shell reads 20-37 mm beyond its
deadband while the free sleeve swings by a tenth of that. Each shell's weight (translation
and rotation rows, and the ramp its axial term follows) is multiplied by

    f_i = smoothstep((e_i / E_i - low) / (high - low)),   E_i = max over the other shells of e_j

with ``e`` the translation reading's excess over its deadband, ``high`` the ratio at which
the shell has its full weight again and ``low = high / 5``; ``f_i = 1`` when no other shell
is pushed. ``f_i`` is a continuous function of the readings (where ``E_i -> 0`` the argument
grows without bound and ``f_i -> 1``; where both vanish the shell's own ramp is 0). Two hands
pushing two shells by comparable amounts keep both at full weight; a hand resting lightly on
one shell while the other is pushed hard is answered in proportion (the price).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from shellguide.tasks.shaping import smoothstep
from shellguide.tasks.shell import ShellTask
from shellguide.tasks.task import Task, TickContext

__all__ = ["ShellYield"]


class ShellYield(Task):
    """Scales each shell task's weights by its dominance factor ``f_i`` (module docstring).

    Runs after the shell tasks and before the axial tasks in a tick.

    Parameters
    ----------
    shell_tasks
        The shell tasks (at least two, or the factor is always 1).
    high
        The ratio ``e_i / E_i`` from which a shell has its full weight (``low = high / 5``).

    Attributes
    ----------
    factors
        This tick's ``f_i`` per shell task name.
    """

    closed_form = False

    def __init__(self, shell_tasks: Sequence[ShellTask], high: float) -> None:
        if not high > 0.0:
            raise ValueError(f"high must be > 0, got {high!r}")
        self.name = "shell_yield"
        self.terms = ()
        self.shell_tasks = tuple(shell_tasks)
        self.high = float(high)
        self.low = self.high / 5.0
        self.factors = {t.name: 1.0 for t in self.shell_tasks}
        self._inputs = [
            (
                t,
                t.name,
                tuple(int(i) for i in t.shell.translation_index),
                t.shell.deadband_translation,
            )
            for t in self.shell_tasks
        ]
        self._excess = [0.0] * len(self._inputs)

    def deactivate(self) -> None:
        """Nothing of its own to switch off."""

    def factor(self, excess: float, other: float) -> float:
        """``f`` for a shell's excess ``excess`` against the largest other excess ``other``."""
        if other <= 0.0:
            return 1.0
        ratio = excess / other
        return smoothstep((ratio - self.low) / (self.high - self.low))

    def update(self, ctx: TickContext) -> None:
        """Scale each shell task's row weights and ``translation_ramp`` by its ``f_i``."""
        readings = ctx.readings
        excess = self._excess
        for k, (_task, name, index, deadband) in enumerate(self._inputs):
            value = readings.get(name)
            if value is None or not index:
                excess[k] = 0.0
                continue
            norm = math.sqrt(sum([value[i] * value[i] for i in index]))
            excess[k] = norm - deadband if norm > deadband else 0.0
        largest = max(excess)
        for k, (task, name, _index, _deadband) in enumerate(self._inputs):
            e = excess[k]
            # The largest other excess: the largest, unless this shell is it.
            other = largest if e < largest else max(excess[:k] + excess[k + 1 :], default=0.0)
            # A held shell holds whatever the others do (its weight is not a push).
            f = 1.0 if task.shell.hold else self.factor(e, other)
            self.factors[name] = f
            if f == 1.0:
                continue
            task.translation_ramp *= f
            for term in task.terms:
                if term.active and term.row_scale is not None:
                    term.row_scale *= f
