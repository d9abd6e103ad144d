"""What the live loop tells the operator: watchdog events, flags, warnings and the verdict.

A watchdog's first firing of each kind is printed at once (``live: state_timeout: braking
(resumes on fresh input)``), later ones are summed into the next status line. The verdict
(docs/live.md, "Verdict"): a run fails when its deadline misses or its braking ticks (other
than the final stop) exceed ``max_miss_fraction`` or ``max_braking_fraction`` of its ticks;
a running total beyond a threshold is warned about on the status line.
"""

from __future__ import annotations

from collections import Counter
from typing import Any, TextIO

__all__ = ["EXIT_VERDICT", "Events", "verdict"]

#: Exit status of ``shellguide live`` when the verdict is a failure (2 is a usage error).
EXIT_VERDICT = 3


class Events:
    """Counts watchdog transitions, braking ticks by reason and one-off flags.

    Parameters
    ----------
    out
        Where the lines go.
    """

    def __init__(self, out: TextIO) -> None:
        self.out = out
        self.events: Counter[str] = Counter()  # watchdog transitions by reason
        self.braking: Counter[str] = Counter()  # braking ticks by reason
        self.flags: Counter[str] = Counter()  # e.g. measured_overspeed, reading_future
        self._unreported: Counter[str] = Counter()
        self._warned: set[str] = set()
        self.reason: str | None = "state_timeout"  # nothing received yet

    def transition(self, reason: str | None) -> bool:
        """Record this tick's braking reason; whether it changed (``True``: a transition)."""
        if reason is not None:
            self.braking[reason] += 1
        if reason == self.reason:
            return False
        if reason is not None:
            self.events[reason] += 1
            if self.events[reason] == 1 and reason != "shutdown":
                print(f"live: {reason}: braking (resumes on fresh input)", file=self.out)
            else:
                self._unreported[reason] += 1
        self.reason = reason
        return True

    def flag(self, kind: str, first_line: str) -> None:
        """Count a flag; the first of each kind is printed (``first_line``)."""
        self.flags[kind] += 1
        if self.flags[kind] == 1:
            print(f"live: {kind}: {first_line}", file=self.out, flush=True)

    def say(self, line: str) -> None:
        """Print one line now."""
        print(f"live: {line}", file=self.out, flush=True)

    def report(self) -> None:
        """The events since the last call (after a status line)."""
        pending = {k: v for k, v in self._unreported.items() if k != "shutdown"}
        if pending:
            text = ", ".join(f"{k} x{v}" for k, v in sorted(pending.items()))
            print(f"live: braking events since the last status line: {text}", file=self.out)
        self._unreported.clear()

    def warn(self, ticks: int, misses: float, thresholds: tuple[float, float]) -> None:
        """Warn (once per kind and status line) when a running fraction exceeds its
        threshold."""
        for kind, fraction, limit in _fractions(ticks, misses, self.braking, thresholds):
            if fraction > limit:
                print(
                    f"live: warning: {kind} {100 * fraction:.2f}% of the ticks so far "
                    f"(threshold {100 * limit:g}%)",
                    file=self.out,
                    flush=True,
                )


def _fractions(
    ticks: int, misses: float, braking: Counter[str], thresholds: tuple[float, float]
) -> list[tuple[str, float, float]]:
    braked = sum(v for k, v in braking.items() if k != "shutdown")
    return [
        ("deadline misses", misses, thresholds[0]),
        ("braking", braked / max(ticks, 1), thresholds[1]),
    ]


def verdict(
    ticks: int, misses: float, braking: Counter[str], thresholds: tuple[float, float]
) -> dict[str, Any]:
    """``{"ok": bool, "problems": [...]}``: each fraction beyond its threshold is a problem
    (``misses``: the share of scheduled ticks missed, ``TickStats.miss_fraction``)."""
    problems = [
        f"{kind} {100 * fraction:.2f}% > {100 * limit:g}%"
        for kind, fraction, limit in _fractions(ticks, misses, braking, thresholds)
        if fraction > limit
    ]
    return {"ok": not problems, "problems": problems}
