"""Real-number predicates shared by the input gate and the configuration checks.

A bool, a string, a complex number, ``np.timedelta64``/``np.datetime64`` (NumPy integer
subclasses) and an integer too large for a float (``10**400``) are not real numbers here.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["is_finite_real", "is_real", "real_float"]

_NOT_REAL = (bool, np.bool_, np.timedelta64, np.datetime64)


def real_float(x: object) -> float | None:
    """``x`` as a Python float if it is a real number (Python or NumPy int or float), else
    ``None``: a bool, string, complex, ``np.timedelta64`` (a NumPy integer subclass) or an
    integer too large for a float (``10**400``) is not one."""
    if type(x) is float:  # the usual case first
        return x
    if isinstance(x, _NOT_REAL) or not isinstance(x, (int, float, np.integer, np.floating)):
        return None
    try:
        return float(x)
    except (OverflowError, TypeError, ValueError):
        return None


def is_real(x: object) -> bool:
    """A real number (Python or NumPy) representable as a float: see :func:`real_float`."""
    return real_float(x) is not None


def is_finite_real(x: object) -> bool:
    """A finite real number (:func:`real_float`); never raises."""
    v = real_float(x)
    return v is not None and math.isfinite(v)
