"""Distances in the time series and the summary (issue 23 item 4): ``min_distance_m`` and
``collision_active`` columns, ``min_distance_m`` and ``ticks_constrained``; none without
geometry."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from tests.helpers import read_numeric_csv, scenario_dict

import shellguide as sg
from shellguide.geometry import CollisionConstraint, CollisionModel, parse_collision
from shellguide.results.report import timeseries_csv
from shellguide.scenarios.scenario import scenario_from_mapping
from shellguide.sim.clearance import Clearance
from shellguide.sim.columns import DISTANCE_COLUMNS
from shellguide.sim.recorder import collision_flagged
from shellguide.sim.runner import run_method
from shellguide.view.data import _read_csv

TABLE = {"type": "plane", "offset": -0.1, "name": "table", "ignore_links": ["link1"]}


def _table_model(robot: sg.Robot, **spec: Any) -> CollisionModel:
    return CollisionModel(robot, parse_collision({"obstacles": [TABLE], **spec}))


def test_distances_are_coals_and_the_witnesses_are_that_far_apart(
    paper_robot: sg.Robot, rng: np.random.Generator
) -> None:
    model = _table_model(paper_robot)
    clearance, constraint = Clearance(model), CollisionConstraint(model)
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, paper_robot.nq)
        smallest = clearance.update(q)
        constraint.update_distances(q)
        np.testing.assert_allclose(clearance.distance, constraint.rows.all_distances, atol=1e-12)
        assert smallest == pytest.approx(float(clearance.distance.min()))
        assert clearance.closest == int(np.argmin(clearance.distance))
        apart = np.linalg.norm(clearance.point_a - clearance.point_b, axis=1)
        clear = clearance.distance > 0.0
        np.testing.assert_allclose(apart[clear], clearance.distance[clear], atol=1e-9)
        near = clearance.within(0.3)
        assert np.all(np.diff(clearance.distance[near]) >= 0.0)
        assert set(near.tolist()) == set(np.flatnonzero(clearance.distance < 0.3).tolist())


def test_no_pair_is_infinitely_far(paper_robot: sg.Robot) -> None:
    model = CollisionModel(paper_robot, parse_collision({"self_collision": {"enabled": False}}))
    clearance = Clearance(model)
    assert clearance.update(paper_robot.neutral()) == math.inf
    assert clearance.closest == -1


def test_collision_flag_is_read_from_the_flag_kind() -> None:
    flag = SimpleNamespace(kind="collision")
    other = SimpleNamespace(kind="reading_clamped")
    assert collision_flagged(SimpleNamespace(flags=(other, flag)))  # type: ignore[arg-type]
    assert not collision_flagged(SimpleNamespace(flags=(other,)))  # type: ignore[arg-type]


def _scenario(tmp_path: Path) -> sg.Scenario:
    data = scenario_dict(methods=[{"name": "qp", "controller": {"solver": "qp"}}])
    return scenario_from_mapping(data, tmp_path / "scenario.yaml")


def test_columns_and_summary_with_geometry(paper_robot: sg.Robot, tmp_path: Path) -> None:
    scenario = _scenario(tmp_path)
    model = _table_model(scenario.robot)
    run = run_method(scenario, "qp", collision=model)
    assert run.min_distance is not None and run.collision_active is not None
    clearance = Clearance(model)
    expected = [clearance.update(q) for q in run.q]
    np.testing.assert_allclose(run.min_distance, expected, rtol=0, atol=0)
    assert run.summary["min_distance_m"] == pytest.approx(min(expected))
    assert run.summary["ticks_constrained"] == int(np.count_nonzero(run.collision_active))
    text = timeseries_csv(scenario, run)
    header = text.splitlines()[0].split(",")
    assert [h for h in header if h in DISTANCE_COLUMNS] == list(DISTANCE_COLUMNS)
    path = tmp_path / "timeseries_qp.csv"
    path.write_text(text)
    table = read_numeric_csv(path)
    column = table[:, header.index("min_distance_m")]
    np.testing.assert_allclose(column, expected, rtol=1e-8)
    read = _read_csv(path, scenario.robot, "qp")
    assert read.min_distance is not None
    np.testing.assert_allclose(read.min_distance, expected, rtol=1e-8)


def test_no_geometry_no_columns(tmp_path: Path) -> None:
    scenario = _scenario(tmp_path)
    run = run_method(scenario, "qp")
    assert run.min_distance is None
    assert "min_distance_m" not in run.summary and "ticks_constrained" not in run.summary
    header = timeseries_csv(scenario, run).splitlines()[0].split(",")
    assert not set(header) & set(DISTANCE_COLUMNS)
    path = tmp_path / "timeseries_qp.csv"
    path.write_text(timeseries_csv(scenario, run))
    assert _read_csv(path, scenario.robot, "qp").min_distance is None


def test_no_pair_writes_inf_and_a_json_null(tmp_path: Path) -> None:
    scenario = _scenario(tmp_path)
    model = CollisionModel(scenario.robot, parse_collision({"self_collision": {"enabled": False}}))
    run = run_method(scenario, "qp", collision=model)
    assert run.min_distance is not None and np.all(np.isposinf(run.min_distance))
    assert run.summary["min_distance_m"] is None  # JSON has no inf: json_safe
    path = tmp_path / "timeseries_qp.csv"
    path.write_text(timeseries_csv(scenario, run))
    read = _read_csv(path, scenario.robot, "qp")
    assert read.min_distance is not None and np.all(np.isposinf(read.min_distance))


def test_reader_names_a_nan_distance_column(tmp_path: Path) -> None:
    from shellguide.view.view_errors import ViewError

    scenario = _scenario(tmp_path)
    model = _table_model(scenario.robot)
    run = run_method(scenario, "qp", collision=model)
    assert run.min_distance is not None
    run.min_distance[3] = np.nan
    path = tmp_path / "timeseries_qp.csv"
    path.write_text(timeseries_csv(scenario, run))
    with pytest.raises(ViewError, match=r"timeseries_qp.csv: column 'min_distance_m' has NaN"):
        _read_csv(path, scenario.robot, "qp")
