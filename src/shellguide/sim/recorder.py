"""One record per control tick (:class:`TickRecord`) and the recorder of a run's series.

The closed loop (:mod:`shellguide.sim.loop`) hands every recorder the same
:class:`TickRecord`; :class:`RunRecorder` keeps what a :class:`~shellguide.sim.runner.RunResult`
holds for either plant: the configuration and command, psi of every driven shell (section 6.3)
against the hand's move of the tick, the shells' deflections, clamps and readings, and what the
controller said (:class:`~shellguide.sim.steplog.StepLog`), and, when the run checks collision
geometry, the smallest distance at the tick's ``q`` and whether a collision row was active
(:data:`~shellguide.sim.columns.DISTANCE_COLUMNS`). The per-tick arrays grow with the ticks run
(:class:`~shellguide.sim.history.History`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from shellguide.control.result import StepInfo
from shellguide.geometry.model import CollisionModel
from shellguide.model.kinematics import RobotState
from shellguide.sim.clearance import Clearance
from shellguide.sim.history import History
from shellguide.sim.metrics import psi as psi_angle
from shellguide.sim.plant import Sensed, TickMotion
from shellguide.sim.result import RunResult
from shellguide.sim.steplog import StepLog

if TYPE_CHECKING:
    from shellguide.scenarios.scenario import Scenario

__all__ = ["COLLISION_FLAG", "Recorder", "RunRecorder", "TickRecord", "collision_flagged"]

#: The flag kind of a tick on which a collision row of the controller was active.
COLLISION_FLAG = "collision"

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class TickRecord:
    """Everything about control tick ``k`` (``t = (k + 1) dt``, the command of tick ``k``
    applied over ``[k dt, t]``): what was sensed, the command and the controller's
    :class:`~shellguide.StepInfo`, and what the plant did meanwhile."""

    k: int
    t: float
    sensed: Sensed
    qdot: Array
    info: StepInfo
    motion: TickMotion


def collision_flagged(info: StepInfo) -> bool:
    """Whether the tick's ``info`` holds a :data:`COLLISION_FLAG` flag."""
    return any(getattr(f, "kind", None) == COLLISION_FLAG for f in info.flags)


class Recorder(Protocol):
    """Anything the closed loop hands each tick's record to."""

    def record(self, tick: TickRecord) -> None:
        """Keep what is needed of ``tick``."""


class RunRecorder:
    """The per-tick series of a run (see the module docstring).

    Parameters
    ----------
    scenario
        The scenario run (its robot, psi settings and number of ticks).
    driven
        The shells a person holds (psi, deflections, clamps are kept for these).
    reading_shells
        Shell name -> number of DOFs of the readings to keep.
    measured
        Whether the plant measures joint velocities (``TickMotion.qvel``): then ``qvel`` and
        the psi shell's ``psi_measured`` are kept too.
    collision
        The collision model the run checks (:func:`~shellguide.sim.clearance.scenario_collision`):
        then the smallest distance at each tick's ``q`` and the collision flag are kept.
    """

    def __init__(
        self,
        scenario: Scenario,
        driven: list[str],
        reading_shells: Mapping[str, int],
        *,
        measured: bool = False,
        collision: CollisionModel | None = None,
    ) -> None:
        self.robot = robot = scenario.robot
        self.driven, self.psi_shell, self.measured = driven, scenario.psi_shell, measured
        self.psi_definition = scenario.spec.psi.definition
        self.min_speed = float(scenario.spec.psi.min_speed)
        self.shells = [robot.shell(s) for s in driven]
        self.hist = hist = History(scenario.n_ticks)
        self.cols = hist.column("t")
        hist.column("q", (robot.nq,))
        hist.column("qdot", (robot.nv,))
        hist.column("speed")
        if measured:
            hist.column("qvel", (robot.nv,))
            hist.column("psi_measured")
        self.log = StepLog(hist)  # limit_active, n_active, fallback, solve_time
        self.clearance = None if collision is None else Clearance(collision)
        if self.clearance is not None:
            hist.column("min_distance")
            hist.column("collision_active", dtype=bool, fill=0)
        self.psi = hist.group(driven)
        self.psi_rotation = hist.group(driven)
        self.hand_move = hist.group({s: (3,) for s in driven}, fill=0)
        self.deflection = hist.group(driven)
        self.rotation = hist.group(driven)
        self.spring_force = hist.group(driven)
        self.clamps = hist.group(driven, dtype=np.int64, fill=0)
        self.readings = hist.group({s: (n,) for s, n in reading_shells.items()})
        self.state = RobotState(robot)  # the psi Jacobians: its own kinematics, not the plant's
        self.ticks = 0
        hist.check_fits(extra_row_bytes=16)  # the log's two lists: a pointer per tick each

    def record(self, tick: TickRecord) -> None:
        """Keep tick ``tick.k``."""
        k, cols, sensed, qdot = tick.k, self.cols, tick.sensed, tick.qdot
        self.hist.reserve(k)
        cols["t"][k] = tick.t
        cols["q"][k] = sensed.q
        cols["qdot"][k] = qdot
        for s in self.driven:
            self.deflection[s][k] = sensed.deflection[s]
            self.rotation[s][k] = sensed.rotation[s]
            self.spring_force[s][k] = sensed.spring_force[s]
            self.clamps[s][k] = tick.motion.clamps[s]
        for s, seen in self.readings.items():
            seen[k] = sensed.readings[s]
        self._psi(k, sensed.q, qdot, tick.motion)
        self.log.record(k, tick.info)
        if self.clearance is not None:
            cols["min_distance"][k] = self.clearance.update(sensed.q)
            cols["collision_active"][k] = collision_flagged(tick.info)
        self.ticks = k + 1

    def _psi(self, k: int, q: Array, qdot: Array, motion: TickMotion) -> None:
        """psi of each driven shell's point velocity against the hand's move (section 6.3)."""
        state, psi_def, min_speed = self.state, self.psi_definition, self.min_speed
        state.update(q)
        for sh in self.shells:
            jac = state.shell_jacobian(sh, "world")
            move = motion.hand[sh.name]
            velocity = jac[:3] @ qdot
            self.hand_move[sh.name][k] = move.direction * move.push
            self.psi[sh.name][k] = psi_angle(
                velocity, move.direction, move.push, psi_def, min_speed
            )
            # rotation: the link's angular velocity against the axis the hand turns about
            axis = state.frame_pose(sh.frame_id).rotation[:, 2]
            self.psi_rotation[sh.name][k] = psi_angle(
                jac[3:] @ qdot, axis, move.turn, "line", min_speed
            )
            if sh.name == self.psi_shell:
                self.cols["speed"][k] = math.sqrt(float(velocity @ velocity))
                if self.measured and motion.qvel is not None:
                    self.cols["qvel"][k] = motion.qvel
                    measured = jac[:3] @ motion.qvel
                    self.cols["psi_measured"][k] = psi_angle(
                        measured, move.direction, move.push, psi_def, min_speed
                    )

    def result(self, method: str, q_final: Array, wall_time: float) -> RunResult:
        """The run's :class:`~shellguide.sim.runner.RunResult` (no summary yet)."""
        self.hist.trim(self.ticks)
        cols, log, head = self.cols, self.log, self.psi_shell
        result = RunResult(
            method,
            cols["t"],
            cols["q"],
            q_final.copy(),
            cols["qdot"],
            self.psi[head],
            cols["speed"],
            self.deflection,
            self.rotation,
            self.spring_force,
            self.clamps,
            cols["limit_active"],
            cols["n_active"],
            cols["fallback"],
            cols["solve_time"],
            log.solvers,
            psi_by_shell=self.psi,
            psi_rotation_by_shell=self.psi_rotation,
            hand_move=self.hand_move[head],
            hand_move_by_shell=self.hand_move,
            active_limits=log.active_names,
            readings=self.readings,
            wall_time=wall_time,
        )
        result.limit_counts, result.status_counts = log.limit_counts, log.status_counts
        if self.clearance is not None:
            result.min_distance = cols["min_distance"]
            result.collision_active = cols["collision_active"]
        return result
