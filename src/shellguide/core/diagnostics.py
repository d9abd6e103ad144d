"""Typed diagnostics of a control tick: input flags and active bounds.

Both are ``str`` subclasses whose text is the documented string form (``"reading_clamped:link3"``,
``"joint2:velocity_upper"``), so CSV files, logs and code comparing with strings keep working;
their attributes (``kind``, ``subject``, ``side``...) are what code should read. No control
decision of shellguide reads the text. Instances are built once (per shell, per joint and bound)
and reused every tick.
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = ["FLAG_KINDS", "ActiveBound", "Flag", "FlagKind"]

FlagKind = Literal[
    "no_reading",
    "reading_nonfinite",
    "reading_stale",
    "reading_future",
    "reading_clamped",
    "input_timeout",
    "q_nonfinite",
    "unreachable",
    "task_failed",
    "limit_failed",
    "collision",
    "collision_relaxed",
]

#: Every flag kind, in the order docs/api.md documents them (the values of :data:`FlagKind`).
FLAG_KINDS: tuple[str, ...] = get_args(FlagKind)


class Flag(str):
    """One input problem the controller handled this tick.

    Attributes
    ----------
    kind
        One of :data:`FLAG_KINDS`.
    subject
        The shell (reading flags), the joint (``unreachable``), the pair ``"<a>-<b>"``
        (``collision``: its row bounds the command; ``collision_relaxed``: its row was
        relaxed to the limit box, docs/obstacles.md) or ``None``.
    limit
        For ``unreachable``: the limit whose box the previous command could not reach.

    The text is ``"<kind>:<shell>"``, ``"<kind>"`` or ``"<limit>_unreachable:<joint>"``.
    """

    __slots__ = ("kind", "limit", "subject")
    kind: str
    subject: str | None
    limit: str | None

    def __new__(cls, kind: str, subject: str | None = None, limit: str | None = None) -> Flag:
        if kind not in FLAG_KINDS:
            raise ValueError(f"flag kind must be one of {list(FLAG_KINDS)}, got {kind!r}")
        if kind == "unreachable":
            if limit is None or subject is None:
                raise ValueError("an 'unreachable' flag needs a limit and a joint")
            text = f"{limit}_unreachable:{subject}"
        else:
            text = kind if subject is None else f"{kind}:{subject}"
        self = super().__new__(cls, text)
        self.kind = kind
        self.subject = subject
        self.limit = limit
        return self

    def __reduce__(self) -> tuple[type[Flag], tuple[str, str | None, str | None]]:
        return (Flag, (self.kind, self.subject, self.limit))


class ActiveBound(str):
    """One bound of the limit box that the command touches.

    Attributes
    ----------
    joint
        Joint name.
    joint_index
        Its velocity index.
    limit
        The limit's name (``"acceleration"``, ``"velocity"``, ``"position"`` or a user limit's).
    side
        ``"lower"`` or ``"upper"``.

    The text is ``"<joint>:<limit>_<side>"``.
    """

    __slots__ = ("joint", "joint_index", "limit", "side")
    joint: str
    joint_index: int
    limit: str
    side: str

    def __new__(cls, joint: str, joint_index: int, limit: str, side: str) -> ActiveBound:
        if side not in ("lower", "upper"):
            raise ValueError(f"side must be 'lower' or 'upper', got {side!r}")
        self = super().__new__(cls, f"{joint}:{limit}_{side}")
        self.joint = joint
        self.joint_index = joint_index
        self.limit = limit
        self.side = side
        return self

    def __reduce__(self) -> tuple[type[ActiveBound], tuple[str, int, str, str]]:
        return (ActiveBound, (self.joint, self.joint_index, self.limit, self.side))
