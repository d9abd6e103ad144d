"""A hold shell holds however "not pushed" is spelled (issue 11, item 8)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from tests.helpers import ROBOT

import shellguide as sg


@pytest.fixture
def hold_robot(tmp_path) -> sg.Robot:  # type: ignore[no-untyped-def]
    data = yaml.safe_load(ROBOT.read_text())
    for shell in data["shells"]:
        if shell["name"] == "link3":
            shell["hold"] = True
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return sg.load_robot(path)


@pytest.mark.parametrize("spelling", ["zeros", "none", "absent"])
def test_hold_shell_holds_for_every_spelling_of_not_pushed(
    hold_robot: sg.Robot, spelling: str
) -> None:
    q = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
    push5 = [0.01, 0.0, 0.0]
    ref = sg.Controller(hold_robot)
    held = ref.step(q, {"link3": [0.0, 0.0, 0.0], "link5": push5}, 0.001)
    readings = {"zeros": {"link3": [0.0, 0.0, 0.0]}, "none": {"link3": None}, "absent": {}}
    ctrl = sg.Controller(hold_robot)
    out = ctrl.step(q, {**readings[spelling], "link5": push5}, 0.001)
    assert "link3.translation" in out.info.active_tasks
    np.testing.assert_array_equal(out.qdot, held.qdot)
    # and the hold matters: without it link 5's push moves link 3's point
    free = sg.Controller(sg.load_robot(ROBOT)).step(q, {"link5": push5}, 0.001)
    assert not np.allclose(free.qdot, held.qdot)
