"""The shells' mechanical stops: a stiff spring-damper beyond the range, on the norm.

The shell's translation range ``p_max`` bounds the *norm* of its translation (a round sleeve
around a round link: the stop is a circle, as in the kinematic simulation), which MuJoCo's
per-joint limits cannot express; the rotation range bounds the hinge angle. Beyond the range
the sleeve meets a contact spring ``k_s`` with damper ``c_s`` that only pushes back:

    f = -min(0, -(k_s (r - p_max) + c_s dr/dt)) along the radial direction     (r > p_max)

``k_s`` is scaled to the sleeve's mass and the physics step so that the sleeve on its stop
oscillates at a fixed fraction of the step rate (``h omega = 0.5``, damping ratio 0.7): as
stiff as an explicit step allows, for any shell mass and any step.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from shellguide.physics.model import ShellMechanism

__all__ = ["STOP_DAMPING_RATIO", "STOP_H_OMEGA", "ShellStops"]

Array = NDArray[np.float64]

#: ``h * omega`` of the sleeve against its stop, and the stop's damping ratio.
STOP_H_OMEGA = 0.5
STOP_DAMPING_RATIO = 0.7


class ShellStops:
    """The stops of one shell (its translation norm and each rotational joint)."""

    def __init__(self, mech: ShellMechanism, timestep: float) -> None:
        self.mech = mech
        omega = STOP_H_OMEGA / timestep
        self.k = mech.inertia * omega * omega
        self.c = 2.0 * STOP_DAMPING_RATIO * mech.inertia * omega
        t = np.flatnonzero(mech.translation)
        self.t_qpos, self.t_dof = mech.qpos[t], mech.dof[t]
        self.t_k, self.t_c = float(self.k[t].mean()) if t.size else 0.0, 0.0
        if t.size:
            self.t_c = float(self.c[t].mean())
        self.p_max = float(mech.shell.range_translation)
        r = np.flatnonzero(~mech.translation)
        self.r_qpos, self.r_dof = mech.qpos[r], mech.dof[r]
        self.r_k, self.r_c = self.k[r], self.c[r]
        self.r_max = float(mech.shell.range_rotation)
        self._contact: list[tuple[float, Array, NDArray[np.intp]]] = []

    def apply(self, qpos: Array, qvel: Array, qfrc: Array) -> bool:
        """Add the stops' generalised forces to ``qfrc``; whether the shell is at a stop."""
        at_stop = False
        self._contact.clear()
        if self.t_qpos.size:
            x = qpos[self.t_qpos]
            r = math.sqrt(float(x @ x))
            if r > self.p_max:
                at_stop = True
                u = x / r
                dr = float(u @ qvel[self.t_dof])
                push = self.t_k * (r - self.p_max) + self.t_c * dr
                if push > 0.0:
                    qfrc[self.t_dof] -= push * u
                    self._contact.append((self.t_k, u, self.t_dof))
        for i in range(self.r_qpos.size):
            a = float(qpos[self.r_qpos[i]])
            over = abs(a) - self.r_max
            if over > 0.0:
                at_stop = True
                s = 1.0 if a > 0 else -1.0
                push = self.r_k[i] * over + self.r_c[i] * s * float(qvel[self.r_dof[i]])
                if push > 0.0:
                    qfrc[self.r_dof[i]] -= s * push
                    self._contact.append((float(self.r_k[i]), np.ones(1), self.r_dof[i : i + 1]))
        return at_stop

    def discrete_term(self, qvel: Array, h: float) -> float:
        """``sum 1/2 k_s (h v_radial)^2`` over the contacts of the last :meth:`apply` (J).

        The stop spring acts with the position at the start of the step while the sleeve
        moves by ``h v``: its work misses this much of the potential it stores
        (:mod:`shellguide.physics.energy`).
        """
        out = 0.0
        for k, u, dof in self._contact:
            dr = h * float(u @ qvel[dof])
            out += 0.5 * k * dr * dr
        return out
