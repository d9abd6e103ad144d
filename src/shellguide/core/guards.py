"""Guards against files and runs too large to handle: file size, nesting depth, length of a
number expression, the number of control ticks, linear-time duplicate checks (issue 9).

Each bound turns what used to be a traceback, minutes of parsing or petabytes of allocation
into a one-line :class:`~shellguide.core.errors.ConfigError`; docs/safety.md lists them.
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Sequence
from typing import Any

__all__ = [
    "MAX_EXPRESSION_CHARS",
    "MAX_FILE_BYTES",
    "MAX_NESTING",
    "MAX_TICKS",
    "GuardSettingError",
    "max_file_bytes",
    "repeated",
    "ticks_problem",
    "too_deep",
]

#: Most control ticks (``duration / dt``) a scenario may ask for unless told otherwise
#: (``load_scenario(max_ticks=)``, ``shellguide --max-ticks``): 1,000,000 ticks are 1,000 s
#: simulated at 1 kHz, some minutes of computing and ~250 MB of history.
MAX_TICKS = 1_000_000

#: Largest robot or scenario file read (bytes); ``SHELLGUIDE_MAX_FILE_BYTES`` overrides it.
#: A hand-written file is a few kB; a 50 MB file took minutes and gigabytes to parse.
MAX_FILE_BYTES = 1 << 20

#: Deepest nesting of lists/mappings accepted in a file (the schema needs 4).
MAX_NESTING = 32

#: Longest number expression (``"4*pi/3"``) parsed; longer strings (990 minus signs hit
#: Python's recursion limit, 100,000 a MemoryError) are rejected before parsing.
MAX_EXPRESSION_CHARS = 100


def repeated(names: Sequence[Any]) -> list[Any]:
    """The names that occur more than once, sorted (linear time: ``list.count`` per name was
    quadratic, 66 s for 20,000 method names)."""
    return sorted(n for n, c in Counter(names).items() if c > 1)


class GuardSettingError(ValueError):
    """An environment variable that sets a guard holds no valid value (one line, exit 2)."""


def max_file_bytes() -> int:
    """The file size limit: ``SHELLGUIDE_MAX_FILE_BYTES`` if set, else :data:`MAX_FILE_BYTES`.

    Raises
    ------
    GuardSettingError
        The variable is set to anything but a whole number of bytes >= 1 (it used to be
        ignored silently, issue 21 item 9).
    """
    text = os.environ.get("SHELLGUIDE_MAX_FILE_BYTES")
    if text is None:
        return MAX_FILE_BYTES
    try:
        value = int(text.strip().replace("_", ""))
    except ValueError:
        value = 0
    if value < 1:
        raise GuardSettingError(
            f"SHELLGUIDE_MAX_FILE_BYTES={text!r}: expected a whole number of bytes >= 1 "
            f"(unset it for the default {MAX_FILE_BYTES})"
        )
    return value


def too_deep(data: Any, limit: int = MAX_NESTING) -> bool:
    """Whether ``data`` nests lists/mappings deeper than ``limit`` (iterative: no recursion)."""
    stack = [(data, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (list, dict)):
            if depth >= limit:
                return True
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, depth + 1) for child in children)
    return False


def ticks_problem(duration: float, dt: float, max_ticks: int) -> str | None:
    """Why ``duration / dt`` ticks are too many (``None`` if not)."""
    ticks = duration / dt  # a float: 1e12 / 1e-12 must not become a huge int first
    if ticks <= max_ticks + 0.5:
        return None
    return (
        f"duration / dt = {duration} s / {dt} s is {ticks:.3g} ticks, more than the limit of "
        f"{max_ticks} (raise it with --max-ticks or load_scenario(max_ticks=))"
    )
