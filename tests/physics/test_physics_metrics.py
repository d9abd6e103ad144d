"""The physics summary's statistics are those of the run's own series."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.physics.physics_runner import run_physics


def test_force_work_and_stop_statistics_match_the_series(tmp_path: Path) -> None:
    fast = [{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 3}]
    sc = scenario(tmp_path, duration=0.2, inputs=fast)
    r = run_physics(sc, "dls")
    s = r.summary
    f = r.hand_force["link3"]
    assert s["hand_force_mean_n"] == pytest.approx(f.mean())
    assert s["hand_force_rms_n"] == pytest.approx(np.sqrt(np.mean(f * f)))
    assert s["hand_force_max_n"] == pytest.approx(f.max())
    assert s["stop_time_share_by_shell"]["link3"] == pytest.approx(r.stop_share["link3"].mean())
    assert s["stop_time_share"] >= s["stop_time_share_by_shell"]["link5"]
    dt = sc.spec.dt
    assert s["person_work_j"] == pytest.approx(r.person_power.sum() * dt, rel=1e-9)
    assert s["person_positive_work_j"] >= s["person_work_j"]
    assert s["servo_tracking_rms"] == pytest.approx(np.sqrt(np.mean((r.qvel - r.qdot) ** 2)))
    # the spring force reported is the robot file's stiffness times the sleeve's deflection
    k = sc.robot.shell("link3").stiffness_translation
    assert r.spring_force["link3"] == pytest.approx(k * r.deflection["link3"])
    assert s["simulation"] == "physics" and s["diverged"] is None


def test_a_physics_summary_has_every_kinematic_column_with_real_values(tmp_path: Path) -> None:
    from shellguide.sim.guidance_metrics import mean_deflection, share_at_range
    from shellguide.sim.runner import run_method

    both = [
        {"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1},
        {"shell": "link5", "direction": [0, 1, 0], "amplitude": 0.05, "frequency": 1},
    ]
    sc = scenario(tmp_path, duration=0.1, inputs=both, psi={"shell": "link5"})
    phys = run_physics(sc, "qp", frames=0)
    kin = run_method(sc, "qp")
    assert set(kin.summary) <= set(phys.summary)  # physics only adds columns
    s = phys.summary
    ranges = {n: sc.robot.shell(n).range_translation for n in ("link3", "link5")}
    assert s["share_at_range"] == share_at_range(phys.deflection, ranges)
    # the headline deflection is the psi shell's (it used to be the first driven shell's)
    assert s["mean_deflection_m"] == mean_deflection(phys.deflection["link5"])
    assert s["mean_deflection_m"] != mean_deflection(phys.deflection["link3"])
