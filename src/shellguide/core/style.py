"""One look per method for every output: run and physics figures, the viewer and the atlas.

Also the figures' shared legend and caption layout (:func:`figure_legend`).

A method keeps its colour whichever outputs show it and in whatever order: the method names
shellguide's scenarios use have fixed colours (the seven of the paper comparison the
colour-blind-safe Okabe-Ito set, the rarer strategies matplotlib's tab10); any other method
name takes the first colour no method of the same output uses. :func:`method_label`
gives the label every output prints, from the resolved configuration.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, Protocol


class PlotStyle(Protocol):
    """What the legend layout reads of :class:`shellguide.results.plots.PlotStyle`."""

    @property
    def width(self) -> float: ...

    @property
    def font_size(self) -> float: ...

    @property
    def panel_height(self) -> float: ...


__all__ = [
    "METHOD_COLOURS",
    "SOLVER_NAMES",
    "figure_legend",
    "method_label",
    "method_styles",
    "rgb",
]

#: Colour of each method name shellguide's scenarios and sweeps use (hex, Okabe-Ito order).
METHOD_COLOURS: dict[str, str] = {
    "qp": "#0072B2",
    "dls": "#D55E00",
    "jacobian_transpose": "#009E73",
    "variable_damping_svd": "#CC79A7",
    "sns": "#E69F00",
    "qp_least_squares": "#56B4E9",
    "sdls": "#000000",
    "pseudo_inverse": "#8C564B",
    "inverse": "#7F7F7F",
    "svd": "#BCBD22",
    "damped_svd": "#17BECF",
}
#: Colours left for other names, in order.
_SPARE = ("#9467BD", "#E377C2", "#2CA02C", "#1F77B4", "#FF7F0E", "#D62728")
#: Line styles and markers, cycled, so coinciding curves stay apart in print.
_LINES: tuple[tuple[Any, str], ...] = (
    ("-", "o"),
    ("--", "s"),
    ("-.", "^"),
    (":", "D"),
    ((0, (5, 1, 1, 1)), "v"),
    ((0, (1, 1)), "P"),
    ((0, (3, 1, 1, 1, 1, 1)), "X"),
)

#: Short names of the strategies (``--set 'methods[1].controller.solver=sdls'`` says SDLS).
SOLVER_NAMES: dict[str, str] = {
    "qp": "QP",
    "sns": "SNS",
    "dls": "DLS",
    "sdls": "SDLS",
    "svd": "SVD",
    "damped_svd": "damped SVD",
    "variable_damping_svd": "variably damped SVD",
    "jacobian_transpose": "Jacobian transpose",
    "pseudo_inverse": "pseudo-inverse",
    "inverse": "inverse",
}


def method_colours(methods: Iterable[str]) -> dict[str, str]:
    """Hex colour per method: the fixed one of a known name, else the next unused spare."""
    names = list(dict.fromkeys(methods))
    used = {METHOD_COLOURS[m] for m in names if m in METHOD_COLOURS}
    spare = [c for c in (*_SPARE, *METHOD_COLOURS.values()) if c not in used]
    out: dict[str, str] = {}
    for m in names:
        if m in METHOD_COLOURS:
            out[m] = METHOD_COLOURS[m]
        else:
            out[m] = spare.pop(0) if spare else _SPARE[len(out) % len(_SPARE)]
    return out


def method_styles(methods: Sequence[str]) -> dict[str, tuple[str, Any, str]]:
    """(colour, line style, marker) per method, for matplotlib."""
    colours = method_colours(methods)
    return {m: (colours[m], *_LINES[i % len(_LINES)]) for i, m in enumerate(colours)}


def rgb(colour: str) -> tuple[int, int, int]:
    """``"#0072B2"`` to ``(0, 114, 178)`` (the viewer's colours)."""
    h = colour.lstrip("#")
    return (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))


def method_label(name: str, label: str | None, solver: str) -> str:
    """The label outputs print for method ``name`` running ``solver``.

    The file's label (else the name), unless the method is named after a strategy but its
    resolved configuration runs another (a ``--set`` changed its solver): then the label
    of the strategy it runs, e.g. ``SDLS (method 'dls')``.
    """
    if name in SOLVER_NAMES and solver in SOLVER_NAMES and name != solver:
        return f"{SOLVER_NAMES[solver]} (method {name!r})"
    return label or name


def _columns(labels: Sequence[str], style: PlotStyle) -> int:
    """The most legend columns whose widest row fits the figure (estimated text widths)."""
    entry = [0.45 + 0.55 * len(label) * style.font_size / 72.0 for label in labels]
    for ncol in range(len(labels), 1, -1):
        widths = [max(entry[c::ncol]) for c in range(ncol)]  # column widths, row-major fill
        if sum(widths) <= 0.95 * style.width:
            return ncol
    return 1


def figure_legend(fig: Any, axes: Any, style: PlotStyle, caption: str = "") -> None:
    """One legend above the panels (outside the data), ``caption`` under them, the figure
    sized around both.

    Fixed margins in inches instead of a layout engine: the same figure in every format, and
    no extra drawing passes.
    """
    seen: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    labels = list(seen)
    ncol = _columns(labels, style)
    rows = -(-len(labels) // ncol)
    line = 1.45 * style.font_size / 72.0  # one legend row (in)
    captions = caption.count("\n") + 1 if caption else 0
    top, bottom, left, right, gap = 0.08 + rows * line, 0.4 + captions * line, 0.62, 0.1, 0.12
    height = len(axes) * style.panel_height + (len(axes) - 1) * gap + top + bottom
    fig.set_size_inches(style.width, height)
    fig.subplots_adjust(
        left=left / style.width,
        right=1.0 - right / style.width,
        bottom=bottom / height,
        top=1.0 - top / height,
        hspace=gap / style.panel_height,
    )
    fig.legend(
        [seen[label] for label in labels],
        labels,
        loc="upper center",
        bbox_to_anchor=(0.5, 1.0),
        ncol=ncol,
        frameon=False,
        handlelength=3.0,
        borderaxespad=0.2,
    )
    if caption:
        fig.text(0.5, 0.04 / height, caption, ha="center", va="bottom", color="0.3")
