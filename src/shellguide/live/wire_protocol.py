"""The live driver protocol, version 2: signed binary UDP messages between a robot and
``shellguide``.

Every message is one UDP datagram, little-endian, at most :data:`MAX_DATAGRAM` bytes::

    header (32 bytes)            struct '<4sHHIIQq'
      magic      4s   b"SGLV"
      version    u16  2 (:data:`VERSION`)
      type       u16  1 = STATE (robot -> shellguide), 2 = COMMAND (shellguide -> robot)
      session    u32  chosen at random by the sender when it starts (resynchronisation)
      flags      u32  STATE: bit 0 HALT; COMMAND: the FLAG_* bits below
      seq        u64  the sender's sequence number, +1 per message
      stamp_ns   i64  the sender's monotonic clock when the message was made (ns)
    STATE body                   struct '<HHHH', then arrays
      nq, nv, nr, ns  u16        joint positions, velocities, reading numbers, shells
      q          nq x f64        joint positions (rad or m)
      qdot       nv x f64        measured joint velocities
      readings   nr x f64        every shell's reading, shells in the robot file's order, each
                                 in its DOF order (default [tx, ty, rz]; m and rad)
      reading_stamp_ns  ns x i64 when each shell was read, on the sender's clock (ns)
    COMMAND body                 struct '<QHHI', then the array
      ack_seq    u64             the STATE ``seq`` this command answers (0: none yet)
      nv         u16
      reserved   u16 + u32       zero
      qdot       nv x f64        joint-velocity command (rad/s or m/s)
    tag          16 bytes        HMAC-SHA256 of every byte before it under the shared key,
                                 truncated to 16 bytes (:data:`TAG_SIZE`); version 1 had a
                                 CRC-32 here

A receiver drops (counts, never acts on) any datagram that is too short or too long, has the
wrong magic, version or type, a length that does not match its counts, a bad tag (``auth``:
another key, or altered on the way), counts that
do not match the robot (``layout``), or a non-finite ``q``/``qdot`` (a non-finite shell reading
is passed on: the controller then ignores that shell, see docs/live.md).
"""

from __future__ import annotations

import hashlib
import hmac
import math
import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "COMMAND",
    "FLAG_BRAKING",
    "FLAG_FINAL",
    "FLAG_HALT",
    "FLAG_OVERRUN",
    "FLAG_SHUTDOWN",
    "FLAG_STATE_TIMEOUT",
    "HEADER",
    "MAGIC",
    "MAX_DATAGRAM",
    "STATE",
    "STATE_HALT",
    "TAG_SIZE",
    "VERSION",
    "Command",
    "DecodeError",
    "Layout",
    "State",
    "check_tag",
    "decode_command",
    "encode_command",
    "sign",
]

MAGIC = b"SGLV"
VERSION = 2
STATE = 1
COMMAND = 2
#: Largest datagram either side sends or accepts (one Ethernet frame's UDP payload).
MAX_DATAGRAM = 1472

#: STATE flag: the robot asks shellguide to stop (e-stop, deadman released); it brakes.
STATE_HALT = 1 << 0
#: COMMAND flags: the command is a braking step, and why.
FLAG_BRAKING = 1 << 0
FLAG_FINAL = 1 << 1  # the last command of the run (zero); the loop has ended
FLAG_STATE_TIMEOUT = 1 << 2
FLAG_OVERRUN = 1 << 3
FLAG_HALT = 1 << 4
FLAG_SHUTDOWN = 1 << 5

HEADER = struct.Struct("<4sHHIIQq")
_STATE_COUNTS = struct.Struct("<HHHH")
_COMMAND_HEAD = struct.Struct("<QHHI")
#: Bytes of the truncated HMAC-SHA256 tag that ends every message.
TAG_SIZE = 16

Array = NDArray[np.float64]


class DecodeError(ValueError):
    """A datagram that is not a valid message; ``kind`` names the drop counter."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True, slots=True)
class State:
    """A decoded STATE message (times in seconds on the sender's clock)."""

    session: int
    seq: int
    flags: int
    stamp: float
    q: tuple[float, ...]
    qdot: tuple[float, ...]
    readings: tuple[float, ...]
    reading_stamps: tuple[float, ...]

    @property
    def halt(self) -> bool:
        """Whether the robot asks for a stop."""
        return bool(self.flags & STATE_HALT)


@dataclass(frozen=True, slots=True)
class Command:
    """A decoded COMMAND message."""

    session: int
    seq: int
    flags: int
    stamp: float
    ack_seq: int
    qdot: tuple[float, ...]


class Layout:
    """The message sizes of one robot: ``nq``, ``nv`` and its shells' DOF counts.

    Parameters
    ----------
    nq, nv
        Joint position and velocity counts.
    shell_dofs
        DOF count of each shell, in the robot file's order.
    key
        The shared key every message is signed with (:func:`sign`; ``b""``: integrity only,
        no authentication, allowed on loopback only, see docs/live.md).
    """

    def __init__(self, nq: int, nv: int, shell_dofs: tuple[int, ...], key: bytes = b"") -> None:
        self.nq, self.nv = nq, nv
        self.key = key
        self.shell_dofs = shell_dofs
        self.nr = sum(shell_dofs)
        self.ns = len(shell_dofs)
        self._state = struct.Struct(
            f"<4sHHIIQqHHHH{nq}d{nv}d{self.nr}d{self.ns}q"
        )  # everything but the tag
        self._command = struct.Struct(f"<4sHHIIQqQHHI{nv}d")
        self.state_size = self._state.size + TAG_SIZE
        self.command_size = self._command.size + TAG_SIZE
        if self.state_size > MAX_DATAGRAM:
            raise ValueError(
                f"a STATE message of this robot ({self.state_size} bytes) exceeds "
                f"{MAX_DATAGRAM} bytes"
            )

    # ------------------------------------------------------------------ STATE
    def encode_state(
        self,
        session: int,
        seq: int,
        stamp: float,
        q: object,
        qdot: object,
        readings: object,
        reading_stamps: object,
        flags: int = 0,
    ) -> bytes:
        """One STATE datagram (times in seconds, sent as integer nanoseconds)."""
        body = self._state.pack(
            MAGIC,
            VERSION,
            STATE,
            session,
            flags,
            seq,
            _ns(stamp),
            self.nq,
            self.nv,
            self.nr,
            self.ns,
            *_floats(q, self.nq, "q"),
            *_floats(qdot, self.nv, "qdot"),
            *_floats(readings, self.nr, "readings"),
            *(_ns(s) for s in _floats(reading_stamps, self.ns, "reading_stamps")),
        )
        return body + sign(self.key, body)

    def decode_state(self, data: bytes) -> State:
        """Parse a STATE datagram of this robot; :class:`DecodeError` names what is wrong."""
        _check_frame(data, STATE)
        if len(data) != self.state_size:
            counts = _counts_hint(data)
            raise DecodeError(
                "length" if counts is None or counts == self._counts() else "layout",
                f"STATE of {len(data)} bytes{'' if counts is None else f' with counts {counts}'}; "
                f"this robot's is {self.state_size} bytes with counts {self._counts()}",
            )
        check_tag(self.key, data)
        fields = self._state.unpack_from(data)
        if fields[7:11] != self._counts():
            raise DecodeError(
                "layout", f"STATE counts {fields[7:11]}; this robot's are {self._counts()}"
            )
        i = 11
        q = fields[i : i + self.nq]
        i += self.nq
        qdot = fields[i : i + self.nv]
        i += self.nv
        readings = fields[i : i + self.nr]
        i += self.nr
        stamps = tuple(s * 1e-9 for s in fields[i : i + self.ns])
        # A finite sum means finite entries (an inf or nan propagates); only an overflow of
        # finite entries needs the per-entry test.
        finite = math.isfinite(sum(q)) and math.isfinite(sum(qdot))
        if not finite and not all(map(math.isfinite, q + qdot)):
            raise DecodeError("nonfinite", "STATE with a non-finite q or qdot")
        return State(fields[3], fields[5], fields[4], fields[6] * 1e-9, q, qdot, readings, stamps)

    def _counts(self) -> tuple[int, int, int, int]:
        return (self.nq, self.nv, self.nr, self.ns)

    # ------------------------------------------------------------------ COMMAND
    def encode_command(
        self, session: int, seq: int, stamp: float, ack_seq: int, qdot: object, flags: int = 0
    ) -> bytes:
        """One COMMAND datagram."""
        return encode_command(
            session, seq, stamp, ack_seq, qdot, flags, self._command, self.nv, self.key
        )

    def decode_command(self, data: bytes) -> Command:
        """Parse a COMMAND datagram of this robot."""
        cmd = decode_command(data, self.key)
        if len(cmd.qdot) != self.nv:
            raise DecodeError("layout", f"COMMAND for {len(cmd.qdot)} joints; expected {self.nv}")
        return cmd


def encode_command(
    session: int,
    seq: int,
    stamp: float,
    ack_seq: int,
    qdot: object,
    flags: int = 0,
    packer: struct.Struct | None = None,
    nv: int | None = None,
    key: bytes = b"",
) -> bytes:
    """One COMMAND datagram signed with ``key`` (``packer``/``nv``: a precompiled layout, see
    :class:`Layout`)."""
    values = _floats(qdot, nv, "qdot")
    if packer is None:
        packer = struct.Struct(f"<4sHHIIQqQHHI{len(values)}d")
    body = packer.pack(
        MAGIC,
        VERSION,
        COMMAND,
        session,
        flags,
        seq,
        _ns(stamp),
        ack_seq,
        len(values),
        0,
        0,
        *values,
    )
    return body + sign(key, body)


def decode_command(data: bytes, key: bytes = b"") -> Command:
    """Parse any COMMAND datagram signed with ``key`` (its joint count is read from it)."""
    _check_frame(data, COMMAND)
    head = HEADER.size + _COMMAND_HEAD.size
    if len(data) < head + TAG_SIZE:
        raise DecodeError("length", f"COMMAND of {len(data)} bytes is shorter than its header")
    ack_seq, nv, _, _ = _COMMAND_HEAD.unpack_from(data, HEADER.size)
    if len(data) != head + 8 * nv + TAG_SIZE:
        raise DecodeError("length", f"COMMAND of {len(data)} bytes does not hold {nv} joints")
    check_tag(key, data)
    _, _, _, session, flags, seq, stamp = HEADER.unpack_from(data)
    qdot = struct.unpack_from(f"<{nv}d", data, head)
    if not all(map(math.isfinite, qdot)):
        raise DecodeError("nonfinite", "COMMAND with a non-finite qdot")
    return Command(session, seq, flags, stamp * 1e-9, ack_seq, qdot)


def _check_frame(data: bytes, expected: int) -> None:
    n = len(data)
    if n > MAX_DATAGRAM:
        raise DecodeError("oversized", f"datagram of {n} bytes > {MAX_DATAGRAM}")
    if n < HEADER.size + TAG_SIZE:
        raise DecodeError("short", f"datagram of {n} bytes is shorter than a header")
    if data[:4] != MAGIC:
        raise DecodeError("magic", f"magic {bytes(data[:4])!r}, expected {MAGIC!r}")
    version, kind = struct.unpack_from("<HH", data, 4)
    if version != VERSION:
        raise DecodeError("version", f"protocol version {version}; this is version {VERSION}")
    if kind != expected:
        raise DecodeError("type", f"message type {kind}, expected {expected}")


def sign(key: bytes, body: bytes | memoryview) -> bytes:
    """The tag that ends a message: HMAC-SHA256 of ``body`` under ``key``, first
    :data:`TAG_SIZE` bytes (RFC 2104; truncation as in RFC 4868)."""
    return hmac.digest(key, body, hashlib.sha256)[:TAG_SIZE]


def check_tag(key: bytes, data: bytes) -> None:
    """:class:`DecodeError` ``auth`` unless ``data`` ends with its tag under ``key``
    (compared in constant time)."""
    if not hmac.compare_digest(sign(key, memoryview(data)[:-TAG_SIZE]), data[-TAG_SIZE:]):
        raise DecodeError("auth", "bad message tag (another key, or altered on the way)")


def _counts_hint(data: bytes) -> tuple[int, ...] | None:
    if len(data) < HEADER.size + _STATE_COUNTS.size:
        return None
    return tuple(_STATE_COUNTS.unpack_from(data, HEADER.size))


def _ns(seconds: float) -> int:
    """Seconds to integer nanoseconds (a non-finite or out-of-range time becomes int64 min)."""
    if not math.isfinite(seconds) or abs(seconds) > 9.2e9:
        return -(2**63)
    return round(seconds * 1e9)


def _floats(values: object, n: int | None, name: str) -> list[float]:
    out: list[float] = np.asarray(values, dtype=np.float64).ravel().tolist()
    if n is not None and len(out) != n:
        raise ValueError(f"{name} must hold {n} numbers, got {len(out)}")
    return out
