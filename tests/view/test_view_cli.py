"""``shellguide view`` as a user runs it: serves the page, stops cleanly on Ctrl-C."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("viser", reason="the view extra (viser) is not installed")

ROOT = Path(__file__).resolve().parents[2]


def _serve_then_interrupt(args: list[str]) -> tuple[str, str, int]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "shellguide.cli", "view", *args, "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = None
        end = time.monotonic() + 60.0
        assert proc.stdout is not None
        while url is None and time.monotonic() < end:
            line = proc.stdout.readline()
            if not line and proc.poll() is not None:
                break
            found = re.search(r"shellguide view: (http://\S+)", line)
            url = found.group(1) if found else None
        assert url is not None, proc.stderr.read() if proc.stderr else ""
        assert url.startswith("http://127.0.0.1:")  # the default bind address
        with urllib.request.urlopen(url, timeout=10) as page:
            html = page.read().decode()
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=20)
        return html, err, proc.returncode
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_replay_command_serves_and_stops(result_dir: Path) -> None:
    html, err, code = _serve_then_interrupt([str(result_dir)])
    assert "<html" in html.lower()
    assert code == 0, err
    assert "warning" not in err  # loopback: no exposure warning


def test_live_command_on_all_interfaces_warns(tmp_path: Path) -> None:
    robot = ROOT / "configs" / "robot_5dof.yaml"
    html, err, code = _serve_then_interrupt(
        ["--live", str(robot), "--q0", "0 pi 0 pi/2 0", "--host", "0.0.0.0", "--realtime"]
    )
    assert "<html" in html.lower()
    assert code == 0, err
    assert "listening on 0.0.0.0" in err and "without a password" in err
