"""``simulation: kinematic | physics`` for the command line: which model runs, what it adds.

The CLI calls :func:`check` on every scenario before any work, :func:`simulate` per method,
:func:`extra_files` while writing a scenario's results and prints :func:`notes`. A kinematic
scenario without ``--physics`` goes through :func:`shellguide.sim.runner.run_method` exactly
as before; nothing here imports MuJoCo until a physics run is asked for.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from shellguide.scenarios.scenario import Scenario
from shellguide.sim.runner import RunResult

__all__ = [
    "FORCE_COLUMNS",
    "STOP_NOTE_SHARE",
    "check",
    "extra_files",
    "format_force_table",
    "notes",
    "simulate",
    "uses_physics",
]

#: A run whose shell spends more than this share of it at a stop gets a note.
STOP_NOTE_SHARE = 0.01

#: (summary key, header, format) of the force table printed for physics runs.
FORCE_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("hand_force_mean_n", "mean F [N]", "{:.2f}"),
    ("hand_force_rms_n", "RMS F [N]", "{:.2f}"),
    ("hand_force_max_n", "max F [N]", "{:.2f}"),
    ("person_work_j", "work [J]", "{:.3f}"),
    ("person_positive_work_j", "work in [J]", "{:.3f}"),
    ("stop_time_share", "at stop", "{:.1%}"),
    ("max_psi_deg", "max psi", "{:.2f}"),
    ("mean_psi_deg", "mean psi", "{:.2f}"),
    ("mean_psi_measured_deg", "mean psi meas.", "{:.2f}"),
    ("energy_residual_ratio", "energy resid.", "{:.2%}"),
)


def uses_physics(scenario: Scenario, force: bool = False) -> bool:
    """Whether ``scenario`` runs in MuJoCo (its ``simulation`` field, or ``--physics``)."""
    return force or scenario.spec.simulation == "physics"


def check(scenario: Scenario, force: bool = False) -> None:
    """Validate the physics block of a scenario that will run in MuJoCo (ConfigError)."""
    if uses_physics(scenario, force):
        import importlib.util

        from shellguide.physics.validate import check_physics

        if importlib.util.find_spec("mujoco") is None:
            from shellguide.core.errors import ConfigError

            msg = "physics runs need MuJoCo: pip install 'shellguide[physics]' (or make physics)"
            raise ConfigError(scenario.file, [(["simulation"], msg)])

        check_physics(scenario)


def simulate(
    scenario: Scenario,
    method: str,
    *,
    physics: bool = False,
    progress: Callable[[int], None] | None = None,
    frames: int | None = None,
) -> RunResult:
    """Run one method with the scenario's model (``physics=True`` forces MuJoCo)."""
    if not uses_physics(scenario, physics):
        from shellguide.sim.runner import run_method

        return run_method(scenario, method, progress=progress)
    from shellguide.physics.physics_runner import run_physics

    return run_physics(scenario, method, progress=progress, frames=frames)


def extra_files(
    scenario: Scenario, results: Mapping[str, RunResult], *, plots: bool, messages: list[str]
) -> Callable[[Path], None] | None:
    """The writer of the physics runs' force plots and pictures, or ``None`` if none ran.

    Rendering problems are appended to ``messages`` (one line) instead of raising.
    """
    if "shellguide.physics.physics_runner" not in sys.modules:
        return None  # no physics run happened (and MuJoCo, maybe not installed, stays unloaded)
    from shellguide.physics.physics_runner import PhysicsRunResult

    physics = {m: r for m, r in results.items() if isinstance(r, PhysicsRunResult)}
    if not physics:
        return None

    def write(stage: Path) -> None:  # the force figures: shellguide.results.plots.write_plots
        wanted = {m: r for m, r in physics.items() if r.frames and r.physics_model is not None}
        if not wanted:
            return
        from shellguide.core.io import atomic_write_bytes
        from shellguide.physics.render import RenderUnavailableError, render_frames, strip_png

        for m, r in wanted.items():
            assert r.physics_model is not None
            try:
                images = render_frames(r.physics_model, r.frames, scenario.spec.physics.render)
            except RenderUnavailableError as exc:
                messages.append(str(exc))
                return
            labels = [f"t = {float(r.t[k]):.2f} s" for k, *_ in r.frames]
            atomic_write_bytes(stage / f"frames_{m}.png", strip_png(images, labels))

    return write


def format_force_table(scenario: str, summaries: Mapping[str, Mapping[str, Any]]) -> str:
    """The per-method force table of physics runs (empty string if there are none)."""
    from shellguide.results.report import format_table

    physics = {m: s for m, s in summaries.items() if s.get("simulation") == "physics"}
    if not physics:
        return ""
    return format_table(scenario, physics, FORCE_COLUMNS, ": physics (force the person spends)")


def notes(scenario: Scenario, results: Mapping[str, RunResult]) -> list[str]:
    """One line per diverged run and per run with a shell at its stop for long."""
    out: list[str] = []
    for m, r in results.items():
        s = r.summary
        if s.get("diverged"):
            out.append(f"{scenario.name}/{m}: simulation stopped: {s['diverged']}")
        for shell, share in (s.get("stop_time_share_by_shell") or {}).items():
            if share > STOP_NOTE_SHARE:
                out.append(
                    f"{scenario.name}/{m}: shell {shell} at its stop for {share:.0%} of the run"
                )
    return out
