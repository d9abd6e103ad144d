"""Sweep files (YAML): a base scenario and the axes to vary; see docs/sweeps.md.

The smallest sweep file::

    scenario: ../scenarios/paper_trajectory2.yaml   # relative to the sweep file
    axes:
      controller.damping: [0.01, 0.1]
      method: [dls, qp]

Top-level keys: ``scenario`` (required), ``name`` (default: the file's stem),
``description``, ``set`` (dotted-path overrides applied to every cell) and ``axes``. An axis
is a dotted path to any scenario or controller field (values: a list, ``{linear: [a, b], n:
N}`` or ``{log: [a, b], n: N}``), or one of the special axes:

* ``method``: names of the scenario's methods or of any registered strategy
  (:data:`shellguide.SOLVERS`), or ``all`` for every registered strategy; default: every
  method of the scenario; ``NAME?`` is optional (skipped while not registered);
* ``pose``: ``{grid: {joint2: VALUES, ...}}`` (one axis per joint named, the others keep the
  scenario's ``initial_q``) or ``{random: N, seed: S, within: {joint: [lo, hi]}}`` (N poses
  drawn uniformly inside the position limits, or [-pi, pi] for a joint without);
* ``push``: push directions on the shell's plane, angles in degrees (VALUES, or ``{angles:
  VALUES, shell: NAME}``; default shell: the psi shell);
* ``trajectory``: named sets of overrides, ``{slow: {inputs.0.frequency: 0.5}, ...}``.

Every value is checked against the scenario schema itself (one override at a time, with the
first method) before any work: a bad one is a :class:`~shellguide.core.errors.ConfigError` naming
the sweep file and ``axes.<key>``. A combination of values that only fails together is
recorded as that cell's error when it runs.
"""

from __future__ import annotations

import hashlib
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from shellguide.core.errors import ConfigError
from shellguide.core.guards import MAX_TICKS
from shellguide.model.robot import Robot
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.overrides import OverrideError, apply_overrides, parse_path
from shellguide.scenarios.scenario import RobotMemo, scenario_from_mapping
from shellguide.sweep.axes import (
    Axis,
    JointAxis,
    MethodAxis,
    MethodChoice,
    PathAxis,
    PoseAxis,
    PushAxis,
    VariantAxis,
    values_to_check,
)
from shellguide.sweep.plan import SweepPlan, method_mapping
from shellguide.sweep.values import Grid, expand_values

__all__ = ["SPECIAL_AXES", "load_sweep", "registered_methods"]

TOP_KEYS = ("scenario", "name", "description", "set", "axes")

#: Seconds between validation status lines.
PROGRESS_S = 2.0
SPECIAL_AXES = ("method", "pose", "push", "trajectory")


def registered_methods() -> list[str]:
    """Every strategy the core registers (new strategies appear here without a sweep edit)."""
    from shellguide import SOLVERS

    return list(SOLVERS)


class _Loader:
    """State of one load: the files, the base mapping, a robot memo for the checks."""

    def __init__(
        self, file: Path, max_ticks: int, report: Callable[[str], None] | None = None
    ) -> None:
        self.file = file
        self.max_ticks = max_ticks
        self.robots: RobotMemo = {}
        self.report = report
        self.started = self.last_report = time.monotonic()
        self.checked = 0

    def progress(self, where: str) -> None:
        """Count one checked value; report every :data:`PROGRESS_S` seconds after the first."""
        self.checked += 1
        now = time.monotonic()
        if self.checked == 1:  # the clock starts with the axes (the file's own checks are few)
            self.started = self.last_report = now
        if self.report is not None and now - self.last_report >= PROGRESS_S:
            self.last_report = now
            self.report(
                f"validating {self.file.name}: {self.checked} values checked in "
                f"{now - self.started:.0f} s, now {where}"
            )

    def fail(self, where: Sequence[str | int], msg: str) -> ConfigError:
        return ConfigError(self.file, [(list(where), msg)])

    def check(
        self,
        base: Mapping[str, Any],
        choice: MethodChoice,
        overrides: Sequence[tuple[str, Any]],
        where: Sequence[str | int],
        what: str,
        max_ticks: int | None = None,
    ) -> Any:
        """Validate ``base`` + ``overrides`` with the scenario schema; errors under ``where``."""
        limit = self.max_ticks if max_ticks is None else max_ticks
        try:
            mapping = apply_overrides(method_mapping(base, choice), overrides)
            return scenario_from_mapping(
                mapping, self.scenario_file, robots=self.robots, max_ticks=limit
            )
        except OverrideError as exc:
            raise self.fail(where, f"{what}: {exc}") from None
        except ConfigError as exc:
            origin = "" if exc.file == str(self.scenario_file) else f" (in {exc.file})"
            detail = "; ".join(f"{f}: {m}" for f, m in exc.problems)
            raise self.fail(
                where, f"{what} is rejected by the scenario{origin}: {detail}"
            ) from None

    scenario_file: Path


def _methods(ld: _Loader, raw: Any, data: Mapping[str, Any]) -> MethodAxis:
    entries = data.get("methods") or []
    own = {m["name"]: m for m in entries if isinstance(m, Mapping) and "name" in m}
    registry = registered_methods()
    if raw is None:
        names = list(own)
    elif raw == "all":
        names = registry
    elif isinstance(raw, str):
        names = [raw]
    elif isinstance(raw, Sequence) and raw and all(isinstance(n, str) for n in raw):
        names = list(raw)
    else:
        raise ld.fail(["axes", "method"], f"expected a list of method names or 'all', got {raw!r}")
    # NAME? is optional: run it where it is registered, skip it elsewhere (e.g. a strategy
    # that lands later: the same sweep file then includes it without an edit)
    skipped = [n[:-1] for n in names if n.endswith("?") and n[:-1] not in set(own) | set(registry)]
    names = [n.removesuffix("?") for n in names if n.removesuffix("?") not in skipped]
    if not names:
        raise ld.fail(["axes", "method"], f"none of the optional methods {skipped} is registered")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ld.fail(["axes", "method"], f"repeated methods {dup}")
    choices = []
    for n in names:
        if n in own:
            entry = own[n]
            choices.append(MethodChoice(n, entry.get("label"), dict(entry.get("controller") or {})))
        elif n in registry:
            choices.append(MethodChoice(n, None, {"solver": n}))
        else:
            raise ld.fail(
                ["axes", "method"],
                f"unknown method {n!r}; valid: the scenario's methods {list(own)}, "
                f"the registered strategies {registry}, or 'all'",
            )
    return MethodAxis("method", tuple(names), choices=tuple(choices), skipped=tuple(skipped))


def _values(ld: _Loader, where: list[str | int], spec: Any) -> list[Any] | Grid:
    try:
        return expand_values(spec)
    except ValueError as exc:
        raise ld.fail(where, str(exc)) from None


def _limits(robot: Robot, j: int) -> tuple[float, float]:
    lo = -math.pi if robot.position_lower is None else float(robot.position_lower[j])
    hi = math.pi if robot.position_upper is None else float(robot.position_upper[j])
    return (lo if math.isfinite(lo) else -math.pi), (hi if math.isfinite(hi) else math.pi)


def _pose_axes(ld: _Loader, spec: Any, robot: Robot) -> list[Axis]:
    where: list[str | int] = ["axes", "pose"]
    joints = list(robot.joint_names)
    if not isinstance(spec, Mapping) or ("grid" in spec) == ("random" in spec):
        raise ld.fail(
            where, "expected {grid: {JOINT: VALUES, ...}} or {random: N, seed: S, within: ...}"
        )
    if "grid" in spec:
        if set(spec) != {"grid"} or not isinstance(spec["grid"], Mapping) or not spec["grid"]:
            raise ld.fail(where, "{grid: {JOINT: VALUES, ...}} takes joints and nothing else")
        axes: list[Axis] = []
        for joint, values in spec["grid"].items():
            if joint not in joints:
                raise ld.fail([*where, "grid", joint], f"unknown joint; the robot's are {joints}")
            vals = _values(ld, [*where, "grid", joint], values)
            axes.append(JointAxis(f"q0.{joint}", vals, joint_index=joints.index(joint)))
        return axes
    unknown = sorted(set(spec) - {"random", "seed", "within"})
    if unknown:
        raise ld.fail(where, f"unknown keys {unknown}; valid: random, seed, within")
    n, seed = spec["random"], spec.get("seed", 0)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ld.fail([*where, "random"], f"number of poses must be a whole number >= 1, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ld.fail([*where, "seed"], f"must be a whole number >= 0, got {seed!r}")
    bounds = [_limits(robot, j) for j in range(len(joints))]
    within = spec.get("within") or {}
    if not isinstance(within, Mapping):
        raise ld.fail([*where, "within"], "expected {JOINT: [lo, hi], ...}")
    for joint, pair in within.items():
        if joint not in joints:
            raise ld.fail([*where, "within", joint], f"unknown joint; the robot's are {joints}")
        vals = _values(ld, [*where, "within", joint], pair)
        j = joints.index(joint)
        lim = _limits(robot, j)
        if len(vals) != 2 or not (lim[0] <= vals[0] < vals[1] <= lim[1]):
            raise ld.fail(
                [*where, "within", joint],
                f"expected [lo, hi] with lo < hi inside the joint's range {list(lim)}, "
                f"got {pair!r}",
            )
        bounds[j] = (float(vals[0]), float(vals[1]))
    lower, upper = (tuple(float(b[i]) for b in bounds) for i in (0, 1))
    return [PoseAxis("pose", range(n), joints=tuple(joints), seed=seed, lower=lower, upper=upper)]


def _push_axis(ld: _Loader, spec: Any, scenario: Any) -> PushAxis:
    where: list[str | int] = ["axes", "push"]
    shell = scenario.psi_shell
    if isinstance(spec, Mapping) and "angles" in spec:
        unknown = sorted(set(spec) - {"angles", "shell"})
        if unknown:
            raise ld.fail(where, f"unknown keys {unknown}; valid: angles, shell")
        shell = spec.get("shell", shell)
        spec = spec["angles"]
        where = [*where, "angles"]
    driven = [i.shell for i in scenario.spec.inputs]
    if shell not in driven:
        raise ld.fail(["axes", "push", "shell"], f"shell {shell!r} has no input; driven: {driven}")
    vals = _values(ld, where, spec)
    if not all(isinstance(v, float | int) and not isinstance(v, bool) for v in vals):
        raise ld.fail(where, f"push angles must be numbers (degrees), got {vals!r}")
    return PushAxis("push_deg", tuple(float(v) for v in vals), driven.index(shell), shell)


def _variant_axis(ld: _Loader, key: str, spec: Any) -> VariantAxis:
    where: list[str | int] = ["axes", key]
    if not isinstance(spec, Mapping) or not spec:
        raise ld.fail(where, "expected {NAME: {dotted.path: value, ...}, ...}")
    names, sets = [], []
    for name, over in spec.items():
        if not isinstance(over, Mapping):
            raise ld.fail([*where, str(name)], "expected {dotted.path: value, ...}")
        names.append(str(name))
        sets.append(tuple((str(p), v) for p, v in over.items()))
    return VariantAxis(key, tuple(names), sets=tuple(sets))


def _path_axis(ld: _Loader, key: str, spec: Any) -> PathAxis:
    try:
        parts = parse_path(key)
    except OverrideError as exc:
        raise ld.fail(["axes", key], str(exc)) from None
    if parts[0] == "methods":
        raise ld.fail(
            ["axes", key],
            "a cell runs one method: vary its controller with controller.<field> and choose "
            "methods with the 'method' axis",
        )
    return PathAxis(key, _values(ld, ["axes", key], spec))


def _read_sweep_file(
    ld: _Loader, file: Path
) -> tuple[str, Mapping[str, Any], Mapping[str, Any], dict[str, Any]]:
    """The sweep's name, ``set`` and ``axes``, and the scenario file's mapping (shapes checked)."""
    data = load_yaml(file)
    if not isinstance(data, dict):
        raise ld.fail([], f"expected a mapping at the top level, got {type(data).__name__}")
    for key in data:
        if key not in TOP_KEYS:
            raise ld.fail([str(key)], f"unknown key; valid keys are {list(TOP_KEYS)}")
    for key in ("scenario", "axes"):
        if key not in data:
            raise ld.fail([key], "required field is missing")
    if not isinstance(data["scenario"], str):
        raise ld.fail(["scenario"], "expected the scenario file's path (relative to this file)")
    ld.scenario_file = (file.parent / data["scenario"]).resolve()
    if not ld.scenario_file.is_file():
        raise ld.fail(["scenario"], f"file not found: {ld.scenario_file}")
    name = data.get("name", file.stem)
    if not isinstance(name, str) or not name:
        raise ld.fail(["name"], f"expected a non-empty string, got {name!r}")
    fixed = data.get("set") or {}
    axes_spec = data["axes"] or {}
    if not isinstance(fixed, Mapping):
        raise ld.fail(["set"], "expected {dotted.path: value, ...}")
    if not isinstance(axes_spec, Mapping):
        raise ld.fail(["axes"], "expected {AXIS: VALUES, ...}")
    raw = load_yaml(ld.scenario_file)
    if not isinstance(raw, dict):
        raise ld.fail(["scenario"], f"{ld.scenario_file} is not a mapping of scenario fields")
    return name, fixed, axes_spec, raw


def _sweep_axes(
    ld: _Loader,
    axes_spec: Mapping[str, Any],
    methods: MethodAxis,
    base_map: Mapping[str, Any],
    scenario: Any,
) -> list[Axis]:
    """The axes in the file's order (``method`` innermost if not given), every value checked
    with the first method (:meth:`_Loader.check`); no two axes may write one column."""
    first = methods.choices[0]
    axes: list[Axis] = []
    for key, spec in axes_spec.items():
        key = str(key)
        if key == "method":
            axes.append(methods)
            continue
        if key == "pose":
            new = _pose_axes(ld, spec, scenario.robot)
        elif key == "push":
            new = [_push_axis(ld, spec, scenario)]
        elif key == "trajectory":
            new = [_variant_axis(ld, key, spec)]
        else:
            new = [_path_axis(ld, key, spec)]
        for axis in new:
            for k in values_to_check(axis):
                what = f"value {axis.values[k]!r}"
                ld.check(base_map, first, axis.overrides(k), ["axes", key], what)
                ld.progress(f"axes.{key}")
        axes.extend(new)
    if "method" not in axes_spec:
        axes.append(methods)  # innermost: every chunk mixes the methods' costs
    columns = [c for a in axes for c in a.columns(0)]
    dup = sorted({c for c in columns if columns.count(c) > 1})
    if dup:
        raise ld.fail(["axes"], f"two axes write the same column {dup}")
    return axes


def load_sweep(
    path: str | Path,
    *,
    max_ticks: int = MAX_TICKS,
    progress: Callable[[str], None] | None = None,
) -> SweepPlan:
    """Load and validate a sweep file (see the module docstring); cells of more than
    ``max_ticks`` control ticks are refused (as
    :func:`shellguide.scenarios.scenario.load_scenario`).
    ``progress`` receives a status line every few seconds while validation runs long.

    Raises
    ------
    ConfigError
        Naming the sweep file, the field (``axes.<key>``...) and what would be valid.
    """
    file = Path(path).resolve()
    ld = _Loader(file, max_ticks, progress)
    name, fixed, axes_spec, raw = _read_sweep_file(ld, file)
    methods = _methods(ld, axes_spec.get("method"), raw)
    first = methods.choices[0]
    for key in fixed:
        try:
            parse_path(str(key))
        except OverrideError as exc:
            raise ld.fail(["set", str(key)], str(exc)) from None
    # the file alone (its duration may be long: ``set`` can shorten it)
    ld.check(raw, first, [], ["scenario"], "the scenario file", max_ticks=sys.maxsize)
    base_map = apply_overrides(raw, {str(k): v for k, v in fixed.items()})
    scenario = ld.check(base_map, first, [], ["set"], "the fixed overrides")
    for choice in methods.choices[1:]:
        ld.check(base_map, choice, [], ["axes", "method"], f"method {choice.name!r}")

    axes = _sweep_axes(ld, axes_spec, methods, base_map, scenario)
    digest = hashlib.sha256()
    for f in (file, ld.scenario_file, scenario.robot_file):
        digest.update(Path(f).read_bytes())
    needed = [scenario.robot_file] + ([scenario.robot.urdf] if scenario.robot.urdf else [])
    files = tuple((str(f), hashlib.sha256(Path(f).read_bytes()).hexdigest()) for f in needed)
    return SweepPlan(
        name,
        str(file),
        str(ld.scenario_file),
        base_map,
        tuple(axes),
        digest.hexdigest(),
        files,
        max_ticks,
    )
