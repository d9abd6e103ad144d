"""``--scheduler``: the address checked, and the listener probed, before Dask sees it.

Dask turns a malformed address into a 53-line traceback and a non-Dask listener into an
attempt to allocate a 3 EiB frame (issue 21 item 9). :func:`check_scheduler` parses
``tcp://HOST[:PORT]`` (port 8786 when absent, as Dask's), resolves the host, connects, and
reads the first frame header a Dask scheduler sends on every new connection (its
handshake): a listener that sends nothing within the timeout, or a header no handshake has,
is not a Dask scheduler. Every problem is one line naming ``--scheduler``.
"""

from __future__ import annotations

import socket
import struct
from urllib.parse import urlsplit

__all__ = ["DEFAULT_PORT", "SchedulerAddressError", "check_scheduler"]

DEFAULT_PORT = 8786

#: A Dask handshake is a few hundred bytes; anything beyond this in the first header is not.
_MAX_HANDSHAKE_BYTES = 1 << 24


class SchedulerAddressError(ValueError):
    """``--scheduler`` is malformed, unreachable or not a Dask scheduler."""


def _parse(address: str) -> tuple[str, int]:
    fail = f"--scheduler {address!r}"
    if address.startswith("tls://"):
        raise SchedulerAddressError(
            f"{fail}: TLS addresses need a Dask security configuration this command cannot "
            "take; use tcp://HOST:PORT (for example through an SSH tunnel)"
        )
    if not address.startswith("tcp://"):
        raise SchedulerAddressError(f"{fail}: expected tcp://HOST:PORT")
    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise SchedulerAddressError(f"{fail}: expected tcp://HOST:PORT ({exc})") from None
    if not host:
        raise SchedulerAddressError(f"{fail}: no host; expected tcp://HOST:PORT")
    if parts.path not in ("", "/") or parts.query or parts.fragment:
        raise SchedulerAddressError(f"{fail}: expected tcp://HOST:PORT and nothing after it")
    return host, DEFAULT_PORT if port is None else port


def check_scheduler(address: str, timeout: float = 10.0) -> str:
    """Check that ``address`` is a reachable Dask scheduler; returns the address for Dask.

    Raises
    ------
    SchedulerAddressError
        One line naming ``--scheduler``: malformed, a host that does not resolve, nothing
        listening, or a listener that does not speak Dask's protocol.
    """
    host, port = _parse(address)
    fail = f"--scheduler {address!r}"
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise SchedulerAddressError(f"{fail}: cannot resolve host {host!r} ({exc})") from None
    try:
        family, kind, proto, _, sockaddr = infos[0]
        with socket.socket(family, kind, proto) as sock:
            sock.settimeout(timeout)
            sock.connect(sockaddr)
            header = b""
            while len(header) < 8:
                data = sock.recv(8 - len(header))
                if not data:
                    break
                header += data
    except TimeoutError:
        raise SchedulerAddressError(
            f"{fail}: no Dask scheduler answered at {host}:{port} within {timeout:.0f} s"
        ) from None
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise SchedulerAddressError(
            f"{fail}: cannot connect to {host}:{port} ({reason}); is `dask scheduler` running?"
        ) from None
    if len(header) < 8 or not 0 < struct.unpack("<Q", header)[0] <= _MAX_HANDSHAKE_BYTES:
        raise SchedulerAddressError(
            f"{fail}: {host}:{port} does not speak Dask's protocol (not a Dask scheduler)"
        )
    bracketed = f"[{host}]" if ":" in host else host
    return f"tcp://{bracketed}:{port}"
