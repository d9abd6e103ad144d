"""The compiled engine against the Python path, the reference (issue 24).

Random robots (DH rows and URDF), poses, readings (absent, non-finite, beyond range), ``dt``
(late ticks included) and configurations: each tick both engines get the same inputs and the
same previous command (the compiled one is given the Python one's, so that a difference of
the last bits cannot carry over the acceleration box), and must give the same command and the
same diagnostics. The command's tolerance is 1e-12 rad/s plus the rounding floor of the QP,
``1e-16 cond(H)`` (two exact solvers on matrices rounded differently differ by about that:
measured up to 1e-11 rad/s at ``cond(H)`` 1.4e5 on the paper robot).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from shellguide import Controller, load_robot
from shellguide.model.robot import Robot

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "src" / "shellguide" / "resources" / "configs" / "robot_5dof.yaml"
IIWA = ROOT / "tests" / "data" / "robot_iiwa7.yaml"
INFO_FIELDS = (
    "solver",
    "requested",
    "status",
    "fallback",
    "limiter",
    "active_limits",
    "flags",
    "active_tasks",
)
CONFIGS: list[dict[str, Any]] = [
    {},
    {"objective": "least_squares"},
    {"axial": False, "shell_yield": 0.0},
    {"relative_damping": 0.0, "reading_time_constant": 0.0},
    {"position_limit_return": True, "damping": 0.02},
    {"weights": {}, "shell_yield": 0.5, "relative_damping": 0.2},
]


def random_dh_robot(rng: np.random.Generator, directory: Path) -> Robot:
    """A random DH chain with 3-7 joints, position limits on some, and 1-3 shells."""
    n = int(rng.integers(3, 8))
    dh = [
        {
            "a": float(rng.uniform(0, 0.3)),
            "b": float(rng.uniform(0.05, 0.4)),
            "alpha": float(rng.choice([np.pi / 2, -np.pi / 2, 0.3, 0.0])),
        }
        for _ in range(n)
    ]
    joints = []
    for j in range(n):
        spec: dict[str, Any] = {
            "name": f"joint{j + 1}",
            "velocity_limit": float(rng.uniform(0.5, 3)),
            "acceleration_limit": float(rng.uniform(5, 50)),
        }
        if rng.random() < 0.6:
            lo = float(rng.uniform(-2.5, -0.2))
            spec["position_limit"] = [lo, float(rng.uniform(0.2, 2.5))]
        joints.append(spec)
    shells = []
    dof_sets = (["tx", "ty", "rz"], ["tx", "ty"], ["tx", "ty", "tz", "rz"], ["ty", "rz"])
    for k, link in enumerate(
        sorted(rng.choice(np.arange(2, n + 1), size=min(n - 1, 3), replace=False))
    ):
        shell: dict[str, Any] = {
            "name": f"s{k}",
            "link": f"link{link}",
            "point": [0.0, 0.0, float(rng.uniform(0.02, 0.2))],
            "dofs": dof_sets[int(rng.integers(len(dof_sets)))],
        }
        if rng.random() < 0.2:
            shell["hold"] = True
        shells.append(shell)
    path = directory / "robot.yaml"
    path.write_text(
        yaml.safe_dump({"name": "random", "dh": dh, "joints": joints, "shells": shells})
    )
    return load_robot(path)


def random_readings(rng: np.random.Generator, robot: Robot) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, shell in robot.shells.items():
        u = rng.random()
        if u < 0.1:
            continue
        value = rng.normal(0.0, float(rng.choice([0.002, 0.02, 0.06])), shell.n_dofs)
        if u < 0.13:
            value[0] = np.nan
        elif u < 0.16:
            value = value.tolist()  # the Python gate's path
        out[name] = value
    return out


def run_pair(robot: Robot, config: dict[str, Any], rng: np.random.Generator, ticks: int) -> None:
    fast = Controller(robot, engine="compiled", **config)
    ref = Controller(robot, engine="python", **config)
    assert fast.engine is not None, "the engine should run this configuration"
    q = robot.neutral() + rng.uniform(-1.0, 1.0, robot.nq)
    for tick in range(ticks):
        readings = random_readings(rng, robot)
        dt = 0.001 if rng.random() < 0.9 else float(rng.choice([0.004, 0.05, 0.3]))
        got, want = fast.step(q, readings, dt), ref.step(q, readings, dt)
        assert got.info.engine == "compiled" and want.info.engine == "python"
        for name in INFO_FIELDS:
            assert getattr(got.info, name) == getattr(want.info, name), (tick, name)
        cond = float(np.linalg.cond(ref.strategy.qp.H)) if want.info.active_tasks else 1.0
        tol = 1e-12 + 1e-16 * cond * (1.0 + float(np.abs(want.qdot).max()))
        np.testing.assert_allclose(got.qdot, want.qdot, rtol=0, atol=tol, err_msg=str(tick))
        fast.qdot_prev[:] = want.qdot
        q = q + want.qdot * dt
        if rng.random() < 0.01:
            q[int(rng.integers(robot.nq))] += 3.0  # beyond a limit
        if rng.random() < 0.01:
            fast.reset()
            ref.reset()


@pytest.mark.parametrize("seed", range(6))
def test_random_dh_robots_match_the_python_path(tmp_path: Path, seed: int) -> None:
    rng = np.random.default_rng(seed)
    run_pair(random_dh_robot(rng, tmp_path), CONFIGS[seed % len(CONFIGS)], rng, 250)


@pytest.mark.parametrize("path", [PAPER, IIWA], ids=["paper", "iiwa7_urdf"])
@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: ",".join(c) or "default")
def test_robots_match_the_python_path(path: Path, config: dict[str, Any]) -> None:
    run_pair(load_robot(path), config, np.random.default_rng(7), 200)


def test_unsupported_configurations_run_the_python_path() -> None:
    robot = load_robot(PAPER)
    for config in (
        {"solver": "dls"},
        {"backend": "quadprog"},
        {"time_budget": 0.01},
        {"posture_weight": 0.1},
    ):
        ctrl = Controller(robot, engine="compiled", **config)
        assert ctrl.engine is None, config
        assert ctrl.step(robot.neutral(), {}, 0.001).info.engine == "python"
    assert Controller(robot).engine is not None  # the default
    compiled = Controller(robot, engine="compiled")
    assert compiled.step(robot.neutral(), {}, 0.001).info.engine == "compiled"


def test_the_box_is_the_controllers_after_a_compiled_tick() -> None:
    robot = load_robot(PAPER)
    ctrl = Controller(robot, engine="compiled")
    ctrl.step(robot.neutral(), {"link3": np.array([0.02, 0.0, 0.0])}, 0.001)
    np.testing.assert_array_equal(ctrl.limits.lower, -ctrl.limits.upper)  # from rest
    assert np.all(ctrl.limits.upper > 0)
