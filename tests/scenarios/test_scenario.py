"""Scenario schema: shipped files load; every error names the file, the field and what is valid."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.helpers import ROBOT, SCENARIOS, scenario_dict, scenario_writer

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.scenarios.scenario import load_scenario


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path: Path) -> None:
    sc = load_scenario(path)
    assert sc.methods and sc.n_ticks > 0
    assert len(sc.sha256) == 64


def test_required_scenarios_are_shipped() -> None:
    names = {p.stem for p in SCENARIOS.glob("*.yaml")}
    assert {
        "paper_trajectory1",
        "paper_trajectory2",
        "paper_trajectory3",
        "two_shells",
        "singular_crossing",
    } <= names
    table3 = {1: (0.1, 1.0), 2: (0.5, 1.0), 3: (0.1, 3.0)}
    for i, (amp, freq) in table3.items():
        inp = load_scenario(SCENARIOS / f"paper_trajectory{i}.yaml").spec.inputs[0]
        assert (inp.amplitude, inp.frequency) == (amp, freq)
    two = load_scenario(SCENARIOS / "two_shells.yaml").spec.inputs
    assert {i.shell for i in two} == {"link3", "link5"}
    assert two[0].direction != two[1].direction


def _error(write_scenario, data) -> ConfigError:
    path = write_scenario(data)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.file is not None
    return info.value


def test_defaults_resolve_per_method(write_scenario) -> None:
    data = scenario_dict(
        controller={"damping": 0.05, "limiter": "scale", "weights": {"link3": {"translation": 2.0}}}
    )
    data["methods"][0]["controller"]["damping"] = 0.2
    data["methods"][3]["controller"]["weights"] = {"link5": {"rotation": 0.5}}
    sc = load_scenario(write_scenario(data))
    assert sc.method("dls").damping == 0.2
    assert sc.method("qp").damping == 0.05
    assert sc.method("qp").limiter == "scale"
    # (translation, rotation, along, across, axial): parts left out are the robot file's
    assert sc.method("qp").weights == {
        "link3": (2.0, 1.0, 0.25, 1.0, 10000.0),
        "link5": (1.0, 0.5, 0.25, 1.0, 10000.0),
    }
    assert sc.psi_shell == "link3"


def test_unknown_key_lists_valid_keys(write_scenario) -> None:
    data = scenario_dict()
    data["inputs"][0]["amplitud"] = 0.1
    err = _error(write_scenario, data)
    ((field, msg),) = err.problems
    assert field == "inputs[0].amplitud"
    assert "unknown key" in msg and "amplitude" in msg


def test_wrong_type(write_scenario) -> None:
    err = _error(write_scenario, scenario_dict(duration="long"))
    assert err.problems[0][0] == "duration"
    assert "'long'" in err.problems[0][1]


def test_wrong_vector_length(write_scenario) -> None:
    data = scenario_dict()
    data["inputs"][0]["direction"] = [1, 0]
    err = _error(write_scenario, data)
    assert any(f.startswith("inputs[0].direction") for f, _ in err.problems)
    err = _error(write_scenario, scenario_dict(initial_q=[0, 0, 0]))
    assert err.problems == [("initial_q", err.problems[0][1])]
    assert "needs 5 joint angles" in err.problems[0][1]


def test_unknown_shell(write_scenario) -> None:
    data = scenario_dict()
    data["inputs"][0]["shell"] = "link4"
    err = _error(write_scenario, data)
    assert err.problems[0][0] == "inputs[0].shell"
    assert "link3" in err.problems[0][1] and "link5" in err.problems[0][1]
    err = _error(write_scenario, scenario_dict(shells={"elbow": {"gain_translation": 2}}))
    assert err.problems[0][0] == "shells.elbow"


def test_missing_robot_file(write_scenario) -> None:
    err = _error(write_scenario, scenario_dict(robot="no_such_robot.yaml"))
    assert err.problems[0][0] == "robot"
    assert "not found" in err.problems[0][1]


def test_missing_scenario_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_scenario(tmp_path / "nope.yaml")


def test_malformed_yaml(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\ninputs: [\n")
    with pytest.raises(ConfigError, match="malformed YAML at line"):
        load_scenario(path)


@pytest.mark.parametrize("dt", [0, -0.001])
def test_non_positive_dt(write_scenario, dt: float) -> None:
    err = _error(write_scenario, scenario_dict(dt=dt))
    assert err.problems[0][0] == "dt"
    assert "greater than 0" in err.problems[0][1]


def test_semantic_errors(write_scenario) -> None:
    data = scenario_dict()
    data["inputs"][0]["direction"] = [0, 0, 1]
    assert "perpendicular" in str(_error(write_scenario, data))
    data = scenario_dict()
    data["methods"][1]["name"] = "dls"
    assert "unique" in str(_error(write_scenario, data))
    data = scenario_dict()
    data["methods"][0]["controller"]["solver"] = "magic"
    err = _error(write_scenario, data)
    assert err.problems[0][0] == "methods[0].controller.solver"
    assert "jacobian_transpose" in err.problems[0][1]
    data = scenario_dict(controller={"weights": {"link9": {"translation": 1.0}}})
    assert _error(write_scenario, data).problems[0][0] == "controller.weights.link9"
    data = scenario_dict(psi={"shell": "link5"})
    assert "no input" in _error(write_scenario, data).problems[0][1]


def test_robot_file_errors_name_the_robot_file(tmp_path: Path, write_scenario) -> None:
    robot = tmp_path / "robot.yaml"
    robot.write_text("dh: [{a: 0, b: 0.1, alpha: pi/2}]\njoints: [{name: j1, velocity_limt: 1}]\n")
    err = _error(write_scenario, scenario_dict(robot=str(robot)))
    assert err.file == str(robot)
    assert err.problems[0][0] == "joints[0].velocity_limt"


def test_controller_errors_name_where_the_field_was_set(tmp_path) -> None:
    from shellguide.core.errors import ConfigError
    from shellguide.scenarios.scenario import load_scenario

    write = scenario_writer(tmp_path)
    data = scenario_dict(controller={"backend": "no_such_solver"})
    with pytest.raises(ConfigError) as exc:
        load_scenario(write(data))
    assert exc.value.problems[0][0] == "controller.backend"
    data = scenario_dict()
    data["methods"][0]["controller"]["damping"] = -1.0
    with pytest.raises(ConfigError) as exc:
        load_scenario(write(data))
    assert exc.value.problems[0][0].startswith("methods[0].controller")
    data = scenario_dict(controller={"posture_weight": 0.1})
    with pytest.raises(ConfigError) as exc:
        load_scenario(write(data))  # dls and others have no posture term
    assert exc.value.problems[0][0] == "controller.posture_weight"


def test_initial_q_outside_limits_names_the_joint(write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import yaml

    data = yaml.safe_load(ROBOT.read_text())
    data["joints"][3]["position_limit"] = [0.0, 1.0]
    robot = tmp_path / "robot.yaml"
    robot.write_text(yaml.safe_dump(data))
    with pytest.raises(sg.ConfigError) as err:
        load_scenario(write_scenario(scenario_dict(robot=str(robot))))
    msg = str(err.value)
    assert "initial_q" in msg and "joint4 = 1.5708 not in [0, 1]" in msg and "joint2" not in msg
