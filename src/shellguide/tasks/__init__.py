"""Tasks: the least-squares terms that the QP and the closed-form strategies share.

* :mod:`shellguide.tasks.task`: the protocol (:class:`Task`, :class:`TaskTerm`,
  :class:`TickContext`);
* :mod:`shellguide.tasks.shell`: a shell's rotation and translation terms (eqs. 23-26, 28);
* :mod:`shellguide.tasks.axial`: a pushed shell's unsensed (axial) motion kept small (QP only);
* :mod:`shellguide.tasks.posture`: the optional posture pull (QP only);
* :mod:`shellguide.tasks.stack`: the terms stacked for the QP.
"""

from shellguide.tasks.axial import AxialTask
from shellguide.tasks.posture import PostureTask
from shellguide.tasks.shell import ShellTask
from shellguide.tasks.stack import TermStack
from shellguide.tasks.task import Task, TaskTerm, TickContext

__all__ = ["AxialTask", "PostureTask", "ShellTask", "Task", "TaskTerm", "TermStack", "TickContext"]
