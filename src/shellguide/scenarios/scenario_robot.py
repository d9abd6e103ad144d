"""A scenario's robot: its robot file with the scenario's shell overrides, and the problems of
the scenario's fields that depend on it (all reported at once)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import MutableMapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from pydantic import ValidationError

from shellguide.core.errors import ConfigError, unknown_shell_message
from shellguide.model.loading import robot_with_problems
from shellguide.model.robot import Robot
from shellguide.model.robot_file import RobotFile, ShellSpec, load_yaml, validate_partial

if TYPE_CHECKING:
    from shellguide.scenarios.scenario import ScenarioFile

__all__ = ["RobotMemo", "load_scenario_robot", "robot_problems"]

RobotMemo = MutableMapping[tuple[str, str, str], Robot]  #: by file, its digest, shell overrides


def _problem(file: Path, path: Sequence[str | int], msg: str) -> ConfigError:
    return ConfigError(file, [(path, msg)])


def load_scenario_robot(
    spec: ScenarioFile, file: Path, memo: RobotMemo | None
) -> tuple[Robot, Path]:
    """The scenario's robot (``memo``: shared between scenarios of one robot file and shell
    overrides) and its file."""
    robot_file = (file.parent / spec.robot).resolve()
    if not robot_file.is_file():
        raise _problem(
            file,
            ["robot"],
            f"robot file not found: {robot_file} (paths are relative to the scenario file)",
        )
    overrides = json.dumps({k: v.model_dump() for k, v in spec.shells.items()}, sort_keys=True)
    key = (str(robot_file), hashlib.sha256(robot_file.read_bytes()).hexdigest(), overrides)
    if memo is not None and key in memo:
        return memo[key], robot_file
    partial = validate_partial(RobotFile, load_yaml(robot_file), robot_file)
    robot_spec = partial.spec
    valid = [s.name for s in robot_spec.shells]
    shells = list(robot_spec.shells)
    for name, override in spec.shells.items():
        if name not in valid:
            raise _problem(file, ["shells", name], unknown_shell_message(name, valid))
        changes = {k: v for k, v in override.model_dump().items() if v is not None}
        k = valid.index(name)
        try:
            shells[k] = ShellSpec.model_validate({**shells[k].model_dump(), **changes})
        except ValidationError as exc:  # (a change each field accepts, jointly invalid)
            error = exc.errors()[0]
            where = ["shells", name, *error["loc"]]
            raise _problem(file, where, str(error["msg"])) from None
    robot_spec = robot_spec.model_copy(update={"shells": shells})
    robot = robot_with_problems(replace(partial, spec=robot_spec), robot_file)
    if memo is not None:
        memo[key] = robot
    return robot, robot_file


def robot_problems(spec: ScenarioFile, robot: Robot) -> list[tuple[Sequence[str | int], str]]:
    """The problems of ``initial_q``, ``inputs`` and ``psi`` against the robot, all of them."""
    problems: list[tuple[Sequence[str | int], str]] = []
    if len(spec.initial_q) != robot.nq:
        problems.append(
            (
                ["initial_q"],
                f"needs {robot.nq} joint angles (one per joint "
                f"{list(robot.joint_names)}), got {len(spec.initial_q)}",
            )
        )
    elif bad := robot.position_limit_violations(np.asarray(spec.initial_q, dtype=np.float64)):
        problems.append(
            (["initial_q"], "outside the robot's joint position limits: " + "; ".join(bad))
        )
    valid_shells = list(robot.shells)
    for i, inp in enumerate(spec.inputs):
        if inp.shell not in valid_shells:
            problems.append(
                (["inputs", i, "shell"], unknown_shell_message(inp.shell, valid_shells))
            )
    driven = list(dict.fromkeys(i.shell for i in spec.inputs))
    psi_shell = spec.psi.shell if spec.psi.shell is not None else driven[0]
    if psi_shell not in valid_shells and spec.psi.shell is not None:
        problems.append((["psi", "shell"], unknown_shell_message(psi_shell, valid_shells)))
    elif psi_shell not in driven and psi_shell in valid_shells:
        problems.append(
            (
                ["psi", "shell"],
                f"shell {psi_shell!r} has no input; psi needs a driven shell: {driven}",
            )
        )
    return problems
