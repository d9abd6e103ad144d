"""Schema of scenario files (YAML): a robot, a person's shell inputs and the methods to compare.

A scenario names the robot configuration (path relative to the scenario file), optional
overrides of its shells (gain, range ``p_max``, reference point...), the initial joint angles,
the sampling period and duration, the shell inputs of the quasi-Cartesian procedure of
eqs. 30-33, the base controller parameters, the methods to compare (each a name and controller
overrides) and the definition of the angle psi (section 6.3). Every field and its default is
documented in docs/scenarios.md.

Every problem is a :class:`~shellguide.core.errors.ConfigError` naming the file, the field path and
what would be valid.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from shellguide.control import ControllerConfig
from shellguide.control.controller_config import resolve_shell_weights, shell_weights
from shellguide.core.errors import ConfigError, FieldError, unknown_shell_message
from shellguide.core.guards import MAX_TICKS, ticks_problem
from shellguide.geometry import collision_model_for
from shellguide.geometry.query import absolute_paths
from shellguide.geometry.schema import Obstacle
from shellguide.model.file_validation import PartialFile, Problem
from shellguide.model.robot import Robot
from shellguide.model.robot_file import (
    SHELL_IDENTITY,
    FiniteNumber,
    PositiveNumber,
    ShellOverride,
    _Strict,
    load_yaml,
    valid_keys,
    validate_partial,
)
from shellguide.scenarios.input_spec import ShellInputSpec, read_recordings
from shellguide.scenarios.physics_spec import PhysicsSpec
from shellguide.scenarios.scenario_robot import RobotMemo, load_scenario_robot, robot_problems

__all__ = [
    "SHELL_IDENTITY",
    "MethodSpec",
    "PsiSpec",
    "RobotMemo",
    "Scenario",
    "ScenarioFile",
    "ShellInputSpec",
    "ShellOverride",
    "load_scenario",
    "scenario_from_mapping",
]


class MethodSpec(_Strict):
    """One method to compare: a name (used in tables, file names and plots) and overrides."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.+-]+$")
    label: str | None = None
    controller: dict[str, Any] = Field(default_factory=dict)


class PsiSpec(_Strict):
    """Definition of psi, the angle between the link point's velocity and the hand's motion.

    ``definition``: ``"line"`` (default) is the acute angle between the velocity and the line
    of ``Q_l u_d`` (0..90 deg: how far the link moves off the line the person pushes along);
    ``"direction"`` is the angle to the signed motion of the hand (0..180 deg: a link still
    moving the old way after the hand reverses counts as up to 180 deg). psi is undefined
    (NaN, excluded from the statistics) where the link point's speed is below ``min_speed``
    (m/s) and on ticks where the hand does not move the shell (before its start time).

    Near a reversal of the motion the link point's velocity along ``u_d`` passes through zero
    while its small parasitic components need not: psi spikes towards 90 deg there whatever
    the strategy. The summary therefore also reports ``max_psi_moving_deg``, the maximum over
    ticks where the speed is at least ``moving_fraction`` of the run's peak speed.
    """

    shell: str | None = None
    definition: Literal["line", "direction"] = "line"
    min_speed: PositiveNumber = 1e-6
    moving_fraction: Annotated[float, Field(ge=0, lt=1)] = 0.1


class ScenarioFile(_Strict):
    """Top level of a scenario file (see docs/scenarios.md)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.+-]+$")
    description: str = ""
    robot: str
    shells: dict[str, ShellOverride] = Field(default_factory=dict)
    initial_q: list[FiniteNumber]
    dt: PositiveNumber
    duration: PositiveNumber
    inputs: list[ShellInputSpec] = Field(min_length=1)
    controller: dict[str, Any] = Field(default_factory=dict)
    methods: list[MethodSpec] = Field(min_length=1)
    psi: PsiSpec = Field(default_factory=PsiSpec)
    # The model: eqs. 30-33 (kinematic) or MuJoCo (physics, docs/physics.md).
    simulation: Literal["kinematic", "physics"] = "kinematic"
    physics: PhysicsSpec = Field(default_factory=PhysicsSpec)
    #: World obstacles added to the robot file's for every method (docs/obstacles.md).
    obstacles: list[Obstacle] = Field(default_factory=list)

    @model_validator(mode="after")
    def _check(self) -> ScenarioFile:
        if self.duration < self.dt:
            raise ValueError(
                f"duration ({self.duration} s) must be at least one tick dt ({self.dt} s)"
            )
        return self


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, resolved against its robot.

    Attributes
    ----------
    spec
        The validated file contents.
    file
        The scenario file.
    robot_file
        The robot configuration it names.
    robot
        The robot, with the scenario's shell overrides applied.
    q0
        Initial joint angles.
    configs
        A :class:`ControllerConfig` per method name (base controller + method overrides).
    psi_shell
        The shell whose psi is reported.
    sha256
        Hash of the scenario file's bytes followed by the robot file's (and its URDF's and
        recorded inputs').
    recordings
        The columns of each recorded input's CSV file, by input index.
    """

    spec: ScenarioFile
    file: Path
    robot_file: Path
    robot: Robot
    q0: NDArray[np.float64]
    configs: dict[str, ControllerConfig]
    psi_shell: str
    sha256: str
    recordings: Mapping[int, Mapping[str, NDArray[np.float64]]] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.spec.name

    @property
    def n_ticks(self) -> int:
        """Number of control ticks, ``round(duration / dt)``."""
        return max(1, round(self.spec.duration / self.spec.dt))

    @property
    def methods(self) -> list[str]:
        """Method names in file order."""
        return [m.name for m in self.spec.methods]

    def method(self, name: str) -> ControllerConfig:
        """Controller configuration of method ``name`` (ValueError naming the valid ones)."""
        if name not in self.configs:
            raise ValueError(f"unknown method {name!r}; scenario {self.name!r} has {self.methods}")
        return self.configs[name]


def _with_valid_keys(problems: Sequence[Problem]) -> list[Problem]:
    """Unknown keys reported with the valid ones."""
    out: list[Problem] = []
    for loc, msg in problems:
        if msg.startswith("unknown key") and loc:
            keys = valid_keys(ScenarioFile, loc)
            msg = f"unknown key {loc[-1]!r}; valid keys here are {keys}" if keys else msg
        out.append((loc, msg))
    return out


#: Stand-ins for a bad (or missing) required timing field, so that the rest of the file is
#: still checked against the robot (the tick-count check, which needs them, is not run then).
_PLACEHOLDERS = {"dt": 0.001, "duration": 0.001}


def _validate(data: Any, file: Path) -> PartialFile[ScenarioFile]:
    """:func:`validate_partial` with unknown keys reported with the valid ones."""
    try:
        partial = validate_partial(ScenarioFile, data, file, _PLACEHOLDERS)
    except ConfigError as exc:
        raise ConfigError(file, _with_valid_keys(exc.locations)) from None
    return replace(partial, problems=_with_valid_keys(partial.problems))


def _repeated_methods(spec: ScenarioFile) -> list[Problem]:
    """A method name used again: one problem per repeat, at its entry (linear time: names are
    looked up in a dict, issue 9)."""
    first: dict[str, int] = {}
    problems: list[Problem] = []
    for i, m in enumerate(spec.methods):
        k = first.setdefault(m.name, i)
        if k != i:
            problems.append(
                (
                    ["methods", i, "name"],
                    f"method names must be unique, repeated: [{m.name!r}] (methods[{k}]'s name)",
                )
            )
    return problems


def _problem(file: Path, path: Sequence[str | int], msg: str) -> ConfigError:
    return ConfigError(file, [(path, msg)])


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """A method's controller: the base, overridden field by field (``weights`` per shell and
    part: a part a method leaves out keeps the base's)."""
    merged = {**base, **over}
    if isinstance(base.get("weights"), Mapping) and isinstance(over.get("weights"), Mapping):
        weights = {s: dict(w) if isinstance(w, Mapping) else w for s, w in base["weights"].items()}
        for shell, w in over["weights"].items():
            old = weights.get(shell)
            if isinstance(old, Mapping) and isinstance(w, Mapping):
                weights[shell] = {**old, **{k: v for k, v in w.items() if v is not None}}
            else:
                weights[shell] = w
        merged["weights"] = weights
    return merged


def _controller_configs(
    spec: ScenarioFile, robot: Robot, file: Path
) -> dict[str, ControllerConfig]:
    """Each method's :class:`ControllerConfig`, validated by :meth:`ControllerConfig.from_mapping`
    (the one schema); a problem is located where the field was set."""
    valid_shells = list(robot.shells)
    obstacles = absolute_paths(spec.obstacles, file.parent)
    if obstacles or robot.collision is not None or robot.obstacles:
        collision_model_for(robot, obstacles, obstacles_file=file)  # errors at load time

    problems: list[tuple[Sequence[str | int], str]] = []

    def check_shells(raw: Mapping[str, Any], where: list[str | int]) -> None:
        weights = raw.get("weights")
        for shell in weights if isinstance(weights, Mapping) else ():
            if shell not in valid_shells:
                msg = unknown_shell_message(shell, valid_shells)
                problems.append(([*where, "weights", shell], msg))

    base = spec.controller
    check_shells(base, ["controller"])
    try:
        ControllerConfig.from_mapping(base)
    except FieldError as exc:
        if exc.path[:1] != ("posture_weight",):  # posture needs the method's solver
            problems.append((["controller", *exc.path], str(exc)))
    configs: dict[str, ControllerConfig] = {}
    for i, m in enumerate(spec.methods):
        over = m.controller
        here: list[str | int] = ["methods", i, "controller"]
        check_shells(over, here)
        try:
            cfg = ControllerConfig.from_mapping(_merge(base, over))
        except FieldError as exc:
            key = exc.path[0] if exc.path else None
            where = here if key in over or key not in base else ["controller"]
            entry = ([*where, *exc.path], str(exc))
            if entry not in problems:  # a base error once, not once per method
                problems.append(entry)
            continue
        ref = cfg.posture_reference
        if ref is not None and len(ref) != robot.nq:
            where = here if "posture_reference" in over else ["controller"]
            msg = f"needs {robot.nq} joint angles (one per joint {list(robot.joint_names)})"
            problems.append(([*where, "posture_reference"], f"{msg}, got {len(ref)}"))
            continue
        resolved = {  # a part left out keeps the robot file's weight for that shell
            s: resolve_shell_weights(robot.shell(s), shell_weights(cfg, s))
            for s in cfg.weights
            if s in valid_shells  # (an unknown one is reported)
        }
        configs[m.name] = replace(cfg, weights=resolved, obstacles=(*cfg.obstacles, *obstacles))
    if problems:
        raise ConfigError(file, problems)
    return configs


def load_scenario(path: str | Path, *, max_ticks: int = MAX_TICKS) -> Scenario:
    """Load and validate a scenario file (at most ``max_ticks`` ticks) and its robot.

    Raises
    ------
    ConfigError
        Naming the file (the scenario or the robot file), the field path and what is valid.
    """
    file = Path(path)
    return scenario_from_mapping(
        load_yaml(file), file, source=file.read_bytes(), max_ticks=max_ticks
    )


def scenario_from_mapping(
    data: Any,
    file: str | Path,
    *,
    robots: RobotMemo | None = None,
    source: bytes | None = None,
    max_ticks: int = MAX_TICKS,
) -> Scenario:
    """Validate a scenario given as a mapping (e.g. a file's contents with ``--set`` overrides
    applied, :mod:`shellguide.scenarios.overrides`).

    Parameters
    ----------
    data
        The raw mapping, as :func:`shellguide.model.robot_file.load_yaml` returns it.
    file
        Where the scenario lives: relative paths (``robot``, recorded inputs) are resolved
        against it and errors name it.
    robots
        A memo shared between calls (a ``dict``): scenarios of one robot file (same bytes) and
        shell overrides then share one :class:`Robot`, not re-parsed (the sweep's cells).
    source
        The bytes hashed into ``Scenario.sha256`` (default: ``data`` as canonical JSON).
    max_ticks
        The most ticks ``duration / dt`` may give (a run must fit in memory).

    Raises
    ------
    ConfigError
        As :func:`load_scenario`.
    """
    file = Path(file)
    partial = _validate(data, file)
    if not partial.problems:
        return _resolve(partial.spec, data, file, robots, source, max_ticks)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the rest of a bad file: its problems only
            ticks = 0 if partial.placeheld else max_ticks  # 0: no tick-count check
            _resolve(partial.spec, data, file, robots, source, ticks)
    except ConfigError as exc:
        if exc.file == str(file):
            raise ConfigError(file, partial.with_more(exc.locations)) from None
    raise ConfigError(file, partial.problems)


def _resolve(
    spec: ScenarioFile,
    data: Any,
    file: Path,
    robots: RobotMemo | None,
    source: bytes | None,
    max_ticks: int,
) -> Scenario:
    """The scenario resolved against its robot; every problem of the file at once
    (``max_ticks`` 0: the tick count is not checked, its fields held placeholders)."""
    if max_ticks and (too_long := ticks_problem(spec.duration, spec.dt, max_ticks)):
        raise _problem(file, ["duration"], too_long)
    robot, robot_file = load_scenario_robot(spec, file, robots)
    problems = _repeated_methods(spec) + robot_problems(spec, robot)
    try:
        recordings = read_recordings(spec.inputs, file)
    except ConfigError as exc:
        problems += exc.locations
    try:
        configs = _controller_configs(spec, robot, file)
    except ConfigError as exc:
        problems += exc.locations
    if problems:
        raise ConfigError(file, problems)
    q0 = np.asarray(spec.initial_q, dtype=np.float64)
    driven = list(dict.fromkeys(i.shell for i in spec.inputs))
    psi_shell = spec.psi.shell if spec.psi.shell is not None else driven[0]
    if source is None:
        source = json.dumps(data, sort_keys=True, default=str).encode()
    hashed = source + robot_file.read_bytes()
    if robot.urdf is not None:  # a URDF robot's kinematics live in the URDF file
        hashed += robot.urdf.read_bytes()
    for i in sorted(recordings):
        hashed += (file.parent / str(spec.inputs[i].file)).read_bytes()
    digest = hashlib.sha256(hashed).hexdigest()
    return Scenario(
        spec, file, robot_file, robot, q0, configs, psi_shell, digest, recordings=recordings
    )
