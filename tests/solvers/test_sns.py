"""Saturation in the Null Space: its defining properties on random task stacks.

Achieved task velocity = s * demanded (damping 0), s in [0, 1], s = 1 whenever the
unconstrained solution is inside the box (and then the solution is the pseudo-inverse one),
the box held, lower-priority tasks never disturbing higher ones.
"""

from __future__ import annotations

import numpy as np
import pytest

from shellguide.solvers.sns import sns, task_scaling_factor

RNG_SEEDS = range(200)


def _random_problem(
    rng: np.random.Generator, nv: int, ms: tuple[int, ...], box: float
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray, np.ndarray]:
    Js = [rng.normal(size=(m, nv)) for m in ms]
    xs = [rng.normal(size=m) * rng.uniform(0.2, 3.0) for m in ms]
    lower = -rng.uniform(0.05, box, size=nv)
    upper = rng.uniform(0.05, box, size=nv)
    return Js, xs, lower, upper


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_single_task_is_scaled_demand_inside_the_box(seed: int) -> None:
    rng = np.random.default_rng(seed)
    nv = int(rng.integers(3, 8))
    m = int(rng.integers(1, nv))
    (J,), (x,), lower, upper = _random_problem(rng, nv, (m,), 1.5)
    out = sns([J], [x], lower, upper)
    s = out.scales[0]
    assert 0.0 <= s <= 1.0
    assert np.all(out.qdot >= lower - 1e-9) and np.all(out.qdot <= upper + 1e-9)
    np.testing.assert_allclose(J @ out.qdot, s * x, atol=1e-8)
    unconstrained = np.linalg.pinv(J) @ x
    if np.all(unconstrained >= lower) and np.all(unconstrained <= upper):
        assert s == 1.0
        np.testing.assert_allclose(out.qdot, unconstrained, atol=1e-10)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_single_task_scale_is_one_when_a_box_solution_exists_with_slack(seed: int) -> None:
    # A demand made from a joint velocity well inside the box is feasible: SNS must reach it
    # with s = 1 (saturating joints in the null space if the minimum-norm answer leaves the box).
    rng = np.random.default_rng(seed)
    nv = int(rng.integers(4, 8))
    m = int(rng.integers(1, nv - 1))
    J = rng.normal(size=(m, nv))
    lower, upper = -np.ones(nv), np.ones(nv)
    inside = rng.uniform(-0.2, 0.2, size=nv)
    out = sns([J], [J @ inside], lower, upper)
    assert out.scales[0] == 1.0
    np.testing.assert_allclose(J @ out.qdot, J @ inside, atol=1e-8)
    assert np.all(np.abs(out.qdot) <= 1.0 + 1e-9)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_two_tasks_keep_priority_and_scaling(seed: int) -> None:
    rng = np.random.default_rng(seed)
    nv = int(rng.integers(5, 8))
    Js, xs, lower, upper = _random_problem(rng, nv, (2, int(rng.integers(1, 3))), 2.0)
    out = sns(Js, xs, lower, upper)
    s1, s2 = out.scales
    assert 0.0 <= s1 <= 1.0 and 0.0 <= s2 <= 1.0
    assert np.all(out.qdot >= lower - 1e-9) and np.all(out.qdot <= upper + 1e-9)
    # The first task is exactly its scaled demand whatever the second asks.
    np.testing.assert_allclose(Js[0] @ out.qdot, s1 * xs[0], atol=1e-8)
    alone = sns(Js[:1], xs[:1], lower, upper)
    assert alone.scales[0] == pytest.approx(s1, abs=1e-9)
    if s2 > 0.0:
        np.testing.assert_allclose(Js[1] @ out.qdot, s2 * xs[1], atol=1e-7)


def test_damped_unconstrained_equals_damped_least_squares() -> None:
    rng = np.random.default_rng(7)
    J = rng.normal(size=(2, 5)) * 0.3
    x = np.array([0.02, -0.01])
    out = sns([J], [x], -10 * np.ones(5), 10 * np.ones(5), damping=0.1)
    dls = J.T @ np.linalg.solve(J @ J.T + 0.1 * np.eye(2), x)
    assert out.scales == (1.0,)
    np.testing.assert_allclose(out.qdot, dls, atol=1e-12)


def test_scaling_keeps_direction_where_clipping_turns() -> None:
    # One joint per task row: the unconstrained answer (2, 1) in a box of 1 is clipped to (1, 1)
    # (the direction turns by 18 deg); SNS halves it to (1, 0.5) (same direction).
    J = np.eye(2)
    out = sns([J], [np.array([2.0, 1.0])], -np.ones(2), np.ones(2))
    assert out.scales[0] == pytest.approx(0.5)
    np.testing.assert_allclose(out.qdot, [1.0, 0.5])


def test_box_without_zero_scales_from_below() -> None:
    # An acceleration box around a fast previous command excludes rest: s has a lower end.
    J = np.eye(2)
    lower, upper = np.array([0.5, -1.0]), np.array([0.9, 1.0])
    out = sns([J], [np.array([1.0, 0.2])], lower, upper)
    assert out.scales[0] == pytest.approx(0.9)
    np.testing.assert_allclose(out.qdot, [0.9, 0.18])


def test_infeasible_task_is_not_executed() -> None:
    # No s in [0, 1] makes J qdot = s x with qdot in a box that excludes rest in the wrong sense.
    J = np.eye(1)
    out = sns([J], [np.array([1.0])], np.array([-2.0]), np.array([-1.0]))
    assert out.scales == (0.0,)
    np.testing.assert_allclose(out.qdot, [0.0])


def test_scaling_factor_algorithm_2() -> None:
    a, b = np.array([2.0, -1.0]), np.array([0.0, 0.0])
    s, j = task_scaling_factor(a, b, -np.ones(2), np.ones(2), np.ones(2, dtype=bool))
    assert (s, j) == (0.5, 0)
    s, j = task_scaling_factor(a, b, -np.ones(2), np.ones(2), np.array([False, True]))
    assert (s, j) == (1.0, 1)


def test_shape_errors_name_the_problem() -> None:
    with pytest.raises(ValueError, match="Jacobian must be"):
        sns([np.eye(2)], [np.zeros(3)], -np.ones(2), np.ones(2))
    with pytest.raises(ValueError, match="2 Jacobians but 1"):
        sns([np.eye(2), np.eye(2)], [np.zeros(2)], -np.ones(2), np.ones(2))


@pytest.mark.parametrize("seed", range(100))
def test_solver_restarts_from_the_braking_command_when_rest_is_outside_the_box(
    seed: int,
) -> None:
    # An acceleration box around a fast previous command: rest is outside. The achieved task
    # velocity moves from the braking command r straight towards the demand.
    from shellguide.solvers.sns import SNSSolver
    from shellguide.tasks import TaskTerm

    rng = np.random.default_rng(seed)
    nv = 5
    term = TaskTerm("t", 2, nv, range(nv), 1.0)
    term.jacobian[:] = rng.normal(size=(2, nv))
    term.target[:] = rng.normal(size=2)
    term.active = True
    prev = rng.normal(size=nv) * 2.0
    step = rng.uniform(0.05, 0.3, size=nv)
    lower, upper = prev - step, prev + step
    solver = SNSSolver([term], damping=0.0)
    out = solver.solve(lower, upper)
    assert np.all(out.qdot >= lower - 1e-9) and np.all(out.qdot <= upper + 1e-9)
    s = out.scales[0]
    assert 0.0 <= s <= 1.0
    if solver.restarted:
        rest = np.clip(0.0, lower, upper)
        J, x = term.jacobian, term.target
        if s > 0.0:
            np.testing.assert_allclose(J @ out.qdot, J @ rest + s * (x - J @ rest), atol=1e-8)
    else:
        np.testing.assert_allclose(term.jacobian @ out.qdot, s * term.target, atol=1e-8)
