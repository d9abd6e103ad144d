"""Shell Jacobians (eq. 20) and their selected, reduced and split forms (eqs. 21-24).

All twists are ordered [linear; angular] (see :mod:`shellguide.model.shells`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.model.shells import DOF_ROWS, Shell

if TYPE_CHECKING:
    from shellguide.model.robot import Robot

__all__ = [
    "Configuration",
    "RobotState",
    "ShellKinematics",
    "integrate",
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
    return np.array(Configuration(robot, q).shell_jacobian(shell, frame), dtype=np.float64)


class Configuration:
    """A configuration ``q`` of a robot with its own Pinocchio data (mink's ``Configuration``).

    The one kinematic state of shellguide: each user of kinematics (the controller, the
    simulated hand, a runner) owns one and says when it is updated; nothing else creates a
    ``pin.Data`` for kinematics. :meth:`update` runs one Pinocchio pass at ``q`` and fills the
    shell Jacobians (eq. 20, link frame, [linear; angular]) into :attr:`jacobians`,
    preallocated arrays that stay the same objects for the life of the state (the controller's
    tasks hold views of them); frame Jacobians and poses are read from the same pass;
    :meth:`integrate` moves a configuration along a joint velocity on the model's manifold.

    Parameters
    ----------
    robot
        The robot.
    q
        Initial configuration (default: neutral); :meth:`update` is run at it.

    Attributes
    ----------
    q
        The configuration of the last :meth:`update` (an array owned by the state).
    jacobians
        Every shell's link-frame Jacobian at ``q``, by shell name (6 x nv each).
    """

    def __init__(self, robot: Robot, q: NDArray[np.float64] | None = None) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.q = robot.neutral()
        self.jacobians: dict[str, NDArray[np.float64]] = {
            name: np.zeros((6, robot.nv)) for name in robot.shells
        }
        self._targets = [(s.frame_id, self.jacobians[s.name]) for s in robot.shells.values()]
        self.update(self.q if q is None else q)

    def update(self, q: NDArray[np.float64] | None = None, *, frames: bool = True) -> None:
        """Joint Jacobians and every shell Jacobian at ``q`` (default: the current ``q``);
        with ``frames`` (default) the frame placements too (:meth:`frame_pose`). The
        controller's tick passes ``frames=False``: its tasks read Jacobians only."""
        if q is not None:
            self.q[:] = q
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, self.q)
        if frames:
            pin.updateFramePlacements(model, data)
        for frame_id, jacobian in self._targets:
            np.copyto(jacobian, pin.getFrameJacobian(model, data, frame_id, pin.LOCAL))

    def update_frames(self, q: NDArray[np.float64] | None = None) -> None:
        """Forward kinematics only at ``q`` (default: the current ``q``): joint and frame
        placements, no Jacobians (what a drawing or the simulated hand reads)."""
        if q is not None:
            self.q[:] = q
        pin.framesForwardKinematics(self.model, self.data, self.q)

    def joint_pose(self, joint: int) -> pin.SE3:
        """World pose of joint ``joint`` at the last update (a reference into the data)."""
        return self.data.oMi[joint]

    def frame_pose(self, frame: int | str) -> pin.SE3:
        """World pose of a frame (id or name) at the last :meth:`update` with ``frames``
        (a reference into the data: copy to keep it)."""
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        return self.data.oMf[fid]

    def frame_jacobian(
        self, frame: int | str, reference: Literal["link", "world"] = "link"
    ) -> NDArray[np.float64]:
        """A frame's Jacobian at the last :meth:`update`, in the frame's own axes (``"link"``)
        or in world axes (``"world"``, Pinocchio's LOCAL_WORLD_ALIGNED): a 6 x nv view into
        the data, twist [linear; angular] (copy to keep it)."""
        if reference not in _FRAMES:
            raise ValueError(f"frame must be 'link' or 'world', got {reference!r}")
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        return np.asarray(pin.getFrameJacobian(self.model, self.data, fid, _FRAMES[reference]))

    def shell_jacobian(
        self, shell: Shell | str, frame: Literal["link", "world"] = "link"
    ) -> NDArray[np.float64]:
        """Eq. 20 at the last :meth:`update` (a view into the data: copy to keep it)."""
        s = self.robot.shell(shell) if isinstance(shell, str) else shell
        return self.frame_jacobian(s.frame_id, frame)

    def pose(self, shell: Shell) -> pin.SE3:
        """World pose of the shell frame at the last :meth:`update` with ``frames``."""
        return self.data.oMf[shell.frame_id]

    def integrate(self, qdot: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
        """``q`` moved by ``qdot`` over ``dt`` on the model's configuration manifold (a new
        array; the state is not changed), as mink's ``Configuration.integrate``."""
        return integrate(self.model, self.q, qdot, dt)

    def integrate_inplace(self, qdot: NDArray[np.float64], dt: float) -> None:
        """Move ``q`` by ``qdot`` over ``dt`` and :meth:`update` there."""
        self.update(self.integrate(qdot, dt))


def integrate(
    model: pin.Model, q: NDArray[np.float64], qdot: NDArray[np.float64], dt: float
) -> NDArray[np.float64]:
    """``q`` moved by the joint velocity ``qdot`` for ``dt`` seconds (``pin.integrate`` of
    ``qdot dt``; a new float64 array): the one place a configuration is integrated."""
    return np.asarray(pin.integrate(model, q, qdot * dt), dtype=np.float64)


#: The names of :class:`Configuration` before issue 19 (one object now).
RobotState = Configuration
ShellKinematics = Configuration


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
