"""How much each unspecified simulation choice moves psi (docs/reproduction.md, "Sensitivity").

The paper leaves the sampling period, ``p_max``, the reading-to-velocity gain, the shell's
place on link 3, the limiter and the definition of psi unspecified. This module reruns
scenarios with one choice changed at a time and tabulates psi per method.

Run from the repository root::

    .venv/bin/python -m benchmarks.sensitivity --out docs/sensitivity_tables.md
"""

from __future__ import annotations

import argparse
import math
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from shellguide.core.io import atomic_write_text
from shellguide.model.robot_file import load_yaml
from shellguide.scenarios.overrides import (
    apply_overrides,  # re-exported: the one dotted-path module
)
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import compare

__all__ = ["VARIANTS", "apply_overrides", "run_variants"]

#: (name, {dotted path: value}) of the choices studied; the baseline changes nothing.
VARIANTS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("baseline", {}),
    ("dt = 0.5 ms", {"dt": 0.0005}),
    ("dt = 5 ms", {"dt": 0.005}),
    ("p_max = 30 mm", {"shells.link3.range_translation": 0.03}),
    ("p_max = 60 mm", {"shells.link3.range_translation": 0.06}),
    ("gain = 25 1/s", {"shells.link3.gain_translation": 25.0}),
    ("gain = 100 1/s", {"shells.link3.gain_translation": 100.0}),
    ("shell point 0.10 m", {"shells.link3.point": [0.0, 0.0, 0.10]}),
    ("shell point 0.30 m", {"shells.link3.point": [0.0, 0.0, 0.30]}),
    ("damping 0.01", {"controller.damping": 0.01}),
    ("damping 0.5", {"controller.damping": 0.5}),
    ("limiter scale", {"controller.limiter": "scale"}),
    ("hand holds rotation", {"inputs.0.hold_rotation": True}),
    ("psi signed", {"psi.definition": "direction"}),
)


def run_variants(
    scenario_files: Sequence[Path],
    variants: Sequence[tuple[str, dict[str, Any]]] = VARIANTS,
) -> list[dict[str, Any]]:
    """Rows ``{scenario, variant, method, summary}`` for every combination."""
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for file in scenario_files:
            base = load_yaml(file)
            base["robot"] = str((Path(file).parent / base["robot"]).resolve())
            for name, overrides in variants:
                path = Path(tmp) / f"{Path(file).stem}.yaml"
                path.write_text(yaml.safe_dump(apply_overrides(base, overrides)))
                scenario = load_scenario(path)
                for method, result in compare(scenario).items():
                    rows.append(
                        {
                            "scenario": scenario.name,
                            "variant": name,
                            "method": method,
                            "summary": result.summary,
                        }
                    )
    return rows


def _cell(value: Any) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.1f}"


def to_markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """One table per scenario: variant x method, cells ``first stroke / max / mean`` psi (deg)."""
    out: list[str] = []
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    for sc in scenarios:
        sub = [r for r in rows if r["scenario"] == sc]
        methods = list(dict.fromkeys(r["method"] for r in sub))
        variants = list(dict.fromkeys(r["variant"] for r in sub))
        out.append(f"### {sc}\n")
        out.append(
            "psi in degrees: max over the first stroke / max over the run / mean; "
            "clamps; share of ticks with a limit active.\n"
        )
        out.append("| variant | " + " | ".join(methods) + " |")
        out.append("|---|" + "---|" * len(methods))
        for v in variants:
            cells = []
            for m in methods:
                s = next(r["summary"] for r in sub if r["variant"] == v and r["method"] == m)
                cells.append(
                    f"{_cell(s['max_psi_first_stroke_deg'])} / {_cell(s['max_psi_deg'])} / "
                    f"{_cell(s['mean_psi_deg'])}; {s['clamps']}; {s['limit_active_share']:.0%}"
                )
            out.append(f"| {v} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: tabulate the variants for the paper's trajectories."""
    root = Path(__file__).resolve().parents[1]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "scenarios",
        nargs="*",
        type=Path,
        default=[root / "scenarios" / f"paper_trajectory{i}.yaml" for i in (1, 2, 3)],
    )
    parser.add_argument("--out", type=Path, help="write the markdown tables here")
    args = parser.parse_args(argv)
    text = (
        "# Sensitivity of psi to the simulation's open choices\n\n"
        "Generated by `python -m benchmarks.sensitivity` (one change at a time from each "
        "scenario file; see docs/reproduction.md).\n\n" + to_markdown(run_variants(args.scenarios))
    )
    if args.out:
        atomic_write_text(args.out, text + "\n")
    print(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
