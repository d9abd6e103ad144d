"""Helpers for the sweep tests: tiny sweep files written to tmp_path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


def write_sweep(tmp: Path, axes: dict[str, Any], **top: Any) -> Path:
    """A sweep over paper_trajectory1 cut to ``duration`` (default 40 ticks)."""
    data: dict[str, Any] = {
        "scenario": str(SCENARIOS / "paper_trajectory1.yaml"),
        "set": {"duration": 0.04},
        "axes": axes,
    }
    data.update(top)
    path = tmp / "sweep.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
