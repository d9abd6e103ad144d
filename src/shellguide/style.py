"""One look per method for every output: run and physics figures, the viewer and the atlas.

A method keeps its colour whichever outputs show it and in whatever order: the strategies
shellguide ships have fixed colours (Okabe-Ito, colour-blind safe); any other method name
takes the first colour no shipped strategy of the same output uses. :func:`method_label`
gives the label every output prints, from the resolved configuration.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

__all__ = [
    "METHOD_COLOURS",
    "SOLVER_NAMES",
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
