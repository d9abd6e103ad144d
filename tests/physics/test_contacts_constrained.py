"""Issue 23's MuJoCo property: with the controller's collision constraints on, random pushes
toward a table under the paper robot (both shells, random poses, dt 0.5-5 ms) make no contact
between the robot and the table in MuJoCo (contacts on, the same geometry:
tests/physics/test_contacts.py). Needs the controller's collision limit (the ``obstacles``
field of the controller configuration, issue 23 items 2-3).

``SHELLGUIDE_CONTACT_PUSHES`` sets the number of pushes (default 16; the issue asks for
1,000; docs/physics.md says what 200 gave, measured against obstqp's branch).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from tests.helpers import ROBOT

from shellguide import Controller, ControllerConfig
from shellguide.geometry import CollisionModel, parse_collision
from shellguide.physics.physics_runner import PhysicsRunResult, run_physics
from shellguide.scenarios.scenario import Scenario, scenario_from_mapping

#: A table 9 cm under the shoulder (link1 stands on it; link2 turns about the vertical at a
#: fixed 4 cm above it).
TABLE: dict[str, Any] = {
    "type": "plane",
    "offset": 0.2,
    "name": "table",
    "ignore_links": ["link1", "link2"],
}
PUSHES = int(os.environ.get("SHELLGUIDE_CONTACT_PUSHES", "16"))
#: MuJoCo's step (s); every dt is a multiple of it.
TIMESTEP = 0.0005
Q0 = np.array([0.0, math.pi, 0.0, math.pi / 2, 0.0])


def _push(k: int, rng: np.random.Generator, directory: Path) -> Scenario:
    """Push ``k``: a random pose with the upper arm 9-34 deg above the table, link3 or link5,
    a hand path 0.3 m down and sideways in 0.4 s, a random dt."""
    q0 = Q0 + rng.uniform(-0.5, 0.5, Q0.size)
    q0[1] = math.pi / 2 + rng.uniform(0.15, 0.6)  # the upper arm 9-34 deg above the table
    direction = rng.normal(size=3)
    direction[2] = -abs(direction[2]) - 0.5  # toward the table
    direction /= np.linalg.norm(direction)
    shell = ("link3", "link5")[k % 2]
    dt = TIMESTEP * int(rng.integers(1, 11))  # 0.5 to 5 ms
    path = {
        "type": "straight",
        "direction": direction.tolist(),
        "distance": 0.3,
        "duration": 0.4,
        "profile": "linear",
    }
    data = {
        "name": f"push{k}",
        "robot": str(ROBOT),
        "initial_q": q0.tolist(),
        "dt": dt,
        "duration": 0.45,
        "inputs": [{"shell": shell, "direction": [1, 0, 0], "amplitude": 0.0, "frequency": 1}],
        "controller": {"damping": 0.1, "obstacles": [TABLE]},
        "methods": [{"name": "qp", "controller": {"solver": "qp"}}],
        "simulation": "physics",
        "physics": {"timestep": TIMESTEP, "paths": {shell: path}},
    }
    return scenario_from_mapping(data, directory / f"push{k}.yaml")


def _contacts(result: PhysicsRunResult) -> int:
    assert result.contacts_obstacle is not None, "contacts are not on"
    return int(np.count_nonzero(result.contacts_obstacle))


def test_no_robot_table_contact_with_the_collision_constraint(tmp_path: Path) -> None:
    rng = np.random.default_rng(2023)
    constrained = 0
    for k in range(PUSHES):
        scenario = _push(k, rng, tmp_path)
        result = run_physics(scenario, "qp", frames=0)
        assert result.diverged is None, (k, result.diverged)
        assert _contacts(result) == 0, f"push {k}: {_contacts(result)} ticks with contacts"
        constrained += int(result.summary["ticks_constrained"] > 0)
    assert constrained >= PUSHES // 4  # the pushes do reach the table's influence


def test_the_same_pushes_touch_the_table_without_the_constraint(tmp_path: Path) -> None:
    """The control experiment: the controller without obstacles, MuJoCo with the table."""
    rng = np.random.default_rng(2023)
    touched = 0
    for k in range(4):
        scenario = _push(k, rng, tmp_path)
        table = CollisionModel(scenario.robot, parse_collision({"obstacles": [TABLE]}))
        free = ControllerConfig.from_mapping({"solver": "qp", "damping": 0.1})
        result = run_physics(
            scenario, "qp", controller=Controller(scenario.robot, config=free), collision=table
        )
        touched += int(_contacts(result) > 0)
    assert touched >= 1  # measured: 2 of these 4 pushes
