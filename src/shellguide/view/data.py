"""A result directory read back for replay: robot, methods, per-tick time series.

The directory is the one :func:`shellguide.results.report.write_results` writes for one scenario
(``summary.json``, ``metadata.json``, ``timeseries_<method>.csv``). Nothing here writes.

Every problem is a :class:`ViewError` whose message is one line naming the file (and the
field or column) and what would be valid.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.geometry.model import CollisionModel
from shellguide.model.robot import Robot
from shellguide.sim.clearance import config_collision
from shellguide.sim.columns import (
    DISTANCE_COLUMNS,
    PSI_PREFIX,
    TEXT_COLUMNS,
    joint_columns,
    reading_columns,
)
from shellguide.view.view_errors import ViewError

__all__ = [
    "Replay",
    "RunData",
    "ViewError",
    "find_result_dir",
    "load_live_replay",
    "load_replay",
    "replay_collision",
]

Array = NDArray[np.float64]


@dataclass
class RunData:
    """One method's time series, as the result directory holds it.

    Attributes
    ----------
    method, label
        Method name (``timeseries_<method>.csv``) and its label from ``summary.json``.
    t
        Tick times (s), shape (N,).
    q, qdot
        Configuration at the start of each tick (N x nq) and the command (N x nv).
    psi_deg
        psi (deg) of the scenario's psi shell; NaN where undefined.
    psi_by_shell
        psi (deg) per driven shell (only the psi shell when a single shell is driven).
    readings
        Per driven shell, the reading the controller saw (N x the shell's DOFs); empty for
        directories written before these columns existed.
    min_distance
        The smallest distance over the checked collision pairs (m, ``inf`` without pairs);
        ``None`` when the run checked no collision geometry (no ``min_distance_m`` column).
    """

    method: str
    label: str
    t: Array
    q: Array
    qdot: Array
    psi_deg: Array
    psi_by_shell: dict[str, Array] = field(default_factory=dict)
    readings: dict[str, Array] = field(default_factory=dict)
    min_distance: Array | None = None

    @property
    def n_ticks(self) -> int:
        """Number of ticks."""
        return int(self.t.shape[0])

    def index(self, time: float) -> int:
        """Tick whose time is nearest ``time`` (clamped to the run)."""
        k = int(np.searchsorted(self.t, time))
        if k <= 0:
            return 0
        if k >= self.n_ticks:
            return self.n_ticks - 1
        return k if self.t[k] - time < time - self.t[k - 1] else k - 1


@dataclass
class Replay:
    """Everything a replay shows: the robot, the runs by method, the scenario's facts, and
    per method with collision geometry its model (:func:`replay_collision`)."""

    directory: Path
    scenario: str
    robot: Robot
    runs: dict[str, RunData]
    dt: float
    duration: float
    psi_shell: str | None
    driven: tuple[str, ...]
    collision: dict[str, CollisionModel] = field(default_factory=dict)


def find_result_dir(path: Path) -> Path:
    """The scenario directory ``path`` names: itself, or its only scenario subdirectory."""
    if not path.exists():
        raise ViewError(f"{path}: no such directory (give a result directory of run/compare)")
    if not path.is_dir():
        raise ViewError(f"{path}: not a directory (give a result directory of run/compare)")
    if (path / "summary.json").is_file():
        return path
    subs = sorted(p for p in path.iterdir() if (p / "summary.json").is_file())
    if len(subs) == 1:
        return subs[0]
    if subs:
        names = [p.name for p in subs]
        raise ViewError(f"{path}: holds several scenario results {names}; pass one of them")
    raise ViewError(
        f"{path}: not a result directory (no summary.json); give the --out directory of "
        "'shellguide run' or 'compare', or one scenario directory inside it"
    )


def _read_json(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ViewError(f"{path}: missing (the result directory is incomplete)")
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ViewError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise ViewError(f"{path}: nested too deeply to be a shellguide result file") from None
    if not isinstance(data, dict):
        raise ViewError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def _robot_path(meta: dict[str, Any], meta_file: Path, override: Path | None) -> Path:
    if override is not None:
        if not override.is_file():
            raise ViewError(f"--robot {override}: no such file")
        return override
    raw = meta.get("robot_file")
    if not isinstance(raw, str) or not raw:
        raise ViewError(f"{meta_file}: field robot_file missing; pass --robot ROBOT.yaml")
    candidates = [Path(raw)]
    scenario_file = meta.get("scenario_file")
    if isinstance(scenario_file, str) and not Path(raw).is_absolute():
        candidates.append(Path(scenario_file).parent / raw)
    for c in candidates:
        if c.is_file():
            return c
    raise ViewError(f"{meta_file}: robot_file {raw!r} not found; pass --robot ROBOT.yaml")


def _read_csv(path: Path, robot: Robot, label: str) -> RunData:
    if not path.is_file():
        raise ViewError(f"{path}: missing (summary.json lists method {path.stem[11:]!r})")
    try:
        with path.open() as fh:
            header = fh.readline().strip().split(",")
        numeric = header[: len(header) - len(TEXT_COLUMNS)]
        cols = {name: i for i, name in enumerate(numeric)}
        table = np.loadtxt(
            path, delimiter=",", skiprows=1, usecols=range(len(numeric)), ndmin=2, dtype=float
        )
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise ViewError(f"{path}: not a shellguide time series ({exc})") from None
    if table.shape[0] == 0:
        raise ViewError(f"{path}: no rows")

    def column(name: str) -> Array:
        if name not in cols:
            raise ViewError(
                f"{path}: column {name!r} missing; the robot ({robot.name}) has joints "
                f"{list(robot.joint_names)}: is this the robot the run used? (see --robot)"
            )
        return np.ascontiguousarray(table[:, cols[name]])

    q = np.column_stack([column(c) for c in joint_columns("q", robot.joint_names)])
    qdot = np.column_stack([column(c) for c in joint_columns("qdot", robot.joint_names)])
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qdot))):
        raise ViewError(f"{path}: q or qdot has non-finite values")
    t = column("t")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0) or t[0] < 0:
        raise ViewError(
            f"{path}: column 't' must be finite, non-negative and non-decreasing (tick times, s)"
        )
    psi_by_shell = {n[len(PSI_PREFIX) :]: column(n) for n in numeric if n.startswith(PSI_PREFIX)}
    readings: dict[str, Array] = {}
    for name, shell in robot.shells.items():
        keys = reading_columns(name, shell.dofs)
        if all(k in cols for k in keys):
            readings[name] = np.column_stack([column(k) for k in keys])
            if not np.all(np.isfinite(readings[name])):
                raise ViewError(f"{path}: reading columns of shell {name!r} have non-finite values")
    if any(np.any(np.isinf(v)) for v in (column("psi_deg"), *psi_by_shell.values())):
        raise ViewError(f"{path}: a psi column is infinite (psi is 0..180 deg, or empty)")
    method = path.stem[len("timeseries_") :]
    distance = column(DISTANCE_COLUMNS[0]) if DISTANCE_COLUMNS[0] in cols else None
    if distance is not None and np.any(np.isnan(distance)):
        raise ViewError(f"{path}: column {DISTANCE_COLUMNS[0]!r} has NaN values (m, or inf)")
    psi = column("psi_deg")
    return RunData(method, label, t, q, qdot, psi, psi_by_shell, readings, distance)


def load_replay(path: str | Path, robot_file: str | Path | None = None) -> Replay:
    """Read a result directory (or a ``--out`` directory with one scenario) for replay.

    Parameters
    ----------
    path
        Directory written by ``shellguide run``/``compare``/``reproduce``.
    robot_file
        Robot file to draw, instead of the one ``metadata.json`` names.

    Raises
    ------
    ViewError
        One line naming the file and what is missing or wrong.
    """
    if Path(path).suffix == ".mcap":  # a live log (docs/live.md, "The MCAP log")
        return load_live_replay(Path(path), None if robot_file is None else Path(robot_file))
    directory = find_result_dir(Path(path))
    meta_file = directory / "metadata.json"
    meta = _read_json(meta_file)
    summary = _read_json(directory / "summary.json")
    if not summary:
        raise ViewError(f"{directory / 'summary.json'}: lists no method")
    robot_path = _robot_path(meta, meta_file, None if robot_file is None else Path(robot_file))
    try:
        robot = sg.load_robot(robot_path)
    except ConfigError as exc:
        first = str(exc).splitlines()[0]
        raise ViewError(f"{robot_path}: not a valid robot file ({first})") from None
    runs: dict[str, RunData] = {}
    for method, row in summary.items():
        label = row.get("label", method) if isinstance(row, dict) else method
        runs[method] = _read_csv(directory / f"timeseries_{method}.csv", robot, str(label))
    first_run = next(iter(runs.values()))
    dt = meta.get("dt")
    if not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0:
        dt = float(first_run.t[1] - first_run.t[0]) if first_run.n_ticks > 1 else 1e-3
    duration = max(float(r.t[-1]) for r in runs.values())
    rows = [r for r in summary.values() if isinstance(r, dict)]
    psi_shell = next((str(r["psi_shell"]) for r in rows if r.get("psi_shell")), None)
    driven = tuple(sorted({s for r in runs.values() for s in r.readings}))
    return Replay(
        directory,
        str(meta.get("scenario", directory.name)),
        robot,
        runs,
        float(dt),
        duration,
        psi_shell,
        driven,
        replay_collision(meta, robot, list(runs)),
    )


def replay_collision(
    meta: dict[str, Any], robot: Robot, methods: list[str]
) -> dict[str, CollisionModel]:
    """Per method, the collision model of the run (on the drawn ``robot``): the robot
    file's geometry plus the method's obstacles in the scenario file ``metadata.json`` names
    (as it is now; when it is gone or no longer loads, the robot file's geometry only)."""
    from shellguide.scenarios.scenario import load_scenario

    configs: dict[str, Any] = {}
    raw = meta.get("scenario_file")
    file = Path(raw) if isinstance(raw, str) and raw else None
    if file is not None and file.is_file():
        try:
            scenario = load_scenario(file)
            configs = {m: scenario.method(m) for m in methods if m in scenario.methods}
        except (ConfigError, OSError, ValueError):
            configs = {}
    out: dict[str, CollisionModel] = {}
    for m in methods:
        model = config_collision(robot, configs.get(m), file)
        if model is not None:
            out[m] = model
    return out


def load_live_replay(path: Path, robot_file: Path | None) -> Replay:
    """A :class:`~shellguide.view.data.Replay` of a live MCAP log (``view run.mcap``)."""
    import shellguide as sg
    from shellguide.live.mcaplog import TOPIC, read_ticks

    meta, rows = read_ticks(path)
    if not rows:
        raise ViewError(f"{path}: no tick messages on {TOPIC} (not a shellguide live log?)")
    robot_path = robot_file or (Path(meta["robot"]) if meta.get("robot") else None)
    if robot_path is None:
        raise ViewError(f"{path}: names no robot file; give --robot")
    robot = sg.load_robot(robot_path)

    def column(name: str) -> np.ndarray:
        return np.array([np.nan if r.get(name) is None else r[name] for r in rows], dtype=float)

    t = column("t")
    q = np.column_stack([column(f"q_{j}") for j in robot.joint_names])
    qdot = np.column_stack([column(f"qdot_{j}") for j in robot.joint_names])
    keep = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(qdot), axis=1) & np.isfinite(t)
    if not keep.any():
        raise ViewError(f"{path}: no tick with a finite q and command")
    readings = {
        name: np.column_stack([column(f"reading_{name}_{d}") for d in shell.dofs])[keep]
        for name, shell in robot.shells.items()
    }
    run = RunData(
        "live", "live", t[keep], q[keep], qdot[keep], column("psi_deg")[keep], {}, readings
    )
    dt = 1.0 / float(meta.get("rate_hz", "1000"))
    return Replay(
        path,
        f"live log {path.name}",
        robot,
        {"live": run},
        dt,
        float(run.t[-1]),
        None,
        tuple(robot.shells),
    )
