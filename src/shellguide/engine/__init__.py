"""The compiled engine: the whole default tick of :meth:`shellguide.Controller.step` in numba.

:func:`attach` gives a controller its compiled tick when ``ControllerConfig.engine`` is
``"compiled"`` and the engine supports its configuration
(:func:`shellguide.engine.pack.unsupported`: the QP on daqp with the default tasks and
limits; anything else, such as user tasks or limits, SNS, the closed forms, another back-end
or a time budget, runs the Python path). ``StepInfo.engine`` says which ran. The Python path
is the reference: ``tests/engine/test_parity.py`` requires the same command to 1e-12 rad/s
and the same flags. docs/performance.md measures both.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from shellguide.control.controller import Controller
    from shellguide.engine.runner import CompiledTick

__all__ = ["attach", "reason_for_python"]


def reason_for_python(ctrl: Controller) -> str | None:
    """Why ``ctrl`` runs the Python path (``None``: it runs the compiled engine)."""
    if ctrl.config.engine != "compiled":
        return "engine='python'"
    from shellguide.engine.pack import unsupported

    return unsupported(ctrl)


def attach(ctrl: Controller, result_type: Any) -> CompiledTick | None:
    """The compiled tick of ``ctrl``, or ``None`` when it runs the Python path."""
    if reason_for_python(ctrl) is not None:
        return None
    from shellguide.engine.runner import CompiledTick

    return CompiledTick(ctrl, result_type)
