"""A link pushed obliquely into a wall slides along it (issue 23 target), scenarios/ur5_wall.

The UR5's forearm shell is pushed at 45 degrees into a wall (world ``[0, -1, 1]``). On the
ticks the forearm is on the safety distance (within 1 mm) and moving, psi of its motion is
measured against the push projected on the wall plane (``[0, 0, 1]``); in free space (the
same scenario without the wall) against the push itself. The wall must not make the motion
veer more than 5 deg beyond what the free-space motion does (mean and worst tick).
Measured 2026-12-21 (the first 1.2 s, 172 and 180 sliding ticks): QP 2.6 / 3.4 deg (mean /
max) on the wall against 11.6 / 13.5 deg free; damped least squares 41.2 / 41.2 against
44.7 / 46.4 (its per-term sum turns the forearm's push, wall or not).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shellguide.geometry import CollisionQuery, collision_model_for
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.scenario import scenario_from_mapping
from shellguide.sim.runner import run_method

WALL = Path(__file__).resolve().parents[2] / "scenarios" / "ur5_wall.yaml"
PUSH = np.array([0.0, -1.0, 1.0]) / np.sqrt(2.0)
ALONG_WALL = np.array([0.0, 0.0, 1.0])


def _run(method: str, wall: bool) -> tuple[np.ndarray, np.ndarray]:
    """The forearm shell point's per-tick motion and the forearm-wall distance per tick."""
    data = load_yaml(WALL)
    data["duration"] = 1.2
    data["obstacles"] = data["obstacles"] if wall else []
    scenario = scenario_from_mapping(data, WALL)
    q = run_method(scenario, method).q
    points = np.array([scenario.robot.frame_pose(x, "forearm_shell").translation for x in q])
    world = data["obstacles"] or load_yaml(WALL)["obstacles"]
    model = collision_model_for(scenario.robot, world)
    assert model is not None
    query = CollisionQuery(model)
    k = model.pair_names().index(("forearm_link", "wall"))
    distance = np.array([query.pairs(x)[k].distance for x in q[:-1]])
    return np.diff(points, axis=0), distance


def _psi_deg(v: np.ndarray, u: np.ndarray) -> np.ndarray:
    cosine = v @ u / (np.linalg.norm(v, axis=1) * np.linalg.norm(u))
    return np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["qp", "dls"])
def test_a_link_pushed_into_a_wall_slides_along_it(method: str) -> None:
    motion, distance = _run(method, wall=True)
    free, _ = _run(method, wall=False)
    sliding = (distance < 0.021) & (np.linalg.norm(motion, axis=1) > 1e-7)
    assert np.count_nonzero(sliding) > 100  # it did reach the wall and move along it
    assert distance.min() >= 0.02 - 1e-3
    on_wall = _psi_deg(motion[sliding], ALONG_WALL)
    in_free_space = _psi_deg(free[sliding], PUSH)
    assert on_wall.mean() <= in_free_space.mean() + 5.0
    assert on_wall.max() <= in_free_space.max() + 5.0
