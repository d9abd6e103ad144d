"""Kinds of hand motion a scenario's ``inputs`` entry describes, as hand paths.

Every kind follows :class:`shellguide.hand.paths.HandPath` (``frame``, ``holds_orientation``,
``sample(t)``), the vocabulary the physics simulation's world paths use. The kinds that move
the hand along one direction (:class:`LinePath`) also expose the scalar displacement ``d(t)``
and rotation ``r(t)``, so the kinematic hand (:mod:`shellguide.sim.trajectory`) applies
eqs. 32/33 to ``d(t_k) - d(t_{k-1})`` exactly as the paper writes them.

Profiles ``d(t)`` (m) along ``direction``, zero before ``start``:

* ``harmonic`` (eq. 30): ``D sin(2 pi f (t - start))``;
* ``ramp``: constant velocity ``v (t - start)`` for ``duration`` (default: the whole run);
* ``step``: ``D`` from ``start`` on (the hand jumps, the shell's range clamps it);
* ``recorded``: a CSV file of ``t`` and ``d`` (and/or ``r``) columns, interpolated by a
  monotone cubic (PCHIP), the first value before the first time and the last after the last.

Every profile also gives its rate (:meth:`Profile.rate`, analytic), which the physics
simulation's hand follows (:meth:`LinePath.sample`).

The rotation about the shell axis, ``r(t)`` (rad), is ``R sin(2 pi f_r (t - start))`` for
harmonic inputs, ``R`` from ``start`` for steps and the ``r`` column for recordings.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from shellguide.hand.paths import PathSample

__all__ = ["LinePath", "Profile", "harmonic", "ramp", "read_recording", "recorded", "step"]

Array = NDArray[np.float64]


class Profile:
    """A scalar motion ``d(t)`` (m or rad) with its rate ``d'(t)``: zero unless overridden."""

    def __call__(self, t: float) -> float:
        """The value at ``t``."""
        return 0.0

    def rate(self, t: float) -> float:
        """The time derivative at ``t``."""
        return 0.0


_ZERO = Profile()


class _Harmonic(Profile):
    def __init__(self, amplitude: float, frequency: float, start: float) -> None:
        self.amplitude, self.w, self.start = amplitude, 2.0 * math.pi * frequency, start

    def __call__(self, t: float) -> float:
        return 0.0 if t <= self.start else self.amplitude * math.sin(self.w * (t - self.start))

    def rate(self, t: float) -> float:
        if t <= self.start:
            return 0.0
        return self.amplitude * self.w * math.cos(self.w * (t - self.start))


def harmonic(amplitude: float, frequency: float, start: float = 0.0) -> Profile:
    """Eq. 30 (its one definition): ``D sin(2 pi f (t - start))`` for ``t > start``, else 0."""
    return _ZERO if amplitude == 0.0 else _Harmonic(amplitude, frequency, start)


class _Ramp(Profile):
    def __init__(self, speed: float, start: float, duration: float | None) -> None:
        self.speed, self.start = speed, start
        self.end = math.inf if duration is None else start + duration

    def __call__(self, t: float) -> float:
        return self.speed * (min(t, self.end) - self.start) if t > self.start else 0.0

    def rate(self, t: float) -> float:
        return self.speed if self.start < t < self.end else 0.0


def ramp(speed: float, start: float = 0.0, duration: float | None = None) -> Profile:
    """Constant velocity: ``v (t - start)`` from ``start`` for ``duration`` s, then held."""
    return _Ramp(speed, start, duration)


class _Step(Profile):
    def __init__(self, amplitude: float, start: float) -> None:
        self.amplitude, self.start = amplitude, start

    def __call__(self, t: float) -> float:
        return self.amplitude if t > self.start else 0.0


def step(amplitude: float, start: float = 0.0) -> Profile:
    """``D`` for ``t > start``, else 0 (a jump: its rate is zero away from ``start``)."""
    return _ZERO if amplitude == 0.0 else _Step(amplitude, start)


class _Recorded(Profile):
    def __init__(self, times: Array, values: Array, start: float) -> None:
        t = np.asarray(times, dtype=np.float64) + start
        v = np.asarray(values, dtype=np.float64) - float(values[0])
        self.first, self.last = float(t[0]), float(t[-1])
        self.end_value = float(v[-1])
        self.spline = PchipInterpolator(t, v, extrapolate=False)
        self.slope = self.spline.derivative()

    def __call__(self, t: float) -> float:
        if t <= self.first:
            return 0.0
        return self.end_value if t >= self.last else float(self.spline(t))

    def rate(self, t: float) -> float:
        return float(self.slope(t)) if self.first < t < self.last else 0.0


def recorded(times: Array, values: Array, start: float = 0.0) -> Profile:
    """A recording of ``values`` at ``times + start``, held outside, relative to its first value.

    Interpolated by a monotone piecewise cubic (PCHIP, ``scipy.interpolate.PchipInterpolator``:
    continuous velocity, no overshoot between samples), so a 100 Hz recording sampled at 1 kHz
    gives a continuous velocity and a bounded acceleration, not the staircase velocity and
    impulsive acceleration of linear interpolation. The hand starts where it is (the value
    is taken relative to the first sample).
    """
    return _Recorded(times, values, start)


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
    :class:`shellguide.hand.paths.HandPath`.
    """

    direction: Array
    displacement: Profile
    rotation: Profile = _ZERO
    frame: Literal["shell", "world"] = "shell"
    holds_orientation: bool = False
    kind: str = "harmonic"

    @property
    def rotates(self) -> bool:
        """Whether the path turns the shell about its axis at all."""
        return self.rotation is not _ZERO

    def sample(self, t: float) -> PathSample:
        """Position ``d(t) u``, angle ``r(t)`` and their (analytic) rates at ``t``."""
        d, r = self.displacement, self.rotation
        u = self.direction
        return PathSample(d(t) * u, d.rate(t) * u, r(t), r.rate(t))

    @staticmethod
    def from_fields(fields: Any, recording: Mapping[str, Array] | None = None) -> LinePath:
        """Build from an ``inputs`` entry
        (:class:`shellguide.scenarios.scenario.ShellInputSpec`)."""
        kind = fields.type
        u = np.asarray(fields.direction if fields.direction is not None else [1.0, 0, 0], float)
        u = u / np.linalg.norm(u)
        start = float(fields.start)
        rot: Profile = _ZERO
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
            disp = recorded(t, recording["d"], start) if "d" in recording else _ZERO
            rot = recorded(t, recording["r"], start) if "r" in recording else _ZERO
        holds = bool(fields.hold_rotation) or rot is not _ZERO
        return LinePath(u, disp, rot, fields.frame, holds, kind)
