"""Which decoded STATE messages the loop may act on: sessions and sequence numbers.

Rules (docs/live.md, "Sequence numbers and resynchronisation"):

* within the current session a message is accepted only if its ``seq`` is greater than the
  last accepted one (a gap counts the missing messages as ``lost``); an equal ``seq`` is a
  ``duplicate``, a smaller one ``out_of_order``, both dropped;
* a smaller ``seq`` of the current session is accepted again (a *resync*: the sender was
  restarted with the same session id) once nothing was accepted for ``resync_after`` seconds
  (the state timeout: by then the loop has braked), and only if its ``stamp`` is later than
  the last accepted message's (a restarted process's monotonic clock has moved on; a datagram
  that was merely delayed, or replayed, carries an older stamp and is dropped);
* a message of a new session is accepted at once (a resync: the sender restarted and drew a
  new session id); the previous session is retired, and messages of a retired session are
  dropped as ``stale_session`` (late datagrams of the old process never take over again).
"""

from __future__ import annotations

from collections import Counter, deque

import numpy as np

from shellguide.live.driver import Array, DriverState

__all__ = ["SequenceGate", "restart_velocity", "sender_restarted"]

#: How many retired sessions are remembered.
RETIRED_SESSIONS = 16


class SequenceGate:
    """Decides, message by message, whether a STATE is fresh.

    Parameters
    ----------
    resync_after
        Seconds without an accepted message after which a smaller ``seq`` of the current
        session is accepted as a restart.
    counters
        Where drops and resyncs are counted (shared with the decoder's counters).
    """

    def __init__(self, resync_after: float, counters: Counter[str]) -> None:
        self.resync_after = resync_after
        self.counters = counters
        self.session: int | None = None
        self.last_seq = -1
        self.last_stamp = float("-inf")
        self.last_accept = float("-inf")
        self._retired: deque[int] = deque(maxlen=RETIRED_SESSIONS)

    def accept(self, session: int, seq: int, now: float, stamp: float) -> bool:
        """Whether the message ``(session, seq)`` sent at ``stamp`` (sender's clock) and
        received at ``now`` (s) is acted on."""
        c = self.counters
        if session == self.session:
            if seq > self.last_seq:
                if seq > self.last_seq + 1:
                    c["lost"] += seq - self.last_seq - 1
            elif (
                seq < self.last_seq  # an equal seq is always a duplicate, however late
                and now - self.last_accept > self.resync_after
                and stamp > self.last_stamp
            ):
                c["resyncs"] += 1
            else:
                c["duplicate" if seq == self.last_seq else "out_of_order"] += 1
                return False
        elif session in self._retired:
            c["stale_session"] += 1
            return False
        else:
            if self.session is not None:
                self._retired.append(self.session)
                c["resyncs"] += 1
            self.session = session
        self.last_seq = seq
        self.last_stamp = stamp
        self.last_accept = now
        c["accepted"] += 1
        return True


def sender_restarted(session: int, seq: int, new_session: int, new_seq: int) -> bool:
    """Whether an accepted message ``(new_session, new_seq)`` after ``(session, seq)`` comes
    from a restarted sender (a resync: a new session, or a ``seq`` not above the last one).

    The loop then restarts from the robot's measured velocity (``Controller.reset``): its
    previous command was sent to the old process, and acceleration limits relative to it
    would be relative to a command the new one never got."""
    return new_session != session or new_seq <= seq


def restart_velocity(last: DriverState | None, state: DriverState, nv: int) -> Array | None:
    """``None`` unless ``state`` comes from a restarted sender (:func:`sender_restarted`);
    then the velocity to restart from: its measured ``qdot`` (at rest if that is not ``nv``
    finite numbers)."""
    if last is None or not sender_restarted(last.session, last.seq, state.session, state.seq):
        return None
    qdot: Array = np.array(state.qdot, dtype=np.float64)
    if qdot.shape != (nv,) or not np.all(np.isfinite(qdot)):
        return np.zeros(nv)
    return qdot
