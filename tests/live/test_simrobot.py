"""``shellguide live --driver sim://``: the loop against a separate sim-robot process."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tests.live.support import ROBOT, write_config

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
