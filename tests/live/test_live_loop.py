"""The live loop in one process with a scripted driver: each watchdog and conditioning layer.

(The same loop against real robot processes over UDP: test_loop_udp.py.)
"""

from __future__ import annotations

import csv
import io
import math
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from tests.live.support import qdot_of

import shellguide as sg
from shellguide.live import wire_protocol as proto
from shellguide.live.csvlog import TickLog
from shellguide.live.driver import Driver, DriverState
from shellguide.live.live_config import LiveSettings
from shellguide.live.live_loop import LiveLoop
from shellguide.runtime.signals import StopRequest

Q0 = np.array([0.0, math.pi - 0.8, 0.0, math.pi / 2, 0.0])
PUSH = (0.01, 0.0, 0.0)
RATE = 200.0


class ScriptedDriver(Driver):
    """Returns ``script(k)`` (a dict of DriverState fields, or None: nothing new) at poll k."""

    def __init__(self, script: Callable[[int], dict[str, Any] | None]) -> None:
        self.counters: Counter[str] = Counter()
        self.script = script
        self.k = 0
        self.sent: list[tuple[np.ndarray, int]] = []

    def open(self) -> None:
        pass

    def poll(self, now: float) -> DriverState | None:
        fields = self.script(self.k)
        self.k += 1
        if fields is None:
            return None
        base: dict[str, Any] = {
            "seq": self.k, "session": 1, "received": now, "q": Q0.copy(),
            "qdot": np.zeros(len(fields.get("q", Q0))),
            "readings": {"link3": PUSH, "link5": (0.0, 0.0, 0.0)},
            "reading_age": {"link3": 0.0, "link5": 0.0}, "halt": False,
        }  # fmt: skip
        age = fields.pop("age", 0.0)  # how long ago it was received
        base.update(fields)
        base["received"] = now - age
        return DriverState(**base)

    def send(self, qdot: np.ndarray, flags: int, ack_seq: int, now: float) -> bool:
        self.sent.append((qdot.copy(), flags))
        return True

    def close(self) -> None:
        pass


def test_braking_keeps_a_joint_near_its_position_limit_inside(tmp_path: Path) -> None:
    """Proportional braking slows the joint that needs longest to stop (joint_a1 at 1.4 rad/s,
    10 rad/s^2) at its limit and joint_a7 (1 rad/s, 3 cm below its limit) only at 7 rad/s^2:
    it would overshoot by about 4 cm. The position box at the dead-reckoned q stops it."""
    robot = sg.load_robot(Path(__file__).resolve().parents[1] / "data" / "robot_iiwa7.yaml")
    q = np.zeros(7)
    q[6] = robot.position_upper[6] - 0.03
    v = np.zeros(7)
    v[0], v[6] = 1.4, 1.0
    zero = {name: (0.0, 0.0, 0.0) for name in robot.shells}
    ages = dict.fromkeys(robot.shells, 0.0)

    def script(k: int) -> dict[str, Any]:
        return {"q": q, "readings": zero, "reading_age": ages, "age": 1.0}  # always stale

    driver = ScriptedDriver(lambda k: script(k) if k == 0 else None)
    settings = LiveSettings(rate=RATE, status_interval=0, spin=0.0, deadline=1.0)
    loop = LiveLoop(robot, settings, sg.ControllerConfig(), driver, out=io.StringIO())
    loop.cmd[:] = loop.sent[:] = v  # moving when the state goes stale
    loop.ctrl.reset(v)
    loop.run(0.2, StopRequest())
    cmds = np.array([c for c, _ in driver.sent])
    reached = q[6] + np.cumsum(cmds[:, 6]) / RATE  # dead reckoning, as the loop does
    assert reached.max() <= robot.position_upper[6]
    steps = np.abs(np.diff(np.vstack([v, cmds]), axis=0))
    assert np.all(steps <= robot.acceleration_limit / RATE * (1 + 1e-9))
    assert not cmds[-1].any()


def _run(
    robot: sg.Robot, script: Callable[[int], dict[str, Any] | None], duration: float = 0.12,
    config: sg.ControllerConfig | None = None, **settings: Any,
) -> tuple[LiveLoop, np.ndarray, np.ndarray]:  # fmt: skip
    # A 1 s deadline: on this shared machine a tick may be late, and an overrun brake would
    # make two runs' commands differ (the overrun policy has its own test).
    opts: dict[str, Any] = {
        "rate": RATE, "status_interval": 0, "spin": 0.0, "deadline": 1.0, **settings
    }  # fmt: skip
    driver = ScriptedDriver(script)
    cfg = config or sg.ControllerConfig()
    loop = LiveLoop(robot, LiveSettings(**opts), cfg, driver, out=io.StringIO())
    loop.run(duration, StopRequest())
    cmds = np.array([c for c, _ in driver.sent])
    flags = np.array([f for _, f in driver.sent])
    return loop, cmds, flags


def _within_acceleration(robot: sg.Robot, cmds: np.ndarray) -> None:
    steps = np.abs(np.diff(np.vstack([np.zeros(robot.nv), cmds]), axis=0))
    assert np.all(steps <= robot.acceleration_limit / RATE * (1 + 1e-9))


def test_drives_then_final_zero(paper_robot: sg.Robot) -> None:
    loop, cmds, flags = _run(paper_robot, lambda k: {})
    assert np.abs(cmds).max() > 0.1
    assert flags[-1] & proto.FLAG_FINAL and not cmds[-1].any()
    assert flags[-2] & proto.FLAG_SHUTDOWN  # braked to rest before the final zero
    _within_acceleration(paper_robot, cmds)
    assert loop.max_step_ratio <= 1 + 1e-9


def test_late_tick_sends_the_brake_not_the_late_command(paper_robot: sg.Robot) -> None:
    # A deadline nobody meets: every computed command is late.
    _, cmds, flags = _run(paper_robot, lambda k: {}, deadline=1e-9)
    assert not cmds.any() and np.all(flags & proto.FLAG_OVERRUN | (flags & proto.FLAG_SHUTDOWN))
    _, cmds, _ = _run(paper_robot, lambda k: {}, deadline=1e-9, overrun="send")
    assert np.abs(cmds).max() > 0.1


def test_the_summary_counts_what_the_schedule_and_the_brakes_saw(paper_robot: sg.Robot) -> None:
    """The shared tick statistics (runtime.stats) and the loop's braking counters in one
    summary: every tick misses a 1 ns deadline, each one is an overrun brake."""
    loop, _, flags = _run(paper_robot, lambda k: {}, deadline=1e-9)
    s = loop.summary(0.12, False)
    ticks = len(flags) - 1  # every tick sends once; the FINAL zero is not a tick
    assert s["ticks"] == ticks == loop.stats.ticks > 0
    assert s["deadline_misses"] == ticks and s["deadline_miss_fraction"] > 0.99
    overruns = int(np.count_nonzero(flags[:-1] & proto.FLAG_OVERRUN))
    assert s["overrun_brakes"] == overruns > 0
    assert s["braking_ticks"] == int(np.count_nonzero(flags[:-1] & proto.FLAG_BRAKING)) == ticks
    assert s["jitter"]["p50_us"] is not None and s["compute"]["max_us"] > 0


def test_halt_brakes_and_resumes(paper_robot: sg.Robot) -> None:
    def script(k: int) -> dict[str, Any]:
        return {"halt": 15 <= k < 35}

    _, cmds, flags = _run(paper_robot, script, duration=0.25)
    halted = (flags & proto.FLAG_HALT) != 0
    assert halted.sum() >= 15
    i = int(np.argmax(halted))
    assert np.all(np.abs(cmds[i]) <= np.abs(cmds[i - 1]))  # slows down ...
    assert not cmds[int(np.flatnonzero(halted)[-1])].any()  # ... to rest
    assert np.abs(cmds[~halted][-10:-3]).max() > 0  # and drives again afterwards
    _within_acceleration(paper_robot, cmds)


def test_stale_readings_brake_fresh_state_alone_is_not_enough(paper_robot: sg.Robot) -> None:
    def script(k: int) -> dict[str, Any]:
        old = 1.0 if 10 <= k < 40 else 0.0  # readings one second old, state fresh
        return {"reading_age": {"link3": old, "link5": old}}

    loop, cmds, flags = _run(
        paper_robot, script, duration=1.0
    )  # ticks by poll index: enough of them at any load
    stale = (flags & proto.FLAG_STATE_TIMEOUT) != 0
    # (poll 0 is the wait for the robot: tick i sees poll i + 1)
    assert stale[10:38].all() and not stale[:8].any() and not stale[40:].any()
    assert not cmds[37].any() and np.abs(cmds[45:]).max() > 0
    assert loop.events["reading_timeout"] == 1
    _within_acceleration(paper_robot, cmds)


def test_one_stale_shell_makes_no_demand_the_other_still_drives(paper_robot: sg.Robot) -> None:
    def script(k: int) -> dict[str, Any]:
        return {
            "readings": {"link3": PUSH, "link5": (0.0, 0.01, 0.0)},
            "reading_age": {"link3": 1.0, "link5": 0.0},
        }

    _, both, _ = _run(paper_robot, lambda k: {"readings": {"link3": PUSH, "link5": (0, 0.01, 0)}})
    _, one, flags = _run(paper_robot, script)
    assert not np.any(flags & proto.FLAG_STATE_TIMEOUT)
    n = min(20, len(one), len(both))  # a loaded machine runs fewer ticks in the same time
    assert np.abs(one).max() > 0 and not np.allclose(one[:n], both[:n])


def test_command_filter_stays_in_the_box_and_smooths(paper_robot: sg.Robot) -> None:
    _, raw, _ = _run(paper_robot, lambda k: {})
    _, smooth, _ = _run(paper_robot, lambda k: {}, command_cutoff=2.0)
    assert np.abs(smooth[5]).sum() < np.abs(raw[5]).sum()
    assert np.abs(smooth).max() > 0
    _within_acceleration(paper_robot, smooth)
    assert np.all(np.abs(smooth) <= paper_robot.velocity_limit)


def test_reading_filter_ramps_a_step(paper_robot: sg.Robot) -> None:
    _, raw, _ = _run(paper_robot, lambda k: {}, duration=0.06)
    _, filt, _ = _run(paper_robot, lambda k: {}, duration=0.06, reading_cutoff=1.0)
    assert 0 < np.abs(filt[3]).sum() < np.abs(raw[3]).sum()


def test_singularity_scaling_slows_a_push_toward_it(paper_robot: sg.Robot) -> None:
    near = np.array([0.0, math.pi - 0.2, 0.0, math.pi / 2, 0.0])

    def script(k: int) -> dict[str, Any]:
        return {"q": near, "readings": {"link3": (0.0, -0.01, 0.0), "link5": (0.0, 0.0, 0.0)}}

    # Sideways at this pose the link-3 point can only move by sliding along its axis, which
    # the default QP's axial task resists, and its along weight slows it (docs/guidance.md:
    # 0.038 rad/s here): the scaling is tested on the least-squares QP, which moves freely.
    cfg = sg.ControllerConfig(objective="least_squares")
    _, free, _ = _run(paper_robot, script, duration=0.06, config=cfg)
    _, scaled, _ = _run(paper_robot, script, duration=0.06, config=cfg, singularity="scale")
    assert np.abs(free).max() > 0.05 and not scaled.any()


@pytest.mark.parametrize("field", ["reading_cutoff", "command_cutoff"])
def test_cutoff_above_nyquist_rejected(field: str) -> None:
    with pytest.raises(ValueError, match=f"{field} 150.0 Hz must be below half the loop rate"):
        LiveSettings(rate=200, **{field: 150})


def test_log_rows_record_what_the_loop_did(paper_robot: sg.Robot, tmp_path: Path) -> None:
    log = TickLog(tmp_path / "l.csv", paper_robot, flush_interval=0.05)
    driver = ScriptedDriver(lambda k: {"readings": {"link3": (0.06, 0.0, 0.0), "link5": None}})
    settings = LiveSettings(rate=RATE, status_interval=0, spin=0.0, deadline=1.0)
    loop = LiveLoop(paper_robot, settings, sg.ControllerConfig(), driver, log, io.StringIO())
    loop.run(0.1, StopRequest())
    log.close()
    rows = list(csv.DictReader((tmp_path / "l.csv").open()))
    assert len(rows) == len(driver.sent) - 1  # every tick but the final zero
    driving = [r for r in rows if r["braking"] == "0"]
    assert driving and all(r["clamps_link3"] == "1" for r in driving)  # 6 cm > the 4 cm range
    assert all(r["solver"].startswith("qp/") for r in driving)
    assert float(driving[0]["deflection_link3"]) == pytest.approx(0.06)
    sent = np.array([c for c, _ in driver.sent[:-1]])
    assert np.allclose(qdot_of(rows, list(paper_robot.joint_names)), sent, rtol=1e-8, atol=1e-12)


def test_a_restarted_sender_restarts_the_controller_from_the_measured_velocity(
    paper_robot: sg.Robot,
) -> None:
    """A new session at poll 20 (tick 19) whose robot moves at ``measured``: the first command
    to it is within one acceleration step of ``measured``, not of the command the old session
    got (before: the controller kept that one, and jumped relative to the new robot)."""
    measured = np.array([-0.8, -0.6, 0.0, 0.0, 0.9])

    def script(k: int) -> dict[str, Any]:
        return {"session": 2, "qdot": measured} if k >= 20 else {}

    _, cmds, _ = _run(paper_robot, script, duration=0.15)
    a_dt = paper_robot.acceleration_limit / RATE
    assert np.any(np.abs(cmds[18] - measured) > 2 * a_dt)  # the old session's command
    assert np.all(np.abs(cmds[19] - measured) <= a_dt * (1 + 1e-9))
    assert np.abs(cmds[19]).max() > 0  # and it drives the new robot
    assert np.all(np.abs(np.diff(cmds[19:-1], axis=0)) <= a_dt * (1 + 1e-9))


class KinematicDriver(Driver):
    """A robot that follows each command exactly from the moment it is sent (real time) and
    reports its state only on every ``every``-th poll, with a constant push on ``shell``."""

    def __init__(self, robot: sg.Robot, q0: np.ndarray, shell: str, every: int) -> None:
        self.counters: Counter[str] = Counter()
        self.robot, self.q, self.every = robot, q0.copy(), every
        self.readings = {n: (0.03, 0.0, 0.0) if n == shell else (0.0,) * 3 for n in robot.shells}
        self.cmd, self.t, self.k = np.zeros(robot.nv), time.perf_counter(), 0
        self.overshoot = -math.inf  # max over time and joints of the distance beyond a limit
        self.sent: list[tuple[np.ndarray, int]] = []

    def _move(self, now: float) -> None:
        self.q = pin.integrate(self.robot.model, self.q, self.cmd * max(0.0, now - self.t))
        self.t = now
        over = np.maximum(self.q - self.robot.position_upper, self.robot.position_lower - self.q)
        self.overshoot = max(self.overshoot, float(over.max()))

    def open(self) -> None:
        pass

    def poll(self, now: float) -> DriverState | None:
        self._move(now)
        self.k += 1
        if (self.k - 1) % self.every:
            return None
        ages = dict.fromkeys(self.readings, 0.0)
        return DriverState(
            self.k, 1, now, self.q.copy(), self.cmd.copy(), self.readings, ages, False
        )

    def send(self, qdot: np.ndarray, flags: int, ack_seq: int, now: float) -> bool:
        self._move(time.perf_counter())
        self.cmd = qdot.copy()
        self.sent.append((qdot.copy(), flags))
        return True

    def close(self) -> None:
        pass


@pytest.mark.parametrize("every", [2, 5])
def test_position_limits_hold_when_states_arrive_every_few_ticks(every: int) -> None:
    """The review's case: the 7-DOF robot, the QP, a constant push that drives joint_a2 into
    its upper limit. With the box built at the last received q, joint_a2 crossed it by 0.47 /
    3.2 mrad (a state every 2 / 5 ticks, 1 kHz), by 3.0 / 14.9 mrad here (200 Hz); at the
    dead-reckoned q no joint crosses."""
    robot = sg.load_robot(Path(__file__).resolve().parents[1] / "data" / "robot_iiwa7.yaml")
    q0 = np.array([0.0, robot.position_upper[1] - 0.15, 0.0, -1.2, 0.0, 0.5, 0.0])
    driver = KinematicDriver(robot, q0, "upper_arm", every)
    settings = LiveSettings(rate=RATE, status_interval=0, spin=0.0, deadline=1.0)
    loop = LiveLoop(robot, settings, sg.ControllerConfig(), driver, out=io.StringIO())
    loop.run(0.6, StopRequest())
    assert driver.q[1] > robot.position_upper[1] - 0.01  # it was driven up to the limit
    assert driver.overshoot <= 1e-9
