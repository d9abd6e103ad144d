"""Running cells: rows with every metric, errors recorded, timing kept apart."""

from __future__ import annotations

from pathlib import Path

from tests.sweep.helpers import SCENARIOS, write_sweep

from shellguide.scenarios.scenario import scenario_from_mapping
from shellguide.sim.runner import run_method
from shellguide.sweep.spec import load_sweep
from shellguide.sweep.worker import TIMING_METRICS, flatten_summary, run_cell, run_chunk


def test_row_is_the_run_summary_of_the_cell(tmp_path: Path) -> None:
    plan = load_sweep(write_sweep(tmp_path, {"controller.damping": [0.05], "method": ["qp"]}))
    row, timing = run_cell(plan, 0)
    cell = plan.cell(0)
    direct = run_method(scenario_from_mapping(cell.mapping, plan.scenario_file), "qp").summary
    assert row["error"] is None
    assert row["controller.damping"] == 0.05 and row["method"] == "qp"
    assert row["max_psi_deg"] == direct["max_psi_deg"]
    assert row["max_psi_by_shell_deg.link3"] == direct["max_psi_by_shell_deg"]["link3"]
    assert row["ticks"] == 40
    assert not set(TIMING_METRICS) & set(row)
    assert set(TIMING_METRICS) <= set(timing) and timing["cell"] == 0


def test_flatten_summary_one_level() -> None:
    flat = flatten_summary({"a": 1, "b": {"x": 2}, "wall_time_s": 3.0})
    assert flat == {"a": 1, "b.x": 2}


def test_a_cell_that_raises_is_recorded_and_the_rest_run(tmp_path: Path) -> None:
    # each value is valid alone; dt = 0.03 with duration = 0.02 is not (less than one tick)
    plan = load_sweep(
        write_sweep(tmp_path, {"dt": [0.001, 0.03], "duration": [0.02, 0.04], "method": ["dls"]})
    )
    rows = [row for row, _ in run_chunk(plan, range(plan.n_cells))]
    bad = [r for r in rows if r["error"] is not None]
    assert [(r["dt"], r["duration"]) for r in bad] == [(0.03, 0.02)]
    assert bad[0]["error"].startswith("ConfigError: <top level>: duration (0.02 s) must be")
    assert "max_psi_deg" not in bad[0]
    assert all(r["ticks"] >= 1 for r in rows if r["error"] is None)
    assert len(rows) == 4


def test_cells_of_one_robot_share_the_model(tmp_path: Path) -> None:
    from shellguide.sweep import worker

    plan = load_sweep(
        write_sweep(tmp_path, {"shells.link3.gain_translation": [25, 50], "method": ["dls", "qp"]})
    )
    run_chunk(plan, range(plan.n_cells))
    memo = worker._memo(plan.digest)
    assert len(memo) == 2  # one robot per shell configuration, not per cell


def test_a_physics_cell_runs_mujoco_and_has_force_columns(tmp_path: Path) -> None:
    plan = load_sweep(
        write_sweep(
            tmp_path,
            {"method": ["qp"]},
            scenario=str(SCENARIOS / "physics_world_push.yaml"),
            set={"duration": 0.03},
        )
    )
    row, _ = run_cell(plan, 0)
    assert row["error"] is None
    assert row["simulation"] == "physics"  # the summary of a MuJoCo run
    assert row["hand_force_max_n"] > 0.0  # the hand pulled the shell's springs
    assert row["ticks"] == 30 and row["share_at_range"] is not None
    assert "energy_residual_ratio" in row
