"""Starting the viser server: host and port checks, the warning for a non-local address."""

from __future__ import annotations

import socket
from typing import Any

from shellguide.core.exposure import exposure_warning as _exposure_warning
from shellguide.view.view_errors import ViewError

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "exposure_warning", "free_port", "start_server"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080


def free_port(host: str = DEFAULT_HOST) -> int:
    """A TCP port free on ``host`` right now (for tests and ``--port 0``)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def exposure_warning(host: str) -> str | None:
    """The warning printed when the page is reachable from other machines, else None."""
    return _exposure_warning(
        "shellguide view",
        host,
        host,
        "can open the page without a password, see the robot and, in --live mode, drive the "
        "simulated controller",
    )


def start_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> Any:
    """A running ``viser.ViserServer`` on ``host:port`` (port 0: any free one).

    Raises
    ------
    ViewError
        viser is not installed, the port is out of range or taken, or the host is invalid.
    """
    try:
        import viser
    except ImportError:
        raise ViewError(
            "the 3-D view needs viser: pip install 'shellguide[view]' (or pip install viser)"
        ) from None
    if not 0 <= port <= 65535:
        raise ViewError(f"--port {port}: give a TCP port in 0..65535 (0: any free port)")
    try:
        socket.getaddrinfo(host, None)
    except socket.gaierror:
        raise ViewError(f"--host {host!r}: not an address of this machine") from None
    if port == 0:
        port = free_port(host)
    else:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((host, port))
            except OSError as exc:
                raise ViewError(
                    f"--host {host} --port {port}: cannot listen there ({exc.strerror}); "
                    "choose another --port (0: any free port)"
                ) from None
    return viser.ViserServer(host=host, port=port, verbose=False)


def server_url(server: Any) -> str:
    """The page's address on this machine (a wildcard host is opened through loopback)."""
    host = server.get_host()
    if host in ("0.0.0.0", "::", ""):
        host = "127.0.0.1"
    return f"http://{host}:{server.get_port()}"
