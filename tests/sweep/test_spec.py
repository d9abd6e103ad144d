"""Sweep files: expansion into cells and one-line errors naming the field."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from tests.sweep.helpers import ROOT, SCENARIOS, write_sweep

import shellguide
from shellguide.core.errors import ConfigError
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.scenario import scenario_from_mapping
from shellguide.sweep.spec import load_sweep, registered_methods


def test_minimal_sweep_file_of_the_issue() -> None:
    plan = load_sweep(ROOT / "sweeps" / "minimal.yaml")
    assert plan.n_cells == 4
    cells = list(plan.cells())
    assert [(c.params["controller.damping"], c.method) for c in cells] == [
        (0.01, "dls"),
        (0.01, "qp"),
        (0.1, "dls"),
        (0.1, "qp"),
    ]
    scenario = scenario_from_mapping(cells[1].mapping, plan.scenario_file)
    assert scenario.methods == ["qp"]
    assert scenario.method("qp").damping == 0.01
    assert scenario.method("qp").solver == "qp"


def test_ranges_pose_push_and_trajectories(tmp_path: Path) -> None:
    path = write_sweep(
        tmp_path,
        {
            "controller.damping": {"log": [1e-4, 1e-1], "n": 4},
            "pose": {"grid": {"joint2": {"linear": ["pi/2", "3*pi/2"], "n": 3}}},
            "push": {"linear": [0, 360], "n": 4, "endpoint": False},
            "trajectory": {
                "slow": {"inputs.0.amplitude": 0.05, "inputs.0.frequency": 0.5},
                "fast": {"inputs.0.amplitude": 0.5, "inputs.0.frequency": 1},
            },
            "method": ["dls"],
        },
    )
    plan = load_sweep(path)
    assert plan.n_cells == 4 * 3 * 4 * 2
    assert plan.param_columns == [
        "controller.damping",
        "q0.joint2",
        "push_deg",
        "trajectory",
        "method",
    ]
    damping = sorted({c.params["controller.damping"] for c in plan.cells()})
    assert damping == pytest.approx([1e-4, 1e-3, 1e-2, 1e-1])
    cell = plan.cell(plan.n_cells - 1)  # the last value of every axis
    assert cell.params["push_deg"] == 270.0
    assert cell.params["q0.joint2"] == pytest.approx(1.5 * math.pi)
    assert cell.mapping["initial_q"][1] == pytest.approx(1.5 * math.pi)
    assert cell.mapping["inputs"][0]["direction"] == pytest.approx([0.0, -1.0, 0.0], abs=1e-15)
    assert cell.mapping["inputs"][0]["frequency"] == 1
    assert cell.params["trajectory"] == "fast"


def test_random_poses_are_seeded_and_inside_limits(tmp_path: Path) -> None:
    axes = {"pose": {"random": 5, "seed": 3, "within": {"joint2": [2.0, 2.5]}}, "method": ["dls"]}
    a = load_sweep(write_sweep(tmp_path, axes))
    b = load_sweep(write_sweep(tmp_path, axes))
    rows = [c.params for c in a.cells()]
    assert rows == [c.params for c in b.cells()]
    assert [r["pose"] for r in rows] == [0, 1, 2, 3, 4]
    assert all(2.0 <= r["q0.joint2"] <= 2.5 for r in rows)
    assert all(-math.pi <= r["q0.joint1"] <= math.pi for r in rows)
    assert len({r["q0.joint1"] for r in rows}) == 5


def test_methods_come_from_the_registry(tmp_path: Path) -> None:
    assert registered_methods() == list(shellguide.SOLVERS)
    plan = load_sweep(write_sweep(tmp_path, {"method": "all"}))
    assert list(plan.method_axis.values) == list(shellguide.SOLVERS)
    # a registered strategy the scenario does not list runs with the scenario's base controller
    plan = load_sweep(write_sweep(tmp_path, {"method": ["sdls"]}))
    assert plan.cell(0).mapping["controller"] == {
        "damping": 0.1,
        "limiter": "clip",
        "solver": "sdls",
    }
    # no method axis: the scenario's methods, innermost
    plan = load_sweep(write_sweep(tmp_path, {"controller.damping": [0.1, 0.2]}))
    assert plan.param_columns == ["controller.damping", "method"]
    own = [m["name"] for m in load_yaml(SCENARIOS / "paper_trajectory1.yaml")["methods"]]
    assert list(plan.method_axis.values) == own
    assert plan.n_cells == 2 * len(own)


@pytest.mark.parametrize(
    ("axes", "top", "match"),
    [
        (
            {"controller.damping": [-1]},
            {},
            r"axes\.controller\.damping: value -1\.?0? is rejected "
            r"by the scenario: controller\.damping: damping must be a finite number >= 0",
        ),
        (
            {"controller.dampin": [1]},
            {},
            r"axes\.controller\.dampin: .*unknown controller parameter\(s\) \['dampin'\]; valid",
        ),
        ({"inputs.4.amplitude": [1]}, {}, r"axes\.inputs\.4\.amplitude: .*index 4 out of range"),
        ({"method": ["nope"]}, {}, r"axes\.method: unknown method 'nope'.*registered"),
        (
            {"controller.damping": {"log": [0, 1], "n": 3}},
            {},
            r"axes\.controller\.damping: 'log' bounds must be > 0",
        ),
        (
            {"controller.damping": []},
            {},
            r"axes\.controller\.damping: an axis needs at least one value",
        ),
        ({"pose": {"grid": {"joint9": [0]}}}, {}, r"axes\.pose\.grid\.joint9: unknown joint"),
        (
            {"push": {"angles": [0], "shell": "link5"}},
            {},
            r"axes\.push\.shell: shell 'link5' has no input",
        ),
        (
            {"methods.0.controller.damping": [1]},
            {},
            r"axes\.methods\.0\.controller\.damping: a cell runs one method",
        ),
        ({"dt": [0.001]}, {"colour": 1}, r"colour: unknown key; valid keys are"),
        ({"dt": [0.001]}, {"scenario": "missing.yaml"}, r"scenario: file not found"),
        (
            {"shells.link3.gain_translation": [0]},
            {},
            r"axes\.shells\.link3\.gain_translation: .*greater than 0",
        ),
    ],
)
def test_errors_name_the_sweep_field(tmp_path: Path, axes: dict, top: dict, match: str) -> None:
    path = write_sweep(tmp_path, axes, **top)
    with pytest.raises(ConfigError, match=match) as info:
        load_sweep(path)
    message = str(info.value)
    assert message.startswith(str(path.resolve()))
    assert "\n" not in message


def test_optional_methods_are_skipped_until_registered(tmp_path: Path) -> None:
    plan = load_sweep(write_sweep(tmp_path, {"method": ["dls", "not_yet?", "qp?"]}))
    assert plan.method_axis.values == ("dls", "qp")
    assert plan.method_axis.skipped == ("not_yet",)
    with pytest.raises(ConfigError, match=r"axes\.method: none of the optional methods"):
        load_sweep(write_sweep(tmp_path, {"method": ["not_yet?"]}))


def test_max_ticks_is_enforced_like_load_scenario(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, {"duration": [0.04, 0.5]})
    with pytest.raises(ConfigError, match=r"axes\.duration: value 0\.5 .*duration: .*100"):
        load_sweep(path, max_ticks=100)
    assert load_sweep(path, max_ticks=500).max_ticks == 500
