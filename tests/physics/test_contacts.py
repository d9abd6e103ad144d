"""MuJoCo contacts with the controller's collision geometry (issue 23 item 4): the same shapes
as coal's (distances agree at random q), contacts detected when the robot is driven into a
table with no collision constraint, none of it without a collision model."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.geometry import CollisionModel, parse_collision
from shellguide.physics.contacts import geom_name
from shellguide.physics.physics_runner import run_physics
from shellguide.physics.plant import PhysicsPlant
from shellguide.sim.clearance import Clearance

#: A table under the arm (link1 stands on it), a tilted crate, a ball, a rail and a convex
#: inline mesh (a tetrahedron): every obstacle type.
OBSTACLES: list[dict[str, Any]] = [
    {"type": "plane", "offset": 0.2, "name": "table", "ignore_links": ["link1"]},
    {"type": "box", "size": [0.2, 0.3, 0.1], "position": [0.4, 0.1, 0.5], "rpy": [0.1, 0.2, 0.3]},
    {"type": "sphere", "radius": 0.08, "position": [-0.3, 0.2, 0.6]},
    {"type": "capsule", "points": [[0.3, -0.4, 0.3], [0.3, 0.4, 0.5]], "radius": 0.04},
    {
        "type": "mesh",
        "position": [-0.3, -0.3, 0.4],
        "vertices": [[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2]],
        "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    },
]


def _world(plant: PhysicsPlant, q: np.ndarray) -> mujoco.MjData:
    m = plant.pm.model
    data = mujoco.MjData(m)
    data.qpos[plant.pm.qpos] = q
    mujoco.mj_forward(m, data)
    return data


def test_mujoco_and_coal_distances_agree(tmp_path: Path, rng: np.random.Generator) -> None:
    sc = scenario(tmp_path)
    collision = CollisionModel(sc.robot, parse_collision({"obstacles": OBSTACLES}))
    plant = PhysicsPlant(sc, collision=collision)
    m = plant.pm.model
    ids = [
        (m.geom(geom_name(collision, p.geom_a)).id, m.geom(geom_name(collision, p.geom_b)).id)
        for p in collision.pairs
    ]
    assert {p.kind for p in collision.pairs} == {"self", "world"}
    mesh = [m.geom_type[g2] == mujoco.mjtGeom.mjGEOM_MESH for _, g2 in ids]
    clearance, fromto = Clearance(collision), np.zeros(6)
    errors, overlaps = [], 0
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, sc.robot.nq)
        data = _world(plant, q)
        clearance.update(q)
        for k, (g1, g2) in enumerate(ids):
            d, coal_d = mujoco.mj_geomDistance(m, data, g1, g2, 10.0, fromto), clearance.distance[k]
            if mesh[k] and coal_d < 0.0:
                # overlapping a mesh: coal's depth is the triangles', MuJoCo's the convex
                # hull's; both say the bodies overlap
                assert d < 0.0
                overlaps += 1
            else:
                errors.append(abs(d - coal_d))
    assert max(errors) <= 1e-6, f"worst |d_mujoco - d_coal| = {max(errors):.3g} m"
    assert len(errors) > 100 * overlaps  # the exception is rare


def test_no_collision_model_keeps_contacts_off(tmp_path: Path) -> None:
    plant = PhysicsPlant(scenario(tmp_path))
    assert plant.pm.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert plant.contacts is None and plant.pm.model.npair == 0


def _drive_down(
    plant: PhysicsPlant, ticks: int, collision: CollisionModel
) -> tuple[list[int], float]:
    """Command joint 2 down at 1 rad/s (no controller, so no collision constraint): the
    contacts per tick and the lowest clearance to the table seen."""
    plant.reset()
    qdot = np.zeros(plant.robot.nv)
    qdot[1] = 1.0
    contacts, table = [], np.inf
    clearance = Clearance(collision)
    for _ in range(ticks):
        motion = plant.advance(qdot, 0.01)
        contacts.append(motion.contacts_obstacle)
        table = min(table, clearance.update(plant.q))
    return contacts, table


@pytest.mark.parametrize("contacts_on", [True, False])
def test_a_link_driven_into_the_table_touches_it(tmp_path: Path, contacts_on: bool) -> None:
    sc = scenario(tmp_path)
    table = [OBSTACLES[0]]
    spec = parse_collision({"obstacles": table, "self_collision": {"enabled": False}})
    collision = CollisionModel(sc.robot, spec)
    plant = PhysicsPlant(sc, collision=collision if contacts_on else None)
    contacts, lowest = _drive_down(plant, 150, collision)  # 1.5 rad of joint 2
    if contacts_on:
        assert max(contacts) > 0
        # the table holds the link: it stops at the surface (within MuJoCo's soft contact)
        assert lowest > -0.01
    else:
        assert max(contacts) == 0
        assert lowest < -0.03  # into the table


def test_physics_run_reports_contacts_and_distances(tmp_path: Path) -> None:
    sc = scenario(tmp_path, duration=0.02, methods=[{"name": "qp", "controller": {"solver": "qp"}}])
    collision = CollisionModel(sc.robot, parse_collision({"obstacles": OBSTACLES}))
    result = run_physics(sc, "qp", collision=collision)
    assert result.contacts_obstacle is not None and result.contacts_self is not None
    assert result.min_distance is not None and np.all(np.isfinite(result.min_distance))
    assert {"contacts_obstacle", "contacts_self"} <= set(result.extra)
    assert result.summary["contact_ticks_obstacle"] == 0
    assert result.summary["min_distance_m"] > 0.0
