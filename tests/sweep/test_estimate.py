"""The dry run's estimate (issue 22 item 8): calibrated where the cells will run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from tests.sweep.helpers import SCENARIOS, write_sweep

from shellguide.sweep.estimate import calibrate
from shellguide.sweep.spec import load_sweep


def test_a_physics_sweeps_dry_run_times_mujoco(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A ``simulation: physics`` sweep is calibrated in MuJoCo, as its cells run (it timed the
    kinematic runner, so a physics sweep's estimate was several times too low)."""
    from shellguide.physics import physics_runner

    calls: list[str] = []
    real = physics_runner.run_physics

    def counting(*args: Any, **kwargs: Any) -> Any:
        calls.append(args[1])
        return real(*args, **kwargs)

    monkeypatch.setattr(physics_runner, "run_physics", counting)
    plan = load_sweep(
        write_sweep(
            tmp_path,
            {"method": ["qp"]},
            scenario=str(SCENARIOS / "physics_world_push.yaml"),
            set={"duration": 0.03},
        )
    )
    result = calibrate(plan, {"qp": [0]})
    assert len(calls) == 2 and set(calls) == {"qp"}  # the warm-up and the timed piece
    assert result.tick_cost_s["qp"] > 0.0
