"""Sessions and sequence numbers: what is acted on, what is dropped, how a restart resyncs."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from shellguide.live.driver import DriverState
from shellguide.live.sequencing import SequenceGate, restart_velocity, sender_restarted


def _gate() -> tuple[SequenceGate, Counter[str]]:
    c: Counter[str] = Counter()
    return SequenceGate(0.05, c), c


def test_increasing_accepted_gaps_counted_as_lost() -> None:
    g, c = _gate()
    assert (
        g.accept(1, 10, 0.0, 0.0)
        and g.accept(1, 11, 0.001, 0.001)
        and g.accept(1, 15, 0.002, 0.002)
    )
    assert c["lost"] == 3 and c["accepted"] == 3


def test_duplicate_and_out_of_order_dropped_while_fresh() -> None:
    g, c = _gate()
    g.accept(1, 10, 0.0, 0.0)
    assert not g.accept(1, 10, 0.01, 0.01)
    assert not g.accept(1, 9, 0.02, 0.02)
    assert (c["duplicate"], c["out_of_order"]) == (1, 1)
    assert g.accept(1, 11, 0.03, 0.03)


def test_same_session_lower_seq_resyncs_after_the_timeout() -> None:
    g, c = _gate()
    g.accept(1, 1000, 0.0, 0.0)
    assert not g.accept(1, 1, 0.049, 0.049)  # still within the timeout: a reordered datagram
    assert g.accept(1, 1, 0.0501, 0.0501)  # silent for longer: the sender restarted
    assert c["resyncs"] == 1 and g.last_seq == 1
    assert g.accept(1, 2, 0.06, 0.06)


def test_a_late_or_replayed_datagram_after_the_timeout_is_not_a_restart() -> None:
    g, c = _gate()
    g.accept(1, 1000, 5.0, 5.0)
    # Long after (the loop braked), a lower seq with an *older* stamp: delayed, not restarted.
    assert not g.accept(1, 999, 6.0, 4.999)
    assert c["out_of_order"] == 1 and c["resyncs"] == 0
    assert g.accept(1, 1, 6.1, 6.05)  # a restarted sender: later stamp
    assert c["resyncs"] == 1


def test_new_session_resyncs_at_once_and_the_old_one_is_retired() -> None:
    g, c = _gate()
    g.accept(1, 1000, 0.0, 0.0)
    assert g.accept(2, 1, 0.001, 0.001)
    assert c["resyncs"] == 1
    assert not g.accept(1, 1001, 0.002, 0.002)  # a late datagram of the old process
    assert not g.accept(1, 1002, 10.0, 10.0)  # ... even much later
    assert c["stale_session"] == 2
    assert g.accept(2, 2, 10.0, 10.0)


def test_sender_restarted_on_a_new_session_or_a_seq_not_above_the_last() -> None:
    assert not sender_restarted(7, 10, 7, 11)
    assert sender_restarted(7, 10, 8, 11)  # new session
    assert sender_restarted(7, 10, 7, 3)  # same session, lower seq (accepted after the timeout)


def test_restart_velocity_is_the_measured_one_checked() -> None:
    def state(session: int, seq: int, qdot: list[float]) -> DriverState:
        q = np.zeros(2)
        return DriverState(seq, session, 0.0, q, np.array(qdot), {}, {}, False)

    old = state(1, 5, [0.0, 0.0])
    assert (
        restart_velocity(None, old, 2) is None
        and restart_velocity(old, state(1, 6, [1, 1]), 2) is None
    )
    assert restart_velocity(old, state(2, 1, [0.3, -0.1]), 2).tolist() == [0.3, -0.1]  # type: ignore[union-attr]
    assert restart_velocity(old, state(2, 1, [math.nan, 0.0]), 2).tolist() == [0.0, 0.0]  # type: ignore[union-attr]


def test_an_equal_seq_read_late_is_still_a_duplicate() -> None:
    """A loop that reads a backlog late (a flood, a loaded machine) must not take a copy of
    the last STATE, pushed or replayed, for a restart: only a lower seq can resync."""
    g, c = _gate()
    g.accept(1, 10, 0.0, 0.0)
    assert not g.accept(1, 10, 1.0, 0.5)  # 1 s later, a later stamp: still a duplicate
    assert c["duplicate"] == 1 and c["resyncs"] == 0
