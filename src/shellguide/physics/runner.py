"""The physics control loop: MuJoCo at ``physics.timestep``, the controller every ``dt``.

Each control tick (``dt``, the scenario's):

1. the encoders read every shell's passive joints (``physics.encoders``: noise, quantisation)
   and the joint encoders read ``q``;
2. ``Controller.step(q, readings, dt)`` (any strategy of the task API, unchanged) gives
   ``qdot``, which becomes the velocity servos' set-point for the whole tick;
3. MuJoCo advances ``dt / timestep`` steps; before each, every hand's reference moves along
   its path and its spring-damper wrench is applied to its sleeve (:mod:`.hand`).

A NaN in MuJoCo's state, MuJoCo's bad-acceleration warning or a joint faster than
``physics.divergence_speed`` stops the run: the result keeps the ticks before, and its summary
says ``diverged`` with the reason (a comparison keeps the other methods' results).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.control import Controller
from shellguide.paths import HandPath, HarmonicPath, world_path
from shellguide.physics.energy import EnergyLedger
from shellguide.physics.hand import Hand
from shellguide.physics.metrics import kinematic_summary, physics_summary
from shellguide.physics.model import PhysicsModel, build_model
from shellguide.physics.stops import ShellStops
from shellguide.physics.validate import check_physics
from shellguide.robot import Robot
from shellguide.scenario import Scenario
from shellguide.sim.history import History
from shellguide.sim.metrics import psi as psi_angle
from shellguide.sim.runner import RunResult
from shellguide.sim.steplog import StepLog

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
    a run stopped early, else ``None``.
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


def _paths(scenario: Scenario, pm: PhysicsModel, data: mujoco.MjData) -> dict[str, HandPath]:
    spec = scenario.spec
    out: dict[str, HandPath] = {}
    for inp in spec.inputs:
        out[inp.shell] = HarmonicPath(
            inp.direction if inp.direction is not None else [1.0, 0.0, 0.0],  # rotation only
            inp.amplitude or 0.0,
            inp.frequency or 0.0,
            inp.start,
            inp.rotation_amplitude,
            inp.rotation_frequency,
            inp.hold_rotation,
        )
    for shell, p in spec.physics.paths.items():
        out[shell] = world_path(p, data.xpos[pm.shells[shell].body].copy())
    return out


def _read(value: float, noise: float, step: float, rng: np.random.Generator) -> float:
    if noise > 0.0:
        value += noise * float(rng.standard_normal())
    if step > 0.0:
        value = step * round(value / step)
    return value


def run_physics(
    scenario: Scenario,
    method: str,
    *,
    controller: Controller | None = None,
    progress: Callable[[int], None] | None = None,
    frames: int | None = None,
) -> PhysicsRunResult:
    """Simulate the scenario with one method in MuJoCo.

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
    """
    check_physics(scenario)
    spec, phys = scenario.spec, scenario.spec.physics
    robot = scenario.robot
    cfg = scenario.method(method)
    ctrl = controller if controller is not None else Controller(robot, config=cfg)
    ctrl.reset()
    driven = sorted({i.shell for i in spec.inputs} | set(phys.paths), key=list(robot.shells).index)
    pm = build_model(robot, phys, driven)
    m = pm.model
    d = mujoco.MjData(m)
    d.qpos[pm.qpos] = scenario.q0
    mujoco.mj_forward(m, d)
    paths = _paths(scenario, pm, d)
    hands = [Hand(m, pm.shells[s], pm.hands[s], paths[s], phys.hand) for s in driven]
    for hand in hands:
        hand.reset(d)
    ledger = EnergyLedger()
    ledger.bind(m, d)

    dt, h = float(spec.dt), float(phys.timestep)
    n_sub = round(dt / h)
    n = scenario.n_ticks
    nq, nv = robot.nq, robot.nv
    psi_shell = robot.shell(scenario.psi_shell)
    psi_index = driven.index(psi_shell.name)
    driven_shells = [robot.shell(s) for s in driven]
    psi_def, min_speed = spec.psi.definition, float(spec.psi.min_speed)
    enc = phys.encoders
    rng = np.random.default_rng(enc.seed)
    mechs = list(pm.shells.values())
    readings = {s.shell.name: np.zeros(len(s.qpos)) for s in mechs}
    kv, limit = pm.kv, pm.force_limit
    implicit = phys.integrator == "implicitfast"
    pdata = robot.model.createData()
    n_frames = phys.render.frames if frames is None else frames
    frame_ticks = (
        set(np.linspace(0, n - 1, n_frames).round().astype(int).tolist()) if n_frames else set()
    )

    hist = History(n)  # grows with the ticks simulated (shellguide.sim.history)
    cols = hist.column("t")
    hist.column("q", (nq,))
    hist.column("qdot", (nv,))
    hist.column("qvel", (nv,))
    hist.column("psi_measured")
    hist.column("speed")
    hist.column("power", fill=0)
    log = StepLog(hist)  # limit_active, n_active, fallback, solve_time
    psi_all = hist.group(driven)
    deflection = hist.group(driven)
    rotation = hist.group(driven)
    spring = hist.group(driven)
    clamps = hist.group(driven, dtype=np.int64, fill=0)
    force = hist.group(driven, fill=0)
    torque = hist.group(driven, fill=0)
    stop_share = hist.group((s.shell.name for s in mechs), fill=0)
    read_hist = hist.group({s.shell.name: (len(s.qpos),) for s in mechs}, fill=0)
    hist.check_fits(extra_row_bytes=16)  # the log's two lists: a pointer per tick each
    frames_out: list[tuple[int, Array, Array, Array]] = []
    qfrc_hand = np.zeros(m.nv)
    qfrc_stop = np.zeros(m.nv)
    v_prev, dv = np.zeros(m.nv), np.zeros(m.nv)
    motion = np.zeros((len(hands), 3))
    stops = {s.shell.name: ShellStops(s, h) for s in mechs}
    servo_force = np.zeros(nv)
    bad_acc = int(mujoco.mjtWarning.mjWARN_BADQACC)
    diverged: str | None = None
    done = n
    wall0 = time.perf_counter()
    for k in range(n):
        hist.reserve(k)
        t_k = dt * (k + 1)
        cols["t"][k] = t_k
        q = d.qpos[pm.qpos].copy()
        for mech in mechs:
            r = readings[mech.shell.name]
            for i, adr in enumerate(mech.qpos):
                tr = bool(mech.translation[i])
                r[i] = _read(
                    float(d.qpos[adr]),
                    enc.noise_translation if tr else enc.noise_rotation,
                    enc.resolution_translation if tr else enc.resolution_rotation,
                    rng,
                )
        cols["q"][k] = q
        for name, r in readings.items():
            read_hist[name][k] = r
        for s in driven:
            mech = pm.shells[s]
            x = d.qpos[mech.qpos]
            lin = float(np.linalg.norm(x[mech.translation]))
            deflection[s][k] = lin
            rot = x[~mech.translation]
            rotation[s][k] = float(rot[0]) if rot.size else 0.0
            spring[s][k] = mech.shell.stiffness_translation * lin
        out = ctrl.step(q, readings, dt)
        qdot = out.qdot
        info = out.info
        cols["qdot"][k] = qdot
        d.ctrl[:] = qdot
        motion[:] = 0.0  # each hand's own path motion over the tick (no projections)
        for _ in range(n_sub):
            mujoco.mj_step1(m, d)
            qfrc_hand[:] = 0.0
            for j, hand in enumerate(hands):
                hand.advance(d, d.time + h)
                hand.apply(d, qfrc_hand)
                force[driven[j]][k] += float(np.linalg.norm(hand.force))
                torque[driven[j]][k] += float(np.linalg.norm(hand.torque))
                ledger.person += h * hand.power()
                motion[j] += h * hand.velocity
                ledger.arm_damped += h * hand.dissipation()
            qfrc_stop[:] = 0.0
            for name, stop in stops.items():
                if stop.apply(d.qpos, d.qvel, qfrc_stop):
                    stop_share[name][k] += 1.0
            np.add(qfrc_hand, qfrc_stop, out=d.qfrc_applied)
            v_prev[:] = d.qvel
            mujoco.mj_step2(m, d)
            v = d.qvel
            if implicit:
                servo_force[:] = kv * (qdot - v[pm.dof])
                sat = np.abs(d.actuator_force) >= limit * (1.0 - 1e-12)
                servo_force[sat] = d.actuator_force[sat]
            else:
                servo_force[:] = d.actuator_force
            ledger.step(h, v, qfrc_hand, qfrc_stop, servo_force, pm.dof, d.qfrc_constraint)
            cols["power"][k] += float(qfrc_hand @ v)
            np.subtract(v, v_prev, out=dv)
            ledger.integrator_loss(
                m, d, dv, h, sum(st.discrete_term(v, h) for st in stops.values())
            )
        cols["power"][k] /= n_sub
        for s in driven:
            force[s][k] /= n_sub
            torque[s][k] /= n_sub
            clamps[s][k] = int(stop_share[s][k])
        for s in stop_share:
            stop_share[s][k] /= n_sub
        cols["qvel"][k] = d.qvel[pm.dof]
        pin.computeJointJacobians(robot.model, pdata, q)
        for j, sh in enumerate(driven_shells):
            jac = pin.getFrameJacobian(robot.model, pdata, sh.frame_id, pin.LOCAL_WORLD_ALIGNED)
            push = float(np.linalg.norm(motion[j]))
            direction = motion[j] / push if push > 0 else motion[j]
            vel = jac[:3] @ qdot
            psi_all[sh.name][k] = psi_angle(vel, direction, push, psi_def, min_speed)
            if j == psi_index:
                cols["speed"][k] = float(np.linalg.norm(vel))
                measured = jac[:3] @ cols["qvel"][k]
                cols["psi_measured"][k] = psi_angle(measured, direction, push, psi_def, min_speed)
        log.record(k, info)
        if k in frame_ticks:
            frames_out.append((k, d.qpos.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()))
        diverged = _divergence(d, bad_acc, float(phys.divergence_speed), t_k)
        if diverged is not None:
            done = k + 1
            break
        if progress is not None and ((k + 1) % 100 == 0 or k + 1 == n):
            progress(k + 1)
    wall = time.perf_counter() - wall0
    if diverged is None:
        ledger.finish(m, d, sum(hand.stored(d) for hand in hands))
    if progress is not None and done < n:
        progress(n)

    hist.trim(done)
    result = PhysicsRunResult(
        method=method,
        t=cols["t"],
        q=cols["q"],
        q_final=d.qpos[pm.qpos].copy(),
        qdot=cols["qdot"],
        psi=psi_all[psi_shell.name],
        speed=cols["speed"],
        deflection=deflection,
        rotation=rotation,
        spring_force=spring,
        clamps=clamps,
        limit_active=cols["limit_active"],
        n_active_limits=cols["n_active"],
        fallback=cols["fallback"],
        solve_time=cols["solve_time"],
        solver=log.solvers,
        psi_by_shell=psi_all,
        active_limits=log.active_names,
        wall_time=wall,
        qvel=cols["qvel"],
        psi_measured=cols["psi_measured"],
        hand_force=force,
        hand_torque=torque,
        person_power=cols["power"],
        stop_share=stop_share,
        readings=read_hist,
        energy=ledger,
        frames=frames_out,
        physics_model=pm,
        diverged=diverged,
    )
    result.extra = _columns(robot, result)
    result.summary = kinematic_summary(scenario, result, log.limit_counts, log.status_counts)
    result.summary.update(physics_summary(scenario, result))
    _json_safe(result.summary)
    return result


def _columns(robot: Robot, r: PhysicsRunResult) -> dict[str, Array]:
    """The physics series as CSV columns."""
    cols: dict[str, Array] = {f"qvel_{j}": r.qvel[:, i] for i, j in enumerate(robot.joint_names)}
    for s, v in r.readings.items():
        for i, dof in enumerate(robot.shell(s).dofs):
            cols[f"reading_{s}_{dof}"] = v[:, i]
    cols["psi_measured_deg"] = np.degrees(r.psi_measured)
    for s in r.hand_force:
        cols[f"hand_force_{s}"] = r.hand_force[s]
        cols[f"hand_torque_{s}"] = r.hand_torque[s]
    cols["person_power"] = r.person_power
    for s, v in r.stop_share.items():
        cols[f"stop_share_{s}"] = v
    return cols


def _divergence(d: mujoco.MjData, bad_acc: int, max_speed: float, t: float) -> str | None:
    """Why the state is no longer usable, or ``None``."""
    if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
        return f"NaN in MuJoCo's state at t = {t:.4f} s"
    if d.warning[bad_acc].number > 0:
        return f"MuJoCo reported an unstable acceleration (mjWARN_BADQACC) at t = {t:.4f} s"
    fastest = float(np.max(np.abs(d.qvel)))
    if fastest > max_speed:
        return (
            f"a joint reached {fastest:.3g} (rad/s or m/s) > divergence_speed {max_speed:g} "
            f"at t = {t:.4f} s"
        )
    return None


def _json_safe(summary: dict[str, Any]) -> None:
    for key, value in summary.items():
        if isinstance(value, float) and not math.isfinite(value):
            summary[key] = None  # JSON has no NaN
