"""Per-cell streaming of finished rows, and the flush timer (issue 21 item 4).

A Dask task still runs a chunk of consecutive cells, but publishes each cell's rows the moment
it finishes (:func:`run_chunk_streamed`: a Dask event on the chunk's topic, pickled), so a
kill of the client loses at most the cells finished in the last ``--flush-seconds``, whatever
the chunk size. :class:`Flusher` checks the writer's timer on its own thread, so a part is
written on time even while no chunk completes.

``SHELLGUIDE_SWEEP_TRACE=FILE`` makes every cell append ``<cell> <unix time>`` to ``FILE``
when it finishes (where it ran): how the tests know which cells had finished at a kill.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import threading
import time
from collections.abc import Sequence
from typing import Any

from shellguide.sweep.plan import SweepPlan
from shellguide.sweep.store import PartWriter
from shellguide.sweep.worker import run_chunk

__all__ = ["POLL_S", "TRACE_ENV", "Flusher", "run_chunk_streamed", "trace_finished"]

TRACE_ENV = "SHELLGUIDE_SWEEP_TRACE"

#: How often :class:`Flusher` looks at the writer's timer (seconds, at most).
POLL_S = 0.05

Pair = tuple[dict[str, Any], dict[str, Any]]


def trace_finished(index: int) -> None:
    """Append ``<index> <unix time>`` to ``$SHELLGUIDE_SWEEP_TRACE`` (if set)."""
    path = os.environ.get(TRACE_ENV)
    if path:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{index} {time.time():.6f}\n".encode())
        finally:
            os.close(fd)


def run_chunk_streamed(plan: SweepPlan, indices: Sequence[int], topic: str) -> list[Pair]:
    """Run ``indices`` on a Dask worker, publishing ``(task key, pair)`` per finished cell.

    Returns every pair as well: the client takes from the result what no event delivered.
    """
    from distributed import get_worker

    worker = get_worker()
    key = worker.get_current_task()
    pairs = []
    for i in indices:
        (pair,) = run_chunk(plan, [i])  # with this process's robot memo
        worker.log_event(topic, pickle.dumps((str(key), pair)))
        trace_finished(i)
        pairs.append(pair)
    return pairs


class Flusher:
    """A daemon thread that writes ``writer``'s buffer when its ``flush_s`` is due."""

    def __init__(self, writer: PartWriter) -> None:
        self.writer = writer
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="sweep-flusher", daemon=True)

    def _run(self) -> None:
        period = max(0.005, min(POLL_S, self.writer.flush_s / 4))
        while not self._stop.wait(period):
            # e.g. a full disk: the main thread's next flush raises it
            with contextlib.suppress(OSError):
                self.writer.flush_if_due()

    def __enter__(self) -> Flusher:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
