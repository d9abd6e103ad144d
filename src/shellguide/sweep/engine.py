"""Executing a sweep's cells: in this process, on a Dask ``LocalCluster``, or on a cluster.

One code path serves the local machine and a cluster: a Dask ``Client`` (of a
``LocalCluster`` with one single-threaded worker process per core, or connected to
``--scheduler tcp://HOST:PORT``) runs chunks of consecutive cells
(:func:`shellguide.sweep.worker.run_chunk`). At most a few chunks per worker are in flight;
each finished cell is streamed to the :class:`~shellguide.sweep.store.PartWriter` at once
(:mod:`shellguide.sweep.stream`), so a worker that dies only loses the cells it had not
finished, which Dask runs again elsewhere. A
chunk that keeps killing workers is split into single cells, and a cell that does is recorded
with a ``KilledWorker`` error. ``workers=0`` runs in this process without Dask (debugging).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import pickle
import threading
import time
import uuid
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from shellguide.sweep.plan import SweepPlan
from shellguide.sweep.progress import Progress
from shellguide.sweep.store import PartWriter
from shellguide.sweep.stream import Flusher, run_chunk_streamed, trace_finished
from shellguide.sweep.todo import Todo, iter_chunks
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


def split_chunks(todo: Iterable[int], size: int) -> list[list[int]]:
    """``todo`` (ascending) cut into chunks of at most ``size`` consecutive cells."""
    return list(iter_chunks(todo, size))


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
        try:
            client = Client(opts.scheduler, timeout=opts.connect_timeout)
        except OSError as exc:  # the host went away after the probe, a timeout ...
            raise SweepSetupError(
                f"--scheduler {opts.scheduler}: cannot connect ({' '.join(str(exc).split())})"
            ) from None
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


def _from_dask(exc: OSError) -> bool:
    """Whether an ``OSError`` is Dask's (a closed comm, a timeout), not a file's."""
    return isinstance(exc, TimeoutError) or type(exc).__module__.startswith(
        ("distributed", "tornado")
    )


def _n_workers(client: Any) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _identity(value: Any) -> Any:
    return value


def execute(
    plan: SweepPlan,
    todo: Sequence[int] | Todo,
    writer: PartWriter,
    opts: ExecOptions,
    *,
    done_before: int = 0,
    on_workers: Callable[[int], None] | None = None,
) -> ExecStats:
    """Run the cells ``todo`` (ascending indices), handing every finished row to ``writer``.

    Rows reach the writer cell by cell as they finish (from Dask workers as events), and a
    timer thread writes them within ``writer.flush_s``. ``done_before`` only starts the
    progress bar there (a resumed sweep). The writer is flushed before returning, also on
    ``KeyboardInterrupt``.
    """
    stats = ExecStats()
    t0 = time.perf_counter()
    bar = Progress(plan.n_cells, done_before, plan.name, opts.progress)
    lock = threading.Lock()

    def take(pairs: list[Pair]) -> None:
        with lock:  # from the main thread and from Dask's event thread
            writer.add(pairs)
            errors = sum(1 for row, _ in pairs if row.get("error") is not None)
            stats.ran += len(pairs)
            stats.errors += errors
            bar.update(len(pairs), errors, stats.workers)

    try:
        with Flusher(writer):
            if not todo:  # a finished sweep resumed: no cluster to start
                pass
            elif opts.workers == 0 and opts.scheduler is None:
                stats.workers = 1
                for i in todo:
                    take(run_chunk(plan, [i]))  # cell by cell: on disk within flush_s
                    trace_finished(i)
            else:
                try:
                    with _client(opts) as client:
                        _check_workers(client, plan)
                        stats.workers = _n_workers(client)
                        if on_workers is not None:
                            on_workers(stats.workers)
                        _run_dask(client, plan, todo, opts, stats, take)
                except OSError as exc:
                    if not _from_dask(exc):
                        raise  # this machine's files: the caller names --out
                    where = opts.scheduler or "the local cluster"
                    text = " ".join(str(exc).split()) or type(exc).__name__
                    raise SweepSetupError(f"{where} stopped answering: {text}") from None
    finally:
        writer.flush()
        bar.close()
        stats.wall_s = time.perf_counter() - t0
    return stats


def _drain(last_event: list[float], quiet: float = 0.3, most: float = 3.0) -> None:
    """After an interrupt: let the events of cells finished before it arrive (until none came
    for ``quiet`` seconds, at most ``most``)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < most and time.monotonic() - max(t0, last_event[0]) < quiet:
        time.sleep(0.02)


class _Chunks:
    """The chunks in flight (task key -> cells) and the cells each one streamed so far."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.cells: dict[str, list[int]] = {}
        self.streamed: dict[str, set[int]] = {}
        self.last_event = [time.monotonic()]

    def start(self, key: str, chunk: list[int]) -> None:
        with self.lock:
            self.cells[key] = chunk
            self.streamed[key] = set()

    def stream(self, key: str, cell: int) -> bool:
        """Record a streamed cell; False when its chunk is done or the cell was seen."""
        with self.lock:
            self.last_event[0] = time.monotonic()
            got = self.streamed.get(key)
            if got is None or cell in got:
                return False
            got.add(cell)
            return True

    def finish(self, key: str) -> tuple[list[int], set[int]]:
        with self.lock:
            return self.cells.pop(key), self.streamed.pop(key)


def _run_dask(
    client: Any,
    plan: SweepPlan,
    todo: Sequence[int] | Todo,
    opts: ExecOptions,
    stats: ExecStats,
    take: Callable[[list[Pair]], None],
) -> None:
    from distributed import KilledWorker, as_completed

    size = opts.chunk or _auto_chunk(len(todo), stats.workers)
    fresh = todo.chunks(size) if isinstance(todo, Todo) else iter_chunks(todo, size)
    again: deque[list[int]] = deque()  # chunks to run again (lost, or split)
    tag = uuid.uuid4().hex[:8]
    topic = f"shellguide-sweep-{tag}"
    # the plan travels once per worker; the scheduler can recompute it if its holder dies
    plan_f = client.submit(_identity, plan, key=f"sweep-plan-{plan.digest[:12]}-{tag}")
    pending = as_completed()
    flight = _Chunks()
    count = iter(range(1 << 62))

    def on_event(event: tuple[float, bytes]) -> None:
        key, pair = pickle.loads(event[1])
        if flight.stream(key, pair[0]["cell"]):
            take([pair])

    def fill() -> None:
        while len(flight.cells) < max(4, 3 * stats.workers):
            chunk = again.popleft() if again else next(fresh, None)
            if chunk is None:
                return
            key = f"sweep-cells-{chunk[0]}-{len(chunk)}-{tag}-{next(count)}"
            flight.start(key, chunk)
            pending.add(
                client.submit(run_chunk_streamed, plan_f, chunk, topic, key=key, pure=False)
            )

    client.subscribe_topic(topic, on_event)
    last_check = time.monotonic()
    try:
        fill()
        for fut in pending:
            chunk, got = flight.finish(fut.key)
            rest = [c for c in chunk if c not in got]  # cells not streamed yet
            if fut.status == "finished":
                take([p for p in fut.result() if p[0]["cell"] not in got])
            elif not rest:
                pass
            elif fut.status != "error":  # lost or cancelled with its worker, never computed
                stats.resubmitted += 1
                again.appendleft(rest)
            else:
                _failed(plan, rest, fut.exception(), KilledWorker, stats, again, take)
            fut.release()
            if time.monotonic() - last_check > 2.0:  # workers may join or leave
                stats.workers = _n_workers(client)
                last_check = time.monotonic()
            fill()
    except KeyboardInterrupt:
        _drain(flight.last_event)
        raise
    finally:
        with contextlib.suppress(Exception):
            client.unsubscribe_topic(topic)


def _failed(
    plan: SweepPlan,
    rest: list[int],
    exc: BaseException,
    killed: type[BaseException],
    stats: ExecStats,
    again: deque[list[int]],
    take: Callable[[list[Pair]], None],
) -> None:
    """A chunk that raised: split one that killed its workers, else record the error."""
    if isinstance(exc, killed) and len(rest) > 1:
        stats.resplit_chunks += 1
        again.extendleft([c] for c in reversed(rest))  # find the cell that kills
    elif isinstance(exc, killed):
        take(_error_rows(plan, rest, "KilledWorker: the cell's worker process died repeatedly"))
    else:
        take(_error_rows(plan, rest, describe_error(exc)))
