"""``shellguide live --driver sim://``: the loop against a separate sim-robot process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

from tests.live.support import ROBOT, wait_until_driving, write_config

ROOT = Path(__file__).resolve().parents[2]


def test_live_against_sim_robot_no_lost_or_reordered_command(tmp_path: Path) -> None:
    cfg = write_config(tmp_path / "live.yaml", rate=250)
    scenario = ROOT / "scenarios" / "two_shells.yaml"
    summary = tmp_path / "summary.json"
    cmd = [
        sys.executable, "-m", "shellguide.cli", "live", str(ROBOT),
        "--driver", f"sim://{scenario}", "--config", str(cfg), "--duration", "0.6",
        "--summary", str(summary),
    ]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    s = json.loads(summary.read_text())
    sim = s["sim_robot"]
    assert sim["end"] == "final"  # it exited on the loop's FINAL command
    counts = sim["counts"]
    assert counts.get("lost", 0) == 0 and counts.get("reordered", 0) == 0
    assert counts["commands"] == s["driver_counters"]["sent"]
    assert s["driver_counters"]["accepted"] > 100
    # The person moved the link-3 shell: the robot moved, and came back to rest.
    q0 = [0.0, 3.14159265, 0.0, 1.57079633, 0.0]
    assert max(abs(a - b) for a, b in zip(sim["final_q"], q0, strict=True)) > 0.01
    assert not any(sim["final_qdot"])
    assert "sim-robot" in proc.stdout


def test_ctrl_c_to_the_process_group_reaches_the_loop_and_sim_robot_ends_on_final(
    tmp_path: Path,
) -> None:
    """A terminal's Ctrl-C is SIGINT to the whole foreground process group: sim-robot, in its
    own session, must not die with it but receive the braking steps and exit on FINAL."""
    cfg = write_config(tmp_path / "live.yaml", rate=250)
    scenario = ROOT / "scenarios" / "two_shells.yaml"
    summary, log = tmp_path / "summary.json", tmp_path / "live.csv"
    cmd = [
        sys.executable, "-m", "shellguide.cli", "live", str(ROBOT),
        "--driver", f"sim://{scenario}", "--config", str(cfg), "--summary", str(summary),
        "--log", str(log),
    ]  # fmt: skip
    # The run is the leader of its own process group, as a shell's foreground job is.
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        wait_until_driving(log)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "SIGINT: braking to rest" in err
    sim = json.loads(summary.read_text())["sim_robot"]
    assert sim["end"] == "final", sim  # not "SIGINT": it was not in the signalled group
    assert not any(sim["final_qdot"])
