"""A simulated robot behind the live loop, on a simulated clock: hostile STATE sequences.

:class:`SimulatedRobot` is a :class:`~shellguide.live.driver.Driver` whose robot follows every
command exactly (``q`` integrates it) and which hands the loop STATEs from a script (session,
seq, stamp, measured velocity, reading ages, halt, and a *stall*: how long the loop did not
run before this tick, while the robot kept executing its last command). The STATEs go through
the real :class:`~shellguide.live.sequencing.SequenceGate`. The loop's clock is patched to the
simulated one (:func:`simulated_clock`), so dead reckoning, timeouts and stalls are exact and
a run takes no wall-clock time beyond the computation.
"""

from __future__ import annotations

import math
import types
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

import shellguide as sg
from shellguide.live import live_loop as loop_module
from shellguide.live.driver import Driver, DriverState
from shellguide.live.sequencing import SequenceGate


@dataclass
class Clock:
    """The simulated clock (s)."""

    now: float = 100.0

    def perf_counter(self) -> float:
        return self.now


@dataclass
class Step:
    """What happens before one tick: the loop stalls ``stall`` s, then a STATE arrives (or not)."""

    stall: float = 0.0
    session: int | None = 1  # None: no STATE this tick
    seq: int = 0
    stamp: float = 0.0  # sender's clock
    measured: tuple[float, ...] | None = None  # None: the true velocity
    reading: tuple[float, float, float] = (0.0, 0.0, 0.0)
    reading_age: float = 0.0
    halt: bool = False


@dataclass
class SimulatedRobot(Driver):
    """The robot (follows each command at once) and its scripted STATEs."""

    robot: sg.Robot
    q: np.ndarray
    clock: Clock
    period: float
    resync_after: float
    steps: list[Step] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.counters: Counter[str] = Counter()
        self.gate = SequenceGate(self.resync_after, self.counters)
        self.qdot = np.zeros(self.robot.nv)
        self.sent: list[tuple[np.ndarray, int]] = []
        self.k = 0
        self.lowest = self.q.copy()
        self.highest = self.q.copy()

    def advance(self, dt: float) -> None:
        """The robot moves under its last command for ``dt`` (the clock too)."""
        self.q = self.q + self.qdot * dt
        np.minimum(self.lowest, self.q, out=self.lowest)
        np.maximum(self.highest, self.q, out=self.highest)
        self.clock.now += dt

    def open(self) -> None:
        pass

    def poll(self, now: float) -> DriverState | None:
        if self.k >= len(self.steps):
            return None
        step = self.steps[self.k]
        self.k += 1
        if step.stall > 0.0:
            self.advance(step.stall)
        if step.session is None:
            return None
        now = self.clock.now
        if not self.gate.accept(step.session, step.seq, now, step.stamp):
            return None
        measured = self.qdot if step.measured is None else np.array(step.measured)
        names = list(self.robot.shells)
        return DriverState(
            step.seq, step.session, now, self.q.copy(), np.array(measured, dtype=np.float64),
            {n: step.reading if i == 0 else (0.0, 0.0, 0.0) for i, n in enumerate(names)},
            dict.fromkeys(names, step.reading_age), step.halt,
        )  # fmt: skip

    def send(self, qdot: np.ndarray, flags: int, ack_seq: int, now: float) -> bool:
        self.qdot = qdot.copy()
        self.sent.append((self.qdot, flags))
        return True

    def close(self) -> None:
        pass


@contextmanager
def simulated_clock(clock: Clock) -> Iterator[None]:
    """The live loop reads ``clock`` instead of ``time.perf_counter``."""
    fake = types.SimpleNamespace(perf_counter=clock.perf_counter, sleep=lambda s: None)
    with pytest.MonkeyPatch.context() as m:
        m.setattr(loop_module, "time", fake)
        yield


def tick(loop: Any, driver: SimulatedRobot, stopping: bool = False) -> None:
    """One loop tick at the simulated time, then the robot moves for one period."""
    now = driver.clock.now
    loop._tick(now, 0.0, stopping, False)
    driver.advance(driver.period)


def braking_ticks(robot: sg.Robot, period: float) -> int:
    """Ticks to brake from the velocity limits at the acceleration limits (rounded up)."""
    ratio = np.asarray(robot.velocity_limit) / np.asarray(robot.acceleration_limit)
    return math.ceil(float(ratio.max()) / period) + 2
