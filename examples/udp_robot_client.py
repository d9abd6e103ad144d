"""A minimal robot driver for ``shellguide live --driver udp://HOST:PORT`` (plain Python).

Standard library only: adapt ``read_robot`` and ``apply_command`` to your robot's API and run
it next to the robot. As shipped it drives a fake robot that integrates the commands and whose
link-3 shell is pushed for two seconds, so it can be tried as it is::

    export SHELLGUIDE_LIVE_KEY=$(python -c 'import secrets; print(secrets.token_hex(16))')
    shellguide live configs/robot_5dof.yaml --driver udp://127.0.0.1:47000 &
    python examples/udp_robot_client.py --port 47000

Both sides sign every message with the shared key (HMAC-SHA256, from ``--key-file`` or the
environment variable ``SHELLGUIDE_LIVE_KEY``; ``--no-auth`` on both sides, loopback only, signs
with the empty key). The message layout (protocol version 2) is documented in docs/live.md; this
file implements it independently of shellguide. Each cycle: read the robot, send a STATE,
apply the newest COMMAND received. A COMMAND with the FINAL flag is the last one (zero): the
loop has stopped.

Your robot's controller must itself stop the robot if commands stop arriving (a watchdog of its
own, e.g. 50 ms): shellguide cannot brake a robot it can no longer reach.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import hmac
import math
import os
import socket
import struct
import sys
import time

MAGIC, VERSION, STATE, COMMAND = b"SGLV", 2, 1, 2
STATE_HALT = 1
FLAG_FINAL = 2
HEADER = "<4sHHIIQq"  # magic, version, type, session, flags, seq, stamp_ns
TAG = 16  # bytes of HMAC-SHA256 that end every message


def tag(key: bytes, body: bytes) -> bytes:
    """The message tag: HMAC-SHA256 of ``body`` under the shared ``key``, first 16 bytes."""
    return hmac.digest(key, body, hashlib.sha256)[:TAG]


def encode_state(
    session: int,
    seq: int,
    q: list[float],
    qdot: list[float],
    shells: list[list[float]],
    halt: bool = False,
    key: bytes = b"",
) -> bytes:
    """A STATE datagram: ``shells`` holds each shell's reading, in the robot file's order."""
    now = time.monotonic_ns()
    readings = [x for shell in shells for x in shell]
    fmt = f"{HEADER}HHHH{len(q)}d{len(qdot)}d{len(readings)}d{len(shells)}q"
    body = struct.pack(
        fmt,
        MAGIC, VERSION, STATE, session, STATE_HALT if halt else 0, seq, now,
        len(q), len(qdot), len(readings), len(shells),
        *q, *qdot, *readings, *([now] * len(shells)),  # when each shell was read
    )  # fmt: skip
    return body + tag(key, body)


def decode_command(
    data: bytes, nv: int, key: bytes = b""
) -> tuple[int, int, int, list[float]] | None:
    """``(session, seq, flags, qdot)`` of a valid COMMAND for ``nv`` joints, else ``None``."""
    size = struct.calcsize(HEADER) + 16 + 8 * nv + TAG
    if len(data) != size or not hmac.compare_digest(tag(key, data[:-TAG]), data[-TAG:]):
        return None
    magic, version, kind, session, flags, seq, _stamp = struct.unpack_from(HEADER, data)
    if magic != MAGIC or version != VERSION or kind != COMMAND:
        return None
    qdot = list(struct.unpack_from(f"<{nv}d", data, struct.calcsize(HEADER) + 16))
    if not all(map(math.isfinite, qdot)):
        return None
    return session, seq, flags, qdot


class FakeRobot:
    """Stands in for your robot: integrates the joint velocities it is given."""

    def __init__(self, q: list[float]) -> None:
        self.q = list(q)
        self.qdot = [0.0] * len(q)
        self.t0 = self.t = time.perf_counter()

    def read_robot(self) -> tuple[list[float], list[float], list[list[float]]]:
        """ADAPT: joint positions, measured velocities and shell readings from your hardware."""
        now = time.perf_counter()
        self.q = [q + v * (now - self.t) for q, v in zip(self.q, self.qdot, strict=True)]
        self.t = now
        push = 0.01 if now - self.t0 < 2.0 else 0.0  # 1 cm along x of the link-3 shell, 2 s
        return self.q, self.qdot, [[push, 0.0, 0.0], [0.0, 0.0, 0.0]]

    def apply_command(self, qdot: list[float]) -> None:
        """ADAPT: send the joint-velocity command to your robot's controller."""
        self.qdot = qdot


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--rate", type=float, default=1000.0, help="STATEs per second")
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--key-file", help="the shared key (default: $SHELLGUIDE_LIVE_KEY)")
    ap.add_argument("--no-auth", action="store_true", help="no key (loopback only)")
    args = ap.parse_args()
    if args.no_auth:
        key = b""
    elif args.key_file:
        with open(args.key_file, "rb") as f:
            key = f.read().rstrip(b"\r\n")
    else:
        key = os.environ.get("SHELLGUIDE_LIVE_KEY", "").encode()
    if not args.no_auth and len(key) < 16:
        sys.exit("no key of 16 bytes or more: set SHELLGUIDE_LIVE_KEY or --key-file (or --no-auth)")

    robot = FakeRobot([0.0, math.pi, 0.0, math.pi / 2, 0.0])
    session = int.from_bytes(os.urandom(4), "little")  # new at every start: see resync
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((args.host, args.port))
    sock.setblocking(False)
    seq, last_cmd, period = 1, (None, 0), 1.0 / args.rate
    t_next = t0 = time.perf_counter()
    while time.perf_counter() - t0 < args.duration:
        q, qdot, shells = robot.read_robot()
        with contextlib.suppress(OSError):  # nobody listening yet
            sock.send(encode_state(session, seq, q, qdot, shells, key=key))
        seq += 1
        while True:  # apply the newest valid command, ignore anything else
            try:
                cmd = decode_command(sock.recv(2048), len(q), key)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue
            # Newer than the last one applied, or from a restarted shellguide (new session).
            if cmd is not None and (cmd[0] != last_cmd[0] or cmd[1] > last_cmd[1]):
                last_cmd = (cmd[0], cmd[1])
                robot.apply_command(cmd[3])
                if cmd[2] & FLAG_FINAL:
                    print(f"final command received; q = {[round(x, 4) for x in robot.q]}")
                    return
        t_next += period
        time.sleep(max(0.0, t_next - time.perf_counter()))
    robot.apply_command([0.0] * len(robot.q))
    print(f"done; q = {[round(x, 4) for x in robot.q]}")


if __name__ == "__main__":
    main()
