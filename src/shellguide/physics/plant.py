"""The MuJoCo plant: the scenario's physics model behind the :class:`~shellguide.sim.plant.Plant`
protocol (docs/physics.md).

:meth:`PhysicsPlant.sense` reads every shell's passive joints through the encoders
(``physics.encoders``: noise, quantisation) and the joint encoders ``q``;
:meth:`PhysicsPlant.advance` makes the command the velocity servos' set-point and runs
``dt / timestep`` MuJoCo steps; before each, every hand's reference moves along its path and
its spring-damper wrench is applied to its sleeve (:mod:`.hand`), and the shells' stops act
(:mod:`.stops`). The energy ledger (:mod:`.energy`) is kept step by step.

A NaN in MuJoCo's state, MuJoCo's bad-acceleration warning or a joint faster than
``physics.divergence_speed`` ends the run (``TickMotion.stop`` says why).

With a collision model (:func:`shellguide.sim.clearance.scenario_collision`, the controller's)
contacts are on for its pairs (:mod:`.contacts`) and each tick reports the most contacts any of
its MuJoCo steps had between the robot and an obstacle, and between two robot links.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.hand.inputs import LinePath
from shellguide.hand.paths import HandPath, world_path
from shellguide.physics.contacts import ContactCounter
from shellguide.physics.energy import EnergyLedger
from shellguide.physics.hand import Hand
from shellguide.physics.model import PhysicsModel, ShellMechanism, build_model
from shellguide.physics.stops import ShellStops
from shellguide.physics.validate import check_physics
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.plant import HandMotion, Sensed, TickMotion, driven_shells

__all__ = ["PhysicsMotion", "PhysicsPlant", "encoder_reading", "hand_paths"]

Array = NDArray[np.float64]


def hand_paths(scenario: Scenario, pm: PhysicsModel, data: mujoco.MjData) -> dict[str, HandPath]:
    """Each driven shell's hand path: the scenario's input, the same
    :class:`~shellguide.hand.inputs.LinePath` the kinematic hand follows (harmonic, eq. 30; ramp;
    step; recorded), or its ``physics.paths`` world path, which replaces it."""
    spec = scenario.spec
    out: dict[str, HandPath] = {}
    for i, inp in enumerate(spec.inputs):
        out[inp.shell] = LinePath.from_fields(inp, scenario.recordings.get(i))
    for shell, p in spec.physics.paths.items():
        out[shell] = world_path(p, data.xpos[pm.shells[shell].body].copy())
    return out


def encoder_reading(value: float, noise: float, step: float, rng: np.random.Generator) -> float:
    """What an encoder reads of ``value``: Gaussian ``noise`` (std), then quantised by ``step``."""
    if noise > 0.0:
        value += noise * float(rng.standard_normal())
    if step > 0.0:
        value = step * round(value / step)
    return value


@dataclass
class PhysicsMotion(TickMotion):
    """A tick of the physics plant: :class:`~shellguide.sim.plant.TickMotion` plus, per driven
    shell, the mean magnitude of the hand's force (N) and torque (N m) over the tick, the mean
    power the hands deliver at the contact (W), per shell the share of the tick's physics
    steps at a stop, and (contacts on) the most robot-obstacle and robot-robot contacts in
    any of the tick's steps."""

    hand_force: dict[str, float] = field(default_factory=dict)
    hand_torque: dict[str, float] = field(default_factory=dict)
    power: float = 0.0
    stop_share: dict[str, float] = field(default_factory=dict)
    contacts_obstacle: int = 0
    contacts_self: int = 0


class PhysicsPlant:
    """The scenario's MuJoCo model as a :class:`~shellguide.sim.plant.Plant`.

    Parameters
    ----------
    scenario
        A scenario with a valid ``physics`` block (checked here).
    frames
        Snapshots ``(tick, qpos, mocap pos, mocap quat)`` to keep for rendering, spread over
        the scenario's ticks (:attr:`frames`).
    collision
        The geometry MuJoCo collides (:mod:`.contacts`); none: contacts off.
    """

    def __init__(
        self, scenario: Scenario, frames: int = 0, collision: CollisionModel | None = None
    ) -> None:
        check_physics(scenario)
        self.scenario = scenario
        self.robot = scenario.robot
        self.phys = scenario.spec.physics
        self.driven = driven_shells(scenario)
        self.pm = build_model(self.robot, self.phys, self.driven, collision)
        self.contacts = None if collision is None else ContactCounter(self.pm.model, collision)
        self.mechanisms: list[ShellMechanism] = list(self.pm.shells.values())
        self.reading_shells = {m.shell.name: len(m.qpos) for m in self.mechanisms}
        self.h = float(self.phys.timestep)
        n = scenario.n_ticks
        ticks = np.linspace(0, n - 1, frames).round().astype(int).tolist() if frames else []
        self._frame_ticks = set(ticks)
        self._bad_acc = int(mujoco.mjtWarning.mjWARN_BADQACC)
        nv = self.pm.model.nv
        self._qfrc_hand, self._qfrc_stop = np.zeros(nv), np.zeros(nv)
        self._v_prev, self._dv = np.zeros(nv), np.zeros(nv)
        self._servo_force = np.zeros(self.robot.nv)
        self.reset()

    def reset(self) -> None:
        """At ``q0`` and rest, the hands at their paths' start, the ledger and clock at zero."""
        pm = self.pm
        self.data = d = mujoco.MjData(pm.model)
        d.qpos[pm.qpos] = self.scenario.q0
        mujoco.mj_forward(pm.model, d)
        paths = hand_paths(self.scenario, pm, d)
        self.hands = [
            Hand(pm.model, pm.shells[s], pm.hands[s], paths[s], self.phys.hand) for s in self.driven
        ]
        for hand in self.hands:
            hand.reset(d)
        self.ledger = EnergyLedger()
        self.ledger.bind(pm.model, d)
        self.stops = {m.shell.name: ShellStops(m, self.h) for m in self.mechanisms}
        self.rng = np.random.default_rng(self.phys.encoders.seed)
        self.frames: list[tuple[int, Array, Array, Array]] = []
        self.ticks = 0

    @property
    def q(self) -> Array:
        """The robot's joint positions."""
        return np.array(self.data.qpos[self.pm.qpos], dtype=np.float64)

    @property
    def time(self) -> float:
        """MuJoCo's clock (s)."""
        return float(self.data.time)

    def skip(self, t: float) -> None:
        """Set the clock to ``t`` without integrating (a stalled real-time caller catches up)."""
        self.data.time = t

    def sense(self, t: float) -> Sensed:
        """Encoder readings of every shell and ``q`` now (``t``: the plant's own clock)."""
        d, enc, rng = self.data, self.phys.encoders, self.rng
        readings = {}
        for mech in self.mechanisms:
            r = np.zeros(len(mech.qpos))
            for i, adr in enumerate(mech.qpos):
                tr = bool(mech.translation[i])
                r[i] = encoder_reading(
                    float(d.qpos[adr]),
                    enc.noise_translation if tr else enc.noise_rotation,
                    enc.resolution_translation if tr else enc.resolution_rotation,
                    rng,
                )
            readings[mech.shell.name] = r
        sensed = Sensed(self.q, readings, np.asarray(d.qvel[self.pm.dof]).copy())
        for s in self.driven:
            mech = self.pm.shells[s]
            x = d.qpos[mech.qpos]
            lin = float(np.linalg.norm(x[mech.translation]))
            rot = x[~mech.translation]
            sensed.deflection[s] = lin
            sensed.rotation[s] = float(rot[0]) if rot.size else 0.0
            sensed.spring_force[s] = mech.shell.stiffness_translation * lin
        return sensed

    def advance(self, qdot: Array, dt: float) -> PhysicsMotion:
        """The servos track ``qdot`` for ``round(dt / timestep)`` MuJoCo steps."""
        d, n_sub = self.data, round(dt / self.h)
        d.ctrl[:] = qdot
        tick = PhysicsMotion({}, {})
        tick.hand_force = dict.fromkeys(self.driven, 0.0)
        tick.hand_torque = dict.fromkeys(self.driven, 0.0)
        tick.stop_share = dict.fromkeys(self.stops, 0.0)
        motion = np.zeros((len(self.hands), 3))  # each hand's own path motion (no projection)
        for _ in range(n_sub):
            self._substep(qdot, tick, motion)
        per_step = max(n_sub, 1)  # a real-time caller may ask for less than a step
        tick.power /= per_step
        for j, s in enumerate(self.driven):
            tick.hand_force[s] /= per_step
            tick.hand_torque[s] /= per_step
            tick.clamps[s] = int(tick.stop_share[s])
            push = float(np.linalg.norm(motion[j]))
            tick.hand[s] = HandMotion(motion[j] / push if push > 0 else motion[j], push)
        for s in tick.stop_share:
            tick.stop_share[s] /= per_step
        tick.qvel = np.asarray(d.qvel[self.pm.dof]).copy()
        if self.ticks in self._frame_ticks:
            self.frames.append((self.ticks, d.qpos.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()))
        self.ticks += 1
        tick.stop = self._divergence()
        return tick

    def _substep(self, qdot: Array, tick: PhysicsMotion, motion: Array) -> None:
        """One MuJoCo step: hands and stops apply their forces, the ledger books the step."""
        m, d, h, pm, ledger = self.pm.model, self.data, self.h, self.pm, self.ledger
        qfrc_hand, qfrc_stop = self._qfrc_hand, self._qfrc_stop
        mujoco.mj_step1(m, d)
        qfrc_hand[:] = 0.0
        for j, hand in enumerate(self.hands):
            hand.advance(d, d.time + h)
            hand.apply(d, qfrc_hand)
            tick.hand_force[self.driven[j]] += float(np.linalg.norm(hand.force))
            tick.hand_torque[self.driven[j]] += float(np.linalg.norm(hand.torque))
            ledger.person += h * hand.power()
            motion[j] += h * hand.velocity
            ledger.arm_damped += h * hand.dissipation()
        qfrc_stop[:] = 0.0
        for name, stop in self.stops.items():
            if stop.apply(d.qpos, d.qvel, qfrc_stop):
                tick.stop_share[name] += 1.0
        np.add(qfrc_hand, qfrc_stop, out=d.qfrc_applied)
        self._v_prev[:] = d.qvel
        mujoco.mj_step2(m, d)
        v, servo_force = d.qvel, self._servo_force
        if self.phys.integrator == "implicitfast":
            servo_force[:] = pm.kv * (qdot - v[pm.dof])
            sat = np.abs(d.actuator_force) >= pm.force_limit * (1.0 - 1e-12)
            servo_force[sat] = d.actuator_force[sat]
        else:
            servo_force[:] = d.actuator_force
        ledger.step(h, v, qfrc_hand, qfrc_stop, servo_force, pm.dof, d.qfrc_constraint)
        tick.power += float(qfrc_hand @ v)
        np.subtract(v, self._v_prev, out=self._dv)
        discrete = sum(st.discrete_term(v, h) for st in self.stops.values())
        ledger.integrator_loss(m, d, self._dv, h, discrete)
        if self.contacts is not None:
            world, own = self.contacts.count(d)
            tick.contacts_obstacle = max(tick.contacts_obstacle, world)
            tick.contacts_self = max(tick.contacts_self, own)

    def finish(self) -> None:
        """Close the energy ledger (the hands' stored energy at the end)."""
        d = self.data
        self.ledger.finish(self.pm.model, d, sum(hand.stored(d) for hand in self.hands))

    def _divergence(self) -> str | None:
        """Why the state is no longer usable, or ``None``."""
        d, t = self.data, self.data.time
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            return f"NaN in MuJoCo's state at t = {t:.4f} s"
        if d.warning[self._bad_acc].number > 0:
            return f"MuJoCo reported an unstable acceleration (mjWARN_BADQACC) at t = {t:.4f} s"
        fastest = float(np.max(np.abs(d.qvel)))
        max_speed = float(self.phys.divergence_speed)
        if fastest > max_speed:
            return (
                f"a joint reached {fastest:.3g} (rad/s or m/s) > divergence_speed {max_speed:g} "
                f"at t = {t:.4f} s"
            )
        return None
