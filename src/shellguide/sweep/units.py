"""Units of a sweep's columns, for the atlas's axis labels (issue 22 item 8).

Metric names carry their unit as a suffix (``max_psi_deg``, ``peak_link_speed_m_s``,
``max_spring_force_by_shell_n.link3``: docs/scenarios.md); parameter columns are scenario
fields (``dt``, ``inputs.0.amplitude``), joint angles (``q0.<joint>``, rad) or the push
direction (``push_deg``). :func:`label` is the name with its unit in brackets, or the name
alone when it has none (a count, a share, a gain).
"""

from __future__ import annotations

__all__ = ["label", "unit_of"]

#: Name suffixes and their units, longest first (``_m_s`` before ``_s`` and ``_m``).
_SUFFIXES = (
    ("_rad_s", "rad/s"),
    ("_m_s", "m/s"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_us", "µs"),
    ("_m", "m"),
    ("_n", "N"),
    ("_s", "s"),
    ("_ticks", "ticks"),
)

#: Scenario fields by their last dotted segment (docs/scenarios.md).
_FIELDS = {
    "dt": "s",
    "duration": "s",
    "start": "s",
    "time_budget": "s",
    "amplitude": "m",
    "frequency": "Hz",
    "speed": "m/s",
    "ticks": "ticks",
}

#: Top-level scenario keys whose dotted paths name a field by their last segment.
_SCENARIO_ROOTS = ("inputs", "controller", "shells", "psi", "hand")


def unit_of(column: str) -> str | None:
    """The unit of a result or parameter column, or ``None`` when it has none."""
    if column.startswith("q0."):
        return "rad"
    # a flattened mapping (``max_psi_by_shell_deg.link3``) takes its metric's unit; a
    # dotted scenario path (``inputs.0.amplitude``) its last field's
    head = column.split(".", 1)[0]
    name = column.rsplit(".", 1)[-1] if head in _SCENARIO_ROOTS else head
    if name in _FIELDS:
        return _FIELDS[name]
    for suffix, unit in _SUFFIXES:
        if name.endswith(suffix):
            return unit
    return None


def label(column: str) -> str:
    """``column [unit]``, or ``column`` when it has no unit."""
    unit = unit_of(column)
    return f"{column} [{unit}]" if unit else column
