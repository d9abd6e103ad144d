"""Damper rows: the rate row against finite differences, the braking property, scale_into."""

from __future__ import annotations

import os

import numpy as np
import pytest
from numpy.typing import NDArray
from tests.helpers import DATA

import shellguide as sg
from shellguide.geometry import (
    CollisionConstraint,
    CollisionModel,
    CollisionRows,
    parse_collision,
    scale_into,
)

IIWA = DATA / "robot_iiwa7.yaml"
TABLE = {"type": "plane", "offset": -0.1, "name": "table", "ignore_links": ["link1"]}
OBSTACLES = [
    TABLE,
    {"type": "sphere", "radius": 0.1, "position": [0.45, 0.1, 0.35]},
    {"type": "box", "size": [0.2, 0.3, 0.4], "position": [-0.3, 0.4, 0.2], "rpy": [0.3, 0, 1]},
    {"type": "capsule", "points": [[0.2, -0.5, 0.0], [0.3, 0.5, 0.6]], "radius": 0.05},
]

#: Random pushes per robot in the braking property: 1,000 (issue 23's count) under
#: ``SHELLGUIDE_LONG=1`` (``make test-long``), 100 in ``make test`` (1,000 took ~10 min per
#: robot at load 15; the property and its bound are the same).
BRAKING_CASES = 1000 if os.environ.get("SHELLGUIDE_LONG", "") == "1" else 100


def _constraint(robot: sg.Robot, **spec: object) -> CollisionConstraint:
    return CollisionConstraint(CollisionModel(robot, parse_collision(spec)))


def _precise(cc: CollisionConstraint) -> CollisionConstraint:
    """GJK to 1e-10 m (the default 1e-6 m is noise at a finite-difference step of 1e-6)."""
    for request in cc.geometry_data.distanceRequests:
        request.gjk_tolerance = 1e-10
    cc.ends.request.gjk_tolerance = 1e-10
    return cc


@pytest.mark.parametrize("which", ["paper", "iiwa"])
def test_rate_row_matches_finite_differences(
    which: str, paper_robot: sg.Robot, rng: np.random.Generator
) -> None:
    robot = paper_robot if which == "paper" else sg.load_robot(IIWA)
    cc = _precise(_constraint(robot, obstacles=OBSTACLES, influence_distance=1e3))
    probe = _precise(_constraint(robot, obstacles=OBSTACLES, influence_distance=1e3))
    h = 1e-6
    checked = 0
    for _ in range(30):
        q = rng.uniform(-2.0, 2.0, robot.nv)
        qdot = rng.normal(size=robot.nv)
        rows = cc.compute_rows(q, np.zeros(robot.nv), 1e-3)
        probe.update_distances(q + h * qdot)
        plus = probe.rows.all_distances.copy()
        probe.update_distances(q - h * qdot)
        minus = probe.rows.all_distances.copy()
        for pair in range(len(cc.collision.pairs)):
            k = int(np.flatnonzero(rows.pairs[: rows.count] == pair)[0])  # coal's points
            assert rows.distance[k] == rows.all_distances[pair]
            if rows.distance[k] <= 1e-3:
                continue  # touching: the distance is not differentiable there
            fd = (plus[pair] - minus[pair]) / (2 * h)
            assert rows.A[k] @ qdot == pytest.approx(fd, abs=1e-5 * (1 + abs(fd)))
            checked += 1
    assert checked > 100


def _start(cc: CollisionConstraint, rng: np.random.Generator, nv: int) -> tuple[np.ndarray, int]:
    """A configuration with a pair inside the influence zone whose distance the joints move."""
    while True:
        q = rng.uniform(-2.5, 2.5, nv)
        rows = cc.compute_rows(q, np.zeros(nv), 1e-3)
        inside = [
            int(rows.pairs[k])
            for k in range(rows.count)
            if rows.all_distances[rows.pairs[k]] > cc.safety_distance
            and np.linalg.norm(rows.A[k]) > 0.05
        ]
        if inside:
            return q, inside[0]


def _pair_rows(rows: CollisionRows, pair: int) -> NDArray[np.intp]:
    return np.flatnonzero(rows.pairs[: rows.count] == pair)


def _follow_damper(cc: CollisionConstraint, rng: np.random.Generator, robot: sg.Robot) -> float:
    """From a random admissible state, approach the pair as fast as its damper rows admit,
    with joint accelerations within ``a_max`` and speeds within ``v_max``; the smallest
    distance reached."""
    nv, a_max, v_max = robot.nv, robot.acceleration_limit, robot.velocity_limit
    q, pair = _start(cc, rng, nv)
    rows = cc.compute_rows(q, np.zeros(nv), rng.uniform(5e-4, 5e-3))
    main = _pair_rows(rows, pair)[0]  # coal's closest points come first
    a = rows.A[main]
    qdot = rng.uniform(-1.0, 1.0, nv) * v_max  # within the velocity limits
    if a @ qdot > 0:
        qdot = -qdot
    scale_into(qdot, -rows.A[: rows.count], -rows.lower[: rows.count])
    if rng.random() < 0.5 and abs(a @ qdot) > 1e-9:  # half of the cases start on the bound
        qdot *= min(-rows.lower[main] / -(a @ qdot), 1.0)
    smallest = float(rows.all_distances[pair])
    for _ in range(300):
        dt = rng.uniform(5e-4, 5e-3)
        rows = cc.compute_rows(q, qdot, dt)
        smallest = min(smallest, float(rows.all_distances[pair]))
        mine = _pair_rows(rows, pair)
        if len(mine) == 0:
            break  # the pair left the influence zone
        # the most demanding of the pair's rows, reached (if it can be) by accelerating
        # every joint at the limit in the sign that changes that row's rate the most
        steps = dt * a_max * np.sign(rows.A[mine])
        reach = np.einsum("ij,ij->i", rows.A[mine], steps)
        need = (rows.lower[mine] - rows.A[mine] @ qdot) / np.maximum(reach, 1e-12)
        approach = float(np.max(-(rows.A[mine] @ qdot)))
        if approach < 1e-3 and rows.all_distances[pair] < cc.safety_distance + 1e-3:
            break  # settled on the safety distance: < 1 mm/s left to brake
        k = int(np.argmax(need))
        lam = float(np.clip(need[k], -1.0, 1.0))
        qdot = np.clip(qdot + lam * steps[k], -v_max, v_max)  # the velocity box holds too
        q = q + qdot * dt
    cc.update_distances(q)
    return min(smallest, float(cc.rows.all_distances[pair]))


@pytest.mark.slow
@pytest.mark.parametrize("which", ["paper_table", "iiwa_self"])
def test_braking_keeps_the_safety_distance(
    which: str, paper_robot: sg.Robot, rng: np.random.Generator
) -> None:
    if which == "paper_table":
        robot = paper_robot
        cc = _constraint(robot, obstacles=[TABLE], self_collision={"enabled": False})
    else:
        robot = sg.load_robot(IIWA)
        cc = _constraint(robot)
    worst = min(_follow_damper(cc, rng, robot) for _ in range(BRAKING_CASES))
    assert worst >= cc.safety_distance - 1e-3


def test_unused_rows_bind_nothing(paper_robot: sg.Robot) -> None:
    cc = _constraint(paper_robot, obstacles=[TABLE])
    rows = cc.compute_rows(np.zeros(5), np.zeros(5), 1e-3)
    assert 0 < rows.count < len(rows.lower)
    assert np.all(rows.A[rows.count :] == 0.0) and np.all(rows.lower[rows.count :] == -np.inf)
    assert np.all(rows.lower[: rows.count] <= 0.0)  # rest is always admitted
    assert rows.min_distance == rows.all_distances.min()


def test_bound_is_zero_at_the_safety_distance(paper_robot: sg.Robot) -> None:
    # lower the table under a fixed pose: every row's bound is 0 at or below d_s, positive
    # above it where the joints move the distance, and grows with the distance
    q = np.array([0.0, 1.2, 0.0, 0.0, 0.0])
    far = _constraint(paper_robot, obstacles=[{**TABLE, "offset": -5.0}])
    far.update_distances(q)
    lowest = float(far.rows.all_distances[far.collision.pair_names().index(("link5", "table"))])
    seen = []
    for gap in np.linspace(-0.01, 0.14, 40):
        table = {**TABLE, "offset": lowest - 5.0 - float(gap)}
        cc = _constraint(paper_robot, obstacles=[table], self_collision={"enabled": False})
        rows = cc.compute_rows(q, np.zeros(5), 1e-3)
        for k in range(rows.count):
            if np.abs(rows.A[k]).sum() > 1e-6 and rows.pairs[k] == 3:  # link5's main row
                seen.append((rows.distance[k], -rows.lower[k]))
                break
    d, u = np.array(seen).T
    assert len(d) > 10 and np.any(d <= 0.02) and np.any(d > 0.05)
    assert np.all(u[d <= 0.02] == 0.0)
    assert np.all(u[d > 0.02] > 0.0)
    order = np.argsort(d)
    assert np.all(np.diff(u[order]) >= 0.0)


def test_scale_into_keeps_direction_and_meets_rows() -> None:
    A = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 0.0]])
    b = np.array([0.5, 3.0, np.inf])
    qdot = np.array([2.0, 1.0])
    s = scale_into(qdot, A, b)
    assert s == pytest.approx(0.25)
    np.testing.assert_allclose(qdot, [0.5, 0.25])
    assert np.all(A @ qdot <= b + 1e-12)
    inside = np.array([0.1, 0.1])
    assert scale_into(inside, A, b) == 1.0
    np.testing.assert_array_equal(inside, [0.1, 0.1])
    assert scale_into(np.array([1.0, 1.0]), A, np.array([-0.1, 1.0, 1.0])) == 0.0


def test_drift_is_the_second_derivative_at_constant_speed(
    paper_robot: sg.Robot, rng: np.random.Generator
) -> None:
    # against a plane the distance is the core's (a capsule end's centre) height minus the
    # radius: along q(t) = q + qdot t, d''(0) is the core's acceleration along the normal.
    # (Between two moving bodies n^T (a_1 - a_2) leaves out the normal's turning, which only
    # separates: the drift is then conservative.)
    spec = {"obstacles": [TABLE], "influence_distance": 1e3, "self_collision": {"enabled": False}}
    cc = _precise(_constraint(paper_robot, **spec))
    probe = _precise(_constraint(paper_robot, **spec))
    h = 1e-4
    checked = 0
    for _ in range(20):
        q = rng.uniform(-2.0, 2.0, 5)
        qdot = rng.uniform(-2.0, 2.0, 5)
        rows = cc.compute_rows(q, qdot, 1e-3)
        main = [int(np.flatnonzero(rows.pairs[: rows.count] == p)[0]) for p in range(4)]
        drift = cc._drift(q, qdot, rows.count)
        d = []
        for s in (-1.0, 0.0, 1.0):
            probe.update_distances(q + s * h * qdot)
            d.append(probe.rows.all_distances[:4].copy())
        second = (d[0] - 2 * d[1] + d[2]) / h**2
        for pair, k in enumerate(main):
            assert drift[k] == pytest.approx(second[pair], abs=1e-3 * (1 + abs(second[pair])))
            checked += 1
    assert checked == 80
