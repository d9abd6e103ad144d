"""Exceptions raised by shellguide.

Two kinds of errors exist:

* :class:`ConfigError` -- a configuration or scenario file is wrong. The message names the
  file, the field path inside it and what would be valid. The command line prints it and
  exits with status 2.
* :class:`ValueError` -- a programming error at a library call (wrong array shape, unknown
  shell name, ``dt <= 0``). The message names the argument and what is valid. Two specific
  subclasses: :class:`UnknownShellError` (a shell name the robot does not have) and
  :class:`BackendNotInstalledError` (a QP back-end that is not installed).

The controller itself never raises for numerical reasons: it falls back and says so in its
diagnostics (see :class:`shellguide.control.StepInfo`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path


class ShellguideError(Exception):
    """Base class of shellguide's own exceptions."""


class ConcurrentStepError(ShellguideError, RuntimeError):
    """A :class:`~shellguide.control.Controller` was used from two threads at once.

    One controller keeps per-tick state (its buffers, the previous command, the back-end's
    workspace): use one controller per thread, or serialise the calls yourself.
    """


#: Longest offending value an error message repeats (longer ones are cut in the middle).
MAX_VALUE_CHARS = 80


def short_repr(value: object, limit: int = MAX_VALUE_CHARS) -> str:
    """``repr(value)`` cut to about ``limit`` characters (``'[1, 2, ... (100000 chars)]'``),
    never raising (an unprintable value or an int over Python's digit limit is described)."""
    try:
        text = repr(value)
    except Exception as exc:  # a __repr__ that raises, int beyond sys.get_int_max_str_digits
        return f"<{type(value).__name__}: unprintable ({type(exc).__name__})>"
    if len(text) <= limit:
        return text
    half = max(limit // 2 - 10, 8)
    return f"{text[:half]} ... {text[-half:]} ({len(text)} chars)"


#: Longest problem message a :class:`ConfigError` line shows (an offending value of 100 kB
#: would otherwise be repeated whole).
MAX_MESSAGE_CHARS = 1000


def _cut(text: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    if len(text) <= limit:
        return text
    half = limit // 2 - 20
    return f"{text[:half]} ... {text[-half:]} ({len(text)} chars)"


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
        #: The problems with their paths as sequences (``problems`` has them formatted).
        self.locations = [(tuple(p), msg) for p, msg in problems]
        self.problems = [(format_field_path(p), msg) for p, msg in problems]
        where = self.file if self.file is not None else "<config>"
        lines = [f"{where}: {field}: {_cut(msg)}" for field, msg in self.problems]
        super().__init__("\n".join(lines))


def error_lines(exc: BaseException, prog: str = "shellguide") -> str:
    """The command line's one format: ``<prog>: error: <file>: <field>: <what>`` per problem
    (a :class:`ConfigError` with three problems is three such lines)."""
    lines = [line for line in str(exc).splitlines() if line.strip()] or [type(exc).__name__]
    return "\n".join(f"{prog}: error: {line}" for line in lines)


class UnknownShellError(ShellguideError, ValueError):
    """A shell name the robot does not have (the message lists the valid ones).

    Attributes
    ----------
    shell
        The name that was given.
    valid
        The robot's shell names.
    """

    def __init__(self, shell: object, valid: Iterable[str], where: str | None = None) -> None:
        self.shell = shell
        self.valid = sorted(valid)
        prefix = f"{where}: " if where else ""
        super().__init__(prefix + unknown_shell_message(shell, self.valid))


def unknown_shell_message(shell: object, valid: Iterable[str]) -> str:
    """The one wording of an unknown shell, for exceptions and configuration errors alike."""
    return f"unknown shell {shell!r}; this robot's shells are {sorted(valid)}"


def check_shell(name: object, valid: Iterable[str], where: str | None = None) -> None:
    """Raise :class:`UnknownShellError` unless ``name`` is one of ``valid``.

    ``where`` (an argument or field name such as ``"readings"``) prefixes the message.
    """
    names = valid if isinstance(valid, (dict, set, frozenset)) else set(valid)
    if name not in names:
        raise UnknownShellError(name, names, where)


class FieldError(ShellguideError, ValueError):
    """A parameter (for example a :class:`~shellguide.control.ControllerConfig` field) is
    invalid; ``path`` locates it (``("weights", "link3")``) for configuration files.

    Attributes
    ----------
    path
        Field path, outermost first.
    """

    def __init__(self, path: Sequence[str | int], message: str) -> None:
        self.path = tuple(path)
        super().__init__(message)


class BackendNotInstalledError(FieldError):
    """A QP back-end was asked for by name but is not installed (the message lists those
    that are); a :class:`FieldError` on ``backend``, so a ``ValueError``."""

    def __init__(self, name: object, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        super().__init__(
            ("backend",), f"QP back-end {name!r} is not installed; available: {self.available}"
        )


class SingularMatrixError(ShellguideError, ValueError):
    """A closed-form strategy that needs an invertible matrix was given a singular one."""
