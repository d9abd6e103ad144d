"""The direction/tracking trade-off plot of docs/guidance.md.

One point per setting (damping, along weight, ...) per method, for each Table 3 trajectory:
psi (mean over the run, and max while moving) against the mean deflection of the pushed
shell, i.e. how far off the push the link moves against how hard the person pushes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["plot_tradeoff"]

#: (summary key, axis label, target or None) of the two rows of panels.
PANELS = (
    ("mean_psi_deg", r"mean $\psi$ [deg]", None),
    ("max_psi_moving_deg", r"max $\psi$ moving [deg]", 15.0),
)


def plot_tradeoff(
    rows: Sequence[Mapping[str, Any]],
    trajectories: Sequence[str],
    path: Path,
    reference: str = "dls",
    reference_setting: Mapping[str, Any] | None = None,
) -> None:
    """Write the plot to ``path`` (PNG).

    ``rows``: one per (method, setting), with ``"method"``, ``"label"`` (the setting as text)
    and, per trajectory name, that run's summary (``mean_deflection_m``, ``mean_psi_deg``,
    ``max_psi_moving_deg``). ``reference``/``reference_setting`` pick the row whose
    deflection sets the target's 1.25x line (DLS at the paper's damping).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods: dict[str, list[Mapping[str, Any]]] = {}
    for row in rows:
        methods.setdefault(str(row["method"]), []).append(row)
    ref = next(
        (
            r
            for r in rows
            if r["method"] == reference
            and (reference_setting is None or r.get("setting") == dict(reference_setting))
        ),
        None,
    )
    fig, axes = plt.subplots(
        len(PANELS), len(trajectories), figsize=(4.2 * len(trajectories), 6.4), squeeze=False
    )
    for col, traj in enumerate(trajectories):
        for row_i, (key, ylabel, target) in enumerate(PANELS):
            ax = axes[row_i][col]
            for name, points in methods.items():
                pts = sorted(
                    (1e3 * float(p[traj]["mean_deflection_m"]), float(p[traj][key]), p)
                    for p in points
                    if p[traj].get(key) is not None
                )
                if not pts:
                    continue
                xs, ys = [x for x, _, _ in pts], [y for _, y, _ in pts]
                ax.plot(xs, ys, marker="o", ms=3.5, lw=1.0, label=name)
            if ref is not None:
                x_ref = 1e3 * float(ref[traj]["mean_deflection_m"])
                ax.axvline(1.25 * x_ref, color="0.4", ls="--", lw=0.8)
                if key == "mean_psi_deg":
                    ax.axhline(float(ref[traj][key]), color="0.4", ls=":", lw=0.8)
            if target is not None:
                ax.axhline(target, color="0.4", ls=":", lw=0.8)
            ax.set_yscale("log")
            ax.set_xlabel("mean deflection of the pushed shell [mm]")
            ax.set_ylabel(ylabel)
            ax.set_title(traj, fontsize=10)
            ax.grid(True, lw=0.3, which="both")
    axes[0][0].legend(fontsize=7, loc="lower left")
    fig.suptitle(
        "direction against tracking: one point per setting (dashed: 1.25 x DLS deflection; "
        "dotted: DLS mean psi / 15 deg target)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)
    plt.close(fig)
