"""Crash-safe output: atomic file writes and all-or-nothing result directories.

A result file is written to a temporary file in the same directory, flushed to disk and moved
over its final name with :func:`os.replace` (atomic on POSIX and Windows for one file system).
A directory of results is built under a hidden staging name and swapped in with two renames,
so a killed run leaves either the complete previous directory or none, never a mixture or a
half-written file.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "STAGING_MARK",
    "atomic_write_bytes",
    "atomic_write_text",
    "is_nonempty_dir",
    "remove_stale_staging",
    "staged_directory",
]

#: Hidden staging and retired directories carry this mark in their names.
STAGING_MARK = ".shellguide-"


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same directory + rename).

    The file gets the usual permissions (``0o666 & ~umask``), not mkstemp's private ``0o600``.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(target.parent)


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def is_nonempty_dir(path: str | Path) -> bool:
    """Whether ``path`` is a directory with at least one entry that is not a staging leftover
    of a killed run (those carry :data:`STAGING_MARK` and hold no results)."""
    p = Path(path)
    return p.is_dir() and any(not e.name.startswith(STAGING_MARK) for e in p.iterdir())


def remove_stale_staging(parent: str | Path) -> list[Path]:
    """Delete staging/retired directories left in ``parent`` by killed runs; return them."""
    p = Path(parent)
    removed: list[Path] = []
    if not p.is_dir():
        return removed
    for entry in p.iterdir():
        if not entry.name.startswith(STAGING_MARK):
            continue
        if entry.is_symlink():  # a retired result symlink: remove the link, not its target
            entry.unlink(missing_ok=True)
        elif entry.is_dir():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            continue
        removed.append(entry)
    return removed


@contextlib.contextmanager
def staged_directory(final: str | Path) -> Iterator[Path]:
    """Build a directory under a hidden staging name; on success swap it in for ``final``.

    Yields the staging directory to fill. On normal exit an existing ``final`` is renamed away,
    the staging directory renamed to ``final`` and the old one deleted. On an exception the
    staging directory is deleted and ``final`` is left untouched. If the process is killed,
    ``final`` is either the complete old directory or (between the two renames) absent; the
    leftovers carry :data:`STAGING_MARK` and :func:`remove_stale_staging` deletes them.
    """
    target = Path(final)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_MARK}{target.name}.tmp-", dir=target.parent))
    os.chmod(staging, 0o777 & ~_umask())
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    _fsync_dir(staging)
    retired: Path | None = None
    if target.exists() or target.is_symlink():
        retired = Path(
            tempfile.mkdtemp(prefix=f"{STAGING_MARK}{target.name}.old-", dir=target.parent)
        )
        os.rmdir(retired)
        os.replace(target, retired)
    os.replace(staging, target)
    _fsync_dir(target.parent)
    if retired is not None:
        if retired.is_symlink():  # a result name that was a symlink: drop the link only
            retired.unlink(missing_ok=True)
        else:
            shutil.rmtree(retired, ignore_errors=True)
