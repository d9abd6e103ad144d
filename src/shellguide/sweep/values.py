"""The values of one sweep axis: an explicit list, or a linear or logarithmic range.

Written in a sweep file as::

    [0.01, 0.1, 1]                       # a list (numbers may be 'pi/2'-style expressions)
    {linear: [0, pi], n: 7}              # 7 evenly spaced values, both ends included
    {linear: [0, 180], n: 12, endpoint: false}   # 0, 15, ..., 165
    {log: [1e-4, 1e-1], n: 8}            # 8 values evenly spaced in log10

Errors are ``ValueError`` messages for the caller to place under the axis' field path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from shellguide.model.robot_file import parse_number

__all__ = ["LAZY_ABOVE", "Grid", "expand_values", "parse_scalar"]

_RANGE_KEYS = {"linear", "log", "n", "endpoint"}

#: Ranges of more values than this are a lazy :class:`Grid` (a value computed when asked
#: for); smaller ones a list. Both give the values of ``numpy.linspace`` / ``logspace``.
LAZY_ABOVE = 100_000


class Grid(Sequence[float]):
    """``n`` evenly spaced values (in log10 when ``log``), computed one at a time.

    Value ``i`` is what ``numpy.linspace(lo, hi, n, endpoint)[i]`` (or ``logspace``) holds:
    ``lo + i * step``, the last value ``hi`` itself when ``endpoint``.
    """

    def __init__(self, lo: float, hi: float, n: int, endpoint: bool, log: bool) -> None:
        self.lo, self.hi, self.n, self.endpoint, self.log = lo, hi, n, endpoint, log
        div = (n - 1) if endpoint else n
        self.step = (hi - lo) / div if div > 0 else 0.0

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self.n))]
        if i < 0:
            i += self.n
        if not 0 <= i < self.n:
            raise IndexError(f"value {i} out of range 0..{self.n - 1}")
        if self.endpoint and self.n > 1 and i == self.n - 1:
            y = np.float64(self.hi)
        else:
            y = np.float64(i) * np.float64(self.step) + np.float64(self.lo)
        return float(np.power(10.0, y)) if self.log else float(y)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Grid):
            return NotImplemented
        return vars(self) == vars(other)

    def __hash__(self) -> int:
        return hash((self.lo, self.hi, self.n, self.endpoint, self.log))

    def __repr__(self) -> str:
        kind = "log" if self.log else "linear"
        return f"Grid({kind}: [{self.lo}, {self.hi}], n: {self.n}, endpoint: {self.endpoint})"


def parse_scalar(value: Any) -> Any:
    """Numbers and ``'pi/2'``-style expressions to float; other strings and values as given."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int | float):
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"values must be finite, got {value!r}")
        return value
    if isinstance(value, str):
        try:
            return float(parse_number(value))
        except ValueError:
            return value  # a name (method, limiter, solver ...)
    return value


def _count(spec: Mapping[str, Any]) -> int:
    n = spec.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"'n' must be a whole number of values >= 1, got {n!r}")
    return n


def _bounds(spec: Mapping[str, Any], kind: str) -> tuple[float, float]:
    pair = spec[kind]
    if not isinstance(pair, Sequence) or isinstance(pair, str) or len(pair) != 2:
        raise ValueError(f"{kind!r} needs [start, stop], got {pair!r}")
    try:
        lo, hi = (float(parse_number(v)) for v in pair)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{kind!r} bounds must be numbers: {exc}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"{kind!r} bounds must be finite, got {pair!r}")
    if kind == "log" and (lo <= 0 or hi <= 0):
        raise ValueError(f"'log' bounds must be > 0, got {pair!r}")
    return lo, hi


def expand_values(spec: Any) -> list[Any] | Grid:
    """The values an axis takes, in order (a lazy :class:`Grid` for a range of more than
    :data:`LAZY_ABOVE` values).

    Raises
    ------
    ValueError
        An empty list, a mapping that is not a range, bad bounds or count.
    """
    if isinstance(spec, Mapping):
        unknown = sorted(set(spec) - _RANGE_KEYS)
        kinds = [k for k in ("linear", "log") if k in spec]
        if unknown or len(kinds) != 1:
            raise ValueError(
                "a range is {linear: [start, stop], n: N} or {log: [start, stop], n: N} "
                f"(optional endpoint: false); got keys {sorted(spec)}"
            )
        kind = kinds[0]
        lo, hi = _bounds(spec, kind)
        n = _count(spec)
        endpoint = spec.get("endpoint", True)
        if not isinstance(endpoint, bool):
            raise ValueError(f"'endpoint' must be true or false, got {endpoint!r}")
        if kind == "log":
            lo, hi = math.log10(lo), math.log10(hi)
        if n > LAZY_ABOVE:
            return Grid(lo, hi, n, endpoint, log=kind == "log")
        grid = np.linspace(lo, hi, n, endpoint=endpoint)
        return [float(v) for v in (np.power(10.0, grid) if kind == "log" else grid)]
    if isinstance(spec, Sequence) and not isinstance(spec, str):
        if len(spec) == 0:
            raise ValueError("an axis needs at least one value")
        return _uniform([parse_scalar(v) for v in spec])
    return [parse_scalar(spec)]


def _uniform(values: list[Any]) -> list[Any]:
    """Whole numbers become floats when the list also holds floats (one column type)."""
    numbers = [isinstance(v, int | float) and not isinstance(v, bool) for v in values]
    if all(numbers) and any(isinstance(v, float) for v in values):
        return [float(v) for v in values]
    return values
