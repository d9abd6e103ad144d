"""Checks of the controller's collision and frame-task fields (docs/obstacles.md).

* ``obstacles``: world obstacles added to the robot file's (a scenario's), mappings as in
  YAML or parsed :mod:`shellguide.geometry.schema` models;
  Collision avoidance is on when the robot file has a ``collision:`` section (``{}``: self-
  collision only, with the defaults) or there is any obstacle; otherwise nothing changes;
* ``safety_distance``, ``influence_distance``, ``damper_gain``: override the robot file's
  ``collision:`` values (defaults 0.02 m, 0.15 m, 0.5 m/s);
* ``frames``: frame tasks (:mod:`shellguide.tasks.frame`), one mapping each.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

from shellguide.core.errors import FieldError, short_repr
from shellguide.core.numbers import is_finite_real
from shellguide.tasks.frame import parse_frame_spec

if TYPE_CHECKING:
    from shellguide.control.controller_config import ControllerConfig

__all__ = ["check_obstacle_fields"]


def check_obstacle_fields(cfg: ControllerConfig) -> None:
    """:class:`FieldError` naming the first bad collision or frame-task field."""
    for name in ("safety_distance", "influence_distance", "damper_gain"):
        v = getattr(cfg, name)
        low_ok = (
            v is not None and is_finite_real(v) and (v >= 0 if name == "safety_distance" else v > 0)
        )
        if v is not None and not low_ok:
            bound = ">= 0" if name == "safety_distance" else "> 0"
            raise FieldError(
                (name,), f"{name} must be None or a finite number {bound}, got {short_repr(v)}"
            )
    s, i = cfg.safety_distance, cfg.influence_distance
    if s is not None and i is not None and not i > s:
        raise FieldError(
            ("influence_distance",),
            f"influence_distance ({i}) must exceed safety_distance ({s})",
        )
    for name in ("obstacles", "frames"):
        value = getattr(cfg, name)
        if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__iter__"):
            raise FieldError((name,), f"{name} must be a list, got {short_repr(value)}")
    for k, frame in enumerate(cfg.frames):
        if not isinstance(frame, Mapping):
            raise FieldError(
                ("frames", k), f"frames[{k}] must be a mapping (a frame task), got {frame!r}"
            )
        parse_frame_spec(frame, k)  # the fields; the frame's name is checked with the robot
