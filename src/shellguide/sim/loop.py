"""The one closed loop around ``Controller.step``, for any :class:`~shellguide.sim.plant.Plant`.

Each control tick ``k`` (``t_k = (k + 1) dt``): the plant senses at ``t_k``
(:meth:`~shellguide.sim.plant.Plant.sense`), ``Controller.step(q, readings, dt)`` gives the
command, the plant carries it out over ``dt`` (:meth:`~shellguide.sim.plant.Plant.advance`)
and every recorder gets the tick's :class:`~shellguide.sim.recorder.TickRecord`. The loop
stops after ``n`` ticks or after a tick whose motion says ``stop`` (a physics divergence).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from shellguide.control import Controller
from shellguide.sim.plant import Plant
from shellguide.sim.recorder import Recorder, TickRecord

__all__ = ["run_loop", "run_tick"]


def run_tick(plant: Plant, controller: Controller, k: int, dt: float) -> TickRecord:
    """Tick ``k``: sense at ``t_k = (k + 1) dt``, ``Controller.step``, advance over ``dt``.

    The one tick every closed loop runs (:func:`run_loop`, ``shellguide view --live``'s
    fixed-rate loop).
    """
    t = dt * (k + 1)
    sensed = plant.sense(t)
    out = controller.step(sensed.q, sensed.readings, dt)
    motion = plant.advance(out.qdot, dt)
    return TickRecord(k, t, sensed, out.qdot, out.info, motion)


def run_loop(
    plant: Plant,
    controller: Controller,
    dt: float,
    n: int,
    recorders: Sequence[Recorder],
    progress: Callable[[int], None] | None = None,
) -> str | None:
    """Run ``n`` ticks of ``dt`` from the plant's reset; why it stopped early, or ``None``.

    ``progress`` is called with the ticks done every 100 ticks and at the end (with ``n``
    also when the plant stopped the run early).
    """
    plant.reset()
    controller.reset()
    for k in range(n):
        tick = run_tick(plant, controller, k, dt)
        for recorder in recorders:
            recorder.record(tick)
        if tick.motion.stop is not None:
            if progress is not None:
                progress(n)
            return tick.motion.stop
        if progress is not None and ((k + 1) % 100 == 0 or k + 1 == n):
            progress(k + 1)
    return None
