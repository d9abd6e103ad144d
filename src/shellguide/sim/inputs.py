"""Kinds of hand motion a scenario's ``inputs`` entry describes, as hand paths.

Every kind follows :class:`shellguide.paths.HandPath` (``frame``, ``holds_orientation``,
``sample(t)``), the vocabulary the physics simulation's world paths use. The kinds that move
the hand along one direction (:class:`LinePath`) also expose the scalar displacement ``d(t)``
and rotation ``r(t)``, so the kinematic hand (:mod:`shellguide.sim.trajectory`) applies
eqs. 32/33 to ``d(t_k) - d(t_{k-1})`` exactly as the paper writes them.

Profiles ``d(t)`` (m) along ``direction``, zero before ``start``:

* ``harmonic`` (eq. 30): ``D sin(2 pi f (t - start))``;
* ``ramp``: constant velocity ``v (t - start)`` for ``duration`` (default: the whole run);
* ``step``: ``D`` from ``start`` on (the hand jumps, the shell's range clamps it);
* ``recorded``: a CSV file of ``t`` and ``d`` (and/or ``r``) columns, linearly interpolated,
  the first value before the first time and the last after the last.

The rotation about the shell axis, ``r(t)`` (rad), is ``R sin(2 pi f_r (t - start))`` for
harmonic inputs, ``R`` from ``start`` for steps and the ``r`` column for recordings.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from shellguide.paths import PathSample

__all__ = ["LinePath", "Profile", "harmonic", "ramp", "read_recording", "recorded", "step"]

Array = NDArray[np.float64]
Profile = Callable[[float], float]


def _zero(t: float) -> float:
    return 0.0


def harmonic(amplitude: float, frequency: float, start: float = 0.0) -> Profile:
    """Eq. 30: ``D sin(2 pi f (t - start))`` for ``t > start``, else 0."""
    if amplitude == 0.0:
        return _zero
    w = 2.0 * math.pi * frequency

    def d(t: float) -> float:
        return 0.0 if t <= start else amplitude * math.sin(w * (t - start))

    return d


def ramp(speed: float, start: float = 0.0, duration: float | None = None) -> Profile:
    """Constant velocity: ``v (t - start)`` from ``start`` for ``duration`` s, then held."""
    end = math.inf if duration is None else start + duration

    def d(t: float) -> float:
        return speed * (min(t, end) - start) if t > start else 0.0

    return d


def step(amplitude: float, start: float = 0.0) -> Profile:
    """``D`` for ``t > start``, else 0."""
    if amplitude == 0.0:
        return _zero

    def d(t: float) -> float:
        return amplitude if t > start else 0.0

    return d


def recorded(times: Array, values: Array, start: float = 0.0) -> Profile:
    """Linear interpolation of ``values`` at ``times + start`` (held outside, 0 before start).

    The recording is taken relative to its first value, so the hand starts where it is.
    """
    t_rec = np.asarray(times, dtype=np.float64) + start
    v_rec = np.asarray(values, dtype=np.float64) - float(values[0])

    def d(t: float) -> float:
        return float(np.interp(t, t_rec, v_rec))

    return d


def read_recording(path: Path) -> dict[str, Array]:
    """Columns of a recorded hand motion: ``t`` (s, increasing) and ``d`` (m) and/or ``r``
    (rad). Raises ``ValueError`` naming the problem (the caller adds the file)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read {path}: {exc}") from None
    if len(rows) < 3:
        raise ValueError(f"{path}: needs a header (t, d and/or r) and at least two rows")
    header = [h.strip() for h in rows[0]]
    if "t" not in header or not ({"d", "r"} & set(header)):
        raise ValueError(f"{path}: header must name a 't' column and 'd' and/or 'r', got {header}")
    cols: dict[str, list[float]] = {h: [] for h in header if h in ("t", "d", "r")}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}: row {line} has {len(row)} values, header has {len(header)}")
        for name, text in zip(header, row, strict=True):
            if name in cols:
                try:
                    value = float(text)
                except ValueError:
                    raise ValueError(
                        f"{path}: row {line}, {name}: not a number: {text!r}"
                    ) from None
                if not math.isfinite(value):
                    raise ValueError(f"{path}: row {line}, {name}: not finite: {text!r}")
                cols[name].append(value)
    out = {k: np.asarray(v, dtype=np.float64) for k, v in cols.items()}
    if np.any(np.diff(out["t"]) <= 0):
        raise ValueError(f"{path}: column t must be strictly increasing")
    return out


@dataclass(frozen=True)
class LinePath:
    """The hand moving along ``direction`` by ``d(t)`` and turning about the axis by ``r(t)``.

    ``frame="shell"``: ``direction`` is ``u_d`` in the shell frame (it turns with the link,
    eqs. 32/33); ``frame="world"``: a fixed world direction. Follows
    :class:`shellguide.paths.HandPath`.
    """

    direction: Array
    displacement: Profile
    rotation: Profile = _zero
    frame: Literal["shell", "world"] = "shell"
    holds_orientation: bool = False
    kind: str = "harmonic"

    @property
    def rotates(self) -> bool:
        """Whether the path turns the shell about its axis at all."""
        return self.rotation is not _zero

    def sample(self, t: float, h: float = 1e-6) -> PathSample:
        """Position ``d(t) u``, angle ``r(t)`` and (central-difference) rates at ``t``."""
        d, r = self.displacement, self.rotation
        v = (d(t + h) - d(t - h)) / (2 * h)
        w = (r(t + h) - r(t - h)) / (2 * h)
        return PathSample(d(t) * self.direction, v * self.direction, r(t), w)

    @staticmethod
    def from_fields(fields: Any, recording: dict[str, Array] | None = None) -> LinePath:
        """Build from an ``inputs`` entry (:class:`shellguide.scenario.ShellInputSpec`)."""
        kind = fields.type
        u = np.asarray(fields.direction if fields.direction is not None else [1.0, 0, 0], float)
        u = u / np.linalg.norm(u)
        start = float(fields.start)
        rot: Profile = _zero
        if kind == "harmonic":
            disp = harmonic(float(fields.amplitude), float(fields.frequency), start)
            f_r = (
                fields.frequency if fields.rotation_frequency is None else fields.rotation_frequency
            )
            rot = harmonic(float(fields.rotation_amplitude), float(f_r), start)
        elif kind == "ramp":
            disp = ramp(float(fields.speed), start, fields.duration)
        elif kind == "step":
            disp = step(float(fields.amplitude or 0.0), start)
            rot = step(float(fields.rotation_amplitude), start)
        else:  # recorded
            assert recording is not None
            t = recording["t"]
            disp = recorded(t, recording["d"], start) if "d" in recording else _zero
            rot = recorded(t, recording["r"], start) if "r" in recording else _zero
        holds = bool(fields.hold_rotation) or rot is not _zero
        return LinePath(u, disp, rot, fields.frame, holds, kind)
