"""The output directory: parts on disk, done cells, one canonical final table."""

from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
from tests.sweep.helpers import write_sweep

from shellguide.sweep import store
from shellguide.sweep.spec import load_sweep


def _rows(cells: list[int], extra: dict | None = None) -> list[tuple[dict, dict]]:
    out = []
    for c in cells:
        row = {"cell": c, "method": "dls", "z_metric": float(c), "error": None}
        row.update(extra or {})
        out.append((row, {"cell": c, "worker": "w:1"}))
    return out


def test_parts_merge_into_one_sorted_canonical_table(tmp_path: Path) -> None:
    plan = load_sweep(write_sweep(tmp_path, {"method": ["dls"]}))
    out = tmp_path / "out"
    store.start(out, plan, "test")
    w = store.PartWriter(out, flush_s=1e9)
    w.add(_rows([3, 1], {"counts.a": 2}))
    w.flush()
    w.add(_rows([0]))
    w.add([({"cell": 2, "method": "dls", "error": "ConfigError: x"}, {"cell": 2})])
    assert store.done_cells(out) == {1, 3}  # only flushed rows are on disk
    w.flush()
    assert store.done_cells(out) == {0, 1, 2, 3}
    table = store.consolidate(out, plan)
    assert table.column_names == ["cell", "method", "counts.a", "z_metric", "error"]
    assert table.column("cell").to_pylist() == [0, 1, 2, 3]
    # a count absent from a cell that ran is 0; a cell that raised keeps nulls
    assert table.column("counts.a").to_pylist() == [0, 2, None, 2]
    assert not list((out / "parts").iterdir())
    assert pq.read_table(out / "results.parquet").equals(table)
    assert store.done_cells(out) == {0, 1, 2, 3}


def test_a_cell_written_twice_keeps_the_last(tmp_path: Path) -> None:
    plan = load_sweep(write_sweep(tmp_path, {"method": ["dls"]}))
    out = tmp_path / "out"
    store.start(out, plan, "test")
    w = store.PartWriter(out, flush_s=1e9)
    w.add(_rows([0], {"z_metric": 1.0}))
    w.flush()
    store.consolidate(out, plan)
    w.add(_rows([0], {"z_metric": 2.0}))
    w.flush()
    assert store.consolidate(out, plan).column("z_metric").to_pylist() == [2.0]
