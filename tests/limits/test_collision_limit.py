"""CollisionLimit: rows from a source, relaxed to the box's rest point, unreachable rows dropped."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shellguide.limits.collision import CollisionLimit


@dataclass
class _Rows:
    A: np.ndarray
    lower: np.ndarray
    count: int


class _Source:
    def __init__(self, A: np.ndarray, lower: np.ndarray) -> None:
        self.rows = _Rows(A, lower, len(lower))

    def compute_rows(self, q: np.ndarray, qdot_prev: np.ndarray, dt: float) -> _Rows:
        return self.rows


def test_a_row_rest_cannot_meet_is_relaxed_to_it() -> None:
    # moving at +1 rad/s on joint 0, the box [0.9, 1.1] excludes rest; the row asks qdot_0 <= 0.5
    source = _Source(np.array([[-1.0, 0.0]]), np.array([-0.5]))  # -qdot_0 >= -0.5
    limit = CollisionLimit(source, 2, 1)
    relaxed = limit.compute(
        np.zeros(2), np.array([1.0, 0.0]), 1e-3, np.array([0.9, -0.1]), np.array([1.1, 0.1])
    )
    assert relaxed == 1 and limit.rows.relaxed[0]
    assert np.allclose(limit.rest, [0.9, 0.0])
    G, h = limit.rows.active()
    assert np.allclose(G, [[1.0, 0.0]]) and np.allclose(h, [0.9])  # what braking achieves


def test_rows_no_point_of_the_box_reaches_are_left_out() -> None:
    A = np.array([[-1.0, 0.0], [0.0, -1.0], [0.0, 0.0]])
    lower = np.array([-0.05, -5.0, 0.0])  # qdot_0 <= 0.05 binds; qdot_1 <= 5 cannot; a null row
    limit = CollisionLimit(_Source(A, lower), 2, 3)
    limit.compute(np.zeros(2), np.zeros(2), 1e-3, -0.1 * np.ones(2), 0.1 * np.ones(2))
    assert limit.rows.count == 1 and limit.rows.source[0] == 0
    assert np.allclose(limit.rows.G[0], [1.0, 0.0]) and limit.rows.h[0] == 0.05
    assert np.all(limit.rows.h[1:] == np.inf) and np.all(limit.rows.G[1:] == 0.0)


def test_a_relaxed_row_asks_for_the_box_s_hardest_braking_along_it() -> None:
    # issue 23's push 0: joint 0 closes the gap at +1 rad/s, joint 1 opens it at +0.5 rad/s.
    # c (the box's point nearest rest) brakes both, so G c gives back what joint 0's braking
    # gains; relaxed to G c the row let joint 0 keep its speed (joint 1 held its opening one).
    source = _Source(np.array([[-1.0, 0.4]]), np.array([-0.5]))  # qdot_0 - 0.4 qdot_1 <= 0.5
    limit = CollisionLimit(source, 2, 1)
    prev = np.array([1.0, 0.5])
    lower, upper = prev - 0.02, prev + 0.02
    assert limit.compute(np.zeros(2), prev, 1e-3, lower, upper) == 1
    G, h = limit.rows.active()
    hardest = 0.98 - 0.4 * 0.52  # min over the box of qdot_0 - 0.4 qdot_1
    assert np.allclose(h, [hardest])  # was 0.98 - 0.4 * 0.48 = G c
    rest = limit.rest  # the common point of the box and the rows
    assert np.all(lower <= rest) and np.all(rest <= upper)
    assert np.all(G @ rest <= h + 1e-12)


def test_the_relaxation_point_is_rest_s_nearest_while_rest_s_nearest_meets_the_rows() -> None:
    source = _Source(np.array([[-1.0, 0.4]]), np.array([-2.0]))  # met by every box point
    limit = CollisionLimit(source, 2, 1)
    prev = np.array([1.0, 0.5])
    assert limit.compute(np.zeros(2), prev, 1e-3, prev - 0.02, prev + 0.02) == 0
    assert np.allclose(limit.rest, [0.98, 0.48])
