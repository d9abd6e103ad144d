"""Run a scenario with one method (:func:`run_method`) or compare several (:func:`compare`).

Every method of a comparison sees the same input: the same robot, initial configuration,
sampling period and hand motion (eqs. 30-33, :class:`~shellguide.sim.plant.KinematicPlant`).
One :class:`~shellguide.Controller` is built per method; the closed loop is
:func:`shellguide.sim.loop.run_loop`, its series kept by
:class:`~shellguide.sim.recorder.RunRecorder` and summarised by
:func:`shellguide.sim.metrics.summarize_run`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from shellguide.control import Controller
from shellguide.geometry.model import CollisionModel
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.clearance import scenario_collision
from shellguide.sim.loop import run_loop
from shellguide.sim.metrics import summarize_run
from shellguide.sim.plant import KinematicPlant
from shellguide.sim.recorder import RunRecorder
from shellguide.sim.result import RunResult

__all__ = ["RunResult", "compare", "run_method"]


def run_method(
    scenario: Scenario,
    method: str,
    *,
    controller: Controller | None = None,
    progress: Callable[[int], None] | None = None,
    collision: CollisionModel | None = None,
) -> RunResult:
    """Simulate the scenario with one method (the kinematic plant).

    Parameters
    ----------
    scenario
        A loaded scenario (:func:`shellguide.scenarios.scenario.load_scenario`).
    method
        One of ``scenario.methods``.
    controller
        Reuse this controller (it is reset); default: build one from the method's config.
    progress
        Called with the number of ticks done, every 100 ticks and at the end.
    collision
        The collision geometry whose distances are recorded; default the scenario's
        (:func:`~shellguide.sim.clearance.scenario_collision`; none: no distance columns).
    """
    cfg = scenario.method(method)
    robot = scenario.robot
    ctrl = controller if controller is not None else Controller(robot, config=cfg)
    plant = KinematicPlant(scenario)
    geometry = collision if collision is not None else scenario_collision(scenario, method)
    recorder = RunRecorder(scenario, plant.driven, plant.reading_shells, collision=geometry)
    wall0 = time.perf_counter()
    run_loop(plant, ctrl, float(scenario.spec.dt), scenario.n_ticks, [recorder], progress)
    wall = time.perf_counter() - wall0
    result = recorder.result(method, plant.q, wall)
    result.summary = summarize_run(scenario, result)
    return result


def compare(
    scenario: Scenario,
    methods: Sequence[str] | None = None,
    *,
    progress: Callable[[str, int], None] | None = None,
) -> dict[str, RunResult]:
    """Run every listed method (default: all the scenario's) on the same input."""
    names = list(methods) if methods is not None else scenario.methods
    results: dict[str, RunResult] = {}
    for name in names:
        cb = None if progress is None else (lambda k, _n=name: progress(_n, k))
        results[name] = run_method(scenario, name, progress=cb)
    return results
