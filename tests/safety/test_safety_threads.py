"""Threading rules: one controller is refused from a second thread while in use; two
controllers in two threads are independent (issue 9, item 3)."""

from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np
import pytest
from tests.safety.support import assert_command_safe, robot_variant

import shellguide as sg
from shellguide.core.errors import ConcurrentStepError
from shellguide.solvers.backends import QPBackend, QPResult, make_backend

DT = 1e-3
Q0 = np.array([0.2, math.pi / 2, 0.1, 0.3, 0.2])
PUSH = {"link3": np.array([0.03, 0.02, 0.3]), "link5": np.array([-0.03, 0.01, 0.3])}


class BlockingBackend(QPBackend):
    """daqp, but the first solve waits until the test lets it go (a tick held mid-solve)."""

    name = "blocking"

    def __init__(self, nv: int) -> None:
        self.inner = make_backend("daqp", nv)
        self.entered = threading.Event()
        self.release = threading.Event()

    def solve(self, H: Any, g: Any, lb: Any, ub: Any, x0: Any) -> QPResult:
        self.entered.set()
        assert self.release.wait(10.0)
        return self.inner.solve(H, g, lb, ub, x0)


def test_a_second_thread_inside_step_is_refused() -> None:
    """While thread A is inside ``step`` (held in the back-end), ``step`` and ``reset`` from
    the main thread raise :class:`ConcurrentStepError` (a ``RuntimeError``) and change
    nothing; A's command is then safe and the controller works on (before issue 9 the calls
    ran concurrently on shared buffers: commands up to 4.3 x v_max, aborts)."""
    robot = robot_variant("paper")
    backend = BlockingBackend(robot.nv)
    ctrl = sg.Controller(robot, solver="qp", backend=backend)
    results: list[sg.StepResult] = []
    worker = threading.Thread(target=lambda: results.append(ctrl.step(Q0, PUSH, DT)))
    worker.start()
    try:
        assert backend.entered.wait(10.0)
        with pytest.raises(ConcurrentStepError, match=r"Controller\.step .*one Controller per"):
            ctrl.step(Q0, PUSH, DT)
        with pytest.raises(RuntimeError, match=r"Controller\.reset"):
            ctrl.reset()
    finally:
        backend.release.set()
        worker.join(10.0)
    assert len(results) == 1
    assert_command_safe(robot, results[0], np.zeros(robot.nv), DT, Q0)
    np.testing.assert_array_equal(ctrl.qdot_prev, results[0].qdot)  # reset was refused
    out = ctrl.step(Q0, PUSH, DT)
    assert_command_safe(robot, out, results[0].qdot, DT, Q0)


def test_two_controllers_in_two_threads_match_the_sequential_run() -> None:
    """Two controllers stepping in two threads at once give exactly the commands each gives
    alone."""
    robot = robot_variant("paper")

    def run(out: list[np.ndarray]) -> None:
        ctrl = sg.Controller(robot, solver="qp")
        q = Q0.copy()
        for _ in range(300):
            qdot = ctrl.step(q, PUSH, DT).qdot
            q = q + qdot * DT
            out.append(qdot)

    alone: list[np.ndarray] = []
    run(alone)
    outs: list[list[np.ndarray]] = [[], []]
    threads = [threading.Thread(target=run, args=(o,)) for o in outs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60.0)
    for out in outs:
        np.testing.assert_array_equal(np.array(out), np.array(alone))
