"""The live loop under a UDP flood: 1 kHz against ``sim-robot`` while another local process
sends ``--pps`` datagrams per second (default 50,000) to the loop's port.

Each run is ``shellguide live configs/robot_5dof.yaml --driver sim://scenarios/two_shells.yaml``
for ``--duration`` s; a flood run starts the flooder once the loop is listening. The flood is
STATE-sized datagrams signed with another key (``--kind foreign``, the default: refused at
the peer lock before any decoding) or random bytes (``--kind random``). Runs without and with
the flood alternate, so that a change of the machine's load hits both alike. Reported per run:
deadlines met (1 - deadline miss fraction), compute p50/p99, the flood rate achieved, what
the driver counted, the load average before and after.

Target (issue 21): >= 95 % of deadlines met at 1 kHz under 50k packets/s on a quiet machine.

    python -m benchmarks.live_flood [--duration 6] [--repeats 2] [--pps 50000]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.live_loopback import live_command
from shellguide.live.wire_protocol import Layout

ROOT = Path(__file__).resolve().parent.parent


def flood(port: int, pps: float, duration: float, kind: str, out: Path) -> None:
    """Send ``pps`` datagrams per second to ``127.0.0.1:port`` for ``duration`` s (in bursts
    every millisecond); the count sent goes to ``out``."""
    layout = Layout(5, 5, (3, 3), b"an attacker's key, not the loop's")
    rng = random.Random(1)
    now = time.monotonic()
    forged = layout.encode_state(1, 1, now, [0.0] * 5, [0.0] * 5, [0.03] + [0.0] * 5, [now] * 2)
    packets = [forged if kind == "foreign" else rng.randbytes(len(forged)) for _ in range(64)]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    sent, t0 = 0, time.perf_counter()
    while (t := time.perf_counter() - t0) < duration:
        due = int(pps * t)
        while sent < due:
            with contextlib.suppress(OSError):  # (a full buffer: BlockingIOError)
                sock.sendto(packets[sent % 64], ("127.0.0.1", port))
            sent += 1
        time.sleep(0.0005)
    out.write_text(json.dumps({"sent": sent, "seconds": time.perf_counter() - t0}))


def one_run(duration: float, pps: float, kind: str) -> dict[str, Any]:
    """One live run (``pps`` 0: no flood); its summary plus the load and the flood rate."""
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "live.yaml"
        cfg.write_text("live:\n  rate: 1000\n  status_interval: 0\n")
        summary = Path(tmp) / "summary.json"
        load_before = os.getloadavg()
        cmd = live_command(cfg, duration, summary)
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        proc = subprocess.Popen(
            cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env
        )
        assert proc.stderr is not None
        port = None
        for line in proc.stderr:
            if "waiting for the robot on" in line:
                port = int(line.rsplit(":", 1)[1])
                break
        flooder = None
        result = Path(tmp) / "flood.json"
        if pps > 0 and port is not None:
            flooder = subprocess.Popen(
                [sys.executable, "-m", "benchmarks.live_flood", "--flood-to", str(port),
                 "--pps", str(pps), "--duration", str(duration + 1.0), "--kind", kind,
                 "--flood-out", str(result)],
                cwd=ROOT,
            )  # fmt: skip
        proc.communicate(timeout=duration + 60)
        if flooder is not None:
            flooder.wait(timeout=duration + 30)
        if proc.returncode not in (0, 3):
            raise RuntimeError(f"live failed with status {proc.returncode}")
        out: dict[str, Any] = json.loads(summary.read_text())
        out["load"] = (load_before[0], os.getloadavg()[0])
        out["pps"] = pps
        if result.exists():
            f = json.loads(result.read_text())
            out["flood_pps"] = f["sent"] / f["seconds"]
        return out


def _row(r: dict[str, Any]) -> str:
    c = r["compute"]
    counters = r["driver_counters"]
    return (
        f"flood {r.get('flood_pps', 0):7.0f} pkt/s  ticks {r['ticks']:5d}  deadlines met "
        f"{100 * (1 - r['deadline_miss_fraction']):6.2f}%  compute p50/p99 "
        f"{c['p50_us']:5.0f}/{c['p99_us']:5.0f} us  braking {r['braking_ticks']}  "
        f"accepted {counters.get('accepted', 0)} foreign {counters.get('foreign_peer', 0)} "
        f"budget cut {counters.get('budget_exhausted', 0)}  load {r['load'][0]:.2f}->"
        f"{r['load'][1]:.2f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--pps", type=float, default=50_000.0)
    ap.add_argument("--kind", choices=["foreign", "random"], default="foreign")
    ap.add_argument("--json", type=Path, help="write every run's summary here")
    ap.add_argument("--flood-to", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--flood-out", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.flood_to is not None:
        flood(args.flood_to, args.pps, args.duration, args.kind, args.flood_out)
        return
    print(f"{os.cpu_count()} CPUs, load average now {os.getloadavg()}")
    runs = []
    for _ in range(args.repeats):
        for pps in (0.0, args.pps):  # alternate: load changes hit both alike
            r = one_run(args.duration, pps, args.kind)
            runs.append(r)
            print(_row(r), flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(runs, indent=2) + "\n")


if __name__ == "__main__":
    main()
