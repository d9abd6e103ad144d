"""Issue 20's benchmark helpers: the atlas floors, the targets rows, the lead prototype."""

from __future__ import annotations

import math

import numpy as np
import pytest
from benchmarks.guidance_atlas_cause import floors
from benchmarks.guidance_cases import PAPER_Q0, PAPER_ROBOT
from benchmarks.guidance_issue20 import checks
from benchmarks.guidance_lead import LeadFilter

import shellguide as sg
from shellguide.control.reading_filter import ReadingFilter


@pytest.fixture(scope="module")
def robot() -> sg.Robot:
    return sg.load_robot(PAPER_ROBOT)


def test_axial_free_floor_is_never_below_the_least_squares_floor(robot: sg.Robot) -> None:
    rng = np.random.default_rng(3)
    gaps = []
    for _ in range(40):
        q = np.array([0.0, *rng.uniform(0.5, 5.0, 2), math.pi / 2, 0.0])
        f = floors(q, float(rng.uniform(0.0, 360.0)), robot)
        assert f["psi_floor_deg"] <= f["psi_axial_free_deg"] + 1e-9, f
        assert 0.0 <= f["dls_delivery"] <= 1.0
        gaps.append(f["psi_axial_free_deg"] - f["psi_floor_deg"])
    assert max(gaps) > 10.0  # somewhere refusing the axial motion costs direction


def test_paper_pose_push_needs_no_axial_motion(robot: sg.Robot) -> None:
    f = floors(PAPER_Q0, 0.0, robot)  # trajectory 1: joint 2 moves the point along u_d
    assert f["psi_floor_deg"] < 1e-6 and f["psi_axial_free_deg"] < 1e-6


def test_atlas_targets_are_rows_met_or_missed() -> None:
    keys = ("max_psi_moving_deg", "mean_psi_deg", "mean_deflection_m", "share_at_range")
    base = {f"paper_trajectory{t}.{k}": 1.0 for t in (1, 2, 3) for k in (*keys, "jitter_rad_s")}
    base.update(
        {
            "near_deadband_jitter_rad_s": 0.0,
            "noise_1pct_jitter_rad_s": 0.0,
            "soak_max_offset_m": 0.0,
            "stopping_time_s": 1.0,
            "tick_cost_vs_previous": 1.0,
        }
    )
    base.update(
        {
            f"{a}.{k}": 0.0
            for a in ("ur5", "iiwa7", "panda")
            for k in ("delivery", "psi_deg", "axial_slide")
        }
    )
    atlas = {
        "psi_no_worse_share": 0.95,
        "qp_psi_median_deg": 30.0,
        "dls_psi_median_deg": 40.0,
        "qp_psi_p90_deg": 60.0,
        "dls_psi_p90_deg": 50.0,
        "deflection_no_larger_share": 0.5,
    }
    rows = {name: met for name, _, _, met in checks({"qp": base, "dls": base}, atlas)}
    assert rows["atlas psi no worse than DLS, share (at least)"]
    assert rows["atlas psi median [deg]"]
    assert not rows["atlas psi p90 [deg]"]
    assert not rows["atlas deflection no larger, share (at least)"]
    assert "atlas psi p90 [deg]" not in {n for n, *_ in checks({"qp": base, "dls": base})}


def test_lead_filter_without_lead_is_the_low_pass() -> None:
    plain = ReadingFilter([("s", 2)], 0.005)
    lead = LeadFilter(ReadingFilter([("s", 2)], 0.005), 0.0, 0.0)
    with_lead = LeadFilter(ReadingFilter([("s", 2)], 0.005), 0.05, 0.0)
    for k in range(20):
        x = [math.sin(0.3 * k), 0.01 * k]
        a, b, c = {"s": list(x)}, {"s": list(x)}, {"s": list(x)}
        plain.apply(a, 1e-3)  # type: ignore[arg-type]
        lead.apply(b, 1e-3)  # type: ignore[arg-type]
        with_lead.apply(c, 1e-3)  # type: ignore[arg-type]
        assert b["s"] == pytest.approx(a["s"], abs=1e-15)
    assert c["s"] != pytest.approx(a["s"])  # the lead adds the rate
