"""Dotted-path overrides of raw mappings (shellguide.scenarios.overrides)."""

from __future__ import annotations

import pytest
from tests.helpers import ROOT

from shellguide.core.errors import ConfigError
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.overrides import (
    OverrideError,
    apply_overrides,
    parse_assignment,
    parse_path,
    set_path,
)
from shellguide.scenarios.scenario import scenario_from_mapping

SCENARIO = ROOT / "scenarios" / "paper_trajectory2.yaml"


def test_parse_path_dots_and_brackets() -> None:
    assert parse_path("inputs.0.amplitude") == ("inputs", 0, "amplitude")
    assert parse_path("inputs[0].amplitude") == ("inputs", 0, "amplitude")
    assert parse_path("shells.link3.gain_translation") == ("shells", "link3", "gain_translation")


@pytest.mark.parametrize("bad", ["", "a..b", ".a", "a.", "a[x]", "a]"])
def test_parse_path_rejects_malformed(bad: str) -> None:
    with pytest.raises(OverrideError):
        parse_path(bad)


def test_apply_creates_maps_and_leaves_input_alone() -> None:
    data = {"controller": {"damping": 0.1}, "inputs": [{"amplitude": 0.1}]}
    out = apply_overrides(
        data,
        {"controller.damping": 0.01, "shells.link3.gain_translation": 25, "inputs.0.amplitude": 1},
    )
    assert out["controller"]["damping"] == 0.01
    assert out["shells"] == {"link3": {"gain_translation": 25}}
    assert out["inputs"][0]["amplitude"] == 1
    assert data == {"controller": {"damping": 0.1}, "inputs": [{"amplitude": 0.1}]}


def test_later_pairs_win_and_values_are_copied() -> None:
    point = [0.0, 0.0, 0.1]
    out = apply_overrides({}, [("a.b", 1), ("a.b", 2), ("p", point)])
    point.append(9.0)
    assert out == {"a": {"b": 2}, "p": [0.0, 0.0, 0.1]}


def test_errors_name_the_path() -> None:
    data = {"dt": 0.001, "inputs": [{"amplitude": 0.1}]}
    with pytest.raises(OverrideError, match=r"inputs\[3\]: index 3 out of range.*0\.\.0"):
        set_path(data, "inputs.3.amplitude", 1)
    with pytest.raises(OverrideError, match=r"dt\.x: dt is a float"):
        set_path(data, "dt.x", 1)
    with pytest.raises(OverrideError, match=r"inputs\.amplitude: inputs is a list"):
        set_path(data, "inputs.amplitude", 1)
    for exc in (OverrideError("x"),):
        assert "\n" not in str(exc)


def test_parse_assignment() -> None:
    assert parse_assignment("controller.damping=0.05") == ("controller.damping", 0.05)
    assert parse_assignment("shells.link3.point=[0, 0, 0.2]") == (
        "shells.link3.point",
        [0, 0, 0.2],
    )
    assert parse_assignment("initial_q.1=pi/2") == ("initial_q.1", "pi/2")
    with pytest.raises(OverrideError, match="expected key=value"):
        parse_assignment("controller.damping")
    with pytest.raises(OverrideError, match=r"controller.damping: value .* not valid YAML"):
        parse_assignment("controller.damping=[1,")


def test_scenario_schema_judges_overridden_values() -> None:
    raw = load_yaml(SCENARIO)
    ok = scenario_from_mapping(apply_overrides(raw, {"controller.damping": 0.02}), SCENARIO)
    assert all(cfg.damping == 0.02 for cfg in ok.configs.values())
    with pytest.raises(ConfigError, match=r"controller\.damping: damping must be a finite num"):
        scenario_from_mapping(apply_overrides(raw, {"controller.damping": -1}), SCENARIO)
    with pytest.raises(ConfigError, match=r"controller\.dampin: unknown controller param"):
        scenario_from_mapping(apply_overrides(raw, {"controller.dampin": 1}), SCENARIO)


def test_robot_memo_reuses_the_model() -> None:
    raw = load_yaml(SCENARIO)
    memo: dict = {}
    a = scenario_from_mapping(raw, SCENARIO, robots=memo)
    b = scenario_from_mapping(
        apply_overrides(raw, {"controller.damping": 0.5}), SCENARIO, robots=memo
    )
    c = scenario_from_mapping(
        apply_overrides(raw, {"shells.link3.gain_translation": 25}), SCENARIO, robots=memo
    )
    assert a.robot is b.robot
    assert c.robot is not a.robot
    assert c.robot.shell("link3").gain_translation == 25
    assert len(memo) == 2
