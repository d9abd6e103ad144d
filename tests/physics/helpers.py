"""Helpers of the physics tests (imported as ``tests.physics.helpers``): short physics scenarios."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from tests.helpers import ROBOT

from shellguide.scenarios.scenario import Scenario, load_scenario

__all__ = ["ROBOT", "physics_dict", "scenario", "write"]


def physics_dict(**changes: Any) -> dict[str, Any]:
    """Trajectory 1 of Table 3, shortened, in physics mode, as a mapping."""
    data: dict[str, Any] = {
        "name": "phys",
        "robot": str(ROBOT),
        "initial_q": [0, "pi", 0, "pi/2", 0],
        "dt": 0.001,
        "duration": 0.1,
        "inputs": [{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1}],
        "controller": {"damping": 0.1, "limiter": "clip"},
        "methods": [
            {"name": "dls", "controller": {"solver": "dls"}},
            {"name": "jacobian_transpose", "controller": {"solver": "jacobian_transpose"}},
            {"name": "qp", "controller": {"solver": "qp"}},
        ],
        "psi": {"shell": "link3", "definition": "line"},
        "simulation": "physics",
    }
    data.update(changes)
    return data


def write(directory: Path, data: dict[str, Any], name: str = "phys.yaml") -> Path:
    """Write a scenario mapping as YAML and return its path."""
    path = directory / name
    path.write_text(yaml.safe_dump(data))
    return path


def scenario(directory: Path, **changes: Any) -> Scenario:
    """Load :func:`physics_dict` with ``changes``."""
    return load_scenario(write(directory, physics_dict(**changes)))
