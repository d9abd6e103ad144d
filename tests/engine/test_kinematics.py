"""The compiled kinematics against Pinocchio: shell-frame Jacobians (eq. 20, LOCAL) at random
configurations of a DH robot and a URDF robot (unaligned axes, fixed offsets)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shellguide import Controller, load_robot
from shellguide.engine import layout as ly
from shellguide.model.kinematics import Configuration

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = [
    ROOT / "src" / "shellguide" / "resources" / "configs" / "robot_5dof.yaml",
    ROOT / "tests" / "data" / "robot_iiwa7.yaml",
]


@pytest.mark.parametrize("path", ROBOTS, ids=["paper_dh", "iiwa7_urdf"])
def test_shell_jacobians_match_pinocchio(path: Path) -> None:
    robot = load_robot(path)
    ctrl = Controller(robot, engine="compiled")
    assert ctrl.engine is not None
    packed = ctrl.engine.packed
    jacobians = ly.fview(packed.F, packed.ints, ly.F_JL).reshape(packed.ns, 6, packed.nv)
    rng = np.random.default_rng(3)
    state = Configuration(robot)
    for _ in range(50):
        q = rng.uniform(-3.0, 3.0, robot.nq)
        readings = {name: np.full(s.n_dofs, 0.01) for name, s in robot.shells.items()}
        ctrl.step(q, readings, 0.001)
        state.update(q, frames=False)
        for k, name in enumerate(robot.shells):
            np.testing.assert_allclose(jacobians[k], state.jacobians[name], rtol=0, atol=1e-14)
