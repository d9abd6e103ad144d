"""The stops bound the translation's norm (a circle, as in the kinematic model) and the angle."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from tests.physics.helpers import scenario

from shellguide.physics.model import build_model
from shellguide.physics.stops import ShellStops


def _push(tmp_path: Path, local_force: np.ndarray, torque: float) -> tuple[np.ndarray, float]:
    sc = scenario(tmp_path, physics={"servo": {"kv": 1e6, "armature": 1e4}})
    pm = build_model(sc.robot, sc.spec.physics, [])
    m, d = pm.model, mujoco.MjData(pm.model)
    mech = pm.shells["link3"]
    stops = ShellStops(mech, float(sc.spec.physics.timestep))
    d.qpos[pm.qpos] = sc.q0
    mujoco.mj_forward(m, d)
    axes = d.site_xmat[mech.site].reshape(3, 3).copy()
    at_stop = False
    qfrc = np.zeros(m.nv)
    for _ in range(3000):
        mujoco.mj_step1(m, d)
        qfrc[:] = 0.0
        at_stop = stops.apply(d.qpos, d.qvel, qfrc)
        mujoco.mj_applyFT(
            m, d, axes @ local_force, axes[:, 2] * torque, d.xpos[mech.body], mech.body, qfrc
        )
        d.qfrc_applied[:] = qfrc
        mujoco.mj_step2(m, d)
    assert at_stop
    return d.qpos[mech.qpos].copy(), mech.shell.range_translation


def test_diagonal_push_is_stopped_on_the_circle(tmp_path: Path) -> None:
    x, p_max = _push(tmp_path, np.array([60.0, 60.0, 0.0]), 2.0)
    r = float(np.hypot(x[0], x[1]))
    assert r == pytest.approx(p_max, rel=0.02)  # a square stop would allow sqrt(2) p_max
    assert x[0] == pytest.approx(x[1], rel=1e-3)  # pushed back along the radius
    assert x[2] == pytest.approx(0.35, rel=0.02)  # the rotation range (robot-file default)


def test_no_force_inside_the_range(tmp_path: Path) -> None:
    sc = scenario(tmp_path)
    pm = build_model(sc.robot, sc.spec.physics, [])
    mech = pm.shells["link3"]
    stops = ShellStops(mech, 5e-4)
    qpos, qvel, qfrc = np.zeros(pm.model.nq), np.ones(pm.model.nv), np.zeros(pm.model.nv)
    qpos[mech.qpos] = [0.02, 0.03, 0.3]
    assert not stops.apply(qpos, qvel, qfrc) and not np.any(qfrc)
