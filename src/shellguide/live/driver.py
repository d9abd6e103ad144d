"""The driver interface of the live loop: read the robot's state, send a command, close.

A driver is what connects :func:`shellguide.live.live_loop.run_live` to a robot. Two exist:

* ``udp://HOST:PORT``: :class:`~shellguide.live.udp.UdpDriver`, the binary protocol of
  :mod:`shellguide.live.wire_protocol` for a robot driver written in any language;
* ``sim://SCENARIO.yaml``: :class:`~shellguide.live.simdriver.SimDriver`, the same UDP driver
  talking to a ``shellguide sim-robot`` process it starts (robot and person of the scenario).

Writing another one (e.g. a direct binding to a vendor API) means implementing :class:`Driver`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Driver", "DriverState"]

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class DriverState:
    """One fresh state of the robot, as the loop sees it.

    Attributes
    ----------
    seq, session
        The message's sequence number and sender session.
    received
        When it arrived, on the loop's clock (``time.perf_counter``, s).
    q, qdot
        Joint positions and measured joint velocities.
    readings
        Shell readings by shell name (each in its DOF order; NaN marks a failed sensor).
    reading_age
        Per shell, how much older its reading is than the state (s, sender's clock:
        ``stamp - reading_stamp``); the reading's age on the loop's clock is then
        ``now - received + reading_age``. ``-inf``: the reading is stamped ahead of its
        state by more than the tolerance (``reading_future``); ``inf``: no usable stamp.
    halt
        Whether the robot asks for a stop.
    """

    seq: int
    session: int
    received: float
    q: Array
    qdot: Array
    readings: dict[str, tuple[float, ...]]
    reading_age: dict[str, float]
    halt: bool


class Driver(ABC):
    """Connection to one robot.

    The loop calls :meth:`open` once, then each tick :meth:`poll` (never blocks) and
    :meth:`send`, and :meth:`close` at the end, also after an error.
    """

    #: Drops and events by name (``accepted``, ``lost``, ``auth``...), see docs/live.md.
    counters: Counter[str]
    #: Seconds one :meth:`poll` may spend receiving (set by the loop).
    receive_budget: float = float("inf")

    @abstractmethod
    def open(self) -> None:
        """Acquire the connection (bind the socket, start the process...)."""

    @abstractmethod
    def poll(self, now: float) -> DriverState | None:
        """The newest fresh state received since the last call, or ``None``; never blocks."""

    def prefetch(self, now: float) -> None:  # noqa: B027 (optional hook, no-op by default)
        """Optional: receive what has arrived while the loop waits for its next tick (so that
        :meth:`poll` has less to do at the tick); the default does nothing."""

    @abstractmethod
    def send(self, qdot: Array, flags: int, ack_seq: int, now: float) -> bool:
        """Send a command to the robot; whether it could be sent (a peer is known)."""

    @abstractmethod
    def close(self) -> None:
        """Release everything; safe to call twice."""

    def notices(self) -> list[str]:
        """Lines for the operator since the last call (e.g. a refused takeover attempt)."""
        return []

    def describe(self) -> str:
        """One line for the status output (where it listens, what it talks to)."""
        return type(self).__name__

    def exposure_warning(self) -> str | None:
        """A one-line warning if other machines can reach the connection, else ``None``."""
        return None

    def report(self) -> dict[str, Any]:
        """Extra facts for the closing summary (e.g. the simulated robot's own counts)."""
        return {}
