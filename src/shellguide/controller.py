"""Former home of the controller; it now lives in :mod:`shellguide.control` (re-exported)."""

from shellguide.control import SOLVERS, Controller, ControllerConfig, StepInfo, StepResult

__all__ = ["SOLVERS", "Controller", "ControllerConfig", "StepInfo", "StepResult"]
