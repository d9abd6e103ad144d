"""shellguide: whole-body guidance of serial robots through passive link shells (pHRI).

Quick use::

    import numpy as np
    import shellguide as sg

    robot = sg.load_robot("configs/robot_5dof.yaml")
    ctrl = sg.Controller(robot, solver="qp")
    out = ctrl.step(np.zeros(5), {"link3": np.array([0.01, 0.0, 0.0])}, dt=0.001)
    out.qdot, out.info

Twists are ordered [linear; angular] throughout (Pinocchio's order); see docs/conventions.md.
"""

from importlib import metadata as _metadata

from shellguide.control import SOLVERS, Controller, ControllerConfig, StepInfo, StepResult
from shellguide.core.diagnostics import ActiveBound, Flag
from shellguide.core.errors import (
    BackendNotInstalledError,
    ConcurrentStepError,
    ConfigError,
    FieldError,
    ShellguideError,
    SingularMatrixError,
    UnknownShellError,
)
from shellguide.limits import AccelerationLimit, Limit, LimitSet, PositionLimit, VelocityLimit
from shellguide.model.kinematics import (
    Configuration,
    RobotState,
    ShellKinematics,
    selected_reduced_jacobian,
    shell_jacobian,
    split_rotation_translation,
)
from shellguide.model.loading import load_robot, robot_from_config
from shellguide.model.robot import Robot
from shellguide.model.shells import Shell, reduction_matrix, selection_matrix
from shellguide.solvers.backends import QPBackend, QPResult, available_backends
from shellguide.tasks import PostureTask, ShellTask, Task, TaskTerm, TickContext

try:  # one source of truth: the installed distribution's metadata (pyproject.toml)
    __version__ = _metadata.version("shellguide")
except _metadata.PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "SOLVERS",
    "AccelerationLimit",
    "ActiveBound",
    "BackendNotInstalledError",
    "ConcurrentStepError",
    "ConfigError",
    "Configuration",
    "Controller",
    "ControllerConfig",
    "FieldError",
    "Flag",
    "Limit",
    "LimitSet",
    "PositionLimit",
    "PostureTask",
    "QPBackend",
    "QPResult",
    "Robot",
    "RobotState",
    "Shell",
    "ShellKinematics",
    "ShellTask",
    "ShellguideError",
    "SingularMatrixError",
    "StepInfo",
    "StepResult",
    "Task",
    "TaskTerm",
    "TickContext",
    "UnknownShellError",
    "VelocityLimit",
    "__version__",
    "available_backends",
    "load_robot",
    "reduction_matrix",
    "robot_from_config",
    "selected_reduced_jacobian",
    "selection_matrix",
    "shell_jacobian",
    "split_rotation_translation",
]
