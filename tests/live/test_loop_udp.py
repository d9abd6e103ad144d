"""The live loop against scripted robot processes over loopback UDP (the issue's watchdog tests).

Each test runs ``shellguide live`` and a robot (tests/live/robot_client.py) as two processes on
127.0.0.1, at 200 Hz (the properties do not depend on the rate), and checks what the robot
received and what the loop logged.
"""

from __future__ import annotations

import json
import math
import signal
import time
from pathlib import Path

import numpy as np
from tests.helpers import wait_until
from tests.live.support import (
    RATE,
    ROBOT,
    TIMEOUT,
    client_result,
    finish,
    qdot_of,
    read_log,
    run_client,
    start_live,
    udp_backlog,
    wait_until_driving,
)

import shellguide as sg

PAPER = sg.load_robot(ROBOT)
JOINTS = list(PAPER.joint_names)
A_MAX = PAPER.acceleration_limit
DT = 1.0 / RATE


def _steps_within_limits(qdot: np.ndarray) -> None:
    """Consecutive commands differ by at most a_max dt per joint (from rest at the start)."""
    full = np.vstack([np.zeros(len(JOINTS)), qdot])
    ratio = np.abs(np.diff(full, axis=0)) / (A_MAX * DT)
    # 1e-6: the log holds 9 significant digits
    assert ratio.max() <= 1.0 + 1e-6, f"acceleration limit exceeded: {ratio.max()}"
    assert np.all(np.abs(qdot) <= PAPER.velocity_limit + 1e-12)


def test_client_stops_sending_loop_brakes_to_rest_within_timeout_plus_braking_time(
    tmp_path: Path,
) -> None:
    live, port = start_live(tmp_path, "--duration", "0.8")
    client = run_client(
        tmp_path, "push", port, "robot", "--push-time", "0.3", "--silent-time", "0.6"
    )
    assert client.wait(timeout=20) == 0
    status, _, err = finish(live)
    assert status == 0, err
    _, rows = read_log(tmp_path / "live.csv")
    qdot = qdot_of(rows, JOINTS)
    _steps_within_limits(qdot)
    age = np.array([float(r["state_age"]) for r in rows])
    braking = np.array([r["braking"] == "1" for r in rows])
    t = np.array([float(r["t"]) for r in rows])
    assert np.abs(qdot).max() > 0.2, "the push did not move the robot"
    # The timeout: state-timeout braking exactly on the ticks whose state is stale. (A loaded
    # machine may stall the robot process mid-push: the loop then brakes and resumes, and a
    # late tick may brake for its overrun; the final stop is the last episode.)
    timeout_brake = np.array([r["solver"] == "brake:state_timeout" for r in rows])
    running = np.array([r["solver"] != "brake:shutdown" for r in rows])  # before --duration
    assert np.array_equal(timeout_brake[running], (age > TIMEOUT)[running])
    starts = np.flatnonzero(timeout_brake[1:] & ~timeout_brake[:-1]) + 1
    first = int(starts[-1])
    assert braking[first] and not np.any(timeout_brake[: starts[0]])
    # Detected on the first tick after the state went stale (age grows by one tick's time).
    assert age[first] <= TIMEOUT + (t[first] - t[first - 1]) + 1e-9
    # Braking: along the same direction, to rest within the braking time (whole ticks; a tick
    # the scheduler skipped costs wall time, not braking ticks).
    start = qdot[first - 1]
    ticks = math.ceil(float(np.max(np.abs(start) / (A_MAX * DT))) - 1e-9)
    rest = first + int(np.argmax(~np.any(qdot[first:], axis=1)))
    assert rest - first + 1 <= ticks, (rest - first + 1, ticks)
    for row in qdot[first:rest]:
        cos = row @ start / (np.linalg.norm(row) * np.linalg.norm(start))
        assert cos > 1 - 1e-9, "braking changed the direction of motion"
    # In time: at rest by last fresh state + timeout + braking time (+ one tick to notice),
    # plus what the scheduler delayed those ticks beyond their period (measured, reported:
    # this is not a real-time system, docs/live.md).
    last_fresh = t[first] - age[first]
    delay = max(0.0, (t[rest] - t[first - 1]) - (rest - first + 1) * DT)
    assert t[rest] <= last_fresh + TIMEOUT + ticks * DT + DT + delay + 1e-9
    assert not np.any(qdot[rest:]), "moved again without fresh input"
    # The robot's view: it received that same braking to zero, then the final zero.
    robot = client_result(tmp_path, "robot")
    cmds = np.array(robot["commands"])
    after = cmds[cmds[:, 0] > robot["last_state_t"] + TIMEOUT + ticks * DT + 0.1]
    assert len(after) > 0 and not np.any(after[:, 2:])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["watchdog_events"]["state_timeout"] == len(starts)
    assert summary["max_command_step_ratio"] <= 1.0 + 1e-9


def test_ten_thousand_garbage_packets_never_move_the_robot(tmp_path: Path) -> None:
    live, port = start_live(tmp_path)
    client = run_client(
        tmp_path, "garbage", port, "robot", "--push-time", "0.8", "--silent-time", "0.2"
    )
    assert client.wait(timeout=30) == 0
    assert wait_until(lambda: udp_backlog(port) == 0)  # the loop reads what is still queued
    live.send_signal(signal.SIGINT)
    status, _, err = finish(live)
    assert status == 0, err
    robot = client_result(tmp_path, "robot")
    assert robot["garbage_sent"] == 10_000
    assert all(n > 0 for n in robot["garbage"].values()), robot["garbage"]
    cmds = np.array(robot["commands"])
    assert len(cmds) > 20
    assert not np.any(cmds[:, 2:]), "a command moved the robot"
    _, rows = read_log(tmp_path / "live.csv")
    assert not np.any(qdot_of(rows, JOINTS))
    # Not vacuous: the loop was driving (fresh state, controller running) amid the garbage.
    assert sum(r["braking"] == "0" for r in rows) > 20
    counters = json.loads((tmp_path / "summary.json").read_text())["driver_counters"]
    dropped = {k: v for k, v in counters.items() if k not in ("received", "accepted", "sent")}
    dropped.pop("superseded", None)
    for event in ("budget_exhausted", "socket_error", "send_error"):  # not datagram drops
        dropped.pop(event, None)  # (socket errors: ICMP from the robot port once it exited)
    assert sum(dropped.values()) == 10_000, counters
    assert counters["received"] == counters["accepted"] + 10_000
    # Each kind of garbage was recognised as what it is.
    for kind in ("magic", "version", "type", "auth", "layout", "nonfinite", "oversized"):
        assert counters.get(kind, 0) >= robot["garbage"][kind], (kind, counters)
    assert counters["duplicate"] == robot["garbage"]["duplicate"]
    assert counters["out_of_order"] == robot["garbage"]["replay"]


def test_client_restart_with_lower_sequence_number_resynchronises(tmp_path: Path) -> None:
    live, port = start_live(tmp_path)
    # First robot process: session 7 from seq 5000; it exits.
    first = run_client(
        tmp_path, "push", port, "a", "--session", "7", "--seq-start", "5000",
        "--push-time", "0.15", "--silent-time", "0",
    )  # fmt: skip
    assert first.wait(timeout=20) == 0
    # Restarted with a new session id and seq 1: accepted at once.
    second = run_client(
        tmp_path, "push", port, "b", "--session", "8", "--seq-start", "1",
        "--push-time", "0.15", "--silent-time", "0", "--reading", "-0.02",
    )  # fmt: skip
    assert second.wait(timeout=20) == 0
    time.sleep(2 * TIMEOUT)
    # Restarted again with the same session id and seq 1 (lower than its last): accepted
    # because nothing was accepted for longer than the state timeout.
    third = run_client(
        tmp_path, "push", port, "c", "--session", "8", "--seq-start", "1",
        "--push-time", "0.15", "--silent-time", "0.1",
    )  # fmt: skip
    assert third.wait(timeout=20) == 0
    live.send_signal(signal.SIGINT)  # Ctrl-C
    status, _, err = finish(live)
    assert status == 0, err
    for name in ("b", "c"):
        cmds = np.array(client_result(tmp_path, name)["commands"])
        assert len(cmds) > 10 and np.abs(cmds[:, 2:]).max() > 0.1, f"robot {name} not driven"
    counters = json.loads((tmp_path / "summary.json").read_text())["driver_counters"]
    assert counters["resyncs"] == 2, counters
    _, rows = read_log(tmp_path / "live.csv")
    _steps_within_limits(qdot_of(rows, JOINTS))
    seqs = [int(float(r["state_seq"])) for r in rows]
    assert max(seqs) >= 5000 and min(seqs[len(seqs) // 2 :]) < 100


def test_sigterm_brakes_sends_final_zero_closes_log_exits_zero(tmp_path: Path) -> None:
    live, port = start_live(tmp_path, status_interval=0.2)
    client = run_client(
        tmp_path, "push", port, "robot", "--push-time", "0.6", "--until-final",
        "--silent-time", "0",
    )  # fmt: skip
    wait_until_driving(tmp_path / "live.csv")
    time.sleep(0.5)  # driven for a while (status lines every 0.2 s)
    live.send_signal(signal.SIGTERM)
    status, out, err = finish(live)
    assert status == 0, err
    assert "SIGTERM: braking to rest" in err
    assert "jitter p50/p99/max=" in err and "compute p50/p99/max=" in err  # status lines
    assert "compute p50/p99/max" in out and "deadline misses" in out  # closing summary
    assert client.wait(timeout=20) == 0
    robot = client_result(tmp_path, "robot")
    assert robot["final"], "no FINAL command received"
    cmds = np.array(robot["commands"])
    assert cmds[-1, 1] != 0 and not np.any(cmds[-1, 2:])
    _, rows = read_log(tmp_path / "live.csv")
    qdot = qdot_of(rows, JOINTS)
    _steps_within_limits(qdot)
    assert np.abs(qdot).max() > 0.2, "was not driving when the signal came"
    assert rows[-1]["solver"] == "brake:shutdown" and not np.any(qdot[-1])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["end"] == "SIGTERM"
    assert "ticks in" in out
