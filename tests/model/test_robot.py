"""Robot configuration files: DH and URDF loading, and errors that name their field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.helpers import CONFIGS, DATA, ROBOT

import shellguide as sg


def _paper_dict() -> dict:
    return yaml.safe_load((CONFIGS / "robot_5dof.yaml").read_text())


def _write(tmp_path: Path, data: dict | str, name: str = "robot.yaml") -> Path:
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return p


def _error(tmp_path: Path, data: dict | str) -> sg.ConfigError:
    path = _write(tmp_path, data)
    with pytest.raises(sg.ConfigError) as exc:
        sg.load_robot(path)
    assert str(path) in str(exc.value)
    return exc.value


def test_paper_robot_shells(paper_robot) -> None:
    assert list(paper_robot.shells) == ["link3", "link5"]
    s3 = paper_robot.shell("link3")
    assert s3.link == "link3" and s3.dofs == ("tx", "ty", "rz")
    assert s3.reacting.tolist() == [0, 1, 2] and s3.direct_rotation_joint == 2
    np.testing.assert_allclose(s3.point, [0, 0, 0.3835 / 2])
    with pytest.raises(ValueError, match=r"shells are \['link3', 'link5'\]"):
        paper_robot.shell("link4")


def test_numbers_accept_pi_expressions(tmp_path) -> None:
    data = _paper_dict()
    data["dh"][0]["alpha"] = "pi/2"
    data["joints"][0]["velocity_limit"] = "4*pi/3"
    robot = sg.load_robot(_write(tmp_path, data))
    assert robot.velocity_limit[0] == pytest.approx(4 * np.pi / 3)


@pytest.mark.parametrize(
    ("mutate", "field", "words"),
    [
        (lambda d: d.update(colour="red"), "colour", "unknown key"),
        (
            lambda d: d["joints"][1].update(velocity_limit=-1),
            "joints[1].velocity_limit",
            "greater than 0",
        ),
        (
            lambda d: d["joints"][2].update(acceleration_limit=0),
            "joints[2].acceleration_limit",
            "greater than 0",
        ),
        (lambda d: d["dh"][0].update(b="pie"), "dh[0].b", "expression"),
        (lambda d: d["shells"][0].update(point=[0.0, 0.1]), "shells[0].point", ""),
        (lambda d: d["shells"][0].update(link="link9"), "shells[0].link", "valid links are"),
        (lambda d: d["shells"][0].update(dofs=["tx", "tq"]), "shells[0].dofs[1]", "'tx'"),
        (
            lambda d: d["shells"][0].update(reacting_joints=["joint4"]),
            "shells[0].reacting_joints[0]",
            "does not move link",
        ),
        (
            lambda d: d["shells"][0].update(gain_translation="fast"),
            "shells[0].gain_translation",
            "",
        ),
        (lambda d: d["joints"].pop(), "joints", "one joint entry per DH row"),
        (lambda d: d.pop("dh"), "<top level>", "exactly one of 'dh'"),
        (
            lambda d: d["joints"][0].update(position_limit=[1.0, -1.0]),
            "joints[0].position_limit",
            "lower < upper",
        ),
    ],
)
def test_errors_name_file_and_field(tmp_path, mutate, field, words) -> None:
    data = _paper_dict()
    mutate(data)
    err = _error(tmp_path, data)
    fields = [f for f, _ in err.problems]
    assert field in fields, err
    assert words in str(err)


def test_malformed_yaml_and_missing_file(tmp_path) -> None:
    err = _error(tmp_path, "name: [unclosed\n")
    assert "malformed YAML at line" in str(err)
    with pytest.raises(sg.ConfigError, match="file not found"):
        sg.load_robot(tmp_path / "nope.yaml")


def test_urdf_errors(tmp_path) -> None:
    (tmp_path / "bad.urdf").write_text("<robot name='x'><link name='a'></robot>")
    err = _error(tmp_path, {"urdf": "bad.urdf", "default_acceleration_limit": 1.0})
    assert err.problems[0][0] == "urdf" and "does not parse" in str(err)
    err = _error(tmp_path, {"urdf": "missing.urdf"})
    assert "URDF file not found" in str(err)
    data = yaml.safe_load((DATA / "robot_iiwa7.yaml").read_text())
    data["urdf"] = str(DATA / "iiwa7.urdf")
    data.pop("default_acceleration_limit")
    err = _error(tmp_path, data)
    assert "no acceleration limit" in str(err)
    data["default_acceleration_limit"] = 5.0
    data["shells"][0]["link"] = "link99"
    err = _error(tmp_path, data)
    assert err.problems[0][0] == "shells[0].link" and "link3" in str(err)


def test_urdf_robot_limits_and_shells() -> None:
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    assert robot.nv == 7
    np.testing.assert_allclose(robot.velocity_limit, [1.48, 1.48, 1.75, 1.31, 2.27, 2.36, 2.36])
    np.testing.assert_allclose(robot.acceleration_limit, [10.0] * 6 + [20.0])
    assert robot.position_upper is not None
    np.testing.assert_allclose(robot.position_upper[:2], [2.96, 2.09])
    fore = robot.shell("forearm")
    assert fore.reacting.tolist() == [0, 1, 2, 3, 4]
    np.testing.assert_allclose(fore.point, [0.0, 0.0, 0.2155 / 2])


def test_more_config_errors(tmp_path) -> None:
    data = _paper_dict()
    data["shells"][0]["direct_rotation_joint"] = "joint5"
    err = _error(tmp_path, data)
    assert err.problems[0][0] == "shells[0].direct_rotation_joint"
    assert "does not move link 'link3'" in str(err)
    data = _paper_dict()
    data["shells"][0]["reacting_joints"] = []
    err = _error(tmp_path, data)
    assert err.problems[0][0] == "shells[0].reacting_joints"
    data = _paper_dict()
    data["joints"][0]["velocity_limit"] = "10**10**10"
    err = _error(tmp_path, data)
    assert err.problems[0][0] == "joints[0].velocity_limit"


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (
            lambda d: d.update(colour="red"),
            "unknown key 'colour'; valid keys here are ['name', 'dh', 'urdf',",
        ),
        (
            lambda d: d["shells"][0].update(gian_translation=1.0),
            "shells[0].gian_translation: unknown key 'gian_translation'; valid keys here are "
            "['name', 'link', 'point'",
        ),
        (lambda d: d["shells"][0].update(point=[0.1, 0.2]), "expected exactly 3 values"),
        (
            lambda d: d["joints"][0].update(position_limit=[-1.0]),
            "expected exactly 2 values [lower, upper], got 1",
        ),
    ],
)
def test_robot_file_messages_say_what_is_valid(tmp_path, change, expected) -> None:  # type: ignore[no-untyped-def]
    data = yaml.safe_load(ROBOT.read_text())
    change(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(sg.ConfigError) as err:
        sg.load_robot(path)
    assert expected in str(err.value)
