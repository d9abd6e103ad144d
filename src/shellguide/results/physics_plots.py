"""Force plots of physics runs: one figure per method (``force_<method>.<format>``).

Written with the run figures (:func:`shellguide.results.plots.write_plots`): the same formats,
width and method colour.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from shellguide.core.style import method_colours
from shellguide.results import figure as run_plots
from shellguide.results.figure import PlotStyle
from shellguide.scenarios.scenario import Scenario
from shellguide.sim.runner import RunResult

__all__ = ["plot_forces"]


def plot_forces(
    scenario: Scenario,
    results: Mapping[str, RunResult],
    out: Path,
    formats: Sequence[str] = ("png",),
    style: PlotStyle | None = None,
) -> list[Path]:
    """Per physics run: the hand's force and the shell springs' force, the person's power.

    Shaded: ticks where a shell is at its stop. Returns the files written.
    """
    from shellguide.physics.physics_runner import PhysicsRunResult

    style = style or PlotStyle()
    colours = method_colours(results)
    written: list[Path] = []
    for name, r in results.items():
        if not isinstance(r, PhysicsRunResult) or r.t.size == 0:
            continue
        fig, (ax, bx) = run_plots.start_figure(style, 2, panel_height=2.0)
        for s, f in r.hand_force.items():
            ax.plot(r.t, f, lw=1.0, color=colours[name], label=f"hand on {s} [N]")
            ax.plot(r.t, r.spring_force[s], lw=0.8, ls="--", label=f"{s} spring k|x| [N]")
        at_stop = np.max(np.array(list(r.stop_share.values())), axis=0) > 0
        if np.any(at_stop):
            ax.fill_between(
                r.t,
                0,
                1,
                where=at_stop,
                transform=ax.get_xaxis_transform(),
                color="r",
                alpha=0.15,
                lw=0,
                label="shell at a stop",
            )
        title = (
            f"{scenario.name} on {scenario.robot.name} / {r.summary.get('label', name)} (physics)"
        )
        if r.diverged:
            title += f"\nstopped: {r.diverged}"
        ax.set_title(title)
        ax.set_ylabel("force [N]")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right")
        bx.plot(r.t, r.person_power, lw=0.9, color="k")
        bx.axhline(0.0, color="0.5", lw=0.5)
        bx.set_ylabel("person's power [W]")
        bx.set_xlabel("t [s]")
        bx.grid(True, lw=0.3)
        fig.tight_layout()
        written += run_plots.save_figure(fig, out / f"force_{name}", formats, style)
    return written
