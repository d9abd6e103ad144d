"""The sweep's output directory: incremental Parquet parts, the manifest, the final tables.

Layout of ``DIR``:

* ``sweep.json``: the manifest (sweep name, files, digest, number of cells, version);
* ``sweep.yaml``: a copy of the sweep file;
* ``parts/results-*.parquet`` and ``parts/timing-*.parquet``: rows as they finish, each part
  written to a temporary name and renamed (a killed sweep leaves only whole parts);
* ``results.parquet``: one row per cell, sorted by ``cell``: ``cell``, the parameter columns,
  the metrics, ``error`` (null when the cell ran); bit-identical wherever the sweep ran;
* ``timing.parquet``: per cell, the worker, its wall and solve times (these vary by run).

``--resume`` reads the ``cell`` column of every part and of the final tables and runs the rest.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from shellguide.sweep.plan import SweepPlan

__all__ = ["MANIFEST", "PartWriter", "consolidate", "done_cells", "read_manifest", "start"]

MANIFEST = "sweep.json"
RESULTS = "results.parquet"
TIMING = "timing.parquet"
Row = dict[str, Any]


def _atomic_table(table: pa.Table, path: Path) -> None:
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


def read_manifest(out: Path) -> dict[str, Any] | None:
    """The manifest of ``out``, or ``None`` when it holds no sweep."""
    path = out / MANIFEST
    if not path.is_file():
        return None
    data: dict[str, Any] = json.loads(path.read_text())
    return data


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


def done_cells(out: Path) -> set[int]:
    """Cells with a row on disk (final table or any part)."""
    done: set[int] = set()
    sources = [out / RESULTS] if (out / RESULTS).is_file() else []
    for path in sources + _parts(out, "results"):
        done.update(pq.read_table(path, columns=["cell"]).column("cell").to_pylist())
    return done


@dataclass
class PartWriter:
    """Buffers finished rows and writes them as parts every ``flush_rows`` or ``flush_s``."""

    out: Path
    flush_rows: int = 512
    flush_s: float = 2.0
    rows: list[Row] = field(default_factory=list)
    timings: list[Row] = field(default_factory=list)
    written: int = 0
    _last: float = field(default_factory=time.monotonic)
    _seq: int = 0
    _stamp: str = field(default_factory=lambda: f"{time.time_ns():020d}-{os.getpid()}")

    def add(self, pairs: Iterable[tuple[Row, Row]]) -> None:
        """Add ``(result row, timing row)`` pairs; flush when due."""
        for row, timing in pairs:
            self.rows.append(row)
            self.timings.append(timing)
        if len(self.rows) >= self.flush_rows or time.monotonic() - self._last >= self.flush_s:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows (if any) as one results part and one timing part."""
        self._last = time.monotonic()
        if not self.rows:
            return
        name = f"{self._stamp}-{self._seq:06d}.parquet"
        _atomic_table(_to_table(self.timings), self.out / "parts" / f"timing-{name}")
        _atomic_table(_to_table(self.rows), self.out / "parts" / f"results-{name}")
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
    meta = {b"shellguide.sweep": json.dumps({"name": plan.name, "digest": plan.digest}).encode()}
    results = results.replace_schema_metadata(meta)
    _atomic_table(results, out / RESULTS)
    timing = _merge(old_tim + tim_parts)
    if timing is not None:
        _atomic_table(timing, out / TIMING)
    for p in res_parts + tim_parts:
        p.unlink()
    return results
