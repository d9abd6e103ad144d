"""Validation of the physics loop (issue 13, item 5) and its failure modes.

Tolerances, measured on this model (docs/physics.md, "Validation"):

* hand at rest: |qdot| < 1e-6 over 1 s, with encoder noise and quantisation below the deadband;
* stiff hand (1e5 N/m), stiff servos (kv 1e4), light sleeves (0.02 kg), the undriven shell
  stiff, physics step 0.1 ms: mean psi and the first stroke's max psi of trajectory 1 within
  0.25 deg of the kinematic run's (measured: 0.01-0.04 deg); the default, compliant model is
  at least four times farther (measured 1.2-1.5 deg);
* energy: the ledger closes to 0.5 % of its terms on trajectory 1 (measured 0.03 %) and to
  1 % on a run against the stops (measured 0.2-0.4 %).
"""

from __future__ import annotations

import math
import tracemalloc
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from tests.helpers import DATA
from tests.physics.helpers import scenario

import shellguide as sg
from shellguide.physics.physics_runner import PhysicsRunResult, run_physics
from shellguide.sim.runner import run_method

STIFF = {
    "timestep": 1e-4,
    "hand": {"stiffness": 1e5, "damping": 100.0},
    "servo": {"kv": 1e4},
}
STIFF_SHELLS = {
    "link3": {"mass": 0.02},
    "link5": {"stiffness_translation": 1e5, "stiffness_rotation": 1e3},
}


def test_hand_at_rest_robot_stays_at_rest(tmp_path: Path) -> None:
    sc = scenario(
        tmp_path,
        duration=1.0,
        inputs=[{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.0, "frequency": 1}],
        physics={
            "encoders": {
                "noise_translation": 2e-5,
                "noise_rotation": 2e-4,
                "resolution_translation": 1e-5,
                "resolution_rotation": 1e-4,
            }
        },
    )
    for method in ("dls", "qp"):
        r = run_physics(sc, method)
        assert r.t.size == 1000 and r.diverged is None
        assert np.max(np.abs(r.qdot)) < 1e-6
        assert np.max(np.abs(r.qvel)) < 1e-6
        assert np.max(r.hand_force["link3"]) < 1e-9


@pytest.mark.parametrize("method", ["dls", "jacobian_transpose"])
def test_stiff_physics_psi_approaches_the_kinematic_psi(tmp_path: Path, method: str) -> None:
    kin = run_method(scenario(tmp_path, duration=0.3), method).summary
    stiff = run_physics(
        scenario(tmp_path, duration=0.3, physics=STIFF, shells=STIFF_SHELLS), method
    ).summary
    soft = run_physics(scenario(tmp_path, duration=0.3), method).summary
    for key in ("mean_psi_deg", "max_psi_first_stroke_deg"):
        assert abs(stiff[key] - kin[key]) < 0.25, key
    assert abs(soft["mean_psi_deg"] - kin["mean_psi_deg"]) > 4 * abs(
        stiff["mean_psi_deg"] - kin["mean_psi_deg"]
    )


def _energy_ok(r: PhysicsRunResult, tol: float) -> None:
    e = r.energy
    assert e.scale > 0
    assert abs(e.residual) < tol * e.scale
    # the person's side: reference work = work on the shell + the arm's spring and damper
    assert e.person == pytest.approx(e.hand + e.arm_stored_end + e.arm_damped, rel=tol)


def test_energy_balances_on_trajectory_1(tmp_path: Path) -> None:
    r = run_physics(scenario(tmp_path, duration=0.3), "qp")
    _energy_ok(r, 0.005)
    assert r.energy.damped > 0 and r.energy.hand > 0
    # smooth motion: the integrator loses little (measured 1.2 %, most of it at t = 0, where
    # eq. 30's hand starts at full speed)
    assert abs(r.energy.numerical) < 0.02 * r.energy.scale


def test_energy_balances_against_the_stops(tmp_path: Path) -> None:
    fast = [{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 3}]
    r = run_physics(scenario(tmp_path, duration=0.3, inputs=fast), "dls")
    assert r.summary["stop_time_share"] > 0.2
    _energy_ok(r, 0.01)


def test_encoder_noise_is_repeatable_and_reaches_the_controller(tmp_path: Path) -> None:
    enc = {"noise_translation": 5e-4, "seed": 7}
    a = run_physics(scenario(tmp_path, duration=0.05, physics={"encoders": enc}), "dls")
    b = run_physics(scenario(tmp_path, duration=0.05, physics={"encoders": enc}), "dls")
    c = run_physics(scenario(tmp_path, duration=0.05), "dls")
    assert np.array_equal(a.qdot, b.qdot)
    assert not np.allclose(a.qdot, c.qdot)


@pytest.mark.parametrize("solver", sg.SOLVERS)
def test_every_strategy_runs_unchanged(tmp_path: Path, solver: str) -> None:
    sc = scenario(
        tmp_path, duration=0.03, methods=[{"name": "m", "controller": {"solver": solver}}]
    )
    r = run_physics(sc, "m")
    assert r.diverged is None and np.all(np.isfinite(r.qvel))
    assert np.all(np.abs(r.qdot) <= sc.robot.velocity_limit + 1e-12)
    assert r.summary["hand_force_max_n"] > 0


def test_world_path_is_followed_along_its_world_direction(tmp_path: Path) -> None:
    """World -x is the shell's u_d at the start; the push also has an axial part (world z)."""
    direction = np.array([-0.8, 0.0, 0.6])
    paths = {
        "link3": {
            "type": "straight",
            "direction": direction.tolist(),
            "distance": 0.05,
            "duration": 0.3,
        }
    }
    sc = scenario(tmp_path, duration=0.4, physics={"paths": paths})
    r = run_physics(sc, "qp")
    assert r.diverged is None
    data = sc.robot.model.createData()
    frame = sc.robot.shell("link3").frame_id
    pin.framesForwardKinematics(sc.robot.model, data, r.q[0])
    start = data.oMf[frame].translation.copy()
    pin.framesForwardKinematics(sc.robot.model, data, r.q_final)
    moved = data.oMf[frame].translation - start
    # the link follows the in-plane part of the world push (0.04 m, less the spring's lag)
    assert -moved[0] > 0.025
    assert np.hypot(moved[1], moved[2]) < 0.1 * -moved[0]
    # and the person feels the axial part the shell cannot take: the robot resists it
    assert r.summary["hand_force_max_n"] > 0.8 * 400.0 * 0.05 * 0.6


def test_unreachable_path_is_time_at_the_stop_not_a_crash(tmp_path: Path) -> None:
    # world y is the shell's y at the start, a direction the paper's pose cannot follow
    paths = {
        "link3": {"type": "straight", "direction": [0, 1, 0], "distance": 3.0, "duration": 0.1}
    }
    r = run_physics(scenario(tmp_path, duration=0.3, physics={"paths": paths}), "dls")
    assert r.diverged is None and r.t.size == 300
    assert r.summary["stop_time_share"] > 0.5
    assert r.summary["hand_force_max_n"] > 100.0


def test_diverging_simulation_stops_with_a_message(tmp_path: Path) -> None:
    sc = scenario(tmp_path, duration=0.2, physics={"hand": {"stiffness": 1e9}})
    r = run_physics(sc, "dls")
    assert r.diverged is not None
    assert "t = " in r.diverged and "\n" not in r.diverged
    assert 0 < r.t.size < 200
    assert r.summary["diverged"] == r.diverged
    assert all(not (isinstance(v, float) and not math.isfinite(v)) for v in r.summary.values())


def test_a_run_that_diverges_early_allocated_for_the_ticks_it_ran(tmp_path: Path) -> None:
    """Issue 9, item 8: the history grows with the ticks simulated; a 900,000-tick scenario
    that diverges within 200 ticks used to allocate all 900,000 rows (~200 MB) first."""
    stiff = {"hand": {"stiffness": 1e9}}
    peaks, runs = {}, {}
    for duration in (0.2, 900.0):
        sc = scenario(tmp_path, duration=duration, physics=stiff)
        tracemalloc.start()
        try:
            base = tracemalloc.get_traced_memory()[0]
            runs[duration] = run_physics(sc, "dls", frames=0)
            peaks[duration] = tracemalloc.get_traced_memory()[1] - base
        finally:
            tracemalloc.stop()
    short, long = runs[0.2], runs[900.0]
    assert long.diverged is not None and long.t.size == short.t.size < 200
    np.testing.assert_array_equal(long.qdot, short.qdot)  # same ticks, same numbers
    assert long.hand_force["link3"].shape == long.psi.shape == (long.t.size,)
    assert peaks[900.0] - peaks[0.2] < 1 << 20, peaks


def test_a_urdf_robot_runs_in_physics(tmp_path: Path) -> None:
    """Any serial robot the exporter takes: the 7-DOF URDF test arm, pushed on its forearm."""
    sc = scenario(
        tmp_path,
        robot=str(DATA / "robot_iiwa7.yaml"),
        initial_q=[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0],
        duration=0.1,
        inputs=[{"shell": "forearm", "direction": [1, 0, 0], "amplitude": 0.05, "frequency": 1}],
        psi={"shell": "forearm"},
    )
    r = run_physics(sc, "qp")
    assert r.diverged is None and r.qvel.shape == (100, 7)
    assert np.max(np.abs(r.qvel)) > 1e-3  # it follows the push
    assert set(r.readings) == {"upper_arm", "forearm"}
    _energy_ok(r, 0.01)


def test_a_controller_built_by_hand_is_used(tmp_path: Path) -> None:
    sc = scenario(tmp_path, duration=0.03)
    own = sg.Controller(sc.robot, config=sc.method("dls"))
    a = run_physics(sc, "dls", controller=own)
    b = run_physics(sc, "dls")
    assert np.array_equal(a.qdot, b.qdot)
    slow = sg.Controller(sc.robot, solver="dls", damping=10.0)  # heavier damping: slower link
    c = run_physics(sc, "dls", controller=slow)
    assert np.max(np.abs(c.qdot)) < np.max(np.abs(b.qdot))


def test_ramp_step_and_recorded_inputs_drive_the_physics_hand(tmp_path: Path) -> None:
    # the kinematic hand's path kinds, followed by MuJoCo's hand (they used to be rejected)
    (tmp_path / "push.csv").write_text("t,d\n0,0\n0.02,0.004\n0.05,0.004\n")
    kinds = [
        {"type": "ramp", "speed": 0.1},
        {"type": "step", "amplitude": 0.003},
        {"type": "recorded", "file": str(tmp_path / "push.csv")},
    ]
    for kind in kinds:
        inp = {"shell": "link3", "direction": [1, 0, 0], **kind}
        r = run_physics(scenario(tmp_path, duration=0.05, inputs=[inp]), "qp", frames=0)
        assert r.diverged is None
        assert r.summary["hand_force_max_n"] > 0.1, kind  # the hand pulled the shell
        assert r.summary["max_deflection_m"] > 1e-4, kind
