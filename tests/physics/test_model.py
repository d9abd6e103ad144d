"""The MuJoCo model: sleeves at the shell frames, springs on the encoders' axes, servos."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from tests.physics.helpers import scenario

import shellguide as sg
from shellguide.physics.model import build_model
from shellguide.scenarios.physics_spec import PhysicsSpec, ServoSpec


def test_sleeves_sit_on_the_pinocchio_shell_frames(paper_robot: sg.Robot, rng) -> None:
    pm = build_model(paper_robot, PhysicsSpec(), ["link3"])
    d = mujoco.MjData(pm.model)
    data = paper_robot.model.createData()
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, paper_robot.nq)
        d.qpos[:] = 0.0
        d.qpos[pm.qpos] = q
        mujoco.mj_forward(pm.model, d)
        pin.framesForwardKinematics(paper_robot.model, data, q)
        for name, mech in pm.shells.items():
            frame = data.oMf[paper_robot.shell(name).frame_id]
            assert d.xpos[mech.body] == pytest.approx(frame.translation, abs=1e-12)
            assert d.xmat[mech.body].reshape(3, 3) == pytest.approx(frame.rotation, abs=1e-12)


def test_model_has_the_robot_files_springs_and_the_servo_settings(paper_robot) -> None:
    spec = PhysicsSpec(servo=ServoSpec(kv=[10, 20, 30, 40, 50], force_limit=7.0, armature=0.2))
    pm = build_model(paper_robot, spec, ["link3", "link5"])
    m = pm.model
    assert m.nu == paper_robot.nv and m.nmocap == 2 and m.nq == paper_robot.nq + 6
    for name, mech in pm.shells.items():
        shell = paper_robot.shell(name)
        assert mech.stiffness.tolist() == [shell.stiffness_translation] * 2 + [
            shell.stiffness_rotation
        ]
        assert m.dof_damping[mech.dof].tolist() == [shell.damping_translation] * 2 + [
            shell.damping_rotation
        ]
        assert m.body_mass[mech.body] == pytest.approx(shell.mass)
    assert m.actuator_gainprm[:, 0].tolist() == [10, 20, 30, 40, 50]
    assert np.all(m.actuator_forcerange == [[-7.0, 7.0]] * 5)
    assert m.dof_armature[pm.dof] == pytest.approx([0.2] * 5)
    with pytest.raises(ValueError, match=r"physics\.servo\.kv"):
        build_model(paper_robot, PhysicsSpec(servo=ServoSpec(kv=[1.0, 2.0])), [])


def test_spring_force_is_stiffness_times_encoder_deflection(tmp_path: Path) -> None:
    """MuJoCo's spring force, and a static push: k x = the push on the encoder's axis."""
    sc = scenario(
        tmp_path,
        shells={"link3": {"damping_translation": 25.0, "damping_rotation": 0.1}},
        physics={"servo": {"kv": 1e6, "armature": 1e4}},
    )
    robot = sc.robot
    pm = build_model(robot, sc.spec.physics, ["link3"])
    m, d = pm.model, mujoco.MjData(pm.model)
    mech = pm.shells["link3"]
    d.qpos[pm.qpos] = sc.q0
    d.qpos[mech.qpos] = [0.01, -0.02, 0.1]
    mujoco.mj_forward(m, d)
    assert d.qfrc_spring[mech.dof] == pytest.approx(-mech.stiffness * [0.01, -0.02, 0.1])
    # a constant push in the shell plane and a twist about the axis, held until at rest
    d.qpos[mech.qpos] = 0.0
    mujoco.mj_forward(m, d)
    axes = d.xmat[mech.body].reshape(3, 3).copy()
    force = axes @ np.array([3.0, -1.5, 4.0])  # the axial part goes into the link
    torque = axes @ np.array([0.0, 0.0, 0.2])
    for _ in range(2000):
        mujoco.mj_step1(m, d)
        d.qfrc_applied[:] = 0.0
        mujoco.mj_applyFT(m, d, force, torque, d.xpos[mech.body], mech.body, d.qfrc_applied)
        mujoco.mj_step2(m, d)
    x = d.qpos[mech.qpos]
    local = d.site_xmat[mech.site].reshape(3, 3).T @ force  # the neutral (link) frame
    k_t, k_r = mech.stiffness[0], mech.stiffness[2]
    assert k_t * x[:2] == pytest.approx(local[:2], rel=1e-3)
    assert k_r * x[2] == pytest.approx(0.2, rel=1e-3)
    assert np.max(np.abs(d.qvel[mech.dof])) < 1e-4
