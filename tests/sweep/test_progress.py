"""Progress: cells done, rate and time left, as a plain line off a terminal."""

from __future__ import annotations

import io
import re

from shellguide.sweep.progress import Progress


def test_plain_lines_in_a_log() -> None:
    log = io.StringIO()  # not a terminal
    p = Progress(100, 40, "atlas", True, stream=log, interval=0.0)
    p.update(10, 1, 2)
    p.close()
    lines = log.getvalue().splitlines()
    assert len(lines) == 2
    assert re.fullmatch(
        r"atlas: 50/100 cells \(50%\), [\d.]+ cells/s, [\d.]+ (s|min|h) left, 1 errors, 2 workers",
        lines[-1],
    ), lines[-1]


def test_disabled_prints_nothing() -> None:
    log = io.StringIO()
    p = Progress(10, 0, "x", False, stream=log, interval=0.0)
    p.update(10, 0, 1)
    p.close()
    assert log.getvalue() == ""
