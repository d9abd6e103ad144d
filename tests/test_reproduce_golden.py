"""``shellguide reproduce``'s tables and time series stay bit-identical (issue 19, target 1).

The three paper trajectories are run with every method in process (what ``reproduce`` runs),
and each method's time-series CSV (:func:`shellguide.results.report.timeseries_csv`, the measured
``solve_time`` column removed) is hashed with SHA-256; the summary row is kept whole except its
measured timings (:data:`TIMING_KEYS`). A physics run of ``physics_world_push.yaml`` (its first
:data:`PHYSICS_TICKS` ticks) is pinned the same way. Both are compared against the goldens in
``tests/data/reproduce_golden.json``.

A change that alters the outputs on purpose regenerates the goldens with one command (and says
so in its commit)::

    .venv/bin/python tests/test_reproduce_golden.py --write

(or ``make goldens``).

The goldens are the Python engine's (the reference, ``SHELLGUIDE_ENGINE=python`` while they
run): a SHA-256 compares exactly and the compiled engine (:mod:`shellguide.engine`, the
default) differs from it in the last bits; :func:`test_compiled_engine_stays_within_1e_12`
holds the compiled runs of every QP method to the Python ones, 1e-12 rad/s and rad.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "reproduce_golden.json"
SCENARIOS = ROOT / "scenarios"
PAPER = ("paper_trajectory1.yaml", "paper_trajectory2.yaml", "paper_trajectory3.yaml")
PHYSICS = "physics_world_push.yaml"
PHYSICS_TICKS = 300  # of its 1 ms ticks

#: Summary entries and CSV columns that measure time (they differ from run to run).
TIMING_KEYS = ("wall_time_s", "median_solve_time_us", "p99_solve_time_us")
TIMING_COLUMNS = ("solve_time",)


def csv_digest(text: str) -> str:
    """SHA-256 of a time-series CSV without its measured-timing columns."""
    lines = text.splitlines()
    header = lines[0].split(",")
    keep = [i for i, name in enumerate(header) if name not in TIMING_COLUMNS]
    h = hashlib.sha256()
    for line in lines:
        cells = line.split(",")
        h.update((",".join(cells[i] for i in keep) + "\n").encode())
    return h.hexdigest()


def _plain(value: Any) -> Any:
    """A summary value as JSON would store it (floats by ``repr``: exact round trip)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _entry(scenario: Any, result: Any) -> dict[str, Any]:
    from shellguide.results.report import timeseries_csv

    summary = {k: v for k, v in result.summary.items() if k not in TIMING_KEYS}
    return {"csv_sha256": csv_digest(timeseries_csv(scenario, result)), "summary": _plain(summary)}


def current() -> dict[str, Any]:
    """The outputs of today's code on the Python engine, in the goldens' layout."""
    import os

    previous = os.environ.get("SHELLGUIDE_ENGINE")
    os.environ["SHELLGUIDE_ENGINE"] = "python"
    try:
        return _current()
    finally:
        if previous is None:
            del os.environ["SHELLGUIDE_ENGINE"]
        else:
            os.environ["SHELLGUIDE_ENGINE"] = previous


def _current() -> dict[str, Any]:
    from shellguide.results.cli_scenarios import load_with_overrides
    from shellguide.results.dispatch import simulate
    from shellguide.scenarios.scenario import load_scenario

    out: dict[str, Any] = {}
    for name in PAPER:
        s = load_scenario(SCENARIOS / name)
        out[s.name] = {m: _entry(s, simulate(s, m)) for m in s.methods}
    s = load_with_overrides(SCENARIOS / PHYSICS, [f"duration={PHYSICS_TICKS * 0.001}"])
    out[f"{s.name}@physics"] = {m: _entry(s, simulate(s, m, frames=0)) for m in s.methods}
    return out


@pytest.fixture(scope="module")
def outputs() -> dict[str, Any]:
    return json.loads(json.dumps(current()))  # through JSON, as the goldens were stored


def _golden() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(GOLDEN.read_text())
    return data


def test_the_goldens_cover_every_paper_method(outputs: dict[str, Any]) -> None:
    golden = _golden()
    assert sorted(golden) == sorted(outputs)
    for name, methods in golden.items():
        assert sorted(methods) == sorted(outputs[name]), name


@pytest.mark.parametrize("key", ["paper_trajectory1", "paper_trajectory2", "paper_trajectory3"])
def test_paper_outputs_are_bit_identical(outputs: dict[str, Any], key: str) -> None:
    _compare(_golden()[key], outputs[key])


def test_physics_outputs_are_bit_identical(outputs: dict[str, Any]) -> None:
    key = next(k for k in outputs if k.endswith("@physics"))
    _compare(_golden()[key], outputs[key])


@pytest.mark.parametrize("name", PAPER)
def test_compiled_engine_stays_within_1e_12(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    from shellguide.results.dispatch import simulate
    from shellguide.scenarios.scenario import load_scenario

    runs = {}
    for engine in ("python", "compiled"):
        monkeypatch.setenv("SHELLGUIDE_ENGINE", engine)
        s = load_scenario(SCENARIOS / name)
        runs[engine] = {m: simulate(s, m) for m in s.methods if s.method(m).solver == "qp"}
    assert runs["python"]
    for method, ref in runs["python"].items():
        got = runs["compiled"][method]
        np.testing.assert_allclose(got.qdot, ref.qdot, rtol=0, atol=1e-12, err_msg=method)
        np.testing.assert_allclose(got.q, ref.q, rtol=0, atol=1e-12, err_msg=method)
        np.testing.assert_array_equal(got.limit_active, ref.limit_active, err_msg=method)
        assert got.solver == ref.solver, method


def _compare(golden: dict[str, Any], got: dict[str, Any]) -> None:
    for method, want in golden.items():
        have = got[method]
        changed = {
            k: (want["summary"].get(k), have["summary"].get(k))
            for k in set(want["summary"]) | set(have["summary"])
            if want["summary"].get(k) != have["summary"].get(k)
        }
        assert not changed, f"{method}: summary entries changed (golden, now): {changed}"
        assert have["csv_sha256"] == want["csv_sha256"], f"{method}: time series changed"


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit(f"usage: {sys.argv[0]} --write   (regenerates {GOLDEN.relative_to(ROOT)})")
    GOLDEN.write_text(json.dumps(current(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")
