"""The atlas's figures (:mod:`shellguide.sweep.atlas`): the heat maps, the distribution and
the winners map, drawn with Matplotlib's Agg backend and saved in each requested format."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.sweep import units

__all__ = ["draw_distribution", "draw_heatmaps", "draw_winners", "level_text", "save_figure"]

#: One method's heat map: the x levels, the y levels and the (ny, nx) grid of reduced values.
Grid = tuple[list[Any], list[Any], NDArray[np.float64]]


def level_text(v: Any) -> str:
    """An axis level as written on a tick or in the winners CSV (floats to 3 digits)."""
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def set_level_ticks(ax: Any, xs: list[Any], ys: list[Any]) -> None:
    """At most about 8 labelled ticks per axis."""
    sx = max(1, len(xs) // 8)
    sy = max(1, len(ys) // 8)
    ax.set_xticks(range(0, len(xs), sx), [level_text(v) for v in xs[::sx]], rotation=45)
    ax.set_yticks(range(0, len(ys), sy), [level_text(v) for v in ys[::sy]])


def save_figure(fig: Any, base: Path, formats: Sequence[str]) -> list[Path]:
    """Save ``fig`` as ``base.<ext>`` for each format; the files written."""
    written = []
    for ext in formats:
        path = base.with_name(f"{base.name}.{ext}")  # names hold dots (q0.joint2)
        fig.savefig(path, dpi=120, bbox_inches="tight")
        written.append(path)
    return written


def draw_heatmaps(
    grids: dict[str, Grid],
    chosen: list[str],
    labels: dict[str, Any],
    names: tuple[str, str, str],
    reduce: str,
    base: Path,
    formats: Sequence[str],
) -> list[Path]:
    """One panel per method of ``chosen`` (``names``: metric, x, y), one colour scale."""
    import matplotlib.pyplot as plt

    metric, x, y = names
    xs, ys = grids[chosen[0]][0], grids[chosen[0]][1]
    stack = np.stack([g for _, _, g in grids.values()])
    finite = stack[np.isfinite(stack)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    ncols = min(len(chosen), 4)
    nrows = math.ceil(len(chosen) / ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(3.6 * ncols + 1, 3.4 * nrows), squeeze=False, layout="constrained"
    )
    image: Any = None
    for k, (ax, m) in enumerate(zip(axes.flat, chosen, strict=False)):
        image = ax.imshow(
            grids[m][2], origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis"
        )
        ax.set_title(str(labels[m]), fontsize=9)
        ax.set_xlabel(units.label(x))
        if k % ncols == 0:
            ax.set_ylabel(units.label(y))
        set_level_ticks(ax, xs, ys)
    for ax in list(axes.flat)[len(chosen) :]:
        ax.set_visible(False)
    bar_label = f"{units.label(metric)} ({reduce} over the other axes)"
    fig.colorbar(image, ax=axes, label=bar_label, shrink=0.9)
    written = save_figure(fig, base, formats)
    plt.close(fig)
    return written


def draw_distribution(
    data: list[NDArray[np.float64]],
    names: list[str],
    metric: str,
    base: Path,
    formats: Sequence[str],
) -> list[Path]:
    """Violins of ``data`` (one per method, ``names`` its tick labels; empty ones left out)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1.6 * len(names) + 2, 3.6), layout="constrained")
    ok = [i for i, d in enumerate(data) if d.size]
    if ok:
        ax.violinplot([data[i] for i in ok], positions=ok, showmedians=True)
    ax.set_xticks(range(len(names)), names, rotation=20, ha="right")
    ax.set_ylabel(units.label(metric))
    ax.set_title(f"{metric} over all cells")
    written = save_figure(fig, base, formats)
    plt.close(fig)
    return written


def draw_winners(
    codes: NDArray[np.float64],
    chosen: list[str],
    names: list[str],
    axes: tuple[str, str, list[Any], list[Any]],
    title: str,
    base: Path,
    formats: Sequence[str],
) -> list[Path]:
    """The map of ``codes`` (the winner's index in ``chosen``, ``len(chosen)`` for a tie, NaN
    for no value); ``names`` the legend entries (methods, then the tie); ``axes`` x, y and
    their levels."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from shellguide.core.style import method_colours

    x, y, xs, ys = axes
    fig, ax = plt.subplots(figsize=(7.5, 4.0), layout="constrained")
    colours: list[Any] = [*method_colours(chosen).values(), (0.7, 0.7, 0.7, 1)]  # style.py
    ax.imshow(codes, origin="lower", aspect="auto", cmap=ListedColormap(colours),
              vmin=-0.5, vmax=len(chosen) + 0.5, interpolation="nearest")  # fmt: skip
    drawn = sorted({int(c) for c in codes[np.isfinite(codes)]})  # only what the map shows
    ax.legend(
        [Patch(color=colours[k]) for k in drawn],
        [names[k] for k in drawn],
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
    )
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(units.label(x))
    ax.set_ylabel(units.label(y))
    set_level_ticks(ax, xs, ys)
    written = save_figure(fig, base, formats)
    plt.close(fig)
    return written
