"""The error of ``shellguide view`` (kept apart so that the CLI imports nothing heavy)."""

from __future__ import annotations

from shellguide.core.errors import ShellguideError

__all__ = ["ViewError"]


class ViewError(ShellguideError):
    """A bad argument or input file of ``shellguide view`` (CLI exit status 2)."""
