"""A scenario in MuJoCo: the closed loop (:func:`shellguide.sim.loop.run_loop`) around the
physics plant (:class:`~shellguide.physics.plant.PhysicsPlant`: MuJoCo at
``physics.timestep``, the controller every ``dt``), recorded like a kinematic run plus the
forces, power, stops and energy (:class:`PhysicsRecorder`), summarised like a kinematic run
(:func:`shellguide.sim.metrics.summarize_run`) plus the physics entries (:mod:`.metrics`).

A NaN in MuJoCo's state, MuJoCo's bad-acceleration warning or a joint faster than
``physics.divergence_speed`` stops the run: the result keeps the ticks before, and its summary
says ``diverged`` with the reason (a comparison keeps the other methods' results).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from shellguide.control import Controller
from shellguide.geometry.model import CollisionModel
from shellguide.model.robot import Robot
from shellguide.physics.energy import EnergyLedger
from shellguide.physics.model import PhysicsModel
from shellguide.physics.physics_metrics import physics_summary
from shellguide.physics.plant import PhysicsMotion, PhysicsPlant
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.clearance import scenario_collision
from shellguide.sim.columns import CONTACT_COLUMNS, joint_columns, reading_columns
from shellguide.sim.loop import run_loop
from shellguide.sim.metrics import json_safe, summarize_run
from shellguide.sim.recorder import RunRecorder, TickRecord
from shellguide.sim.result import RunResult

__all__ = ["PhysicsRunResult", "run_physics"]

Array = NDArray[np.float64]


@dataclass
class PhysicsRunResult(RunResult):
    """A :class:`~shellguide.sim.runner.RunResult` plus the physics series.

    Extra attributes (per tick unless said): ``qvel`` measured joint velocities;
    ``psi_measured`` psi of the measured link velocity; ``hand_force`` per driven shell, the
    mean magnitude of the hand's force over the tick (N); ``hand_torque`` (N m);
    ``person_power`` the power the hands deliver to the shells at the contact (W, all hands,
    mean over the tick); ``stop_share`` per shell, the share of the tick's physics steps with
    the shell at a stop; ``readings`` per shell (driven or not), the encoder readings the
    controller got (ticks x DOFs); ``energy`` the run's ledger; ``frames`` (tick, qpos, mocap pos,
    mocap quat) snapshots for rendering; ``physics_model`` the model; ``diverged`` the reason
    a run stopped early, else ``None``; with contacts on (a collision model),
    ``contacts_obstacle`` and ``contacts_self`` the most robot-obstacle and robot-robot
    contacts in any MuJoCo step of the tick, else ``None``.
    """

    qvel: Array = field(default_factory=lambda: np.zeros((0, 0)))
    psi_measured: Array = field(default_factory=lambda: np.zeros(0))
    hand_force: dict[str, Array] = field(default_factory=dict)
    hand_torque: dict[str, Array] = field(default_factory=dict)
    person_power: Array = field(default_factory=lambda: np.zeros(0))
    stop_share: dict[str, Array] = field(default_factory=dict)
    readings: dict[str, Array] = field(default_factory=dict)
    energy: EnergyLedger = field(default_factory=EnergyLedger)
    frames: list[tuple[int, Array, Array, Array]] = field(default_factory=list)
    physics_model: PhysicsModel | None = None
    diverged: str | None = None
    contacts_obstacle: NDArray[np.int64] | None = None
    contacts_self: NDArray[np.int64] | None = None


def run_physics(
    scenario: Scenario,
    method: str,
    *,
    controller: Controller | None = None,
    progress: Callable[[int], None] | None = None,
    frames: int | None = None,
    collision: CollisionModel | None = None,
) -> PhysicsRunResult:
    """Simulate the scenario with one method in MuJoCo (:class:`~.plant.PhysicsPlant`).

    Parameters
    ----------
    scenario
        A loaded scenario; its ``physics`` block configures the model.
    method
        One of ``scenario.methods``.
    controller
        Reuse this controller (it is reset); default: build one from the method's config.
    progress
        Called with the number of ticks done, every 100 ticks and at the end.
    frames
        Number of snapshots to keep for rendering (default: ``physics.render.frames``).
    collision
        The geometry MuJoCo collides and whose distances are recorded; default the
        scenario's (:func:`~shellguide.sim.clearance.scenario_collision`); none: contacts off.
    """
    phys = scenario.spec.physics
    n_frames = phys.render.frames if frames is None else frames
    geometry = collision if collision is not None else scenario_collision(scenario, method)
    plant = PhysicsPlant(scenario, n_frames, geometry)
    ctrl = controller or Controller(scenario.robot, config=scenario.method(method))
    recorder = PhysicsRecorder(scenario, plant)
    wall0 = time.perf_counter()
    diverged = run_loop(
        plant, ctrl, float(scenario.spec.dt), scenario.n_ticks, [recorder], progress
    )
    wall = time.perf_counter() - wall0
    if diverged is None:
        plant.finish()
    result = recorder.physics_result(method, plant, wall, diverged)
    result.extra = _columns(scenario.robot, result)
    result.summary = summarize_run(scenario, result)
    result.summary.update(physics_summary(scenario, result))
    if result.contacts_obstacle is not None and result.contacts_self is not None:
        result.summary["contact_ticks_obstacle"] = int(np.count_nonzero(result.contacts_obstacle))
        result.summary["contact_ticks_self"] = int(np.count_nonzero(result.contacts_self))
    json_safe(result.summary)
    return result


class PhysicsRecorder(RunRecorder):
    """:class:`~shellguide.sim.recorder.RunRecorder` plus the physics series of each tick."""

    def __init__(self, scenario: Scenario, plant: PhysicsPlant) -> None:
        super().__init__(
            scenario,
            plant.driven,
            plant.reading_shells,
            measured=True,
            collision=plant.pm.collision,
        )
        hist = self.hist
        self.contacts = plant.contacts is not None
        if self.contacts:
            for name in CONTACT_COLUMNS:
                hist.column(name, dtype=np.int64, fill=0)
        self.power = hist.column("power", fill=0)
        self.force = hist.group(plant.driven, fill=0)
        self.torque = hist.group(plant.driven, fill=0)
        self.stop_share = hist.group(list(plant.reading_shells), fill=0)
        hist.check_fits(extra_row_bytes=16)

    def record(self, tick: TickRecord) -> None:
        """Keep tick ``tick.k``, its forces, power and stops too."""
        super().record(tick)
        k, motion = tick.k, tick.motion
        assert isinstance(motion, PhysicsMotion)
        self.power["power"][k] = motion.power
        for s in self.force:
            self.force[s][k] = motion.hand_force[s]
            self.torque[s][k] = motion.hand_torque[s]
        for s in self.stop_share:
            self.stop_share[s][k] = motion.stop_share[s]
        if self.contacts:
            self.cols[CONTACT_COLUMNS[0]][k] = motion.contacts_obstacle
            self.cols[CONTACT_COLUMNS[1]][k] = motion.contacts_self

    def physics_result(
        self, method: str, plant: PhysicsPlant, wall: float, diverged: str | None
    ) -> PhysicsRunResult:
        """The run's :class:`PhysicsRunResult` (no summary yet)."""
        base = self.result(method, plant.q, wall)
        fields = {f.name: getattr(base, f.name) for f in dataclasses.fields(RunResult)}
        return PhysicsRunResult(
            **fields,
            qvel=self.cols["qvel"],
            psi_measured=self.cols["psi_measured"],
            hand_force=self.force,
            hand_torque=self.torque,
            person_power=self.power["power"],
            stop_share=self.stop_share,
            energy=plant.ledger,
            frames=plant.frames,
            physics_model=plant.pm,
            diverged=diverged,
            contacts_obstacle=self.cols[CONTACT_COLUMNS[0]] if self.contacts else None,
            contacts_self=self.cols[CONTACT_COLUMNS[1]] if self.contacts else None,
        )


def _columns(robot: Robot, r: PhysicsRunResult) -> dict[str, Array]:
    """The physics series as CSV columns (names: :mod:`shellguide.sim.columns`)."""
    names = joint_columns("qvel", robot.joint_names)
    cols: dict[str, Array] = dict(zip(names, r.qvel.T, strict=True))
    for s, v in r.readings.items():
        cols.update(zip(reading_columns(s, robot.shell(s).dofs), v.T, strict=True))
    cols["psi_measured_deg"] = np.degrees(r.psi_measured)
    for s in r.hand_force:
        cols[f"hand_force_{s}"] = r.hand_force[s]
        cols[f"hand_torque_{s}"] = r.hand_torque[s]
    cols["person_power"] = r.person_power
    for s, v in r.stop_share.items():
        cols[f"stop_share_{s}"] = v
    if r.contacts_obstacle is not None and r.contacts_self is not None:
        cols[CONTACT_COLUMNS[0]] = r.contacts_obstacle.astype(np.float64)
        cols[CONTACT_COLUMNS[1]] = r.contacts_self.astype(np.float64)
    return cols
