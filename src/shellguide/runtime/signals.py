"""Signal handlers for a block, restored when it ends (the one signal setup of shellguide).

:func:`handle_signals` installs one handler for some signals and puts back what each replaced
when the block ends, however it ends. :func:`stop_on_signals` is the live loop's use of it:
Ctrl-C and SIGTERM ask the loop to stop (it brakes, sends a final zero, closes the log); a
second signal while braking asks for an immediate stop (the final zero command is sent at
once, which may exceed the acceleration limits: it is the operator's explicit choice).
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["StopRequest", "handle_signals", "stop_on_signals"]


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
def handle_signals(
    handler: Callable[[int, FrameType | None], Any],
    signals: Iterable[signal.Signals] = (signal.SIGINT, signal.SIGTERM),
) -> Iterator[None]:
    """``handler`` for ``signals`` inside the block; the handlers they replaced restored after
    (in the main thread only, as Python requires)."""
    previous: dict[signal.Signals, Any] = {}
    try:
        for sig in signals:
            previous[sig] = signal.signal(sig, handler)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextmanager
def stop_on_signals(stop: StopRequest) -> Iterator[StopRequest]:
    """SIGINT and SIGTERM call ``stop.request`` inside the block; old handlers restored after."""

    def handler(signum: int, frame: FrameType | None) -> None:
        stop.request(signal.Signals(signum).name)

    with handle_signals(handler):
        yield stop
