"""The default QP's issue-20 terms: their default values and which configuration uses them.

``ControllerConfig.relative_damping``, ``reading_time_constant`` and ``shell_yield`` are
``None`` by default: on, with the values below, for the QP's ``direction`` objective (the
default controller), off for the closed forms, SNS and the ``least_squares`` QP (whose outputs
stay the paper's and issue 10's). docs/guidance.md measures the values.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shellguide.control.controller_config import ControllerConfig

__all__ = [
    "READING_TIME_CONSTANT",
    "RELATIVE_DAMPING",
    "SHELL_YIELD",
    "reading_time_constant",
    "relative_damping",
    "shell_yield",
]

#: The default QP's relative damping ``rho`` (``relative_damping``; docs/guidance.md).
RELATIVE_DAMPING = 0.45
#: The default QP's reading low-pass time constant (s; ``reading_time_constant``).
READING_TIME_CONSTANT = 0.005

#: The default QP's shell-yield ratio (``shell_yield``; docs/guidance.md).
SHELL_YIELD = 0.25


def _is_default_qp(cfg: ControllerConfig) -> bool:
    return cfg.solver == "qp" and cfg.objective == "direction"


def _in_effect(given: float | None, default: float, cfg: ControllerConfig) -> float:
    """``given``, or ``default`` for the default QP and 0 (off) for any other configuration."""
    if given is None:
        return default if _is_default_qp(cfg) else 0.0
    return float(given)


def relative_damping(cfg: ControllerConfig) -> float:
    """The QP's relative damping ``rho`` in effect (0: the QP uses ``damping``)."""
    if cfg.solver != "qp":
        return 0.0
    return _in_effect(cfg.relative_damping, RELATIVE_DAMPING, cfg)


def shell_yield(cfg: ControllerConfig) -> float:
    """The QP's shell-yield ratio in effect (0: off)."""
    if cfg.solver != "qp":
        return 0.0
    return _in_effect(cfg.shell_yield, SHELL_YIELD, cfg)


def reading_time_constant(cfg: ControllerConfig) -> float:
    """The readings' low-pass time constant in effect (s; 0: off)."""
    return _in_effect(cfg.reading_time_constant, READING_TIME_CONSTANT, cfg)
