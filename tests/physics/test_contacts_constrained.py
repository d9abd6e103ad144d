"""Issue 23's MuJoCo property on push 0 of benchmarks/obstacle_contacts.py (seed 2023), the
push that touched the table (120 contact ticks, -2.4 mm) while its rows were relaxed to the
box's point nearest rest (docs/obstacles.md, "Priority" and "Known limits")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from benchmarks.obstacle_contacts import contact_ticks, push_scenario

from shellguide import Controller
from shellguide.physics.physics_runner import run_physics

#: Push 0's hand readings as MuJoCo gave them before the fix (the link driven into the table),
#: and its initial q: the readings that made the controller's own commands reach the table.
PUSH0 = Path(__file__).resolve().parents[1] / "data" / "push0_readings.npz"


def test_push0_s_own_commands_stop_the_link_before_the_safety_distance(tmp_path: Path) -> None:
    """Kinematic: push 0's recorded readings into a controller, its commands integrated.
    Before the fix the rows were relaxed for 340 ticks and the distance reached -6.4 mm."""
    scenario = push_scenario(0, np.random.default_rng(2023), tmp_path)
    data = np.load(PUSH0)
    shells = [name for name in data.files if name != "q0"]
    controller = Controller(scenario.robot, config=scenario.method("qp"))
    constraint = controller.collision.constraint  # type: ignore[union-attr]
    dt = float(scenario.spec.dt)
    q = np.array(data["q0"])
    closest = np.inf
    for k in range(len(data[shells[0]])):
        q = q + dt * controller.step(q, {s: data[s][k] for s in shells}, dt).qdot
        constraint.update_distances(q)
        closest = min(closest, float(constraint.rows.all_distances.min()))
    assert closest >= constraint.safety_distance - 1e-3  # measured 32.3 mm (d_s 20 mm)


def test_push0_does_not_touch_the_table_in_mujoco(tmp_path: Path) -> None:
    """MuJoCo with contacts on: 0 contact ticks (120 before the fix), the rows constrained."""
    scenario = push_scenario(0, np.random.default_rng(2023), tmp_path)
    result = run_physics(scenario, "qp", frames=0)
    assert contact_ticks(result) == 0
    assert int(result.summary["ticks_constrained"]) > 0  # measured 374
    assert float(result.summary["min_distance_m"]) >= 0.02 - 1e-3  # measured 23.5 mm
