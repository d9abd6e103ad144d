"""Issue 20's measurement cases beyond Table 3 (docs/guidance.md, section 0).

* :func:`free_delivery`: one pushed shell, first tick with a long ``dt`` and a small reading
  (no limit active): the shell point's speed along the push over the demanded speed, and psi.
* :func:`urdf_arms`: that, and the forearm's axial slide over one stroke
  (:func:`benchmarks.guidance_cases.axial_ratio`), on every shipped URDF arm.
* :func:`stopping_time`: the link-3 shell pushed as in trajectory 1 for a quarter period
  (peak speed), then let go (readings zero): time until the command is below 1 % of its peak.
* :func:`noisy_jitter`: trajectory 1 with white reading noise (a fraction of the range).
* :func:`soak_offsets`: the safety soak's two-hand guidance (6 s), largest shell offsets.
* :func:`physics_forces`: ``reproduce --physics``'s mean hand force with the sleeves' mass
  scaled.
* :func:`tick_cost`: the median tick of a controller against a baseline, interleaved.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import shellguide as sg
from benchmarks.guidance_cases import PAPER_Q0, PAPER_ROBOT, ROOT, axial_ratio
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.runner import run_method
from shellguide.sim.trajectory import HandInput, ShellHand

ControllerFactory = Callable[[sg.Robot], sg.Controller]
URDF_DIR = ROOT / "tests" / "data" / "urdf"
#: The shipped URDF arms: (robot file text, forearm shell, a bent configuration).
ARMS: dict[str, tuple[str, str, list[float]]] = {
    "ur5": (
        f"name: ur5\nurdf: {URDF_DIR / 'ur5_robot.urdf'}\ndefault_acceleration_limit: 10.0\n"
        "shells:\n  - {name: upper_arm, link: upper_arm_link}\n"
        "  - {name: forearm, link: forearm_link}\n",
        "forearm",
        [0.0, -1.2, 1.6, -1.0, 1.2, 0.0],
    ),
    "iiwa7": (
        (ROOT / "tests" / "data" / "robot_iiwa7.yaml")
        .read_text()
        .replace("urdf: iiwa7.urdf", f"urdf: {ROOT / 'tests' / 'data' / 'iiwa7.urdf'}"),
        "forearm",
        [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0],
    ),
    "panda": (
        f"name: panda\nurdf: {URDF_DIR / 'panda.urdf'}\ntip_link: panda_hand\n"
        "default_acceleration_limit: 10.0\nshells:\n"
        "  - {name: upper_arm, link: panda_link3}\n  - {name: forearm, link: panda_link5}\n",
        "forearm",
        [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8],
    ),
}


def load_arm(name: str) -> sg.Robot:
    """One of :data:`ARMS` as a robot."""
    text = ARMS[name][0]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.yaml"
        path.write_text(text)
        return sg.load_robot(path)


def free_delivery(
    ctrl: sg.Controller, q: np.ndarray, shell: str, direction: tuple[float, float] = (1.0, 0.0)
) -> tuple[float, float, bool]:
    """``(delivered fraction along the push, psi in deg, any limit active)`` on one tick.

    The reading is 2 mm beyond the deadband along ``direction`` (shell frame); ``dt = 1 s``
    so that the acceleration limits do not bind, and a reading this small keeps the speed far
    below the velocity limits.
    """
    robot = ctrl.robot
    s = robot.shell(shell)
    excess = 2e-3
    d = np.array([direction[0], direction[1], 0.0]) / math.hypot(*direction)
    reading = np.zeros(s.n_dofs)
    reading[s.translation_index] = (d * (s.deadband_translation + excess))[
        : len(s.translation_index)
    ]
    ctrl.reset()
    out = ctrl.step(q, {shell: reading}, 1.0)
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, s.frame_id, pin.LOCAL)[:3]
    v = J @ out.qdot
    demanded = s.gain_translation * excess
    along = float(v @ d)
    psi = math.degrees(math.atan2(float(np.linalg.norm(v - along * d)), abs(along)))
    return along / demanded, psi, bool(out.info.active_limits)


def urdf_arms(make: ControllerFactory) -> dict[str, dict[str, float]]:
    """Per shipped URDF arm: the forearm's free delivery and psi, and its axial slide."""
    out = {}
    for name, (_text, shell, q) in ARMS.items():
        robot = load_arm(name)
        q0 = np.array(q)
        delivery, psi, limited = free_delivery(make(robot), q0, shell)
        along, axial = axial_ratio(make, robot=robot, q0=q0, shell=shell)
        out[name] = {
            "delivery": delivery,
            "psi_deg": psi,
            "limit_active": float(limited),
            "axial_slide": axial / abs(along),
        }
    return out


def stopping_time(make: ControllerFactory, dt: float = 1e-3, threshold: float = 0.01) -> float:
    """Seconds from letting go until ``|qdot|`` stays below ``threshold`` x its peak."""
    robot = sg.load_robot(PAPER_ROBOT)
    hand = ShellHand(robot, [HandInput("link3", (1.0, 0.0, 0.0), 0.1, 1.0)])
    q = PAPER_Q0.copy()
    hand.reset(q)
    ctrl = make(robot)
    peak = 0.0
    for k in range(250):
        hand.push(k * dt, (k + 1) * dt)
        qdot = ctrl.step(q, hand.readings, dt).qdot
        peak = max(peak, float(np.linalg.norm(qdot)))
        frames = hand.snapshot_frames()
        q = np.asarray(pin.integrate(robot.model, q, qdot * dt))
        hand.project(frames, q)
    zero = {name: np.zeros(s.n_dofs) for name, s in robot.shells.items()}
    last_above = 0
    for k in range(1, 2001):
        qdot = ctrl.step(q, zero, dt).qdot
        if float(np.linalg.norm(qdot)) >= threshold * peak:
            last_above = k
        q = np.asarray(pin.integrate(robot.model, q, qdot * dt))
    return last_above * dt


class _NoisyController(sg.Controller):
    """A controller whose readings get white noise (``sigma`` in m / rad) before the step."""

    def __init__(self, *args: Any, sigma: float, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.sigma = sigma
        self.rng = np.random.default_rng(0)

    def step(self, q: Any, readings: Any, dt: float, **kwargs: Any) -> Any:
        noisy = {
            n: None if r is None else np.asarray(r) + self.sigma * self.rng.normal(size=len(r))
            for n, r in (readings or {}).items()
        }
        return super().step(q, noisy, dt, **kwargs)


def noisy_jitter(scenario: Scenario, method: str, fraction: float = 0.01) -> float:
    """``jitter_rad_s`` of ``method`` on ``scenario`` with white noise of ``fraction`` of the
    translation range on every reading entry."""
    robot = scenario.robot
    sigma = fraction * next(iter(robot.shells.values())).range_translation
    ctrl = _NoisyController(robot, config=scenario.method(method), sigma=sigma)
    return float(run_method(scenario, method, controller=ctrl).summary["jitter_rad_s"])


def soak_offsets(overrides: Mapping[str, Any], ticks: int = 6000) -> dict[str, float]:
    """The safety soak's two-hand guidance with these controller fields: largest offsets (m)."""
    import tests.safety.test_safety_soak as soak

    original = soak.sg
    made = type(
        "Patched",
        (),
        {"Controller": lambda robot, **kw: sg.Controller(robot, **{**kw, **overrides})},
    )
    soak.sg = made  # type: ignore[assignment]
    try:
        return dict(soak.run_two_shell_scenario(ticks).max_offset)
    finally:
        soak.sg = original


def physics_forces(scenario: Scenario, method: str, mass_scale: float) -> dict[str, float]:
    """Mean hand force (N), share at the stop and jitter of one physics run, sleeves' mass
    scaled by ``mass_scale``."""
    from shellguide.physics.physics_runner import run_physics

    if mass_scale != 1.0:
        robot = scenario.robot
        shells = {n: replace(s, mass=s.mass * mass_scale) for n, s in robot.shells.items()}
        scenario = replace(scenario, robot=replace(robot, shells=shells))
    run = run_physics(scenario, method, frames=0)
    s = run.summary
    return {
        "hand_force_mean_n": float(s["hand_force_mean_n"]),
        "stop_time_share": float(s["stop_time_share"]),
        "mean_psi_deg": float(s["mean_psi_deg"]),
        "jitter_rad_s": float(s["jitter_rad_s"]),
    }


def tick_cost(
    make: ControllerFactory, baseline: ControllerFactory, rounds: int = 7, ticks: int = 400
) -> float:
    """Median tick of ``make``'s controller over ``baseline``'s, interleaved rounds of
    trajectory 1's first ``ticks`` (both shells read; one warm-up round each)."""
    robot = sg.load_robot(PAPER_ROBOT)
    hand = ShellHand(robot, [HandInput("link3", (1.0, 0.0, 0.0), 0.1, 1.0)])
    q = PAPER_Q0.copy()
    hand.reset(q)
    inputs = []
    for k in range(ticks):
        hand.push(k * 1e-3, (k + 1) * 1e-3)
        r = dict(hand.readings)
        r["link5"] = np.array([0.0, 3e-4 * math.sin(0.05 * k), 0.0])
        inputs.append((q.copy(), r))
        q = q + 1e-4 * np.array([0.0, 1.0, 0.0, 0.0, 0.0])
    medians: dict[str, list[float]] = {"new": [], "base": []}
    for rnd in range(rounds + 1):
        for key, factory in (("new", make), ("base", baseline)):
            ctrl = factory(robot)
            times = []
            for qk, rk in inputs:
                t0 = time.perf_counter()
                ctrl.step(qk, rk, 1e-3)
                times.append(time.perf_counter() - t0)
            if rnd:
                medians[key].append(float(np.median(times)))
    return float(np.median(medians["new"]) / np.median(medians["base"]))
