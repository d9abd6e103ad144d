"""Controller.step: API contract, task semantics, fallbacks and the URDF robot end to end."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from tests.helpers import CONFIGS, DATA

import shellguide as sg

Q0 = np.array([0.3, 1.2, -0.4, 0.7, 0.2])


def _robot_with(**shell_overrides) -> sg.Robot:
    data = yaml.safe_load((CONFIGS / "robot_5dof.yaml").read_text())
    for j in data["joints"]:
        j["velocity_limit"], j["acceleration_limit"] = 1e3, 1e6
    for s in data["shells"]:
        s.update(shell_overrides.get(s["name"], {}))
    return sg.robot_from_config(data)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda c: c.step(np.zeros(4), {}, 0.001), r"q must have shape \(5,\)"),
        (lambda c: c.step(np.zeros(5), {"link4": np.zeros(3)}, 0.001), "unknown shell 'link4'"),
        (lambda c: c.step(np.zeros(5), {"link3": np.zeros(2)}, 0.001), r"readings\['link3'\]"),
        (lambda c: c.step(np.zeros(5), {"link3": "abc"}, 0.001), r"readings\['link3'\]"),
        (lambda c: c.step(np.zeros(5), {}, 0.0), "dt must be"),
        (lambda c: c.step(np.zeros(5), {}, -1.0), "dt must be"),
        (lambda c: c.step(np.zeros(5), {}, float("nan")), "dt must be"),
        (lambda c: c.step(np.zeros(5), [1, 2], 0.001), "readings must be a mapping"),
        (lambda c: c.reset(np.zeros(3)), "qdot must be"),
    ],
)
def test_programming_errors_name_the_argument(paper_robot, call, match) -> None:
    ctrl = sg.Controller(paper_robot)
    with pytest.raises(ValueError, match=match):
        call(ctrl)


def test_construction_errors_name_the_parameter(paper_robot) -> None:
    with pytest.raises(ValueError, match="solver must be one of"):
        sg.Controller(paper_robot, solver="magic")
    with pytest.raises(ValueError, match="not installed"):
        sg.Controller(paper_robot, backend="no_such_solver")
    with pytest.raises(ValueError, match="unknown controller parameter"):
        sg.Controller(paper_robot, dampingg=0.1)
    with pytest.raises(ValueError, match="limiter"):
        sg.Controller(paper_robot, solver="dls", limiter="squash")
    with pytest.raises(ValueError, match="unknown shell"):
        sg.Controller(paper_robot, weights={"nope": (1.0, 1.0)})


@pytest.mark.parametrize("solver", sg.SOLVERS)
def test_every_solver_moves_the_shell_point_with_the_push(solver) -> None:
    robot = _robot_with()
    ctrl = sg.Controller(robot, solver=solver)
    push = np.array([0.01, 0.005, 0.0])
    out = ctrl.step(Q0, {"link3": push}, dt=0.001)
    assert np.all(np.isfinite(out.qdot))
    J = sg.shell_jacobian(robot, Q0, "link3")
    v = J[:2] @ out.qdot  # velocity of the shell point, shell frame, x-y
    push = push[:2]
    if out.info.fallback:
        assert solver == "inverse"  # 2x3 translation block: not square, falls back
        assert "square" in (out.info.fallback_reason or "")
        assert out.info.solver == "dls"
    assert v @ push > 0.0
    cos = v @ push / (np.linalg.norm(v) * np.linalg.norm(push))
    assert cos > 0.8, f"{solver}: link moves at {np.degrees(np.arccos(cos)):.1f} deg to the push"


def test_unpushed_shell_makes_no_demand() -> None:
    """Link 5 rides on link 3: a zero reading on link 3 must not hold it still."""
    robot = _robot_with()
    ctrl = sg.Controller(robot, solver="qp")
    push5 = np.array([0.0, 0.01, 0.0])
    alone = ctrl.step(Q0, {"link5": push5}, 0.001).qdot
    ctrl.reset()
    out = ctrl.step(Q0, {"link5": push5, "link3": np.zeros(3)}, 0.001)
    np.testing.assert_allclose(out.qdot, alone, atol=1e-12)
    assert out.info.active_tasks == ("link5.translation", "link5.axial")
    J3 = sg.shell_jacobian(robot, Q0, "link3")
    assert np.linalg.norm(J3[:2] @ alone) > 1e-3  # link 3 does move with link 5


def test_hold_task_keeps_its_link_still() -> None:
    robot = _robot_with(link3={"hold": True})
    # a heavy hold: link 5 then moves with joints 4-5 only, as far as they can
    ctrl = sg.Controller(robot, solver="qp", damping=1e-4, weights={"link3": (100.0, 100.0)})
    out = ctrl.step(Q0, {"link5": np.array([0.0, 0.01, 0.0]), "link3": np.zeros(3)}, 0.001)
    assert "link3.translation" in out.info.active_tasks
    J3 = sg.shell_jacobian(robot, Q0, "link3")
    free = sg.Controller(_robot_with(), solver="qp", damping=1e-4)
    out_free = free.step(Q0, {"link5": np.array([0.0, 0.01, 0.0])}, 0.001)
    held, moving = np.linalg.norm(J3[:2] @ out.qdot), np.linalg.norm(J3[:2] @ out_free.qdot)
    assert held < 0.05 * moving


def test_deadband_turns_tiny_readings_into_no_demand(paper_robot) -> None:
    ctrl = sg.Controller(paper_robot, solver="qp")
    out = ctrl.step(Q0, {"link3": np.array([5e-5, 0.0, 5e-4])}, 0.001)
    assert out.info.active_tasks == ()
    np.testing.assert_array_equal(out.qdot, 0.0)


def test_closed_form_sums_shell_solutions_eq_27() -> None:
    robot = _robot_with()
    r3, r5 = np.array([0.01, 0.0, 0.02]), np.array([0.0, -0.01, 0.01])
    ctrl = sg.Controller(robot, solver="dls")
    both = ctrl.step(Q0, {"link3": r3, "link5": r5}, 0.001).qdot
    ctrl.reset()
    only3 = ctrl.step(Q0, {"link3": r3}, 0.001).qdot
    ctrl.reset()
    only5 = ctrl.step(Q0, {"link5": r5}, 0.001).qdot
    np.testing.assert_allclose(both, only3 + only5, atol=1e-12)
    # and each shell is the sum of its rotation and translation solutions (eqs. 25-27)
    ctrl.reset()
    rot = ctrl.step(Q0, {"link3": np.array([0.0, 0.0, 0.02])}, 0.001).qdot
    ctrl.reset()
    tra = ctrl.step(Q0, {"link3": np.array([0.01, 0.0, 0.0])}, 0.001).qdot
    np.testing.assert_allclose(only3, rot + tra, atol=1e-12)


def test_direct_rotations_map_to_the_aligned_joint_eq_28() -> None:
    robot = _robot_with()
    ctrl = sg.Controller(robot, solver="dls", direct_rotations=True, direct_rotation_gain=7.0)
    out = ctrl.step(Q0, {"link3": np.array([0.0, 0.0, 0.02])}, 0.001)
    expected = np.zeros(5)
    deadband = robot.shell("link3").deadband_rotation
    expected[2] = 7.0 * (0.02 - deadband)  # eta * r_i on joint 3, beyond the deadband
    np.testing.assert_allclose(out.qdot, expected, atol=1e-15)
    # translation then reacts with the preceding joints only
    out = ctrl.step(Q0, {"link3": np.array([0.01, 0.0, 0.0])}, 0.001)
    assert out.qdot[2] == 0.0 and np.linalg.norm(out.qdot[:2]) > 0


def test_split_false_solves_the_stacked_W(rng) -> None:
    robot = _robot_with()
    r3 = np.array([0.01, 0.004, 0.02])
    ctrl = sg.Controller(robot, solver="dls", split_rotation_translation=False)
    out = ctrl.step(Q0, {"link3": r3}, 0.001).qdot
    shell = robot.shell("link3")
    W = sg.selected_reduced_jacobian(sg.shell_jacobian(robot, Q0, shell), shell)  # eq. 23
    # each part's reading beyond its deadband (continuity, docs/guidance.md)
    r = r3.copy()
    r[:2] *= 1.0 - shell.deadband_translation / np.linalg.norm(r3[:2])
    r[2] -= shell.deadband_rotation
    t = np.array([shell.gain_translation] * 2 + [shell.gain_rotation]) * r
    x = np.zeros(5)
    x[:3] = np.linalg.solve(W.T @ W + 0.1 * np.eye(3), W.T @ t)
    np.testing.assert_allclose(out, x, atol=1e-12)


@pytest.mark.parametrize("limiter", ["clip", "scale"])
def test_closed_form_output_respects_the_box(paper_robot, limiter) -> None:
    ctrl = sg.Controller(paper_robot, solver="jacobian_transpose", limiter=limiter)
    dt = 0.001
    out = ctrl.step(Q0, {"link3": np.array([0.04, 0.0, 0.3])}, dt)
    a = paper_robot.acceleration_limit
    assert np.all(np.abs(out.qdot) <= a * dt)
    assert out.info.limiter in ("clip", "scale", "scale->clip")
    if out.info.limiter == "scale":
        raw = (
            sg.Controller(_robot_with(), solver="jacobian_transpose")
            .step(Q0, {"link3": np.array([0.04, 0.0, 0.3])}, dt)
            .qdot
        )
        cos = raw @ out.qdot / (np.linalg.norm(raw) * np.linalg.norm(out.qdot))
        assert cos == pytest.approx(1.0)


def test_acceleration_limit_is_relative_to_previous_command(paper_robot) -> None:
    ctrl = sg.Controller(paper_robot, solver="qp")
    dt = 0.001
    push = {"link3": np.array([0.04, 0.0, 0.0])}
    first = ctrl.step(Q0, push, dt).qdot
    second = ctrl.step(Q0, push, dt).qdot
    a = paper_robot.acceleration_limit
    assert np.all(second <= first + a * dt) and np.all(second >= first - a * dt)
    assert np.linalg.norm(second) > np.linalg.norm(first)
    ctrl.reset()
    again = ctrl.step(Q0, push, dt).qdot
    np.testing.assert_allclose(again, first)


def test_nonfinite_and_out_of_range_readings_are_flagged(paper_robot) -> None:
    ctrl = sg.Controller(paper_robot, solver="qp")
    out = ctrl.step(Q0, {"link3": np.array([np.nan, 0.0, 0.0]), "link5": [1.0, 0.0, 0.0]}, 0.001)
    assert "reading_nonfinite:link3" in out.info.flags
    assert "reading_clamped:link5" in out.info.flags
    assert out.info.active_tasks == ("link5.translation", "link5.axial")
    assert np.all(np.isfinite(out.qdot))


def test_urdf_robot_end_to_end() -> None:
    """A 7-DOF URDF robot follows a push on its upper-arm shell, inside its limits."""
    robot = sg.load_robot(DATA / "robot_iiwa7.yaml")
    assert robot.nv == 7 and robot.position_lower is not None
    ctrl = sg.Controller(robot, solver="qp")
    q = np.array([0.2, 0.6, -0.3, -1.2, 0.4, 0.8, 0.0])
    dt = 0.002
    push = np.array([0.01, 0.0, 0.0])
    prev = np.zeros(7)
    shell = robot.shell("upper_arm")
    start = robot.frame_pose(q, "upper_arm_shell")
    for _ in range(200):
        out = ctrl.step(q, {"upper_arm": push}, dt)
        assert np.all(np.abs(out.qdot) <= robot.velocity_limit)
        assert np.all(np.abs(out.qdot - prev) <= robot.acceleration_limit * dt + 1e-12)
        prev = out.qdot
        q = q + out.qdot * dt
    moved = robot.frame_pose(q, "upper_arm_shell").translation - start.translation
    pushed_world = start.rotation @ push
    cos = moved @ pushed_world / (np.linalg.norm(moved) * np.linalg.norm(pushed_world))
    assert np.linalg.norm(moved) > 0.01 and cos > 0.9
    assert shell.reacting.tolist() == [0, 1, 2]


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"position_limit_gain": "a"}, "position_limit_gain must be"),
        ({"time_budget": "x"}, "time_budget must be"),
        ({"damping": True}, "damping must be"),
        ({"weights": {"link3": 5}}, r"weights\['link3'\]"),
        ({"weights": {"nope": (1.0, 1.0)}}, "weights: unknown shell 'nope'"),
        ({"direct_rotations": "yes"}, "direct_rotations must be True or False"),
        ({"posture_weight": 0.1, "solver": "dls"}, "posture_weight > 0 needs solver='qp'"),
        ({"posture_weight": 0.1, "posture_reference": [0.0, np.nan, 0, 0, 0]}, "posture_reference"),
        ({"posture_weight": 0.1, "posture_reference": ["a"] * 5}, "posture_reference"),
    ],
)
def test_config_type_errors_name_the_field(paper_robot, overrides, match) -> None:
    with pytest.raises(ValueError, match=match):
        sg.Controller(paper_robot, **overrides)


@pytest.mark.parametrize("bad", [[], "", np.zeros(3)])
def test_readings_must_be_a_mapping(paper_robot, bad) -> None:
    with pytest.raises(ValueError, match="readings must be a mapping"):
        sg.Controller(paper_robot).step(Q0, bad, 0.001)


def test_direct_rotations_need_a_single_axis_rotation() -> None:
    robot = _robot_with(link3={"dofs": ["tx", "ty", "rx", "rz"]})
    with pytest.raises(ValueError, match=r"shell 'link3' senses rotations \['rx', 'rz'\]"):
        sg.Controller(robot, solver="dls", direct_rotations=True)


def test_direct_rotations_with_the_qp() -> None:
    """Eq. 28 in the QP: the rotation term asks the aligned joint for eta * r."""
    robot = _robot_with()
    ctrl = sg.Controller(
        robot,
        solver="qp",
        direct_rotations=True,
        direct_rotation_gain=7.0,
        damping=1e-9,
        reading_time_constant=0.0,  # the raw reading reaches eq. 28 on the first tick
    )
    out = ctrl.step(Q0, {"link3": np.array([0.0, 0.0, 0.02])}, 0.001)
    deadband = robot.shell("link3").deadband_rotation
    assert out.qdot[2] == pytest.approx(7.0 * (0.02 - deadband), rel=1e-6)
    np.testing.assert_allclose(out.qdot[[0, 1, 3, 4]], 0.0, atol=1e-9)


def test_rejected_call_leaves_the_input_clock_alone(paper_robot) -> None:
    ctrl = sg.Controller(paper_robot, input_timeout=0.05)
    push = np.array([0.01, 0.0, 0.0])
    with pytest.raises(ValueError):
        ctrl.step(Q0, {"link3": push, "link5": np.zeros(2)}, 0.001, now=5.0)
    assert ctrl.gate.last_fresh == {}
    out = ctrl.step(Q0, {}, 0.001, now=5.0)
    assert "input_timeout" in out.info.flags
