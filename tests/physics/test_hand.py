"""The hand: eq. 30 paths push in the shell plane and slide along the link; rotations couple."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.hand.inputs import LinePath, harmonic
from shellguide.hand.paths import StraightPath
from shellguide.physics.hand import Hand
from shellguide.physics.model import build_model
from shellguide.physics.physics_runner import run_physics
from shellguide.scenarios.physics_spec import HandSpec


def _setup(tmp_path: Path):  # type: ignore[no-untyped-def]
    sc = scenario(tmp_path)
    pm = build_model(sc.robot, sc.spec.physics, ["link3"])
    d = mujoco.MjData(pm.model)
    d.qpos[pm.qpos] = sc.q0
    mujoco.mj_forward(pm.model, d)
    return pm, d


def test_shell_frame_hand_pushes_in_the_plane_only(tmp_path: Path) -> None:
    pm, d = _setup(tmp_path)
    mech = pm.shells["link3"]
    path = LinePath(np.array([1.0, 0, 0]), harmonic(0.1, 1.0))
    hand = Hand(pm.model, mech, pm.hands["link3"], path, HandSpec())
    hand.reset(d)
    hand.position += d.site_xmat[mech.site].reshape(3, 3)[:, 2] * 0.05  # 5 cm along the axis
    hand.advance(d, 0.01)
    qfrc = np.zeros(pm.model.nv)
    hand.apply(d, qfrc)
    axes = d.site_xmat[mech.site].reshape(3, 3)
    assert abs(hand.force @ axes[:, 2]) < 1e-12  # slides freely along the link (eq. 33)
    assert (axes.T @ hand.force)[0] > 0  # pushes along u_d
    assert np.all(hand.torque == 0)  # no rotation input: no torque
    assert d.mocap_pos[pm.hands["link3"]] == pytest.approx(hand.position)


def test_world_hand_holds_all_three_directions(tmp_path: Path) -> None:
    pm, d = _setup(tmp_path)
    mech = pm.shells["link3"]
    origin = d.xpos[mech.body].copy()
    path = StraightPath(origin, [0, 0, 1], distance=0.1, duration=1.0, profile="linear")
    hand = Hand(pm.model, mech, pm.hands["link3"], path, HandSpec(damping=0.0))
    hand.reset(d)
    hand.advance(d, 0.5)
    qfrc = np.zeros(pm.model.nv)
    hand.apply(d, qfrc)
    assert hand.force == pytest.approx([0, 0, 400.0 * 0.05])  # axial: into the robot
    assert hand.power() == pytest.approx(hand.force @ [0, 0, 0.1])


def test_rotation_input_turns_the_shell_and_the_link(tmp_path: Path) -> None:
    inputs = [
        {
            "shell": "link3",
            "direction": [1, 0, 0],
            "amplitude": 0.0,
            "frequency": 1,
            "rotation_amplitude": 0.2,
        }
    ]
    r = run_physics(scenario(tmp_path, duration=0.3, inputs=inputs), "qp")
    assert r.diverged is None
    assert np.max(np.abs(r.readings["link3"][:, 2])) > 0.01  # the encoder sees the twist
    assert np.max(np.abs(r.qvel[:, 2])) > 0.1  # joint 3 turns link 3 about its axis
    assert r.summary["hand_torque_max_nm"] > 0.01
    assert abs(r.energy.residual) < 0.01 * r.energy.scale
