"""The force a strategy costs the person: trajectory 1 in MuJoCo, from Python (docs/physics.md)."""

from pathlib import Path

from shellguide.physics.physics_runner import run_physics
from shellguide.scenarios.scenario import load_scenario

root = Path(__file__).resolve().parent.parent
scenario = load_scenario(root / "scenarios" / "paper_trajectory1.yaml")
for method in scenario.methods:
    s = run_physics(scenario, method).summary  # the scenario's physics block, defaults here
    force = f"mean force {s['hand_force_mean_n']:5.2f} N, max {s['hand_force_max_n']:5.2f} N"
    print(f"{method:22s} {force}, work {s['person_work_j']:.2f} J, psi {s['mean_psi_deg']:.2f} deg")
