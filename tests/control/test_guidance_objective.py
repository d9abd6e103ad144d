"""The direction-keeping QP objective and the axial term, as properties on random cases."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from tests.helpers import DATA

import shellguide as sg
from shellguide.tasks import AxialTask

SEEDS = range(200)
#: The objectives compared at the same (absolute) damping and unfiltered readings: the
#: default's relative damping and low-pass are not part of the objective.
SAME_DAMPING = {"relative_damping": 0.0, "reading_time_constant": 0.0}


def _angle_to_demand(ctrl: sg.Controller, q: np.ndarray, push: np.ndarray, dt: float) -> float:
    """Angle (deg) between the link-3 point's in-plane velocity and the push."""
    out = ctrl.step(q, {"link3": push}, dt)
    ctrl.kinematics.update(q)
    v = ctrl.kinematics.jacobians["link3"][:2] @ out.qdot
    d = push[:2] / np.linalg.norm(push[:2])
    return math.degrees(math.atan2(abs(d[0] * v[1] - d[1] * v[0]), float(d @ v)))


def _case(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, 5)
    push = np.concatenate([rng.normal(size=2) * rng.uniform(2e-3, 2e-2), [0.0]])
    return q, push


def test_direction_objective_never_turns_more_when_the_box_does_not_bind(
    paper_robot: sg.Robot,
) -> None:
    for seed in SEEDS:
        q, push = _case(seed)
        angles = {}
        for objective in ("direction", "least_squares"):
            ctrl = sg.Controller(paper_robot, objective=objective, axial=False, **SAME_DAMPING)
            angles[objective] = _angle_to_demand(ctrl, q, push, 1.0)
        assert angles["direction"] <= angles["least_squares"] + 1e-6, (seed, angles)


def test_direction_objective_turns_less_under_a_binding_box(paper_robot: sg.Robot) -> None:
    # From rest with 2 ms of acceleration: the box binds on nearly every case, and a command
    # along the push (a scaled one) is always inside it.
    worse, angles = 0, {"direction": [], "least_squares": []}
    for seed in SEEDS:
        q, push = _case(seed)
        pair = {}
        for objective in angles:
            ctrl = sg.Controller(paper_robot, objective=objective, axial=False, **SAME_DAMPING)
            pair[objective] = _angle_to_demand(ctrl, q, push, 0.002)
            angles[objective].append(pair[objective])
        worse += pair["direction"] > pair["least_squares"] + 1e-6
    mean = {k: float(np.mean(v)) for k, v in angles.items()}
    assert mean["direction"] < mean["least_squares"], mean  # measured: 28.4 vs 30.9 deg
    assert worse <= 0.05 * len(SEEDS), worse


def _axial_speed(
    robot: sg.Robot, weight: float, q: np.ndarray, reading: np.ndarray, dt: float
) -> float:
    ctrl = sg.Controller(robot, weights={"forearm": {"axial": weight}}, axial=weight > 0)
    out = ctrl.step(q, {"forearm": reading}, dt)
    ctrl.kinematics.update(q)
    return abs(float(ctrl.kinematics.jacobians["forearm"][2] @ out.qdot))


@pytest.fixture(scope="module")
def urdf_robot() -> sg.Robot:
    return sg.load_robot(DATA / "robot_iiwa7.yaml")


@pytest.mark.parametrize("seed", range(20))
def test_axial_speed_never_grows_with_its_weight(urdf_robot: sg.Robot, seed: int) -> None:
    # Adding weight to a term of a convex QP never increases that term at the optimum, with
    # or without the box binding (dt = 1 s: free; 5 ms: the acceleration box binds).
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.5, 1.5, urdf_robot.nq)
    reading = np.concatenate([rng.normal(size=2) * 0.01, [0.0]])
    for dt in (1.0, 0.005):
        speeds = [_axial_speed(urdf_robot, w, q, reading, dt) for w in (0.0, 3.0, 30.0, 300.0)]
        assert all(b <= a + 1e-9 for a, b in itertools.pairwise(speeds)), speeds


def test_axial_task_follows_the_translation_ramp(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, engine="python")  # (reads the Python tasks' state)
    axial = [t for t in ctrl.tasks if isinstance(t, AxialTask)]
    assert [t.name for t in axial] == ["link3.axial", "link5.axial"]
    q = np.array([0.3, 2.6, 0.4, 1.2, 0.3])
    ctrl.step(q, {"link3": [0.0, 0.0, 0.0], "link5": [0.0, 0.01, 0.0]}, 0.001)
    assert not axial[0].terms[0].active and axial[1].terms[0].active
    plain = sg.Controller(paper_robot, objective="least_squares")
    assert not any(isinstance(t, AxialTask) for t in plain.tasks)
    assert not any(isinstance(t, AxialTask) for t in sg.Controller(paper_robot, solver="dls").tasks)
