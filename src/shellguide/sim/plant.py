"""What the controller acts on: the :class:`Plant` protocol and the kinematic plant.

A plant is the robot and the person together. The closed loop (:mod:`shellguide.sim.loop`)
asks it, every control tick ``t_{k-1} -> t_k``, for what the encoders read at ``t_k``
(:meth:`Plant.sense`), hands the readings to ``Controller.step`` and lets the plant carry
the command out over the tick (:meth:`Plant.advance`), which says what the hand did meanwhile
(:class:`TickMotion`). Two plants implement it:

* :class:`KinematicPlant`: the simulated person of section 6.2 (eqs. 30-33,
  :class:`~shellguide.sim.trajectory.ShellHand`): the robot follows the command exactly, the
  hand moves the shells, the shells are projected back onto their mechanisms;
* :class:`shellguide.physics.plant.PhysicsPlant`: the scenario's MuJoCo model (velocity
  servos, the hand's impedance, the shells' springs and stops, docs/physics.md).

:func:`driven_shells` is the one definition of the shells a person holds.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from shellguide.model.kinematics import integrate
from shellguide.sim.trajectory import ShellHand, hand_inputs

if TYPE_CHECKING:
    from shellguide.model.robot import Robot
    from shellguide.scenarios.scenario import Scenario

__all__ = [
    "HandMotion",
    "HeldReadingsPlant",
    "KinematicPlant",
    "Plant",
    "Sensed",
    "TickMotion",
    "driven_shells",
]

Array = NDArray[np.float64]


def driven_shells(scenario: Scenario) -> list[str]:
    """The shells a person moves: those with an input or a physics path, robot-file order."""
    held = {i.shell for i in scenario.spec.inputs} | set(scenario.spec.physics.paths)
    return [s for s in scenario.robot.shells if s in held]


@dataclass
class Sensed:
    """What the robot's sensors give at the start of a tick.

    Attributes
    ----------
    q
        Joint positions.
    readings
        Each sensed shell's reading (shell frame, the shell's DOF order).
    qdot
        Measured joint velocities (the kinematic plant: the last command).
    deflection, rotation, spring_force
        Per driven shell: translation norm (m) and rotation (rad) of its deflection, and the
        spring force (N, NaN without a stiffness).
    """

    q: Array
    readings: Mapping[str, Array]
    qdot: Array
    deflection: dict[str, float] = field(default_factory=dict)
    rotation: dict[str, float] = field(default_factory=dict)
    spring_force: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class HandMotion:
    """The hand's move of one shell over a tick: world ``direction`` (unit), the signed
    length ``push`` along it (m) and the ``turn`` about the shell axis (rad)."""

    direction: Array
    push: float
    turn: float = 0.0


@dataclass
class TickMotion:
    """What happened over a tick while the command was carried out.

    Attributes
    ----------
    hand
        Per driven shell, the hand's move (:class:`HandMotion`).
    clamps
        Per driven shell, how often the shell was held at its range or stop.
    qvel
        Measured joint velocity at the end of the tick (``None``: the command is followed
        exactly).
    stop
        Why the plant can go no further (e.g. a physics divergence), else ``None``.
    """

    hand: dict[str, HandMotion]
    clamps: dict[str, int]
    qvel: Array | None = None
    stop: str | None = None


class Plant(Protocol):
    """The robot and the person the controller drives (see the module docstring)."""

    #: The shells a person holds (:func:`driven_shells`).
    driven: list[str]

    def reset(self) -> None:
        """Back to the scenario's ``q0``, every shell at neutral, time zero."""

    def sense(self, t: float) -> Sensed:
        """What the sensors read at time ``t`` (s), the end of the tick about to run."""

    def advance(self, qdot: Array, dt: float) -> TickMotion:
        """Carry out the joint velocity command ``qdot`` over ``dt`` seconds."""

    @property
    def q(self) -> Array:
        """The current joint positions."""


class KinematicPlant:
    """The robot integrates the command; the person of eqs. 30-33 moves the shells.

    Each tick: the hand moves the shells over ``[t_{k-1}, t_k]`` (eqs. 32/33) and the shells'
    readings are clamped to their ranges (:meth:`sense`); the robot then integrates the
    command over ``dt`` and the shells are projected back onto their mechanisms' feasible sets
    (eq. 33's ``p_sp``, :meth:`advance`).
    """

    def __init__(self, scenario: Scenario) -> None:
        self.robot = scenario.robot
        self.q0 = scenario.q0
        self.hand = ShellHand(self.robot, hand_inputs(scenario.spec.inputs, scenario.recordings))
        held = {d.shell.name for d in self.hand.driven}  # the hand moves no world path yet
        self.driven = [s for s in driven_shells(scenario) if s in held]
        self.reading_shells = {s: self.robot.shell(s).n_dofs for s in self.driven}
        self.t = 0.0
        self._q: Array = self.q0.copy()
        self._qdot: Array = np.zeros(self.robot.nv)
        self._clamps_before: dict[str, int] = {}
        self.reset()

    @property
    def q(self) -> Array:
        """The current joint positions."""
        return self._q

    @property
    def qdot(self) -> Array:
        """The last command (the robot follows it exactly)."""
        return self._qdot

    @property
    def time(self) -> float:
        """The hand's clock: the last time sensed (s)."""
        return self.t

    def skip(self, t: float) -> None:
        """A stalled real-time caller: nothing to do (the hand reaches ``t`` at the next sense)."""

    def reset(self) -> None:
        """At ``q0``, every shell at neutral (eq. 31), clamp counts zero, time zero."""
        self._q = self.q0.copy()
        self._qdot = np.zeros(self.robot.nv)
        self.hand.reset(self._q)
        self.t = 0.0

    def sense(self, t: float) -> Sensed:
        """The hand moves the shells from the last time to ``t``; their readings."""
        hand = self.hand
        self._clamps_before = dict(hand.clamps)
        hand.push(self.t, t)  # eqs. 32/33: the hand moves the shells (frames at q)
        self.t = t
        readings = {s: r.copy() for s, r in hand.readings.items()}
        sensed = Sensed(self._q, readings, self._qdot)
        for s in self.driven:
            sensed.deflection[s], sensed.rotation[s] = hand.deflection(s)
            sensed.spring_force[s] = hand.spring_force(s)[0]
        return sensed

    def advance(self, qdot: Array, dt: float) -> TickMotion:
        """Integrate ``qdot`` over ``dt``; the shells follow onto their feasible sets."""
        hand = self.hand
        moves = {}
        for s in self.driven:
            direction, push = hand.hand_direction(s)
            moves[s] = HandMotion(direction, push, hand.hand_turn(s))
        frames = hand.snapshot_frames()
        self._q = integrate(self.robot.model, self._q, qdot, dt)
        self._qdot = qdot.copy()
        hand.project(frames, self._q)  # eq. 33: back onto the mechanism's feasible set
        clamps = {s: hand.clamps[s] - self._clamps_before.get(s, 0) for s in self.driven}
        return TickMotion(moves, clamps)


class HeldReadingsPlant:
    """The robot integrates the command; the readings come from outside (a person's hand in
    ``shellguide view --live``'s page): ``readings()`` is asked at every :meth:`sense`."""

    def __init__(
        self, robot: Robot, q0: Array, readings: Callable[[], Mapping[str, Array]]
    ) -> None:
        self.robot, self.q0, self.readings = robot, q0.copy(), readings
        self.driven: list[str] = []
        self.q: Array = self.q0.copy()
        self.qdot: Array = np.zeros(robot.nv)

    def reset(self) -> None:
        """At ``q0``, at rest."""
        self.q, self.qdot = self.q0.copy(), np.zeros(self.robot.nv)

    def sense(self, t: float) -> Sensed:
        """``q`` and the readings the outside gives now."""
        return Sensed(self.q, self.readings(), self.qdot)

    def advance(self, qdot: Array, dt: float) -> TickMotion:
        """Integrate ``qdot`` over ``dt`` (one reference swap: readers see a whole ``q``)."""
        self.q = integrate(self.robot.model, self.q, qdot, dt)
        self.qdot = qdot
        return TickMotion({}, {})
