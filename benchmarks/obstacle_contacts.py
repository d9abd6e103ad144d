"""Issue 23's MuJoCo property, measured: with the controller's collision constraints on,
random pushes toward a table under the paper robot (both shells, random poses, dt 0.5-5 ms)
should make no contact between the robot and the table in MuJoCo (contacts on, the same
geometry as the controller: tests/physics/test_contacts.py).

**Missed on 1 of 16 pushes** (docs/obstacles.md, "Known limits"): before the relaxation fix
(``CollisionLimit._toward_braking``) 33 of 200 pushes touched the table, push 0 among them
(rows relaxed to ``G c`` while joint 2 kept -1.18 rad/s); after it push 11 still touches,
its commands keeping every row but MuJoCo's joints not following them (the hand's path
pushing the link down through the velocity servo). tests/physics/test_contacts_constrained.py
pins push 0; this script is the measurement of the rest.

    python -m benchmarks.obstacle_contacts --pushes 16
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from shellguide.physics.physics_runner import PhysicsRunResult, run_physics
from shellguide.scenarios.scenario import Scenario, scenario_from_mapping

ROBOT = Path(__file__).resolve().parents[1] / "configs" / "robot_5dof.yaml"

#: A table 9 cm under the shoulder (link1 stands on it; link2 turns about the vertical at a
#: fixed 4 cm above it).
TABLE: dict[str, Any] = {
    "type": "plane",
    "offset": 0.2,
    "name": "table",
    "ignore_links": ["link1", "link2"],
}
#: MuJoCo's step (s); every dt is a multiple of it.
TIMESTEP = 0.0005
Q0 = np.array([0.0, math.pi, 0.0, math.pi / 2, 0.0])


def push_scenario(k: int, rng: np.random.Generator, directory: Path) -> Scenario:
    """Push ``k``: a random pose with the upper arm 9-34 deg above the table, link3 or link5,
    a hand path 0.3 m down and sideways in 0.4 s, a random dt."""
    q0 = Q0 + rng.uniform(-0.5, 0.5, Q0.size)
    q0[1] = math.pi / 2 + rng.uniform(0.15, 0.6)  # the upper arm 9-34 deg above the table
    direction = rng.normal(size=3)
    direction[2] = -abs(direction[2]) - 0.5  # toward the table
    direction /= np.linalg.norm(direction)
    shell = ("link3", "link5")[k % 2]
    dt = TIMESTEP * int(rng.integers(1, 11))  # 0.5 to 5 ms
    path = {
        "type": "straight",
        "direction": direction.tolist(),
        "distance": 0.3,
        "duration": 0.4,
        "profile": "linear",
    }
    data = {
        "name": f"push{k}",
        "robot": str(ROBOT),
        "initial_q": q0.tolist(),
        "dt": dt,
        "duration": 0.45,
        "inputs": [{"shell": shell, "direction": [1, 0, 0], "amplitude": 0.0, "frequency": 1}],
        "controller": {"damping": 0.1, "obstacles": [TABLE]},
        "methods": [{"name": "qp", "controller": {"solver": "qp"}}],
        "simulation": "physics",
        "physics": {"timestep": TIMESTEP, "paths": {shell: path}},
    }
    return scenario_from_mapping(data, directory / f"push{k}.yaml")


def contact_ticks(result: PhysicsRunResult) -> int:
    assert result.contacts_obstacle is not None, "contacts are not on"
    return int(np.count_nonzero(result.contacts_obstacle))


def main(argv: list[str] | None = None) -> None:
    """Run the pushes with the constraint on; print, per push, its contact and constrained
    ticks and the smallest distance, then how many pushes touched the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pushes", type=int, default=16)
    parser.add_argument("--seed", type=int, default=2023)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    touched = 0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.pushes):
            result = run_physics(push_scenario(k, rng, Path(tmp)), "qp", frames=0)
            n = contact_ticks(result)
            touched += int(n > 0)
            s = result.summary
            print(
                f"push {k}: {n} contact ticks, {s.get('ticks_constrained')} constrained, "
                f"min distance {1e3 * float(s.get('min_distance_m') or math.nan):.1f} mm"
            )
    print(f"{touched} of {args.pushes} pushes touched the table (target 0)")


if __name__ == "__main__":
    main()
