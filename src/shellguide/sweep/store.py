"""The sweep's output directory: incremental Parquet parts, the manifest, the final tables.

Layout of ``DIR``:

* ``sweep.json``: the manifest (sweep name, files, digest, number of cells, version);
* ``sweep.yaml``: a copy of the sweep file;
* ``parts/results-*.parquet`` and ``parts/timing-*.parquet``: rows as they finish, each part
  written to a temporary name and renamed (a killed sweep leaves only whole parts), stamped
  with the sweep's digest in its schema metadata;
* ``rejected/``: parts ``--resume`` found bad (:mod:`shellguide.sweep.partcheck`);
* ``results.parquet``: one row per cell, sorted by ``cell``: ``cell``, the parameter columns,
  the metrics, ``error`` (null when the cell ran); bit-identical wherever the sweep ran;
* ``timing.parquet``: per cell, the worker, its wall and solve times (these vary by run).

``--resume`` checks every part against the plan, reads the ``cell`` column of the good ones
and of the final table and runs the rest. ``--force`` deletes :data:`OWN_FILES` and
:data:`OWN_PATTERNS` only.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from shellguide.sweep.partcheck import check_parts, part_metadata
from shellguide.sweep.plan import SweepPlan

__all__ = [
    "MANIFEST",
    "OWN_FILES",
    "OWN_PATTERNS",
    "PartWriter",
    "StoreError",
    "consolidate",
    "done_cells",
    "read_manifest",
    "remove_own_files",
    "start",
]

MANIFEST = "sweep.json"
RESULTS = "results.parquet"
TIMING = "timing.parquet"
Row = dict[str, Any]


def _atomic_table(table: pa.Table, path: Path, meta: dict[bytes, bytes] | None = None) -> None:
    if meta is not None:
        table = table.replace_schema_metadata(meta)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp, compression="zstd", row_group_size=65536)
    os.replace(tmp, path)


def _to_table(rows: Sequence[Row]) -> pa.Table:
    """Rows with possibly different keys to one table (missing values null)."""
    columns: dict[str, list[Any]] = {}
    for row in rows:
        for key in row:
            columns.setdefault(key, [])
    for name, values in columns.items():
        values.extend(row.get(name) for row in rows)
    arrays = {}
    for name, values in columns.items():
        try:
            arrays[name] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed kinds: keep them as text
            arrays[name] = pa.array([None if v is None else json.dumps(v) for v in values])
    return pa.table(arrays)


#: What a sweep writes in its directory (and all that ``--force`` deletes): these names,
#: its parts, the parts ``--resume`` moved aside and the atlas's figures and tables.
OWN_FILES = (MANIFEST, "sweep.yaml", RESULTS, TIMING)
OWN_PATTERNS = (
    "parts/results-*.parquet",
    "parts/timing-*.parquet",
    "parts/.*.tmp",
    "rejected/*.parquet",
    "atlas/heatmap_*",
    "atlas/distribution_*",
    "atlas/winners_*",
    "atlas/summary_*",
)
OWN_DIRS = ("parts", "rejected", "atlas")


class StoreError(ValueError):
    """A sweep directory's manifest cannot be read (one line naming the file)."""


def read_manifest(out: Path) -> dict[str, Any] | None:
    """The manifest of ``out``, or ``None`` when it holds no sweep.

    Raises
    ------
    StoreError
        ``sweep.json`` exists but is not a sweep manifest (not JSON, not a mapping, no
        digest).
    """
    path = out / MANIFEST
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StoreError(f"{path}: not a sweep manifest ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("digest"), str):
        raise StoreError(f"{path}: not a sweep manifest (no 'digest' field)")
    return data


def remove_own_files(out: Path) -> None:
    """Delete what a sweep writes in ``out`` (:data:`OWN_FILES`, :data:`OWN_PATTERNS`), and
    its sub-directories if that leaves them empty; nothing else."""
    for name in OWN_FILES:
        (out / name).unlink(missing_ok=True)
    for pattern in OWN_PATTERNS:
        for path in out.glob(pattern):
            if path.is_file() or path.is_symlink():
                path.unlink()
    for name in OWN_DIRS:
        with contextlib.suppress(OSError):  # not empty (a user's file) or absent: kept
            (out / name).rmdir()


def start(out: Path, plan: SweepPlan, version: str) -> None:
    """Create ``out`` with the manifest and a copy of the sweep file."""
    (out / "parts").mkdir(parents=True, exist_ok=True)
    manifest = {
        "name": plan.name,
        "sweep_file": plan.sweep_file,
        "scenario_file": plan.scenario_file,
        "digest": plan.digest,
        "n_cells": plan.n_cells,
        "param_columns": plan.param_columns,
        "shellguide": version,
    }
    tmp = out / f".{MANIFEST}.tmp"
    tmp.write_text(json.dumps(manifest, indent=2) + "\n")
    os.replace(tmp, out / MANIFEST)
    shutil.copyfile(plan.sweep_file, out / "sweep.yaml")


def _parts(out: Path, kind: str) -> list[Path]:
    return sorted((out / "parts").glob(f"{kind}-*.parquet"))


def done_cells(
    out: Path, plan: SweepPlan | None = None, warn: Callable[[str], None] | None = None
) -> set[int]:
    """Cells with a row on disk (final table or any part).

    With ``plan``, every part is first checked against it and a bad one moved aside with a
    line to ``warn`` (:func:`shellguide.sweep.partcheck.check_parts`).
    """
    if plan is not None:
        check_parts(out, plan, warn or (lambda line: None))
    done: set[int] = set()
    sources = [out / RESULTS] if (out / RESULTS).is_file() else []
    for path in sources + _parts(out, "results"):
        done.update(pq.read_table(path, columns=["cell"]).column("cell").to_pylist())
    return done


@dataclass
class PartWriter:
    """Buffers finished rows and writes them as parts every ``flush_rows`` or ``flush_s``.

    ``flush_s`` bounds the age of a buffered row: :meth:`add` and :meth:`flush_if_due`
    (called by :class:`shellguide.sweep.stream.Flusher`'s thread) write a part once the
    oldest row is ``0.75 * flush_s`` old. ``meta``: the parts' schema metadata (the digest).
    """

    out: Path
    flush_rows: int = 512
    flush_s: float = 2.0
    meta: dict[bytes, bytes] | None = None
    rows: list[Row] = field(default_factory=list)
    timings: list[Row] = field(default_factory=list)
    written: int = 0
    _oldest: float = field(default_factory=time.monotonic)
    _seq: int = 0
    _stamp: str = field(default_factory=lambda: f"{time.time_ns():020d}-{os.getpid()}")
    _lock: threading.RLock = field(default_factory=threading.RLock)

    def add(self, pairs: Iterable[tuple[Row, Row]]) -> None:
        """Add ``(result row, timing row)`` pairs; flush when due (thread-safe)."""
        with self._lock:
            for row, timing in pairs:
                if not self.rows:
                    self._oldest = time.monotonic()
                self.rows.append(row)
                self.timings.append(timing)
            if len(self.rows) >= self.flush_rows:
                self.flush()
            else:
                self.flush_if_due()

    def flush_if_due(self) -> None:
        """Flush when the oldest buffered row has waited ``flush_s`` (the timer thread's call)."""
        with self._lock:
            # at 3/4 of flush_s: the poll, the write and a busy machine fit in the rest
            if self.rows and time.monotonic() - self._oldest >= 0.75 * self.flush_s:
                self.flush()

    def flush(self) -> None:
        """Write the buffered rows (if any) as one results part and one timing part."""
        with self._lock:
            self._flush()

    def _flush(self) -> None:
        if not self.rows:
            return
        name = f"{self._stamp}-{self._seq:06d}.parquet"
        parts = self.out / "parts"
        _atomic_table(_to_table(self.timings), parts / f"timing-{name}", self.meta)
        _atomic_table(_to_table(self.rows), parts / f"results-{name}", self.meta)
        self._seq += 1
        self.written += len(self.rows)
        self.rows.clear()
        self.timings.clear()


def _merge(paths: Sequence[Path]) -> pa.Table | None:
    tables = [pq.read_table(p) for p in paths]
    if not tables:
        return None
    table = pa.concat_tables(tables, promote_options="permissive")
    # one row per cell: the last written wins (parts are named in write order)
    cells = table.column("cell").to_pylist()
    last = {c: i for i, c in enumerate(cells)}
    order = sorted(last.values(), key=lambda i: cells[i])
    return table.take(pa.array(order, type=pa.int64()))


def _canonical(table: pa.Table, params: Sequence[str]) -> pa.Table:
    """Columns ``cell, params..., metrics..., error``; count columns 0 (not null) when absent.

    Metrics are sorted by name (an order that does not depend on which cells were written
    together); a flattened ``name.key`` column of whole numbers is a count, so a cell that
    ran without that key had none.
    """
    names = table.column_names
    front = ["cell", *[p for p in params if p in names]]
    metrics = sorted(n for n in names if n not in front and n != "error")
    table = table.select([*front, *metrics, *(["error"] if "error" in names else [])])
    if "error" not in names:
        return table
    ran = pc.is_null(table.column("error"))
    for name in metrics:
        col = table.column(name)
        if "." in name and pa.types.is_integer(col.type):
            filled = pc.if_else(pc.and_(ran, pc.is_null(col)), pa.scalar(0, col.type), col)
            table = table.set_column(table.column_names.index(name), name, filled)
    return table


def consolidate(out: Path, plan: SweepPlan) -> pa.Table:
    """Merge the parts into ``results.parquet`` and ``timing.parquet``; remove the parts."""
    res_parts, tim_parts = _parts(out, "results"), _parts(out, "timing")
    old_res = [out / RESULTS] if (out / RESULTS).is_file() else []
    old_tim = [out / TIMING] if (out / TIMING).is_file() else []
    results = _merge(old_res + res_parts)
    if results is None:
        results = pa.table({"cell": pa.array([], pa.int64())})
    results = _canonical(results, plan.param_columns)
    meta = part_metadata(plan.name, plan.digest)
    _atomic_table(results, out / RESULTS, meta)
    timing = _merge(old_tim + tim_parts)
    if timing is not None:
        _atomic_table(timing, out / TIMING, meta)
    for p in res_parts + tim_parts:
        p.unlink()
    return results
