"""Figures of a comparison, sized for a two-column paper (and readable on a screen).

One figure per question, each written in every requested format (``png``, ``svg``, ``pdf``):

* ``psi``: psi(t) of every driven shell (one panel each, like the paper's Figs. 5-7), the
  hand's reversal instants (dotted vertical lines) and the stretches where psi is undefined
  (grey: the hand does not move the shell or, lighter, the link point is too slow for a
  method);
* ``joint_velocities``: qdot_j(t) against +-v_max (rad/s, m/s for prismatic joints), the
  axis scaled to the data (a limit far above it drawn off scale, its value noted);
* ``joint_accelerations``: (qdot_k - qdot_{k-1}) / dt against +-a_max, the limit that binds
  most of the time on the paper's trajectory 3;
* ``deflection``: per driven shell, the deflection |p| (mm) against the range p_max, with the
  ticks where the mechanism clamps marked.

Joints that never move are not drawn; the caption under the panels names them, the scenario
and the robot. Every method has its own colour (:mod:`shellguide.core.style`, the same in the
viewer and the atlas), line style and marker (markers every few ticks), so curves
that coincide stay distinguishable in print; the legend sits above the panels, outside the
data. :class:`PlotStyle` holds the size (3.5 in column or 7.16 in page width) and the dpi.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from shellguide.core.style import figure_legend, method_styles
from shellguide.results.figure import (
    FORMATS,
    PlotStyle,
    parse_formats,
    save_figure,
    start_figure,
)

if TYPE_CHECKING:
    from shellguide.model.robot import Robot
    from shellguide.scenarios.scenario import Scenario
    from shellguide.sim.runner import RunResult

__all__ = ["FORMATS", "PlotStyle", "parse_formats", "reversal_times", "write_plots"]


def reversal_times(t: NDArray[np.float64], move: NDArray[np.float64]) -> list[float]:
    """Times where the hand's motion reverses: consecutive moves pointing apart.

    ``move`` is the hand's world move each tick (N x 3, :attr:`RunResult.hand_move`); ticks
    without a move are skipped, so a reversal across a pause is still found.
    """
    moving = np.flatnonzero(np.linalg.norm(move, axis=1) > 0)
    if moving.size < 2:
        return []
    a, b = move[moving[:-1]], move[moving[1:]]
    flips = np.einsum("ij,ij->i", a, b) < 0
    return [float(t[k]) for k in moving[1:][flips]]


def _spans(mask: NDArray[np.bool_], t: NDArray[np.float64], dt: float) -> list[tuple[float, float]]:
    """Time intervals where ``mask`` holds (tick k covers ``(t_k - dt, t_k]``)."""
    if not mask.any():
        return []
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t[s] - dt), float(t[e])) for s, e in zip(starts, ends, strict=True)]


def _curves(
    ax: Any,
    results: Mapping[str, RunResult],
    series: Sequence[NDArray[np.float64]],
    style: PlotStyle,
) -> None:
    """One curve per method (``series`` in the order of ``results``)."""
    styles = method_styles(list(results))
    for i, (name, r, y) in enumerate(zip(results, results.values(), series, strict=True)):
        colour, line, marker = styles[name]
        every = max(1, len(y) // style.markers)
        ax.plot(
            r.t,
            y,
            color=colour,
            ls=line,
            marker=marker,
            markevery=(every * i // max(1, len(results)), every),  # staggered markers
            mfc="none",
            label=str(r.summary.get("label", r.method)),
        )


def _caption(scenario: Scenario, idle: Sequence[str] = ()) -> str:
    """The figure's scenario and robot, and the joints left out because they never move."""
    text = f"scenario {scenario.name}, robot {scenario.robot.name}"
    if idle:
        text += f"\nnot drawn (qdot = 0 throughout): {', '.join(idle)}"
    return text


def _unit(robot: Robot, j: int) -> str:
    """``m`` for a prismatic joint, ``rad`` otherwise."""
    kind = robot.model.joints[j + 1].shortname()
    return "m" if kind.startswith("JointModelP") else "rad"


def _marks(ax: Any, t: NDArray[np.float64], reversals: Sequence[float]) -> None:
    for k, tr in enumerate(reversals):
        ax.axvline(tr, color="0.35", ls=":", lw=0.6, label="hand reverses" if k == 0 else None)


def plot_psi(
    scenario: Scenario, results: Mapping[str, RunResult], base: Path, style: PlotStyle,
    formats: Sequence[str],
) -> list[Path]:  # fmt: skip
    """psi(t) per driven shell, reversals and undefined stretches marked."""
    first = next(iter(results.values()))
    shells = list(first.psi_by_shell) or [scenario.psi_shell]
    fig, axes = start_figure(style, len(shells))
    dt = float(scenario.spec.dt)
    for ax, shell in zip(axes, shells, strict=True):
        move = first.hand_move_by_shell.get(shell, first.hand_move)
        reversals = reversal_times(first.t, move) if move.size else []
        psis = [np.degrees(r.psi_by_shell.get(shell, r.psi)) for r in results.values()]
        undefined = np.array([np.isnan(p) for p in psis])
        every = np.asarray(undefined.all(axis=0), dtype=bool)
        some = np.asarray(undefined.any(axis=0), dtype=bool) & ~every
        for k, (a, b) in enumerate(_spans(every, first.t, dt)):
            ax.axvspan(
                a, b, color="0.85", lw=0, label="psi undefined (all methods)" if k == 0 else None
            )
        for k, (a, b) in enumerate(_spans(some, first.t, dt)):
            ax.axvspan(
                a, b, color="0.94", lw=0, label="psi undefined (some methods)" if k == 0 else None
            )
        _curves(ax, results, psis, style)
        _marks(ax, first.t, reversals)
        ax.set_ylabel(f"$\\psi$ {shell} [deg]")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[-1].set_xlim(0.0, float(scenario.spec.duration))
    figure_legend(fig, axes, style, _caption(scenario))
    return save_figure(fig, base, formats, style)


def _moving_joints(robot: Robot, results: Mapping[str, RunResult]) -> list[int]:
    peak = np.max([np.max(np.abs(r.qdot), axis=0) for r in results.values()], axis=0)
    return [int(j) for j in np.flatnonzero(peak > 1e-9)] or [0]


def _idle(robot: Robot, joints: Sequence[int]) -> list[str]:
    return [n for j, n in enumerate(robot.joint_names) if j not in joints]


def _limit_lines(ax: Any, series: Sequence[NDArray[np.float64]], lim: float, unit: str) -> None:
    """+-``lim`` as dashed lines, the axis scaled to the data (and to a limit it comes near).

    A limit beyond 1.5x the data's peak is off the axis: a note in the panel gives its value.
    """
    peak = max((float(np.max(np.abs(y))) for y in series if y.size), default=0.0)
    shown = peak >= lim / 1.5 or peak == 0.0
    for sign in (1, -1):
        ax.axhline(sign * lim, color="k", ls="--", lw=0.6, label="limit" if sign > 0 else None)
    span = 1.15 * lim if shown else 1.15 * peak
    ax.set_ylim(-span, span)
    if not shown:
        note = f"limit $\\pm${lim:.3g} {unit}: off scale"
        ax.text(0.995, 0.96, note, transform=ax.transAxes, ha="right", va="top", color="0.3")


def plot_velocities(
    scenario: Scenario, results: Mapping[str, RunResult], base: Path, style: PlotStyle,
    formats: Sequence[str],
) -> list[Path]:  # fmt: skip
    """qdot_j(t) of the joints that move, against their limits (dashed)."""
    robot = scenario.robot
    joints = _moving_joints(robot, results)
    fig, axes = start_figure(style, len(joints))
    for ax, j in zip(axes, joints, strict=True):
        series = [r.qdot[:, j] for r in results.values()]
        _curves(ax, results, series, style)
        _limit_lines(ax, series, float(robot.velocity_limit[j]), f"{_unit(robot, j)}/s")
        ax.set_ylabel(f"{robot.joint_names[j]}\n[{_unit(robot, j)}/s]")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[-1].set_xlim(0.0, float(scenario.spec.duration))
    figure_legend(fig, axes, style, _caption(scenario, _idle(robot, joints)))
    return save_figure(fig, base, formats, style)


def accelerations(result: RunResult, dt: float) -> NDArray[np.float64]:
    """Commanded joint accelerations ``(qdot_k - qdot_{k-1}) / dt`` (the robot starts at rest)."""
    qdot = result.qdot
    return np.diff(np.vstack([np.zeros((1, qdot.shape[1])), qdot]), axis=0) / dt


def plot_accelerations(
    scenario: Scenario, results: Mapping[str, RunResult], base: Path, style: PlotStyle,
    formats: Sequence[str],
) -> list[Path]:  # fmt: skip
    """Commanded accelerations of the joints that move, against +-a_max (dashed)."""
    robot = scenario.robot
    dt = float(scenario.spec.dt)
    joints = _moving_joints(robot, results)
    fig, axes = start_figure(style, len(joints))
    acc = {name: accelerations(r, dt) for name, r in results.items()}
    for ax, j in zip(axes, joints, strict=True):
        _curves(ax, results, [a[:, j] for a in acc.values()], style)
        lim = float(robot.acceleration_limit[j])
        for sign in (1, -1):
            ax.axhline(sign * lim, color="k", ls="--", lw=0.6, label="limit" if sign > 0 else None)
        ax.set_ylim(-1.25 * lim, 1.25 * lim)
        ax.set_ylabel(f"{robot.joint_names[j]}\n[{_unit(robot, j)}/s$^2$]")
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[-1].set_xlim(0.0, float(scenario.spec.duration))
    figure_legend(fig, axes, style, _caption(scenario, _idle(robot, joints)))
    return save_figure(fig, base, formats, style)


def plot_deflection(
    scenario: Scenario, results: Mapping[str, RunResult], base: Path, style: PlotStyle,
    formats: Sequence[str],
) -> list[Path]:  # fmt: skip
    """Per driven shell: deflection |p| (mm) against p_max, clamp ticks marked (x)."""
    first = next(iter(results.values()))
    shells = list(first.deflection)
    fig, axes = start_figure(style, len(shells))
    for ax, shell in zip(axes, shells, strict=True):
        _curves(ax, results, [1000.0 * r.deflection[shell] for r in results.values()], style)
        p_max = 1000.0 * scenario.robot.shell(shell).range_translation
        ax.axhline(p_max, color="k", ls="--", lw=0.6, label="range $p_{max}$")
        dt = float(scenario.spec.dt)
        styles = method_styles(list(results))
        for i, (name, r) in enumerate(results.items()):  # one strip per method above p_max
            spans = [(a, b - a) for a, b in _spans(r.clamps[shell] > 0, r.t, dt)]
            if spans:
                colour = styles[name][0]
                y = (p_max * (1.03 + 0.035 * i), p_max * 0.025)
                label = "clamped at $p_{max}$ (strip per method)" if i == 0 else None
                ax.broken_barh(spans, y, color=colour, lw=0, label=label)
        ax.set_ylabel(f"{shell} |p| [mm]")
        ax.set_ylim(0.0, p_max * (1.1 + 0.03 * len(results)))
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[-1].set_xlim(0.0, float(scenario.spec.duration))
    figure_legend(fig, axes, style, _caption(scenario))
    return save_figure(fig, base, formats, style)


#: The figures :func:`write_plots` writes, by file stem.
PLOTS = {
    "psi": plot_psi,
    "joint_velocities": plot_velocities,
    "joint_accelerations": plot_accelerations,
    "deflection": plot_deflection,
}


def write_plots(
    directory: Path,
    scenario: Scenario,
    results: Mapping[str, RunResult],
    formats: Sequence[str] = ("png",),
    style: PlotStyle | None = None,
) -> list[Path]:
    """Every figure of :data:`PLOTS` in ``directory``, in each format; the files written."""
    style = style or PlotStyle()
    written: list[Path] = []
    for stem, plot in PLOTS.items():
        written += plot(scenario, results, directory / stem, style, formats)
    if (
        "shellguide.physics.physics_runner" in sys.modules
    ):  # a physics run happened: its force figures
        from shellguide.results.physics_plots import plot_forces

        written += plot_forces(scenario, results, directory, formats, style)
    return written
