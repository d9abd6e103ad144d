"""Per-tick cost of the collision rows: ``python -m benchmarks.geometry``.

In one process, interleaved tick by tick after a warm-up (:func:`benchmarks.cases.
run_interleaved`), on the paper's robot along Table 3 trajectory 2 (the recording of
``make bench``):

* ``default tick``: ``Controller.step`` with the default configuration (QP, box-only limits);
* ``collision rows``: :meth:`CollisionConstraint.compute_rows` alone with 10 active pairs
  (the 6 non-adjacent self pairs and 4 links against a table, all within the influence
  distance), every witness row and the braking bound included;
* ``default tick + rows``: both, computed separately (the rows not in the QP);
* ``tick with 10 active pairs``: ``Controller.step`` with the table and self-collision
  configured (``obstacles``, ``influence_distance``): the rows built, the box relaxation,
  the QP with general rows, the flags. Issue 23's target: <= 2x the default tick.

Medians and ratios to the default tick (docs/obstacles.md).
"""

from __future__ import annotations

import argparse
import os
from typing import Any

import numpy as np

import shellguide as sg
from benchmarks.cases import Case, controller_case, print_table, run_interleaved, summarise
from benchmarks.headline import recording
from benchmarks.scenarios import PAPER_ROBOT, Q0
from shellguide.geometry import CollisionConstraint, CollisionModel, parse_collision

#: Ten pairs, all active: a table under the base (link1 stands on it) and self-collision.
SPEC = {
    "influence_distance": 5.0,
    "obstacles": [{"type": "plane", "offset": -0.3, "name": "table", "ignore_links": ["link1"]}],
}


def rows_case(label: str, constraint: CollisionConstraint, q: Any, dt: float) -> Case:
    """A case computing the collision rows on the recording's configurations."""
    nv = constraint.model.nv
    previous = np.zeros(nv)

    def step(k: int) -> object:
        return constraint.compute_rows(q[k], previous, dt)

    return Case(label, step, lambda: None)


def combined_case(label: str, tick: Case, rows: Case) -> Case:
    """The default tick followed by the collision rows."""

    def step(k: int) -> object:
        tick.step(k)
        return rows.step(k)

    return Case(label, step, tick.reset)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the four cases; print the table and return the summary rows."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ticks", type=int, default=5000)
    parser.add_argument("--warmup", type=int, default=500)
    args = parser.parse_args(argv)
    robot = sg.load_robot(PAPER_ROBOT)
    rec = recording(robot, Q0, args.ticks + args.warmup)
    constraint = CollisionConstraint(CollisionModel(robot, parse_collision(SPEC)))
    constraint.compute_rows(rec.q[0], np.zeros(robot.nv), rec.dt)
    active = len(set(constraint.rows.pairs[: constraint.rows.count].tolist()))
    assert active == 10, f"expected 10 active pairs, got {active}"
    tick = controller_case("default tick", robot, rec)
    rows = rows_case("collision rows", constraint, rec.q, rec.dt)
    both = combined_case("default tick + rows", controller_case("_tick", robot, rec), rows)
    colliding = controller_case(
        "tick with 10 active pairs",
        robot,
        rec,
        obstacles=SPEC["obstacles"],
        influence_distance=SPEC["influence_distance"],
    )
    cases = [tick, rows, both, colliding]
    run_interleaved(cases, args.ticks, args.warmup)
    summary = summarise(cases, "default tick")
    print_table(
        f"collision rows, 10 active pairs, {constraint.rows.count} rows "
        f"(load average {os.getloadavg()[0]:.1f})",
        summary,
    )
    return {"rows": constraint.rows.count, "cases": summary}


if __name__ == "__main__":
    main()
