"""Per-tick CSV log of a live run, in ``shellguide run``'s time-series format.

The columns of ``timeseries_<method>.csv`` (docs/scenarios.md) come first, with the same names
and meanings, for every shell of the robot: ``t, q_*, qdot_*, psi_deg, link_speed,
[psi_deg_<shell>...], deflection_<shell>, rotation_<shell>, spring_force_<shell>,
clamps_<shell>, ..., reading_<shell>_<dof>, ..., n_active_limits, fallback, solve_time``
(``reading_*``: the reading the controller saw, NaN when stale). A live run has no known hand
motion, so ``psi_deg`` and ``link_speed`` are NaN, and no spring stiffness, so
``spring_force_*`` is NaN; ``clamps_<shell>`` is 1 when the controller clamped the reading to the
shell's range. The live columns follow (``qdot_measured_*``, ``state_seq``, ``state_age``,
``lateness``, ``compute_time``, ``braking``, ``flags``, ``singularity_scale_<shell>``), and the
two text columns stay last: ``solver`` (``brake:<reason>`` on braking ticks) and
``active_limits``.

Rows are written every ``flush_interval`` seconds, so that a process killed at any moment, even
by SIGKILL, leaves a file that ends with a whole row: each ``write`` system call stays within one
page of the file, and a row that would straddle a page boundary is preceded by blank lines up to
the boundary. (Linux checks for a fatal signal only between the pages of a write, so a write
within one page is all or nothing.) CSV readers skip blank lines (``csv.DictReader``,
``pandas.read_csv``, ``numpy.loadtxt``); rows longer than a page are written as they come.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from shellguide.control.result import StepResult
from shellguide.live.driver import DriverState
from shellguide.model.robot import Robot
from shellguide.sim.columns import CONTROLLER_COLUMNS, TEXT_COLUMNS, base_columns, joint_columns

__all__ = ["PAGE", "TickLog", "header", "log_tick"]

#: The file page size (the unit in which Linux writes, and checks for fatal signals).
PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def header(robot: Robot) -> list[str]:
    """The column names for ``robot`` (the schema of :mod:`shellguide.sim.columns`)."""
    joints = robot.joint_names
    shells = list(robot.shells)
    readings = {s: shell.dofs for s, shell in robot.shells.items()}
    cols = [*base_columns(joints, shells, shells, readings), *CONTROLLER_COLUMNS]
    cols += joint_columns("qdot_measured", joints)
    cols += ["state_seq", "state_age", "lateness", "compute_time", "braking", "flags"]
    cols += [f"singularity_scale_{s}" for s in shells]
    return [*cols, *TEXT_COLUMNS]


class TickLog:
    """Appends one row per tick; whole rows reach the file every ``flush_interval`` s.

    Parameters
    ----------
    path
        The CSV file (created or truncated).
    robot
        The robot (column names).
    flush_interval
        Seconds between writes.
    """

    def __init__(self, path: str | Path, robot: Robot, flush_interval: float) -> None:
        self._columns(path, robot, flush_interval)
        self._fd: int | None = os.open(
            self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0), 0o666
        )
        self._pending: list[str] = [",".join(self.columns) + "\n"]
        self._offset = 0
        self.flush(0.0)

    def _columns(self, path: str | Path, robot: Robot, flush_interval: float) -> None:
        self.path = Path(path)
        self.nq, self.nv = robot.nq, robot.nv
        self.columns = header(robot)
        self.n_numeric = len(self.columns) - 2
        self._fmt = ",".join(["%.9g"] * self.n_numeric) + ",%s,%s\n"
        self._shells = [
            (name, s.translation_index.tolist(), s.rotation_index.tolist(), s.n_dofs)
            for name, s in robot.shells.items()
        ]
        self._multi = len(self._shells) > 1
        self._nan_psi = (math.nan,) * (len(self._shells) if self._multi else 0)
        self.flush_interval = flush_interval
        self._last_flush = -math.inf
        self.rows = 0

    def row(
        self,
        t: float,
        q: tuple[float, ...] | list[float],
        qdot: list[float],
        readings: dict[str, tuple[float, ...] | None],
        clamped: set[str],
        n_active: int,
        fallback: bool,
        solve_time: float,
        qdot_measured: tuple[float, ...] | list[float],
        live: tuple[float, float, float, float, int, int],
        scales: list[float],
        solver: str,
        active_limits: str,
    ) -> None:
        """Queue one tick's row (formatted now; written at the next flush)."""
        values = self._values(t, q, qdot, readings, clamped, n_active, fallback, solve_time)
        values += [*qdot_measured, *live, *scales]
        self._emit(values, solver, active_limits)

    def _values(
        self,
        t: float,
        q: tuple[float, ...] | list[float],
        qdot: list[float],
        readings: dict[str, tuple[float, ...] | None],
        clamped: set[str],
        n_active: int,
        fallback: bool,
        solve_time: float,
    ) -> list[float]:
        """The numeric columns of ``shellguide run``'s time series for one tick."""
        values: list[float] = [t, *q, *qdot, math.nan, math.nan, *self._nan_psi]
        seen: list[float] = []
        for name, ti, ri, n in self._shells:
            r = readings.get(name)
            if r is None:
                values += [math.nan, math.nan, math.nan, 0.0]
                seen += [math.nan] * n
                continue
            lin = math.hypot(*[r[i] for i in ti]) if ti else 0.0
            rot = r[ri[0]] if ri else 0.0
            values += [lin, rot, math.nan, 1.0 if name in clamped else 0.0]
            seen += r
        values += seen
        values += [n_active, 1.0 if fallback else 0.0, solve_time]
        return values

    def _emit(self, values: list[float], solver: str, active_limits: str) -> None:
        self._pending.append(self._fmt % (*values, solver, active_limits))
        self.rows += 1

    def maybe_flush(self, now: float) -> None:
        """Write the queued rows if ``flush_interval`` has passed."""
        if now - self._last_flush >= self.flush_interval:
            self.flush(now)

    def flush(self, now: float) -> None:
        """Write every queued row, one ``write`` per file page (see the module docstring)."""
        if self._fd is None:
            return
        piece: list[bytes] = []
        size = 0
        room = PAGE - self._offset % PAGE
        for text in self._pending:
            row = text.encode()
            if size + len(row) > room and len(row) <= PAGE:
                # The row would straddle a page boundary: blank lines to the boundary instead.
                piece.append(b"\n" * (room - size))
                self._write(b"".join(piece))
                piece, size, room = [], 0, PAGE
            piece.append(row)
            size += len(row)
        if piece:
            self._write(b"".join(piece))
        self._pending.clear()
        self._last_flush = now

    def _write(self, data: bytes) -> None:
        assert self._fd is not None
        view = memoryview(data)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
        self._offset += len(data)

    def close(self) -> None:
        """Write what is queued and close the file (safe to call twice)."""
        if self._fd is None:
            return
        self.flush(math.inf)
        os.fsync(self._fd)
        os.close(self._fd)
        self._fd = None


def log_tick(
    log: TickLog,
    cmd: list[float],
    t: float,
    age: float,
    last: DriverState | None,
    readings: dict[str, tuple[float, ...] | None],
    result: StepResult | None,
    reason: str | None,
    live: tuple[float, float, int],
    scales: list[float],
) -> None:
    """Queue the live loop's row of one tick.

    ``t``: s since the first fresh state; ``age``: the state's age; ``live``: the tick's
    lateness and compute time (s) and the COMMAND flags; ``reason``: the braking reason.
    """
    nq, nv = log.nq, log.nv
    q = last.q.tolist() if last is not None else [math.nan] * nq
    measured = last.qdot.tolist() if last is not None else [math.nan] * nv
    seq = float(last.seq) if last is not None else math.nan
    clamped: set[str] = set()
    n_active, fallback, solve_time, solver, active = 0, False, 0.0, "", ""
    if result is not None and reason is None:
        info = result.info
        clamped = {str(f.subject) for f in info.flags if f.kind == "reading_clamped"}
        n_active, fallback, solve_time = len(info.active_limits), info.fallback, info.solve_time
        solver, active = info.solver, ";".join(info.active_limits)
    elif reason is not None:
        solver = f"brake:{reason}"
    lateness, compute, flags = live
    row = (seq, age, lateness, compute, 1 if reason else 0, flags)
    log.row(
        t, q, cmd, readings, clamped, n_active, fallback, solve_time,
        measured, row, scales, solver, active,
    )  # fmt: skip
