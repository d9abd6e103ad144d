"""The ``inputs`` entries of scenario files: the kinds of hand motion and their fields.

The motions themselves are :mod:`shellguide.hand.inputs`; every field is in docs/scenarios.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import model_validator

from shellguide.core.errors import ConfigError
from shellguide.model.robot_file import NonNegativeNumber, PositiveNumber, Vector3, _Strict

__all__ = ["INPUT_TYPE_FIELDS", "ShellInputSpec", "read_recordings"]


_COMMON_INPUT_FIELDS = (
    "shell",
    "type",
    "frame",
    "direction",
    "start",
    "hold_rotation",
)
#: The fields each input type takes besides the common ones (docs/scenarios.md).
INPUT_TYPE_FIELDS: dict[str, tuple[str, ...]] = {
    "harmonic": ("amplitude", "frequency", "rotation_amplitude", "rotation_frequency"),
    "ramp": ("speed", "duration"),
    "step": ("amplitude", "rotation_amplitude"),
    "recorded": ("file",),
}


class ShellInputSpec(_Strict):
    """A person moving one shell (:mod:`shellguide.hand.inputs` lists the kinds).

    ``type: harmonic`` (default) is eq. 30, ``d(t) = D sin(2 pi f (t - start))`` along
    ``direction``; ``ramp`` a constant velocity ``speed`` (m/s) for ``duration`` s; ``step`` a
    jump by ``amplitude`` (and/or ``rotation_amplitude``) at ``start``; ``recorded`` a CSV
    ``file`` (columns ``t`` and ``d`` and/or ``r``, relative to the scenario file).
    ``frame: shell`` (default): ``direction`` is ``u_d`` in the shell frame (the link frame
    moved to the shell point, z along the link axis), perpendicular to the axis, and turns
    with the link (eqs. 32/33); ``frame: world``: a fixed world direction. Several entries
    on one shell add up (a Lissajous figure from two perpendicular harmonics). A
    ``rotation_amplitude`` with ``amplitude: 0`` is a rotation-only input (``direction`` may
    then be left out). The reported spring force is the shell's own stiffness (the robot
    file's ``stiffness_translation``/``stiffness_rotation``, the one the physics uses) times
    its deflection.
    """

    shell: str
    type: Literal["harmonic", "ramp", "step", "recorded"] = "harmonic"
    frame: Literal["shell", "world"] = "shell"
    direction: Vector3 | None = None
    amplitude: NonNegativeNumber | None = None
    frequency: NonNegativeNumber | None = None
    speed: PositiveNumber | None = None
    duration: PositiveNumber | None = None
    file: str | None = None
    start: NonNegativeNumber = 0.0
    rotation_amplitude: NonNegativeNumber = 0.0
    rotation_frequency: NonNegativeNumber | None = None
    hold_rotation: bool = False

    @model_validator(mode="before")
    @classmethod
    def _stiffness_is_the_shells(cls, data: Any) -> Any:
        for key in ("stiffness_translation", "stiffness_rotation"):
            if isinstance(data, dict) and key in data:
                raise ValueError(
                    f"{key!r} is the shell's, not the input's: set it in the robot file "
                    f"(shells.<name>.{key}; the report and the physics use that one)"
                )
        return data

    @model_validator(mode="after")
    def _fields_of_type(self) -> ShellInputSpec:
        allowed = set(_COMMON_INPUT_FIELDS) | set(INPUT_TYPE_FIELDS[self.type])
        extra = sorted(set(self.model_fields_set) - allowed)
        if extra:
            raise ValueError(
                f"{extra[0]!r} does not apply to an input of type {self.type!r}; its fields "
                f"are {list(INPUT_TYPE_FIELDS[self.type])} besides {list(_COMMON_INPUT_FIELDS)}"
            )
        if self.type == "harmonic" and (self.amplitude is None or self.frequency is None):
            missing = "amplitude" if self.amplitude is None else "frequency"
            raise ValueError(f"a harmonic input (eq. 30) needs {missing!r}")
        if self.type == "ramp" and self.speed is None:
            raise ValueError("a ramp input needs 'speed' (m/s along direction)")
        if self.type == "step" and not (self.amplitude or self.rotation_amplitude):
            raise ValueError("a step input needs 'amplitude' (m) and/or 'rotation_amplitude'")
        if self.type == "recorded" and self.file is None:
            raise ValueError("a recorded input needs 'file' (a CSV of t and d and/or r)")
        moves = self.type in ("ramp", "recorded") or bool(self.amplitude)
        if self.direction is None:
            if moves and self.type != "recorded":
                raise ValueError(f"a {self.type} input that moves the hand needs 'direction'")
            return self
        x, y, z = self.direction
        norm = math.sqrt(x * x + y * y + z * z)
        if norm < 1e-12:
            raise ValueError(f"direction must be a non-zero vector [x, y, z] ({self.frame} frame)")
        if self.frame == "shell" and abs(z) > 1e-9 * norm:
            raise ValueError(
                f"direction must be perpendicular to the link axis (the shell frame's z): "
                f"its z component must be 0, got {list(self.direction)} (frame: world gives "
                "a fixed world direction)"
            )
        return self


def read_recordings(
    inputs: Sequence[ShellInputSpec], file: Path
) -> dict[int, dict[str, NDArray[np.float64]]]:
    """The CSV columns of every recorded input, by input index (errors name the input)."""
    from shellguide.hand.inputs import read_recording

    out: dict[int, dict[str, NDArray[np.float64]]] = {}
    for i, inp in enumerate(inputs):
        if inp.type != "recorded":
            continue
        path = file.parent / str(inp.file)
        if not path.is_file():
            msg = f"recording not found: {path} (paths are relative to the scenario file)"
            raise ConfigError(file, [(["inputs", i, "file"], msg)])
        try:
            columns = read_recording(path)
        except ValueError as exc:
            raise ConfigError(file, [(["inputs", i, "file"], str(exc))]) from None
        if "d" in columns and inp.direction is None:
            msg = f"{path} has a 'd' column: give 'direction' (along which d moves the hand)"
            raise ConfigError(file, [(["inputs", i, "direction"], msg)])
        out[i] = columns
    return out
