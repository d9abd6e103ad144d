"""Exceptions raised by shellguide.

Two kinds of errors exist:

* :class:`ConfigError` -- a configuration or scenario file is wrong. The message names the
  file, the field path inside it and what would be valid. The command line prints it and
  exits with status 2.
* :class:`ValueError` -- a programming error at a library call (wrong array shape, unknown
  shell name, ``dt <= 0``). The message names the argument and what is valid.

The controller itself never raises for numerical reasons: it falls back and says so in its
diagnostics (see :class:`shellguide.controller.StepInfo`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path


class ShellguideError(Exception):
    """Base class of shellguide's own exceptions."""


def format_field_path(path: Iterable[str | int]) -> str:
    """Render a field path such as ``("shells", 0, "gain")`` as ``shells[0].gain``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out or "<top level>"


class ConfigError(ShellguideError, ValueError):
    """A configuration or scenario file is invalid.

    Parameters
    ----------
    file
        The file that holds the error (``None`` for an in-memory mapping).
    problems
        One ``(field path, message)`` pair per problem found.
    """

    def __init__(
        self, file: str | Path | None, problems: Sequence[tuple[Sequence[str | int], str]]
    ) -> None:
        self.file = None if file is None else str(file)
        self.problems = [(format_field_path(p), msg) for p, msg in problems]
        where = self.file if self.file is not None else "<config>"
        lines = [f"{where}: {field}: {msg}" for field, msg in self.problems]
        super().__init__("\n".join(lines))


class SingularMatrixError(ShellguideError, ValueError):
    """A closed-form strategy that needs an invertible matrix was given a singular one."""
