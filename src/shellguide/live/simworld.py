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

from shellguide.live.driver import Array
from shellguide.scenario import Scenario
from shellguide.sim.plant import KinematicPlant

__all__ = ["KinematicWorld", "PhysicsWorld", "make_world"]

#: Longest stretch of wall-clock time one advance simulates (s): a stalled process does not
#: make the physics integrate for seconds at once.
MAX_ADVANCE = 0.05


class KinematicWorld:
    """The robot integrates the command; the hand of eqs. 30-33 moves the shells
    (:class:`~shellguide.sim.plant.KinematicPlant`)."""

    def __init__(self, scenario: Scenario) -> None:
        self.robot = scenario.robot
        self.plant = KinematicPlant(scenario)
        self.plant.reset()
        self.t = 0.0

    def advance(self, qdot: Array, t: float) -> None:
        """Hold ``qdot`` from the last time to ``t`` (s since start), then the hand moves."""
        self.plant.advance(qdot, min(max(0.0, t - self.t), MAX_ADVANCE))
        self.plant.sense(t)  # eqs. 32/33: the person moves the shells up to t
        self.t = t

    def sense(self) -> tuple[Array, Array, list[float]]:
        """``q``, joint velocities and the readings (robot file's shell order)."""
        p = self.plant
        readings = [x for name in self.robot.shells for x in p.hand.readings[name].tolist()]
        return p.q, p.qdot, readings


class PhysicsWorld:
    """The scenario's MuJoCo model driven by the command
    (:class:`~shellguide.physics.plant.PhysicsPlant`; imports MuJoCo)."""

    def __init__(self, scenario: Scenario) -> None:
        from shellguide.physics.plant import PhysicsPlant

        self.robot = scenario.robot
        self.plant = PhysicsPlant(scenario)

    def advance(self, qdot: Array, t: float) -> None:
        """Physics steps (the scenario's timestep) up to ``t`` under the held ``qdot``."""
        p = self.plant
        steps = min(round(max(0.0, t - p.time) / p.h), round(MAX_ADVANCE / p.h))
        if steps:
            p.advance(qdot, steps * p.h)
        if t - p.time > MAX_ADVANCE:
            p.skip(t)  # a stall: the model does not try to catch up

    def sense(self) -> tuple[Array, Array, list[float]]:
        """``q``, measured joint velocities, and the readings with encoder noise/resolution."""
        sensed = self.plant.sense(self.plant.time)
        readings: list[float] = []
        for name, shell in self.robot.shells.items():
            r = sensed.readings.get(name)
            readings += [0.0] * shell.n_dofs if r is None else r.tolist()
        return sensed.q, sensed.qdot, readings


def make_world(scenario: Scenario, physics: bool) -> Any:
    """The world ``sim-robot`` runs: physics if asked for or the scenario says so."""
    from shellguide.physics.dispatch import uses_physics

    if uses_physics(scenario, physics):
        return PhysicsWorld(scenario)
    return KinematicWorld(scenario)
