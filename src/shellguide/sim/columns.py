"""The time-series column schema: one definition for every writer and the reader.

``timeseries_<method>.csv`` (:func:`shellguide.results.report.timeseries_csv`, the physics columns
of
:mod:`shellguide.physics.physics_runner`), the live loop's log (:mod:`shellguide.live.csvlog`) and
the
viewer's reader (:mod:`shellguide.view.data`) name their columns with these functions, in the
order of :func:`base_columns` (docs/scenarios.md)::

    t, q_<joint>..., qdot_<joint>..., psi_deg, link_speed, [psi_deg_<shell>...],
    deflection_<shell>, rotation_<shell>, spring_force_<shell>, clamps_<shell>, ...,
    reading_<shell>_<dof>..., [min_distance_m, collision_active], <writer's own columns>,
    n_active_limits, fallback, solve_time, <writer's own columns>, solver, active_limits

The last two columns (:data:`TEXT_COLUMNS`) are text; every other one is a number. The
:data:`DISTANCE_COLUMNS` are written only when the run checks collision geometry (a robot file's
``collision:`` section or a scenario's ``obstacles:``), so a run without keeps its columns:
``min_distance_m`` is the smallest distance (m) over every checked pair at the tick's ``q``
(``inf`` when the model checks no pair; negative when two bodies overlap);
``collision_active`` is 1 on ticks whose ``StepInfo.flags`` hold a ``collision`` flag (a
collision row of the controller was active), else 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = [
    "CONTACT_COLUMNS",
    "CONTROLLER_COLUMNS",
    "DISTANCE_COLUMNS",
    "PSI_PREFIX",
    "TEXT_COLUMNS",
    "base_columns",
    "joint_columns",
    "reading_columns",
    "shell_columns",
]

#: What the controller said each tick (numbers), after the shells' columns.
CONTROLLER_COLUMNS = ("n_active_limits", "fallback", "solve_time")
#: Collision geometry's columns (only when the run checks some): see the module docstring.
DISTANCE_COLUMNS = ("min_distance_m", "collision_active")
#: A physics run's MuJoCo contacts (only with contacts on, among its own columns): per tick,
#: the most contacts in any MuJoCo step between the robot and an obstacle, between two links.
CONTACT_COLUMNS = ("contacts_obstacle", "contacts_self")
#: The two text columns, always last: what produced the command, the active bounds.
TEXT_COLUMNS = ("solver", "active_limits")
#: Prefix of the per-shell psi columns (written when more than one shell is driven).
PSI_PREFIX = "psi_deg_"


def joint_columns(kind: str, joints: Sequence[str]) -> list[str]:
    """``<kind>_<joint>`` per joint (``kind``: ``q``, ``qdot``, ``qvel``, ``qdot_measured``)."""
    return [f"{kind}_{j}" for j in joints]


def shell_columns(shell: str) -> list[str]:
    """A driven shell's deflection (m), rotation (rad), spring force (N) and clamps."""
    return [f"deflection_{shell}", f"rotation_{shell}", f"spring_force_{shell}", f"clamps_{shell}"]


def reading_columns(shell: str, dofs: Sequence[str]) -> list[str]:
    """The reading the controller saw of ``shell``, one column per DOF (shell frame)."""
    return [f"reading_{shell}_{dof}" for dof in dofs]


def base_columns(
    joints: Sequence[str],
    psi_shells: Sequence[str],
    shells: Sequence[str],
    readings: Mapping[str, Sequence[str]],
) -> list[str]:
    """The columns every time series starts with, up to the readings.

    ``psi_shells``: the shells with a psi column (their ``psi_deg_<shell>`` only when more
    than one); ``shells``: those with deflection columns; ``readings``: shell -> its DOFs.
    """
    cols = ["t", *joint_columns("q", joints), *joint_columns("qdot", joints)]
    cols += ["psi_deg", "link_speed"]
    if len(psi_shells) > 1:
        cols += [PSI_PREFIX + s for s in psi_shells]
    for s in shells:
        cols += shell_columns(s)
    for s, dofs in readings.items():
        cols += reading_columns(s, dofs)
    return cols
