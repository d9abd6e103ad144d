"""The closed loop (shellguide.sim.loop) drives any Plant and hands one TickRecord per tick."""

from __future__ import annotations

import numpy as np
from tests.helpers import SCENARIOS

from shellguide.control import Controller
from shellguide.results.cli_scenarios import load_with_overrides
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.loop import run_loop
from shellguide.sim.plant import HeldReadingsPlant, KinematicPlant, TickMotion, driven_shells
from shellguide.sim.recorder import TickRecord
from shellguide.sim.runner import run_method

SCENARIO = SCENARIOS / "paper_trajectory1.yaml"


class _Ticks:
    def __init__(self) -> None:
        self.ticks: list[TickRecord] = []

    def record(self, tick: TickRecord) -> None:
        self.ticks.append(tick)


class _StopsAt(HeldReadingsPlant):
    """Held readings, and the plant gives up after ``last`` ticks."""

    def __init__(self, robot, q0, last: int) -> None:  # type: ignore[no-untyped-def]
        push = {s: np.full(sh.n_dofs, 0.01) for s, sh in robot.shells.items()}
        super().__init__(robot, q0, lambda: push)
        self.last, self.done = last, 0

    def advance(self, qdot, dt):  # type: ignore[no-untyped-def]
        super().advance(qdot, dt)
        self.done += 1
        return TickMotion({}, {}, stop="gave up" if self.done == self.last else None)


def test_every_recorder_gets_each_tick_and_a_stop_ends_the_run() -> None:
    sc = load_scenario(SCENARIO)
    plant = _StopsAt(sc.robot, sc.q0, last=7)
    seen, progress = _Ticks(), []
    why = run_loop(plant, Controller(sc.robot), 0.001, 50, [seen], progress.append)
    assert why == "gave up"
    assert [t.k for t in seen.ticks] == list(range(7))
    assert [t.t for t in seen.ticks] == [0.001 * (k + 1) for k in range(7)]
    assert progress == [50]  # a run the plant stopped still reports its end
    assert np.linalg.norm(seen.ticks[-1].qdot) > 0  # the held push moved the robot
    assert not np.array_equal(plant.q, sc.q0)


def test_the_kinematic_plant_in_the_loop_is_run_method() -> None:
    sc = load_with_overrides(SCENARIO, ["duration=0.3"])
    method = sc.methods[0]
    direct = run_method(sc, method)
    plant, seen = KinematicPlant(sc), _Ticks()
    ctrl = Controller(sc.robot, config=sc.method(method))
    n = 200
    run_loop(plant, ctrl, float(sc.spec.dt), n, [seen])
    assert plant.driven == driven_shells(sc) == ["link3"]
    got = np.array([t.qdot for t in seen.ticks])
    np.testing.assert_array_equal(got, direct.qdot[:n])
    assert [t.motion.clamps["link3"] for t in seen.ticks] == direct.clamps["link3"][:n].tolist()
