"""mean_deflection_m, share_at_range and jitter_rad_s on hand-made series."""

from __future__ import annotations

import numpy as np
import pytest

from shellguide.sim.guidance_metrics import jitter, mean_deflection, share_at_range


def test_jitter_ignores_smooth_motion_and_measures_buzz() -> None:
    t = np.arange(2000) * 1e-3
    smooth = np.column_stack([np.sin(2 * np.pi * t), 0.5 * t])
    assert jitter(smooth) < 1e-3
    buzz = smooth.copy()
    buzz[:, 1] += 0.02 * np.where((np.arange(2000) // 4) % 2 == 0, 1.0, -1.0)  # 125 Hz square
    assert jitter(buzz) == pytest.approx(0.02, rel=0.1)


def test_jitter_short_run_and_bad_window() -> None:
    assert jitter(np.ones((5, 2))) == 0.0
    with pytest.raises(ValueError, match="odd number"):
        jitter(np.ones((50, 2)), window=20)


def test_share_at_range_counts_ticks_with_any_shell_at_its_stop() -> None:
    d = {"a": np.array([0.0, 0.04, 0.04, 0.01]), "b": np.array([0.02, 0.0, 0.03, 0.03])}
    assert share_at_range(d, {"a": 0.04, "b": 0.03}) == pytest.approx(0.75)
    assert share_at_range({}, {}) == 0.0


def test_mean_deflection() -> None:
    assert mean_deflection(np.array([0.0, 0.02, 0.04])) == pytest.approx(0.02)
