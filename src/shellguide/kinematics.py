"""Shell Jacobians (eq. 20) and their selected, reduced and split forms (eqs. 21-24).

All twists are ordered [linear; angular] (see :mod:`shellguide.shells`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.robot import Robot
from shellguide.shells import DOF_ROWS, Shell

__all__ = [
    "RobotState",
    "ShellKinematics",
    "selected_reduced_jacobian",
    "shell_jacobian",
    "split_rotation_translation",
]

_FRAMES = {"link": pin.LOCAL, "world": pin.LOCAL_WORLD_ALIGNED}


def shell_jacobian(
    robot: Robot,
    q: NDArray[np.float64],
    shell: Shell | str,
    frame: Literal["link", "world"] = "link",
) -> NDArray[np.float64]:
    """Jacobian ``J_i`` of eq. 20 at a shell point (6 x nv, twist ordered [linear; angular]).

    Parameters
    ----------
    frame
        ``"link"``: twist of the shell point expressed in the shell frame (the paper's link
        space, the frame S of eq. 21 selects from). ``"world"``: the same twist expressed in
        world axes (Pinocchio's LOCAL_WORLD_ALIGNED).
    """
    state = RobotState(robot)
    state.update(q)
    return np.array(state.shell_jacobian(shell, frame), dtype=np.float64)


class RobotState:
    """A configuration ``q`` with its own Pinocchio data (mink's ``Configuration`` idea).

    Nothing in shellguide updates ``robot.data``: each user of kinematics (the controller, the
    simulated hand, the runner) owns a state and says when it is updated.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.q = robot.neutral()

    def update(self, q: NDArray[np.float64]) -> None:
        """Forward kinematics and joint Jacobians at ``q``."""
        self.q[:] = q
        pin.computeJointJacobians(self.model, self.data, self.q)
        pin.updateFramePlacements(self.model, self.data)

    def frame_pose(self, frame_id: int) -> pin.SE3:
        """World pose of a frame at the last :meth:`update` (a reference into the data)."""
        return self.data.oMf[frame_id]

    def shell_jacobian(
        self, shell: Shell | str, frame: Literal["link", "world"] = "link"
    ) -> NDArray[np.float64]:
        """Eq. 20 at the last :meth:`update` (a view into the data: copy to keep it)."""
        if frame not in _FRAMES:
            raise ValueError(f"frame must be 'link' or 'world', got {frame!r}")
        s = self.robot.shell(shell) if isinstance(shell, str) else shell
        return np.asarray(pin.getFrameJacobian(self.model, self.data, s.frame_id, _FRAMES[frame]))


def selected_reduced_jacobian(J: NDArray[np.float64], shell: Shell) -> NDArray[np.float64]:
    """``W_i = S_i J_i R_i`` (eq. 23): the shell's DOF rows and its reacting joints' columns.

    ``J`` is the link-frame Jacobian of :func:`shell_jacobian`; the result is ``ell_i x k_i``
    with rows in the shell's DOF order.
    """
    rows = np.array([DOF_ROWS[d] for d in shell.dofs], dtype=np.intp)
    return np.asarray(J[np.ix_(rows, shell.reacting)])


def split_rotation_translation(
    J: NDArray[np.float64], shell: Shell
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(W_ir, W_it)`` of eq. 24: rotational and translational rows of ``W_i``."""
    cols = shell.reacting
    return (
        np.asarray(J[np.ix_(shell.rotation_rows, cols)]),
        np.asarray(J[np.ix_(shell.translation_rows, cols)]),
    )


class ShellKinematics:
    """One Pinocchio pass per tick for every shell, into preallocated arrays.

    ``update(q)`` runs ``computeJointJacobians`` once, then reads each shell's link-frame
    Jacobian (eq. 20). The controller owns one instance (with its own ``pin.Data``), so ticks
    never rebuild the model.
    """

    def __init__(self, robot: Robot) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.shells = list(robot.shells.values())
        self.jacobians: dict[str, NDArray[np.float64]] = {
            s.name: np.zeros((6, robot.nv)) for s in self.shells
        }
        self._targets = [(s.frame_id, self.jacobians[s.name]) for s in self.shells]

    def update(self, q: NDArray[np.float64]) -> None:
        """Compute every shell Jacobian at ``q`` (link frame, [linear; angular])."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        for frame_id, jacobian in self._targets:
            np.copyto(jacobian, pin.getFrameJacobian(model, data, frame_id, pin.LOCAL))

    def pose(self, shell: Shell) -> pin.SE3:
        """World pose of the shell frame at the last ``update``."""
        return self.data.oMf[shell.frame_id]
