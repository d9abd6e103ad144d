"""The live loop's target on loopback: 1 kHz for 10 s against ``shellguide sim-robot``.

Runs ``shellguide live configs/robot_5dof.yaml --driver sim://scenarios/two_shells.yaml``
``--repeats`` times for each ``--spin`` setting and reports, per run, what the loop measured
of itself (compute time p50/p99/max, wake-up jitter, deadline misses) and what the simulated
robot counted (commands lost, reordered, answering an older state). The machine, its load
average before and after each run, and the median of a bare ``Controller.step`` on the same
robot in this process (the baseline the loop's compute time is compared with) are reported too.

Targets (issue 15): no lost or reordered command, p99 compute < 0.3 ms, misses < 0.1 %.

    python -m benchmarks.live_loopback [--duration 10] [--repeats 3] [--spin 0.0002,0.001]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import shellguide as sg

ROOT = Path(__file__).resolve().parent.parent
ROBOT = ROOT / "configs" / "robot_5dof.yaml"
SCENARIO = ROOT / "scenarios" / "two_shells.yaml"


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def bare_step_median(n: int = 3000) -> float:
    """Median seconds of ``Controller.step`` in a tight loop (both shells pushed)."""
    robot = sg.load_robot(ROBOT)
    ctrl = sg.Controller(robot)
    q = np.array([0.0, np.pi - 0.3, 0.0, np.pi / 2, 0.0])
    readings = {"link3": np.array([0.01, 0.0, 0.0]), "link5": np.array([0.0, 0.005, 0.0])}
    times = []
    for _ in range(n):
        t = time.perf_counter()
        ctrl.step(q, readings, 0.001)
        times.append(time.perf_counter() - t)
    return statistics.median(times[n // 10 :])


def live_command(cfg: Path, duration: float, summary: Path) -> list[str]:
    """``shellguide live`` on the paper robot against ``sim-robot`` for ``duration`` s, with the
    live configuration ``cfg``, writing its summary to ``summary`` (also benchmarks.live_flood)."""
    return [
        sys.executable, "-m", "shellguide.cli", "live", str(ROBOT),
        "--driver", f"sim://{SCENARIO}", "--config", str(cfg),
        "--duration", str(duration), "--summary", str(summary),
    ]  # fmt: skip


def one_run(duration: float, rate: float, spin: float, fifo: int | None) -> dict[str, Any]:
    """One live run; its summary plus the load around it."""
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "live.yaml"
        text = f"live:\n  rate: {rate}\n  spin: {spin}\n  status_interval: 0\n"
        if fifo is not None:
            text += f"  fifo_priority: {fifo}\n"
        cfg.write_text(text)
        summary = Path(tmp) / "summary.json"
        load_before = os.getloadavg()
        cmd = live_command(cfg, duration, summary)
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=duration + 60)
        if proc.returncode not in (0, 3):  # 3: the verdict failed (the numbers say why)
            raise RuntimeError(f"live failed: {proc.stderr}")
        out: dict[str, Any] = json.loads(summary.read_text())
        out["load_before"] = load_before
        out["load_after"] = os.getloadavg()
        out["spin"] = spin
        out["fifo"] = fifo
        return out


def _row(r: dict[str, Any]) -> str:
    c, j, sim = r["compute"], r["jitter"], r.get("sim_robot", {}).get("counts", {})
    return (
        f"spin {r['spin'] * 1e3:5.2f} ms fifo {r['fifo']}  ticks {r['ticks']:6d}  "
        f"compute p50/p99/max "
        f"{c['p50_us']:5.0f}/{c['p99_us']:5.0f}/{c['max_us']:7.0f} us  jitter p99/max "
        f"{j['p99_us']:5.0f}/{j['max_us']:7.0f} us  misses {r['deadline_misses']}+"
        f"{r['skipped_ticks']} skipped ({100 * r['deadline_miss_fraction']:.3f}%)  "
        f"lost {sim.get('lost', 0)} reordered {sim.get('reordered', 0)} "
        f"stale_ack {sim.get('stale_ack', 0)}  load {r['load_before'][0]:.2f}->"
        f"{r['load_after'][0]:.2f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--spin", default="0.0002,0.001", help="comma-separated spin settings (s)")
    ap.add_argument("--json", type=Path, help="write every run's summary here")
    ap.add_argument(
        "--fifo", type=int, help="run the loop under SCHED_FIFO at this priority (needs root)"
    )
    args = ap.parse_args()
    spins = [float(s) for s in args.spin.split(",")]
    base = bare_step_median()
    print(f"machine: {_cpu()}, {os.cpu_count()} CPUs, {platform.platform()}")
    print(f"uptime load average now: {os.getloadavg()}")
    print(f"baseline: bare Controller.step median {base * 1e6:.1f} us (this process)")
    runs = []
    for rep in range(args.repeats):
        for spin in spins:  # interleaved, so load changes hit every setting alike
            r = one_run(args.duration, args.rate, spin, args.fifo)
            r["repeat"] = rep
            runs.append(r)
            print(_row(r), flush=True)
    for spin in spins:
        mine = [r for r in runs if r["spin"] == spin]
        p50 = statistics.median(r["compute"]["p50_us"] for r in mine)
        print(
            f"spin {spin * 1e3:.2f} ms: median over runs of compute p50 {p50:.0f} us "
            f"({p50 / (base * 1e6):.1f}x the bare step), p99 "
            f"{statistics.median(r['compute']['p99_us'] for r in mine):.0f} us, misses "
            f"{100 * statistics.median(r['deadline_miss_fraction'] for r in mine):.3f}%"
        )
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(
            json.dumps({"baseline_step_s": base, "cpu": _cpu(), "runs": runs}, indent=2) + "\n"
        )


if __name__ == "__main__":
    main()
