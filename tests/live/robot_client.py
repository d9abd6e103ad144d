"""A scripted robot for the watchdog tests: a separate process speaking the live protocol.

Usage: ``python robot_client.py MODE --port P --out RESULT.json [options]`` (the paper robot)

Modes
-----
push
    Send STATEs at ``--rate`` with the link3 shell pushed (``--reading``) for ``--push-time`` s,
    then stay silent for ``--silent-time`` s (still receiving), then exit. With
    ``--until-final`` keep pushing until the loop's FINAL command arrives.
garbage
    Send STATEs with every reading zero at ``--rate`` for ``--push-time`` s and, spread over
    that time, ``--garbage`` invalid datagrams built to ask for motion (see ``_garbage``).

The result file holds every COMMAND received (``t`` on this process's perf_counter, flags,
qdot) and what was sent (``last_state_t``, counts by garbage kind).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import random
import socket
import struct
import sys
import time
from pathlib import Path

# The protocol module alone (numpy only): no start-up cost of Pinocchio in this process.
_PROTOCOL = Path(__file__).resolve().parents[2] / "src/shellguide/live/wire_protocol.py"
_spec = importlib.util.spec_from_file_location("sg_live_protocol", _PROTOCOL)
assert _spec is not None and _spec.loader is not None
P = importlib.util.module_from_spec(_spec)
sys.modules["sg_live_protocol"] = P
_spec.loader.exec_module(P)
DecodeError, Layout, decode_command = P.DecodeError, P.Layout, P.decode_command
#: The shared key (the tests set it in the environment of both sides).
KEY = os.environ.get("SHELLGUIDE_LIVE_KEY", "").encode()

#: The paper robot (configs/robot_5dof.yaml): 5 joints, two 3-DOF shells.
NQ, SHELL_DOFS = 5, (3, 3)

KINDS = (
    "random", "magic", "version", "type", "short", "auth", "layout", "nonfinite",
    "oversized", "replay", "duplicate", "length",
)  # fmt: skip


def _recrc(body: bytes) -> bytes:
    """Re-sign an altered message (so that only the alteration makes it invalid)."""
    return body[: -P.TAG_SIZE] + P.sign(KEY, body[: -P.TAG_SIZE])


def _garbage(kind: str, valid: bytes, push: bytes, old_push: bytes, rng: random.Random) -> bytes:
    """An invalid datagram of ``kind``; ``push`` is a valid-looking STATE asking for motion."""
    if kind == "random":
        return rng.randbytes(rng.randint(0, 1400))
    if kind == "magic":
        return _recrc(b"XGLV" + push[4:])
    if kind == "version":
        return _recrc(push[:4] + struct.pack("<H", 1) + push[6:])
    if kind == "type":
        return _recrc(push[:6] + struct.pack("<H", 2) + push[8:])
    if kind == "short":
        return push[: rng.randint(0, 35)]
    if kind == "auth":
        i = rng.randint(8, len(push) - 17)  # past magic, version and type
        return push[:i] + bytes([push[i] ^ 0xFF]) + push[i + 1 :]
    if kind == "layout":
        other = Layout(4, 4, (3,), KEY)
        return other.encode_state(1, 10**9, 0.0, [0] * 4, [0] * 4, [0.03, 0, 0], [0.0])
    if kind == "nonfinite":
        i = 32 + 8  # q[0]
        return _recrc(push[:i] + struct.pack("<d", math.nan) + push[i + 8 :])
    if kind == "oversized":
        return push + bytes(1500)
    if kind == "replay":
        return old_push  # a real, older STATE of this session (lower seq) asking for motion
    if kind == "duplicate":
        return push  # same session and seq as the valid STATE just sent, but pushed
    if kind == "length":
        return _recrc(push[: -P.TAG_SIZE] + bytes(8) + push[-P.TAG_SIZE :])
    raise ValueError(kind)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["push", "garbage"])
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--push-time", type=float, default=0.5)
    ap.add_argument("--silent-time", type=float, default=0.5)
    ap.add_argument("--reading", type=float, default=0.02)
    ap.add_argument("--session", type=int, default=None)
    ap.add_argument("--seq-start", type=int, default=1)
    ap.add_argument("--garbage", type=int, default=10_000)
    ap.add_argument("--until-final", action="store_true")
    args = ap.parse_args()

    layout = Layout(NQ, NQ, SHELL_DOFS, KEY)
    rng = random.Random(1234)
    session = args.session if args.session is not None else rng.getrandbits(32)
    q = [0.0, math.pi, 0.0, math.pi / 2, 0.0]
    nr, ns = layout.nr, layout.ns
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect(("127.0.0.1", args.port))
    sock.setblocking(False)
    commands: list[list[float]] = []
    counts = dict.fromkeys(KINDS, 0)
    seq = args.seq_start
    period = 1.0 / args.rate
    t0 = time.perf_counter()
    last_state_t = t0
    got_final = False
    sent_garbage = 0
    old_push = b""

    def state(reading: float, s: int) -> bytes:
        readings = [reading] + [0.0] * (nr - 1)
        now = time.monotonic()
        return layout.encode_state(session, s, now, q, [0.0] * NQ, readings, [now] * ns)

    def receive() -> None:
        nonlocal got_final
        while True:
            try:
                data = sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue
            try:
                cmd = decode_command(data, KEY)
            except DecodeError:
                continue
            commands.append([time.perf_counter(), cmd.flags, *cmd.qdot])
            if cmd.flags & 2:
                got_final = True

    k = 0
    while True:
        now = time.perf_counter()
        pushing = now - t0 < args.push_time or (args.until_final and not got_final)
        # a late wake-up past the push time still sends every garbage datagram (loaded machine)
        pushing = pushing or (args.mode == "garbage" and sent_garbage < args.garbage)
        if got_final or (not pushing and now - t0 >= args.push_time + args.silent_time):
            break
        if pushing:
            reading = args.reading if args.mode == "push" else 0.0
            try:
                sock.send(state(reading, seq))
                if args.mode == "garbage":
                    push = state(0.03, seq)
                    last_tick = now - t0 + 2 * period >= args.push_time
                    share = int(args.garbage * (now - t0) / args.push_time) + 1
                    due = args.garbage if last_tick else min(args.garbage, share)
                    while sent_garbage < due:
                        kind = KINDS[sent_garbage % len(KINDS)]
                        if kind == "replay" and not old_push:
                            kind = "random"
                        sock.send(_garbage(kind, b"", push, old_push, rng))
                        counts[kind] += 1
                        sent_garbage += 1
                    if seq % 10 == 0:
                        old_push = push
            except OSError:
                pass
            last_state_t = time.perf_counter()
            seq += 1
        receive()
        k += 1
        time.sleep(max(0.0, t0 + k * period - time.perf_counter()))
    receive()
    sock.close()
    result = {
        "commands": commands,
        "last_state_t": last_state_t,
        "garbage": counts,
        "garbage_sent": sent_garbage,
        "final": got_final,
        "last_seq": seq - 1,
    }
    with open(args.out, "w") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
