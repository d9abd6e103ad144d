"""Accuracy of the benchmark's answers: every QP back-end against an exact active-set solution
of the same QP, and mink's and pink's answers against shellguide's QP with their box."""

from __future__ import annotations

from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.baselines import MinkTick, PinkTick, exact_box_qp, exact_box_qp_daqp
from benchmarks.scenarios import Recording
from shellguide.solvers.backends import QPBackend, QpsolversBackend, make_backend
from shellguide.solvers.strategy import QPStrategy

__all__ = ["DEFAULT_BACKEND", "library_agreement", "qp_accuracy"]

DEFAULT_BACKEND = sg.ControllerConfig().backend


def qp_accuracy(
    robot: sg.Robot, rec: Recording, backend: str | None, qpsolvers_defaults: bool = False
) -> dict[str, Any]:
    """Replay ``rec`` with one back-end and compare each tick with an exact solution.

    The reference solves the tick's own QP (``H``, ``g`` and box of that controller's tick) by
    quadprog (by a cold daqp solve for the quadprog back-end itself). ``qpsolvers_defaults``
    runs the back-end through qpsolvers with the solver's own default tolerances, to show what
    shellguide's settings buy.
    """
    name = backend or DEFAULT_BACKEND
    chosen: str | QPBackend = name
    if qpsolvers_defaults:
        generic = QpsolversBackend(name)
        generic.settings = {}
        chosen = generic
    ctrl = sg.Controller(robot, backend=chosen)
    assert isinstance(ctrl.strategy, QPStrategy)
    # The back-end's own answer (before the controller's bound check, fallback and clip), from
    # a second instance fed the same QPs (qpsolvers' calls keep no state: one instance).
    raw_backend = generic if qpsolvers_defaults else make_backend(name, robot.nv)
    reference = exact_box_qp_daqp if name == "quadprog" else exact_box_qp
    worst = worst_saturated = worst_raw = 0.0
    saturated = fallbacks = 0
    for q, readings in zip(rec.q, rec.readings, strict=True):
        out = ctrl.step(q, readings, rec.dt)
        if out.info.solver == "rest":
            continue
        H, g = ctrl.strategy.qp.H, ctrl.strategy.qp.g
        lower, upper = ctrl.limits.lower, ctrl.limits.upper
        x = reference(H, g, lower, upper)
        err = float(np.max(np.abs(out.qdot - x)))
        worst = max(worst, err)
        if out.info.active_limits:
            saturated += 1
            worst_saturated = max(worst_saturated, err)
        fallbacks += out.info.fallback
        raw = raw_backend.solve(H, g, lower, upper, out.qdot).x
        if raw is not None:
            worst_raw = max(worst_raw, float(np.max(np.abs(raw - x))))
    return {
        "backend": name,
        "settings": "solver defaults via qpsolvers" if qpsolvers_defaults else "shellguide",
        "worst_error_rad_s": worst,
        "worst_error_saturated_rad_s": worst_saturated,
        "worst_backend_answer_error_rad_s": worst_raw,
        "saturated_share": saturated / len(rec),
        "fallbacks": fallbacks,
    }


def library_agreement(robot: sg.Robot, rec: Recording) -> dict[str, float]:
    """Worst difference of mink's and pink's velocities from shellguide's least-squares QP
    (the objective they can express) with their box."""
    ctrl = sg.Controller(robot, objective="least_squares")
    assert isinstance(ctrl.strategy, QPStrategy)
    ticks = {"mink": MinkTick(robot), "pink": PinkTick(robot)}
    worst = dict.fromkeys(ticks, 0.0)
    violation = dict.fromkeys(ticks, 0.0)
    v = robot.velocity_limit
    for q, readings in zip(rec.q, rec.readings, strict=True):
        ctrl.step(q, readings, rec.dt)  # builds H and g for these inputs
        x = exact_box_qp(ctrl.strategy.qp.H, ctrl.strategy.qp.g, -v, v)
        for name, tick in ticks.items():
            y = tick.step(q, readings, rec.dt)
            worst[name] = max(worst[name], float(np.max(np.abs(y - x))))
            violation[name] = max(violation[name], float(np.max(np.abs(y) - v)))
    out = {f"{k}_worst_difference_rad_s": val for k, val in worst.items()}
    out.update({f"{k}_worst_velocity_limit_excess_rad_s": val for k, val in violation.items()})
    return out
