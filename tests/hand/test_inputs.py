"""The scenario language's hand motions (issue 11, item 10): summed inputs, world directions,
ramps, steps, recordings and rotation-only inputs."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.helpers import scenario_dict

import shellguide as sg
from shellguide.results.report import format_table
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import run_method
from shellguide.sim.trajectory import HandInput, ShellHand

Q0 = np.array([0.0, math.pi, 0.0, math.pi / 2, 0.0])


def _scenario(write: Callable[..., Path], inputs: list[dict[str, Any]], **more: Any) -> Any:
    data = scenario_dict(inputs=inputs, **more)
    data["methods"] = [{"name": "qp", "controller": {"solver": "qp"}}]
    return load_scenario(write(data))


def test_two_inputs_on_one_shell_add_up_to_a_lissajous(write_scenario) -> None:  # type: ignore[no-untyped-def]
    sc = _scenario(
        write_scenario,
        [
            {"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.01, "frequency": 1.0},
            {"shell": "link3", "direction": [0, 1, 0], "amplitude": 0.005, "frequency": 2.0},
        ],
        duration=0.3,
    )
    hand = ShellHand(sc.robot, [HandInput("link3", path=p.path) for p in _inputs(sc)])
    hand.reset(Q0)
    t = 0.1  # the robot does not move: the reading is the sum of both displacements
    hand.update(Q0)
    hand.push(0.0, t)
    tx, ty = hand.readings["link3"][:2]
    assert tx == pytest.approx(0.01 * math.sin(2 * math.pi * t), abs=1e-15)
    assert ty == pytest.approx(0.005 * math.sin(4 * math.pi * t), abs=1e-15)
    # In the closed loop the hand's world moves are not along one line (one input would be).
    sv = np.linalg.svd(run_method(sc, "qp").hand_move, compute_uv=False)
    assert sv[1] > 0.1 * sv[0]


def _inputs(sc: Any) -> list[HandInput]:
    from shellguide.sim.trajectory import hand_inputs

    return hand_inputs(sc.spec.inputs, sc.recordings)


def test_world_direction_does_not_turn_with_the_link(write_scenario) -> None:  # type: ignore[no-untyped-def]
    inp = {"shell": "link3", "frame": "world", "direction": [0, 1, 1], "amplitude": 0.01,
           "frequency": 1.0}  # fmt: skip
    sc = _scenario(write_scenario, [inp])
    hand = ShellHand(sc.robot, _inputs(sc))
    hand.reset(Q0)
    for q in (Q0, Q0 + np.array([0.3, -0.2, 0.4, 0.1, 0.0])):
        hand.update(q)
        hand.push(0.01, 0.02)
        direction, step = hand.hand_direction("link3")
        assert np.allclose(direction, np.array([0, 1, 1]) / math.sqrt(2), atol=1e-15)
        assert step > 0


def test_shell_frame_direction_along_the_axis_is_rejected_but_world_is_not(write_scenario) -> None:  # type: ignore[no-untyped-def]
    bad = {"shell": "link3", "direction": [0, 0, 1], "amplitude": 0.01, "frequency": 1.0}
    with pytest.raises(sg.ConfigError, match="frame: world"):
        _scenario(write_scenario, [bad])
    _scenario(write_scenario, [{**bad, "frame": "world"}])


def test_ramp_moves_the_hand_at_constant_speed_then_stops(write_scenario) -> None:  # type: ignore[no-untyped-def]
    inp = {"shell": "link3", "type": "ramp", "direction": [1, 0, 0], "speed": 0.05,
           "start": 0.005, "duration": 0.01}  # fmt: skip
    sc = _scenario(write_scenario, [inp])
    r = run_method(sc, "qp")
    moved = np.linalg.norm(r.hand_move, axis=1)
    during = (r.t > 0.005 + 1e-9) & (r.t <= 0.015 + 1e-9)
    assert np.allclose(moved[during], 0.05 * 0.001, rtol=1e-9)
    assert np.all(moved[~during] == 0.0)


def test_step_moves_the_hand_once(write_scenario) -> None:  # type: ignore[no-untyped-def]
    inp = {"shell": "link3", "type": "step", "direction": [0, 1, 0], "amplitude": 0.003,
           "start": 0.004}  # fmt: skip
    r = run_method(_scenario(write_scenario, [inp]), "qp")
    moved = np.linalg.norm(r.hand_move, axis=1)
    assert np.count_nonzero(moved) == 1 and moved.max() == pytest.approx(0.003)
    assert np.nanmax(r.deflection["link3"]) > 0.002


def test_recorded_csv_is_interpolated(write_scenario, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "push.csv").write_text("# recorded push\nt,d\n0,0\n0.01,0.002\n0.02,0.002\n")
    inp = {"shell": "link3", "type": "recorded", "file": "push.csv", "direction": [1, 0, 0]}
    sc = _scenario(write_scenario, [inp])
    r = run_method(sc, "qp")
    moved = np.linalg.norm(r.hand_move, axis=1)
    first = r.t <= 0.01 + 1e-9  # monotone cubic: 2 mm over the first 10 ms, then held
    assert moved[first].sum() == pytest.approx(0.002, rel=1e-9)
    assert np.all(np.diff(moved[first]) < 0)  # it eases into the plateau (no kink)
    assert np.all(moved[~first] < 1e-15)
    (tmp_path / "push.csv").write_text("t,d\n0,0\n0.01,0.003\n")
    assert _scenario(write_scenario, [inp]).sha256 != sc.sha256  # the recording is hashed


@pytest.mark.parametrize(
    ("csv", "match"),
    [
        (None, "recording not found"),
        ("time,x\n0,0\n1,1\n", "header must name a 't' column"),
        ("t,d\n0,0\n0,1\n", "strictly increasing"),
        ("t,d\n0,0\n1,abc\n", r"row 3, d: not a number"),
    ],
)
def test_bad_recordings_name_the_input(
    write_scenario, tmp_path: Path, csv: str | None, match: str
) -> None:  # type: ignore[no-untyped-def]
    if csv is not None:
        (tmp_path / "push.csv").write_text(csv)
    inp = {"shell": "link3", "type": "recorded", "file": "push.csv", "direction": [1, 0, 0]}
    with pytest.raises(sg.ConfigError, match=match) as err:
        _scenario(write_scenario, [inp])
    assert "inputs[0].file" in str(err.value)


@pytest.mark.parametrize(
    ("inp", "match"),
    [
        ({"type": "ramp", "direction": [1, 0, 0]}, "needs 'speed'"),
        ({"type": "ramp", "speed": 0.1, "direction": [1, 0, 0], "frequency": 1},
         "'frequency' does not apply to an input of type 'ramp'"),
        ({"type": "step", "direction": [1, 0, 0]}, "needs 'amplitude'"),
        ({"amplitude": 0.01, "frequency": 1}, "needs 'direction'"),
    ],
)  # fmt: skip
def test_input_fields_are_checked_per_type(write_scenario, inp: dict[str, Any], match: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sg.ConfigError, match=match):
        _scenario(write_scenario, [{"shell": "link3", **inp}])


def test_rotation_only_input_has_a_rotation_metric_in_the_table(write_scenario) -> None:  # type: ignore[no-untyped-def]
    inp = {"shell": "link3", "amplitude": 0, "frequency": 1.0, "rotation_amplitude": 0.2}
    data = scenario_dict(inputs=[inp], duration=0.05)
    data["methods"] = [
        {"name": "qp", "controller": {"solver": "qp"}},
        {"name": "direct", "controller": {"solver": "qp", "direct_rotations": True}},
    ]
    sc = load_scenario(write_scenario(data))
    r = run_method(sc, "qp")
    assert np.all(np.isnan(r.psi))  # no translation: the translational psi is undefined
    rot = r.summary["max_psi_rotation_deg"]
    assert rot is not None and 1.0 < rot < 90.0  # the QP's min-norm turn tilts the link
    # eq. 28 turns joint 3, whose axis is the shell axis: no tilt at all
    assert run_method(sc, "direct").summary["max_psi_rotation_deg"] < 1e-6
    table = format_table(sc.name, {"qp": r.summary})
    assert "max psi rot" in table and f"{rot:.2f}" in table


def test_line_paths_give_eq30_and_its_analytic_rate() -> None:
    from shellguide.hand.inputs import LinePath, harmonic

    p = LinePath(np.array([1.0, 0.0, 0.0]), harmonic(0.1, 2.0, 0.1), harmonic(0.2, 0.5, 0.1))
    assert p.frame == "shell" and p.rotates
    assert np.all(p.sample(0.05).position == 0) and np.all(p.sample(0.05).velocity == 0)
    s, h = p.sample(0.4), 1e-6
    assert s.position == pytest.approx([0.1 * math.sin(2 * math.pi * 2.0 * 0.3), 0, 0])
    numeric = (p.sample(0.4 + h).position - p.sample(0.4 - h).position) / (2 * h)
    assert s.velocity == pytest.approx(numeric, abs=1e-6)
    assert s.angular_velocity == pytest.approx(0.2 * math.pi * math.cos(math.pi * 0.3))


def test_a_100_hz_recording_has_no_staircase_acceleration() -> None:
    # issue 22 item 7: linear interpolation of a 100 Hz recording sampled at 1 kHz gives a
    # velocity that jumps every 10 ms, i.e. acceleration spikes ten times the motion's own.
    from shellguide.hand.inputs import recorded

    t_rec = np.arange(0.0, 2.0 + 1e-9, 0.01)
    amplitude, w = 0.05, 2 * math.pi * 0.5
    d = recorded(t_rec, amplitude * np.sin(w * t_rec))
    dt = 0.001
    t = np.arange(0.05, 1.95, dt)
    x = np.array([d(float(ti)) for ti in t])
    acceleration = np.diff(x, 2) / dt**2  # what the kinematic hand's increments imply
    peak = amplitude * w * w  # the recorded motion's own peak acceleration
    linear = np.diff(np.interp(t, t_rec, amplitude * np.sin(w * t_rec)), 2) / dt**2
    assert np.max(np.abs(linear)) > 8 * peak  # the staircase this replaces
    assert np.max(np.abs(acceleration)) < 3 * peak  # PCHIP: C1, its curvature bounded
    rate = np.array([d.rate(float(ti)) for ti in t])
    assert np.max(np.abs(np.diff(rate))) / dt < 3 * peak  # the physics hand's velocity too
    assert x == pytest.approx(amplitude * np.sin(w * t), abs=1e-5)  # and it follows the data
