"""Dask execution: bit-identical tables in-process, on a LocalCluster (one of whose workers is
killed mid-sweep: no finished cell lost) and on a loopback cluster (a ``dask scheduler`` and
two ``dask worker`` processes started here)."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest
from tests.sweep.helpers import write_sweep

from shellguide.sweep import store
from shellguide.sweep.engine import ExecOptions, execute, split_chunks
from shellguide.sweep.spec import load_sweep

DASK = Path(sys.executable).with_name("dask")


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _run(plan, out: Path, opts: ExecOptions) -> Path:  # type: ignore[no-untyped-def]
    store.start(out, plan, "test")
    writer = store.PartWriter(out, flush_s=0.05)
    stats = execute(plan, list(range(plan.n_cells)), writer, opts)
    assert stats.ran == plan.n_cells
    store.consolidate(out, plan)
    return out / store.RESULTS


def _sweep(tmp: Path) -> Path:
    return write_sweep(
        tmp,
        {
            "push": {"linear": [0, 360], "n": 3, "endpoint": False},
            "controller.damping": [0.01, 0.1],
            "method": ["dls", "jacobian_transpose", "qp"],
        },
    )


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    tmp = tmp_path_factory.mktemp("ref")
    sweep = _sweep(tmp)
    return sweep, _run(load_sweep(sweep), tmp / "out", ExecOptions(workers=0, progress=False))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Path]]:
    """A scheduler and two single-threaded workers (no nanny) on 127.0.0.1."""
    tmp = tmp_path_factory.mktemp("cluster")
    sched_file = tmp / "scheduler.json"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    common = ["--no-dashboard"]
    procs = [
        subprocess.Popen(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--scheduler-file", str(sched_file), *common],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while not sched_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(sched_file.read_text())["address"]
        procs += [_worker(address, tmp, env) for _ in range(2)]
        yield address, tmp
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def _worker(address: str, tmp: Path, env: dict[str, str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [str(DASK), "worker", address, "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1",
         "--no-dashboard", "--local-directory", str(tmp)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )  # fmt: skip


def test_split_chunks_keeps_runs_consecutive() -> None:
    assert split_chunks([0, 1, 2, 5, 6, 9], 2) == [[0, 1], [2], [5, 6], [9]]


@dataclass
class _KillingWriter(store.PartWriter):
    """Kills (SIGKILL) the first worker process whose cell reaches the client, mid-sweep."""

    victim: int | None = None
    victim_cells: list[int] = field(default_factory=list)
    delivered_at_kill: int = 0

    def add(self, pairs: Iterable[tuple[dict[str, Any], dict[str, Any]]]) -> None:
        pairs = list(pairs)
        super().add(pairs)
        if self.victim is None:
            self.victim = int(pairs[0][1]["worker"].rsplit(":", 1)[1])
            self.victim_cells = [t["cell"] for _, t in pairs]
            self.delivered_at_kill = self.written + len(self.rows)
            os.kill(self.victim, signal.SIGKILL)  # the nanny starts a new one, later


def test_local_cluster_identical_and_a_dying_worker_loses_nothing(
    reference: tuple[Path, Path], tmp_path: Path
) -> None:
    sweep, ref = reference
    plan = load_sweep(sweep)
    out = tmp_path / "out"
    store.start(out, plan, "test")
    writer = _KillingWriter(out, flush_s=0.0)
    opts = ExecOptions(workers=2, chunk=1, progress=False)  # the default path: a LocalCluster
    stats = execute(plan, list(range(plan.n_cells)), writer, opts)
    store.consolidate(out, plan)
    assert writer.victim is not None and writer.delivered_at_kill < plan.n_cells
    assert stats.ran == plan.n_cells
    table = pq.read_table(out / store.RESULTS)
    assert set(writer.victim_cells) <= set(table.column("cell").to_pylist())
    assert table.column("error").null_count == plan.n_cells
    assert _sha(out / store.RESULTS) == _sha(ref)  # bit-identical despite the death


def test_loopback_cluster_is_bit_identical(
    reference: tuple[Path, Path], cluster: tuple[str, Path], tmp_path: Path
) -> None:
    sweep, ref = reference
    address, _ = cluster
    got = _run(
        load_sweep(sweep), tmp_path / "out", ExecOptions(scheduler=address, chunk=1, progress=False)
    )
    assert _sha(got) == _sha(ref)
    table = pq.read_table(got)
    assert table.num_rows == 18 and table.column("error").null_count == 18
