"""Executing a sweep's cells: in this process, on a Dask ``LocalCluster``, or on a cluster.

One code path serves the local machine and a cluster: a Dask ``Client`` (of a
``LocalCluster`` with one single-threaded worker process per core, or connected to
``--scheduler tcp://HOST:PORT``) runs chunks of consecutive cells
(:func:`shellguide.sweep.worker.run_chunk`). At most a few chunks per worker are in flight;
each finished chunk is handed to the :class:`~shellguide.sweep.store.PartWriter` at once, so a
worker that dies only loses the chunks it was running, which Dask runs again elsewhere. A
chunk that keeps killing workers is split into single cells, and a cell that does is recorded
with a ``KilledWorker`` error. ``workers=0`` runs in this process without Dask (debugging).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import time
import uuid
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from shellguide.sweep.plan import SweepPlan
from shellguide.sweep.progress import Progress
from shellguide.sweep.store import PartWriter
from shellguide.sweep.worker import describe_error, run_chunk

Pair = tuple[dict[str, Any], dict[str, Any]]

__all__ = ["ExecOptions", "ExecStats", "SweepSetupError", "execute", "split_chunks"]

#: Worker settings of the local cluster: the statistical profiler samples every task's stack
#: every 10 ms (GIL time taken from the cells); a sweep does not need it.
LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False}

#: Largest chunk chosen automatically (cells); a chunk is the work lost with a dead worker.
MAX_CHUNK = 32


@dataclass(frozen=True)
class ExecOptions:
    """How to run.

    ``workers``: None one per core, 0 in this process; ``scheduler``: ``tcp://HOST:PORT`` of a
    running cluster; ``chunk``: cells per task (None: automatic); ``progress``: a bar on a
    terminal, a status line every 30 s elsewhere; ``connect_timeout``: seconds to wait for a
    worker.
    """

    workers: int | None = None
    scheduler: str | None = None
    chunk: int | None = None
    progress: bool = True
    connect_timeout: float = 60.0


@dataclass
class ExecStats:
    """What a call to :func:`execute` did."""

    ran: int = 0
    errors: int = 0
    wall_s: float = 0.0
    workers: int = 0
    resplit_chunks: int = 0
    resubmitted: int = 0


def split_chunks(todo: Sequence[int], size: int) -> list[list[int]]:
    """``todo`` (ascending) cut into chunks of at most ``size`` consecutive cells."""
    chunks: list[list[int]] = []
    for i in todo:
        if chunks and len(chunks[-1]) < size and chunks[-1][-1] == i - 1:
            chunks[-1].append(i)
        else:
            chunks.append([i])
    return chunks


def _auto_chunk(n_todo: int, workers: int) -> int:
    """About 16 chunks per worker, at most :data:`MAX_CHUNK` cells each."""
    return max(1, min(MAX_CHUNK, math.ceil(n_todo / (16 * max(workers, 1)))))


def _error_rows(plan: SweepPlan, cells: Sequence[int], message: str) -> list[Pair]:
    return [
        ({"cell": i, **plan.cell(i).params, "error": message}, {"cell": i, "worker": None})
        for i in cells
    ]


@contextlib.contextmanager
def _client(opts: ExecOptions) -> Iterator[Any]:
    from distributed import Client, LocalCluster

    if opts.scheduler is not None:
        client = Client(opts.scheduler, timeout=opts.connect_timeout)
        try:
            client.wait_for_workers(1, timeout=opts.connect_timeout)
        except TimeoutError:
            client.close()
            raise SweepSetupError(
                f"--scheduler {opts.scheduler}: no worker joined within "
                f"{opts.connect_timeout:.0f} s (start some with `dask worker {opts.scheduler}`)"
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    n = opts.workers if opts.workers is not None else (os.cpu_count() or 1)
    with dask.config.set(LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",  # any free port: never collides with another cluster
            silence_logs=logging.ERROR,
        )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


class SweepSetupError(RuntimeError):
    """The cluster cannot run this sweep (no workers, another shellguide, missing files)."""


def _worker_view(files: Sequence[tuple[str, str]]) -> tuple[str, list[str]]:
    """Run on each worker: its shellguide version and the needed files it lacks or differs."""
    import hashlib

    from shellguide import __version__

    bad = []
    for path, sha in files:
        try:
            with open(path, "rb") as fh:
                ok = hashlib.sha256(fh.read()).hexdigest() == sha
        except OSError:
            ok = False
        if not ok:
            bad.append(path)
    return __version__, bad


def _check_workers(client: Any, plan: SweepPlan) -> None:
    from shellguide import __version__

    for worker, (version, bad) in client.run(_worker_view, list(plan.files)).items():
        if version != __version__:
            raise SweepSetupError(
                f"worker {worker} runs shellguide {version}, this client {__version__}: "
                "install the same version on every worker"
            )
        if bad:
            raise SweepSetupError(
                f"worker {worker} does not see {bad} as this client does: workers need the "
                "robot files at the same paths (a shared file system or the same checkout)"
            )


def _n_workers(client: Any) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _identity(value: Any) -> Any:
    return value


def execute(
    plan: SweepPlan,
    todo: Sequence[int],
    writer: PartWriter,
    opts: ExecOptions,
    *,
    done_before: int = 0,
    on_workers: Callable[[int], None] | None = None,
) -> ExecStats:
    """Run the cells ``todo`` (ascending indices), handing every finished row to ``writer``.

    ``done_before`` only starts the progress bar there (a resumed sweep). The writer is
    flushed before returning, also on ``KeyboardInterrupt``.
    """
    stats = ExecStats()
    t0 = time.perf_counter()
    bar = Progress(plan.n_cells, done_before, plan.name, opts.progress)

    def take(pairs: list[Pair]) -> None:
        writer.add(pairs)
        errors = sum(1 for row, _ in pairs if row.get("error") is not None)
        stats.ran += len(pairs)
        stats.errors += errors
        bar.update(len(pairs), errors, stats.workers)

    try:
        if not todo:  # a finished sweep resumed: no cluster to start
            pass
        elif opts.workers == 0 and opts.scheduler is None:
            stats.workers = 1
            for chunk in split_chunks(todo, opts.chunk or MAX_CHUNK):
                take(run_chunk(plan, chunk))
        else:
            with _client(opts) as client:
                _check_workers(client, plan)
                stats.workers = _n_workers(client)
                if on_workers is not None:
                    on_workers(stats.workers)
                _run_dask(client, plan, todo, opts, stats, take)
    finally:
        writer.flush()
        bar.close()
        stats.wall_s = time.perf_counter() - t0
    return stats


def _run_dask(
    client: Any,
    plan: SweepPlan,
    todo: Sequence[int],
    opts: ExecOptions,
    stats: ExecStats,
    take: Callable[[list[Pair]], None],
) -> None:
    from distributed import KilledWorker, as_completed

    size = opts.chunk or _auto_chunk(len(todo), stats.workers)
    queue = deque(split_chunks(todo, size))
    tag = uuid.uuid4().hex[:8]
    # the plan travels once per worker; the scheduler can recompute it if its holder dies
    plan_f = client.submit(_identity, plan, key=f"sweep-plan-{plan.digest[:12]}-{tag}")
    pending = as_completed()
    chunk_of: dict[str, list[int]] = {}
    last_check = time.monotonic()

    count = iter(range(1 << 62))

    def submit() -> None:
        chunk = queue.popleft()
        key = f"sweep-cells-{chunk[0]}-{len(chunk)}-{tag}-{next(count)}"
        fut = client.submit(run_chunk, plan_f, chunk, key=key, pure=False)
        chunk_of[fut.key] = chunk
        pending.add(fut)

    def window() -> int:
        return max(4, 3 * stats.workers)

    while queue and len(chunk_of) < window():
        submit()
    for fut in pending:
        chunk = chunk_of.pop(fut.key)
        if fut.status == "finished":
            take(fut.result())
        elif fut.status != "error":  # lost or cancelled with its worker, never computed
            stats.resubmitted += 1
            queue.appendleft(chunk)
        else:
            exc = fut.exception()
            if isinstance(exc, KilledWorker) and len(chunk) > 1:
                stats.resplit_chunks += 1
                queue.extendleft([c] for c in reversed(chunk))  # find the cell that kills
            elif isinstance(exc, KilledWorker):
                take(
                    _error_rows(
                        plan, chunk, "KilledWorker: the cell's worker process died repeatedly"
                    )
                )
            else:
                take(_error_rows(plan, chunk, describe_error(exc)))
        fut.release()
        if time.monotonic() - last_check > 2.0:  # workers may join or leave
            stats.workers = _n_workers(client)
            last_check = time.monotonic()
        while queue and len(chunk_of) < window():
            submit()
