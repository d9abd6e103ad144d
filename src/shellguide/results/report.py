"""Results of a comparison on disk: time series (CSV), summary.json, metadata, PNG plots.

Layout of one scenario's directory::

    <out>/<scenario>/
        summary.json                 the table, keyed by method
        metadata.json                package versions, scenario hash, command, time
        timeseries_<method>.csv      one row per tick
        psi.png                      psi(t) of each driven shell per method (Figs. 5-7)
        joint_velocities.png         qdot_j(t) per method against +-limit
        joint_accelerations.png      commanded qddot_j(t) against +-limit
        deflection.png               each shell's deflection against p_max, clamps marked

(the figures also as ``.svg``/``.pdf`` with ``formats``, :mod:`shellguide.results.plots`)

The directory is built under a hidden staging name and swapped in at the end
(:func:`shellguide.core.io.staged_directory`), every file written atomically.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import io
import json
import math
import platform
import sys
from collections.abc import Callable, Mapping, Sequence
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any

import numpy as np

from shellguide.core.io import atomic_write_text, staged_directory
from shellguide.results.plots import PlotStyle, write_plots
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.columns import (
    CONTROLLER_COLUMNS,
    DISTANCE_COLUMNS,
    TEXT_COLUMNS,
    base_columns,
    reading_columns,
)
from shellguide.sim.result import RunResult

__all__ = [
    "TABLE_COLUMNS",
    "format_table",
    "metadata",
    "timeseries_csv",
    "write_results",
]

_PACKAGES = (
    "shellguide",
    "numpy",
    "pin",
    "daqp",
    "proxsuite",
    "qpsolvers",
    "pydantic",
    "matplotlib",
    "pyyaml",
    "tqdm",
)

#: (summary key, column header, format) of the printed table.
TABLE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("max_psi_deg", "max psi [deg]", "{:.2f}"),
    ("mean_psi_deg", "mean psi", "{:.2f}"),
    ("max_psi_first_stroke_deg", "max psi 1st stroke", "{:.2f}"),
    ("max_psi_moving_deg", "max psi moving", "{:.2f}"),
    ("max_psi_rotation_deg", "max psi rot", "{:.2f}"),
    ("mean_psi_by_shell_deg", "mean psi by shell", "by_shell"),
    ("mean_deflection_m", "mean defl [mm]", "mm"),
    ("max_deflection_m", "max defl [mm]", "mm"),
    ("share_at_range", "at range", "{:.1%}"),
    ("jitter_rad_s", "jitter [mrad/s]", "mrad"),
    ("limit_active_share", "limit ticks", "{:.1%}"),
    ("median_solve_time_us", "median solve [us]", "{:.1f}"),
)


def _fmt(value: Any, fmt: str) -> str:
    if fmt == "by_shell":
        if not isinstance(value, Mapping) or not value:
            return "n/a"
        return " ".join(f"{k}:{_fmt(v, '{:.1f}')}" for k, v in value.items())
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if fmt == "mrad":
        return f"{1000.0 * float(value):.2f}"
    if fmt == "mm":
        return f"{1000.0 * float(value):.1f}"
    return fmt.format(value)


def format_table(
    scenario: str,
    summaries: Mapping[str, Mapping[str, Any]],
    columns: Sequence[tuple[str, str, str]] = TABLE_COLUMNS,
    title: str = "",
) -> str:
    """A plain-text table of the comparison (one row per method) of ``columns``."""
    headers = ["method", *[h for _, h, _ in columns]]
    rows = [[name, *[_fmt(s.get(k), f) for k, _, f in columns]] for name, s in summaries.items()]
    widths = [max(len(r[i]) for r in [headers, *rows]) for i in range(len(headers))]
    line = "  ".join("-" * w for w in widths)
    head = "  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True))
    out = [f"scenario {scenario}{title}", head, line]
    for r in rows:
        cells = zip(r, widths, strict=True)
        out.append("  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(cells)))
    return "\n".join(out)


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = None
    return out


def file_hashes(scenario: Scenario) -> dict[str, str]:
    """SHA-256 of each input file by path: the scenario, the robot file, its URDF, recordings.

    ``scenario_sha256`` is one hash over all of them (and the ``--set`` overrides); these say
    which file changed.
    """
    files = [scenario.file, scenario.robot_file]
    if scenario.robot.urdf is not None:
        files.append(Path(scenario.robot.urdf))
    files += [scenario.file.parent / str(scenario.spec.inputs[i].file) for i in scenario.recordings]
    out: dict[str, str] = {}
    for f in files:
        try:
            out[str(Path(f).resolve())] = hashlib.sha256(Path(f).read_bytes()).hexdigest()
        except OSError:  # moved since it was loaded: the combined hash still holds
            continue
    return out


def metadata(
    scenario: Scenario, command: Sequence[str] | None = None, warnings: Sequence[str] = ()
) -> dict[str, Any]:
    """Provenance of a run: versions, scenario and robot files with their hash, command, time,
    and the warnings the command printed about the scenario (``warnings``: e.g. a push along a
    shell's unsensed axis, :func:`shellguide.frames.unsensed_pushes`)."""
    return {
        "scenario": scenario.name,
        "scenario_file": str(scenario.file.resolve()),
        "robot_file": str(scenario.robot_file),
        "scenario_sha256": scenario.sha256,
        "file_sha256": file_hashes(scenario),
        "dt": scenario.spec.dt,
        "duration": scenario.spec.duration,
        "ticks": scenario.n_ticks,
        "methods": {m: scenario.configs[m].solver for m in scenario.methods},
        "command": list(sys.argv if command is None else command),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "versions": _versions(),
        "warnings": list(warnings),
    }


def timeseries_csv(scenario: Scenario, result: RunResult) -> str:
    """One row per tick, in the schema of :mod:`shellguide.sim.columns`.

    Per driven shell, ``reading_<shell>_<dof>`` are the reading the controller saw (shell
    frame, the shell's DOF order; a physics run lists every shell's among its own columns,
    ``result.extra``). The last two columns are text: the solver that produced the command and
    the active bounds (``joint2:acceleration_upper;...``, empty when none).
    """
    robot = scenario.robot
    readings = {
        s: robot.shell(s).dofs
        for s in result.readings
        if not set(reading_columns(s, robot.shell(s).dofs)) & set(result.extra)
    }
    psi_shells = list(result.psi_by_shell)
    names = base_columns(robot.joint_names, psi_shells, list(result.deflection), readings)
    values: list[np.ndarray[Any, Any]] = [result.t, *result.q.T, *result.qdot.T]
    values += [np.degrees(result.psi), result.speed]
    if len(psi_shells) > 1:
        values += [np.degrees(v) for v in result.psi_by_shell.values()]
    for s in result.deflection:
        values += [result.deflection[s], result.rotation[s]]
        values += [result.spring_force[s], result.clamps[s]]
    for s in readings:
        values += list(result.readings[s].T)
    if result.min_distance is not None and result.collision_active is not None:
        names += DISTANCE_COLUMNS
        values += [result.min_distance, result.collision_active.astype(int)]
    names += [*result.extra, *CONTROLLER_COLUMNS]
    values += [*result.extra.values(), result.n_active_limits, result.fallback.astype(int)]
    values.append(result.solve_time)
    buf = io.StringIO()
    data = np.column_stack([np.asarray(c, dtype=np.float64) for c in values])
    np.savetxt(buf, data, delimiter=",", fmt="%.9g")
    numeric = buf.getvalue().splitlines()
    header = ",".join([*names, *TEXT_COLUMNS])
    rows = [
        f"{line},{solver},{limits}"
        for line, solver, limits in zip(numeric, result.solver, result.active_limits, strict=True)
    ]
    return "\n".join([header, *rows]) + "\n"


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_results(
    out_dir: str | Path,
    scenario: Scenario,
    results: Mapping[str, RunResult],
    *,
    plots: bool = True,
    command: Sequence[str] | None = None,
    extra_files: Callable[[Path], None] | None = None,
    formats: Sequence[str] = ("png",),
    style: PlotStyle | None = None,
    warnings: Sequence[str] = (),
) -> Path:
    """Write one scenario's results under ``out_dir/<scenario name>`` (all or nothing).

    ``extra_files(stage)`` may add files to the staged directory (the physics simulation's
    force plots and pictures). ``formats`` and ``style``: the figures' file formats and size
    (:mod:`shellguide.results.plots`); ``warnings`` are kept in metadata.json. Returns the
    scenario's result directory.
    """
    final = Path(out_dir) / scenario.name
    summaries = {name: r.summary for name, r in results.items()}
    with staged_directory(final) as stage:
        for name, r in results.items():
            atomic_write_text(stage / f"timeseries_{name}.csv", timeseries_csv(scenario, r))
        if plots:
            write_plots(stage, scenario, results, formats, style)
        if extra_files is not None:
            extra_files(stage)
        atomic_write_text(
            stage / "metadata.json",
            json.dumps(metadata(scenario, command, warnings), indent=2, default=_json_default),
        )
        atomic_write_text(
            stage / "summary.json",
            json.dumps(summaries, indent=2, default=_json_default, allow_nan=False),
        )
    return final
