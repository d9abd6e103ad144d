"""Every installed QP back-end agrees with an exact active-set solution, also when the limits
saturate (accuracy, not timing: speed lives in benchmarks/).

The reference is quadprog's Goldfarb-Idnani dual active-set method called directly (for the
quadprog back-end itself, a cold daqp solve), on the very QP the controller built.
"""

from __future__ import annotations

import numpy as np
import pytest
import quadprog

import shellguide as sg
from shellguide.solvers.qp import BACKENDS, QPSolver, available_backends, make_backend
from shellguide.solvers.strategy import QPStrategy
from shellguide.tasks import TaskTerm, TermStack

#: Required agreement with the exact solution (rad/s): the shipped defaults must meet it.
TOLERANCE = 1e-6

INSTALLED = [b for b in BACKENDS if b in available_backends()]


def exact(H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """quadprog on ``min 1/2 x'Hx + g'x, lower <= x <= upper`` (collapsed bounds as
    equalities, which quadprog needs)."""
    n = len(g)
    fixed = lower == upper
    eye = np.eye(n)
    C = np.hstack([eye[:, fixed], eye[:, ~fixed], -eye[:, ~fixed]])
    b = np.concatenate([lower[fixed], lower[~fixed], -upper[~fixed]])
    return np.asarray(quadprog.solve_qp(H, -g, C, b, int(fixed.sum()))[0])


def exact_daqp(H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """A cold daqp solve of the same problem (to check the quadprog back-end)."""
    import daqp

    x, _, flag, _ = daqp.solve(
        H,
        g,
        np.zeros((0, len(g))),
        upper,
        lower,
        np.zeros(len(g), dtype=np.int32),
        primal_tol=1e-12,
    )
    assert flag >= 1
    return np.asarray(x)


def reference_for(backend: str):  # type: ignore[no-untyped-def]
    return exact_daqp if backend == "quadprog" else exact


def saturated_problems(rng: np.random.Generator, n: int, count: int):  # type: ignore[no-untyped-def]
    """Random strictly convex QPs whose unconstrained optimum lies outside the box."""
    for k in range(count):
        J = rng.normal(size=(6, n)) * rng.uniform(0.05, 1.0)
        H = J.T @ J + 0.1 * np.eye(n)
        x_free = rng.normal(size=n) * 10.0  # far outside a box of a few rad/s
        g = -H @ x_free
        centre = rng.uniform(-3.0, 3.0, size=n)
        half = rng.uniform(0.01, 0.5, size=n)
        lower, upper = centre - half, centre + half
        if k % 4 == 0:  # a collapsed box (lower == upper), as LimitSet yields on a conflict
            lower[0] = upper[0]
        yield H, g, lower, upper


@pytest.mark.parametrize("backend", INSTALLED)
@pytest.mark.parametrize("n", [5, 7])
def test_backend_matches_exact_solution_on_saturated_problems(
    backend: str, n: int, rng: np.random.Generator
) -> None:
    solver = make_backend(backend, n)
    reference = reference_for(backend)
    x_prev = None
    for H, g, lower, upper in saturated_problems(rng, n, 40):
        result = solver.solve(H, g, lower, upper, x_prev)
        x, status = result.x, result.status
        assert x is not None, status
        x_ref = reference(H, g, lower, upper)
        active = (x_ref <= lower + 1e-9) | (x_ref >= upper - 1e-9)
        assert active.any()  # the case really saturates
        np.testing.assert_allclose(x, x_ref, atol=TOLERANCE, rtol=0)
        x_prev = x  # warm start from the previous answer, as the controller does


@pytest.mark.parametrize("backend", INSTALLED)
def test_backend_reports_an_empty_box_as_a_failure(backend: str) -> None:
    solver = make_backend(backend, 3)
    result = solver.solve(
        np.eye(3), np.zeros(3), np.array([1.0, 0, 0]), np.array([0.0, 1, 1]), None
    )
    x, status = result.x, result.status
    assert x is None and status
    # ... and recovers on the next, feasible problem.
    result = solver.solve(np.eye(3), -np.ones(3), -np.ones(3) * 0.5, np.ones(3) * 0.5, None)
    x, status = result.x, result.status
    assert x is not None, status
    np.testing.assert_allclose(x, [0.5, 0.5, 0.5], atol=TOLERANCE)


def _saturating_run(  # type: ignore[no-untyped-def]
    robot: sg.Robot, backend: str, ticks: int = 150, shells: tuple[str, ...] = ("link3", "link5")
):
    """Controller ticks on the paper's robot with pushes large enough to hit the limits (one
    shell pushed: its axial task is active; two: the axial tasks yield)."""
    ctrl = sg.Controller(robot, backend=backend, engine="python")  # (the back-end's H, g)
    q = np.array([0.0, np.pi / 2, 0.0, 0.3, 0.2])
    dt = 0.004
    for k in range(ticks):
        phase = 2 * np.pi * k / 60
        readings = {
            "link3": np.array([0.04 * np.cos(phase), 0.03 * np.sin(phase), 0.2 * np.sin(phase)]),
            "link5": np.array([0.03 * np.sin(phase), -0.04 * np.cos(phase), 0.1]),
        }
        readings = {k: v for k, v in readings.items() if k in shells}
        out = ctrl.step(q, readings, dt)
        yield ctrl, out
        q = q + out.qdot * dt


@pytest.mark.parametrize("shells", [("link3", "link5"), ("link3",)])
@pytest.mark.parametrize("backend", INSTALLED)
def test_controller_tick_matches_exact_solution(
    backend: str, shells: tuple[str, ...], paper_robot: sg.Robot
) -> None:
    reference = reference_for(backend)
    saturated = 0
    for ctrl, out in _saturating_run(paper_robot, backend, shells=shells):
        assert isinstance(ctrl.strategy, QPStrategy)
        assert not out.info.fallback, out.info.fallback_reason
        assert out.info.solver == f"qp/{backend}"
        x_ref = reference(
            ctrl.strategy.qp.H, ctrl.strategy.qp.g, ctrl.limits.lower, ctrl.limits.upper
        )
        np.testing.assert_allclose(out.qdot, x_ref, atol=TOLERANCE, rtol=0)
        saturated += bool(out.info.active_limits)
    assert saturated >= 50  # most of these ticks hit a velocity or acceleration bound


#: Back-ends exact to 1e-9 rad/s on saturated ticks (issue 10's target); osqp's ADMM stops at
#: ~1e-9 (1.4e-9 measured by benchmarks/tick.py), so it keeps the general TOLERANCE above.
EXACT = [b for b in ("daqp", "quadprog", "proxqp") if b in INSTALLED]


@pytest.mark.parametrize("backend", EXACT)
def test_default_objective_is_exact_on_saturated_ticks(backend: str, paper_robot: sg.Robot) -> None:
    # One shell pushed: the direction split, the deadband ramps and the axial task all active.
    reference = reference_for(backend)
    worst, saturated = 0.0, 0
    for ctrl, out in _saturating_run(paper_robot, backend, shells=("link3",)):
        assert isinstance(ctrl.strategy, QPStrategy)
        assert "link3.axial" in out.info.active_tasks or not out.info.active_tasks
        if out.info.active_limits:
            x_ref = reference(
                ctrl.strategy.qp.H, ctrl.strategy.qp.g, ctrl.limits.lower, ctrl.limits.upper
            )
            worst = max(worst, float(np.max(np.abs(out.qdot - x_ref))))
            saturated += 1
    assert saturated >= 50
    assert worst <= 1e-9, worst


def test_backends_agree_with_each_other_tick_by_tick(paper_robot: sg.Robot) -> None:
    runs = {b: [out.qdot for _, out in _saturating_run(paper_robot, b, 60)] for b in INSTALLED}
    first = runs[INSTALLED[0]]
    for backend, qdots in runs.items():
        np.testing.assert_allclose(
            np.array(qdots), np.array(first), atol=2 * TOLERANCE, err_msg=backend
        )


def test_stacked_build_equals_the_per_term_sum(rng: np.random.Generator) -> None:
    nv = 6
    terms = [
        TaskTerm(f"t{i}", m, nv, np.arange(nv), w)
        for i, (m, w) in enumerate([(2, 1.0), (1, 0.5), (3, 2.0), (6, 0.01)])
    ]
    stack = TermStack(terms)
    solver = QPSolver(nv, "daqp", damping=0.1)
    for trial in range(5):
        for k, term in enumerate(terms):
            term.jacobian[:] = rng.normal(size=term.jacobian.shape)
            term.target[:] = rng.normal(size=term.target.shape)
            term.active = (trial + k) % 3 != 0
        solver.build(stack)
        H_stack, g_stack = solver.H.copy(), solver.g.copy()
        H_ref, g_ref = 0.1 * np.eye(nv), np.zeros(nv)
        for term in terms:
            term.compute_qp_objective(H_ref, g_ref)
        np.testing.assert_allclose(H_stack, H_ref, atol=1e-12)
        np.testing.assert_allclose(g_stack, g_ref, atol=1e-12)
        assert np.array_equal(H_stack, H_stack.T)


def test_term_stack_keeps_values_and_shares_memory() -> None:
    terms = [TaskTerm("a", 2, 3, [0, 1], 1.0), TaskTerm("b", 1, 3, [2], 4.0)]
    terms[0].jacobian[:] = 1.0
    terms[1].target[:] = 7.0
    stack = TermStack(terms)
    assert stack.jacobian[:2].sum() == 6.0 and stack.target[2] == 7.0
    terms[1].jacobian[0, 2] = 5.0  # an in-place update of a term is seen by the stack
    assert stack.jacobian[2, 2] == 5.0
    assert list(stack) == terms and len(stack) == 2 and stack[1] is terms[1]
    terms[1].active = True
    np.testing.assert_allclose(stack.refresh_weights(), [0.0, 0.0, 2.0])
    with pytest.raises(ValueError, match="at least one"):
        TermStack([])
