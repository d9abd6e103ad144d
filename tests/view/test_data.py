"""Reading a result directory back for replay, and its one-line errors (CLI exit 2)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from tests.view.conftest import DURATION

from shellguide.cli import main
from shellguide.view.data import ViewError, load_replay


def test_replay_matches_the_files(result_dir: Path) -> None:
    rp = load_replay(result_dir)
    summary = json.loads((result_dir / "summary.json").read_text())
    assert list(rp.runs) == list(summary)
    assert rp.driven == ("link3",)
    assert rp.psi_shell == "link3"
    assert rp.duration == pytest.approx(DURATION)
    for name, run in rp.runs.items():
        header = (result_dir / f"timeseries_{name}.csv").read_text().splitlines()[0].split(",")
        assert run.q.shape == (run.n_ticks, 5)
        assert run.label == summary[name]["label"]
        # The reading columns are there and agree with the deflection column.
        assert "reading_link3_tx" in header
        defl = np.hypot(run.readings["link3"][:, 0], run.readings["link3"][:, 1])
        assert np.max(defl) > 1e-3
        assert np.nanmax(run.psi_deg) == pytest.approx(summary[name]["max_psi_deg"], rel=1e-6)
    qp = rp.runs["qp"]
    assert qp.index(0.0) == 0
    assert qp.index(1e9) == qp.n_ticks - 1
    assert qp.t[qp.index(0.2)] == pytest.approx(0.2, abs=1e-9)


def test_parent_out_directory_with_one_scenario(result_dir: Path) -> None:
    assert load_replay(result_dir.parent).directory == result_dir


def test_out_directory_with_several_scenarios_names_them(result_dir: Path, tmp_path: Path) -> None:
    for name in ("a", "b"):
        shutil.copytree(result_dir, tmp_path / name)
    with pytest.raises(ViewError, match=r"holds several scenario results \['a', 'b'\]"):
        load_replay(tmp_path)


def test_directory_without_reading_columns_still_loads(result_dir: Path, tmp_path: Path) -> None:
    old = tmp_path / "old"
    shutil.copytree(result_dir, old)
    for csv in old.glob("timeseries_*.csv"):
        lines = csv.read_text().splitlines()
        header = lines[0].split(",")
        keep = [i for i, h in enumerate(header) if not h.startswith("reading_")]
        csv.write_text("\n".join(",".join(r.split(",")[i] for i in keep) for r in lines) + "\n")
    rp = load_replay(old)
    assert all(run.readings == {} for run in rp.runs.values())
    assert rp.runs["qp"].q.shape[1] == 5


def _broken(result_dir: Path, tmp_path: Path, how: str) -> Path:
    d = tmp_path / how
    shutil.copytree(result_dir, d)
    if how == "missing_csv":
        (d / "timeseries_qp.csv").unlink()
    elif how == "missing_metadata":
        (d / "metadata.json").unlink()
    elif how == "bad_json":
        (d / "summary.json").write_text("{not json")
    elif how == "missing_column":
        csv = d / "timeseries_dls.csv"
        csv.write_text(csv.read_text().replace("q_joint3", "q_jointX", 1))
    elif how == "robot_gone":
        meta = json.loads((d / "metadata.json").read_text())
        meta["robot_file"] = str(tmp_path / "nowhere.yaml")
        meta["scenario_file"] = str(tmp_path / "nowhere" / "s.yaml")
        (d / "metadata.json").write_text(json.dumps(meta))
    elif how == "garbage_rows":
        csv = d / "timeseries_dls.csv"
        csv.write_text(csv.read_text().splitlines()[0] + "\nnot,numbers\n")
    elif how in ("nan_time", "decreasing_time", "inf_reading"):
        csv = d / "timeseries_dls.csv"
        lines = csv.read_text().splitlines()
        header = lines[0].split(",")
        row = lines[3].split(",")
        if how == "inf_reading":
            row[header.index("reading_link3_tx")] = "inf"
        else:
            row[header.index("t")] = "nan" if how == "nan_time" else "-1.0"
        lines[3] = ",".join(row)
        csv.write_text("\n".join(lines) + "\n")
    elif how == "negative_time":  # every time shifted below 0: still non-decreasing
        csv = d / "timeseries_dls.csv"
        head, *rows = csv.read_text().splitlines()
        shifted = [",".join([str(float(r.split(",")[0]) - 10.0), *r.split(",")[1:]]) for r in rows]
        csv.write_text("\n".join([head, *shifted]) + "\n")
    elif how == "nested_metadata":
        (d / "metadata.json").write_text("[" * 100_000 + "]" * 100_000)
    return d


CASES = {
    "missing_csv": "timeseries_qp.csv: missing",
    "missing_metadata": "metadata.json: missing",
    "bad_json": "summary.json: not valid JSON",
    "missing_column": "column 'q_joint3' missing",
    "robot_gone": "not found; pass --robot",
    "garbage_rows": "not a shellguide time series",
    "nan_time": "column 't' must be finite, non-negative and non-decreasing",
    "decreasing_time": "column 't' must be finite, non-negative and non-decreasing",
    "negative_time": "column 't' must be finite, non-negative and non-decreasing",
    "inf_reading": "reading columns of shell 'link3' have non-finite values",
    "nested_metadata": "metadata.json: nested too deeply",
}


@pytest.mark.parametrize("how", sorted(CASES))
def test_broken_directory_is_one_line_exit_2(
    result_dir: Path, tmp_path: Path, how: str, capsys: pytest.CaptureFixture[str]
) -> None:
    d = _broken(result_dir, tmp_path, how)
    with pytest.raises(ViewError, match=CASES[how].replace("(", r"\(").replace(")", r"\)")):
        load_replay(d)
    assert main(["view", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("shellguide view: error: ")
    assert CASES[how] in err


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["view", "/no/such/dir"], "no such directory"),
        (["view", "{tmp}"], "not a result directory (no summary.json)"),
        (["view", "{file}"], "not a directory"),
        (["view", "--live", "/no/such/robot.yaml"], "no such file"),
        (["view", "--live", "{robot}", "--q0", "0 1"], "the robot has 5 joints, got 2"),
        (["view", "--live", "{robot}", "--q0", "0 pi x 0 0"], "'x' is not a finite number"),
        (["view", "--live", "{robot}", "--solver", "magic"], "--solver 'magic': valid"),
        (["view", "--live", "{robot}", "--rate", "0"], "--rate 0.0: give a controller rate"),
        (["view", "{result}", "--robot", "/no/robot.yaml"], "--robot /no/robot.yaml: no such"),
        (["view", "{result}", "--port", "70000"], "--port 70000: give a TCP port"),
        (["view", "{result}", "--package-path", "/no/dir"], "--package-path /no/dir: no such"),
    ],
)
def test_bad_arguments_are_one_line_exit_2(
    argv: list[str],
    expected: str,
    tmp_path: Path,
    result_dir: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    pytest.importorskip("viser", reason="the view extra (viser) is not installed")
    file = tmp_path / "f.txt"
    file.write_text("x")
    robot = Path(__file__).resolve().parents[2] / "configs" / "robot_5dof.yaml"
    subs = {"{tmp}": str(tmp_path), "{file}": str(file), "{robot}": str(robot)}
    subs["{result}"] = str(result_dir)
    args = [subs.get(a, a) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert expected in err
