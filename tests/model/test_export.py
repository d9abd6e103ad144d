"""The MJCF export reproduces the Pinocchio model's kinematics (poses and Jacobians of every
link, shell and flange frame), so mink and shellguide solve the same problem."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import ROOT

import shellguide as sg
from shellguide.model.export import robot_to_mjcf, write_mjcf

ROBOTS = [ROOT / "configs" / "robot_5dof.yaml", ROOT / "tests" / "data" / "robot_iiwa7.yaml"]


def _random_q(robot: sg.Robot, rng: np.random.Generator) -> np.ndarray:
    lo = np.full(robot.nq, -np.pi) if robot.position_lower is None else robot.position_lower
    hi = np.full(robot.nq, np.pi) if robot.position_upper is None else robot.position_upper
    return rng.uniform(np.maximum(lo, -np.pi), np.minimum(hi, np.pi))


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_site_poses_and_jacobians_match_pinocchio(path: Path, rng: np.random.Generator) -> None:
    robot = sg.load_robot(path)
    mj_model = mujoco.MjModel.from_xml_string(robot_to_mjcf(robot))
    mj_data = mujoco.MjData(mj_model)
    assert mj_model.nq == robot.nq
    assert [mj_model.joint(i).name for i in range(mj_model.njnt)] == list(robot.joint_names)
    frames = [*robot.link_names, *(f"{s}_shell" for s in robot.shells)]
    if robot.model.existFrame("flange"):
        frames.append("flange")
    data = robot.model.createData()
    jacp, jacr = np.zeros((3, robot.nv)), np.zeros((3, robot.nv))
    for _ in range(5):
        q = _random_q(robot, rng)
        mj_data.qpos[:] = q
        mujoco.mj_kinematics(mj_model, mj_data)
        mujoco.mj_comPos(mj_model, mj_data)
        pin.computeJointJacobians(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        for name in frames:
            fid = robot.model.getFrameId(name)
            site = mj_model.site(name).id
            pose = data.oMf[fid]
            np.testing.assert_allclose(mj_data.site_xpos[site], pose.translation, atol=1e-9)
            np.testing.assert_allclose(
                mj_data.site_xmat[site].reshape(3, 3), pose.rotation, atol=1e-9
            )
            mujoco.mj_jacSite(mj_model, mj_data, jacp, jacr, site)
            J = pin.getFrameJacobian(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(np.vstack([jacp, jacr]), J, atol=1e-9)


def test_position_limits_become_joint_ranges() -> None:
    robot = sg.load_robot(ROBOTS[1])
    assert robot.position_lower is not None and robot.position_upper is not None
    mj_model = mujoco.MjModel.from_xml_string(robot_to_mjcf(robot))
    np.testing.assert_allclose(mj_model.jnt_range[:, 0], robot.position_lower)
    np.testing.assert_allclose(mj_model.jnt_range[:, 1], robot.position_upper)
    assert mj_model.jnt_limited.all()


def test_unlimited_joints_stay_unlimited() -> None:
    robot = sg.load_robot(ROBOTS[0])
    assert robot.position_lower is None
    mj_model = mujoco.MjModel.from_xml_string(robot_to_mjcf(robot))
    assert not mj_model.jnt_limited.any()


def test_write_mjcf_round_trips(tmp_path: Path) -> None:
    robot = sg.load_robot(ROBOTS[0])
    out = write_mjcf(robot, tmp_path / "robot.xml")
    assert mujoco.MjModel.from_xml_path(str(out)).nq == robot.nq


def test_unsupported_joint_is_named() -> None:
    robot = sg.load_robot(ROBOTS[0])
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    bad = sg.Robot("ball", model, ("ball",), (), np.ones(3), np.ones(3), None, None, {})
    with pytest.raises(ValueError, match="JointModelSpherical"):
        robot_to_mjcf(bad)
    assert robot_to_mjcf(robot)  # the supported robot still exports
