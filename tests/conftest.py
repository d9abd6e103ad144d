"""Shared fixtures (helpers to import are in tests/helpers.py)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import CONFIGS, scenario_writer

import shellguide as sg


@pytest.fixture(scope="session")
def paper_robot() -> sg.Robot:
    return sg.load_robot(CONFIGS / "robot_5dof.yaml")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def write_scenario(tmp_path: Path) -> Callable[..., Path]:
    """Write a scenario mapping (default: ``tests.helpers.scenario_dict()``) to ``tmp_path``."""
    return scenario_writer(tmp_path)
