"""The fallback chain and the closed-form path (the module docstring of
:mod:`shellguide.control.controller` lists the chain's steps).

1. the requested solver (the QP on its back-end, or a closed-form strategy followed by the
   limiter);
2. if its answer is rejected: the fallback closed-form strategy (default damped least
   squares), limited to the box;
3. if that fails too: no demand, i.e. the command in the box closest to rest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from shellguide.control.config import ControllerConfig
from shellguide.solvers.closed_form import ClosedFormParameters, ClosedFormSolver
from shellguide.solvers.limiting import limit_to_box
from shellguide.tasks import TaskTerm

__all__ = ["Decision", "FallbackChain"]

Array = NDArray[np.float64]


class Decision(NamedTuple):
    """A command source's outcome: ``qdot`` (``None``: rest), who produced it, why the
    requested solver's answer was not used (``None``: it was), the limiter applied."""

    qdot: Array | None
    label: str
    reason: str | None
    limiter: str


def _describe(exc: BaseException) -> str:
    """``"<Type>: <message>"``, cut and never raising."""
    try:
        text = str(exc)
    except Exception:
        text = "<unprintable>"
    return f"{type(exc).__name__}: {text[:200]}"


class FallbackChain:
    """Closed-form solves of the task groups, limited to the box, and the fallback to rest.

    Parameters
    ----------
    config
        The controller's configuration (strategy, fallback, limiter, their parameters).
    nv
        Number of joint velocities.
    groups
        The terms of each task that closed forms use (one group per task).
    """

    def __init__(
        self, config: ControllerConfig, nv: int, groups: Sequence[Sequence[TaskTerm]]
    ) -> None:
        params = ClosedFormParameters(
            config.damping, config.sigma0, config.svd_tolerance, config.gamma_max
        )
        split = config.split_rotation_translation
        self.primary = (
            None
            if config.solver in ("qp", "sns")
            else ClosedFormSolver(config.solver, params, split=split)
        )
        self.fallback = ClosedFormSolver(config.fallback, params, split=split)
        self.limiter = config.limiter
        self.groups = groups
        self._buffer = np.zeros(nv)

    def closed_form(self, solver: ClosedFormSolver, lower: Array, upper: Array) -> Decision:
        """Solve with ``solver`` and bring the result inside the box; a strategy's failure
        (singular matrix, non-finite result) is a reason, never an exception."""
        out = self._buffer
        try:
            with np.errstate(all="ignore"):
                solver.solve(self.groups, out)
            if not np.all(np.isfinite(out)):
                return Decision(
                    None, solver.name, f"{solver.name} returned a non-finite command", "none"
                )
            qdot, limiter = limit_to_box(out, lower, upper, self.limiter)
        # Any Exception (LinAlgError, ArithmeticError, but also a RuntimeError, TypeError or
        # MemoryError of a strategy or a user task's terms): a reason, never a crash; the
        # chain then ends in rest (configuration mistakes are rejected at construction).
        except Exception as exc:
            return Decision(None, solver.name, f"{solver.name}: {_describe(exc)}", "none")
        return Decision(qdot, solver.name, None, limiter)

    def recover(self, reason: str, lower: Array, upper: Array) -> Decision:
        """Steps 2 and 3: the fallback strategy, else rest; ``reason`` is kept (and extended
        when the fallback fails too)."""
        qdot, label, reason2, limiter = self.closed_form(self.fallback, lower, upper)
        if qdot is None:
            return Decision(None, "rest", f"{reason}; fallback failed: {reason2}", limiter)
        return Decision(qdot, label, reason, limiter)
