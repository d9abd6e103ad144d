"""Settings of ``shellguide live``: the loop, its watchdogs and its conditioning layers.

A live configuration file (YAML, every key optional) has two sections::

    live:        # LiveSettings below (docs/live.md lists every field with its default)
      rate: 1000
      state_timeout: 0.02
    controller:  # the same fields as a scenario's controller section (docs/scenarios.md)
      solver: qp

Every problem is a :class:`~shellguide.core.errors.ConfigError` naming the file and the field.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from shellguide.control import ControllerConfig
from shellguide.control.controller_config import resolve_shell_weights, shell_weights
from shellguide.core.errors import ConfigError, FieldError, unknown_shell_message
from shellguide.model.robot import Robot
from shellguide.model.robot_file import (
    NonNegativeNumber,
    PositiveNumber,
    _Strict,
    load_yaml,
    validate_file,
)

__all__ = ["LiveFile", "LiveSettings", "load_live_config"]


class LiveSettings(_Strict):
    """The loop's parameters (units: Hz, s)."""

    #: Loop rate (Hz).
    rate: PositiveNumber = Field(default=1000.0, le=20000.0)
    #: A command not ready this long after its tick's scheduled start is late (s; default:
    #: one period).
    deadline: PositiveNumber | None = None
    #: What a late tick sends: ``brake`` (one braking step from the previous command) or
    #: ``send`` (the late command anyway).
    overrun: Literal["brake", "send"] = "brake"
    #: No fresh STATE for this long: brake to rest, resume on the next fresh one (s).
    state_timeout: PositiveNumber = 0.02
    #: A shell reading older than this makes no demand; when every shell's is, brake (s).
    reading_timeout: PositiveNumber = 0.02
    #: ``qp``: singularities are left to the controller (damping); ``scale``: MoveIt Servo's
    #: velocity scaling between two condition numbers of each shell's task Jacobian.
    singularity: Literal["qp", "scale"] = "qp"
    #: Condition number where scaling starts (factor 1 below it).
    singularity_lower: PositiveNumber = 17.0
    #: Condition number where the shell's demand reaches zero.
    singularity_hard: PositiveNumber = 30.0
    #: Scale only a push that moves toward the singularity (MoveIt Servo's behaviour); a push
    #: away from it is not slowed, so a person can always lead the robot out.
    singularity_approach_only: bool = True
    #: Cut-off of the first-order low-pass filter on the shell readings (Hz; none by default).
    reading_cutoff: PositiveNumber | None = None
    #: Cut-off of the first-order low-pass filter on the command (Hz; none by default).
    command_cutoff: PositiveNumber | None = None
    #: Busy-wait this long before each tick instead of sleeping (s; 0: always sleep).
    spin: NonNegativeNumber = Field(default=0.0002, le=0.01)
    #: Run the loop under SCHED_FIFO at this priority (1-99; needs CAP_SYS_NICE or root;
    #: none by default). See docs/live.md, "What it does not promise".
    fifo_priority: int | None = Field(default=None, ge=1, le=99)
    #: Pin the loop to these CPUs (none by default: the scheduler chooses).
    cpus: list[Annotated[int, Field(ge=0)]] | None = None
    #: Seconds between status lines on stderr (0: none).
    status_interval: NonNegativeNumber = 1.0
    #: Seconds between flushes of the CSV log (a killed process leaves whole rows up to here).
    log_flush: PositiveNumber = 0.1
    #: Share of the period one tick may spend receiving datagrams (a flood waits for the
    #: next tick; the newest fresh state wins).
    receive_share: float = Field(default=0.25, gt=0.0, le=1.0)
    #: Verdict: the run fails (exit status 3) when deadline misses and skipped ticks exceed
    #: this share of the ticks...
    max_miss_fraction: float = Field(default=0.01, ge=0.0, le=1.0)
    #: ... or braking ticks (other than the final stop) exceed this share.
    max_braking_fraction: float = Field(default=0.05, ge=0.0, le=1.0)

    @model_validator(mode="after")
    def _consistent(self) -> LiveSettings:
        nyquist = self.rate / 2.0
        for name in ("reading_cutoff", "command_cutoff"):
            value = getattr(self, name)
            if value is not None and value >= nyquist:
                raise ValueError(
                    f"{name} {value} Hz must be below half the loop rate ({nyquist:g} Hz)"
                )
        if self.singularity_hard <= self.singularity_lower:
            raise ValueError(
                f"singularity_hard ({self.singularity_hard}) must be greater than "
                f"singularity_lower ({self.singularity_lower})"
            )
        if self.singularity_lower < 1.0:
            raise ValueError("singularity_lower must be >= 1 (a condition number is >= 1)")
        return self

    @property
    def period(self) -> float:
        """Loop period (s)."""
        return 1.0 / self.rate

    @property
    def stall_bound(self) -> float:
        """How long the last command may keep acting (s): the state timeout plus one period.
        The position bound covers it (docs/live.md, "Stalls")."""
        return self.state_timeout + self.period

    @property
    def deadline_s(self) -> float:
        """The deadline in seconds."""
        return self.period if self.deadline is None else float(self.deadline)


class LiveFile(_Strict):
    """A live configuration file."""

    live: LiveSettings = Field(default_factory=LiveSettings)
    #: Validated by :meth:`~shellguide.ControllerConfig.from_mapping` (the one schema).
    controller: dict[str, Any] = Field(default_factory=dict)


def load_live_config(
    path: str | Path | None, robot: Robot | None = None, **overrides: Any
) -> tuple[LiveSettings, ControllerConfig]:
    """Read a live configuration file (``None``: every default).

    ``overrides`` replace fields of the ``live`` section (the command line's ``--rate``...);
    ``None`` values are ignored. The controller section becomes a
    :class:`~shellguide.ControllerConfig` (weights a part of which is left out take the
    ``robot``'s, whose shells the weights must name).
    """
    data: Any = {} if path is None else load_yaml(path)
    spec = validate_file(LiveFile, data, path)
    given = {k: v for k, v in overrides.items() if v is not None}
    if given:
        merged = {**spec.live.model_dump(exclude_unset=True), **given}
        spec = validate_file(LiveFile, {"live": merged, "controller": spec.controller}, path)
    try:
        controller = ControllerConfig.from_mapping(spec.controller)
    except FieldError as exc:
        raise ConfigError(path, [(("controller", *exc.path), str(exc))]) from None
    if robot is not None:
        weights = {}
        for shell in controller.weights:
            if shell not in robot.shells:
                msg = unknown_shell_message(shell, list(robot.shells))
                raise ConfigError(path, [(("controller", "weights", shell), msg)])
            # every part (translation, rotation, along, across, axial) the file leaves out
            # keeps the robot file's weight
            given = shell_weights(controller, shell)
            weights[shell] = resolve_shell_weights(robot.shells[shell], given)
        controller = replace(controller, weights=weights)
    return spec.live, controller
