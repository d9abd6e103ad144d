"""Simulation of a person guiding the robot through its shells (paper section 6.2).

* :mod:`shellguide.sim.trajectory`: the quasi-Cartesian hand motion of eqs. 30-33;
* :mod:`shellguide.sim.metrics`: the angle psi and the summary statistics;
* :mod:`shellguide.sim.runner`: run one method, compare several on the same input.
"""

from shellguide.sim.metrics import psi, summarize
from shellguide.sim.runner import RunResult, compare, run_method
from shellguide.sim.trajectory import HandInput, ShellHand

__all__ = [
    "HandInput",
    "RunResult",
    "ShellHand",
    "compare",
    "psi",
    "run_method",
    "summarize",
]
