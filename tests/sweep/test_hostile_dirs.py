"""Hostile output directories (issue 21 items 3 and 5): ``--force`` deletes only a sweep's own
files, ``--resume`` moves bad parts aside with one line each and goes on."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from tests.sweep.helpers import write_sweep

from shellguide.cli import main
from shellguide.sweep import store


def _axes() -> dict:
    return {"push": [0, 90, 180], "method": ["dls", "qp"]}  # 6 cells of 40 ticks


def _sweep(sweep: Path, out: Path, *extra: str) -> list[str]:
    return ["sweep", str(sweep), "--out", str(out), "--workers", "0", "--no-progress", *extra]


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_force_on_a_directory_holding_no_sweep_deletes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Before: ``--force`` removed the user's ``parts/`` and ``atlas/``, then exited 2."""
    sweep = write_sweep(tmp_path, _axes())
    mine = tmp_path / "mine"
    for sub in ("parts", "atlas"):
        (mine / sub).mkdir(parents=True)
        (mine / sub / "thesis.txt").write_text("keep")
    (mine / "results.parquet").write_text("mine too")
    assert main(_sweep(sweep, mine, "--force")) == 2
    err = capsys.readouterr().err
    assert "holds no sweep" in err and len(err.strip().splitlines()) == 1
    assert (mine / "parts" / "thesis.txt").read_text() == "keep"
    assert (mine / "atlas" / "thesis.txt").read_text() == "keep"
    assert (mine / "results.parquet").read_text() == "mine too"


def test_force_replaces_only_the_sweeps_own_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write_sweep(tmp_path, _axes())
    out = tmp_path / "out"
    assert main(_sweep(sweep, out)) == 0
    (out / "atlas").mkdir()
    (out / "atlas" / "heatmap_x.png").write_text("ours")
    (out / "atlas" / "notes.txt").write_text("the user's")
    (out / "README").write_text("the user's")
    (tmp_path / "o").mkdir()
    other = write_sweep(tmp_path / "o", _axes(), name="other")
    assert main(_sweep(other, out, "--force")) == 2  # another sweep's directory
    assert "holds sweep 'sweep', not sweep 'other'" in capsys.readouterr().err
    assert (out / store.RESULTS).is_file()
    # the same sweep again: its files replaced, the user's kept (so --out stays non-empty)
    assert main(_sweep(sweep, out, "--force")) == 2
    assert not (out / store.RESULTS).exists() and not (out / "atlas" / "heatmap_x.png").exists()
    assert (out / "atlas" / "notes.txt").is_file() and (out / "README").is_file()


def _finished(tmp_path: Path) -> tuple[Path, Path, Path]:
    """A sweep run to the end (``ref``) and the same sweep's directory ``out`` with its
    results turned back into parts, as if it had been killed after every cell finished."""
    sweep = write_sweep(tmp_path, _axes())
    ref, out = tmp_path / "ref", tmp_path / "out"
    assert main(_sweep(sweep, ref)) == 0
    assert main(_sweep(sweep, out)) == 0
    table = pq.read_table(out / store.RESULTS)
    (out / store.RESULTS).unlink()
    pq.write_table(table.slice(0, 3), out / "parts" / "results-a-000000.parquet")
    pq.write_table(table.slice(3), out / "parts" / "results-a-000001.parquet")
    return sweep, ref, out


def _foreign(path: Path, out: Path) -> None:
    """A part of another sweep: cells 0, 1 and 5000 (before: '7 of 6 cells')."""
    good = pq.read_table(out / "parts" / "results-a-000000.parquet")
    rows = [*good.slice(0, 2).to_pylist(), dict(good.slice(0, 1).to_pylist()[0], cell=5000)]
    for r in rows:
        r["push_deg"] = 45.0
    pq.write_table(pa.Table.from_pylist(rows), path)


@pytest.mark.parametrize("kind", ["foreign", "truncated", "empty", "garbage", "no_digest"])
def test_resume_moves_a_bad_part_aside_and_reruns_its_cells(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    sweep, ref, out = _finished(tmp_path)
    first = out / "parts" / "results-a-000000.parquet"
    bad = out / "parts" / "results-z-000009.parquet"  # named last: it would win the merge
    if kind == "foreign":
        _foreign(bad, out)
    elif kind == "truncated":
        bad.write_bytes(first.read_bytes()[: first.stat().st_size // 2])
    elif kind == "empty":
        bad.write_bytes(b"")
    elif kind == "garbage":
        bad.write_bytes(b"PAR1 not parquet at all \x00\xff" * 10)
    else:  # a well-formed part of this plan's columns, but not stamped with its digest
        bad.write_bytes(first.read_bytes())
        first.unlink()
        pq.write_table(pq.read_table(bad).replace_schema_metadata({}), bad)
    capsys.readouterr()
    assert main(_sweep(sweep, out, "--resume")) == 0
    captured = capsys.readouterr()
    warnings = [line for line in captured.err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and str(bad) in warnings[0] and "rejected" in warnings[0]
    assert "Traceback" not in captured.err
    assert (out / "rejected" / bad.name).is_file()
    assert _sha(out / store.RESULTS) == _sha(ref / store.RESULTS)  # 6 of 6, the plan's own


def test_non_json_manifest_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep, _, out = _finished(tmp_path)
    (out / store.MANIFEST).write_text("{not json")
    capsys.readouterr()
    assert main(_sweep(sweep, out, "--resume")) == 2
    err = capsys.readouterr().err
    assert "sweep.json: not a sweep manifest" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
