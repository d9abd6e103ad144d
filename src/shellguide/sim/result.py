"""The time series and summary of one method on one scenario (:class:`RunResult`)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["RunResult"]

Array = NDArray[np.float64]


@dataclass
class RunResult:
    """Time series and summary of one method on one scenario.

    Attributes
    ----------
    method
        Method name.
    t
        Tick times ``t_k = k dt``, k = 1..N (the command of tick k is applied over
        ``[t_{k-1}, t_k]``).
    q
        Configuration at the start of each tick (N x nq) ; ``q_final`` after the last.
    qdot
        Commanded joint velocities (N x nv).
    psi
        psi (rad) of the scenario's psi shell, NaN where undefined.
    speed
        Speed (m/s) of the psi shell's link point produced by ``qdot``.
    psi_by_shell
        psi (rad) of every driven shell (``psi`` is the psi shell's entry).
    psi_rotation_by_shell
        Rotation psi (rad) of every driven shell: the acute angle between the link's angular
        velocity and the shell axis the hand turns about; NaN on ticks the hand does not
        turn the shell or the link does not turn.
    hand_move, hand_move_by_shell
        The hand's world move of the psi shell (of every driven shell) each tick (m, N x 3):
        where it reverses.
    deflection, rotation
        Per driven shell: translation norm (m) and rotation (rad) of the reading the controller
        saw each tick.
    spring_force
        Per driven shell: stiffness * deflection (N), NaN without a configured stiffness.
    clamps
        Per driven shell: clamps at the range this tick (push and projection).
    limit_active
        Whether any hard limit was active (``StepInfo.active_limits`` non-empty).
    n_active_limits
        Number of active bounds each tick.
    fallback
        Whether the fallback chain produced the command.
    solve_time
        Solver time each tick (s, ``StepInfo.solve_time``).
    solver
        Per tick, what produced the command (``StepInfo.solver``).
    active_limits
        Per tick, the active bounds (``StepInfo.active_limits``) joined by ``;``.
    readings
        Per driven shell: the reading the controller saw each tick (N x the shell's DOFs, in
        its DOF order, shell frame); what ``shellguide view`` draws the push from.
    limit_counts, status_counts
        Ticks each bound was active; ticks per solver status.
    summary
        The comparison table's row (:func:`shellguide.sim.metrics.summarize`).
    wall_time
        Wall-clock seconds of the simulation loop.
    min_distance, collision_active
        Only when the run checks collision geometry (else ``None``): the smallest distance
        over the checked pairs at each tick's ``q`` (m, ``inf`` without pairs), and whether a
        collision row of the controller was active (a ``collision`` flag in ``StepInfo``).
    extra
        Further per-tick series (e.g. the physics simulation's forces), written as CSV columns
        in this order.
    """

    method: str
    t: Array
    q: Array
    q_final: Array
    qdot: Array
    psi: Array
    speed: Array
    deflection: dict[str, Array]
    rotation: dict[str, Array]
    spring_force: dict[str, Array]
    clamps: dict[str, NDArray[np.int64]]
    limit_active: NDArray[np.bool_]
    n_active_limits: NDArray[np.int64]
    fallback: NDArray[np.bool_]
    solve_time: Array
    solver: list[str]
    psi_by_shell: dict[str, Array] = field(default_factory=dict)
    psi_rotation_by_shell: dict[str, Array] = field(default_factory=dict)
    hand_move: Array = field(default_factory=lambda: np.zeros((0, 3)))
    hand_move_by_shell: dict[str, Array] = field(default_factory=dict)
    active_limits: list[str] = field(default_factory=list)
    readings: dict[str, Array] = field(default_factory=dict)
    limit_counts: Counter[str] = field(default_factory=Counter)
    status_counts: Counter[str] = field(default_factory=Counter)
    summary: dict[str, Any] = field(default_factory=dict)
    wall_time: float = 0.0
    extra: dict[str, Array] = field(default_factory=dict)
    min_distance: Array | None = None
    collision_active: NDArray[np.bool_] | None = None
