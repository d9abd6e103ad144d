"""The sweep's progress: cells done, rate and time left.

On a terminal, a tqdm bar (``name: 45%|####  | 450/1008 [01:10<01:30, 6.2cell/s, errors=0,
workers=2]``). Elsewhere (a batch job's log, ``nohup``), one plain line every
``interval`` seconds and at the end, so a log shows how far a long sweep got.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["Progress"]


def _left(seconds: float) -> str:
    if seconds != seconds or seconds == float("inf"):  # NaN or no rate yet
        return "?"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


class Progress:
    """Progress over ``total`` cells of which ``initial`` were done before (``--resume``)."""

    def __init__(
        self,
        total: int,
        initial: int,
        desc: str,
        enabled: bool,
        *,
        stream: TextIO | None = None,
        interval: float = 30.0,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.total, self.done, self.initial, self.desc = total, initial, initial, desc
        self.errors, self.workers = 0, 0
        self.interval = interval
        self._t0 = self._last = time.monotonic()
        self._bar: Any = None
        self._lines = enabled and not self.stream.isatty()
        if enabled and not self._lines:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                initial=initial,
                desc=desc,
                unit="cell",
                file=self.stream,
                mininterval=0.5,
                smoothing=0.05,
                dynamic_ncols=True,
            )

    def line(self) -> str:
        """The plain status line."""
        elapsed = max(time.monotonic() - self._t0, 1e-9)
        rate = (self.done - self.initial) / elapsed
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        share = self.done / self.total if self.total else 1.0
        return (
            f"{self.desc}: {self.done}/{self.total} cells ({share:.0%}), {rate:.2f} cells/s, "
            f"{_left(left)} left, {self.errors} errors, {self.workers} workers"
        )

    def update(self, n: int, errors: int, workers: int) -> None:
        """``n`` more cells done (``errors`` of them raised); ``workers`` now running."""
        self.done += n
        self.errors += errors
        self.workers = workers
        if self._bar is not None:
            self._bar.update(n)
            self._bar.set_postfix(errors=self.errors, workers=workers, refresh=False)
        elif self._lines and time.monotonic() - self._last >= self.interval:
            self._last = time.monotonic()
            print(self.line(), file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar (or print the last line)."""
        if self._bar is not None:
            self._bar.close()
        elif self._lines:
            print(self.line(), file=self.stream, flush=True)
