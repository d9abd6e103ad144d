"""Helpers for the sweep tests (imported as ``tests.sweep.helpers``): tiny sweep files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from tests.helpers import ROOT, SCENARIOS

__all__ = ["ROOT", "SCENARIOS", "write_sweep"]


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
