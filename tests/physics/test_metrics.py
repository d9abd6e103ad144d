"""The physics summary's statistics are those of the run's own series."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.physics.runner import run_physics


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
