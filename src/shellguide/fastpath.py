"""The switch of the tick's fast paths, for testing them against the general code.

Each fast path of :meth:`shellguide.Controller.step` is an exact shortcut in front of the
general code it replaces in the common case (docs/performance.md, "Fast paths"): the position
box skipped when no joint is near a position limit, the input checks of a float64 array of
the right shape, the back-end call without an ``np.errstate`` guard when the back-end does no
NumPy arithmetic. :func:`reference_path` turns them off, so that a test can replay the same
inputs through both and compare every command and diagnostic
(``tests/control/test_fast_paths.py``). Not for production use: it is process-wide.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["ENABLED", "reference_path"]

#: Whether the fast paths are taken (read on every tick).
ENABLED = True


@contextmanager
def reference_path() -> Iterator[None]:
    """Within the block, every tick takes the general code (the reference implementation)."""
    global ENABLED
    previous, ENABLED = ENABLED, False
    try:
        yield
    finally:
        ENABLED = previous
