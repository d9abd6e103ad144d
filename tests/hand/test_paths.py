"""Hand paths: straight and waypoint world paths (eq. 30: tests/hand/test_inputs.py)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from shellguide.hand.paths import (
    StraightPath,
    StraightPathSpec,
    WaypointPath,
    WorldPathSpec,
    world_path,
)


def _numeric_velocity(path, t: float, h: float = 1e-6) -> np.ndarray:
    return (path.sample(t + h).position - path.sample(t - h).position) / (2 * h)


@pytest.mark.parametrize("profile", ["smooth", "linear"])
def test_waypoints_are_reached_on_time_and_velocity_is_the_derivative(profile: str) -> None:
    origin = np.array([0.1, 0.2, 0.3])
    pts = [np.array([0.3, 0.2, 0.3]), np.array([0.3, 0.0, 0.5])]
    p = WaypointPath(origin, pts, [0.5, 1.5], start=0.2, profile=profile)  # type: ignore[arg-type]
    assert p.frame == "world"
    assert p.sample(0.0).position == pytest.approx(origin)
    assert p.sample(0.7).position == pytest.approx(pts[0])
    assert p.sample(1.7).position == pytest.approx(pts[1])
    assert p.sample(5.0).position == pytest.approx(pts[1])
    assert np.all(p.sample(5.0).velocity == 0)
    for t in (0.3, 0.6, 1.0, 1.6):
        assert p.sample(t).velocity == pytest.approx(_numeric_velocity(p, t), abs=1e-5)
    if profile == "smooth":  # at rest at every waypoint
        assert np.linalg.norm(p.sample(0.7 - 1e-9).velocity) < 1e-6


def test_straight_path_goes_distance_along_direction() -> None:
    p = StraightPath(np.zeros(3), [0, 0, 2], distance=0.3, duration=1.0, profile="linear")
    assert p.sample(0.5).position == pytest.approx([0, 0, 0.15])
    assert p.sample(0.5).velocity == pytest.approx([0, 0, 0.3])


def test_specs_build_paths_and_reject_bad_input() -> None:
    adapter: TypeAdapter = TypeAdapter(WorldPathSpec)
    spec = adapter.validate_python(
        {"type": "waypoints", "points": [[1, 0, 0], [1, 1, 0]], "times": [1, 2]}
    )
    path = world_path(spec, np.zeros(3))
    assert path.sample(2.0).position == pytest.approx([1, 1, 0])
    assert isinstance(
        world_path(
            StraightPathSpec(type="straight", direction=[1, 0, 0], distance=1, duration=1),
            np.zeros(3),
        ),
        StraightPath,
    )
    with pytest.raises(ValidationError, match="one entry per point"):
        adapter.validate_python({"type": "waypoints", "points": [[1, 0, 0]], "times": [1, 2]})
    with pytest.raises(ValidationError, match="increasing"):
        adapter.validate_python(
            {"type": "waypoints", "points": [[1, 0, 0], [0, 0, 0]], "times": [2, 1]}
        )
    with pytest.raises(ValidationError, match="non-zero"):
        adapter.validate_python(
            {"type": "straight", "direction": [0, 0, 0], "distance": 1, "duration": 1}
        )
    with pytest.raises(ValidationError):
        adapter.validate_python({"type": "circle"})
