"""Helpers of the live tests: start ``shellguide live`` and scripted robots as processes."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "configs" / "robot_5dof.yaml"
CLIENT = Path(__file__).resolve().parent / "robot_client.py"
#: The shared key of the tests (both sides read it from the environment).
KEY = "shellguide-tests-0123456789abcdef"
#: Test settings: a low rate (the properties do not depend on it), no status lines, no spin.
RATE = 200.0
TIMEOUT = 0.05


def write_config(path: Path, **live: Any) -> Path:
    """A live configuration file with the test defaults, ``live`` overriding them."""
    settings = {
        "rate": RATE,
        "state_timeout": TIMEOUT,
        "reading_timeout": TIMEOUT,
        "status_interval": 0,
        "spin": 0,
        "log_flush": 0.05,
        # these tests make the loop brake on purpose: the verdict has its own tests
        "max_miss_fraction": 1.0,
        "max_braking_fraction": 1.0,
        **live,
    }
    lines = ["live:"] + [f"  {k}: {v}" for k, v in settings.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def start_live(tmp: Path, *extra: str, **live: Any) -> tuple[subprocess.Popen[str], int]:
    """``shellguide live`` on udp://127.0.0.1:0; the process and the port it listens on."""
    cfg = write_config(tmp / "live.yaml", **live)
    cmd = [
        sys.executable, "-m", "shellguide.cli", "live", str(ROBOT),
        "--driver", "udp://127.0.0.1:0", "--config", str(cfg),
        "--log", str(tmp / "live.csv"), "--summary", str(tmp / "summary.json"), *extra,
    ]  # fmt: skip
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "SHELLGUIDE_LIVE_KEY": KEY}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stderr is not None
    for line in proc.stderr:
        if "waiting for the robot on udp://" in line:
            return proc, int(line.rsplit(":", 1)[1])
    raise AssertionError(f"live did not start: {proc.communicate()}")


def run_client(tmp: Path, mode: str, port: int, name: str, *args: str) -> subprocess.Popen[str]:
    """Start the scripted robot; its result goes to ``tmp/name.json``."""
    cmd = [
        sys.executable, str(CLIENT), mode, "--port", str(port),
        "--out", str(tmp / f"{name}.json"), *args,
    ]  # fmt: skip
    return subprocess.Popen(cmd, text=True, env={**os.environ, "SHELLGUIDE_LIVE_KEY": KEY})


def client_result(tmp: Path, name: str) -> dict[str, Any]:
    """The scripted robot's result file."""
    return json.loads((tmp / f"{name}.json").read_text())  # type: ignore[no-any-return]


def finish(proc: subprocess.Popen[str], timeout: float = 20.0) -> tuple[int, str, str]:
    """Wait for a process; its exit status, stdout and the rest of its stderr."""
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def read_log(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The CSV log's header and rows (every row must have every column)."""
    text = path.read_text()
    assert text.endswith("\n"), "the log ends inside a row"
    rows = [r for r in csv.reader(text.splitlines()) if r]  # blank lines pad to page ends
    header = rows[0]
    for r in rows[1:]:
        assert len(r) == len(header), f"row of {len(r)} fields, header has {len(header)}"
    return header, [dict(zip(header, r, strict=True)) for r in rows[1:]]


def wait_until_driving(log: Path, timeout: float = 60.0) -> None:
    """Block until the loop's log shows a non-zero command (the robot is being driven)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if log.exists():
            lines = log.read_text().splitlines()[1:]
            header = log.read_text().splitlines()[0].split(",") if lines else []
            cols = [i for i, h in enumerate(header) if h.startswith("qdot_joint")]
            for line in filter(None, lines):
                fields = line.split(",")
                if len(fields) == len(header) and any(float(fields[i]) != 0 for i in cols):
                    return
        time.sleep(0.05)
    raise AssertionError("the loop never drove the robot")


def qdot_of(rows: list[dict[str, str]], joints: list[str]) -> np.ndarray:
    """The commanded joint velocities of the log rows (N x nv)."""
    return np.array([[float(r[f"qdot_{j}"]) for j in joints] for r in rows])


def udp_backlog(port: int) -> int:
    """Bytes waiting in the receive queue of the UDP socket bound to ``port`` (Linux's
    /proc/net/udp); 0 once the loop has read every datagram sent to it."""
    total = 0
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                fields = line.split()
                if int(fields[1].rsplit(":", 1)[1], 16) == port:
                    total += int(fields[4].split(":")[1], 16)
    return total
