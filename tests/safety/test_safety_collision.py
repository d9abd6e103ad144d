"""Collision avoidance in the closed loop (issue 23 targets): random pushes never bring a pair
below the safety distance minus 1 mm, and the command stays inside every joint limit.

Per robot, :data:`CASES` random pushes (``SHELLGUIDE_LONG=1``: 1,000 per robot, issue 23's
count; ``make test``: 100): a random start pose with every pair outside the safety distance,
at rest; both shells pushed with random readings that change every few ticks; dt drawn per
tick in 0.5-5 ms (so a tick is often several times later than the one before); the QP, SNS
and damped least squares in turn. The robot follows its command exactly (eqs. 30-33's
kinematic plant). The paper robot stands on a table (link 1 on it, self-collision off: the
table's property); the iiwa7 URDF arm is checked against itself (capsules, adjacent links
excluded).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from tests.safety.support import IIWA_FILE, LONG, PAPER_FILE, base_config

import shellguide as sg
from shellguide.control.wiring import CollisionWiring
from shellguide.model.robot_file import load_yaml

CASES = 1000 if LONG else 100
#: Ticks per push (0.03-0.5 s of motion at 0.5-5 ms a tick).
TICKS = 100 if LONG else 40
TABLE = {"type": "plane", "offset": -0.1, "name": "table", "ignore_links": ["link1"]}
SOLVERS = ("qp", "sns", "dls")


def _robot(which: str) -> sg.Robot:
    if which == "paper_table":
        data = copy.deepcopy(base_config("paper"))
        data["collision"] = {"self_collision": {"enabled": False}}
        data["obstacles"] = [TABLE]
        return sg.robot_from_config(data, file=PAPER_FILE)
    data = copy.deepcopy(load_yaml(IIWA_FILE))
    # link 6 is a point on the wrist: the capsules of links 5 and 7 always overlap there
    # (-0.1 m over 200 random poses), the pair an SRDF would disable as "Never"
    data["collision"] = {"self_collision": {"exclude": [["link5", "link7"]]}}
    return sg.robot_from_config(data, file=IIWA_FILE)


def _wiring(ctrl: sg.Controller) -> CollisionWiring:
    wiring = ctrl.collision
    assert wiring is not None
    return wiring


def _start(ctrl: sg.Controller, rng: np.random.Generator) -> np.ndarray:
    """A pose with every pair at least 5 mm outside the safety distance and one within 6 cm
    of it (inside the influence zone: a push towards it has to be braked)."""
    wiring = _wiring(ctrl)
    cc = wiring.constraint
    nv = ctrl.robot.nv
    while True:
        q = rng.uniform(-2.5, 2.5, nv)
        if ctrl.robot.position_lower is not None and ctrl.robot.position_upper is not None:
            q = np.clip(q, ctrl.robot.position_lower + 0.05, ctrl.robot.position_upper - 0.05)
        cc.update_distances(q)
        if 5e-3 < cc.rows.all_distances.min() - cc.safety_distance < 0.06:
            return q


def _readings(robot: sg.Robot, rng: np.random.Generator) -> dict[str, list[float]]:
    out = {}
    for name, shell in robot.shells.items():
        if rng.random() < 0.2:
            continue  # this shell not pushed now
        reading = rng.normal(size=shell.n_dofs)
        reading *= rng.uniform(0.2, 1.0) * shell.range_translation / np.linalg.norm(reading)
        out[name] = reading.tolist()
    return out


def _push(ctrl: sg.Controller, rng: np.random.Generator) -> tuple[float, float, bool]:
    """One random push from rest; ``(smallest distance - d_s, worst limit excess, whether a
    collision row bound the command on some tick)``."""
    robot = ctrl.robot
    cc = _wiring(ctrl).constraint
    ctrl.reset()
    q = _start(ctrl, rng)
    v_max, a_max = robot.velocity_limit, robot.acceleration_limit
    lower, upper = robot.position_lower, robot.position_upper
    previous = np.zeros(robot.nv)
    smallest, excess = np.inf, -np.inf
    readings = _readings(robot, rng)
    constrained = False
    for tick in range(TICKS):
        if tick % 20 == 19:
            readings = _readings(robot, rng)
        dt = float(rng.uniform(5e-4, 5e-3))
        out = ctrl.step(q, readings, dt)
        qdot = out.qdot
        constrained |= any(f.kind == "collision" for f in out.info.flags)
        smallest = min(smallest, float(cc.rows.all_distances.min()))  # at this tick's q
        over = [
            np.max(np.abs(qdot) - v_max),
            np.max(np.abs(qdot - previous) - a_max * dt),
        ]
        q = q + qdot * dt
        if lower is not None and upper is not None:
            over += [np.max(lower - q), np.max(q - upper)]
        excess = max(excess, float(max(over)))
        previous = qdot
    cc.update_distances(q)
    smallest = min(smallest, float(cc.rows.all_distances.min()))
    return smallest - cc.safety_distance, excess, constrained


@pytest.mark.slow
@pytest.mark.parametrize("which", ["paper_table", "iiwa_self"])
def test_random_pushes_keep_the_safety_distance_and_the_limits(which: str) -> None:
    robot = _robot(which)
    ctrls = [sg.Controller(robot, solver=s) for s in SOLVERS]
    rng = np.random.default_rng(2312)
    results = [_push(ctrls[k % len(ctrls)], rng) for k in range(CASES)]
    margins = np.array([m for m, _, _ in results])
    excess = np.array([e for _, e, _ in results])
    constrained = sum(c for _, _, c in results)
    assert margins.min() >= -1e-3, f"a pair came {-margins.min() * 1e3:.2f} mm inside d_s"
    assert excess.max() <= 1e-9, f"a command left a joint limit by {excess.max():.3g}"
    # the pushes did reach the obstacles: a collision row bound the command in many of them
    assert constrained >= CASES // 10
