"""The energy ledger on a case with a known answer: a released sleeve rings down alone.

No work goes in, so the spring energy must reappear as damper losses, the integrator's own
loss and what is left. What is left is ``O(h)``: the sleeve's motion changes the robot's mass
matrix within a step, which the per-step correction (taken at the step's start) misses.
Measured: 1.4 % of the ledger at 0.5 ms, 0.29 % at 0.1 ms.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.physics.energy import EnergyLedger
from shellguide.physics.model import build_model


def _ring_down(tmp_path: Path, timestep: float) -> EnergyLedger:
    sc = scenario(tmp_path, physics={"timestep": timestep, "servo": {"kv": 1e4, "armature": 1.0}})
    pm = build_model(sc.robot, sc.spec.physics, [])
    m, d = pm.model, mujoco.MjData(pm.model)
    mech = pm.shells["link3"]
    d.qpos[pm.qpos] = sc.q0
    d.qpos[mech.qpos] = [0.02, -0.01, 0.2]
    mujoco.mj_forward(m, d)
    k = mech.stiffness
    assert d.energy[0] == pytest.approx(0.5 * float(k @ (d.qpos[mech.qpos] ** 2)))
    ledger = EnergyLedger()
    ledger.bind(m, d)
    zero, dv, v0 = np.zeros(m.nv), np.zeros(m.nv), np.zeros(m.nv)
    servo = np.zeros(pm.dof.size)
    for _ in range(round(0.5 / timestep)):
        mujoco.mj_step1(m, d)
        v0[:] = d.qvel
        mujoco.mj_step2(m, d)
        servo[:] = pm.kv * (0.0 - d.qvel[pm.dof])  # implicitfast: the servo acts with v_{k+1}
        ledger.step(timestep, d.qvel, zero, zero, servo, pm.dof, d.qfrc_constraint)
        np.subtract(d.qvel, v0, out=dv)
        ledger.integrator_loss(m, d, dv, timestep, 0.0)
    ledger.finish(m, d, 0.0)
    return ledger


def test_released_sleeve_loses_its_spring_energy_to_the_dampers(tmp_path: Path) -> None:
    coarse, fine = _ring_down(tmp_path, 5e-4), _ring_down(tmp_path, 1e-4)
    for ledger in (coarse, fine):
        assert ledger.hand == 0.0 and ledger.stops == 0.0
        assert ledger.stored_end < 0.2 * ledger.stored_start  # rang down
        assert ledger.damped > 0.4 * ledger.stored_start  # mostly into the sleeve's dampers
        assert ledger.summary()["energy_residual_j"] == ledger.residual
    assert abs(coarse.residual) < 0.02 * coarse.scale
    assert abs(fine.residual) < abs(coarse.residual) / 3  # first order in the step
