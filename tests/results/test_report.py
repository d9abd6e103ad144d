"""Result files: atomic writes, all-or-nothing directories, CSV/summary consistency."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import read_numeric_csv, scenario_dict

from shellguide.core.io import atomic_write_text, remove_stale_staging, staged_directory
from shellguide.results.report import format_table, timeseries_csv, write_results
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import compare


def test_atomic_write_replaces_whole_file(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    atomic_write_text(target, "old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]  # no temporary left


def test_killed_writer_leaves_previous_file(tmp_path: Path) -> None:
    # A child process dies (os._exit, like SIGKILL: no cleanup) in the middle of a write.
    target = tmp_path / "summary.json"
    atomic_write_text(target, '{"complete": true}')
    code = (
        "import os, shellguide.core.io as io\n"
        "real = os.replace\n"
        "def die(*a, **k): os._exit(9)\n"
        "io.os.replace = die\n"
        f"io.atomic_write_text({str(target)!r}, '{{\"half\": ')\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], check=False)
    assert proc.returncode == 9
    assert json.loads(target.read_text()) == {"complete": True}


def test_staged_directory_is_all_or_nothing(tmp_path: Path) -> None:
    final = tmp_path / "scenario"
    with staged_directory(final) as stage:
        (stage / "a.csv").write_text("1\n")
    assert (final / "a.csv").read_text() == "1\n"
    with pytest.raises(RuntimeError), staged_directory(final) as stage:
        (stage / "a.csv").write_text("2\n")
        raise RuntimeError("simulated failure")
    assert (final / "a.csv").read_text() == "1\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scenario"]
    (tmp_path / ".shellguide-scenario.tmp-x").mkdir()
    assert len(remove_stale_staging(tmp_path)) == 1


def test_files_agree_with_the_library(tmp_path: Path, write_scenario) -> None:
    sc = load_scenario(write_scenario(scenario_dict(duration=0.05)))
    results = compare(sc)
    where = write_results(tmp_path / "out", sc, results, plots=True, command=["test"])
    summary = json.loads((where / "summary.json").read_text())
    assert list(summary) == sc.methods
    for name, r in results.items():
        assert summary[name]["max_psi_deg"] == pytest.approx(np.degrees(np.nanmax(r.psi)))
        rows = read_numeric_csv(where / f"timeseries_{name}.csv")
        assert rows.shape[0] == sc.n_ticks
        header = (where / f"timeseries_{name}.csv").read_text().splitlines()[0].split(",")
        assert np.allclose(rows[:, header.index("qdot_joint2")], r.qdot[:, 1], rtol=1e-8)
        seen = rows[:, [header.index(f"reading_link3_{d}") for d in ("tx", "ty", "rz")]]
        assert np.allclose(seen, r.readings["link3"], rtol=1e-8, atol=1e-15)
        # The translation part of the reading is the deflection column.
        deflection = rows[:, header.index("deflection_link3")]
        assert np.allclose(np.hypot(seen[:, 0], seen[:, 1]), deflection, rtol=1e-6)
        assert np.max(deflection) > 0.0
    meta = json.loads((where / "metadata.json").read_text())
    assert meta["scenario_sha256"] == sc.sha256
    per_file = meta["file_sha256"]  # one hash per input file, as docs/scenarios.md says
    assert set(per_file) == {str(sc.file.resolve()), str(sc.robot_file.resolve())}
    assert per_file[str(sc.file.resolve())] == hashlib.sha256(sc.file.read_bytes()).hexdigest()
    assert meta["versions"]["numpy"] == np.__version__
    for png in ("psi.png", "joint_velocities.png"):
        assert (where / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "max psi" in format_table(sc.name, summary)
    assert timeseries_csv(sc, results["qp"]).count("\n") == sc.n_ticks + 1
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(where / "summary.json").st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0o600
