"""The one-line warning of a command that listens on an address other machines can reach.

``shellguide view`` (its web page) and ``shellguide live`` (its UDP port) both print it; neither
protocol has authentication.
"""

from __future__ import annotations

import ipaddress

__all__ = ["exposure_warning", "is_loopback"]


def is_loopback(host: str) -> bool:
    """Whether ``host`` only accepts connections from this machine (a wildcard such as
    ``0.0.0.0`` and any host name but ``localhost`` do not)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def exposure_warning(command: str, where: str, host: str, consequence: str) -> str | None:
    """``"<command>: warning: listening on <where>: anyone who can reach this address
    <consequence>; use it only on a network you trust (default: 127.0.0.1)"``, or ``None``
    when ``host`` is a loopback address."""
    if is_loopback(host):
        return None
    return (
        f"{command}: warning: listening on {where}: anyone who can reach this address "
        f"{consequence}; use it only on a network you trust (default: 127.0.0.1)"
    )
