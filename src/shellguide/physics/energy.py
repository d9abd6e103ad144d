"""Energy bookkeeping of a physics run, step by step as MuJoCo integrates it.

With a semi-implicit integrator the state moves as ``q_{k+1} = q_k + h v_{k+1}``, so the work
of a generalised force ``f`` held over the step is ``f . v_{k+1} h``. The forces MuJoCo treats
implicitly (joint dampers always; the velocity servos with ``implicitfast``) act with
``v_{k+1}``: their effective values are ``-b v_{k+1}`` and ``kv (u - v_{k+1})`` (unsaturated).

Balance of the mechanical system (robot + sleeves)::

    W_hand + W_servo + W_stop - E_damped = Delta (kinetic + spring potential) + E_numerical

where ``E_numerical`` is what the discrete integrator itself dissipates, computed exactly per
step: ``1/2 dv^T M dv`` (the kinetic energy of each step's velocity change, ``dv = v_{k+1} -
v_k``) minus ``1/2 k (h v)^2`` of every spring evaluated at the step's start (the sleeves'
springs, the stops). It is ``O(h)`` for smooth motion; at a stiff stop it does not vanish with
``h`` (the stop stiffness scales with ``1/h^2``, :mod:`.stops`). ``residual`` is what is left
after it: bookkeeping error (the mass matrix and the Coriolis forces vary within a step).

and of the person's arm: ``W_person = W_hand + Delta E_arm + E_arm_damped``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

__all__ = ["EnergyLedger"]

Array = NDArray[np.float64]


@dataclass
class EnergyLedger:
    """Accumulated work and energy (J) of one run.

    Attributes
    ----------
    hand
        Work of the hands' wrenches on the mechanism.
    servo
        Work of the joint servos.
    stops
        Work of the shells' stops (:mod:`.stops`) and of MuJoCo's constraint forces (the
        joints' position limits).
    damped
        Energy dissipated by the sleeves' dampers and joint friction (positive).
    person
        Work the person does through the hands' reference motion.
    arm_damped
        Energy dissipated in the arms' dampers.
    stored_start, stored_end
        Kinetic plus spring energy of the mechanism at the start and end.
    arm_stored_end
        Energy left in the arms' springs at the end.
    numerical
        Energy the integrator dissipated (see the module docstring).
    """

    hand: float = 0.0
    servo: float = 0.0
    stops: float = 0.0
    damped: float = 0.0
    person: float = 0.0
    arm_damped: float = 0.0
    stored_start: float = 0.0
    stored_end: float = 0.0
    arm_stored_end: float = 0.0
    numerical: float = 0.0
    _damping: Array = field(default_factory=lambda: np.zeros(0))

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Start the ledger at the current state (after ``mj_forward``)."""
        self._damping = np.asarray(model.dof_damping, dtype=np.float64).copy()
        self._stiffness = np.zeros(model.nv)
        for j in range(model.njnt):
            if model.jnt_type[j] in (mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE):
                self._stiffness[model.jnt_dofadr[j]] = model.jnt_stiffness[j]
        self._mdv = np.zeros(model.nv)
        self.stored_start = float(data.energy[0] + data.energy[1])

    def step(
        self,
        h: float,
        qvel: Array,
        qfrc_hand: Array,
        qfrc_stop: Array,
        servo_force: Array,
        servo_dof: NDArray[np.intp],
        qfrc_constraint: Array,
    ) -> None:
        """Add one physics step: ``qvel`` is ``v_{k+1}``, the forces those of the step."""
        self.hand += h * float(qfrc_hand @ qvel)
        self.servo += h * float(servo_force @ qvel[servo_dof])
        self.stops += h * float((qfrc_stop + qfrc_constraint) @ qvel)
        self.damped += h * float(self._damping @ (qvel * qvel))

    def integrator_loss(
        self, model: mujoco.MjModel, data: mujoco.MjData, dv: Array, h: float, stops: float
    ) -> None:
        """Add one step's numerical dissipation (``stops``: the stops' spring term, J)."""
        mujoco.mj_mulM(model, data, self._mdv, dv)
        dq = h * data.qvel
        self.numerical += 0.5 * float(dv @ self._mdv)
        self.numerical -= 0.5 * float(self._stiffness @ (dq * dq)) + stops

    def finish(self, model: mujoco.MjModel, data: mujoco.MjData, arm_stored: float) -> None:
        """Close the ledger at the final state."""
        mujoco.mj_energyPos(model, data)
        mujoco.mj_energyVel(model, data)
        self.stored_end = float(data.energy[0] + data.energy[1])
        self.arm_stored_end = arm_stored

    @property
    def residual(self) -> float:
        """``W_hand + W_servo + W_stop - E_damped - Delta E - E_numerical`` (J)."""
        return self.physical_residual - self.numerical

    @property
    def physical_residual(self) -> float:
        """``W_hand + W_servo + W_stop - E_damped - Delta E`` (J): the integrator's share."""
        stored = self.stored_end - self.stored_start
        return self.hand + self.servo + self.stops - self.damped - stored

    @property
    def scale(self) -> float:
        """Sum of the magnitudes of the balance's terms (J), to judge the residual against."""
        stored = self.stored_end - self.stored_start
        return abs(self.hand) + abs(self.servo) + abs(self.stops) + self.damped + abs(stored)

    def summary(self) -> dict[str, float]:
        """The summary.json entries (``energy_*_j``)."""
        return {
            "energy_person_j": self.person,
            "energy_hand_j": self.hand,
            "energy_servo_j": self.servo,
            "energy_stops_j": self.stops,
            "energy_damped_j": self.damped,
            "energy_arm_damped_j": self.arm_damped,
            "energy_stored_change_j": self.stored_end - self.stored_start,
            "energy_arm_stored_j": self.arm_stored_end,
            "energy_numerical_j": self.numerical,
            "energy_residual_j": self.residual,
            "energy_residual_ratio": self.residual / self.scale if self.scale > 0 else 0.0,
            "energy_numerical_ratio": self.numerical / self.scale if self.scale > 0 else 0.0,
        }
