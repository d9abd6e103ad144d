"""Damping relative to the pushed shell's own gain (shellguide.tasks.damping): the free-space
delivery along a push is the same on every arm."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from tests.helpers import DATA

import shellguide as sg
from shellguide.control.guidance_defaults import RELATIVE_DAMPING
from shellguide.tasks.damping import RelativeDamping

URDF = DATA / "urdf"
ARMS = {
    "ur5": (
        f"name: ur5\nurdf: {URDF / 'ur5_robot.urdf'}\ndefault_acceleration_limit: 10.0\n"
        "shells:\n  - {name: upper_arm, link: upper_arm_link}\n"
        "  - {name: forearm, link: forearm_link}\n"
    ),
    "panda": (
        f"name: panda\nurdf: {URDF / 'panda.urdf'}\ntip_link: panda_hand\n"
        "default_acceleration_limit: 10.0\nshells:\n"
        "  - {name: upper_arm, link: panda_link3}\n  - {name: forearm, link: panda_link5}\n"
    ),
}


def _robots(tmp_path) -> dict[str, tuple[sg.Robot, str]]:  # type: ignore[no-untyped-def]
    # The paper robot's link 5 (five reacting joints; link 3 has two that move its point, so
    # most pushes there need axial motion, which the axial term refuses).
    out = {"paper": (sg.load_robot(DATA.parent.parent / "configs" / "robot_5dof.yaml"), "link5")}
    out["iiwa7"] = (sg.load_robot(DATA / "robot_iiwa7.yaml"), "forearm")
    for name, text in ARMS.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(text)
        out[name] = (sg.load_robot(path), "forearm")
    return out


def _delivery(ctrl: sg.Controller, q: np.ndarray, shell: str, d: np.ndarray) -> float | None:
    """Speed along the push over the demanded speed, one tick with ``dt = 1 s`` (no
    acceleration bound); ``None`` if a limit is active."""
    s = ctrl.robot.shell(shell)
    excess = 2e-3
    out = ctrl.step(q, {shell: np.array([*(d * (s.deadband_translation + excess)), 0.0])}, 1.0)
    if out.info.active_limits:
        return None
    model = ctrl.robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    v = pin.getFrameJacobian(model, data, s.frame_id, pin.LOCAL)[:2] @ out.qdot
    return float(v @ d) / (s.gain_translation * excess)


def test_free_delivery_is_robot_independent_on_random_poses(tmp_path) -> None:  # type: ignore[no-untyped-def]
    expected = 0.25 / (0.25 + RELATIVE_DAMPING)  # w_along / (w_along + rho)
    rng = np.random.default_rng(1)
    medians = {}
    dls_medians = {}
    for name, (robot, shell) in _robots(tmp_path).items():
        qp, dls = [], []
        for _ in range(30):
            q = rng.uniform(-2.5, 2.5, robot.nq)
            angle = rng.uniform(0.0, 2.0 * math.pi)
            d = np.array([math.cos(angle), math.sin(angle)])
            a = _delivery(sg.Controller(robot), q, shell, d)
            b = _delivery(sg.Controller(robot, solver="dls"), q, shell, d)
            if a is not None and b is not None:
                qp.append(a)
                dls.append(b)
        assert len(qp) >= 10, name
        medians[name] = float(np.median(qp))
        dls_medians[name] = float(np.median(dls))
    for name, value in medians.items():
        assert abs(value - expected) < 0.01, (name, medians)
    # With a fixed lambda^2 (DLS's 0.1 m^2) the arms differ.
    assert max(dls_medians.values()) - min(dls_medians.values()) > 0.1, dls_medians


def test_damping_is_continuous_and_follows_the_ramp(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, engine="python")  # (reads the task's value)
    damping = next(t for t in ctrl.tasks if isinstance(t, RelativeDamping))
    q = np.array([0.3, 2.6, 0.4, 1.2, 0.3])
    d = paper_robot.shell("link3").deadband_translation
    values = []
    for offset in (0.0, 1e-7, 2e-7, 5e-4, 5e-4 + 1e-9, 2e-3):
        ctrl.reset()
        ctrl.step(q, {"link3": [d + offset, 0.0, 0.0]}, 1.0)
        values.append(damping.value)
    assert values[0] == 0.0  # at the deadband: no push, no damping of its own
    assert values[2] < 1e-8 and values[2] < 1e-4 * values[5]  # the ramp starts flat
    # Lipschitz across the ramp: at most the smoothstep's steepest slope (1.5 / ramp) times
    # the full value (with margin for the pose's own change of the gain).
    ramp = paper_robot.shell("link3").ramp_translation
    assert abs(values[4] - values[3]) / 1e-9 <= 2.0 * 1.5 / ramp * values[5]
    assert values[5] > 0.0
