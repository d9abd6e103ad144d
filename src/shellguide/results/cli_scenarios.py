"""The command line's scenario handling: ``--set`` overrides, ``validate``, the default
``--out`` and ``--format`` (:mod:`shellguide.cli` wires them into the subcommands)."""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from shellguide.core.errors import ConfigError, error_lines

if TYPE_CHECKING:
    from shellguide.scenarios.scenario import Scenario

__all__ = [
    "DEFAULT_OUT",
    "UsageError",
    "formats_argument",
    "load_with_overrides",
    "prepare_default_out",
    "validate_files",
]

#: Where results go without ``--out``.
DEFAULT_OUT = Path("results")


class UsageError(Exception):
    """A bad command-line argument (exit status 2)."""


def formats_argument(text: str) -> tuple[str, ...]:
    """``--format``: ``png,svg,pdf`` (an argparse type: a bad list is exit 2)."""
    from shellguide.results.plots import parse_formats

    try:
        return parse_formats(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def load_with_overrides(
    path: Path, assignments: Sequence[str], max_ticks: int | None = None
) -> Scenario:
    """A scenario file with the ``--set`` overrides applied before validation."""
    from shellguide.core.guards import MAX_TICKS
    from shellguide.model.robot_file import load_yaml
    from shellguide.scenarios.overrides import OverrideError, apply_overrides, parse_assignment
    from shellguide.scenarios.scenario import load_scenario, scenario_from_mapping

    limit = MAX_TICKS if max_ticks is None else max_ticks
    if not assignments:
        return load_scenario(path, max_ticks=limit)
    try:
        pairs = [parse_assignment(a) for a in assignments]
    except OverrideError as exc:
        raise UsageError(f"--set {exc}") from None
    data = load_yaml(path)
    if not isinstance(data, dict):
        return load_scenario(path, max_ticks=limit)  # the loader's message for a non-mapping
    try:
        changed = apply_overrides(data, pairs)
    except OverrideError as exc:
        raise UsageError(f"--set {exc}") from None
    source = path.read_bytes() + repr(pairs).encode()
    try:
        return scenario_from_mapping(changed, path, source=source, max_ticks=limit)
    except ConfigError as exc:
        raise _blame_overrides(exc, assignments) from None


def _blame_overrides(exc: ConfigError, assignments: Sequence[str]) -> ConfigError:
    """The same problems, each one at or below a ``--set`` path saying so: the value that is
    wrong is on the command line, not in the file."""
    from shellguide.scenarios.overrides import parse_path

    paths = [(tuple(parse_path(a.partition("=")[0])), a) for a in assignments]
    problems = []
    for loc, msg in exc.locations:
        given = [a for p, a in paths if tuple(loc[: len(p)]) == p]
        problems.append((loc, f"{msg} (from --set {given[-1]})" if given else msg))
    return ConfigError(exc.file, problems)


def prepare_default_out(out: Path, names: Sequence[str], force: bool) -> None:
    """``results/``: shared by every scenario, so only each scenario's own directory counts."""
    from shellguide.core.io import is_nonempty_dir

    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: exists and is not a directory; pass --out DIR")
    taken = [str(out / n) for n in names if is_nonempty_dir(out / n)]
    if taken and not force:
        raise UsageError(
            f"{taken[0]}: previous results are there; pass --force to replace them "
            "(or --out DIR for another place)"
        )
    out.mkdir(parents=True, exist_ok=True)


def validate_files(files: Sequence[Path], overrides: Sequence[str], *, debug: bool) -> int:
    """``shellguide validate``: check every file (scenario or robot file, told apart by their
    keys); exit status 2 if any is invalid, each problem reported as the runs would."""
    from shellguide.model.loading import load_robot
    from shellguide.model.robot_file import load_yaml

    bad = 0
    for path in files:
        try:
            data = load_yaml(path)
            if isinstance(data, dict) and ("dh" in data or "urdf" in data):
                robot = load_robot(path)
                shells = list(robot.shells)
                mimics = [
                    f"{m.name} = {m.multiplier:g} * {m.driver} + {m.offset:g}" for m in robot.mimics
                ]
                also = f", mimic joints {mimics}" if mimics else ""
                print(f"ok: {path}: robot {robot.name!r}, {robot.nv} joints{also}, shells {shells}")
            else:
                s = load_with_overrides(path, overrides)
                print(f"ok: {path}: scenario {s.name!r}, {s.n_ticks} ticks, methods {s.methods}")
        except (ConfigError, UsageError) as exc:
            if debug:
                raise
            bad += 1
            print(error_lines(exc), file=sys.stderr)  # as run and compare print it
    return 2 if bad else 0


_NUMBER = re.compile(r"^[0-9eE+\-*/(). pi]+$")


def parse_joint_values(text: str, nq: int, option: str) -> list[float]:
    """``'0 pi 0 pi/2 0'`` (spaces or commas) to ``nq`` finite floats (rad or m); a
    ``ValueError`` naming ``option`` otherwise (``view --q0``, ``frames --q``)."""
    from shellguide.model.robot_file import parse_number

    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    values: list[float] = []
    for p in parts:
        try:
            v = float(parse_number(p)) if _NUMBER.match(p) else float("nan")
        except (TypeError, ValueError):
            v = float("nan")
        if not math.isfinite(v):
            raise ValueError(f"{option}: {p!r} is not a finite number or pi expression (e.g. pi/2)")
        values.append(v)
    if len(values) != nq:
        raise ValueError(f"{option}: the robot has {nq} joints, got {len(values)} values")
    return values
