"""Singularity scaling: MoveIt Servo's factor, applied only to pushes toward the singularity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import shellguide as sg
from shellguide.live.singularity import SingularityScaler, scale_factor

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
    assert s.factors["link3"] == 0.0 and toward["link3"] == (0.0, -0.0, 0.0)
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
