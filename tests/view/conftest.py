"""Fixtures of the view tests: a short four-method comparison written to disk once."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.helpers import scenario_dict, scenario_writer

from shellguide.results.report import write_results
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import compare

#: Shared with the browser test: long enough for the robot to move visibly.
DURATION = 0.4


def write_comparison(directory: Path, duration: float = DURATION) -> Path:
    """Run the four-method paper-trajectory scenario and write its result directory."""
    path = scenario_writer(directory)(
        scenario_dict(
            duration=duration,
            inputs=[{"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.5, "frequency": 1}],
        )
    )
    sc = load_scenario(path)
    return write_results(directory / "out", sc, compare(sc), plots=False, command=["test"])


@pytest.fixture(scope="session")
def result_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_comparison(tmp_path_factory.mktemp("view_results"))
