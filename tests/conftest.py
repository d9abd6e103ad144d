"""Shared fixtures: the paper's robot and the URDF test robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shellguide as sg

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def paper_robot() -> sg.Robot:
    return sg.load_robot(CONFIGS / "robot_5dof.yaml")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
