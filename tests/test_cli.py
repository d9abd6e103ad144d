"""The ``shellguide`` command line: errors (exit 2, no traceback), outputs, --out safety, kills."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import ROOT, read_numeric_csv, scenario_dict

from shellguide.cli import main
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import run_method

SHELLGUIDE = [sys.executable, "-m", "shellguide.cli"]


def _fails_with(capsys, argv: list[str], *needles: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err
    return err


def _bad(write_scenario, tmp_path: Path, data) -> list[str]:
    return ["compare", str(write_scenario(data)), "--out", str(tmp_path / "out")]


def test_unknown_key(capsys, write_scenario, tmp_path) -> None:
    data = scenario_dict(durration=1.0)
    _fails_with(
        capsys,
        _bad(write_scenario, tmp_path, data),
        "scenario.yaml",
        "durration",
        "unknown key",
        "duration",
    )


def test_wrong_type(capsys, write_scenario, tmp_path) -> None:
    data = scenario_dict()
    data["inputs"][0]["amplitude"] = [1, 2]
    _fails_with(capsys, _bad(write_scenario, tmp_path, data), "inputs[0].amplitude")


def test_wrong_vector_length(capsys, write_scenario, tmp_path) -> None:
    data = scenario_dict()
    data["inputs"][0]["direction"] = [1, 0, 0, 0]
    _fails_with(capsys, _bad(write_scenario, tmp_path, data), "inputs[0].direction")


def test_unknown_shell(capsys, write_scenario, tmp_path) -> None:
    data = scenario_dict()
    data["inputs"][0]["shell"] = "forearm"
    _fails_with(
        capsys,
        _bad(write_scenario, tmp_path, data),
        "inputs[0].shell",
        "'forearm'",
        "link3",
        "link5",
    )


def test_missing_file(capsys, tmp_path) -> None:
    _fails_with(
        capsys,
        ["run", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "o")],
        "missing.yaml",
        "file not found",
    )


def test_missing_robot_file(capsys, write_scenario, tmp_path) -> None:
    _fails_with(
        capsys,
        _bad(write_scenario, tmp_path, scenario_dict(robot="nope.yaml")),
        "robot",
        "not found",
    )


def test_malformed_yaml(capsys, tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    _fails_with(
        capsys, ["compare", str(bad), "--out", str(tmp_path / "o")], "bad.yaml", "malformed YAML"
    )


@pytest.mark.parametrize("dt", [0.0, -1.0])
def test_non_positive_dt(capsys, write_scenario, tmp_path, dt) -> None:
    _fails_with(
        capsys, _bad(write_scenario, tmp_path, scenario_dict(dt=dt)), ": dt:", "greater than 0"
    )


def test_unknown_method(capsys, write_scenario, tmp_path) -> None:
    argv = ["run", str(write_scenario()), "--out", str(tmp_path / "o"), "--method", "newton"]
    _fails_with(capsys, argv, "--method", "'newton'", "dls")


def test_console_script_exit_code_and_no_traceback(write_scenario, tmp_path) -> None:
    path = write_scenario(scenario_dict(dt=-1))
    proc = subprocess.run(
        [*SHELLGUIDE, "compare", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "dt" in proc.stderr
    debug = subprocess.run(
        [*SHELLGUIDE, "compare", str(path), "--out", str(tmp_path / "o"), "--debug"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert "Traceback" in debug.stderr


def test_compare_writes_what_it_promises(capsys, write_scenario, tmp_path) -> None:
    path = write_scenario(scenario_dict(duration=0.03))
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    where = out / "short"
    names = {p.name for p in where.iterdir()}
    methods = ["dls", "jacobian_transpose", "variable_damping_svd", "qp"]
    assert names == {
        "summary.json",
        "metadata.json",
        "psi.png",
        "joint_velocities.png",
        "joint_accelerations.png",
        "deflection.png",
        *(f"timeseries_{m}.csv" for m in methods),
    }
    summary = json.loads((where / "summary.json").read_text())
    sc = load_scenario(path)
    for m in methods:
        direct = run_method(sc, m)  # the numbers agree with a direct library call
        assert summary[m]["max_psi_deg"] == pytest.approx(np.degrees(np.nanmax(direct.psi)))
        assert summary[m]["mean_psi_deg"] == pytest.approx(np.degrees(np.nanmean(direct.psi)))
        assert summary[m]["clamps"] == direct.summary["clamps"]
        csv = read_numeric_csv(where / f"timeseries_{m}.csv")
        assert np.allclose(csv[:, 0], direct.t)
        text = (where / f"timeseries_{m}.csv").read_text().splitlines()
        assert text[0].endswith(",solver,active_limits")
        limited = sum(bool(line.rsplit(",", 1)[1]) for line in text[1:])
        assert limited == round(summary[m]["limit_active_share"] * sc.n_ticks)
        assert m in printed
    assert "max psi" in printed


def test_out_refuses_non_empty_dir_without_force(capsys, write_scenario, tmp_path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "precious.txt").write_text("keep me")
    path = write_scenario(scenario_dict(duration=0.005))
    _fails_with(capsys, ["run", str(path), "--out", str(out)], "not empty", "--force")
    assert sorted(p.name for p in out.iterdir()) == ["precious.txt"]
    assert main(["run", str(path), "--out", str(out), "--force", "--no-plots"]) == 0
    assert (out / "precious.txt").read_text() == "keep me"
    assert (out / "short" / "timeseries_dls.csv").is_file()
    assert not (out / "short" / "timeseries_qp.csv").exists()  # run: one method only


def _check_complete(where: Path, ticks: int, methods: list[str]) -> None:
    """A scenario directory holds a complete, consistent set of results (asserted).

    (A SIGKILL at a random instant used to be tested too; it was timing-dependent. The
    death-while-writing tests below kill the process deterministically at every write and at
    both renames of the directory swap, which covers every point a kill can hit.)"""
    summary = json.loads((where / "summary.json").read_text())
    assert list(summary) == methods
    for m in methods:
        rows = read_numeric_csv(where / f"timeseries_{m}.csv")
        assert rows.shape[0] == ticks
        assert summary[m]["ticks"] == ticks


_DIE_WHILE_WRITING = """
import os, sys
import shellguide.core.io as io, shellguide.results.report as report
mode, n = sys.argv[1], int(sys.argv[2])
calls = [0]
real_write, real_replace = io.atomic_write_bytes, os.replace
def write(path, data):
    if calls[0] == n:  # half of this file reaches the disk, then the process dies
        with open(str(path) + ".partial", "wb") as fh:
            fh.write(data[: len(data) // 2])
        os._exit(9)
    calls[0] += 1
    real_write(path, data)
def replace(src, dst):
    if os.path.isdir(src):
        if calls[0] == n:  # die between the two renames of the directory swap
            os._exit(9)
        calls[0] += 1
    real_replace(src, dst)
if mode == "write":
    io.atomic_write_bytes = write
    report.atomic_write_bytes = write
else:
    io.os.replace = replace
from shellguide.cli import main
sys.exit(main(sys.argv[3:]))
"""


@pytest.mark.parametrize(("mode", "n"), [("write", 0), ("write", 3), ("write", 7), ("swap", 1)])
def test_death_while_writing_leaves_previous_or_nothing(write_scenario, tmp_path, mode, n) -> None:
    methods = ["dls", "jacobian_transpose", "variable_damping_svd", "qp"]
    previous = write_scenario(scenario_dict(duration=0.05), name="previous.yaml")
    newer = write_scenario(scenario_dict(duration=0.02), name="newer.yaml")
    out = tmp_path / "out"
    assert main(["compare", str(previous), "--out", str(out), "--no-plots"]) == 0
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            _DIE_WHILE_WRITING,
            mode,
            str(n),
            "compare",
            str(newer),
            "--out",
            str(out),
            "--force",
        ],
        capture_output=True,
        check=False,
    )
    assert proc.returncode == 9, proc.stderr
    where = out / "short"
    if mode == "write":  # the swap never happened: the previous results, complete
        _check_complete(where, 50, methods)
        assert not list(where.glob("*.partial"))
    else:  # killed between the renames: no results under the final name, none half-written
        assert not where.exists()
    assert [p.name for p in out.iterdir() if not p.name.startswith(".")] in ([], ["short"])
    # the next run cleans the hidden leftovers and writes complete results
    assert main(["compare", str(newer), "--out", str(out), "--force", "--no-plots"]) == 0
    _check_complete(where, 20, methods)
    assert [p.name for p in out.iterdir()] == ["short"]


def test_reproduce_runs_the_three_paper_trajectories(capsys, tmp_path) -> None:
    import yaml

    from shellguide.cli import PAPER_SCENARIOS

    short = tmp_path / "scenarios"
    short.mkdir()
    for name in PAPER_SCENARIOS:  # the shipped files, shortened to 10 ticks
        data = yaml.safe_load((ROOT / "scenarios" / name).read_text())
        data["robot"] = str(ROOT / "configs" / "robot_5dof.yaml")
        data["duration"] = 0.01
        (short / name).write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--scenarios-dir", str(short), "--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [f"paper_trajectory{i}" for i in (1, 2, 3)]
    for i in (1, 2, 3):
        summary = json.loads((out / f"paper_trajectory{i}" / "summary.json").read_text())
        assert list(summary) == [
            "dls",
            "jacobian_transpose",
            "variable_damping_svd",
            "sns",
            "qp_least_squares",
            "qp",
        ]
    assert capsys.readouterr().out.count("scenario paper_trajectory") == 3
    _fails_with(
        capsys,
        ["reproduce", "--out", str(tmp_path / "o2"), "--scenarios-dir", str(tmp_path)],
        "paper scenarios not found",
        "--scenarios-dir",
    )


# Robot-file errors reach the user through the CLI the same way: one message naming the robot
# file and the field, exit 2, no traceback.
def _robot_data() -> dict:
    import yaml

    return yaml.safe_load((ROOT / "configs" / "robot_5dof.yaml").read_text())


def _with_robot(write_scenario, tmp_path: Path, robot: dict | str) -> list[str]:
    import yaml

    path = tmp_path / "robot.yaml"
    path.write_text(robot if isinstance(robot, str) else yaml.safe_dump(robot))
    return _bad(write_scenario, tmp_path, scenario_dict(robot=str(path)))


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [("velocity_limit", -1.0, "greater than 0"), ("acceleration_limit", 0.0, "greater than 0")],
)
def test_robot_non_positive_limit(capsys, write_scenario, tmp_path, field, value, needle) -> None:
    data = _robot_data()
    data["joints"][1][field] = value
    _fails_with(
        capsys,
        _with_robot(write_scenario, tmp_path, data),
        "robot.yaml",
        f"joints[1].{field}",
        needle,
    )


def test_robot_unknown_key(capsys, write_scenario, tmp_path) -> None:
    data = _robot_data()
    data["shells"][0]["gain"] = 3.0
    _fails_with(
        capsys,
        _with_robot(write_scenario, tmp_path, data),
        "robot.yaml",
        "shells[0].gain",
        "unknown key",
    )


def test_robot_shell_on_a_link_that_does_not_exist(capsys, write_scenario, tmp_path) -> None:
    data = _robot_data()
    data["shells"][1]["link"] = "link7"
    _fails_with(
        capsys,
        _with_robot(write_scenario, tmp_path, data),
        "robot.yaml",
        "shells[1].link",
        "unknown link 'link7'",
        "link5",
    )


def test_robot_malformed_yaml(capsys, write_scenario, tmp_path) -> None:
    _fails_with(
        capsys,
        _with_robot(write_scenario, tmp_path, "dh: [{a: 0\n"),
        "robot.yaml",
        "malformed YAML",
    )


def test_robot_urdf_that_does_not_parse(capsys, write_scenario, tmp_path) -> None:
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    robot = {"urdf": "broken.urdf", "default_acceleration_limit": 5.0}
    _fails_with(
        capsys, _with_robot(write_scenario, tmp_path, robot), "robot.yaml", "urdf", "does not parse"
    )


def test_version(capsys) -> None:
    import shellguide

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"shellguide {shellguide.__version__}"
