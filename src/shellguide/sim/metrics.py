"""The angle psi (section 6.3) and the summary statistics of a run.

psi is the angle between the link's Cartesian velocity (the velocity of the shell's reference
point on the link, produced by the commanded ``qdot``) and the shell's motion imparted by the
hand (``Q_l u_d``, signed by the direction of the push). The paper does not say whether the
sign counts; :func:`psi` offers both (see :class:`shellguide.scenarios.scenario.PsiSpec`).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from shellguide.core.style import method_label
from shellguide.sim.guidance_metrics import jitter, mean_deflection, share_at_range

if TYPE_CHECKING:
    from shellguide.scenarios.scenario import Scenario
    from shellguide.sim.result import RunResult

__all__ = [
    "distance_summary",
    "finite_stats",
    "first_stroke",
    "json_safe",
    "psi",
    "summarize",
    "summarize_run",
]

Array = NDArray[np.float64]


def psi(
    velocity: Array,
    direction: Array,
    push: float,
    definition: Literal["line", "direction"] = "line",
    min_speed: float = 1e-6,
) -> float:
    """psi in radians, or NaN where it is undefined.

    Parameters
    ----------
    velocity
        World velocity of the link point (m/s).
    direction
        World direction of the hand's motion, ``Q_l u_d`` (unit vector).
    push
        Signed length of the hand's last move along ``direction`` (its sign gives the sense).
    definition
        ``"line"``: acute angle between ``velocity`` and the line of ``direction`` (0..pi/2).
        ``"direction"``: angle between ``velocity`` and ``sign(push) direction`` (0..pi).
        Either way psi is NaN when ``push == 0``: the hand did not move the shell this tick
        (e.g. before the input's start time), so there is no shell motion to compare with.
    min_speed
        Below this speed (m/s) the velocity has no direction: NaN.

    Notes
    -----
    Computed as ``atan2(|v x u|, v . u)``, accurate near 0 and pi (``arccos`` is not).
    """
    speed = math.sqrt(float(velocity @ velocity))
    if not math.isfinite(speed) or speed < min_speed:
        return math.nan
    vx, vy, vz = float(velocity[0]), float(velocity[1]), float(velocity[2])
    ux, uy, uz = float(direction[0]), float(direction[1]), float(direction[2])
    sin_part = math.sqrt(
        (vy * uz - vz * uy) ** 2 + (vz * ux - vx * uz) ** 2 + (vx * uy - vy * ux) ** 2
    )
    dot = vx * ux + vy * uy + vz * uz
    if push == 0.0:
        return math.nan
    if definition == "line":
        return math.atan2(sin_part, abs(dot))
    if definition == "direction":
        return math.atan2(sin_part, dot if push > 0 else -dot)
    raise ValueError(f"definition must be 'line' or 'direction', got {definition!r}")


def finite_stats(x: Array) -> tuple[float, float, float]:
    """Maximum, mean and RMS of the finite values of ``x`` (NaN if there are none)."""
    ok = x[np.isfinite(x)]
    if ok.size == 0:
        return math.nan, math.nan, math.nan
    return float(ok.max()), float(ok.mean()), float(math.sqrt(float(np.mean(ok * ok))))


def _psi_statistics(
    run: RunResult, moving_fraction: float, first_stroke: NDArray[np.bool_] | None
) -> dict[str, Any]:
    """:func:`summarize`'s psi columns (degrees): the whole run, while moving, first stroke."""
    psi_deg = np.degrees(np.asarray(run.psi, dtype=np.float64))
    max_psi, mean_psi, rms_psi = finite_stats(psi_deg)
    speed = np.asarray(run.speed, dtype=np.float64)
    peak = float(np.max(speed)) if speed.size else 0.0
    moving = speed >= moving_fraction * peak
    max_moving, mean_moving, _ = finite_stats(np.where(moving, psi_deg, np.nan))
    if first_stroke is not None and np.any(first_stroke):
        max_first = finite_stats(np.where(first_stroke, psi_deg, np.nan))[0]
    else:
        max_first = math.nan
    return {
        "max_psi_deg": max_psi,
        "mean_psi_deg": mean_psi,
        "rms_psi_deg": rms_psi,
        "psi_undefined_ticks": int(np.count_nonzero(~np.isfinite(psi_deg))),
        "max_psi_moving_deg": max_moving,
        "mean_psi_moving_deg": mean_moving,
        "moving_fraction": moving_fraction,
        "max_psi_first_stroke_deg": max_first,
        "peak_link_speed_m_s": peak,
    }


def summarize(
    run: RunResult,
    velocity_limit: Array,
    moving_fraction: float = 0.1,
    first_stroke: NDArray[np.bool_] | None = None,
    *,
    ranges: Mapping[str, float] | None = None,
    headline: str | None = None,
) -> dict[str, Any]:
    """The comparison table's row for one run (a :class:`shellguide.sim.runner.RunResult`).

    psi statistics (degrees) exclude the NaN ticks (undefined psi), whose count is reported as
    ``psi_undefined_ticks``. ``max_psi_moving_deg`` / ``mean_psi_moving_deg`` only count ticks
    where the link point's speed is at least ``moving_fraction`` of its peak over the run.
    ``max_psi_first_stroke_deg`` is the maximum over the ticks flagged in ``first_stroke``
    (the hand's first stroke, from neutral to its first reversal: no reversal inside).

    What the person feels (:mod:`shellguide.sim.guidance_metrics`): ``mean_deflection_m``
    of the ``headline`` shell (default: the first driven one), ``share_at_range`` (needs each
    driven shell's ``p_max`` in ``ranges``; NaN without), ``jitter_rad_s``; and
    ``max_psi_by_shell_deg`` / ``mean_psi_by_shell_deg`` for every driven shell.
    """
    solve = np.asarray(run.solve_time, dtype=np.float64) * 1e6
    qdot = np.asarray(run.qdot, dtype=np.float64)
    n = int(np.asarray(run.psi).size)
    deflection = {k: float(np.max(v)) for k, v in run.deflection.items()}
    rotation = {k: float(np.max(np.abs(v))) for k, v in run.rotation.items()}
    force = {
        k: float(np.nanmax(v)) if np.any(np.isfinite(v)) else None
        for k, v in run.spring_force.items()
    }
    limit_ticks = np.asarray(run.limit_active, dtype=bool)
    names = list(run.deflection)
    head = headline if headline is not None else (names[0] if names else None)
    by_shell = {k: np.degrees(v[np.isfinite(v)]) for k, v in run.psi_by_shell.items()}
    out: dict[str, Any] = {
        "ticks": n,
        **_psi_statistics(run, moving_fraction, first_stroke),
        "max_deflection_m": max(deflection.values()) if deflection else 0.0,
        "mean_deflection_m": mean_deflection(run.deflection[head]) if head else math.nan,
        "share_at_range": share_at_range(run.deflection, ranges) if ranges else math.nan,
        "jitter_rad_s": jitter(qdot) if n else math.nan,
        "max_psi_by_shell_deg": {
            k: float(v.max()) if v.size else None for k, v in by_shell.items()
        },
        "mean_psi_by_shell_deg": {
            k: float(v.mean()) if v.size else None for k, v in by_shell.items()
        },
        "max_deflection_by_shell_m": deflection,
        "max_rotation_by_shell_rad": rotation,
        "max_spring_force_by_shell_n": force,
        "clamps": int(sum(int(c.sum()) for c in run.clamps.values())),
        "clamps_by_shell": {k: int(c.sum()) for k, c in run.clamps.items()},
        "limit_active_share": float(np.mean(limit_ticks)) if n else 0.0,
        "active_limit_ticks": {k: int(v) for k, v in sorted(run.limit_counts.items())},
        "max_velocity_ratio": float(np.max(np.abs(qdot) / velocity_limit)) if n else 0.0,
        "fallback_ticks": int(np.count_nonzero(run.fallback)),
        "solvers": dict(Counter(run.solver)),
        "statuses": dict(run.status_counts),
        "median_solve_time_us": float(np.median(solve)) if n else math.nan,
        "p99_solve_time_us": float(np.percentile(solve, 99)) if n else math.nan,
    }
    out.update(distance_summary(run))
    return out


def distance_summary(run: RunResult) -> dict[str, Any]:
    """``min_distance_m`` and ``ticks_constrained`` of a run that checks collision geometry
    (:func:`summarize`), else nothing."""
    if run.min_distance is None:
        return {}
    distance = np.asarray(run.min_distance, dtype=np.float64)
    active = run.collision_active
    return {
        "min_distance_m": float(distance.min()) if distance.size else math.inf,
        "ticks_constrained": int(np.count_nonzero(active)) if active is not None else 0,
    }


def first_stroke(scenario: Scenario, t: Array) -> NDArray[np.bool_] | None:
    """Ticks of the psi shell's first stroke, ``start < t <= start + 1 / (4 f)`` (eq. 30).

    ``None`` when the psi shell has no harmonic input with an amplitude and a frequency.
    """
    for inp in scenario.spec.inputs:
        harmonic = inp.type == "harmonic" and bool(inp.amplitude) and bool(inp.frequency)
        if inp.shell == scenario.psi_shell and harmonic and inp.frequency is not None:
            end = inp.start + 0.25 / inp.frequency
            return (t > inp.start) & (t <= end + 1e-12)
    return None


def summarize_run(scenario: Scenario, run: RunResult) -> dict[str, Any]:
    """The table's row of ``run`` on ``scenario``, the same for every plant (JSON-safe).

    :func:`summarize` with the scenario's settings (velocity limits, moving fraction, first
    stroke, every driven shell's ``p_max``, the psi shell as headline), then the method's
    label and solver, the run's wall time, the psi settings and the rotation psi of the psi
    shell. Undefined statistics (NaN) become ``None``.
    """
    robot, spec = scenario.robot, scenario.spec
    out = summarize(
        run,
        robot.velocity_limit,
        float(spec.psi.moving_fraction),
        first_stroke(scenario, run.t),
        ranges={s: robot.shell(s).range_translation for s in run.deflection},
        headline=scenario.psi_shell,
    )
    label = next((m.label for m in spec.methods if m.name == run.method), None)
    solver = scenario.method(run.method).solver
    out["label"] = method_label(run.method, label, solver)
    out["solver"] = solver
    out["wall_time_s"] = run.wall_time
    out["psi_definition"] = spec.psi.definition
    out["psi_shell"] = scenario.psi_shell
    rot = np.degrees(run.psi_rotation_by_shell.get(scenario.psi_shell, np.zeros(0)))
    rot = rot[np.isfinite(rot)]
    out["max_psi_rotation_deg"] = float(rot.max()) if rot.size else None
    out["mean_psi_rotation_deg"] = float(rot.mean()) if rot.size else None
    return json_safe(out)


def json_safe(summary: dict[str, Any]) -> dict[str, Any]:
    """``summary`` with its non-finite floats replaced by ``None`` (JSON has no NaN)."""
    for key, value in summary.items():
        if isinstance(value, float) and not math.isfinite(value):
            summary[key] = None
    return summary
