"""Issue 21, round 3, against the live loop on a simulated robot and clock: hostile STATE
sequences (sessions, sequence numbers, stamps, measured velocities up to 1e308, halts,
stalls of the loop up to the state timeout) never make it command beyond the velocity,
acceleration or position limits, and a stop always brakes to rest in bounded time.

The stall bound covers one stall of up to the state timeout, followed by punctual ticks
(docs/live.md, "Stalls"): each sequence stalls once."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.live.simulated import Clock, SimulatedRobot, Step, braking_ticks, simulated_clock, tick
from tests.safety.support import SAFETY, examples

import shellguide as sg
from shellguide.live.live_config import LiveSettings
from shellguide.live.live_loop import LiveLoop

IIWA = sg.load_robot(Path(__file__).resolve().parents[1] / "data" / "robot_iiwa7.yaml")
RATE = 500.0
TIMEOUT = 0.02
TOL = 1e-9

_measured = st.one_of(
    st.none(),
    st.tuples(*[st.floats(-1e308, 1e308, allow_nan=False)] * IIWA.nv),
    st.tuples(*[st.sampled_from([0.0, 6.0, -200.0, 1e308, -1e308, math.nan])] * IIWA.nv),
)
_step = st.fixed_dictionaries(
    {
        "session": st.sampled_from([1, 1, 1, 1, 2, 3, 2**32 - 1, None]),
        "seq": st.one_of(st.just(-1), st.just(-1), st.integers(0, 2**64 - 1)),
        "stamp": st.one_of(st.just(-1.0), st.floats(-1e10, 1e10, allow_nan=False)),
        "measured": _measured,
        "reading": st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(-0.3, 0.3)),
        "reading_age": st.sampled_from([0.0, 0.0, 0.005, -0.5, -math.inf, math.inf, math.nan, 9e9]),
        "halt": st.sampled_from([False] * 9 + [True]),
    }
)


def _steps(raw: list[dict[str, object]], stall: tuple[int, float]) -> list[Step]:
    """Fill the defaults: seq -1 is the session's next, stamp -1 advances with the ticks;
    the loop stalls once, ``stall[1]`` s before tick ``stall[0]`` (modulo the length)."""
    next_seq: dict[int, int] = {}
    out = []
    for k, r in enumerate(raw):
        session = r["session"]
        seq = int(r["seq"])  # type: ignore[call-overload]
        if session is not None:
            if seq < 0:
                seq = next_seq.get(int(session), 0) + 1  # type: ignore[call-overload]
            next_seq[int(session)] = seq  # type: ignore[call-overload]
        stamp = float(r["stamp"])  # type: ignore[arg-type]
        out.append(
            Step(
                stall=stall[1] if k == stall[0] % len(raw) else 0.0,
                session=session,  # type: ignore[arg-type]
                seq=seq,
                stamp=k / RATE if stamp == -1.0 else stamp,
                measured=r["measured"],  # type: ignore[arg-type]
                reading=r["reading"],  # type: ignore[arg-type]
                reading_age=float(r["reading_age"]),  # type: ignore[arg-type]
                halt=bool(r["halt"]),
            )
        )
    return out


def _check_run(q0: np.ndarray, steps: list[Step]) -> None:
    robot = IIWA
    clock = Clock()
    period = 1.0 / RATE
    driver = SimulatedRobot(robot, q0.copy(), clock, period, TIMEOUT, steps)
    settings_ = LiveSettings(
        rate=RATE, state_timeout=TIMEOUT, reading_timeout=TIMEOUT, status_interval=0, spin=0.0
    )
    v_max, a_max = np.asarray(robot.velocity_limit), np.asarray(robot.acceleration_limit)
    lo, hi = np.asarray(robot.position_lower), np.asarray(robot.position_upper)
    with simulated_clock(clock):
        loop = LiveLoop(robot, settings_, sg.ControllerConfig(), driver, out=io.StringIO())
        prev = np.zeros(robot.nv)
        for _ in steps:
            resyncs = driver.counters["resyncs"]
            tick(loop, driver)
            cmd = driver.qdot
            assert np.all(np.isfinite(cmd)) and np.all(np.abs(cmd) <= v_max * (1 + TOL))
            if driver.counters["resyncs"] == resyncs:  # a resync restarts from the robot
                assert np.all(np.abs(cmd - prev) <= a_max * period * (1 + TOL) + TOL)
            prev = cmd
        for _ in range(braking_ticks(robot, period) + 1):  # then a stop
            tick(loop, driver, stopping=True)
            assert np.all(np.abs(driver.qdot - prev) <= a_max * period * (1 + TOL) + TOL)
            prev = driver.qdot
            if not prev.any():
                break
        assert not prev.any(), "not at rest after the braking time"
    assert np.all(driver.lowest >= lo - TOL) and np.all(driver.highest <= hi + TOL), (
        driver.lowest - lo,
        hi - driver.highest,
    )


@settings(SAFETY, max_examples=examples(150, 10_000))
@given(
    frac=st.lists(st.floats(-0.999, 0.999), min_size=IIWA.nq, max_size=IIWA.nq),
    raw=st.lists(_step, min_size=3, max_size=30),
    stall=st.tuples(st.integers(0, 29), st.sampled_from([0.0, 0.004, 0.01, TIMEOUT - 1 / RATE])),
)
def test_hostile_state_sequences_never_command_beyond_the_limits(
    frac: list[float], raw: list[dict[str, object]], stall: tuple[int, float]
) -> None:
    lo, hi = np.asarray(IIWA.position_lower), np.asarray(IIWA.position_upper)
    q0 = (lo + hi) / 2 + np.asarray(frac) * (hi - lo) / 2
    _check_run(q0, _steps(raw, stall))


def test_a_new_session_measuring_1e308_is_clipped_flagged_and_brakes() -> None:
    """Round 3: one STATE of a new session measuring 1e308 rad/s made the loop command 1e308
    (2,863 such commands in 3 s) and braking never slowed it."""
    huge = (1e308,) * IIWA.nv
    steps = [Step(seq=k + 1, stamp=k / RATE) for k in range(5)]
    steps += [Step(session=2, seq=1, stamp=1.0, measured=huge)]
    steps += [Step(session=2, seq=k + 2, stamp=1.0 + k / RATE, measured=huge) for k in range(20)]
    q0 = np.zeros(IIWA.nq)
    _check_run(q0, steps)
