"""Dask execution: bit-identical tables in-process, on a LocalCluster and on a loopback
cluster (a ``dask scheduler`` and ``dask worker`` processes started here), and no finished
cell lost when a worker dies mid-sweep."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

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


def test_local_cluster_is_bit_identical(reference: tuple[Path, Path], tmp_path: Path) -> None:
    sweep, ref = reference
    got = _run(load_sweep(sweep), tmp_path / "out", ExecOptions(workers=2, chunk=2, progress=False))
    assert _sha(got) == _sha(ref)
    workers = set(pq.read_table(tmp_path / "out" / store.TIMING).column("worker").to_pylist())
    assert len(workers) == 2  # both processes ran cells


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


def test_a_dying_worker_loses_no_finished_cell(cluster: tuple[str, Path], tmp_path: Path) -> None:
    address, tmp = cluster
    sweep = write_sweep(
        tmp_path,
        {"push": {"linear": [0, 360], "n": 12, "endpoint": False}, "method": ["dls", "qp"]},
        set={"duration": 0.15},
    )
    ref = _run(load_sweep(sweep), tmp_path / "ref", ExecOptions(workers=0, progress=False))
    extra = _worker(address, tmp, dict(os.environ))
    victim = f"{socket.gethostname()}:{extra.pid}"
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "shellguide.cli", "sweep", str(sweep), "--out", str(out),
           "--scheduler", address, "--chunk", "1", "--flush-seconds", "0.05",
           "--no-progress"]  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        from distributed import Client

        with Client(address) as c:
            c.wait_for_workers(3, timeout=60)
        run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        finished_by_victim: list[int] = []
        while not finished_by_victim and time.monotonic() < deadline:
            for part in sorted((out / "parts").glob("timing-*.parquet")):
                t = pq.read_table(part).to_pylist()
                finished_by_victim += [r["cell"] for r in t if r["worker"] == victim]
            time.sleep(0.02)
        assert finished_by_victim, "the extra worker never finished a cell"
        on_disk = store.done_cells(out)
        extra.send_signal(signal.SIGKILL)  # dies mid-sweep, with cells in flight
        output = run.communicate(timeout=120)[0].decode()
    finally:
        extra.kill()
        extra.wait()
    assert run.returncode == 0, output
    assert len(on_disk) < 24, "the sweep ended before the worker was killed"
    table = pq.read_table(out / store.RESULTS)
    assert set(finished_by_victim) <= set(table.column("cell").to_pylist())
    assert _sha(out / store.RESULTS) == _sha(ref)
