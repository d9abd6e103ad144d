"""``shellguide sim-robot``: a simulated robot and person behind the live UDP protocol.

The process plays the robot side of docs/live.md: it sends a STATE, waits for the COMMAND that
answers it (at most ``max_wait`` seconds, then it sends a new STATE anyway), holds that command
until the next one, and so on, in real time. Between two STATEs the world advances over the
elapsed wall-clock time under the held command (:mod:`shellguide.live.simworld`): the kinematic
hand of eqs. 30-33, or the scenario's MuJoCo physics model (``--physics`` or
``simulation: physics``).

It counts, from the robot's side, every COMMAND received, lost (a gap in its ``seq``),
reordered or duplicated (a ``seq`` not above the last), malformed, and whether each answered
the latest STATE; the counts are printed as JSON on stdout at exit (and written to ``--stats``).
It exits on the loop's FINAL command, on SIGTERM/SIGINT, or after ``idle_timeout`` s without a
command.
"""

from __future__ import annotations

import json
import os
import select
import socket
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from shellguide.live.simworld import make_world
from shellguide.live.wire_protocol import FLAG_FINAL, Command, DecodeError, Layout
from shellguide.model.robot import Robot
from shellguide.runtime.signals import StopRequest
from shellguide.scenarios.scenario import Scenario

__all__ = ["layout_of", "serve"]


def layout_of(robot: Robot, key: bytes = b"") -> Layout:
    """The message layout of ``robot``, its messages signed with ``key``."""
    return Layout(robot.nq, robot.nv, tuple(s.n_dofs for s in robot.shells.values()), key)


def serve(
    scenario: Scenario,
    host: str,
    port: int,
    *,
    session: int | None = None,
    seq_start: int = 1,
    max_wait: float = 0.05,
    idle_timeout: float = 5.0,
    record: Path | None = None,
    physics: bool = False,
    key: bytes = b"",
    stop: StopRequest | None = None,
) -> dict[str, Any]:
    """Run the simulated robot against a loop listening at ``host:port``; the counts.

    ``physics``: the scenario's MuJoCo model instead of the kinematic hand (also chosen by the
    scenario's ``simulation: physics``), :mod:`shellguide.live.simworld`. ``key``: the
    shared key every message is signed with. ``stop``: it ends when this is requested (the
    command connects it to SIGTERM/SIGINT; no handler is installed here).
    """
    robot = scenario.robot
    layout = layout_of(robot, key)
    world = make_world(scenario, physics)
    qdot = np.zeros(robot.nv)
    session = int.from_bytes(os.urandom(4), "little") if session is None else session
    counts: Counter[str] = Counter()
    stop = StopRequest() if stop is None else stop
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((host, port))
    rows: list[str] = []
    seq = seq_start
    last_cmd_seq = -1
    last_cmd_time = t0 = time.perf_counter()
    max_step = np.zeros(robot.nv)
    end = "idle_timeout"
    while not stop.requested:
        world.advance(qdot, time.perf_counter() - t0)
        _send_state(sock, layout, world, session, seq, counts)
        sent_seq = seq
        seq += 1
        received = _wait_commands(sock, layout, max_wait, counts)
        now = time.perf_counter()
        if not received:
            if now - last_cmd_time > idle_timeout:
                break
            continue
        last_cmd_time = now
        cmd, last_cmd_seq = _latest_command(received, last_cmd_seq, sent_seq, counts)
        if cmd is None:
            continue
        new = np.array(cmd.qdot)
        np.maximum(max_step, np.abs(new - qdot), out=max_step)
        world.advance(qdot, now - t0)  # the old command held until now
        qdot = new
        if record is not None:
            rows.append(",".join(f"{v:.9g}" for v in (now - t0, cmd.flags, *new)))
        if cmd.flags & FLAG_FINAL:
            end = "final"
            break
    else:
        end = str(stop.signal)
    sock.close()
    if record is not None:
        head = ",".join(["t", "flags", *(f"qdot_{j}" for j in robot.joint_names)])
        record.write_text("\n".join([head, *rows]) + "\n")
    return {
        "end": end,
        "session": session,
        "elapsed_s": time.perf_counter() - t0,
        "counts": dict(counts),
        "max_command_step": max_step.tolist(),
        "final_q": world.sense()[0].tolist(),
        "world": type(world).__name__,
        "final_qdot": qdot.tolist(),
    }


def _send_state(
    sock: socket.socket, layout: Layout, world: Any, session: int, seq: int, counts: Counter[str]
) -> None:
    """Send the world's sensed state as STATE ``seq`` (stamped now)."""
    q, measured, readings = world.sense()
    stamp = time.monotonic()
    shells = len(layout.shell_dofs)
    data = layout.encode_state(session, seq, stamp, q, measured, readings, [stamp] * shells)
    try:
        sock.send(data)
    except OSError:
        counts["send_error"] += 1  # no listener yet (ICMP port unreachable)
    counts["states_sent"] += 1


def _latest_command(
    received: list[Command], last_seq: int, sent_seq: int, counts: Counter[str]
) -> tuple[Command | None, int]:
    """The newest in-order COMMAND of ``received`` (or ``None``) and the last ``seq`` seen;
    counts the lost, reordered, duplicated, superseded and stale ones."""
    cmd = None
    for c in received:
        counts["commands"] += 1
        if c.seq <= last_seq:
            counts["reordered" if c.seq < last_seq else "duplicate"] += 1
            continue
        if last_seq >= 0 and c.seq > last_seq + 1:
            counts["lost"] += c.seq - last_seq - 1
        last_seq = c.seq
        cmd = c
    if cmd is not None:
        if len(received) > 1:
            counts["superseded"] += len(received) - 1
        if cmd.ack_seq != sent_seq:
            counts["stale_ack"] += 1  # answered an earlier STATE than the latest
    return cmd, last_seq


def _wait_commands(
    sock: socket.socket, layout: Layout, timeout: float, counts: Counter[str]
) -> list[Command]:
    """The valid COMMANDs that arrive within ``timeout`` s (all that wait once one came)."""
    deadline = time.perf_counter() + timeout
    out: list[Command] = []
    while True:
        remaining = 0.0 if out else deadline - time.perf_counter()
        if remaining < 0:
            return out
        ready, _, _ = select.select([sock], [], [], remaining)
        if not ready:
            return out
        try:
            data = sock.recv(65536)
        except InterruptedError:
            continue
        except OSError:  # ICMP port unreachable: the loop is not (yet) listening
            counts["recv_error"] += 1
            if not out:
                time.sleep(min(0.001, max(0.0, deadline - time.perf_counter())))
            continue
        try:
            out.append(layout.decode_command(data))
        except DecodeError as exc:
            counts[f"bad_command_{exc.kind}"] += 1


def write_stats(stats: dict[str, Any], path: Path | None) -> None:
    """Print the counts as JSON (and write them to ``path``)."""
    text = json.dumps(stats, indent=2)
    if path is not None:
        path.write_text(text + "\n")
    print(text, flush=True)
