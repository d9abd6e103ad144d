"""The measurement cases of issue 10 beyond the Table 3 trajectories (docs/guidance.md).

* :func:`near_deadband_jitter`: the two-shell case with one shell resting near its deadband:
  the link-3 shell guided as in Table 3 trajectory 1 (eqs. 30-33), while the link-5 reading
  hovers about its deadband (``deadband * (1 + hover sin(2 pi f t))`` along its y, plus
  optional white noise): ``jitter_rad_s`` of the command.
* :func:`deadband_slope`: ``|delta qdot| / |delta reading|`` for a reading moving by
  ``2 eps`` about ``deadband + offset``, at the deadband (offset 0) and across the ramp
  beyond it, with the other shell pushed (the case where a switching task jumps).
* :func:`axial_ratio`: the forearm shell of the 7-DOF URDF arm pushed across the forearm
  (one stroke): the shell point's motion along the forearm axis over its motion along the push.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

import shellguide as sg
from shellguide.sim.guidance_metrics import jitter
from shellguide.sim.trajectory import HandInput, ShellHand

Array = NDArray[np.float64]
ROOT = Path(__file__).resolve().parent.parent
PAPER_ROBOT = ROOT / "configs" / "robot_5dof.yaml"
URDF_ROBOT = ROOT / "tests" / "data" / "robot_iiwa7.yaml"
#: Table 3's initial configuration (docs/reproduction.md).
PAPER_Q0 = np.array([0.0, math.pi, 0.0, math.pi / 2, 0.0])
#: A generic, non-singular configuration of the paper's robot for the slope measurement.
SLOPE_Q = np.array([0.3, 2.6, 0.4, 1.2, 0.3])
#: The 7-DOF arm's configuration (elbow bent, forearm across the push).
URDF_Q0 = np.array([0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])

ControllerFactory = Callable[[sg.Robot], sg.Controller]


def near_deadband_jitter(
    make: ControllerFactory,
    *,
    seconds: float = 2.0,
    hover: float = 0.2,
    frequency: float = 7.0,
    noise: float = 0.0,
    dt: float = 1e-3,
    seed: int = 0,
) -> float:
    """``jitter_rad_s`` of the command with the link-5 shell resting near its deadband."""
    robot = sg.load_robot(PAPER_ROBOT)
    hand = ShellHand(robot, [HandInput("link3", (1.0, 0.0, 0.0), 0.1, 1.0)])
    q = PAPER_Q0.copy()
    hand.reset(q)
    ctrl = make(robot)
    deadband = robot.shell("link5").deadband_translation
    rng = np.random.default_rng(seed)
    n = round(seconds / dt)
    commands = np.empty((n, robot.nv))
    for k in range(n):
        t = (k + 1) * dt
        hand.push(k * dt, t)
        level = deadband * (1.0 + hover * math.sin(2.0 * math.pi * frequency * t))
        level += noise * deadband * float(rng.normal())
        readings = {"link3": hand.readings["link3"].copy(), "link5": np.array([0.0, level, 0.0])}
        qdot = ctrl.step(q, readings, dt).qdot
        commands[k] = qdot
        frames = hand.snapshot_frames()
        q = np.asarray(pin.integrate(robot.model, q, qdot * dt))
        hand.project(frames, q)
    return jitter(commands)


def deadband_slope(
    make: ControllerFactory,
    offsets: Sequence[float],
    *,
    q: Array = SLOPE_Q,
    eps: float = 1e-9,
    other: Sequence[float] = (0.01, 0.002, 0.0),
) -> list[float]:
    """``|qdot(r + eps) - qdot(r - eps)| / (2 eps)`` for the link-5 reading ``r = deadband +
    offset`` along its y, the link-3 shell pushed by ``other``; one value per offset (m).

    Each evaluation is the first tick of a fresh controller with a long ``dt``, so that the
    acceleration limits do not bind and the slope is the controller's own.
    """
    robot = sg.load_robot(PAPER_ROBOT)
    deadband = robot.shell("link5").deadband_translation
    slopes = []
    for offset in offsets:
        out = []
        for r in (deadband + offset - eps, deadband + offset + eps):
            ctrl = make(robot)
            readings = {"link3": np.array(other, dtype=float), "link5": np.array([0.0, r, 0.0])}
            out.append(ctrl.step(q, readings, 1.0).qdot)
        slopes.append(float(np.linalg.norm(out[1] - out[0]) / (2.0 * eps)))
    return slopes


def axial_ratio(
    make: ControllerFactory,
    *,
    amplitude: float = 0.15,
    frequency: float = 0.5,
    dt: float = 1e-3,
    robot: sg.Robot | None = None,
    q0: Array | None = None,
    shell: str = "forearm",
) -> tuple[float, float]:
    """``(along, axial)`` motion (m) of an arm's forearm shell point over one stroke
    (a quarter period) of a push across the forearm: ``along`` integrates the point's
    velocity along the hand's direction, ``axial`` the absolute velocity along the forearm
    axis. Default: the 7-DOF arm of ``tests/data/robot_iiwa7.yaml`` at :data:`URDF_Q0`."""
    robot = robot if robot is not None else sg.load_robot(URDF_ROBOT)
    hand = ShellHand(robot, [HandInput(shell, (1.0, 0.0, 0.0), amplitude, frequency)])
    q = (URDF_Q0 if q0 is None else q0).copy()
    hand.reset(q)
    ctrl = make(robot)
    shell_obj = robot.shell(shell)
    model = robot.model
    data = model.createData()
    along = axial = 0.0
    for k in range(round(0.25 / frequency / dt)):
        hand.push(k * dt, (k + 1) * dt)
        qdot = ctrl.step(q, hand.readings, dt).qdot
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        J = pin.getFrameJacobian(model, data, shell_obj.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        v = J @ qdot
        R = data.oMf[shell_obj.frame_id].rotation
        along += float(v @ R[:, 0]) * dt
        axial += abs(float(v @ R[:, 2])) * dt
        frames = hand.snapshot_frames()
        q = np.asarray(pin.integrate(model, q, qdot * dt))
        hand.project(frames, q)
    return along, axial
