"""Issue 21, round 3, item 9: a SIGINT during ``view``'s start-up was swallowed by an optional
import and the server kept serving. The handler is installed from the command's start now."""

from __future__ import annotations

import argparse
import os
import signal
from typing import Any

import pytest

from shellguide.view import view_cli as cli


class _Closable:
    def __init__(self) -> None:
        self.closed = False

    def close(self) -> None:
        self.closed = True

    def stop(self) -> None:
        self.closed = True

    def get_host(self) -> str:
        return "127.0.0.1"

    def get_port(self) -> int:
        return 1


def test_a_sigint_during_start_up_stops_the_view(monkeypatch: pytest.MonkeyPatch) -> None:
    server, app = _Closable(), _Closable()

    def build(args: Any, factory: Any) -> tuple[Any, Any]:
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while imports and set-up run
        return server, app

    monkeypatch.setattr(cli, "build_app", build)
    before = signal.getsignal(signal.SIGINT)
    args = argparse.Namespace(live=False, realtime=False, host="127.0.0.1", debug=False)
    assert cli.run_view(args) == 0  # returns at once: no hour-long wait
    assert server.closed and app.closed
    assert signal.getsignal(signal.SIGINT) is before
