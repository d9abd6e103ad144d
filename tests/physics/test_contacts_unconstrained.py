"""The control experiment of issue 23's MuJoCo property (benchmarks/obstacle_contacts.py
measures the property itself, missed today): the same pushes, the controller without obstacles,
MuJoCo with the table, touch it - so the pushes do reach the table and contacts are on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from benchmarks.obstacle_contacts import TABLE, contact_ticks, push_scenario

from shellguide import Controller, ControllerConfig
from shellguide.geometry import CollisionModel, parse_collision
from shellguide.physics.physics_runner import run_physics


def test_the_same_pushes_touch_the_table_without_the_constraint(tmp_path: Path) -> None:
    """The control experiment: the controller without obstacles, MuJoCo with the table."""
    rng = np.random.default_rng(2023)
    touched = 0
    for k in range(4):
        scenario = push_scenario(k, rng, tmp_path)
        table = CollisionModel(scenario.robot, parse_collision({"obstacles": [TABLE]}))
        free = ControllerConfig.from_mapping({"solver": "qp", "damping": 0.1})
        result = run_physics(
            scenario, "qp", controller=Controller(scenario.robot, config=free), collision=table
        )
        touched += int(contact_ticks(result) > 0)
    assert touched >= 1  # measured: 2 of these 4 pushes
