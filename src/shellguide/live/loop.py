"""The fixed-rate live loop: read the driver, run ``Controller.step``, send the command.

Each tick ``k`` is scheduled at ``t0 + k / rate``. It polls the driver for the newest fresh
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
from shellguide.live import protocol as proto
from shellguide.live.braking import Braking, controller_box
from shellguide.live.conditioning import LowPass, clip_to_box
from shellguide.live.config import LiveSettings
from shellguide.live.csvlog import TickLog
from shellguide.live.driver import Array, Driver, DriverState
from shellguide.live.sequencing import restart_velocity
from shellguide.live.signals import StopRequest
from shellguide.live.singularity import SingularityScaler
from shellguide.live.stats import TickStats
from shellguide.live.timing import reduce_timer_slack, set_scheduling, wait_until
from shellguide.robot import Robot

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
        self.driver = driver
        self.log = log
        self.out = out if out is not None else sys.stderr
        self.period = settings.period
        self.deadline = settings.deadline_s
        self.a_max = np.asarray(robot.acceleration_limit, dtype=np.float64)
        self.shells = list(robot.shells)
        nv = robot.nv
        self.cmd: Array = np.zeros(nv)
        self.sent: Array = np.zeros(nv)
        self.stats = TickStats()
        self.events: dict[str, int] = {}
        self._unreported: dict[str, int] = {}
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
        self.reason: str | None = "state_timeout"  # nothing received yet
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
        period, spin = self.period, self.settings.spin
        status_every = self.settings.status_interval
        stopping = False
        try:
            if not self._wait_for_robot(stop):
                self.end_reason = stop.signal or "stopped"
                return self.summary(0.0, slack)
            t0 = time.perf_counter()
            next_status = t0 + status_every if status_every > 0 else math.inf
            k = 0
            while True:
                t_sched = t0 + k * period
                wait_until(t_sched, spin, self.driver.prefetch)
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
                    print(f"live: {self.stats.status(now - t0)}", file=self.out, flush=True)
                    self._report_events()
                    next_status = now + status_every
                    gc.collect(0)
                k += 1
                behind = time.perf_counter() - (t0 + k * period)
                if behind >= period:  # woke too late for whole periods: skip, never catch up
                    skip = int(behind // period)
                    k += skip
                    self.stats.skipped += skip
            self._final(time.perf_counter())
            self._report_events()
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
            if state is not None:
                self.last = state
                self.braking.restart(state, time.perf_counter())
                return True
            time.sleep(self.period)
        return False

    def _tick(self, t_sched: float, t0: float, stopping: bool, forced: bool) -> bool:
        """One tick; whether the command sent is at rest (all zeros)."""
        now = time.perf_counter()
        lateness = now - t_sched
        state = self.driver.poll(now)
        if state is not None:
            restart = restart_velocity(self.last, state, self.robot.nv)
            if restart is not None:
                self._resync(restart)
            self.last = state
            self.braking.restart(state, now)
        last = self.last
        self.braking.hold(self.sent, now)  # dead-reckoned q: the box assumes q is current
        reason = self._watchdog(now, last, stopping)
        readings: dict[str, tuple[float, ...] | None] = {}
        scales = [1.0] * len(self.shells)
        result = None
        if reason is None:
            assert last is not None
            if not self._readings(now, last, readings):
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
                    self.stats.overrun_brakes += 1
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
            self.stats.braking_ticks += 1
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
        self.stats.record(lateness, t_sent - now, t_sent - t_sched > self.deadline)
        if self.log is not None:
            self._log(
                now, now - t0, last, readings, result, reason, flags, lateness, t_sent - now, scales
            )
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

    def _readings(
        self, now: float, last: DriverState, out: dict[str, tuple[float, ...] | None]
    ) -> int:
        """Fill ``out`` with the (filtered) readings, ``None`` (no demand) for a stale one;
        the number of shells with a fresh, finite reading.

        A reading's age on the loop's clock is the state's age plus how much older than the
        state the reading was (sender's clock); a non-finite reading is passed on (the
        controller ignores that shell and flags it)."""
        filters = self.reading_filters
        timeout = self.settings.reading_timeout
        since = now - last.received
        usable = 0
        for name in self.shells:
            reading: tuple[float, ...] | None = last.readings[name]
            age = since + last.reading_age[name]
            if reading is None or not age <= timeout:  # nan (a bad stamp) is stale too
                out[name] = None
                if filters is not None:
                    filters[name].reset()
                continue
            finite = all(map(math.isfinite, reading))
            usable += finite
            if filters is not None:
                if finite:
                    reading = tuple(filters[name].update(np.asarray(reading)).tolist())
                else:
                    filters[name].reset()
            out[name] = reading
        return usable

    def _resync(self, qdot: Array) -> None:
        """The sender restarted: controller, braking and filter restart from ``qdot``."""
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
        if reason == self.reason:
            return
        if reason is None:
            if self.reading_filters is not None and self.reason != "overrun":
                for f in self.reading_filters.values():
                    f.reset()  # resume from zero: the filtered reading ramps up
        else:
            count = self.events.get(reason, 0) + 1
            self.events[reason] = count
            if count == 1 and reason != "shutdown":
                print(f"live: {reason}: braking (resumes on fresh input)", file=self.out)
            else:
                self._unreported[reason] = self._unreported.get(reason, 0) + 1
        self.reason = reason

    def _report_events(self) -> None:
        pending = {k: v for k, v in self._unreported.items() if k != "shutdown"}
        if pending:
            text = ", ".join(f"{k} x{v}" for k, v in sorted(pending.items()))
            print(f"live: braking events since the last status line: {text}", file=self.out)
        self._unreported.clear()

    def _final(self, now: float) -> None:
        """The last command: zero, FINAL; then the log is flushed."""
        self.cmd[:] = 0.0
        ack = 0 if self.last is None else self.last.seq
        self.driver.send(
            self.cmd, proto.FLAG_FINAL | proto.FLAG_SHUTDOWN | proto.FLAG_BRAKING, ack, now
        )
        if self.log is not None:
            self.log.flush(now)

    def _log(
        self,
        t0_now: float,
        t: float,
        last: DriverState | None,
        readings: dict[str, tuple[float, ...] | None],
        result: Any,
        reason: str | None,
        flags: int,
        lateness: float,
        compute: float,
        scales: list[float],
    ) -> None:
        assert self.log is not None
        nq, nv = self.robot.nq, self.robot.nv
        q = last.q.tolist() if last is not None else [math.nan] * nq
        measured = last.qdot.tolist() if last is not None else [math.nan] * nv
        seq = float(last.seq) if last is not None else math.nan
        age = math.nan if last is None else t0_now - last.received
        clamped: set[str] = set()
        n_active, fallback, solve_time, solver, active = 0, False, 0.0, "", ""
        if result is not None and reason is None:
            info = result.info
            clamped = {str(f.subject) for f in info.flags if f.kind == "reading_clamped"}
            n_active, fallback, solve_time = len(info.active_limits), info.fallback, info.solve_time
            solver, active = info.solver, ";".join(info.active_limits)
        elif reason is not None:
            solver = f"brake:{reason}"
        live = (seq, age, lateness, compute, 1 if reason else 0, flags)
        self.log.row(
            t, q, self.cmd.tolist(), readings, clamped, n_active, fallback, solve_time,
            measured, live, scales, solver, active,
        )  # fmt: skip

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
            "watchdog_events": dict(self.events),
            "max_command_step_ratio": self.max_step_ratio,
            "driver_counters": dict(self.driver.counters),
        }
