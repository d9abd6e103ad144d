"""The ``weights`` field of :class:`~shellguide.control.controller_config.ControllerConfig`:
its mapping form, its check, and each shell's weights resolved against the robot file's."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from shellguide.core.errors import FieldError
from shellguide.core.numbers import is_finite_real
from shellguide.model.shells import WEIGHT_KEYS

if TYPE_CHECKING:
    from shellguide.control.controller_config import ControllerConfig
    from shellguide.model.shells import Shell

__all__ = ["check_weights", "resolve_shell_weights", "shell_weights", "weights_from_mapping"]


def weights_from_mapping(value: Any) -> dict[str, tuple[Any, ...]]:
    from shellguide.model.robot_file import parse_number

    if not isinstance(value, Mapping):
        raise FieldError((), f"weights must map shell names to weights, got {value!r}")
    out: dict[str, tuple[Any, ...]] = {}
    for shell, w in value.items():
        if isinstance(w, Mapping):
            extra = sorted(set(w) - set(WEIGHT_KEYS))
            if extra:
                raise FieldError(
                    (shell, extra[0]),
                    f"unknown key {extra[0]!r}; valid keys here are {list(WEIGHT_KEYS)}",
                )
            parts = tuple(w.get(k) for k in WEIGHT_KEYS)
        elif isinstance(w, (list, tuple)) and len(w) == 2:
            parts = (w[0], w[1])
        else:
            raise FieldError(
                (shell,), f"weights[{shell!r}] must be {{{', '.join(WEIGHT_KEYS)}}}, got {w!r}"
            )
        parts = tuple(parts)
        while len(parts) > 2 and parts[-1] is None:  # (translation, rotation) when that is all
            parts = parts[:-1]
        try:
            out[shell] = tuple(None if p is None else parse_number(p) for p in parts)
        except ValueError as exc:
            raise FieldError((shell,), f"weights[{shell!r}]: {exc}") from None
    return out


def shell_weights(cfg: ControllerConfig, shell: str) -> dict[str, float | None]:
    """The ``weights`` entry of one shell as ``{translation, rotation, along, across, axial}``
    (``None``: the robot file's)."""
    w = cfg.weights.get(shell)
    if w is None:
        return dict.fromkeys(WEIGHT_KEYS)
    if isinstance(w, Mapping):
        return {k: w.get(k) for k in WEIGHT_KEYS}
    values = list(w) + [None] * (len(WEIGHT_KEYS) - len(w))
    return dict(zip(WEIGHT_KEYS, values, strict=True))


def resolve_shell_weights(shell: Shell, given: Mapping[str, float | None]) -> tuple[float, ...]:
    """``(translation, rotation, along, across, axial)`` of ``shell`` with the robot file's
    weight for every part ``given`` leaves out (``None``): :meth:`Shell.resolved_weights`."""
    return shell.resolved_weights(given)


def check_weights(weights: object) -> None:
    if not isinstance(weights, Mapping):
        raise FieldError(
            ("weights",),
            f"weights must map shell names to (translation, rotation), got {weights!r}",
        )
    for shell, w in weights.items():
        if isinstance(w, Mapping):
            extra = sorted(set(w) - set(WEIGHT_KEYS))
            if extra:
                raise FieldError(
                    ("weights", shell, extra[0]),
                    f"unknown key {extra[0]!r}; valid keys here are {list(WEIGHT_KEYS)}",
                )
            values: list[Any] = list(w.values())
            ok = True
        else:
            ok = isinstance(w, (tuple, list)) and 2 <= len(w) <= len(WEIGHT_KEYS)
            values = list(w) if ok else []
        if not (ok and all(x is None or (is_finite_real(x) and x >= 0) for x in values)):
            raise FieldError(
                ("weights", shell),
                f"weights[{shell!r}] must be (translation, rotation) or a mapping of "
                f"{list(WEIGHT_KEYS)}, finite numbers >= 0 (or None: the robot file's); got {w!r}",
            )
