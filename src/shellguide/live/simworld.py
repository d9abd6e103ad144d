"""What ``shellguide sim-robot`` simulates: the kinematic hand or the MuJoCo physics model.

Both worlds advance in wall-clock time under a held joint-velocity command and report what a
robot's encoders would: joint positions, joint velocities and every shell's reading.

* :class:`KinematicWorld`: the robot follows the command exactly; the person of the scenario
  moves the shells by the quasi-Cartesian procedure of eqs. 30-33
  (:class:`~shellguide.sim.trajectory.ShellHand`).
* :class:`PhysicsWorld`: the scenario's physics model (docs/physics.md): velocity servos
  track the command, the hand's impedance pulls the shells' springs along the person's path,
  the shells' stops act; readings are the mechanisms' joint positions (the physics block's
  encoder noise and resolution are applied).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from shellguide.live.driver import Array
from shellguide.scenario import Scenario
from shellguide.sim.trajectory import ShellHand, hand_inputs

__all__ = ["KinematicWorld", "PhysicsWorld", "make_world"]

#: Longest stretch of wall-clock time one advance simulates (s): a stalled process does not
#: make the physics integrate for seconds at once.
MAX_ADVANCE = 0.05


class KinematicWorld:
    """The robot integrates the command; the hand of eqs. 30-33 moves the shells."""

    def __init__(self, scenario: Scenario) -> None:
        self.robot = scenario.robot
        self.hand = ShellHand(self.robot, hand_inputs(scenario.spec.inputs, scenario.recordings))
        self.q = scenario.q0.copy()
        self.qdot = np.zeros(self.robot.nv)
        self.hand.reset(self.q)
        self.t = 0.0

    def advance(self, qdot: Array, t: float) -> None:
        """Hold ``qdot`` from the last time to ``t`` (s since start), then the hand moves."""
        dt = min(max(0.0, t - self.t), MAX_ADVANCE)
        frames = self.hand.snapshot_frames()
        self.q = np.asarray(pin.integrate(self.robot.model, self.q, qdot * dt))
        self.hand.project(frames, self.q)  # eq. 33: back onto each mechanism's feasible set
        self.hand.push(self.t, t)  # eqs. 32/33: the person moves the shells
        self.qdot = qdot.copy()
        self.t = t

    def sense(self) -> tuple[Array, Array, list[float]]:
        """``q``, joint velocities and the readings (robot file's shell order)."""
        readings = [x for name in self.robot.shells for x in self.hand.readings[name].tolist()]
        return self.q, self.qdot, readings


class PhysicsWorld:
    """The scenario's MuJoCo model driven by the command (imports MuJoCo)."""

    def __init__(self, scenario: Scenario) -> None:
        import mujoco

        from shellguide.physics.hand import Hand
        from shellguide.physics.model import build_model
        from shellguide.physics.runner import _paths
        from shellguide.physics.stops import ShellStops
        from shellguide.physics.validate import check_physics

        check_physics(scenario)
        self._mj = mujoco
        self.robot = robot = scenario.robot
        phys = scenario.spec.physics
        driven = sorted(
            {i.shell for i in scenario.spec.inputs} | set(phys.paths),
            key=list(robot.shells).index,
        )
        self.pm = pm = build_model(robot, phys, driven)
        self.m, self.d = pm.model, mujoco.MjData(pm.model)
        self.d.qpos[pm.qpos] = scenario.q0
        mujoco.mj_forward(self.m, self.d)
        paths = _paths(scenario, pm, self.d)
        self.hands = [Hand(self.m, pm.shells[s], pm.hands[s], paths[s], phys.hand) for s in driven]
        for hand in self.hands:
            hand.reset(self.d)
        self.h = float(phys.timestep)
        self.stops = [ShellStops(s, self.h) for s in pm.shells.values()]
        self.encoders = phys.encoders
        self.rng = np.random.default_rng(phys.encoders.seed)
        self._qfrc = np.zeros(self.m.nv)
        self._stop = np.zeros(self.m.nv)

    def advance(self, qdot: Array, t: float) -> None:
        """Physics steps (the scenario's timestep) up to ``t`` under the held ``qdot``."""
        mj, m, d = self._mj, self.m, self.d
        d.ctrl[:] = qdot
        n = min(round(max(0.0, t - d.time) / self.h), round(MAX_ADVANCE / self.h))
        for _ in range(n):
            mj.mj_step1(m, d)
            self._qfrc[:] = 0.0
            for hand in self.hands:
                hand.advance(d, d.time + self.h)
                hand.apply(d, self._qfrc)
            self._stop[:] = 0.0
            for stop in self.stops:
                stop.apply(d.qpos, d.qvel, self._stop)
            np.add(self._qfrc, self._stop, out=d.qfrc_applied)
            mj.mj_step2(m, d)
        if t - d.time > MAX_ADVANCE:
            d.time = t  # a stall: the model does not try to catch up

    def sense(self) -> tuple[Array, Array, list[float]]:
        """``q``, measured joint velocities, and the readings with encoder noise/resolution."""
        from shellguide.physics.runner import _read

        d, pm, enc = self.d, self.pm, self.encoders
        readings: list[float] = []
        for name, shell in self.robot.shells.items():
            mech = pm.shells.get(name)
            if mech is None:
                readings += [0.0] * shell.n_dofs
                continue
            for i, adr in enumerate(mech.qpos):
                tr = bool(mech.translation[i])
                noise = enc.noise_translation if tr else enc.noise_rotation
                step = enc.resolution_translation if tr else enc.resolution_rotation
                readings.append(_read(float(d.qpos[adr]), noise, step, self.rng))
        return d.qpos[pm.qpos].copy(), d.qvel[pm.dof].copy(), readings


def make_world(scenario: Scenario, physics: bool) -> Any:
    """The world ``sim-robot`` runs: physics if asked for or the scenario says so."""
    from shellguide.physics.dispatch import uses_physics

    if uses_physics(scenario, physics):
        return PhysicsWorld(scenario)
    return KinematicWorld(scenario)
