"""The strategy registry and protocol, and SNS under a time budget (issues 19 and 21)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from tests.helpers import ROBOT

import shellguide as sg
from shellguide.solvers.sns import OverBudgetError, sns
from shellguide.solvers.strategy import (
    STRATEGIES,
    ClosedFormStrategy,
    QPStrategy,
    SNSStrategy,
    Status,
)

Q_PUSH = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
PUSH = {"link3": np.array([0.03, 0.01, 0.2]), "link5": np.array([-0.02, 0.03, -0.1])}


def test_every_solver_name_is_a_registered_strategy_in_order() -> None:
    assert tuple(STRATEGIES) == sg.SOLVERS
    assert sg.SOLVERS[:2] == ("qp", "sns")


@pytest.mark.parametrize("name", list(STRATEGIES))
def test_each_registered_strategy_builds_and_solves_a_push(name: str) -> None:
    robot = sg.load_robot(ROBOT)
    ctrl = sg.Controller(robot, solver=name)
    kinds = {"qp": QPStrategy, "sns": SNSStrategy}
    assert isinstance(ctrl.strategy, kinds.get(name, ClosedFormStrategy))
    out = ctrl.step(Q_PUSH, PUSH, 0.001)
    assert np.all(np.isfinite(out.qdot))
    assert out.info.requested == ctrl.strategy.label
    assert out.info.status in (Status.SOLVED, Status.SCALED) or out.info.fallback


def test_no_demand_is_the_no_demand_status() -> None:
    ctrl = sg.Controller(sg.load_robot(ROBOT), solver="sns")
    out = ctrl.step(Q_PUSH, {}, 0.001)
    assert out.info.status is Status.NO_DEMAND and out.info.status == "no demand"


def test_sns_over_its_time_budget_falls_back_like_the_qp() -> None:
    """Before issue 21, SNS ignored ``time_budget``: this tick took SNS's answer."""
    robot = sg.load_robot(ROBOT)
    ctrl = sg.Controller(robot, solver="sns", time_budget=1e-9)
    out = ctrl.step(Q_PUSH, PUSH, 0.001)
    assert out.info.fallback and out.info.solver == "dls"
    assert "time budget" in (out.info.fallback_reason or "")
    generous = sg.Controller(robot, solver="sns", time_budget=10.0).step(Q_PUSH, PUSH, 0.001)
    assert not generous.info.fallback and generous.info.solver == "sns"


def test_sns_stops_at_its_deadline_within_one_saturation_step() -> None:
    """A 40-joint stack of four tasks in a tight box: without a deadline it saturates many
    joints; with one already passed it stops before the first step."""
    rng = np.random.default_rng(0)
    nv = 40
    jacobians = [rng.normal(size=(3, nv)) for _ in range(4)]
    targets = [rng.normal(size=3) * 50.0 for _ in range(4)]
    lower, upper = -np.full(nv, 0.01), np.full(nv, 0.01)
    with pytest.raises(OverBudgetError):
        sns(jacobians, targets, lower, upper, deadline=time.perf_counter() - 1.0)
    out = sns(jacobians, targets, lower, upper, deadline=time.perf_counter() + 60.0)
    assert sum(len(s) for s in out.saturated) > 4  # the full solve takes many steps
