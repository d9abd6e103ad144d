"""Long run: two hands push the paper robot's two shells harmonically, in closed loop, at 1 kHz.

``make test`` runs 20 simulated seconds (20,000 ticks, ten periods), ``make test-long`` a
minute (60,000), ``make soak`` the full ten minutes (600,000 ticks), by setting
``SHELLGUIDE_SOAK_TICKS`` (see docs/safety.md for the timings that decided the split).

Shell model: the two hands guide the robot along a periodic motion, every joint harmonic
about ``Q0`` (``q_ref(t) = Q0 + A sin(2 pi f t + phi)``); each hand holds its shell where the
shell would be at ``q_ref(t)``. The reading is the hand's pose relative to the shell point of
the real robot, in the shell frame (the shell is spring-centred, so that is the shell's
displacement): two translations perpendicular to the link and the twist about it. The robot
starts on the reference and follows it in closed loop (``q += qdot dt``). Every 5,000 ticks
one shell drops out for a tick (``None``) and the other sends NaN, like a glitching sensor.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from tests.safety.support import robot_variant

import shellguide as sg

TICKS = int(os.environ.get("SHELLGUIDE_SOAK_TICKS", "20000"))
DT = 1e-3
FREQ = 0.5  # Hz: 30 periods a simulated minute
Q0 = np.array([0.2, 1.2, 0.1, 0.6, 0.3])
AMPLITUDES = np.array([0.3, 0.25, 0.4, 0.3, 0.4])  # rad
PHASES = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
PERIOD = round(1.0 / (FREQ * DT))


def _rss_kib() -> int:
    """Resident set size of this process (kB), from /proc/self/status."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


@dataclass
class SoakResult:
    ticks: int
    max_acc_ratio: float  # max |qdot - qdot_prev| / (a_max dt)
    max_vel_ratio: float  # max |qdot| / v_max
    max_offset: dict[str, float]  # max shell displacement perpendicular to the link (m)
    offset_rms_first: dict[str, float]  # over the second period
    offset_rms_last: dict[str, float]  # over the last period
    q_period_first: np.ndarray  # q after the first full period
    q_period_last: np.ndarray  # q after the last full period
    q_period_prev: np.ndarray  # q one period before that
    rss_start_kib: int
    rss_end_kib: int
    fallbacks: int
    glitch_flags: int


def _reference(t: float) -> np.ndarray:
    """The motion the two hands guide the robot along: each joint harmonic about ``Q0``."""
    return np.asarray(Q0 + AMPLITUDES * np.sin(2.0 * math.pi * FREQ * t + PHASES))


def run_two_shell_scenario(ticks: int, solver: str = "qp") -> SoakResult:
    """Run the scenario; every tick's command is checked against the limits on the fly."""
    robot = robot_variant("paper")
    ctrl = sg.Controller(robot, solver=solver, input_timeout=0.05)
    model = robot.model
    data, data_ref = model.createData(), model.createData()
    shells = list(robot.shells.values())
    a_step = robot.acceleration_limit * DT
    v_max = robot.velocity_limit

    q = _reference(0.0)
    prev = np.zeros(robot.nv)
    max_acc = max_vel = 0.0
    names = [s.name for s in shells]
    max_offset = dict.fromkeys(names, 0.0)
    sq_first = dict.fromkeys(names, 0.0)
    sq_last = dict.fromkeys(names, 0.0)
    q_first = q_last = q_prev_period = q.copy()
    fallbacks = glitches = 0
    last_period_start = (ticks // PERIOD - 1) * PERIOD
    rss_start = 0
    readings: dict[str, np.ndarray | None] = {}
    for k in range(ticks):
        if k == 2000:
            rss_start = _rss_kib()  # after warm-up (imports, caches, first allocations)
        t = k * DT
        pin.framesForwardKinematics(model, data, q)
        pin.framesForwardKinematics(model, data_ref, _reference(t))
        for s in shells:
            pose, hand = data.oMf[s.frame_id], data_ref.oMf[s.frame_id]
            local = pose.rotation.T @ (hand.translation - pose.translation)
            twist = pin.log3(pose.rotation.T @ hand.rotation)[2]
            readings[s.name] = np.array([local[0], local[1], twist])
            off = math.hypot(local[0], local[1])
            max_offset[s.name] = max(max_offset[s.name], off)
            if PERIOD <= k < 2 * PERIOD:
                sq_first[s.name] += off * off
            elif last_period_start <= k < last_period_start + PERIOD:
                sq_last[s.name] += off * off
        glitch = k % 5000 == 4999
        if glitch:
            readings[names[0]] = None
            readings[names[1]] = np.array([math.nan, 0.0, 0.0])
        out = ctrl.step(q, readings, DT, now=t)
        qdot = out.qdot
        if not np.all(np.isfinite(qdot)):
            raise AssertionError(f"non-finite command at tick {k}: {qdot}")
        max_acc = max(max_acc, float(np.max(np.abs(qdot - prev) / a_step)))
        max_vel = max(max_vel, float(np.max(np.abs(qdot) / v_max)))
        fallbacks += out.info.fallback
        if glitch:
            flags = out.info.flags
            glitches += f"no_reading:{names[0]}" in flags
            glitches += f"reading_nonfinite:{names[1]}" in flags
        q = q + qdot * DT
        prev = qdot
        if k + 1 == PERIOD:
            q_first = q.copy()
        if k + 1 == last_period_start:
            q_prev_period = q.copy()
        if k + 1 == last_period_start + PERIOD:
            q_last = q.copy()
    rss_end = _rss_kib()
    rms_first = {n: math.sqrt(v / PERIOD) for n, v in sq_first.items()}
    rms_last = {n: math.sqrt(v / PERIOD) for n, v in sq_last.items()}
    return SoakResult(
        ticks,
        max_acc,
        max_vel,
        max_offset,
        rms_first,
        rms_last,
        q_first,
        q_last,
        q_prev_period,
        rss_start,
        rss_end,
        fallbacks,
        glitches,
    )


@pytest.mark.slow
def test_two_shell_harmonic_soak() -> None:
    """A simulated minute (``make soak``: ten minutes) in closed loop at 1 kHz: finite commands
    inside the limits, the hands' offsets from the shells (the shell state) bounded and not
    drifting, q periodic, and no memory growth."""
    assert TICKS >= 10 * PERIOD
    res = run_two_shell_scenario(TICKS)
    assert res.max_acc_ratio <= 1.0 + 1e-9
    assert res.max_vel_ratio <= 1.0 + 1e-9
    assert res.fallbacks == 0
    assert res.glitch_flags == 2 * (TICKS // 5000)
    robot = robot_variant("paper")
    for name, shell in robot.shells.items():
        # The robot follows: the hand never pushes the shell to its stop.
        assert res.max_offset[name] < shell.range_translation, res.max_offset
        # No drift: the offset is as large in the last period as in the second one.
        assert res.offset_rms_last[name] == pytest.approx(res.offset_rms_first[name], rel=0.05)
    # q settles into a periodic motion: one period apart at the end, q repeats closely, and it
    # has not wandered away from where the first period ended.
    np.testing.assert_allclose(res.q_period_last, res.q_period_prev, atol=1e-3)
    np.testing.assert_allclose(res.q_period_last, res.q_period_first, atol=0.05)
    # Memory: a 60,000 or 600,000-tick run may not grow the process by more than 4 MB.
    assert res.rss_end_kib - res.rss_start_kib < 4096, (res.rss_start_kib, res.rss_end_kib)
