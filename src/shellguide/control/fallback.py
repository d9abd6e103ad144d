"""The fallback chain (the module docstring of :mod:`shellguide.control.controller` lists
the chain's steps).

1. the requested strategy (:data:`shellguide.solvers.strategy.STRATEGIES`: the QP on its
   back-end, SNS, or a closed form followed by the limiter);
2. if its answer is rejected: the fallback closed-form strategy (default damped least
   squares), limited to the box;
3. if that fails too: no demand, i.e. the command in the box closest to rest.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from shellguide.solvers.strategy import Answer, ClosedFormStrategy, StrategyInputs

__all__ = ["Decision", "FallbackChain"]

Array = NDArray[np.float64]

#: A command source's outcome (the strategies' :class:`~shellguide.solvers.strategy.Answer`).
Decision = Answer


class FallbackChain:
    """Steps 2 and 3 of the chain: the fallback closed form, limited to the box, else rest.

    Parameters
    ----------
    fallback
        The fallback closed form's name (``ControllerConfig.fallback``).
    inputs
        The controller's :class:`~shellguide.solvers.strategy.StrategyInputs`.
    """

    def __init__(self, fallback: str, inputs: StrategyInputs) -> None:
        self.fallback = ClosedFormStrategy(fallback, inputs)

    def recover(self, reason: str, lower: Array, upper: Array) -> Decision:
        """Steps 2 and 3: the fallback strategy, else rest; ``reason`` is kept (and extended
        when the fallback fails too)."""
        answer = self.fallback.solve(lower, upper)
        if answer.qdot is None:
            reason = f"{reason}; fallback failed: {answer.reason}"
            return Answer(None, "rest", reason, answer.limiter)
        return Answer(answer.qdot, answer.label, reason, answer.limiter)
