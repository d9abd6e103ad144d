"""Force plots of physics runs: one PNG per method (``force_<method>.png``)."""

from __future__ import annotations

import io
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from shellguide.io import atomic_write_bytes
from shellguide.scenario import Scenario
from shellguide.sim.runner import RunResult

__all__ = ["plot_forces"]


def plot_forces(scenario: Scenario, results: Mapping[str, RunResult], out: Path) -> list[Path]:
    """Per physics run: the hand's force and the shell springs' force, the person's power.

    Shaded: ticks where a shell is at its stop. Returns the files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from shellguide.physics.runner import PhysicsRunResult

    written: list[Path] = []
    for name, r in results.items():
        if not isinstance(r, PhysicsRunResult) or r.t.size == 0:
            continue
        fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.0, 4.4), dpi=100, sharex=True)
        for s, f in r.hand_force.items():
            ax.plot(r.t, f, lw=1.0, label=f"hand on {s} [N]")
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
        title = f"{scenario.name} / {r.summary.get('label', name)} (physics)"
        if r.diverged:
            title += f"\nstopped: {r.diverged}"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("force [N]")
        ax.set_ylim(bottom=0.0)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
        bx.plot(r.t, r.person_power, lw=0.9, color="k")
        bx.axhline(0.0, color="0.5", lw=0.5)
        bx.set_ylabel("person's power [W]")
        bx.set_xlabel("t [s]")
        bx.grid(True, lw=0.3)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        plt.close(fig)
        path = out / f"force_{name}.png"
        atomic_write_bytes(path, buf.getvalue())
        written.append(path)
    return written
