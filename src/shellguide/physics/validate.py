"""Checks of a scenario's ``physics:`` block against its robot and timing (one-line errors)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from shellguide.core.errors import ConfigError

if TYPE_CHECKING:
    from shellguide.scenarios.scenario import Scenario

__all__ = ["check_physics"]


def check_physics(scenario: Scenario) -> None:
    """Raise :class:`ConfigError` naming the file and field if the block cannot be simulated.

    The control period ``dt`` must be an integer multiple of ``physics.timestep``; every
    ``physics.paths`` key must be a shell of the robot; per-joint servo lists need one value
    per joint.
    """
    spec, file = scenario.spec, scenario.file
    phys = spec.physics
    ratio = spec.dt / phys.timestep
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * ratio:
        raise ConfigError(
            file,
            [
                (
                    ["physics", "timestep"],
                    f"the control period dt = {spec.dt} s must be an integer multiple of the "
                    f"physics step, got {phys.timestep} s (e.g. {spec.dt / 2:g})",
                )
            ],
        )
    shells = list(scenario.robot.shells)
    for name in phys.paths:
        if name not in shells:
            raise ConfigError(
                file,
                [
                    (
                        ["physics", "paths", name],
                        f"unknown shell {name!r}; the robot's shells are {shells}",
                    )
                ],
            )
    _check_inputs(scenario)
    n = scenario.robot.nv
    for field in ("kv", "force_limit", "armature"):
        value = getattr(phys.servo, field)
        if isinstance(value, list) and len(value) not in (1, n):
            raise ConfigError(
                file,
                [
                    (
                        ["physics", "servo", field],
                        f"needs one value or {n} (one per joint "
                        f"{list(scenario.robot.joint_names)}), got {len(value)}",
                    )
                ],
            )


def _check_inputs(scenario: Scenario) -> None:
    """MuJoCo's hand follows one shell-frame input per shell (harmonic, ramp, step or recorded:
    the kinematic hand's paths) or a ``physics.paths`` world path; world-frame inputs and a
    second input on a shell are named with what to write instead."""
    spec, file = scenario.spec, scenario.file
    seen: set[str] = set()
    for i, inp in enumerate(spec.inputs):
        if inp.shell in spec.physics.paths:
            continue  # the world path replaces the input in MuJoCo
        problem = None
        if inp.frame != "shell":
            problem = f"a {inp.frame}-frame {inp.type} input"
        elif inp.shell in seen:
            problem = f"a second input on shell {inp.shell!r}"
        seen.add(inp.shell)
        if problem is not None:
            raise ConfigError(
                file,
                [
                    (
                        ["inputs", i],
                        f"physics runs take one shell-frame input per shell, "
                        f"got {problem}; give physics.paths.{inp.shell} (a straight or "
                        "waypoints world path) instead",
                    )
                ],
            )
