"""The worlds of ``sim-robot``: the kinematic hand and the MuJoCo model, under a held command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shellguide.live.simworld import KinematicWorld, PhysicsWorld, make_world
from shellguide.scenarios.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_kinematic_world_follows_the_command_and_the_hand_pushes() -> None:
    scenario = load_scenario(SCENARIOS / "two_shells.yaml")
    world = make_world(scenario, physics=False)
    assert isinstance(world, KinematicWorld)
    qdot = np.array([0.2, 0.0, 0.0, 0.0, 0.0])
    for k in range(1, 11):
        world.advance(qdot, 0.01 * k)
    q, measured, readings = world.sense()
    assert q == pytest.approx(scenario.q0 + qdot * 0.1)
    assert measured.tolist() == qdot.tolist()
    assert len(readings) == 6 and abs(readings[0]) > 1e-3  # link3 pushed along its x


def test_physics_world_servos_track_the_command() -> None:
    scenario = load_scenario(SCENARIOS / "physics_world_push.yaml")
    world = make_world(scenario, physics=False)  # the scenario says simulation: physics
    assert isinstance(world, PhysicsWorld)
    qdot = np.array([0.0, 0.0, 0.3, 0.0, 0.0])
    for k in range(1, 31):
        world.advance(qdot, 0.01 * k)
    q, measured, readings = world.sense()
    assert measured[2] == pytest.approx(0.3, abs=0.05)  # the velocity servo tracks
    assert 0.05 < q[2] - scenario.q0[2] < 0.1  # about 0.3 rad/s for 0.3 s
    assert len(readings) == 6 and all(np.isfinite(readings))
    # A stall is not integrated at once: at most MAX_ADVANCE of physics per call.
    world.advance(qdot, 100.0)
    assert world.plant.time == pytest.approx(100.0)
