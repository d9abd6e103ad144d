"""One signal setup: handlers for a block, and what they replaced restored after it."""

from __future__ import annotations

import os
import signal

import pytest

from shellguide.runtime.signals import StopRequest, handle_signals, stop_on_signals
from shellguide.runtime.timing import set_scheduling


def test_handlers_are_restored_even_when_the_block_raises() -> None:
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    seen: list[int] = []
    with pytest.raises(RuntimeError), handle_signals(lambda signum, _f: seen.append(signum)):
        os.kill(os.getpid(), signal.SIGTERM)
        raise RuntimeError("inside")
    assert seen == [signal.SIGTERM]
    assert {s: signal.getsignal(s) for s in before} == before


def test_a_second_signal_forces_the_stop() -> None:
    with stop_on_signals(StopRequest()) as stop:
        os.kill(os.getpid(), signal.SIGINT)
        assert stop.requested and not stop.forced and stop.signal == "SIGINT"
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.forced and stop.signal == "SIGINT"


def test_the_sim_robot_library_function_installs_no_handler() -> None:
    """Round 2 of issue 19: ``serve`` installed SIGINT/SIGTERM handlers and never restored
    them; the command installs them now, for the duration of the call."""
    import inspect

    from shellguide.live import simrobot

    assert "signal.signal" not in inspect.getsource(simrobot)


def test_scheduling_problems_are_reported_not_raised() -> None:
    problems = set_scheduling(None, [100_000])
    assert len(problems) == 1 and problems[0].startswith("cannot pin to CPUs [100000]")
