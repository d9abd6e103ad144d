"""``shellguide atlas DIR``: where each method is intuitive, from a sweep's result table.

For a metric (default: psi's maximum over the hand's first stroke, ``max_psi_first_stroke_deg``)
and two parameter axes (default: the first two numeric axes with several values), it writes
to ``DIR/atlas/``:

* ``heatmap_<metric>__<x>__<y>``: one panel per method, the metric reduced (``--reduce``,
  default max) over every other axis, one colour scale for all panels;
* ``distribution_<metric>``: the metric's distribution over all cells, per method;
* ``winners_<metric>__<x>__<y>``: which method is best in each (x, y) cell (``--better``,
  default low; methods within ``--tie`` (default 1 %) of the best tie), with a ``.csv`` of
  the values;
* ``summary_<metric>.md``: per method the cells won, tied, its median / 90th percentile /
  maximum and the cells that raised (also printed).

Figures are PNG and SVG (``--format``). Cells that raised are left out of the plots.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from numpy.typing import NDArray

from shellguide.core.errors import ShellguideError
from shellguide.sweep import store
from shellguide.sweep.atlas_figures import (
    Grid,
    draw_distribution,
    draw_heatmaps,
    draw_winners,
    level_text,
)

__all__ = ["DEFAULT_METRICS", "AtlasError", "make_atlas"]

#: The metric used when none is given: the first of these the table has.
DEFAULT_METRICS = ("max_psi_first_stroke_deg", "max_psi_moving_deg", "max_psi_deg")
_REDUCE = {"max": np.nanmax, "min": np.nanmin, "mean": np.nanmean, "median": np.nanmedian}


class AtlasError(ShellguideError, ValueError):
    """A bad atlas request (missing directory, unknown metric or axis)."""


def _load(out: Path) -> tuple[pa.Table, list[str]]:
    try:
        manifest = store.read_manifest(out) if out.is_dir() else None
    except store.StoreError as exc:
        raise AtlasError(str(exc)) from None
    if manifest is None:
        raise AtlasError(
            f"{out}: not a sweep directory (no {store.MANIFEST}); run shellguide sweep"
        )
    paths = [out / store.RESULTS] if (out / store.RESULTS).is_file() else []
    paths += sorted((out / "parts").glob("results-*.parquet"))
    if not paths:
        raise AtlasError(f"{out}: the sweep has no finished cell yet")
    table = pa.concat_tables([pq.read_table(p) for p in paths], promote_options="permissive")
    return table, list(manifest.get("param_columns", []))


def _has_finite(table: pa.Table, name: str) -> bool:
    """Whether column ``name`` holds at least one finite number."""
    values = table.column(name).to_numpy(zero_copy_only=False).astype(np.float64)
    return bool(np.isfinite(values).any())


def _choose_metric(table: pa.Table, params: list[str], metric: str | None, out: Path) -> str:
    """``metric``, checked to be a numeric column with a value, or the default one."""
    numeric_cols = [
        f.name
        for f in table.schema
        if f.name not in params
        and f.name != "cell"
        and (pa.types.is_floating(f.type) or pa.types.is_integer(f.type))
    ]
    with_values = [m for m in numeric_cols if _has_finite(table, m)]
    if metric is None:
        metric = _default_metric(with_values, out)
    empty = metric in table.column_names and table.column(metric).null_count == table.num_rows
    if metric not in numeric_cols and not empty:
        raise AtlasError(f"--metric {metric!r}: not a numeric metric; valid: {with_values}")
    if metric not in with_values:
        raise AtlasError(
            f"--metric {metric!r}: no cell of this sweep has a value; valid: {with_values}"
        )
    return metric


def _default_metric(with_values: list[str], out: Path) -> str:
    """The first of :data:`DEFAULT_METRICS` with a value in some cell, else the first psi
    metric, else the first metric that has values (a sweep of ramp inputs has no first
    stroke, so no ``max_psi_first_stroke_deg``)."""
    psi = [m for m in with_values if "psi" in m]
    choice = next((m for m in DEFAULT_METRICS if m in with_values), None)
    choice = choice or next(iter(psi + with_values), None)
    if choice is None:
        raise AtlasError(f"{out}: no metric has a value in any cell (did every cell raise?)")
    return choice


def _numeric(values: list[Any]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def _levels(values: list[Any]) -> list[Any]:
    distinct = list(dict.fromkeys(v for v in values if v is not None))
    return sorted(distinct) if _numeric(distinct) else distinct


def _pick_axes(table: pa.Table, params: list[str], x: str | None, y: str | None) -> tuple[str, str]:
    valid = [p for p in params if p != "method" and p in table.column_names]
    for name, given in (("--x", x), ("--y", y)):
        if given is not None and given not in valid:
            raise AtlasError(f"{name} {given!r}: not a parameter of this sweep; valid: {valid}")
    several = [p for p in valid if len(_levels(table.column(p).to_pylist())) > 1]
    numeric = [p for p in several if _numeric(_levels(table.column(p).to_pylist()))]
    order = numeric + [p for p in several if p not in numeric]
    x = x or next((p for p in order if p != y), None)
    y = y or next((p for p in order if p != x), None)
    if x is None or y is None or x == y:
        raise AtlasError(
            f"need two different axes with several values for the heat map; this sweep has "
            f"{several or 'none'} (choose with --x and --y among {valid})"
        )
    return x, y


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _grid(
    col: dict[str, list[Any]], metric: str, x: str, y: str, method: str, reduce: str
) -> tuple[list[Any], list[Any], NDArray[np.float64]]:
    xs, ys = _levels(col[x]), _levels(col[y])
    buckets: dict[tuple[int, int], list[float]] = {}
    xi, yi = {v: i for i, v in enumerate(xs)}, {v: i for i, v in enumerate(ys)}
    for m, xv, yv, val in zip(col["method"], col[x], col[y], col[metric], strict=True):
        if m == method and val is not None and math.isfinite(float(val)):
            buckets.setdefault((yi[yv], xi[xv]), []).append(float(val))
    grid = np.full((len(ys), len(xs)), np.nan)
    for (r, c), vals in buckets.items():
        grid[r, c] = float(_REDUCE[reduce](np.asarray(vals)))  # type: ignore[operator]
    return xs, ys, grid


def _finite(col: dict[str, list[Any]], metric: str, method: str) -> NDArray[np.float64]:
    """The metric's finite values over the cells of ``method``."""
    return np.asarray(
        [
            float(v)
            for v, m in zip(col[metric], col["method"], strict=True)
            if m == method and v is not None and math.isfinite(float(v))
        ],
        dtype=np.float64,
    )


def make_atlas(
    out: str | Path,
    *,
    metric: str | None = None,
    x: str | None = None,
    y: str | None = None,
    reduce: str = "max",
    methods: Sequence[str] | None = None,
    better: str = "low",
    tie: float = 0.01,
    out_dir: str | Path | None = None,
    formats: Sequence[str] = ("png", "svg"),
) -> tuple[list[Path], str]:
    """Write the atlas of sweep directory ``out``; returns the files and the summary text."""
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out)
    if reduce not in _REDUCE:
        raise AtlasError(f"--reduce {reduce!r}: valid are {sorted(_REDUCE)}")
    if not 0 <= tie < 1:
        raise AtlasError(f"--tie {tie}: a fraction of the best value, 0 <= tie < 1")
    if better not in ("low", "high"):
        raise AtlasError(f"--better {better!r}: valid are ['high', 'low']")
    table, params = _load(out)
    metric = _choose_metric(table, params, metric, out)
    x, y = _pick_axes(table, params, x, y)
    wanted = [x, y, metric, "method", "error", "label"]
    col: dict[str, list[Any]] = {
        n: table.column(n).to_pylist() if n in table.column_names else [None] * table.num_rows
        for n in wanted
    }
    present = list(dict.fromkeys(col["method"]))
    chosen = list(methods) if methods else present
    unknown = [m for m in chosen if m not in present]
    if unknown:
        raise AtlasError(f"--methods {unknown}: not in this sweep; valid: {present}")
    labels: dict[str, Any] = {}
    for m, lab in zip(col["method"], col["label"], strict=True):
        labels.setdefault(m, lab or m)
    dest = Path(out_dir) if out_dir is not None else out / "atlas"
    dest.mkdir(parents=True, exist_ok=True)
    grids = {m: _grid(col, metric, x, y, m, reduce) for m in chosen}
    tag = f"{_slug(metric)}__{_slug(x)}__{_slug(y)}"
    names = (metric, x, y)
    written = draw_heatmaps(grids, chosen, labels, names, reduce, dest / f"heatmap_{tag}", formats)
    data = [_finite(col, metric, m) for m in chosen]
    written += draw_distribution(
        data,
        [str(labels[m]) for m in chosen],
        metric,
        dest / f"distribution_{_slug(metric)}",
        formats,
    )

    summary, winner_files = _winners(
        grids, chosen, labels, metric, x, y, better, tie, reduce, dest, tag, formats, col
    )
    written += winner_files
    summary_path = dest / f"summary_{_slug(metric)}.md"
    summary_path.write_text(summary + "\n")
    written.append(summary_path)
    return written, summary


def _winners(
    grids: dict[str, Grid],
    chosen: list[str],
    labels: dict[str, Any],
    metric: str,
    x: str,
    y: str,
    better: str,
    tie: float,
    reduce: str,
    dest: Path,
    tag: str,
    formats: Sequence[str],
    col: dict[str, list[Any]],
) -> tuple[str, list[Path]]:
    xs, ys = grids[chosen[0]][0], grids[chosen[0]][1]
    stack = np.stack([grids[m][2] for m in chosen])  # (methods, ny, nx)
    score = stack if better == "low" else -stack
    filled = np.where(np.isfinite(score), score, np.inf)
    best = filled.min(axis=0)
    margin = tie * np.abs(np.where(np.isfinite(best), best, 0.0)) + 1e-12
    is_best = np.isfinite(best) & (filled <= best + margin)
    n_best = is_best.sum(axis=0)
    winner = np.where(n_best == 1, is_best.argmax(axis=0), -1).astype(float)
    winner[n_best == 0] = np.nan
    codes = np.where(winner == -1, len(chosen), winner)  # ties get the last colour

    names = [str(labels[m]) for m in chosen] + [f"tie (within {tie:.0%})"]
    title = f"{reduce_word(better)} {metric}"
    axes = (x, y, xs, ys)
    written = draw_winners(codes, chosen, names, axes, title, dest / f"winners_{tag}", formats)
    written.append(_winners_csv(stack, is_best, chosen, axes, dest / f"winners_{tag}.csv"))

    n_cells = int(np.isfinite(best).sum())
    lines = [
        f"{metric} ({reduce} over the other axes): {reduce_word(better)} wins, ties within "
        f"{tie:.0%} of the best; {len(xs)} x {len(ys)} cells of ({x}, {y}), {n_cells} with a value",
        "",
        "| method | won | tied best | median | p90 | max | cells raised |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, m in enumerate(chosen):
        won = int((is_best[k] & (n_best == 1)).sum())
        tied = int((is_best[k] & (n_best > 1)).sum())
        vals = _finite(col, metric, m)
        errs = sum(1 for e, mm in zip(col["error"], col["method"], strict=True) if mm == m and e)
        stats = ["n/a"] * 3
        if vals.size:
            stats = [f"{v:.3g}" for v in (np.median(vals), np.percentile(vals, 90), vals.max())]
        lines.append(
            f"| {labels[m]} ({m}) | {won} | {tied} | " + " | ".join(stats) + f" | {errs} |"
        )
    return "\n".join(lines), written


def _winners_csv(
    stack: NDArray[np.float64],
    is_best: NDArray[np.bool_],
    chosen: list[str],
    axes: tuple[str, str, list[Any], list[Any]],
    csv_path: Path,
) -> Path:
    """Write the winners map's values: per (x, y) cell the winner(s) and every method's value."""
    x, y, xs, ys = axes
    csv = [",".join([x, y, "winner", *chosen])]
    for r, yv in enumerate(ys):
        for c, xv in enumerate(xs):
            who = "+".join(m for k, m in enumerate(chosen) if is_best[k, r, c]) or ""
            texts = ["" if not np.isfinite(stack[k, r, c]) else repr(float(stack[k, r, c]))
                     for k in range(len(chosen))]  # fmt: skip
            csv.append(",".join([level_text(xv), level_text(yv), who, *texts]))
    csv_path.write_text("\n".join(csv) + "\n")
    return csv_path


def reduce_word(better: str) -> str:
    """``low`` -> ``lowest``, ``high`` -> ``highest``."""
    return "lowest" if better == "low" else "highest"
