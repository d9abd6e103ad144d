"""The frame task: a tool kept level through trajectory 1, hold and follow, errors, continuity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import shellguide as sg
from shellguide.core.errors import ConfigError, FieldError
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.scenario import scenario_from_mapping
from shellguide.sim.runner import run_method
from shellguide.tasks.frame import FrameTask

TRAJECTORY_1 = Path(__file__).resolve().parents[2] / "scenarios" / "paper_trajectory1.yaml"
LEVEL = {"frame": "flange", "orientation": "axis"}


def _flange_tilt_deg(frames: list[dict[str, object]]) -> float:
    """The largest angle (deg) of the flange's z axis from its start, trajectory 1, QP."""
    data = load_yaml(TRAJECTORY_1)
    data["controller"] = {**data["controller"], "frames": frames}
    data["methods"] = [{"name": "qp", "controller": {"solver": "qp"}}]
    scenario = scenario_from_mapping(data, TRAJECTORY_1)
    result = run_method(scenario, "qp")
    model = scenario.robot.model
    data_ = model.createData()
    fid = model.getFrameId("flange")
    axes = []
    for q in result.q:
        pin.framesForwardKinematics(model, data_, q)
        axes.append(data_.oMf[fid].rotation[:, 2].copy())
    cosines = np.clip(np.asarray(axes) @ axes[0], -1.0, 1.0)
    return float(np.degrees(np.arccos(cosines)).max())


@pytest.mark.slow
def test_a_level_tool_tilts_under_one_degree_through_trajectory_1() -> None:
    # without the task the flange tilts by 1.06 deg (the push turns the wrist a little)
    assert _flange_tilt_deg([]) > 1.0
    assert _flange_tilt_deg([LEVEL]) <= 1.0


def test_hold_keeps_the_frame_still_and_follow_leads_it(paper_robot: sg.Robot) -> None:
    task = FrameTask(paper_robot, "flange", position=True, orientation="none", gain=5.0)
    ctrl = sg.Controller(paper_robot, tasks=[task])
    q = np.array([0.1, 2.5, 0.2, 1.2, 0.3])
    out = ctrl.step(q, {}, 1e-3)
    assert np.allclose(out.qdot, 0.0, atol=1e-9)  # held where it is: no demand
    assert task.target_position is not None
    goal = task.target_position + np.array([0.0, 0.0, -0.02])
    task.set_target(position=goal)
    model, data = paper_robot.model, paper_robot.model.createData()
    fid = model.getFrameId("flange")
    for _ in range(2000):
        q = q + ctrl.step(q, {}, 1e-3).qdot * 1e-3
    pin.framesForwardKinematics(model, data, q)
    assert np.linalg.norm(data.oMf[fid].translation - goal) < 2e-3


def test_frames_from_yaml_name_the_field(paper_robot: sg.Robot) -> None:
    with pytest.raises(FieldError, match=r"unknown frame 'tool'"):
        sg.Controller(paper_robot, frames=[{"frame": "tool"}])
    with pytest.raises(FieldError, match=r"frame task 0: gain"):
        sg.Controller(paper_robot, frames=[{"frame": "flange", "gain": -1}])
    with pytest.raises(FieldError, match="solver='qp'"):
        sg.Controller(paper_robot, solver="dls", frames=[LEVEL])
    with pytest.raises(FieldError, match="frames must be a list"):
        sg.ControllerConfig(frames="flange")  # type: ignore[arg-type]


def test_scenario_frames_error_names_the_file() -> None:
    data = load_yaml(TRAJECTORY_1)
    data["controller"] = {**data["controller"], "frames": [{"frame": "flange", "axis": [0, 0]}]}
    with pytest.raises(
        ConfigError, match=r"paper_trajectory1.yaml: controller.frames\[0\].axis: .*3 values"
    ):
        scenario_from_mapping(data, TRAJECTORY_1)


def test_the_command_is_continuous_in_q(paper_robot: sg.Robot) -> None:
    q = np.array([0.1, 2.5, 0.2, 1.2, 0.3])
    commands = []
    for eps in (0.0, 1e-7):
        ctrl = sg.Controller(paper_robot, frames=[LEVEL])
        ctrl.step(q, {}, 1e-3)  # captures the reference at q
        commands.append(ctrl.step(q + eps, {"link5": [0.01, 0.0, 0.0]}, 1e-3).qdot)
    assert np.max(np.abs(commands[0] - commands[1])) < 1e-4
