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

from typing import TYPE_CHECKING, Any

from shellguide.live.driver import Array
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.plant import KinematicPlant

if TYPE_CHECKING:
    from shellguide.physics.plant import PhysicsPlant

__all__ = ["KinematicWorld", "PhysicsWorld", "make_world"]

#: Longest stretch of wall-clock time one advance simulates (s): a stalled process does not
#: make the physics integrate for seconds at once.
MAX_ADVANCE = 0.05


class _RealTimeWorld:
    """A plant advanced in wall-clock time: at most :data:`MAX_ADVANCE` s per call."""

    def __init__(self, plant: KinematicPlant | PhysicsPlant) -> None:
        self.plant, self.robot = plant, plant.robot
        self._sensed = plant.sense(0.0)

    def advance(self, qdot: Array, t: float) -> None:
        """Hold ``qdot`` from the last time to ``t`` (s since start), then sense at ``t``."""
        p = self.plant
        p.advance(qdot, min(max(0.0, t - p.time), MAX_ADVANCE))
        if t - p.time > MAX_ADVANCE:
            p.skip(t)  # a stall: the model does not try to catch up
        self._sensed = p.sense(t)

    def sense(self) -> tuple[Array, Array, list[float]]:
        """``q``, joint velocities and the readings (robot file's shell order, zeros for a
        shell nobody senses)."""
        sensed, readings = self._sensed, list[float]()
        for name, shell in self.robot.shells.items():
            r = sensed.readings.get(name)
            readings += [0.0] * shell.n_dofs if r is None else r.tolist()
        return sensed.q, sensed.qdot, readings


class KinematicWorld(_RealTimeWorld):
    """The robot follows the command exactly; the hand of eqs. 30-33 moves the shells."""

    def __init__(self, scenario: Scenario) -> None:
        super().__init__(KinematicPlant(scenario))


class PhysicsWorld(_RealTimeWorld):
    """The scenario's MuJoCo model driven by the command (imports MuJoCo)."""

    def __init__(self, scenario: Scenario) -> None:
        from shellguide.physics.plant import PhysicsPlant

        super().__init__(PhysicsPlant(scenario))


def make_world(scenario: Scenario, physics: bool) -> Any:
    """The world ``sim-robot`` runs: physics if asked for or the scenario says so."""
    from shellguide.results.dispatch import uses_physics

    if uses_physics(scenario, physics):
        return PhysicsWorld(scenario)
    return KinematicWorld(scenario)
