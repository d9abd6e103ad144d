"""Dotted-path overrides of a raw (not yet validated) configuration mapping.

A path names one value inside nested mappings and lists: ``controller.damping``,
``shells.link3.gain_translation``, ``inputs.0.amplitude`` (or ``inputs[0].amplitude``).
Overrides are applied to the mapping *before* it is validated, so the file's own schema
judges the result and reports any bad value under the same path (e.g.
``controller.damping: damping must be a finite number >= 0, got -1``).

Used by ``shellguide sweep`` (every axis of a sweep file is an override) and meant for
``shellguide run --set key=value``::

    data = apply_overrides(load_yaml(path), [parse_assignment("controller.damping=0.05")])

Rules: missing mapping keys are created (``shells.link3.gain_translation`` works whether the
scenario overrides that shell or not); list elements must already exist (an index is never
invented); a path may not step into a scalar. Every violation is an :class:`OverrideError`,
one line naming the path and what would be valid.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable, Mapping
from typing import Any

import yaml

from shellguide.core.errors import ShellguideError

__all__ = ["OverrideError", "apply_overrides", "parse_assignment", "parse_path", "set_path"]

FieldPath = tuple[str | int, ...]

_TOKEN = re.compile(r"\[(\d+)\]|\.?([^.\[\]]+)")


class OverrideError(ShellguideError, ValueError):
    """A dotted path or ``key=value`` assignment that cannot be applied (message names it)."""


def parse_path(path: str) -> FieldPath:
    """Split ``"inputs[0].amplitude"`` or ``"inputs.0.amplitude"`` into ``("inputs", 0, ...)``.

    Purely numeric parts become list indices. Raises :class:`OverrideError` for an empty path,
    an empty part (``a..b``) or stray brackets.
    """
    text = path.strip()
    if not text:
        raise OverrideError("empty override path; expected e.g. controller.damping")
    parts: list[str | int] = []
    pos = 0
    for match in _TOKEN.finditer(text):
        if match.start() != pos:
            break
        index, name = match.groups()
        if index is not None:
            parts.append(int(index))
        else:
            parts.append(int(name) if name.isdigit() else name)
        pos = match.end()
    if pos != len(text) or text.startswith(".") or ".." in text or text.endswith("."):
        raise OverrideError(
            f"override path {path!r} is malformed; write field names separated by dots, "
            "list indices as .0 or [0] (e.g. inputs.0.amplitude)"
        )
    return tuple(parts)


def _render(parts: FieldPath) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def set_path(data: dict[str, Any], path: str | FieldPath, value: Any) -> None:
    """Set ``value`` at ``path`` inside ``data`` in place (see the module's rules)."""
    parts = parse_path(path) if isinstance(path, str) else tuple(path)
    if not parts:
        raise OverrideError("empty override path; expected e.g. controller.damping")
    node: Any = data
    for depth, part in enumerate(parts):
        here = _render(parts[: depth + 1])
        last = depth == len(parts) - 1
        if isinstance(node, list):
            if not isinstance(part, int):
                raise OverrideError(
                    f"{here}: {_render(parts[:depth]) or 'the top level'} is a list; "
                    f"index it with a number 0..{len(node) - 1}"
                )
            if not 0 <= part < len(node):
                raise OverrideError(
                    f"{here}: index {part} out of range; {_render(parts[:depth])} has "
                    f"{len(node)} element(s) (valid indices 0..{len(node) - 1})"
                )
        elif isinstance(node, dict):
            if isinstance(part, int):
                part = str(part)  # a mapping key that happens to be numeric
        else:
            raise OverrideError(
                f"{here}: {_render(parts[:depth])} is a {type(node).__name__} "
                f"({node!r}), not a mapping or list, so it has no field {part!r}"
            )
        if last:
            node[part] = copy.deepcopy(value)
            return
        if isinstance(node, dict) and (part not in node or node[part] is None):
            node[part] = {}
        node = node[part]


def apply_overrides(
    data: Mapping[str, Any], overrides: Mapping[str, Any] | Iterable[tuple[str | FieldPath, Any]]
) -> dict[str, Any]:
    """A deep copy of ``data`` with every ``(path, value)`` set, in order.

    Parameters
    ----------
    data
        The raw mapping (e.g. a YAML file's contents); it is not modified.
    overrides
        ``{path: value}`` or ``(path, value)`` pairs; later pairs win on the same path.
    """
    out = copy.deepcopy(dict(data))
    items = overrides.items() if isinstance(overrides, Mapping) else overrides
    for path, value in items:
        set_path(out, path, value)
    return out


def parse_assignment(text: str) -> tuple[str, Any]:
    """``"controller.damping=0.05"`` to ``("controller.damping", 0.05)``.

    The value is read as YAML (``0.05``, ``true``, ``[0, 0, 0.2]``, ``pi/2`` stays a string
    for the schema's number parser). Raises :class:`OverrideError` without ``=`` or for a
    value that is not valid YAML.
    """
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise OverrideError(f"{text!r}: expected key=value, e.g. controller.damping=0.05")
    parse_path(key)
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0]
        raise OverrideError(f"{key.strip()}: value {raw!r} is not valid YAML ({first})") from None
    return key.strip(), value
