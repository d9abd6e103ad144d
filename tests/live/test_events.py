"""Issue 22 item 4: ``live`` says when it failed (a verdict line, exit status 3), and warns
while it runs; issue 21 item 7: an error inside the loop still brakes to rest and sends FINAL."""

from __future__ import annotations

import io
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.live.support import client_result, finish, run_client, start_live
from tests.live.test_live_loop import ScriptedDriver

import shellguide as sg
from shellguide.live import wire_protocol as proto
from shellguide.live.events import EXIT_VERDICT, verdict
from shellguide.live.live_config import LiveSettings
from shellguide.live.live_loop import LiveLoop
from shellguide.runtime.signals import StopRequest


def test_verdict_fails_beyond_either_threshold() -> None:
    assert verdict(100, 0.005, Counter(shutdown=40), (0.01, 0.05))["ok"]
    bad = verdict(100, 0.02, Counter(state_timeout=6), (0.01, 0.05))
    assert not bad["ok"]
    assert bad["problems"] == ["deadline misses 2.00% > 1%", "braking 6.00% > 5%"]


def test_a_run_that_brakes_too_much_warns_and_exits_3(tmp_path: Path) -> None:
    live, port = start_live(
        tmp_path, "--duration", "1.0", max_braking_fraction=0.05, status_interval=0.2
    )
    client = run_client(
        tmp_path, "push", port, "robot", "--push-time", "0.2", "--silent-time", "0.9"
    )
    assert client.wait(timeout=20) == 0
    status, out, err = finish(live)
    assert status == EXIT_VERDICT, err
    assert "live: warning: braking" in err  # while it ran
    assert "live: verdict: FAILED: braking" in out.splitlines()[-1]
    assert client_result(tmp_path, "robot")["commands"]


def test_an_error_inside_the_loop_brakes_to_rest_and_sends_final(paper_robot: sg.Robot) -> None:
    moving = np.array([1.0, -0.8, 0.5, 0.0, 0.3])

    def script(k: int) -> dict[str, Any] | None:
        if k == 30:
            raise RuntimeError("a driver bug")
        return {"qdot": moving}

    driver = ScriptedDriver(script)
    settings = LiveSettings(rate=200.0, status_interval=0, spin=0.0, deadline=1.0)
    loop = LiveLoop(paper_robot, settings, sg.ControllerConfig(), driver, out=io.StringIO())
    with pytest.raises(RuntimeError, match="a driver bug"):
        loop.run(None, StopRequest())
    cmds = np.array([c for c, _ in driver.sent])
    flags = [f for _, f in driver.sent]
    assert np.abs(cmds).max() > 0.01  # it was moving when the error came
    assert flags[-1] & proto.FLAG_FINAL and not cmds[-1].any()
    a_dt = np.asarray(paper_robot.acceleration_limit) / 200.0
    assert np.all(np.abs(np.diff(cmds, axis=0)) <= a_dt * (1 + 1e-9))
