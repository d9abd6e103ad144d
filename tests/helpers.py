"""Helpers shared by the tests (imported as ``tests.helpers``; fixtures live in conftest.py)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml

#: How long a test waits for a condition: generous, so that the suite passes on a loaded
#: machine (load 4 on two cores); a condition that holds returns at once.
WAIT_S = 60.0

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
DATA = Path(__file__).resolve().parent / "data"
ROBOT = CONFIGS / "robot_5dof.yaml"
SCENARIOS = ROOT / "scenarios"


def scenario_dict(**changes: Any) -> dict[str, Any]:
    """A short paper-trajectory-1 scenario (20 ticks) as a mapping."""
    data: dict[str, Any] = {
        "name": "short",
        "robot": str(ROBOT),
        "initial_q": [0, "pi", 0, "pi/2", 0],
        "dt": 0.001,
        "duration": 0.02,
        "inputs": [{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.1, "frequency": 1}],
        "controller": {"damping": 0.1},
        "methods": [
            {"name": "dls", "controller": {"solver": "dls"}},
            {"name": "jacobian_transpose", "controller": {"solver": "jacobian_transpose"}},
            {"name": "variable_damping_svd", "controller": {"solver": "variable_damping_svd"}},
            {"name": "qp", "controller": {"solver": "qp"}},
        ],
    }
    data.update(changes)
    return data


def read_numeric_csv(path: Path) -> np.ndarray:
    """The numeric columns of a time-series CSV (the last two, solver and limits, are text)."""
    n_cols = len(path.read_text().splitlines()[0].split(","))
    return np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(n_cols - 2), ndmin=2)


def scenario_writer(directory: Path) -> Callable[..., Path]:
    """A function writing a scenario mapping (default: :func:`scenario_dict`) to YAML."""

    def write(data: dict[str, Any] | None = None, name: str = "scenario.yaml") -> Path:
        path = directory / name
        path.write_text(yaml.safe_dump(data if data is not None else scenario_dict()))
        return path

    return write


def wait_until(condition: Callable[[], bool], timeout: float = WAIT_S) -> bool:
    """Poll ``condition`` every 5 ms until it holds (True) or ``timeout`` seconds pass (False)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True
