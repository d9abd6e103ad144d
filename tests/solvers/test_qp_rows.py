"""General rows ``G x <= h`` in every direct QP back-end, and the closed forms' row limiter."""

from __future__ import annotations

import numpy as np
import pytest

from shellguide.limits.collision import LinearRows
from shellguide.solvers.backends import available_backends, make_backend
from shellguide.solvers.limiting import limit_to_rows
from shellguide.solvers.qp import QPSolver

BACKENDS = [b for b in ("daqp", "proxqp", "osqp", "quadprog") if b in available_backends()]


def _problem(rng: np.random.Generator, nv: int = 5, m: int = 8, used: int = 3) -> tuple:
    M = rng.normal(size=(nv, nv))
    H = M @ M.T + 0.1 * np.eye(nv)
    g = rng.normal(size=nv) * 3.0
    lb, ub = -np.ones(nv), np.ones(nv)
    G = np.zeros((m, nv))
    G[:used] = rng.normal(size=(used, nv))
    h = np.full(m, np.inf)
    h[:used] = rng.uniform(0.0, 0.3, used)
    return H, g, lb, ub, G, h


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_backend_solves_the_rows_as_quadprog(backend: str, rng: np.random.Generator) -> None:
    reference = make_backend("quadprog", 5)
    solver = make_backend(backend, 5)
    assert solver.takes_rows
    for _ in range(20):  # the same persistent problem updated in place
        H, g, lb, ub, G, h = _problem(rng)
        expected = reference.solve(H, g, lb, ub, None, G=G, h=h).x
        got = solver.solve(H, g, lb, ub, None, G=G, h=h).x
        assert np.all(G @ expected <= h + 1e-9)
        assert got == pytest.approx(expected, abs=1e-6)
        assert solver.solve(H, g, lb, ub, None).x == pytest.approx(  # box only: unchanged
            reference.solve(H, g, lb, ub, None).x, abs=1e-6
        )


def test_a_box_only_backend_is_not_asked_with_rows() -> None:
    class BoxOnly:  # a user back-end written for the box: never asked on ticks with rows
        name = "box_only"
        numpy_free = False
        reads_x0 = False

        def solve(self, H, g, lb, ub, x0):  # type: ignore[no-untyped-def]
            raise AssertionError("called with rows")

    from shellguide.tasks import TaskTerm, TermStack

    term = TaskTerm("t", 5, 5, range(5), 1.0)
    term.jacobian[:] = np.eye(5)
    term.active = True
    qp = QPSolver(5, BoxOnly(), 0.1)  # type: ignore[arg-type]
    rows = LinearRows.empty(4, 5)
    rows.G[0] = 1.0
    rows.h[0] = 0.1
    rows.count = 1
    out = np.zeros(5)
    result = qp.solve(TermStack([term]), -np.ones(5), np.ones(5), None, out, rows=rows)
    assert result.reason is not None and "takes no general constraints" in result.reason


def test_limit_to_rows_keeps_the_direction_from_rest_and_is_continuous() -> None:
    G = np.array([[1.0, 1.0, 0.0]])
    h = np.array([0.5])
    rest = np.array([0.1, 0.0, 0.0])  # inside the box, meets the row
    x = np.array([1.0, 1.0, 0.2])
    y, scaled = limit_to_rows(x, G, h, rest)
    assert scaled and G @ y == pytest.approx(h)
    d = (y - rest) / np.linalg.norm(y - rest)
    assert d == pytest.approx((x - rest) / np.linalg.norm(x - rest))
    y2, _ = limit_to_rows(x + 1e-8, G, h, rest)
    assert np.max(np.abs(y2 - y)) < 1e-7
    inside, scaled = limit_to_rows(np.array([0.2, 0.1, 0.0]), G, h, rest)
    assert not scaled and inside == pytest.approx([0.2, 0.1, 0.0])
