"""Ctrl-C and SIGTERM ask the live loop to stop: it brakes, sends a final zero, closes the log.

A second signal while braking asks for an immediate stop (the final zero command is sent at
once, which may exceed the acceleration limits: it is the operator's explicit choice).
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["StopRequest", "stop_on_signals"]


class StopRequest:
    """Set by a signal handler (or by :meth:`request`); read by the loop each tick."""

    def __init__(self) -> None:
        self.requested = False
        self.forced = False
        self.signal: str | None = None

    def request(self, name: str = "request") -> None:
        """Ask for a stop (a second request forces it)."""
        if self.requested:
            self.forced = True
        self.requested = True
        if self.signal is None:
            self.signal = name


@contextmanager
def stop_on_signals(stop: StopRequest) -> Iterator[StopRequest]:
    """SIGINT and SIGTERM call ``stop.request`` inside the block; old handlers restored after."""

    def handler(signum: int, frame: FrameType | None) -> None:
        stop.request(signal.Signals(signum).name)

    previous: dict[signal.Signals, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        previous[sig] = signal.signal(sig, handler)
    try:
        yield stop
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
