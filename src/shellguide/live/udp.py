"""``udp://HOST:PORT``: the loop listens for STATE datagrams and answers with COMMANDs.

The robot side is the client: it sends a STATE whenever it has one (typically at its own
control rate) from a socket of its choice. The driver locks onto the address of the first
accepted STATE (the *peer*) and sends every COMMAND there; a STATE from any other address is
refused (``foreign_peer``, reported once per address) until the peer has been silent for longer
than ``resync_after`` (the state timeout: by then the loop brakes), so another process cannot
take the robot over or silence it. Port 0 picks a free port (printed at start).

Receiving is bounded per tick: :meth:`UdpDriver.poll` reads for at most ``receive_budget``
seconds (and :data:`MAX_READS_PER_POLL` datagrams), a :meth:`~UdpDriver.prefetch` call during
the loop's wait for at most :data:`PREFETCH_SLICE`; the newest fresh STATE wins.
"""

from __future__ import annotations

import math
import socket
import time
from collections import Counter
from urllib.parse import urlsplit

import numpy as np

from shellguide.core.exposure import exposure_warning
from shellguide.live.driver import Array, Driver, DriverState
from shellguide.live.sequencing import SequenceGate
from shellguide.live.wire_protocol import MAX_DATAGRAM, DecodeError, Layout, State

__all__ = ["UdpDriver", "parse_udp_uri"]

#: Requested socket receive buffer (bytes).
RECEIVE_BUFFER = 4 << 20
#: Datagrams read per poll at most (a flood cannot make one tick arbitrarily long).
MAX_READS_PER_POLL = 256
#: Seconds a :meth:`UdpDriver.prefetch` call reads at most (the loop's wait calls it again).
PREFETCH_SLICE = 50e-6
#: Datagrams between two looks at the clock while draining.
_CLOCK_EVERY = 8
#: Datagrams read from the listening socket per tick while the peer is heard.
_LISTENER_READS = 4
#: A reading stamp this far ahead of its state's stamp (s) is flagged ``reading_future``.
FUTURE_TOLERANCE = 1e-3


def parse_udp_uri(uri: str) -> tuple[str, int]:
    """``udp://HOST:PORT`` to ``(host, port)``; ``ValueError`` saying what is valid."""
    parts = urlsplit(uri)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != "udp" or not parts.hostname or port is None or parts.path not in ("", "/"):
        raise ValueError(f"{uri!r} is not udp://HOST:PORT (e.g. udp://127.0.0.1:47000)")
    return parts.hostname, port


class UdpDriver(Driver):
    """The UDP protocol driver (docs/live.md).

    Parameters
    ----------
    host, port
        Address to listen on.
    layout
        The robot's message layout.
    shells
        Shell names in the robot file's order (the readings' order in a STATE).
    resync_after
        See :class:`~shellguide.live.sequencing.SequenceGate`.
    session
        This side's session id (sent in every COMMAND).
    receive_budget
        Seconds one :meth:`poll` may spend reading datagrams (the loop sets a share of its
        period, ``LiveSettings.receive_share``).
    """

    def __init__(
        self,
        host: str,
        port: int,
        layout: Layout,
        shells: tuple[str, ...],
        resync_after: float,
        session: int = 0,
        receive_budget: float = math.inf,
    ) -> None:
        self.host, self.port = host, port
        self.resync_after = resync_after
        self.receive_budget = receive_budget
        self.layout = layout
        self.counters: Counter[str] = Counter()
        self.gate = SequenceGate(resync_after, self.counters)
        self.session = session
        self._slices: list[tuple[str, int, int, int]] = []
        start = 0
        for i, (name, n) in enumerate(zip(shells, layout.shell_dofs, strict=True)):
            self._slices.append((name, start, start + n, i))
            start += n
        self._sock: socket.socket | None = None
        self._peer_sock: socket.socket | None = None  # connected to the peer
        self._listener_left = _LISTENER_READS
        self._buf = bytearray(65536)
        self._peer: tuple[str, int] | None = None
        self._peer_heard = -math.inf  # when the peer's last accepted STATE arrived
        self._refused: set[tuple[str, int]] = set()
        self._notices: list[str] = []
        self._best: tuple[State, tuple[str, int], float] | None = None
        self._seq = 0

    @property
    def address(self) -> tuple[str, int]:
        """The bound ``(host, port)``."""
        if self._sock is None:
            return self.host, self.port
        host, port = self._sock.getsockname()[:2]
        return str(host), int(port)

    def open(self) -> None:
        """Bind the socket (non-blocking)."""
        try:
            # First without SO_REUSEPORT: a port another loop listens on is refused, as
            # without it (it picks the port too, for port 0)
            probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                probe.bind((self.host, self.port))
                port = int(probe.getsockname()[1])
            finally:
                probe.close()
            self._sock = _bound(self.host, port)
        except OSError as exc:
            raise OSError(f"cannot listen on udp://{self.host}:{self.port}: {exc}") from exc

    def _lock(self, peer: tuple[str, int]) -> None:
        """Serve ``peer`` from now on through a socket connected to it: the kernel delivers
        the peer's datagrams there and everything else to the listening socket, so a flood
        from other addresses costs the loop nothing while the peer is heard."""
        if self._peer_sock is not None:
            self._peer_sock.close()
            self._peer_sock = None
        self._peer = peer
        if not hasattr(socket, "SO_REUSEPORT"):
            return  # (not Linux/BSD: the listening socket serves, the peer check filters)
        try:
            sock = _bound(*self.address)
            sock.connect(peer)
        except OSError:
            self.counters["peer_socket_error"] += 1
            return
        self._peer_sock = sock

    def describe(self) -> str:
        host, port = self.address
        return f"udp://{host}:{port}"

    def exposure_warning(self) -> str | None:
        """The one-line warning when other machines can reach the port (not loopback)."""
        return exposure_warning(
            "live",
            self.describe(),
            self.host,
            "can send STATE datagrams and read the commands; only a sender holding the key "
            "is obeyed (docs/live.md, 'Authentication')",
        )

    def prefetch(self, now: float) -> None:
        """Receive and decode what has arrived (called while the loop waits for its tick),
        for at most :data:`PREFETCH_SLICE` seconds."""
        self._drain(now, now + PREFETCH_SLICE)

    def notices(self) -> list[str]:
        """Lines to report since the last call (refused takeover attempts)."""
        out, self._notices = self._notices, []
        return out

    def _drain(self, now: float, until: float) -> None:
        """Read the peer's datagrams, then the listening socket's (while the peer is heard,
        at most :data:`_LISTENER_READS` of them: enough to notice a takeover attempt), until
        none is left, ``until`` (perf_counter s) has passed or :data:`MAX_READS_PER_POLL`
        were read; keep the newest fresh STATE of the peer."""
        budget = [MAX_READS_PER_POLL]
        if self._peer_sock is not None:
            self._read(self._peer_sock, now, until, budget)
        if self._sock is not None and budget[0] > 0:
            if now - self._peer_heard <= self.resync_after:  # (per tick: reset by poll)
                budget[0] = min(budget[0], self._listener_left)
                self._listener_left -= budget[0]
            self._read(self._sock, now, until, budget)

    def _read(self, sock: socket.socket, now: float, until: float, budget: list[int]) -> None:
        c = self.counters
        buf = self._buf
        layout = self.layout
        clock = time.perf_counter
        while budget[0] > 0:
            budget[0] -= 1
            if budget[0] % _CLOCK_EVERY == 0 and clock() > until:
                c["budget_exhausted"] += 1
                budget[0] = 0
                return
            try:
                n, peer = sock.recvfrom_into(buf)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # e.g. ICMP port unreachable reported on Linux: not a message
                c["socket_error"] += 1
                continue
            c["received"] += 1
            if peer != self._peer and now - self._peer_heard <= self.resync_after:
                self._refuse(peer)
                continue
            if n > MAX_DATAGRAM:
                c["oversized"] += 1
                continue
            try:
                state = layout.decode_state(bytes(buf[:n]))
            except DecodeError as exc:
                c[exc.kind] += 1
                continue
            if not self.gate.accept(state.session, state.seq, now, state.stamp):
                continue
            if self._best is not None:
                c["superseded"] += 1
            if peer != self._peer:
                if self._peer is not None:
                    c["peer_changes"] += 1
                    self._notices.append(
                        f"new robot address {_addr(peer)} after {_addr(self._peer)} was "
                        "silent for longer than the state timeout"
                    )
                self._lock(peer)
            self._peer_heard = now
            self._best = (state, peer, now)

    def _refuse(self, peer: tuple[str, int]) -> None:
        self.counters["foreign_peer"] += 1
        if peer not in self._refused and len(self._refused) < 64:
            self._refused.add(peer)
            assert self._peer is not None
            self._notices.append(
                f"refused datagrams from {_addr(peer)}: the robot at {_addr(self._peer)} is "
                "being served (takeover refused)"
            )

    def poll(self, now: float) -> DriverState | None:
        """Drain pending datagrams (for at most ``receive_budget`` s); the newest fresh one
        since the last poll (``received``: when it was read from the socket)."""
        self._drain(now, now + self.receive_budget)
        self._listener_left = _LISTENER_READS
        if self._best is None:
            return None
        best, _, received = self._best
        self._best = None
        readings = {}
        ages = {}
        for name, a, b, i in self._slices:
            readings[name] = best.readings[a:b]
            age = best.stamp - best.reading_stamps[i]
            # a reading stamped ahead of its state (another clock, int64 max) is no reading:
            # -inf marks it (reading_future), inf an unusable stamp (reading_stale)
            if not -FUTURE_TOLERANCE <= age < math.inf:
                age = -math.inf if age < 0 else math.inf
            ages[name] = age
        return DriverState(
            best.seq,
            best.session,
            received,
            np.array(best.q),
            np.array(best.qdot),
            readings,
            ages,
            best.halt,
        )

    def send(self, qdot: Array, flags: int, ack_seq: int, now: float) -> bool:
        """Send one COMMAND to the last peer; ``False`` if none is known yet."""
        sock = self._peer_sock or self._sock
        if sock is None or self._peer is None:
            return False
        self._seq += 1
        data = self.layout.encode_command(self.session, self._seq, now, ack_seq, qdot, flags)
        try:
            sock.sendto(data, self._peer) if sock is self._sock else sock.send(data)
        except OSError:
            self.counters["send_error"] += 1
            return False
        self.counters["sent"] += 1
        return True

    def close(self) -> None:
        for sock in (self._peer_sock, self._sock):
            if sock is not None:
                sock.close()
        self._sock = self._peer_sock = None


def _bound(host: str, port: int) -> socket.socket:
    """A non-blocking UDP socket bound to ``host:port``, with a large receive buffer (a loop
    the OS did not schedule for a while finds what arrived meanwhile; capped by
    net.core.rmem_max) and ``SO_REUSEPORT`` (for the socket connected to the peer)."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER)
        if hasattr(socket, "SO_REUSEPORT"):
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        sock.bind((host, port))
    except OSError:
        sock.close()
        raise
    sock.setblocking(False)
    return sock


def _addr(peer: tuple[str, int]) -> str:
    return f"{peer[0]}:{peer[1]}"
