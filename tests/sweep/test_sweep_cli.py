"""``shellguide sweep`` / ``shellguide atlas`` on the command line: dry run, errors (exit 2),
and a sweep killed mid-way then resumed giving the same table, recomputing nothing done."""

from __future__ import annotations

import hashlib
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from tests.sweep.helpers import ROOT, write_sweep

from shellguide.cli import main
from shellguide.sweep import store


def _axes() -> dict:
    return {"push": {"linear": [0, 360], "n": 6, "endpoint": False}, "method": ["dls", "qp"]}


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_dry_run_counts_cells_and_estimates(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", str(ROOT / "sweeps" / "minimal.yaml"), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "cells: 4 = controller.damping (2) x method (2)" in out
    assert "ticks per cell: 2000" in out
    assert re.search(r"estimate: \d+ s on one core, \d+ s on \d+ workers", out)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--workers", "-1"], r"--workers -1: must be >= 0"),
        (["--scheduler", "127.0.0.1:8786"], r"--scheduler '127.0.0.1:8786': expected tcp://"),
        ([], r"--out DIR is required"),
    ],
)
def test_bad_arguments_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], match: str
) -> None:
    sweep = write_sweep(tmp_path, _axes())
    assert main(["sweep", str(sweep), *args]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err


@pytest.mark.parametrize("command", ["sweep", "atlas"])
def test_missing_sweep_extra_is_one_line_naming_it(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    command: str,
) -> None:
    """``make demo`` installs neither Dask nor pyarrow: the command names the extra."""
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "pyarrow" else real(name, *a)
    )
    target = write_sweep(tmp_path, _axes()) if command == "sweep" else tmp_path
    assert main([command, str(target), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"shellguide {command} needs pyarrow: pip install 'shellguide[sweep]'" in err
    assert len(err.strip().splitlines()) == 1


def test_bad_sweep_file_exits_2_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write_sweep(tmp_path, {"controller.damping": [-0.5]})
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{sweep.resolve()}: axes.controller.damping: value -0.5" in err
    assert not (tmp_path / "o").exists()


def test_out_guards(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = write_sweep(tmp_path, {"method": ["dls"]})
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "0", "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "0"]) == 2
    assert "holds sweep 'sweep'; pass --resume" in capsys.readouterr().err
    # a finished sweep resumed runs nothing
    assert main(["sweep", str(sweep), "--out", str(out), "--resume", "--workers", "0"]) == 0
    assert "1 of 1 cells done, 0 to run" in capsys.readouterr().out
    other = write_sweep(tmp_path, {"method": ["qp"]})
    assert main(["sweep", str(other), "--out", str(out), "--resume", "--workers", "0"]) == 2
    assert "started from other inputs" in capsys.readouterr().err
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "mine"), "--force"]) == 2
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"  # --force deletes only ours


def test_kill_then_resume_is_bit_identical(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write_sweep(tmp_path, _axes(), set={"duration": 0.2})
    ref = tmp_path / "ref"
    assert main(["sweep", str(sweep), "--out", str(ref), "--workers", "0", "--no-progress"]) == 0
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "shellguide.cli", "sweep", str(sweep), "--out", str(out),
           "--workers", "0", "--chunk", "1", "--flush-seconds", "0.001",
           "--no-progress"]  # fmt: skip
    run = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list((out / "parts").glob("results-*"))) < 2:
        time.sleep(0.005)
    run.send_signal(signal.SIGKILL)
    run.wait()
    done = len(store.done_cells(out))
    assert 2 <= done < 12, "the kill should land mid-sweep"
    assert not (out / store.RESULTS).exists()
    capsys.readouterr()
    assert main(["sweep", str(sweep), "--out", str(out), "--resume", "--workers", "0"]) == 0
    text = capsys.readouterr().out
    assert f"{done} of 12 cells done, {12 - done} to run" in text
    assert f"sweep: {12 - done} cells run" in text  # nothing done is recomputed
    assert _sha(out / store.RESULTS) == _sha(ref / store.RESULTS)
    assert pq.read_table(out / store.TIMING).num_rows == 12
    assert not list((out / "parts").iterdir())


def test_sigterm_saves_and_exits_130(tmp_path: Path) -> None:
    axes = {"push": {"linear": [0, 360], "n": 24, "endpoint": False}, "method": ["dls", "qp"]}
    sweep = write_sweep(tmp_path, axes, set={"duration": 0.3})  # 48 cells, seconds of work
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "shellguide.cli", "sweep", str(sweep), "--out", str(out),
           "--workers", "0", "--chunk", "1", "--flush-seconds", "0.2", "--no-progress"]  # fmt: skip
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list((out / "parts").glob("results-*")):
        time.sleep(0.005)
    before = len(store.done_cells(out))
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 130, err
    found = re.search(r"interrupted; (\d+) of 48 cells saved in .*; continue with --resume", err)
    assert found, err
    saved = int(found.group(1))
    assert saved == len(store.done_cells(out)) >= before >= 1  # buffered rows flushed on exit


def test_dry_run_on_workers_includes_the_fixed_costs() -> None:
    """Issue 22 item 8: the estimate left out starting and stopping the workers (3 s
    estimated for a 20.5 s sweep); it now measures them, and the cost per tick, on them."""
    from shellguide.sweep.engine import ExecOptions
    from shellguide.sweep.estimate import CELLS_PER_METHOD, _sample, estimate, format_estimate
    from shellguide.sweep.spec import load_sweep

    plan = load_sweep(ROOT / "sweeps" / "atlas_paper.yaml")
    _, cells = _sample(plan)
    assert set(cells) == set(plan.method_axis.values)
    for indices in cells.values():  # several cells per method, spread over the sweep
        assert len(indices) == CELLS_PER_METHOD
        assert max(indices) - min(indices) > plan.n_cells // 2
    small = load_sweep(ROOT / "sweeps" / "minimal.yaml")
    est = estimate(small, ExecOptions(workers=1, progress=False))
    assert est.workers == 1 and set(est.fixed_s) == {"start", "worker set-up", "stop"}
    assert all(v > 0 for v in est.fixed_s.values())
    assert est.wall_s == pytest.approx(sum(est.fixed_s.values()) + est.core_seconds)
    assert all(c > 0 for c in est.tick_cost_s.values())
    assert "fixed costs measured now: start" in format_estimate(est)
