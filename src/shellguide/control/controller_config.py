"""The controller's parameters: the one definition, its validation and its mapping form.

:class:`ControllerConfig` is the only place the controller's parameters and their checks are
defined. The scenario files' ``controller:`` blocks (and each method's overrides) are read with
:meth:`ControllerConfig.from_mapping`, so a wrong key or value gets the same message in a file
as in Python; every problem is a :class:`~shellguide.core.errors.FieldError` whose ``path`` names
the field. Every field is documented in docs/api.md.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from shellguide.control.obstacle_fields import check_obstacle_fields
from shellguide.control.weights_field import (
    check_weights,
    resolve_shell_weights,
    shell_weights,
    weights_from_mapping,
)
from shellguide.core.errors import FieldError, short_repr
from shellguide.core.numbers import is_finite_real, is_real, real_float
from shellguide.model.shells import WEIGHT_KEYS
from shellguide.solvers.limiting import LIMITERS
from shellguide.solvers.strategy import STRATEGIES

if TYPE_CHECKING:
    from shellguide.solvers.backends import QPBackend

__all__ = [
    "OBJECTIVES",
    "SOLVERS",
    "WEIGHT_KEYS",
    "ControllerConfig",
    "ObjectiveName",
    "is_finite_real",
    "is_real",
    "real_float",
    "resolve_shell_weights",
    "shell_weights",
]

#: Every value ``solver=`` accepts: the QP, Saturation in the Null Space, the closed forms
#: (the registry :data:`shellguide.solvers.strategy.STRATEGIES`, in its order).
SOLVERS: tuple[str, ...] = tuple(STRATEGIES)

#: The QP's objectives (docs/guidance.md).
ObjectiveName = Literal["direction", "least_squares"]
OBJECTIVES: tuple[ObjectiveName, ...] = ("direction", "least_squares")


#: The tick's engines (``ControllerConfig.engine``).
ENGINES: tuple[str, ...] = ("compiled", "python")


EngineName = Literal["compiled", "python"]


def default_engine() -> EngineName:
    """``ControllerConfig.engine``'s default: ``$SHELLGUIDE_ENGINE``, else ``"compiled"``
    (a wrong value is reported by the field's check)."""
    return os.environ.get("SHELLGUIDE_ENGINE", "compiled")  # type: ignore[return-value]


_TEXT_FIELDS = ("solver", "backend", "limiter", "fallback", "objective", "engine")
_NEVER_FAILING = sorted(name for name, spec in STRATEGIES.items() if spec.never_fails)


@dataclass(frozen=True)
class ControllerConfig:
    """Controller parameters (defaults as in docs/conventions.md; every field in docs/api.md).

    Attributes
    ----------
    solver
        ``"qp"``, ``"sns"`` (Saturation in the Null Space, Flacco et al. 2015: the shell tasks
        in priority order, translations first, under the same box) or a closed-form strategy:
        ``inverse``, ``pseudo_inverse``, ``dls``, ``jacobian_transpose``, ``svd``,
        ``damped_svd``, ``variable_damping_svd``, ``sdls``.
    objective
        The QP's shell objective: ``"direction"`` (default: translation error split along and
        across the push, weighted by each shell's ``weight_along`` / ``weight_across``) or
        ``"least_squares"`` (the plain weighted least squares). docs/guidance.md.
    axial
        Keep each pushed shell's point from moving along what the shell cannot sense (its
        link axis), with each shell's ``weight_axial`` (QP only). ``None`` (default): on for
        the ``direction`` objective, off for ``least_squares``.
    backend
        QP back-end: a name (``daqp``, ``proxqp``, ``osqp``, ``quadprog``, any qpsolvers
        solver) or a :class:`~shellguide.solvers.backends.QPBackend` instance (it then belongs
        to one controller: back-ends keep state between ticks).
    damping
        ``lambda^2``: damping of eqs. 9/19/29 and the QP's regularisation (paper: 0.1).
    weights
        Per-shell QP weights overriding the robot file: ``{shell: (translation, rotation)}``
        or ``{shell: {translation, rotation, along, across, axial}}`` (a key left out, or
        ``None``, keeps the robot file's weight).
    direct_rotations
        Map each shell's rotation reading to its aligned joint (eq. 28).
    direct_rotation_gain
        ``eta`` of eq. 28 (1/s); default: each shell's rotation gain.
    split_rotation_translation
        Closed form only: solve rotation and translation separately and sum (eqs. 25-27);
        ``False`` solves the stacked ``W_i`` of eq. 23.
    limiter
        How closed-form outputs are brought inside the limits: ``"clip"`` per joint or
        ``"scale"`` (direction-keeping, falls back to clipping).
    fallback
        Closed-form strategy used when the requested solver fails.
    sigma0, svd_tolerance, gamma_max
        Variable-damping threshold (eq. 29), zero threshold of eq. 17, SDLS clamp (rad/s).
    position_limit_gain
        Fraction of the distance to a position limit one tick may cover.
    position_limit_return
        Whether a joint beyond a position limit is driven back inside with no demand
        (``True``, mink's behaviour) or only kept from going further (``False``: the robot
        never moves by itself).
    posture_weight, posture_gain, posture_reference
        Optional low-weight posture task of the QP (weight 0 disables it).
    time_budget
        Optional QP solve budget in seconds; a slower solve is replaced by the fallback.
    input_timeout
        Optional: a shell whose last fresh reading is older than this (s) makes no demand;
        when no shell has a fresh reading, the robot decelerates to rest.
    bound_tolerance
        A QP solution is accepted if within this of the box (rad/s), then clipped exactly.
    relative_damping, reading_time_constant, shell_yield
        The default QP's issue-20 terms (docs/guidance.md): ``lambda^2`` as a fraction
        ``rho`` of each pushed shell's gain along its push (:mod:`shellguide.tasks.damping`,
        replacing ``damping`` in the QP); the readings' low-pass ``tau`` in s
        (:mod:`shellguide.control.reading_filter`); the ratio under which an un-pushed shell
        yields to a larger push (:mod:`shellguide.tasks.dominance`). ``None`` (default): on
        for the QP's ``direction`` objective with the values of
        :mod:`shellguide.control.guidance_defaults`, off for the closed forms, SNS and
        ``least_squares``; ``0``: off.
    engine
        ``"compiled"`` (default): the tick runs in :mod:`shellguide.engine` (numba) where
        the engine supports the configuration, else in Python; ``"python"``: always in
        Python (the reference). The environment variable ``SHELLGUIDE_ENGINE`` sets the
        default (:func:`default_engine`). ``StepInfo.engine`` says which ran.
    obstacles, safety_distance, influence_distance, damper_gain, frames
        Collision avoidance, frame tasks: :mod:`shellguide.control.obstacle_fields`.

    Raises
    ------
    FieldError
        (a ``ValueError``) naming the field and what would be valid;
        :class:`~shellguide.core.errors.BackendNotInstalledError` for a back-end name that is not
        installed.
    """

    solver: str = "qp"
    objective: ObjectiveName = "direction"
    axial: bool | None = None
    backend: str | QPBackend = "daqp"
    damping: float = 0.1
    weights: Mapping[str, Sequence[float | None] | Mapping[str, float | None]] = field(
        default_factory=dict
    )
    direct_rotations: bool = False
    direct_rotation_gain: float | None = None
    split_rotation_translation: bool = True
    limiter: Literal["clip", "scale"] = "clip"
    fallback: str = "dls"
    sigma0: float = 1.0
    svd_tolerance: float = 1e-6
    gamma_max: float = math.pi / 4
    position_limit_gain: float = 0.5
    position_limit_return: bool = False
    posture_weight: float = 0.0
    posture_gain: float = 1.0
    posture_reference: Sequence[float] | None = None
    time_budget: float | None = None
    input_timeout: float | None = None
    bound_tolerance: float = 1e-6
    relative_damping: float | None = None
    reading_time_constant: float | None = None
    shell_yield: float | None = None
    engine: EngineName = field(default_factory=lambda: default_engine())
    obstacles: Sequence[Any] = ()
    safety_distance: float | None = None
    influence_distance: float | None = None
    damper_gain: float | None = None
    frames: Sequence[Mapping[str, Any]] = ()

    def __post_init__(self) -> None:
        if isinstance(self.weights, Mapping) and any(
            isinstance(w, Mapping) for w in self.weights.values()
        ):  # {shell: {translation, rotation}} as in a scenario file
            try:
                object.__setattr__(self, "weights", weights_from_mapping(self.weights))
            except FieldError as exc:
                raise FieldError(("weights", *exc.path), str(exc)) from None
        _check_choices(self)
        _check_numbers(self)
        check_weights(self.weights)
        check_obstacle_fields(self)
        if self.objective not in OBJECTIVES:
            raise FieldError(
                ("objective",),
                f"objective must be one of {list(OBJECTIVES)}, got {self.objective!r}",
            )
        if self.axial is not None and not isinstance(self.axial, (bool, np.bool_)):
            raise FieldError(("axial",), f"axial must be true, false or null, got {self.axial!r}")
        whole_body = self.solver in STRATEGIES and STRATEGIES[self.solver].whole_body
        if self.posture_weight > 0 and not whole_body:
            raise FieldError(
                ("posture_weight",),
                f"posture_weight > 0 needs solver='qp': the closed-form strategy "
                f"{self.solver!r} has no posture term",
            )
        if whole_body and isinstance(self.backend, str):
            from shellguide.solvers.backends import available_backends

            if self.backend not in available_backends():
                from shellguide.core.errors import BackendNotInstalledError

                raise BackendNotInstalledError(self.backend, available_backends())

    @classmethod
    def field_names(cls) -> list[str]:
        """The parameters' names, in definition order."""
        return [f.name for f in fields(cls)]

    @classmethod
    def check_keys(cls, keys: Sequence[str] | Mapping[str, Any]) -> None:
        """:class:`FieldError` on the first unknown key, listing the valid ones."""
        valid = cls.field_names()
        unknown = sorted(k for k in keys if k not in valid)
        if unknown:
            raise FieldError(
                (unknown[0],),
                f"unknown controller parameter(s) {unknown}; valid: {sorted(valid)}",
            )

    @classmethod
    def from_mapping(
        cls, data: Mapping[str, Any], base: ControllerConfig | None = None
    ) -> ControllerConfig:
        """Build from a mapping as written in a scenario file.

        ``None`` values keep the default; numbers may be expressions such as ``"pi/4"``;
        ``weights`` may map a shell to ``{translation, rotation, along, across, axial}`` (a
        key left out keeps the robot file's weight). ``base`` supplies the fields not given.
        """
        from shellguide.model.robot_file import parse_number

        if not isinstance(data, Mapping):
            raise FieldError((), f"must be a mapping of parameters, got {type(data).__name__}")
        cls.check_keys(data)
        values: dict[str, Any] = {}
        for key, value in data.items():
            if value is None:
                continue
            try:
                if key == "weights":
                    value = weights_from_mapping(value)
                elif key == "posture_reference" and isinstance(value, (list, tuple)):
                    value = tuple(parse_number(v) for v in value)
                elif isinstance(value, str) and key not in _TEXT_FIELDS:
                    value = parse_number(value)
            except FieldError as exc:
                raise FieldError((key, *exc.path), str(exc)) from None
            except ValueError as exc:
                raise FieldError((key,), f"{key}: {exc}") from None
            values[key] = value
        return replace(base or cls(), **values)


_dataclass_init = ControllerConfig.__init__


@functools.wraps(_dataclass_init)
def _checked_init(self: ControllerConfig, *args: Any, **kwargs: Any) -> None:
    """The dataclass ``__init__``, with an unknown keyword a :class:`FieldError` listing the
    valid fields (the same message as ``Controller(**fields)`` and scenario files)."""
    ControllerConfig.check_keys(kwargs)
    _dataclass_init(self, *args, **kwargs)


ControllerConfig.__init__ = _checked_init  # type: ignore[method-assign]


def _check_choices(cfg: ControllerConfig) -> None:
    if cfg.solver not in SOLVERS:
        raise FieldError(("solver",), f"solver must be one of {list(SOLVERS)}, got {cfg.solver!r}")
    if cfg.fallback not in _NEVER_FAILING:
        raise FieldError(
            ("fallback",),
            f"fallback must be a strategy that never fails: {_NEVER_FAILING}, got {cfg.fallback!r}",
        )
    if cfg.engine not in ENGINES:
        raise FieldError(("engine",), f"engine must be one of {list(ENGINES)}, got {cfg.engine!r}")
    if cfg.limiter not in LIMITERS:
        raise FieldError(
            ("limiter",), f"limiter must be one of {list(LIMITERS)}, got {cfg.limiter!r}"
        )
    if not isinstance(cfg.backend, str) and not callable(getattr(cfg.backend, "solve", None)):
        raise FieldError(
            ("backend",),
            f"backend must be a back-end name or a QPBackend instance, got {cfg.backend!r}",
        )


def _check_numbers(cfg: ControllerConfig) -> None:
    for name in ("damping", "svd_tolerance", "posture_weight", "bound_tolerance"):
        v = getattr(cfg, name)
        if not (is_finite_real(v) and v >= 0):
            raise FieldError((name,), f"{name} must be a finite number >= 0, got {short_repr(v)}")
    for name in ("sigma0", "gamma_max", "posture_gain"):
        v = getattr(cfg, name)
        if not (is_finite_real(v) and v > 0):
            raise FieldError((name,), f"{name} must be a finite number > 0, got {short_repr(v)}")
    v = cfg.position_limit_gain
    if not (is_finite_real(v) and 0.0 < v <= 1.0):
        raise FieldError(
            ("position_limit_gain",),
            f"position_limit_gain must be a number in (0, 1], got {short_repr(v)}",
        )
    for name in ("relative_damping", "reading_time_constant", "shell_yield"):
        v = getattr(cfg, name)
        if v is not None and not (is_finite_real(v) and v >= 0):
            raise FieldError(
                (name,), f"{name} must be None or a finite number >= 0, got {short_repr(v)}"
            )
    for name in ("time_budget", "input_timeout", "direct_rotation_gain"):
        v = getattr(cfg, name)
        if v is not None and not (is_finite_real(v) and v > 0):
            raise FieldError(
                (name,), f"{name} must be None or a finite number > 0, got {short_repr(v)}"
            )
    for name in ("direct_rotations", "split_rotation_translation", "position_limit_return"):
        if not isinstance(getattr(cfg, name), (bool, np.bool_)):
            raise FieldError((name,), f"{name} must be True or False, got {getattr(cfg, name)!r}")
    ref = cfg.posture_reference
    if ref is not None:
        ok = isinstance(ref, (list, tuple, np.ndarray)) and all(is_finite_real(x) for x in ref)
        if not ok:
            raise FieldError(
                ("posture_reference",),
                f"posture_reference must be a list of finite joint angles, got {short_repr(ref)}",
            )
