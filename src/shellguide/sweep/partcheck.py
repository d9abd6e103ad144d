"""``--resume``'s check of every part on disk against the plan (issue 21 item 5).

A part is trusted only when it is a readable Parquet table written by this sweep (its
``shellguide.sweep`` metadata names the plan's digest), has the columns a part of this plan
has (``cell``, the parameter columns and ``error``; a timing part ``cell`` and ``worker``),
and every row's cell index lies in ``0..n_cells-1``; the parameters of its rows (of
:data:`ROWS_CHECKED` of them in a larger part) are those the plan gives their cells. A part
that fails is moved to ``DIR/rejected/`` (with its timing partner) and named in a one-line
warning; its cells are run again. The final ``results.parquet`` is checked the same way.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from shellguide.sweep.plan import SweepPlan

__all__ = ["META_KEY", "check_parts", "part_metadata", "problem_of"]

#: Rows of a part whose parameters are compared with the plan's (all of a smaller part; of a
#: larger one these many, evenly spaced, both ends included: drawing one random pose alone
#: took 0.12 ms, too much for every row of a million).
ROWS_CHECKED = 64

#: Schema metadata key of every part and final table: ``{"name": ..., "digest": ...}``.
META_KEY = b"shellguide.sweep"


def part_metadata(plan_name: str, digest: str) -> dict[bytes, bytes]:
    """The schema metadata that marks a table as written by the sweep ``digest``."""
    return {META_KEY: json.dumps({"name": plan_name, "digest": digest}).encode()}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _digest_problem(table: pa.Table, plan: SweepPlan) -> str | None:
    meta = (table.schema.metadata or {}).get(META_KEY)
    try:
        digest = json.loads(meta)["digest"] if meta is not None else None
    except (ValueError, TypeError, KeyError):
        digest = None
    if digest != plan.digest:
        return "not written by this sweep (no or another digest in its metadata)"
    return None


def problem_of(path: Path, plan: SweepPlan, kind: str) -> str | None:
    """Why the part ``path`` (``kind`` ``results`` or ``timing``) cannot be trusted, or None."""
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        return f"unreadable ({' '.join(str(exc).split())[:120]})"
    if problem := _digest_problem(table, plan):
        return problem
    needed = ["cell", *plan.param_columns, "error"] if kind == "results" else ["cell", "worker"]
    missing = [c for c in needed if c not in table.column_names]
    if missing:
        return f"lacks the columns {missing}"
    if not pa.types.is_integer(table.column("cell").type):
        return f"its 'cell' column is {table.column('cell').type}, not whole numbers"
    cells = table.column("cell").to_pylist()
    bad = [c for c in cells if c is None or not 0 <= c < plan.n_cells]
    if bad:
        return f"cell {bad[0]} is not a cell of this sweep (0..{plan.n_cells - 1})"
    if kind == "timing":
        return None
    columns = {c: table.column(c).to_pylist() for c in plan.param_columns}
    n = len(cells)
    rows = (
        range(n)
        if n <= ROWS_CHECKED
        else {round(k * (n - 1) / (ROWS_CHECKED - 1)) for k in range(ROWS_CHECKED)}
    )
    for row in sorted(rows):
        cell = cells[row]
        want = plan.params(cell)
        for name, value in want.items():
            if not _same(columns[name][row], value):
                return f"cell {cell} has {name}={columns[name][row]!r}, the plan {value!r}"
    return None


def _move_aside(path: Path, out: Path) -> Path:
    target = out / "rejected" / path.name
    target.parent.mkdir(exist_ok=True)
    os.replace(path, target)
    return target


def check_parts(out: Path, plan: SweepPlan, warn: Callable[[str], None]) -> int:
    """Check the final table and every part of ``out``; move bad ones aside; return how many.

    ``warn`` receives one line per part moved.
    """
    moved = 0
    final = out / "results.parquet"
    candidates = [(final, "results")] if final.is_file() else []
    candidates += [(p, "results") for p in sorted((out / "parts").glob("results-*.parquet"))]
    candidates += [(p, "timing") for p in sorted((out / "parts").glob("timing-*.parquet"))]
    for path, kind in candidates:
        if not path.exists():  # moved with its partner already
            continue
        problem = problem_of(path, plan, kind)
        if problem is None:
            continue
        moved += 1
        target = _move_aside(path, out)
        warn(f"warning: {path}: {problem}; moved to {target}, its cells will run again")
        if kind == "results":
            partner = (
                path.with_name("timing-" + path.name.removeprefix("results-"))
                if path.parent.name == "parts"
                else out / "timing.parquet"
            )
            if partner.exists():
                _move_aside(partner, out)
    return moved
