"""The figure basics every plot module shares: formats, :class:`PlotStyle`, starting a figure
and saving it in each format (no dates: the same run writes the same bytes)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shellguide.core import io as sg_io

__all__ = ["FORMATS", "PlotStyle", "parse_formats", "pyplot", "save_figure", "start_figure"]

#: Formats :func:`write_plots` can write.
FORMATS = ("png", "svg", "pdf")


@dataclass(frozen=True)
class PlotStyle:
    """Size and resolution of the figures.

    ``width`` (inches): 3.5 is one column of a two-column paper (IEEE, Elsevier), 7.16 the
    full page; ``panel_height`` per panel; ``dpi`` for raster formats; ``font_size`` (pt).
    """

    width: float = 7.16
    panel_height: float = 1.45
    dpi: int = 300
    font_size: float = 7.0
    markers: int = 12  # markers per curve


def parse_formats(text: str) -> tuple[str, ...]:
    """``"png,svg"`` to ``("png", "svg")``; ``ValueError`` naming the valid formats."""
    formats = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ValueError(f"unknown format {bad[0] if bad else text!r}; valid: {list(FORMATS)}")
    return formats


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg back-end (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def start_figure(
    style: PlotStyle, panels: int, panel_height: float | None = None
) -> tuple[Any, Any]:
    """A figure of ``panels`` stacked axes sharing t, in ``style``'s fonts and width."""
    plt = pyplot()
    plt.rcParams.update(
        {
            "font.size": style.font_size,
            "axes.titlesize": style.font_size,
            "axes.labelsize": style.font_size,
            "legend.fontsize": style.font_size - 0.5,
            "xtick.labelsize": style.font_size - 0.5,
            "ytick.labelsize": style.font_size - 0.5,
            "lines.linewidth": 0.9,
            "lines.markersize": 3.0,
            "svg.fonttype": "none",
            "pdf.fonttype": 42,
        }
    )
    fig, axes = plt.subplots(
        panels,
        1,
        figsize=(style.width, (panel_height or style.panel_height) * panels),
        sharex=True,
        squeeze=False,
    )
    return fig, axes[:, 0]


def save_figure(fig: Any, base: Path, formats: Sequence[str], style: PlotStyle) -> list[Path]:
    """Write ``fig`` as ``base.<format>`` for each format (no dates: same run, same bytes)."""
    plt = pyplot()
    written = []
    for fmt in formats:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=style.dpi, metadata=_metadata(fmt))
        path = base.with_suffix(f".{fmt}")
        sg_io.atomic_write_bytes(path, buf.getvalue())  # via the module: one place to hook
        written.append(path)
    plt.close(fig)
    return written


def _metadata(fmt: str) -> dict[str, Any]:
    """No creation dates in vector files: the same run writes the same bytes."""
    if fmt == "pdf":
        return {"CreationDate": None, "Creator": "shellguide"}
    if fmt == "svg":
        return {"Date": None, "Creator": "shellguide"}
    return {"Software": "shellguide"}
