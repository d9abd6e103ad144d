"""LimitSet's preallocated, fused intersection equals the plain algorithm it implements.

The reference below is the documented rule written the obvious way: intersect the boxes in
priority order, clip each new box to the current one (an empty intersection collapses onto
the nearest point of the current box) and flag, per limit, the joints where it was empty.
"""

from __future__ import annotations

import numpy as np
import pytest

from shellguide.limits import (
    AccelerationLimit,
    Limit,
    LimitSet,
    PositionLimit,
    VelocityLimit,
)


def reference(limits: list[Limit]) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    lower, upper = limits[0].lower.copy(), limits[0].upper.copy()
    conflicts: dict[str, np.ndarray] = {}
    for lim in limits[1:]:
        empty = (lim.lower > upper) | (lim.upper < lower)
        if empty.any():
            conflicts[lim.name] = np.flatnonzero(empty)
        new_lower = np.clip(lim.lower, lower, upper)
        upper = np.clip(lim.upper, lower, upper)
        lower = new_lower
    return lower, upper, conflicts


@pytest.mark.parametrize("seed", range(4))
def test_fused_intersection_matches_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    flagged = 0
    for trial in range(400):
        n = 5
        a, v = rng.uniform(1, 50, n), rng.uniform(0.5, 4, n)
        q_min, q_max = rng.uniform(-3, -0.5, n), rng.uniform(0.5, 3, n)
        if trial % 3 == 0:
            q_max[0], q_min[1] = np.inf, -np.inf
        pool: list[Limit] = [
            AccelerationLimit(a),
            VelocityLimit(v),
            PositionLimit(q_min, q_max, a, 0.5),
        ]
        # Any order and subset (the controller uses acceleration, velocity, position).
        limits = [pool[i] for i in rng.permutation(3)[: 1 + trial % 3]]
        box = LimitSet(limits)
        q = rng.uniform(-4, 4, n)  # joints beyond a position limit invert its box
        qdot_prev = rng.uniform(-8, 8, n)
        dt = float(rng.choice([0.001, 0.01, 0.1]))
        box.compute(q, qdot_prev, dt)
        lower, upper, conflicts = reference(limits)
        assert np.array_equal(box.lower, lower) and np.array_equal(box.upper, upper)
        assert box.conflicts.keys() == conflicts.keys()
        for name, joints in conflicts.items():
            assert np.array_equal(box.conflicts[name], joints)
        flagged += bool(conflicts)
    assert flagged > 50  # the random cases do exercise empty intersections


def test_a_subclass_that_rebinds_its_bounds_still_works() -> None:
    class Rebinding(Limit):
        name = "rebinding"

        def compute_bounds(self, q: np.ndarray, qdot_prev: np.ndarray, dt: float) -> None:
            self.lower = np.full(2, -0.5)  # new arrays, not in place
            self.upper = np.full(2, 0.25)

    box = LimitSet([VelocityLimit(np.ones(2)), Rebinding(2)])
    box.compute(np.zeros(2), np.zeros(2), 0.01)
    np.testing.assert_array_equal(box.lower, [-0.5, -0.5])
    np.testing.assert_array_equal(box.upper, [0.25, 0.25])
