"""Validating a file's mapping against its pydantic schema: one problem per field, and the
schema-valid rest of a file so that its other problems can be reported with them."""

from __future__ import annotations

import copy
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

from pydantic import BaseModel, ValidationError

from shellguide.core.errors import ConfigError, short_repr

__all__ = ["PartialFile", "Problem", "is_under", "valid_keys", "validate_file", "validate_partial"]

#: A problem of a file: its field path and one line saying what is wrong and what is valid.
Problem = tuple[Sequence[str | int], str]

M = TypeVar("M", bound=BaseModel)


def _submodel(annotation: Any) -> type[BaseModel] | None:
    """The pydantic model inside ``Model | None``, ``list[Model]`` or ``dict[str, Model]``."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _submodel(arg)
        if found is not None:
            return found
    return None


def valid_keys(model: type[BaseModel], loc: Sequence[str | int]) -> list[str]:
    """Valid keys of the mapping that holds the last element of ``loc`` inside ``model``."""
    current: type[BaseModel] | None = model
    for part in loc[:-1]:
        if current is None:
            return []
        if isinstance(part, str) and part in current.model_fields:
            current = _submodel(current.model_fields[part].annotation)
        # list indices and dict keys stay on the element model
    return [] if current is None else list(current.model_fields)


def _describe(err: Mapping[str, Any], model: type[BaseModel], loc: Sequence[str | int]) -> str:
    kind = err.get("type", "")
    msg = str(err.get("msg", "invalid"))
    if kind == "extra_forbidden":
        keys = valid_keys(model, loc) if loc else []
        if keys:
            return f"unknown key {loc[-1]!r}; valid keys here are {keys}"
        return "unknown key (check the spelling; see docs/configuration.md for valid keys)"
    if kind == "missing":
        return "required field is missing"
    if kind in ("too_short", "too_long"):
        ctx = err.get("ctx") or {}
        n = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        got = ctx.get("actual_length")
        bound = "at least" if kind == "too_short" else "at most"
        return f"wrong length: expected {bound} {n} values, got {got}"
    if kind == "value_error":  # our own validators' messages say what they got
        return msg.removeprefix("Value error, ")
    given = err.get("input")
    if given is not None and not isinstance(given, (dict, list)):
        return f"{msg} (got {short_repr(given)})"
    return msg


def _problems(exc: ValidationError, model: type[BaseModel]) -> list[Problem]:
    problems: list[Problem] = []
    for err in exc.errors():
        loc = [p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-"))]
        # pydantic adds union branch tags such as 'list[...]' to the path: drop them.
        loc = [p for p in loc if not (isinstance(p, str) and ("[" in p or p in ("float", "str")))]
        problems.append((loc, _describe(err, model, loc)))
    return problems


def validate_file(model: type[M], data: Any, file: str | Path | None) -> M:
    """Validate ``data`` against ``model``; errors become a :class:`ConfigError`."""
    partial = validate_partial(model, data, file)
    if partial.problems:
        raise ConfigError(file, partial.problems)
    return partial.spec


def _drop(data: Any, loc: Sequence[str | int], dropped: set[tuple[str | int, ...]]) -> bool:
    """Note the key or list entry at ``loc`` for removal (for a missing key of a list entry,
    the entry); False where nothing can be removed (the top level, a missing key of a
    mapping)."""
    if not loc:
        return False
    parent = data
    for part in loc[:-1]:
        try:
            parent = parent[part]
        except (KeyError, IndexError, TypeError):
            return False
    last = loc[-1]
    if isinstance(parent, dict) and last in parent:
        dropped.add(tuple(loc))
        return True
    if isinstance(parent, list) and isinstance(last, int) and 0 <= last < len(parent):
        dropped.add(tuple(loc))
        return True
    if isinstance(parent, dict) and len(loc) >= 2 and isinstance(loc[-2], int):
        return _drop(data, loc[:-1], dropped)  # a list entry's missing key: the whole entry
    return False


def _remove(data: Any, dropped: set[tuple[str | int, ...]]) -> None:
    """Remove the noted keys and list entries (deepest and last first, so the paths hold)."""
    for loc in sorted(
        dropped, key=lambda p: (len(p), p[-1] if isinstance(p[-1], int) else -1), reverse=True
    ):
        parent = data
        for part in loc[:-1]:
            parent = parent[part]
        del parent[loc[-1]]


@dataclass(frozen=True)
class PartialFile(Generic[M]):
    """A file's schema problems and the rest of it (:func:`validate_partial`).

    Attributes
    ----------
    spec
        The file without its bad keys and list entries (their defaults hold).
    problems
        The schema's problems, one per field.
    dropped
        The paths removed to get ``spec``.
    placeheld
        The required fields that hold a placeholder in ``spec`` (checks that depend on their
        value are not run on it).
    """

    spec: M
    problems: list[Problem]
    dropped: frozenset[tuple[str | int, ...]] = frozenset()
    placeheld: frozenset[str] = frozenset()

    def original_path(self, path: Sequence[str | int]) -> tuple[str | int, ...]:
        """``path`` in ``spec`` as a path in the file (list indices past removed entries)."""
        out: list[str | int] = []
        for part in path:
            if isinstance(part, int):
                removed = sorted(
                    d[-1] for d in self.dropped if d[:-1] == tuple(out) and isinstance(d[-1], int)
                )
                for index in removed:
                    part += 1 if index <= part else 0
            out.append(part)
        return tuple(out)

    def with_more(self, more: Sequence[Problem]) -> list[Problem]:
        """The schema's problems then those of ``more`` (found on ``spec``) that are not
        inside one of them, located in the file."""
        located = [(self.original_path(p), msg) for p, msg in more]
        return [*self.problems, *(p for p in located if not is_under(p[0], self.problems))]


def validate_partial(
    model: type[M],
    data: Any,
    file: str | Path | None,
    placeholders: Mapping[str, Any] | None = None,
) -> PartialFile[M]:
    """``data`` validated, with the schema's problems: when there are some, the spec is the
    rest of the file (each bad key or list entry removed) for the checks against the robot to
    run too, their problems reported with these (:meth:`PartialFile.with_more`). A bad
    required top-level field named in ``placeholders`` is replaced by its placeholder in the
    rest (``PartialFile.placeheld``), so the file's other problems are still found. A
    :class:`ConfigError` of the schema's problems when no rest is valid (another required
    field is bad, a list left too short, the top level)."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            file, [((), f"expected a mapping at the top level, got {type(data).__name__}")]
        )
    try:
        return PartialFile(model.model_validate(data), [])
    except ValidationError as exc:
        problems = _problems(exc, model)
    dropped: set[tuple[str | int, ...]] = set()
    placeholders = placeholders or {}
    if not all(
        _drop(data, loc, dropped) or (len(loc) == 1 and loc[0] in placeholders)
        for loc, _ in problems
    ):
        raise ConfigError(file, problems)
    rest = copy.deepcopy(data)
    _remove(rest, dropped)
    held = [k for k in placeholders if (k,) in dropped or k not in data]
    for key in held:
        rest[key] = copy.deepcopy(placeholders[key])
    try:
        spec = model.model_validate(rest)
        return PartialFile(spec, problems, frozenset(dropped), frozenset(held))
    except ValidationError:
        raise ConfigError(file, problems) from None


def is_under(path: Sequence[str | int], problems: Sequence[Problem]) -> bool:
    """Whether ``path`` is the field of one of ``problems`` or inside it (a check on the rest
    of a file that only repeats what a schema problem said)."""
    return any(tuple(path[: len(loc)]) == tuple(loc) for loc, _ in problems)
