"""Run a scenario with one method (:func:`run_method`) or compare several (:func:`compare`).

Every method of a comparison sees the same input: the same robot, initial configuration,
sampling period and hand motion (eqs. 30-33, :class:`~shellguide.sim.trajectory.ShellHand`).
One :class:`~shellguide.Controller` is built per method; the per-tick arrays grow with the
ticks simulated (:class:`~shellguide.sim.history.History`: doubling, so almost no tick
allocates).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.control import Controller
from shellguide.kinematics import RobotState
from shellguide.scenario import Scenario
from shellguide.sim.history import History
from shellguide.sim.metrics import psi as psi_angle
from shellguide.sim.metrics import summarize
from shellguide.sim.steplog import StepLog
from shellguide.sim.trajectory import ShellHand, hand_inputs
from shellguide.style import method_label

__all__ = ["RunResult", "compare", "run_method"]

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


def run_method(
    scenario: Scenario,
    method: str,
    *,
    controller: Controller | None = None,
    progress: Callable[[int], None] | None = None,
) -> RunResult:
    """Simulate the scenario with one method.

    Parameters
    ----------
    scenario
        A loaded scenario (:func:`shellguide.scenario.load_scenario`).
    method
        One of ``scenario.methods``.
    controller
        Reuse this controller (it is reset); default: build one from the method's config.
    progress
        Called with the number of ticks done, every 100 ticks and at the end.
    """
    cfg = scenario.method(method)
    robot = scenario.robot
    ctrl = controller if controller is not None else Controller(robot, config=cfg)
    ctrl.reset()
    spec = scenario.spec
    dt = float(spec.dt)
    n = scenario.n_ticks
    nq, nv = robot.nq, robot.nv
    driven = scenario.driven_shells
    psi_shell = robot.shell(scenario.psi_shell)
    driven_shells = [robot.shell(s) for s in driven]
    psi_def = spec.psi.definition
    min_speed = float(spec.psi.min_speed)

    # The history grows with the ticks simulated (shellguide.sim.history): a run stopped
    # early has allocated for the ticks it ran, not for n.
    hist = History(n)
    cols = hist.column("t")
    hist.column("q", (nq,))
    hist.column("qdot", (nv,))
    hist.column("speed")
    log = StepLog(hist)  # limit_active, n_active, fallback, solve_time
    psi_all = hist.group(driven)
    psi_rot = hist.group(driven)
    hand_moves = hist.group({s: (3,) for s in driven}, fill=0)
    deflection = hist.group(driven)
    rotation = hist.group(driven)
    force = hist.group(driven)
    clamps = hist.group(driven, dtype=np.int64, fill=0)
    seen = hist.group({s.name: (s.n_dofs,) for s in driven_shells})
    hist.check_fits(extra_row_bytes=16)  # the log's two lists: a pointer per tick each

    hand = ShellHand(robot, hand_inputs(spec.inputs, scenario.recordings))
    q = scenario.q0.copy()
    hand.reset(q)
    readings = hand.readings
    model = robot.model
    state = RobotState(robot)  # the psi Jacobians: its own kinematics, not the hand's
    wall0 = time.perf_counter()
    for k in range(n):
        hist.reserve(k)
        t_prev = k * dt
        t_k = dt * (k + 1)
        cols["t"][k] = t_k
        before = dict(hand.clamps)
        hand.push(t_prev, t_k)  # eqs. 32/33: the hand moves the shells (frames at q)
        cols["q"][k] = q
        for s in driven:
            lin, ang = hand.deflection(s)
            deflection[s][k], rotation[s][k] = lin, ang
            force[s][k] = hand.spring_force(s)[0]
            seen[s][k] = readings[s]
        out = ctrl.step(q, readings, dt)
        qdot = out.qdot
        info = out.info
        cols["qdot"][k] = qdot
        # psi: velocity of each driven shell's point produced by qdot, against the hand's motion.
        state.update(q)
        for sh in driven_shells:
            jac = state.shell_jacobian(sh, "world")
            direction, push = hand.hand_direction(sh.name)
            velocity = jac[:3] @ qdot
            if sh is psi_shell:
                cols["speed"][k] = math.sqrt(float(velocity @ velocity))
            hand_moves[sh.name][k] = direction * push
            psi_all[sh.name][k] = psi_angle(velocity, direction, push, psi_def, min_speed)
            # rotation: the link's angular velocity against the axis the hand turns about
            axis = state.frame_pose(sh.frame_id).rotation[:, 2]
            turn = hand.hand_turn(sh.name)
            psi_rot[sh.name][k] = psi_angle(jac[3:] @ qdot, axis, turn, "line", min_speed)
        frames = hand.snapshot_frames()
        q = np.asarray(pin.integrate(model, q, qdot * dt))
        hand.project(frames, q)  # eq. 33: back onto the mechanism's feasible set
        for s in driven:
            clamps[s][k] = hand.clamps[s] - before[s]
        log.record(k, info)
        if progress is not None and ((k + 1) % 100 == 0 or k + 1 == n):
            progress(k + 1)
    wall = time.perf_counter() - wall0
    hist.trim(n)
    t = cols["t"]

    result = RunResult(
        method,
        t,
        cols["q"],
        q.copy(),
        cols["qdot"],
        psi_all[psi_shell.name],
        cols["speed"],
        deflection,
        rotation,
        force,
        clamps,
        cols["limit_active"],
        cols["n_active"],
        cols["fallback"],
        cols["solve_time"],
        log.solvers,
        psi_by_shell=psi_all,
        psi_rotation_by_shell=psi_rot,
        hand_move=hand_moves[psi_shell.name],
        hand_move_by_shell=hand_moves,
        active_limits=log.active_names,
        readings=seen,
        wall_time=wall,
    )
    result.limit_counts, result.status_counts = log.limit_counts, log.status_counts
    result.summary = summarize(
        result,
        robot.velocity_limit,
        float(spec.psi.moving_fraction),
        _first_stroke(scenario, t),
        ranges={s: robot.shell(s).range_translation for s in driven},
        headline=psi_shell.name,
    )
    result.summary["label"] = method_label(method, _label(scenario, method), cfg.solver)
    result.summary["solver"] = cfg.solver
    result.summary["wall_time_s"] = wall
    result.summary["psi_definition"] = psi_def
    result.summary["psi_shell"] = psi_shell.name
    by_shell = {s: np.degrees(v[np.isfinite(v)]) for s, v in psi_all.items()}
    result.summary["max_psi_by_shell_deg"] = {
        s: float(v.max()) if v.size else None for s, v in by_shell.items()
    }
    result.summary["mean_psi_by_shell_deg"] = {
        s: float(v.mean()) if v.size else None for s, v in by_shell.items()
    }
    rot = np.degrees(psi_rot[psi_shell.name])
    rot = rot[np.isfinite(rot)]
    result.summary["max_psi_rotation_deg"] = float(rot.max()) if rot.size else None
    result.summary["mean_psi_rotation_deg"] = float(rot.mean()) if rot.size else None
    for key, value in result.summary.items():
        if isinstance(value, float) and not math.isfinite(value):
            result.summary[key] = None  # JSON has no NaN: undefined statistics are null
    return result


def _first_stroke(scenario: Scenario, t: Array) -> NDArray[np.bool_] | None:
    """Ticks of the psi shell's first stroke, ``start < t <= start + 1 / (4 f)``."""
    for inp in scenario.spec.inputs:
        harmonic = inp.type == "harmonic" and bool(inp.amplitude) and bool(inp.frequency)
        if inp.shell == scenario.psi_shell and harmonic and inp.frequency is not None:
            end = inp.start + 0.25 / inp.frequency
            return (t > inp.start) & (t <= end + 1e-12)
    return None


def _label(scenario: Scenario, method: str) -> str:
    for m in scenario.spec.methods:
        if m.name == method:
            return m.label or m.name
    return method


def compare(
    scenario: Scenario,
    methods: Sequence[str] | None = None,
    *,
    progress: Callable[[str, int], None] | None = None,
) -> dict[str, RunResult]:
    """Run every listed method (default: all the scenario's) on the same input."""
    names = list(methods) if methods is not None else scenario.methods
    results: dict[str, RunResult] = {}
    for name in names:
        cb = None if progress is None else (lambda k, _n=name: progress(_n, k))
        results[name] = run_method(scenario, name, progress=cb)
    return results
