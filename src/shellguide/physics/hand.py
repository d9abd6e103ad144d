"""The person's hand: a mocap body on a path, coupled to its shell's sleeve by a spring-damper.

The hand's reference pose ``(p_h, R_h)`` moves along a :class:`~shellguide.hand.paths.HandPath`;
the arm's impedance (``physics.hand``) pulls the sleeve's origin (the shell's reference point)
towards it:

    F   = K (p_h - p_s) + D (v_h - v_s)                       (N, on the sleeve)
    tau = K_r log(R_h R_s^T) + D_r (w_h - w_s)                (N m, only if the path holds
                                                               the orientation)

A shell-frame path (eq. 30) moves the hand by its increment along the *current* axes of the
shell's neutral frame (eqs. 32/33: the push turns with the link); a world path sets ``p_h``.
The wrench is applied at the sleeve origin as generalised forces (``mj_applyFT``) so that the
work it does is ``qfrc . qvel`` exactly as MuJoCo integrates it (:mod:`.energy`).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.hand.paths import HandPath, PathSample
from shellguide.physics.model import ShellMechanism
from shellguide.scenarios.physics_spec import HandSpec

__all__ = ["Hand"]

Array = NDArray[np.float64]


class Hand:
    """One hand on one shell.

    Parameters
    ----------
    model
        The compiled model.
    mechanism
        The shell it holds.
    mocap
        Its mocap index (``PhysicsModel.hands``).
    path
        Where the hand goes.
    spec
        The arm's impedance.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        mechanism: ShellMechanism,
        mocap: int,
        path: HandPath,
        spec: HandSpec,
    ) -> None:
        self.model = model
        self.mech = mechanism
        self.mocap = mocap
        self.path = path
        self.k, self.d = float(spec.stiffness), float(spec.damping)
        self.k_r, self.d_r = float(spec.rotational_stiffness), float(spec.rotational_damping)
        self.rotates = bool(path.holds_orientation) and (self.k_r > 0 or self.d_r > 0)
        #: A shell-frame (eq. 30) hand pushes and slides freely along the link axis, as eq. 33
        #: assumes; a world-path hand holds the shell in all three directions.
        self.slides = path.frame == "shell"
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.rotation = np.eye(3)
        self.omega = np.zeros(3)
        self.force = np.zeros(3)
        self.torque = np.zeros(3)
        self._last = PathSample(np.zeros(3), np.zeros(3))
        self._vel6 = np.zeros(6)  # MuJoCo's order [angular; linear], read only here
        self._dv = np.zeros(3)

    def reset(self, data: mujoco.MjData) -> None:
        """Put the hand at the sleeve's pose (call after ``mj_forward`` at the start)."""
        body = self.mech.body
        self.position[:] = data.xpos[body]
        self.rotation[:] = data.xmat[body].reshape(3, 3)
        self.velocity[:] = 0.0
        self.omega[:] = 0.0
        self.force[:] = 0.0
        self.torque[:] = 0.0
        self._last = self.path.sample(0.0)
        if self.path.frame == "world":
            self.position[:] = self._last.position
        self._to_mocap(data)

    def advance(self, data: mujoco.MjData, t: float) -> None:
        """Move the hand's reference to time ``t`` (needs the link kinematics at the state)."""
        s = self.path.sample(t)
        if self.path.frame == "shell":
            axes = data.site_xmat[self.mech.site].reshape(3, 3)
            self.position += axes @ (s.position - self._last.position)
            self.velocity[:] = axes @ s.velocity
            axis = axes[:, 2]
            turn = s.angle - self._last.angle
            if turn != 0.0:
                self.rotation[:] = np.asarray(pin.exp3(axis * turn)) @ self.rotation
            self.omega[:] = axis * s.angular_velocity
        else:
            self.position[:] = s.position
            self.velocity[:] = s.velocity
        self._last = s
        self._to_mocap(data)

    def _to_mocap(self, data: mujoco.MjData) -> None:
        data.mocap_pos[self.mocap] = self.position
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.rotation.ravel())
        data.mocap_quat[self.mocap] = quat

    def apply(self, data: mujoco.MjData, qfrc: Array) -> None:
        """Add the hand's wrench on the sleeve to ``qfrc`` (state kinematics must be current)."""
        body = self.mech.body
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_XBODY, body, self._vel6, 0)
        p_s = data.xpos[body]
        self._dv[:] = self.velocity - self._vel6[3:]
        if self.slides:
            axis = data.site_xmat[self.mech.site].reshape(3, 3)[:, 2]
            self.position -= axis * float(axis @ (self.position - p_s))
            data.mocap_pos[self.mocap] = self.position
            self._dv -= axis * float(axis @ self._dv)
        self.force[:] = self.k * (self.position - p_s) + self.d * self._dv
        if self.rotates:
            r_s = data.xmat[body].reshape(3, 3)
            err = np.asarray(pin.log3(self.rotation @ r_s.T))
            self.torque[:] = self.k_r * err + self.d_r * (self.omega - self._vel6[:3])
        mujoco.mj_applyFT(self.model, data, self.force, self.torque, p_s, body, qfrc)

    # ------------------------------------------------------------------ energy terms
    def power(self) -> float:
        """Power the person delivers through the hand's reference motion (W)."""
        return float(self.force @ self.velocity + self.torque @ self.omega)

    def dissipation(self) -> float:
        """Power lost in the arm's damper at the last :meth:`apply` (W)."""
        out = self.d * float(self._dv @ self._dv)
        if self.rotates:
            dw = self.omega - self._vel6[:3]
            out += self.d_r * float(dw @ dw)
        return out

    def stored(self, data: mujoco.MjData) -> float:
        """Energy in the arm's spring at the current state (J)."""
        body = self.mech.body
        dp = self.position - data.xpos[body]
        out = 0.5 * self.k * float(dp @ dp)
        if self.rotates:
            err = np.asarray(pin.log3(self.rotation @ data.xmat[body].reshape(3, 3).T))
            out += 0.5 * self.k_r * float(err @ err)
        return out
