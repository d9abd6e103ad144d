"""Issue 21, round 3, item 7: the robot cannot be taken over. Messages are signed with a
shared key (required beyond loopback), and the driver locks onto one robot address."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import numpy as np
import pytest
from tests.live.support import KEY

from shellguide.cli import main
from shellguide.live.auth import KEY_ENV
from shellguide.live.udp import UdpDriver
from shellguide.live.wire_protocol import STATE_HALT, Layout

ROOT = Path(__file__).resolve().parents[2]
ROBOT = str(ROOT / "configs" / "robot_5dof.yaml")
SCENARIO = str(ROOT / "scenarios" / "two_shells.yaml")
LAYOUT = Layout(5, 5, (3, 3), KEY.encode())
Q = [0.0, np.pi, 0.0, np.pi / 2, 0.0]


def _fails(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err


def test_a_key_is_required_and_no_auth_is_loopback_only(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.delenv(KEY_ENV)
    assert KEY_ENV in _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://0.0.0.0:0", "--no-auth")
    assert "--no-auth: 0.0.0.0 is not a loopback address" in err
    short = tmp_path / "key"
    short.write_text("short\n")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--key-file", str(short))
    assert "the key has 5 bytes; at least 16" in err
    err = _fails(capsys, "sim-robot", SCENARIO, "--connect", "127.0.0.1:9")
    assert KEY_ENV in err


@pytest.mark.parametrize(
    ("option", "value"), [("--session", "99999999999"), ("--session", "-1"), ("--seq-start", "-5")]
)
def test_sim_robot_out_of_range_ids_are_one_line(
    capsys: pytest.CaptureFixture[str], option: str, value: str
) -> None:
    """Round 3: a struct.error traceback."""
    err = _fails(capsys, "sim-robot", SCENARIO, "--connect", "127.0.0.1:9", option, value)
    assert f"{option} {value}: must be an integer in" in err


def _driver() -> UdpDriver:
    driver = UdpDriver("127.0.0.1", 0, LAYOUT, ("link3", "link5"), resync_after=0.05)
    driver.open()
    return driver


def _state(session: int, seq: int, flags: int = 0) -> bytes:
    now = time.monotonic()
    return LAYOUT.encode_state(session, seq, now, Q, [0.0] * 5, [0.0] * 6, [now, now], flags)


def _poll_until(driver: UdpDriver, want: int) -> list[int]:
    """Poll until ``want`` states were accepted (generous deadline); their sessions."""
    sessions: list[int] = []
    deadline = time.monotonic() + 20.0
    while len(sessions) < want and time.monotonic() < deadline:
        state = driver.poll(time.perf_counter())
        if state is not None:
            sessions.append(state.session)
        time.sleep(0.001)
    return sessions


def test_a_takeover_is_refused_logged_and_never_silences_the_robot() -> None:
    """Round 3: one HALT STATE with a new session from another local port silenced the robot
    for 2 s (no braking ramp, no FINAL) and its 1,998 STATEs were dropped as stale_session."""
    driver = _driver()
    robot, intruder = (socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2))
    try:
        for s in (robot, intruder):
            s.connect(driver.address)
            s.settimeout(10.0)
        robot.send(_state(7, 1))
        assert _poll_until(driver, 1) == [7]
        intruder.send(_state(99, 1, STATE_HALT))  # signed with the key, even
        for seq in range(2, 6):
            robot.send(_state(7, seq))
            assert _poll_until(driver, 1) == [7]  # the robot is still served
        assert driver.counters["foreign_peer"] == 1 and driver.counters["stale_session"] == 0
        notices = driver.notices()
        assert len(notices) == 1 and "takeover refused" in notices[0]
        # Commands still go to the robot, not to the intruder.
        assert driver.send(np.zeros(5), 0, 5, 0.0)
        assert LAYOUT.decode_command(robot.recv(2048)).ack_seq == 5
    finally:
        robot.close()
        intruder.close()
        driver.close()


def test_another_key_is_dropped_as_auth() -> None:
    driver = _driver()
    other = Layout(5, 5, (3, 3), b"not the shared key, 16+ bytes")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.connect(driver.address)
        now = time.monotonic()
        sock.send(other.encode_state(1, 1, now, Q, [0.0] * 5, [0.03] + [0.0] * 5, [now] * 2))
        sock.send(_state(2, 1))
        assert _poll_until(driver, 1) == [2]
        assert driver.counters["auth"] == 1
    finally:
        sock.close()
        driver.close()
