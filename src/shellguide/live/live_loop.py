"""The fixed-rate live loop: read the driver, run ``Controller.step``, send the command.

Each tick ``k`` is scheduled at ``t0 + k / rate`` (:class:`~shellguide.runtime.scheduler.Schedule`,
which skips the deadlines of whole periods missed). It polls the driver for the newest fresh
state, decides whether it may drive (watchdogs, in this order: stop requested, state timeout,
halt requested by the robot, every reading stale), conditions the readings (low-pass filter,
singularity scaling), runs the controller, conditions the command (low-pass filter, clipped to
the controller's box of this tick), and sends it; a command not ready by the deadline is
replaced by a braking step (``overrun: brake``). Every braking step comes from
:func:`~shellguide.live.conditioning.brake_step`, and the controller is told the command that
was really sent, so its acceleration limits stay relative to what the robot got.
"""

from __future__ import annotations

import gc
import math
import sys
import time
from dataclasses import replace
from typing import Any, TextIO

import numpy as np

from shellguide.control import Controller, ControllerConfig
from shellguide.limits import PositionLimit
from shellguide.live import wire_protocol as proto
from shellguide.live.braking import Braking, controller_box
from shellguide.live.conditioning import LowPass, brake_step, braking_time, clip_to_box
from shellguide.live.csvlog import TickLog, log_tick
from shellguide.live.driver import Array, Driver, DriverState
from shellguide.live.events import Events, verdict
from shellguide.live.live_config import LiveSettings
from shellguide.live.readings import usable_readings
from shellguide.live.sequencing import restart_velocity
from shellguide.live.singularity import SingularityScaler
from shellguide.model.robot import Robot
from shellguide.runtime.scheduler import Schedule
from shellguide.runtime.signals import StopRequest
from shellguide.runtime.timing import reduce_timer_slack, set_scheduling

__all__ = ["BRAKE_FLAGS", "LiveLoop"]

#: COMMAND flag of each braking reason.
BRAKE_FLAGS = {
    "shutdown": proto.FLAG_SHUTDOWN,
    "state_timeout": proto.FLAG_STATE_TIMEOUT,
    "halt": proto.FLAG_HALT,
    "reading_timeout": proto.FLAG_STATE_TIMEOUT,
    "overrun": proto.FLAG_OVERRUN,
}


class LiveLoop:
    """One live run.

    Parameters
    ----------
    robot
        The robot.
    settings
        Loop, watchdog and conditioning settings.
    config
        Controller configuration (its ``input_timeout`` is not used: the loop applies
        ``settings.reading_timeout``).
    driver
        An opened driver.
    log
        Optional per-tick CSV log.
    out
        Where status lines and watchdog events are written.
    """

    def __init__(
        self,
        robot: Robot,
        settings: LiveSettings,
        config: ControllerConfig,
        driver: Driver,
        log: TickLog | None = None,
        out: TextIO | None = None,
    ) -> None:
        self.robot = robot
        self.settings = settings
        # Stale readings are judged here (the reading timeout): the controller gets None.
        self.ctrl = Controller(robot, config=replace(config, input_timeout=None))
        for lim in self.ctrl.limits.limits:
            if isinstance(lim, PositionLimit):  # the last command may act this long
                lim.hold_time = settings.stall_bound
        self.driver = driver
        driver.receive_budget = settings.receive_share * settings.period
        self.log = log
        self.out = out if out is not None else sys.stderr
        self.period = settings.period
        self.deadline = settings.deadline_s
        self.a_max = np.asarray(robot.acceleration_limit, dtype=np.float64)
        self.v_max = np.asarray(robot.velocity_limit, dtype=np.float64)
        self.shells = list(robot.shells)
        nv = robot.nv
        self.cmd: Array = np.zeros(nv)
        self.sent: Array = np.zeros(nv)
        self.schedule = Schedule(self.period, max_lag=self.period, spin=settings.spin)
        self.stats = self.schedule.stats
        self.overrun_brakes = 0  # ticks whose command was late and replaced by a braking step
        self.braking_ticks = 0
        self.notify = Events(self.out)
        self.events = self.notify.events  # watchdog transitions by reason
        self.max_step_ratio = 0.0  # max_j |dqdot_j| / (a_max_j dt) over the run: <= 1
        self.reading_filters = (
            None
            if settings.reading_cutoff is None
            else {
                n: LowPass(settings.reading_cutoff, self.period, s.n_dofs)
                for n, s in robot.shells.items()
            }
        )
        self.command_filter = (
            None
            if settings.command_cutoff is None
            else LowPass(settings.command_cutoff, self.period, nv)
        )
        self.scaler = (
            SingularityScaler(
                robot,
                settings.singularity_lower,
                settings.singularity_hard,
                settings.singularity_approach_only,
            )
            if settings.singularity == "scale"
            else None
        )
        self.last: DriverState | None = None
        self.braking = Braking(robot, self.ctrl, self.period)
        self.end_reason = "duration"
        self.scheduling_problems: list[str] = []

    # ------------------------------------------------------------------ the loop
    def run(self, duration: float | None, stop: StopRequest) -> dict[str, Any]:
        """Run until ``duration`` (s, None: until stopped), brake to rest, send the final zero.

        Returns the closing summary.
        """
        slack = reduce_timer_slack()
        self.scheduling_problems = set_scheduling(self.settings.fifo_priority, self.settings.cpus)
        for problem in self.scheduling_problems:
            print(f"live: warning: {problem}; running at normal priority", file=self.out)
        gc.collect()
        gc.freeze()
        gc_was_enabled = gc.isenabled()
        gc.disable()  # no collector pause inside a tick; gen-0 runs after status lines
        status_every = self.settings.status_interval
        stopping = False
        t0 = time.perf_counter()
        try:
            if not self._wait_for_robot(stop):
                self.end_reason = stop.signal or "stopped"
                return self.summary(0.0, slack)
            t0 = self.schedule.start()
            next_status = t0 + status_every if status_every > 0 else math.inf
            while True:
                t_sched = self.schedule.wait(self.driver.prefetch)
                if not stopping and (
                    stop.requested or (duration is not None and t_sched - t0 >= duration)
                ):
                    stopping = True
                    self.end_reason = stop.signal or "duration"
                    if stop.signal is not None:
                        print(f"live: {stop.signal}: braking to rest", file=self.out, flush=True)
                at_rest = self._tick(t_sched, t0, stopping, stop.forced)
                if stopping and at_rest:
                    break
                now = time.perf_counter()
                if now >= next_status:
                    status = f"{self.stats.status(now - t0)} braking={self.braking_ticks}"
                    print(f"live: {status}", file=self.out, flush=True)
                    self.notify.report()
                    self.notify.warn(self.stats.ticks, self._misses(), self._thresholds())
                    next_status = now + status_every
                    gc.collect(0)
            self._final(time.perf_counter())
            self.notify.report()
        except BaseException:
            self._emergency_stop()  # whatever went wrong: a braking ramp, then FINAL
            raise
        finally:
            if gc_was_enabled:
                gc.enable()
            gc.unfreeze()
        return self.summary(time.perf_counter() - t0, slack)

    def _wait_for_robot(self, stop: StopRequest) -> bool:
        """Poll every period until a first fresh state arrives (the run's clock starts
        then); ``False`` if a stop was requested first."""
        print(f"live: waiting for the robot on {self.driver.describe()}", file=self.out, flush=True)
        while not stop.requested:
            state = self.driver.poll(time.perf_counter())
            self._notices()
            if state is not None:
                self._accept(state, time.perf_counter())
                return True
            time.sleep(self.period)
        return False

    def _tick(self, t_sched: float, t0: float, stopping: bool, forced: bool) -> bool:
        """One tick; whether the command sent is at rest (all zeros)."""
        now = time.perf_counter()
        lateness = now - t_sched
        state = self.driver.poll(now)
        self._notices()
        if state is not None:
            self._accept(state, now)
        last = self.last
        self.braking.hold(self.sent, now)  # dead-reckoned q: the box assumes q is current
        reason = self._watchdog(now, last, stopping)
        readings: dict[str, tuple[float, ...] | None] = {}
        scales = [1.0] * len(self.shells)
        result = None
        if reason is None:
            assert last is not None
            timeout, filters = self.settings.reading_timeout, self.reading_filters
            if not usable_readings(now, last, timeout, filters, readings, self.notify.flag):
                reason = "reading_timeout"
            else:
                q = last.q if self.braking.q_est is None else self.braking.q_est
                if self.scaler is not None:
                    readings = self.scaler.scale(q, readings)
                    scales = [self.scaler.factors[n] for n in self.shells]
                result = self.ctrl.step(q, readings, self.period)
                candidate = result.qdot
                synced = True
                if self.command_filter is not None:
                    candidate = self.command_filter.update(candidate).copy()
                    lower, upper = controller_box(self.ctrl)
                    clip_to_box(candidate, lower, upper)
                    synced = False
                late = time.perf_counter() - t_sched > self.deadline
                if late and self.settings.overrun == "brake":
                    reason = "overrun"
                    self.overrun_brakes += 1
                else:
                    self._set_command(candidate, synced)
        if reason is not None:
            if forced:
                self.cmd[:] = 0.0
            else:
                self.braking.step(self.cmd, self.sent)
            self.ctrl.reset(self.cmd)
            if self.command_filter is not None:
                self.command_filter.reset(self.cmd)
            self.braking_ticks += 1
        flags = 0 if reason is None else proto.FLAG_BRAKING | BRAKE_FLAGS[reason]
        self._event(reason)
        ack = 0 if last is None else last.seq
        if not forced:
            step = np.max(np.abs(self.cmd - self.sent) / (self.a_max * self.period))
            self.max_step_ratio = max(self.max_step_ratio, float(step))
        self.braking.hold(self.sent, time.perf_counter())  # the old command until now
        self.sent[:] = self.cmd
        self.driver.send(self.cmd, flags, ack, now)
        t_sent = time.perf_counter()
        self.schedule.done(t_sched, now, t_sent, self.deadline)
        if self.log is not None:
            age = math.nan if last is None else now - last.received
            live = (lateness, t_sent - now, flags)
            cmd = self.cmd.tolist()
            log_tick(self.log, cmd, now - t0, age, last, readings, result, reason, live, scales)
            self.log.maybe_flush(t_sent)
        return not self.cmd.any()

    # ------------------------------------------------------------------ pieces
    def _watchdog(self, now: float, last: DriverState | None, stopping: bool) -> str | None:
        if stopping:
            return "shutdown"
        if last is None or now - last.received > self.settings.state_timeout:
            return "state_timeout"
        if last.halt:
            return "halt"
        return None

    def _accept(self, state: DriverState, now: float) -> None:
        """A fresh state: flag a measured overspeed; on a resync restart from its measured
        velocity clipped into this tick's box."""
        if not bool(np.all(np.abs(state.qdot) <= self.v_max)):
            j = int(np.argmax(np.abs(state.qdot) / self.v_max))
            self.notify.flag(
                "measured_overspeed",
                f"the robot measures {state.qdot[j]:.6g} on joint {self.robot.joint_names[j]}, "
                f"beyond its velocity limit {self.v_max[j]:g} (commands stay within it)",
            )
        restart = restart_velocity(self.last, state, self.robot.nv)
        self.last = state
        self.braking.restart(state, now)
        if restart is not None:
            self._resync(restart, state.q)

    def _resync(self, measured: Array, q: Array) -> None:
        """The sender (re)started: controller, braking and filter restart from ``measured``
        clipped into the box at ``q`` (velocity and position limits; a measured velocity
        beyond them is not trusted: 1e308 would take 1e305 s to brake)."""
        finite = np.nan_to_num(measured, nan=0.0, posinf=0.0, neginf=0.0)
        qdot = np.clip(finite, -self.v_max, self.v_max)
        for lim in self.ctrl.limits.limits:  # no acceleration limit: the robot moves so
            if isinstance(lim, PositionLimit):
                lim.compute_bounds(q, qdot, self.period)
                clip_to_box(qdot, lim.lower, lim.upper)
        self.ctrl.reset(qdot)
        self.cmd[:] = qdot
        self.sent[:] = qdot
        if self.command_filter is not None:
            self.command_filter.reset(qdot)

    def _set_command(self, candidate: Array, synced: bool) -> None:
        self.cmd[:] = candidate
        if not synced:
            self.ctrl.reset(self.cmd)

    def _event(self, reason: str | None) -> None:
        """Count watchdog transitions; the first of each kind is printed at once."""
        previous = self.notify.reason
        resumed = self.notify.transition(reason) and reason is None
        if resumed and self.reading_filters is not None and previous != "overrun":
            for f in self.reading_filters.values():
                f.reset()  # resume from zero: the filtered reading ramps up

    def _notices(self) -> None:
        for line in self.driver.notices():
            self.notify.say(line)

    def _final(self, now: float) -> None:
        """The last command: zero, FINAL; then the log is flushed."""
        self.cmd[:] = 0.0
        ack = 0 if self.last is None else self.last.seq
        self.driver.send(
            self.cmd, proto.FLAG_FINAL | proto.FLAG_SHUTDOWN | proto.FLAG_BRAKING, ack, now
        )
        if self.log is not None:
            self.log.flush(now)

    def _emergency_stop(self) -> None:
        """After an error inside the loop: brake to rest at the loop's rate (braking steps
        only, no controller), then the FINAL zero to the peer being served."""
        ack = 0 if self.last is None else self.last.seq
        flags = proto.FLAG_BRAKING | proto.FLAG_SHUTDOWN
        t = time.perf_counter()
        for _ in range(1 + int(braking_time(self.sent, self.a_max, self.period) / self.period)):
            if brake_step(self.sent, self.a_max, self.period, self.sent, self.v_max):
                break
            self.driver.send(self.sent, flags, ack, t)
            t += self.period
            time.sleep(max(0.0, t - time.perf_counter()))
        self.sent[:] = 0.0
        self.driver.send(self.sent, flags | proto.FLAG_FINAL, ack, time.perf_counter())

    def summary(self, elapsed: float, slack: bool) -> dict[str, Any]:
        """The closing summary (also printed by the command)."""
        return {
            "driver": self.driver.describe(),
            "rate_hz": self.settings.rate,
            "elapsed_s": elapsed,
            "end": self.end_reason,
            "timer_slack_1ns": slack,
            "fifo_priority": self.settings.fifo_priority,
            "cpus": self.settings.cpus,
            "scheduling_problems": self.scheduling_problems,
            **self.stats.summary(),
            "overrun_brakes": self.overrun_brakes,
            "braking_ticks": self.braking_ticks,
            "watchdog_events": dict(self.events),
            "braking_by_reason": dict(self.notify.braking),
            "flags": dict(self.notify.flags),
            "max_command_step_ratio": self.max_step_ratio,
            "stall_bound_s": self.settings.stall_bound,
            "driver_counters": dict(self.driver.counters),
            "verdict": verdict(
                self.stats.ticks, self._misses(), self.notify.braking, self._thresholds()
            ),
        }

    def _misses(self) -> float:
        return self.stats.miss_fraction()

    def _thresholds(self) -> tuple[float, float]:
        return (self.settings.max_miss_fraction, self.settings.max_braking_fraction)
