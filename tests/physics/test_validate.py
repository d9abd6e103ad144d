"""Bad physics input: one message naming the file and the field, exit status 2."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from tests.physics.helpers import ROBOT, physics_dict, write

from shellguide.cli import main


def _fails_with(capsys, tmp_path: Path, data: dict[str, Any], *needles: str) -> str:
    argv = ["run", str(write(tmp_path, data)), "--out", str(tmp_path / "out"), "--physics"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err
    return err


def test_negative_shell_stiffness_in_the_robot_file(capsys, tmp_path: Path) -> None:
    robot = yaml.safe_load(ROBOT.read_text())
    robot["shells"][0]["stiffness_translation"] = -300
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(robot))
    _fails_with(
        capsys,
        tmp_path,
        physics_dict(robot="robot.yaml"),
        "robot.yaml",
        "shells[0].stiffness_translation",
        "greater than 0",
    )


@pytest.mark.parametrize(
    ("physics", "field", "what"),
    [
        ({"hand": {"stiffness": -1}}, "physics.hand.stiffness", "greater than 0"),
        ({"hand": {"damping": -1}}, "physics.hand.damping", "greater than or equal to 0"),
        ({"timestep": 0.0003}, "physics.timestep", "integer multiple"),
        ({"servo": {"kv": [1, 2]}}, "physics.servo.kv", "one value or 5"),
        (
            {
                "paths": {
                    "link9": {
                        "type": "straight",
                        "direction": [1, 0, 0],
                        "distance": 1,
                        "duration": 1,
                    }
                }
            },
            "physics.paths.link9",
            "unknown shell",
        ),
        ({"paths": {"link3": {"type": "circle"}}}, "physics.paths.link3", "straight"),
        (
            {"encoders": {"noise_translation": -1e-3}},
            "physics.encoders.noise_translation",
            "greater than or equal",
        ),
        ({"integrator": "rk4"}, "physics.integrator", "implicitfast"),
        ({"hands": {}}, "physics.hands", "unknown key"),
    ],
)
def test_bad_physics_block(capsys, tmp_path: Path, physics, field: str, what: str) -> None:
    _fails_with(capsys, tmp_path, physics_dict(physics=physics), "phys.yaml", field, what)


def test_unknown_simulation(capsys, tmp_path: Path) -> None:
    _fails_with(capsys, tmp_path, physics_dict(simulation="fem"), "simulation", "kinematic")


def test_negative_shell_override(capsys, tmp_path: Path) -> None:
    data = physics_dict(shells={"link3": {"mass": 0}})
    _fails_with(capsys, tmp_path, data, "shells.link3.mass", "greater than 0")


def test_render_frames_must_be_non_negative(capsys, tmp_path: Path) -> None:
    argv = [
        "run",
        str(write(tmp_path, physics_dict())),
        "--out",
        str(tmp_path / "o"),
        "--render",
        "-1",
    ]
    assert main(argv) == 2
    assert "--render -1" in capsys.readouterr().err
