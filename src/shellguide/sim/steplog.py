"""What the controller said each tick, recorded the same way by every runner.

The kinematic runner (:mod:`shellguide.sim.runner`) and the physics runner
(:mod:`shellguide.physics.physics_runner`) both keep, per tick, four fields of
:class:`~shellguide.StepInfo` as :class:`~shellguide.sim.history.History` columns and two as
text lists, and count the active limits and the statuses over the run.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from shellguide.control.result import StepInfo
from shellguide.sim.history import History

__all__ = ["StepLog"]


class StepLog:
    """The per-tick record of :class:`~shellguide.StepInfo` in a run.

    Declares the columns ``limit_active``, ``n_active``, ``fallback`` and ``solve_time`` on
    ``hist`` (read them from ``hist``'s column mapping after the run); :attr:`solvers` and
    :attr:`active_names` hold one string per tick, :attr:`limit_counts` and
    :attr:`status_counts` the totals.
    """

    def __init__(self, hist: History) -> None:
        hist.column("limit_active", dtype=bool, fill=0)
        hist.column("n_active", dtype=np.int64, fill=0)
        hist.column("fallback", dtype=bool, fill=0)
        self._cols = hist.column("solve_time")
        self.solvers: list[str] = []
        self.active_names: list[str] = []
        self.limit_counts: Counter[str] = Counter()
        self.status_counts: Counter[str] = Counter()

    def record(self, k: int, info: StepInfo) -> None:
        """Record tick ``k``'s ``info`` (the history has room for row ``k``)."""
        cols, active = self._cols, info.active_limits
        cols["limit_active"][k] = bool(active)
        cols["n_active"][k] = len(active)
        self.limit_counts.update(active)
        self.active_names.append(";".join(active) if active else "")
        self.status_counts[info.status] += 1
        cols["fallback"][k] = info.fallback
        cols["solve_time"][k] = info.solve_time
        self.solvers.append(info.solver)
