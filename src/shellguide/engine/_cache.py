"""numba's on-disk cache, keyed on every engine source file (not only the function's own).

numba validates a cached function against its own file's modification time and size only:
a change to a function it calls in another module (a guidance term in ``guidance.py`` called
from ``tick.py``) would leave the cached ``tick`` stale. The locators below stamp each
engine function with all of this package's source files, so any change recompiles.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from numba.core import caching

_ROOT = Path(__file__).resolve().parent


def _stamp() -> tuple[tuple[str, float, int], ...]:
    out = []
    for path in sorted(_ROOT.glob("*.py")):
        st = os.stat(path)
        out.append((path.name, st.st_mtime, st.st_size))
    return tuple(out)


def _ours(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().parent == _ROOT
    except OSError:
        return False


class _InTree(caching.InTreeCacheLocator):
    def get_source_stamp(self) -> Any:
        return _stamp()

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        return super().from_function(py_func, py_file) if _ours(py_file) else None  # type: ignore[no-untyped-call]


class _UserWide(caching.UserWideCacheLocator):
    def get_source_stamp(self) -> Any:
        return _stamp()

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        return super().from_function(py_func, py_file) if _ours(py_file) else None  # type: ignore[no-untyped-call]


_classes = caching.CacheImpl._locator_classes
if _InTree.__name__ not in {c.__name__ for c in _classes}:
    _classes[:0] = [_InTree, _UserWide]
