"""The loop's braking step: proportional braking, kept inside the position limits.

:func:`~shellguide.live.conditioning.brake_step` slows every joint by one common factor, the
joint that needs longest to stop at its acceleration limit. The others then decelerate less
than they could, and one close to a position limit may need more: on a robot with position
limits the step is clipped to the controller's box (acceleration, velocity, position) at the
dead-reckoned configuration, the last state's ``q`` advanced by the commands sent since (each
held from when it was sent, over the time that really passed). The box's position bound is
itself a braking bound within the acceleration limits, so the clipped step stays inside every
limit; for the same reason the loop gives the controller that configuration on every tick.
"""

from __future__ import annotations

import numpy as np

from shellguide.control import Controller
from shellguide.live.conditioning import brake_step, clip_to_box
from shellguide.live.driver import Array, DriverState
from shellguide.model.kinematics import integrate
from shellguide.model.robot import Robot

__all__ = ["Braking", "controller_box"]


def controller_box(
    ctrl: Controller, q: Array | None = None, prev: Array | None = None, dt: float = 0.0
) -> tuple[Array, Array]:
    """The controller's velocity box (acceleration, velocity, position): of its last tick, or
    recomputed at ``q`` after the command ``prev`` for a tick of ``dt``."""
    if q is not None and prev is not None:
        ctrl.limits.compute(q, prev, dt)
    return ctrl.limits.lower, ctrl.limits.upper


class Braking:
    """Braking steps for one robot and controller at a fixed period.

    Parameters
    ----------
    robot, ctrl
        The robot and the loop's controller (whose limit box is reused).
    period
        Tick period (s).
    """

    def __init__(self, robot: Robot, ctrl: Controller, period: float) -> None:
        self.robot = robot
        self.ctrl = ctrl
        self.period = period
        self.a_max = np.asarray(robot.acceleration_limit, dtype=np.float64)
        self.v_max = np.asarray(robot.velocity_limit, dtype=np.float64)
        #: Dead-reckoned configuration (robots with position limits only).
        self.q_est: Array | None = None
        #: When (loop clock) ``q_est`` is the robot's configuration.
        self.t_est = 0.0

    def step(self, cmd: Array, sent: Array) -> bool:
        """Replace ``cmd`` (the previous command, ``sent``) by one braking step; at rest?"""
        rest = brake_step(sent, self.a_max, self.period, cmd, self.v_max)
        if self.q_est is not None:
            lower, upper = controller_box(self.ctrl, self.q_est, sent, self.period)
            clip_to_box(cmd, lower, upper)
            rest = not cmd.any()
        return rest

    def restart(self, state: DriverState, now: float) -> None:
        """A fresh state, polled at ``now``: the estimate restarts from its ``q`` (its age
        before the poll, at most the busy-wait, is neglected)."""
        if self.robot.has_position_limits:
            self.q_est = state.q.copy()
            self.t_est = now

    def hold(self, sent: Array, until: float) -> None:
        """Advance the estimate to ``until`` (loop clock) under ``sent``, the command in
        effect since the estimate's time: a late or skipped tick is reckoned over the time
        that really passed, not one period."""
        if self.q_est is None:
            return
        elapsed = until - self.t_est
        if elapsed > 0.0:
            self.q_est = integrate(self.robot.model, self.q_est, sent, elapsed)
            self.t_est = until
