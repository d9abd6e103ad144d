"""Killed sweeps lose no more than promised (issue 21 item 4): a real ``shellguide sweep``,
in this process or on a local Dask cluster, with chunks far longer than ``--flush-seconds``,
killed by SIGKILL, SIGINT and SIGTERM once some cells have finished.

Which cells had finished, and when, comes from ``SHELLGUIDE_SWEEP_TRACE`` (a line per cell,
appended where it ran once its rows were handed on). Before issue 21 a chunk's cells reached
the writer only when the whole chunk ended: every kill below lost every finished cell.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tests.sweep.helpers import write_sweep

from shellguide.sweep import store

FLUSH_S = 1.0
#: Allowance, beyond --flush-seconds, for the event's trip and the part's write on a machine
#: loaded four times over (the promise itself is the flush interval).
SLACK_S = 0.5


def _finished(trace: Path) -> dict[int, float]:
    if not trace.is_file():
        return {}
    out = {}
    for line in trace.read_text().splitlines():
        cell, stamp = line.split()
        out[int(cell)] = float(stamp)
    return out


def _wait(condition, timeout: float, what: str) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


#: SIGINT and SIGTERM end the same way in the client (a KeyboardInterrupt: sweep_cli turns
#: SIGTERM into one), so on a Dask cluster, whose difference is where the cells run, SIGKILL
#: and SIGTERM are enough; in-process every signal is tried.
KILLS = [
    ("in-process", signal.SIGKILL),
    ("in-process", signal.SIGINT),
    ("in-process", signal.SIGTERM),
    ("dask", signal.SIGKILL),
    ("dask", signal.SIGTERM),
]


@pytest.mark.parametrize(("where", "signum"), KILLS)
def test_a_killed_sweep_keeps_its_finished_cells(
    tmp_path: Path, where: str, signum: signal.Signals
) -> None:
    axes = {"push": {"linear": [0, 360], "n": 60, "endpoint": False}, "method": ["dls", "qp"]}
    sweep = write_sweep(tmp_path, axes, set={"duration": 0.1})  # 120 cells of 100 ticks
    out, trace = tmp_path / "out", tmp_path / "trace.txt"
    workers = ["--workers", "0"] if where == "in-process" else ["--workers", "2"]
    cmd = [sys.executable, "-m", "shellguide.cli", "sweep", str(sweep), "--out", str(out),
           *workers, "--chunk", "60", "--flush-seconds", str(FLUSH_S),
           "--no-progress"]  # fmt: skip
    env = {**os.environ, "SHELLGUIDE_SWEEP_TRACE": str(trace)}
    run = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    try:
        # some cells finished, the oldest of them well beyond the flush interval
        _wait(lambda: len(_finished(trace)) >= 4, 240, "finished cells")
        first = min(_finished(trace).values())
        _wait(lambda: time.time() > first + FLUSH_S + SLACK_S + 0.5, 60, "time")
        assert run.poll() is None, "the sweep ended before the kill"
        killed_at = time.time()
        run.send_signal(signum)
        _, err = run.communicate(timeout=120)
    finally:
        with contextlib.suppress(ProcessLookupError):  # a SIGKILLed client's Dask workers
            os.killpg(run.pid, signal.SIGKILL)
    finished = {c: t for c, t in _finished(trace).items() if t < killed_at}
    on_disk = store.done_cells(out)
    assert 120 > len(finished) >= 4
    if signum == signal.SIGKILL:
        must = {c for c, t in finished.items() if t < killed_at - FLUSH_S - SLACK_S}
        assert must, "the kill should come after some cells had time to be written"
    else:
        assert run.returncode == 130, err
        must = set(finished)
    lost = sorted(must - on_disk)
    assert not lost, f"{len(lost)} finished cells lost: {lost} ({len(on_disk)} on disk)"
