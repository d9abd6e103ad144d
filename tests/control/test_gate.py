"""Reading stamps are checked whenever they are given (issue 21, round 3, item 6): without
``input_timeout`` a stamp 10 s ahead was silently accepted."""

from __future__ import annotations

import numpy as np
import pytest

import shellguide as sg
from shellguide.control.gate import FUTURE_TOLERANCE, STALE_TOLERANCE

Q = np.array([0.0, np.pi - 0.8, 0.0, np.pi / 2, 0.0])
PUSH = {"link3": np.array([0.01, 0.0, 0.0]), "link5": np.zeros(3)}


@pytest.mark.parametrize(
    ("offset", "flag"),
    [(10.0, "reading_future"), (2 * FUTURE_TOLERANCE, "reading_future"),
     (-2 * STALE_TOLERANCE, "reading_stale"), (float("nan"), "reading_stale")],
)  # fmt: skip
def test_a_stamp_ahead_or_old_makes_no_demand_by_default(
    paper_robot: sg.Robot, offset: float, flag: str
) -> None:
    ctrl = sg.Controller(paper_robot)  # input_timeout: None (the default)
    out = ctrl.step(Q, PUSH, 0.01, now=5.0, stamps={"link3": 5.0 + offset, "link5": 5.0})
    assert f"{flag}:link3" in out.info.flags
    assert not np.any(out.qdot)


def test_a_current_stamp_drives(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot)
    out = ctrl.step(Q, PUSH, 0.01, now=5.0, stamps={"link3": 5.0, "link5": 5.0})
    assert not any(f.startswith("reading_") for f in map(str, out.info.flags))
    assert np.any(out.qdot)
