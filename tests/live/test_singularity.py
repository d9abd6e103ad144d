"""Singularity scaling: MoveIt Servo's factor, applied only to pushes toward the singularity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import shellguide as sg
from shellguide.live.singularity import SingularityScaler, _condition, scale_demand, scale_factor
from shellguide.tasks.shaping import deadband_ramp

#: q2 = pi folds the paper robot's arm: the link-3 shell's task Jacobian is singular there;
#: q2 = pi - 0.2 has kappa ~ 63, pi - 0.8 ~ 13 (below the default band 17..30).
NEAR = np.array([0.0, math.pi - 0.2, 0.0, math.pi / 2, 0.0])
FAR = np.array([0.0, math.pi - 0.8, 0.0, math.pi / 2, 0.0])
BAND = np.array([0.0, math.pi - 0.45, 0.0, math.pi / 2, 0.0])


def test_factor_is_moveit_servos_linear_ramp() -> None:
    assert scale_factor(10, 17, 30) == 1.0
    assert scale_factor(17, 17, 30) == 1.0
    assert scale_factor(23.5, 17, 30) == pytest.approx(0.5)
    assert scale_factor(30, 17, 30) == 0.0 and scale_factor(math.inf, 17, 30) == 0.0


def test_push_toward_the_singularity_is_stopped_away_is_not(paper_robot: sg.Robot) -> None:
    s = SingularityScaler(paper_robot, 17, 30, approach_only=True)
    # The singular direction of the link-3 shell here is its -ty (found by SVD, see docs).
    toward = s.scale(NEAR, {"link3": (0.0, -0.01, 0.0), "link5": None})
    assert s.factors["link3"] == 0.0 and _demand(paper_robot, "link3", toward["link3"]) == (0, 0)
    away = s.scale(NEAR, {"link3": (0.0, 0.01, 0.0), "link5": None})
    assert s.factors["link3"] == 1.0 and away["link3"] == (0.0, 0.01, 0.0)
    assert s.kappa["link3"] == pytest.approx(62.9, abs=0.5)
    assert away["link5"] is None


def test_symmetric_mode_scales_every_push(paper_robot: sg.Robot) -> None:
    s = SingularityScaler(paper_robot, 17, 30, approach_only=False)
    for reading in ((0.0, 0.01, 0.0), (0.0, -0.01, 0.0)):
        s.scale(NEAR, {"link3": reading})
        assert s.factors["link3"] == 0.0
    s.scale(FAR, {"link3": (0.0, 0.01, 0.0)})
    assert s.factors["link3"] == 1.0
    s.scale(BAND, {"link3": (0.0, 0.01, 0.0)})
    assert 0.0 < s.factors["link3"] < 1.0
    assert s.factors["link3"] == pytest.approx(scale_factor(s.kappa["link3"], 17, 30))


def test_scaled_reading_is_continuous_in_the_reading(paper_robot: sg.Robot) -> None:
    s = SingularityScaler(paper_robot, 17, 30, approach_only=True)
    # Sweep the push direction through the band's boundary toward/away: no jumps in the
    # scaled reading larger than the sweep step allows (the factor is bounded in [0, 1] and
    # continuous in the direction).
    angles = np.linspace(0, 2 * math.pi, 721)
    prev = None
    for a in angles:
        r = (0.01 * math.cos(a), 0.01 * math.sin(a), 0.0)
        out = s.scale(BAND, {"link3": r})["link3"]
        assert out is not None and 0.0 <= s.factors["link3"] <= 1.0
        if prev is not None:
            assert np.linalg.norm(np.subtract(out, prev)) < 0.01 * 0.2
        prev = out


def _demand(robot: sg.Robot, name: str, reading: object) -> tuple[float, float]:
    """The demanded (translation, rotation) magnitudes ``gain * excess`` the controller's
    shell task computes from ``reading`` (clamped to the range first, as the controller)."""
    shell = robot.shells[name]
    r = np.asarray(reading, dtype=float)
    t = float(np.linalg.norm(r[shell.translation_index]))
    rot = np.clip(r[shell.rotation_index], -shell.range_rotation, shell.range_rotation)
    t_ex, _ = deadband_ramp(min(t, shell.range_translation), shell.deadband_translation, 0)
    r_ex, _ = deadband_ramp(float(np.linalg.norm(rot)), shell.deadband_rotation, 0)
    return shell.gain_translation * t_ex, shell.gain_rotation * r_ex


@pytest.mark.parametrize(
    "reading", [(0.01, -0.004, 0.02), (0.0, 3e-4, -0.0015), (0.07, 0.0, 0.5), (5e-5, 0, 0.3)]
)
@pytest.mark.parametrize("s", [0.0, 0.25, 0.7, 1.0])
def test_scaling_multiplies_the_demanded_twist_by_the_factor(
    paper_robot: sg.Robot, reading: tuple[float, ...], s: float
) -> None:
    """Since the deadband (issue 10) the demand is ``gain (|r| - d) r/|r|``: scaling the reading
    by 0.25 cut a 0.3 mm push's (0.2 mm beyond d) demand to 0 instead of 0.25x; the excess is
    scaled (also beyond the range, and within the deadband nothing changes)."""
    shell = paper_robot.shells["link3"]
    before = _demand(paper_robot, "link3", reading)
    after = _demand(paper_robot, "link3", scale_demand(reading, s, shell))
    assert after == pytest.approx((s * before[0], s * before[1]), rel=1e-12, abs=1e-15)
    if before == (0.0, 0.0):
        assert scale_demand(reading, s, shell) == reading


def test_scaled_reading_is_continuous_across_the_deadband(paper_robot: sg.Robot) -> None:
    shell = paper_robot.shells["link3"]
    d = shell.deadband_translation
    norms = np.linspace(0.5 * d, 3 * d, 2001)
    out = np.array([scale_demand((n, 0.0, 0.0), 0.3, shell)[0] for n in norms])
    assert np.max(np.abs(np.diff(out))) <= np.diff(norms).max() * (1 + 1e-9)


def test_condition_number_of_wide_and_tall_matrices() -> None:
    W = np.diag([4.0, 2.0, 0.5])
    assert _condition(W[:2]) == pytest.approx(2.0)  # wide: sigma 4, 2
    assert _condition(W[:, :2]) == pytest.approx(2.0)  # tall: the same two
    assert _condition(np.zeros((3, 2))) == math.inf
