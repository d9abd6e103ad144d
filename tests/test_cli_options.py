"""``shellguide validate``, ``compare --method``, ``--set`` and the default ``--out``
(issue 11, item 9)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tests.helpers import ROBOT, scenario_dict

from shellguide.cli import build_parser, main


def test_validate_checks_scenarios_and_robot_files_without_running(
    capsys, write_scenario, tmp_path: Path
) -> None:  # type: ignore[no-untyped-def]
    good = write_scenario()
    bad = write_scenario(scenario_dict(dt=-1), name="bad.yaml")
    assert main(["validate", str(good), str(ROBOT)]) == 0
    out = capsys.readouterr().out
    assert "ok: " in out and "scenario 'short'" in out and "robot 'paper_5dof'" in out
    assert main(["validate", str(bad), str(good)]) == 2  # every file checked, exit 2
    captured = capsys.readouterr()
    assert "bad.yaml" in captured.err and "dt" in captured.err
    assert f"ok: {good}" in captured.out
    assert not (tmp_path / "results").exists() and not Path("results/short").exists()


def test_validate_applies_set(capsys, write_scenario) -> None:  # type: ignore[no-untyped-def]
    path = write_scenario()
    assert main(["validate", str(path), "--set", "controller.damping=-1"]) == 2
    assert "controller.damping" in capsys.readouterr().err


def test_compare_method_runs_the_subset(write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    argv = ["compare", str(write_scenario()), "--out", str(out), "--no-plots"]
    assert main([*argv, "--method", "qp", "--method", "dls"]) == 0
    summary = json.loads((out / "short" / "summary.json").read_text())
    assert sorted(summary) == ["dls", "qp"]
    assert sorted(p.name for p in (out / "short").glob("timeseries_*.csv")) == [
        "timeseries_dls.csv",
        "timeseries_qp.csv",
    ]


def test_run_repeated_method_runs_every_method_named(write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    argv = ["run", str(write_scenario()), "--out", str(out), "--no-plots"]
    assert main([*argv, "--method", "qp", "--method", "dls"]) == 0
    summary = json.loads((out / "short" / "summary.json").read_text())
    assert sorted(summary) == ["dls", "qp"]  # issue 21 item 9: only dls ran


def test_compare_unknown_method_is_exit_2(capsys, write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    argv = ["compare", str(write_scenario()), "--out", str(tmp_path / "o"), "--method", "nope"]
    assert main(argv) == 2
    assert "--method 'nope'" in capsys.readouterr().err


def test_set_overrides_a_field_and_is_recorded(write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    argv = ["run", str(write_scenario()), "--out", str(out), "--no-plots", "--method", "dls"]
    assert main([*argv, "--set", "inputs.0.amplitude=0.0"]) == 0
    summary = json.loads((out / "short" / "summary.json").read_text())
    assert summary["dls"]["max_psi_deg"] is None  # no motion at all: psi undefined
    meta = json.loads((out / "short" / "metadata.json").read_text())
    plain = tmp_path / "plain"
    assert main(["run", str(write_scenario()), "--out", str(plain), "--no-plots"]) == 0
    assert (
        meta["scenario_sha256"]
        != json.loads((plain / "short" / "metadata.json").read_text())["scenario_sha256"]
    )


@pytest.mark.parametrize(
    ("assignment", "needle"),
    [
        ("controller.dampin=0.1", "controller.dampin"),
        ("inputs.3.amplitude=1", "index 3 out of range"),
        ("noequals", "expected key=value"),
        ("dt=[1", "not valid YAML"),
    ],
)
def test_bad_set_is_exit_2_naming_the_path(
    capsys, write_scenario, tmp_path: Path, assignment: str, needle: str
) -> None:  # type: ignore[no-untyped-def]
    argv = ["run", str(write_scenario()), "--out", str(tmp_path / "o"), "--set", assignment]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_default_out_is_results_scenario_name(
    write_scenario, tmp_path: Path, monkeypatch, capsys
) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.chdir(tmp_path)
    path = write_scenario()
    (tmp_path / "results" / "other").mkdir(parents=True)
    (tmp_path / "results" / "other" / "keep.txt").write_text("x")
    assert main(["run", str(path), "--no-plots"]) == 0
    assert (tmp_path / "results" / "short" / "summary.json").is_file()
    assert (tmp_path / "results" / "other" / "keep.txt").is_file()  # others' results stay
    assert main(["run", str(path), "--no-plots"]) == 2  # its own previous results: --force
    assert "--force" in capsys.readouterr().err
    assert main(["run", str(path), "--no-plots", "--force"]) == 0


def test_positional_arguments_have_help() -> None:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in ("run", "compare", "validate", "reproduce"):
        sp = sub.choices[name]  # type: ignore[index]
        for action in sp._actions:
            if not action.option_strings:
                assert action.help, f"{name} {action.dest} has no help"
        assert "--out" not in sp.format_usage() or "[--out OUT]" in sp.format_usage()


def test_kinematic_runs_need_no_mujoco(write_scenario, tmp_path: Path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """`make demo` installs no MuJoCo (issue 11, item 11): run and compare must not need it."""
    import sys

    for name in [m for m in sys.modules if m == "mujoco" or m.startswith("shellguide.physics.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now fails
    path = write_scenario()
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    assert main(["run", str(path), "--out", str(tmp_path / "p"), "--physics"]) == 2
    assert "shellguide[physics]" in capsys.readouterr().err


def test_bad_set_value_is_blamed_on_the_command_line(capsys, write_scenario) -> None:  # type: ignore[no-untyped-def]
    """A wrong value given with --set is reported with its --set, not as the file's."""
    path = write_scenario(scenario_dict())
    assert main(["validate", str(path), "--set", "controller.damping=-1"]) == 2
    err = capsys.readouterr().err
    assert "controller.damping" in err and "(from --set controller.damping=-1)" in err


def test_host_error_names_the_argument(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A host that does not resolve said "cannot write results" (issue 21 item 9)."""
    monkeypatch.setenv("SHELLGUIDE_LIVE_KEY", "k" * 32)  # the key is checked before the host
    scenario = str(Path(__file__).parent.parent / "scenarios" / "paper_trajectory1.yaml")
    argv = ["sim-robot", scenario, "--connect", "no-such-host.invalid:9000", "--quiet"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--connect no-such-host.invalid:9000: cannot reach the host" in err, err
    assert "cannot write results" not in err and len(err.strip().splitlines()) == 1
