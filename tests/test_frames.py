"""``shellguide frames``: shell frames in world coordinates; pushes along unsensed axes warned."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.helpers import DATA, scenario_dict

import shellguide as sg
from shellguide.cli import main
from shellguide.frames import shell_frames, unsensed_pushes
from shellguide.scenarios.scenario import load_scenario


def _ur5(tmp_path: Path) -> Path:
    data = {
        "name": "ur5",
        "urdf": str(DATA / "urdf" / "ur5_robot.urdf"),
        "default_acceleration_limit": 10.0,
        "shells": [
            {"name": "forearm", "link": "forearm_link"},
            {"name": "wrist", "link": "wrist_1_link", "dofs": ["tx", "rz"]},
        ],
    }
    path = tmp_path / "ur5.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_frames_are_the_shell_frames_in_world_coordinates(tmp_path: Path) -> None:
    robot = sg.load_robot(_ur5(tmp_path))
    q = np.array([0.0, -np.pi / 2, np.pi / 2, 0.0, 0.0, 0.0])
    forearm, wrist = shell_frames(robot, q)
    pose = robot.frame_pose(q, "forearm_shell")
    assert np.allclose(forearm.point, pose.translation)
    assert np.allclose(forearm.axis("x"), [0, 0, -1], atol=1e-9)  # "sideways" is down here
    assert forearm.sensed == ("tx", "ty", "rz") and forearm.unsensed == ("tz", "rx", "ry")
    assert forearm.joints == ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint")
    assert wrist.unsensed_translations() == ["y", "z"]


def test_frames_command_text_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _ur5(tmp_path)
    assert main(["frames", str(path), "--q", "0 -pi/2 pi/2 0 0 0"]) == 0
    out = capsys.readouterr().out
    assert "shell forearm on link forearm_link" in out
    assert "x axis  [+0.000, +0.000, -1.000]: reads tx" in out and "unsensed: tz, rx, ry" in out
    assert main(["frames", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in doc["shells"]] == ["forearm", "wrist"] and doc["q"] == [0.0] * 6


def test_frames_bad_q_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["frames", str(_ur5(tmp_path)), "--q", "0 1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--q: the robot has 6 joints, got 2" in err


def test_a_world_push_along_the_shell_axis_is_warned(
    write_scenario, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    q0 = [0, "pi", 0, "pi/2", 0]
    robot = sg.load_robot(scenario_dict()["robot"])
    axis = robot.frame_pose(np.array([0, np.pi, 0, np.pi / 2, 0]), "link3_shell").rotation[:, 2]
    data = scenario_dict(initial_q=q0)
    data["inputs"] = [
        {"shell": "link3", "frame": "world", "direction": [float(v) for v in axis],
         "amplitude": 0.01, "frequency": 1}
    ]  # fmt: skip
    path = write_scenario(data)
    (line,) = unsensed_pushes(load_scenario(path))
    assert "inputs[0]" in line and "unsensed z axis" in line and "0 deg" in line
    assert main(["run", str(path), "--out", str(path.parent / "out"), "--no-plots"]) == 0
    assert "shellguide: warning:" in capsys.readouterr().err
    meta = json.loads(next((path.parent / "out").glob("*/metadata.json")).read_text())
    assert meta["warnings"] == [line]  # the flag the result keeps
    assert main(["frames", str(path)]) == 0
    assert "unsensed z axis" in capsys.readouterr().err
    sideways = scenario_dict()  # [1, 0, 0] in the shell frame: sensed
    assert unsensed_pushes(load_scenario(write_scenario(sideways, "s.yaml"))) == []


def test_a_live_sim_push_along_the_shell_axis_is_warned(
    write_scenario, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    from shellguide.live.live_cli import make_driver

    robot = sg.load_robot(scenario_dict()["robot"])
    q0 = np.array([0, np.pi, 0, np.pi / 2, 0])
    axis = robot.frame_pose(q0, "link3_shell").rotation[:, 2]
    data = scenario_dict(initial_q=[0, "pi", 0, "pi/2", 0])
    data["inputs"][0].update(frame="world", direction=[float(v) for v in axis])
    path = write_scenario(data)
    make_driver(f"sim://{path}", robot, 0.02)
    err = capsys.readouterr().err
    assert "shellguide: warning:" in err and "unsensed z axis" in err


def test_frames_names_the_mimic_joints_that_are_not_in_q(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tmp_path / "xarm.yaml"
    fields = {"urdf": str(DATA / "urdf" / "xarm7_mimic.urdf"), "default_acceleration_limit": 10}
    robot.write_text(yaml.safe_dump({**fields, "shells": [{"name": "s", "link": "link5"}]}))
    assert main(["frames", str(robot)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == "mimic joint left_finger_joint = 1 * drive_joint + 0 (not in q)"
