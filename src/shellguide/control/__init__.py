"""The controller, split by job.

* :mod:`~shellguide.control.controller_config`: :class:`ControllerConfig`, the one parameter schema;
* :mod:`~shellguide.control.gate`: input checks, sanitising, the clock, stale input;
* :mod:`~shellguide.control.fallback`: the closed-form path and the fallback chain;
* :mod:`~shellguide.control.result`: :class:`StepResult` and :class:`StepInfo`;
* :mod:`~shellguide.control.wiring`: tasks, limits and diagnostic labels from the config;
* :mod:`~shellguide.control.controller`: :class:`Controller`, whose ``step`` is the tick.
"""

from shellguide.control.controller import Controller
from shellguide.control.controller_config import SOLVERS, ControllerConfig
from shellguide.control.result import StepInfo, StepResult

__all__ = ["SOLVERS", "Controller", "ControllerConfig", "StepInfo", "StepResult"]
