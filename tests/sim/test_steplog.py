"""StepLog: one tick's StepInfo recorded as the runners' columns, lists and counters."""

from __future__ import annotations

import numpy as np

import shellguide as sg
from shellguide.sim.history import History
from shellguide.sim.steplog import StepLog

Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])


def test_records_what_the_controller_said(paper_robot: sg.Robot) -> None:
    hist = History(3)
    log = StepLog(hist)
    ctrl = sg.Controller(paper_robot)
    infos = [ctrl.step(Q0, {"link3": [0.03, 0.0, 0.0]}, 0.001).info for _ in range(3)]
    for k, info in enumerate(infos):
        hist.reserve(k)
        log.record(k, info)
    hist.trim(3)
    cols = hist.columns
    assert cols["n_active"].tolist() == [len(i.active_limits) for i in infos]
    assert cols["limit_active"].tolist() == [bool(i.active_limits) for i in infos]
    assert cols["solve_time"].tolist() == [i.solve_time for i in infos]
    assert log.solvers == [i.solver for i in infos]
    assert log.active_names == [";".join(i.active_limits) for i in infos]
    assert sum(log.status_counts.values()) == 3
    assert sum(log.limit_counts.values()) == sum(len(i.active_limits) for i in infos)
    assert any(infos[0].active_limits)  # a push from rest meets the acceleration box
