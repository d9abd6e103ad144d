"""Summary of a physics run: the kinematic table's row
(:func:`shellguide.sim.metrics.summarize_run`, the same for every plant) plus force, work,
stops and energy.

Added keys (summary.json):

* ``hand_force_mean_n``, ``hand_force_rms_n``, ``hand_force_max_n``: magnitude of the force
  the person's hands exert on the shells (summed over hands), over the run;
  ``hand_force_*_by_shell_n`` per hand; ``hand_torque_max_nm``;
* ``person_work_j``: work the person does on the robot, at the contact (the hands' force
  times the shells' velocity), ``person_positive_work_j`` its positive part (energy put in;
  the negative part is energy the robot gives back to the hand). ``energy_person_j`` also
  counts what the person's own arm damper dissipates;
* ``stop_time_share``: share of the run the most-stopped shell spent at a mechanical stop,
  ``stop_time_share_by_shell``;
* ``max_psi_measured_deg`` / ``mean_psi_measured_deg``: psi of the link velocity the servos
  actually produced (``max_psi_deg`` stays the commanded one, as in the kinematic run);
* ``servo_tracking_rms``: RMS of ``qdot_measured - qdot_commanded`` (rad/s);
* ``energy_*_j``: the energy ledger (:mod:`.energy`);
* ``diverged``: why the run stopped early, or null.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from shellguide.sim.metrics import finite_stats

if TYPE_CHECKING:
    from shellguide.physics.physics_runner import PhysicsRunResult
    from shellguide.scenarios.scenario import Scenario

__all__ = ["physics_summary"]


def physics_summary(scenario: Scenario, result: PhysicsRunResult) -> dict[str, Any]:
    """The physics entries of the summary (see the module docstring)."""
    total = np.sum([v for v in result.hand_force.values()], axis=0)
    peak, mean, rms = finite_stats(np.asarray(total, dtype=np.float64))
    dt = float(scenario.spec.dt)
    psi_m = np.degrees(result.psi_measured)
    ok = psi_m[np.isfinite(psi_m)]
    stop = {s: float(np.mean(v)) if v.size else 0.0 for s, v in result.stop_share.items()}
    torque = [float(np.max(v)) for v in result.hand_torque.values() if v.size]
    track = result.qvel - result.qdot
    out: dict[str, Any] = {
        "simulation": "physics",
        "hand_force_mean_n": mean,
        "hand_force_rms_n": rms,
        "hand_force_max_n": peak,
        "hand_force_mean_by_shell_n": {s: finite_stats(v)[1] for s, v in result.hand_force.items()},
        "hand_force_max_by_shell_n": {s: finite_stats(v)[0] for s, v in result.hand_force.items()},
        "hand_torque_max_nm": max(torque) if torque else 0.0,
        "person_work_j": result.energy.hand,
        "person_positive_work_j": float(np.sum(np.maximum(result.person_power, 0.0)) * dt),
        "stop_time_share": max(stop.values()) if stop else 0.0,
        "stop_time_share_by_shell": stop,
        "max_psi_measured_deg": float(ok.max()) if ok.size else math.nan,
        "mean_psi_measured_deg": float(ok.mean()) if ok.size else math.nan,
        "servo_tracking_rms": float(np.sqrt(np.mean(track * track))) if track.size else 0.0,
        "physics_timestep_s": float(scenario.spec.physics.timestep),
        "diverged": result.diverged,
    }
    out.update(result.energy.summary())
    return out
