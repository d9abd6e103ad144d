"""The person model of eqs. 30-33: initial configuration, projection, p_max clamp, psi."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import ROBOT, SCENARIOS, scenario_dict

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.hand.inputs import harmonic
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.metrics import psi
from shellguide.sim.runner import run_method
from shellguide.sim.trajectory import HandInput, ShellHand

PAPER_Q0 = np.array([0.0, math.pi, 0.0, math.pi / 2, 0.0])


def _axis(robot: sg.Robot, q: np.ndarray, link: str) -> np.ndarray:
    return robot.frame_pose(q, link).rotation[:, 2]


def test_derived_initial_configuration_matches_the_paper(paper_robot: sg.Robot) -> None:
    # Link 3 parallel to link 1 (and pointing the same way: up), u_d parallel to link 5.
    z1, z3, z5 = (_axis(paper_robot, PAPER_Q0, f"link{i}") for i in (1, 3, 5))
    assert np.allclose(z3, z1, atol=1e-12)
    shell = paper_robot.shell("link3")
    pose = sg.Configuration(paper_robot, PAPER_Q0).frame_pose(shell.frame_id)
    u_world = pose.rotation @ np.array([1.0, 0.0, 0.0])
    assert np.allclose(u_world, z5, atol=1e-12)
    # The shipped scenarios use exactly this configuration and direction.
    for i in (1, 2, 3):
        sc = load_scenario(SCENARIOS / f"paper_trajectory{i}.yaml")
        assert np.allclose(sc.q0, PAPER_Q0)
        assert list(sc.spec.inputs[0].direction) == [1.0, 0.0, 0.0]


@pytest.mark.parametrize("method", ["dls", "jacobian_transpose", "variable_damping_svd", "qp"])
def test_psi_is_zero_at_t0_for_the_papers_direction(write_scenario, method: str) -> None:
    sc = load_scenario(write_scenario(scenario_dict(duration=0.003)))
    r = run_method(sc, method)
    assert math.isfinite(r.psi[0])
    assert np.degrees(r.psi[0]) < 1e-6
    assert r.speed[0] > 0


def test_the_pose_is_singular_for_the_other_in_plane_direction(write_scenario) -> None:
    # Pushing along the shell's y at q0: no joint moves the link-3 point that way.
    data = scenario_dict(duration=0.003)
    data["inputs"][0]["direction"] = [0, 1, 0]
    r = run_method(load_scenario(write_scenario(data)), "dls")
    assert r.speed[0] < 1e-9
    assert math.isnan(r.psi[0])  # undefined, excluded from the statistics
    assert r.summary["psi_undefined_ticks"] >= 1


def test_harmonic_input_is_eq30() -> None:
    h = harmonic(0.5, 2.0, start=0.1)
    assert h(0.0) == 0.0 and h(0.1) == 0.0
    assert h(0.1 + 0.125) == pytest.approx(0.5)
    assert h(0.1 + 0.3) == pytest.approx(0.5 * math.sin(2 * math.pi * 2.0 * 0.3))
    assert h.rate(0.1 + 0.3) == pytest.approx(0.5 * 4 * math.pi * math.cos(4 * math.pi * 0.3))


def _local(hand: ShellHand, shell: sg.Shell) -> np.ndarray:
    d = next(x for x in hand.driven if x.shell is shell)
    pose = hand.frame(shell)
    return pose.rotation.T @ (d.position - pose.translation)


def test_projection_keeps_the_shell_on_its_feasible_set(paper_robot: sg.Robot, rng) -> None:
    spec = HandInput(
        shell="link3",
        direction=(1.0, 0.0, 0.0),
        amplitude=0.02,
        frequency=3.0,
        rotation_amplitude=0.1,
        hold_rotation=True,
    )
    hand = ShellHand(paper_robot, [spec])
    shell = paper_robot.shell("link3")
    q = PAPER_Q0.copy()
    hand.reset(q)
    for k in range(200):
        hand.update(q)
        hand.push(k * 0.001, (k + 1) * 0.001)
        frames = hand.snapshot_frames()
        q = q + rng.normal(scale=0.01, size=5)  # any robot motion
        hand.project(frames, q)
        local = _local(hand, shell)
        assert abs(local[2]) < 1e-12  # on the plane through the reference point
        assert math.hypot(local[0], local[1]) <= shell.range_translation + 1e-12
        assert abs(hand.driven[0].angle) <= shell.range_rotation + 1e-12
        # the reading is exactly that offset, in the shell frame
        assert np.allclose(hand.readings["link3"][:2], local[:2])
        assert hand.readings["link3"][2] == hand.driven[0].angle


def test_rotation_about_the_axis_is_projected(paper_robot: sg.Robot) -> None:
    # The hand holds the shell's orientation; joint 3 turns link 3 about its own axis by 0.05.
    spec = HandInput(
        shell="link3", direction=(1.0, 0.0, 0.0), amplitude=0.0, frequency=0.0, hold_rotation=True
    )
    hand = ShellHand(paper_robot, [spec])
    hand.reset(PAPER_Q0)
    frames = hand.snapshot_frames()
    q = PAPER_Q0 + np.array([0.0, 0.0, 0.05, 0.0, 0.0])
    hand.project(frames, q)
    assert hand.readings["link3"][2] == pytest.approx(-0.05, abs=1e-12)
    assert np.allclose(hand.readings["link3"][:2], 0.0, atol=1e-12)  # point on the axis


def test_p_max_clamp_holds_and_is_counted(paper_robot: sg.Robot) -> None:
    spec = HandInput(shell="link3", direction=(1.0, 0.0, 0.0), amplitude=0.5, frequency=1.0)
    hand = ShellHand(paper_robot, [spec])
    shell = paper_robot.shell("link3")
    hand.reset(PAPER_Q0)
    for k in range(100):  # the robot does not move: the hand drives the shell into its stop
        hand.push(k * 0.001, (k + 1) * 0.001)
        assert np.linalg.norm(hand.readings["link3"][:2]) <= shell.range_translation + 1e-12
    assert np.linalg.norm(hand.readings["link3"][:2]) == pytest.approx(shell.range_translation)
    # 0.5 sin(2 pi t) passes 0.04 m after ~12.8 ms: every later push is clamped.
    assert 80 <= hand.clamps["link3"] <= 90


def test_clamps_in_a_run_respect_the_scenario_p_max(write_scenario) -> None:
    data = scenario_dict(duration=0.15, shells={"link3": {"range_translation": 0.01}})
    sc = load_scenario(write_scenario(data))
    assert sc.robot.shell("link3").range_translation == 0.01
    r = run_method(sc, "dls")
    assert np.max(r.deflection["link3"]) <= 0.01 + 1e-12
    assert r.summary["clamps"] == int(r.clamps["link3"].sum()) > 0


def test_psi_definitions() -> None:
    u = np.array([1.0, 0.0, 0.0])
    v = np.array([-1.0, 1.0, 0.0])  # 135 deg from u, 45 deg from its line
    assert math.degrees(psi(v, u, 1.0, "line")) == pytest.approx(45.0)
    assert math.degrees(psi(v, u, 1.0, "direction")) == pytest.approx(135.0)
    assert math.degrees(psi(v, u, -1.0, "direction")) == pytest.approx(45.0)
    assert math.isnan(psi(v, u, 0.0, "direction"))
    assert math.isnan(psi(v, u, 0.0, "line"))  # the hand did not move the shell
    assert math.isnan(psi(np.zeros(3), u, 1.0, "line"))
    assert math.isnan(psi(np.array([1e-8, 0, 0]), u, 1.0, "line", min_speed=1e-6))
    # accurate near zero, where arccos is not
    assert psi(np.array([1.0, 1e-9, 0.0]), u, 1.0) == pytest.approx(1e-9, rel=1e-6)


def test_direction_definition_sees_the_lag_after_a_reversal(write_scenario) -> None:
    line = load_scenario(write_scenario(scenario_dict(duration=0.4)))
    signed_data = scenario_dict(duration=0.4, psi={"definition": "direction"})
    signed = load_scenario(write_scenario(signed_data, name="signed.yaml"))
    a, b = run_method(line, "dls"), run_method(signed, "dls")
    ok = np.isfinite(a.psi) & np.isfinite(b.psi)
    # same velocities, same line angle; signed angle is the line angle or its supplement
    assert np.allclose(a.qdot, b.qdot)
    assert np.allclose(np.minimum(b.psi[ok], np.pi - b.psi[ok]), a.psi[ok], atol=1e-9)
    # after the hand reverses at t = 0.25 s the link still moves the old way for a while
    assert np.nanmax(np.degrees(b.psi)) > 150.0
    assert np.nanmax(np.degrees(a.psi)) <= 90.0


def test_undriven_shell_reads_zero_and_two_shell_runs_report_both(write_scenario) -> None:
    data = scenario_dict(duration=0.05)
    r = run_method(load_scenario(write_scenario(data)), "qp")
    assert set(r.psi_by_shell) == {"link3"}
    data["inputs"].append(
        {"shell": "link5", "direction": [0, 1, 0], "amplitude": 0.05, "frequency": 0.7}
    )
    r2 = run_method(load_scenario(write_scenario(data, name="two.yaml")), "qp")
    assert set(r2.psi_by_shell) == {"link3", "link5"}
    assert set(r2.summary["max_psi_by_shell_deg"]) == {"link3", "link5"}
    assert np.max(r2.deflection["link5"]) > 0
    assert not np.allclose(r.qdot, r2.qdot[: len(r.qdot)])


def test_scenario_path_is_relative_to_the_scenario_file(tmp_path: Path) -> None:
    sc = load_scenario(SCENARIOS / "two_shells.yaml")
    assert sc.robot_file == (SCENARIOS.parent / "configs" / "robot_5dof.yaml").resolve()


def test_spring_force_is_the_shells_stiffness_and_rotation_input(write_scenario) -> None:
    """One stiffness (issue 19): the reported spring force is the robot file's shell
    stiffness (the one MuJoCo's springs use) times the deflection; an input may not set its
    own (it was a second, report-only stiffness, NaN when left out)."""
    data = scenario_dict(duration=0.1)
    data["inputs"][0].update(rotation_amplitude=0.2, rotation_frequency=2.0)
    sc = load_scenario(write_scenario(data))
    k = sc.robot.shells["link3"].stiffness_translation
    r = run_method(sc, "qp")
    assert np.allclose(r.spring_force["link3"], k * r.deflection["link3"])
    assert np.max(np.abs(r.rotation["link3"])) > 0.01
    assert np.max(np.abs(r.qdot[:, 2])) > 0.1  # joint 3 turns link 3 about its axis
    assert r.summary["max_spring_force_by_shell_n"]["link3"] == pytest.approx(
        k * r.summary["max_deflection_m"]
    )
    data["inputs"][0]["stiffness_translation"] = 200.0
    with pytest.raises(ConfigError, match=r"inputs\[0\].*stiffness_translation.*robot file"):
        load_scenario(write_scenario(data, "b.yaml"))


def test_a_world_waypoint_path_moves_the_kinematic_hand_along_the_world() -> None:
    from shellguide.hand.paths import StraightPath

    robot = sg.load_robot(ROBOT)
    shell = robot.shell("link3")
    probe = ShellHand(robot, [])
    probe.update(PAPER_Q0)
    origin = probe.frame(shell).translation.copy()
    up = np.array([0.0, 1.0, 0.0])  # world y, in the shell's plane at this pose
    path = StraightPath(origin, up, 0.004, 0.1, profile="linear")
    hand = ShellHand(robot, [HandInput("link3", path=path)])
    hand.reset(PAPER_Q0)
    hand.push(0.0, 0.05)  # half the path: 2 mm along world y
    direction, push = hand.hand_direction("link3")
    assert direction == pytest.approx(up) and push == pytest.approx(0.002)
    lin, _ = hand.deflection("link3")
    assert lin == pytest.approx(0.002 * np.linalg.norm(probe.frame(shell).rotation.T[:2] @ up))
