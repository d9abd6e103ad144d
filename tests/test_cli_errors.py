"""Every CLI error in one format, one line per problem; a file's problems all at once."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from tests.helpers import ROBOT, scenario_dict

import shellguide as sg
from shellguide.cli import main
from shellguide.core.errors import ConfigError


def _robot_with_two_bad_shells(tmp_path: Path) -> Path:
    data = yaml.safe_load(Path(ROBOT).read_text())
    data["shells"] = [
        {"name": "a", "link": "link9"},
        {"name": "b", "link": "link3", "reacting_joints": ["joint7"]},
    ]
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_every_shell_problem_of_a_robot_file_is_reported(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as err:
        sg.load_robot(_robot_with_two_bad_shells(tmp_path))
    fields = [field for field, _ in err.value.problems]
    assert fields == ["shells[0].link", "shells[1].reacting_joints[0]"]


def test_validate_and_run_print_the_same_lines(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = _robot_with_two_bad_shells(tmp_path)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(scenario_dict(robot=str(robot))))
    assert main(["validate", str(scenario)]) == 2
    validate = capsys.readouterr().err
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    run = capsys.readouterr().err
    assert validate == run
    lines = run.splitlines()
    assert len(lines) == 2 and all(line.startswith("shellguide: error: ") for line in lines)
    assert "shells[0].link" in lines[0] and "shells[1].reacting_joints[0]" in lines[1]


XARM = Path(__file__).parent / "data" / "urdf" / "xarm7_mimic.urdf"


def _urdf_robot_with_errors_in_every_section(tmp_path: Path) -> Path:
    """Two bad joints entries, two bad locked joints, two bad shells: six problems."""
    data = {
        "urdf": str(XARM),
        "default_acceleration_limit": 10.0,
        "locked_joints": {"no_such_joint": 0.1, "joint1": 99.0},
        "joints": [{"name": "jointX"}, {"name": "left_finger_joint", "velocity_limit": 1.0}],
        "shells": [
            {"name": "a", "link": "no_link"},
            {"name": "b", "link": "link5", "reacting_joints": ["joint7"]},
        ],
    }
    path = tmp_path / "xarm.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_every_problem_of_a_urdf_robot_file_is_reported(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as err:
        sg.load_robot(_urdf_robot_with_errors_in_every_section(tmp_path))
    fields = [field for field, _ in err.value.problems]
    assert fields == [
        "locked_joints.no_such_joint",
        "locked_joints.joint1",
        "joints[0].name",
        "joints[1].name",
        "shells[0].link",
        "shells[1].reacting_joints[0]",
    ]


def test_every_joints_and_shells_problem_of_a_robot_file_is_reported(tmp_path: Path) -> None:
    path = _urdf_robot_with_errors_in_every_section(tmp_path)
    data = yaml.safe_load(path.read_text())
    del data["locked_joints"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        sg.load_robot(path)
    fields = [field for field, _ in err.value.problems]
    assert fields == [
        "joints[0].name",
        "joints[1].name",
        "shells[0].link",
        "shells[1].reacting_joints[0]",
    ]
    assert "joints are ['joint1'" in err.value.problems[0][1]


def test_a_dh_robot_reports_its_joint_count_and_shell_problems_together(tmp_path: Path) -> None:
    data = yaml.safe_load(Path(ROBOT).read_text())
    data["joints"] = data["joints"][:3]
    data["shells"][0]["link"] = "link9"
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        sg.load_robot(path)
    assert [field for field, _ in err.value.problems] == ["joints", "shells[0].link"]


def _scenario_with_errors_in_every_section(tmp_path: Path) -> Path:
    data = scenario_dict(
        initial_q=[0, 1, 2],
        inputs=[
            {"shell": "link9", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1},
            {"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1},
        ],
        psi={"shell": "link5"},
        methods=[
            {"name": "dls", "controller": {"solver": "dlsX"}},
            {"name": "qp", "controller": {"solver": "qp", "weights": {"link7": {}}}},
        ],
    )
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_every_problem_of_a_scenario_file_is_reported_by_validate_and_run_alike(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = _scenario_with_errors_in_every_section(tmp_path)
    assert main(["validate", str(scenario)]) == 2
    validate = capsys.readouterr().err
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    run = capsys.readouterr().err
    assert validate == run
    lines = run.splitlines()
    assert all(line.startswith(f"shellguide: error: {scenario}: ") for line in lines)
    fields = [line.split(": ")[3] for line in lines]
    assert fields == [
        "initial_q",
        "inputs[0].shell",
        "psi.shell",
        "methods[0].controller.solver",
        "methods[1].controller.weights.link7",
    ]


def test_a_schema_problem_and_the_problems_against_the_robot_come_together(
    tmp_path: Path,
) -> None:
    """A bad value (schema) no longer hides an unknown link or joint (checks on the robot)."""
    path = _urdf_robot_with_errors_in_every_section(tmp_path)
    data = yaml.safe_load(path.read_text())
    del data["locked_joints"]
    data["joints"].append({"name": "joint2", "velocity_limit": -1.0})
    data["unknown_key"] = 1
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        sg.load_robot(path)
    assert [field for field, _ in err.value.problems] == [
        "joints[2].velocity_limit",
        "unknown_key",
        "joints[0].name",
        "joints[1].name",
        "shells[0].link",
        "shells[1].reacting_joints[0]",
    ]


def test_a_bad_list_entry_does_not_renumber_the_others(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = {"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1}
    data = scenario_dict(
        inputs=[
            {**good, "direction": [0, 0, 0]},  # schema: removed to check the rest
            good,
            {**good, "shell": "link9"},  # against the robot: inputs[2], not inputs[1]
        ],
        methods=[{"name": "dls"}, {"name": "dls"}],
    )
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(data))
    assert main(["validate", str(scenario)]) == 2
    validate = capsys.readouterr().err
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err == validate
    fields = [line.split(": ")[3] for line in validate.splitlines()]
    assert fields == ["inputs[0]", "methods[1].name", "inputs[2].shell"]


def test_every_problem_of_one_shell_is_reported(tmp_path: Path) -> None:
    shell = {
        "name": "b",
        "link": "link5",
        "reacting_joints": ["joint7", "no_such_joint", "joint1"],
        "direct_rotation_joint": "joint6",
    }
    data = {"urdf": str(XARM), "default_acceleration_limit": 10.0, "shells": [shell]}
    path = tmp_path / "xarm.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        sg.load_robot(path)
    assert [field for field, _ in err.value.problems] == [
        "shells[0].reacting_joints[0]",
        "shells[0].reacting_joints[1]",
        "shells[0].direct_rotation_joint",
    ]


@pytest.mark.parametrize("timing", [{"dt": -0.001}, {"dt": None}, {"duration": "soon"}])
def test_a_bad_or_missing_timing_field_hides_no_other_problem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], timing: dict[str, object]
) -> None:
    """A bad required ``dt``/``duration`` stopped the checks against the robot (only its own
    line came out); it now holds a placeholder for them, and the tick count is not checked."""
    data = scenario_dict()
    for key, value in timing.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    data["initial_q"] = [0.0, 1.0]
    data["inputs"][0]["shell"] = "link9"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["validate", str(path)]) == 2
    validate = capsys.readouterr().err
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err == validate
    fields = [line.split(": ")[3] for line in validate.splitlines()]
    assert fields == [next(iter(timing)), "initial_q", "inputs[0].shell"]
