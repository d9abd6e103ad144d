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
