"""The pages in a real headless Chromium: the robot is drawn, the slider and a gizmo drive it.

Skipped only where no Chromium can be found (``make test`` installs Debian's ``chromium``
when it is missing). WebGL runs on SwiftShader, so frames are slow (seconds under load):
every wait polls with a generous timeout, never a fixed sleep that assumes a speed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from tests.view.browser import Browser, find_chromium

import shellguide as sg

pytest.importorskip("viser", reason="the view extra (viser) is not installed")
if find_chromium() is None:
    pytest.skip(
        "no chromium executable (make test installs it: apt-get install chromium)",
        allow_module_level=True,
    )

from tests.view.probe import coloured_mask, drawn_fraction, project, robot_points

from shellguide.view.data import load_replay
from shellguide.view.geometry import CAMERA_FOV
from shellguide.view.live import LiveApp
from shellguide.view.replay import ReplayApp
from shellguide.view.server import server_url, start_server

W, H = 1000, 660
#: Deadline (s) of a wait for the server or the page: generous, so a loaded machine passes.
PATIENCE = 60.0
#: The control panel covers the right of the page.
PANEL_X = W - 430
SLIDER_JS = """(() => {
  const thumb = document.querySelector('[role=slider]');
  const track = thumb.closest('.mantine-Slider-root').getBoundingClientRect();
  const t = thumb.getBoundingClientRect();
  return [track.left, track.width, t.left + t.width / 2, t.top + t.height / 2];
})()"""


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with Browser(W, H) as b:
        yield b


def _until(cond: Callable[[], bool], timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(0.05)


def _pixels(app: ReplayApp | LiveApp, robot: sg.Robot, q: np.ndarray) -> np.ndarray:
    position, look_at = app.camera
    return project(robot_points(robot, q), position, look_at, CAMERA_FOV, W, H)


def _wait_drawn(browser: Browser, pixels: np.ndarray, timeout: float = 45.0) -> np.ndarray:
    end = time.monotonic() + timeout
    while True:
        img = browser.screenshot()
        if drawn_fraction(img, pixels, exclude_x_from=PANEL_X) >= 0.8:
            return img
        if time.monotonic() > end:
            frac = drawn_fraction(img, pixels, exclude_x_from=PANEL_X)
            raise AssertionError(f"robot not drawn after {timeout:.0f} s ({frac:.0%} of points)")


def test_replay_draws_the_robot_and_the_slider_moves_it(
    browser: Browser, result_dir: Path, tmp_path: Path
) -> None:
    server = start_server("127.0.0.1", 0)
    app = ReplayApp(server, load_replay(result_dir))
    try:
        run = app.methods["qp"].run
        at_start = _pixels(app, app.robot, run.q[0])
        assert np.all(at_start[:, 0] < PANEL_X), "camera should frame the robot left of the panel"
        browser.navigate(server_url(server))
        first = _wait_drawn(browser, at_start)
        (tmp_path / "replay.png").write_bytes(browser.screenshot_png())
        # Not vacuous: the same points squeezed into an empty patch of floor (below the
        # robot, right of the axes gizmo; the camera frames the robot, so no fixed offset
        # stays off it) are background.
        span = np.ptp(at_start, axis=0) + 1e-9
        unit = (at_start - at_start.min(axis=0)) / span
        empty = np.array([80.0, 555.0]) + unit * np.array([110.0, 85.0])
        assert drawn_fraction(first, empty) < 0.3

        left, width, x0, y0 = browser.evaluate(SLIDER_JS)
        target = left + 0.75 * width
        browser.drag([(x0 + (target - x0) * s / 12, y0) for s in range(13)])
        _until(lambda: float(app.slider.value) > 0.2, PATIENCE, "the slider value at the server")
        t = float(app.slider.value)
        assert t == pytest.approx(0.75 * app.replay.duration, abs=0.06)
        later = _pixels(app, app.robot, run.q[run.index(t)])
        assert np.max(np.linalg.norm(later - at_start, axis=1)) > 10.0  # a visible change
        moved = _wait_drawn(browser, later)
        changed = np.any(first[:, :PANEL_X] != moved[:, :PANEL_X], axis=2)
        robot_area = coloured_mask(first)[:, :PANEL_X] | coloured_mask(moved)[:, :PANEL_X]
        assert changed[robot_area].mean() > 0.2, "the drawn robot did not change"
    finally:
        app.close()
        server.stop()


def test_live_gizmo_drag_moves_the_robot(browser: Browser, paper_robot: sg.Robot) -> None:
    q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
    server = start_server("127.0.0.1", 0)
    app = LiveApp(server, paper_robot, q0=q0, solver="qp")
    app.start()
    try:
        browser.navigate(server_url(server))
        _wait_drawn(browser, _pixels(app, paper_robot, q0))
        pose = app.view.shell_pose("link3")
        scale = float(app.gizmos["link3"].scale)
        position, look_at = app.camera
        seen = np.zeros(3)
        # Grab the gizmo's in-plane (xy) handle near its centre and pull it across the screen.
        for f in (0.25, 0.15, 0.35):
            grab = pose.translation + f * scale * (pose.rotation[:, 0] + pose.rotation[:, 1])
            start = project(grab[None, :], position, look_at, CAMERA_FOV, W, H)[0]
            browser.mouse("mouseMoved", *start, buttons=0)
            browser.mouse("mousePressed", *start)
            for k in range(1, 9):
                browser.mouse("mouseMoved", start[0] - 5 * k, start[1] + 3 * k)
                time.sleep(0.02)
            try:
                _until(lambda: bool(np.any(app.readings["link3"] != 0)), 10.0, "a reading")
            except AssertionError:
                browser.mouse("mouseReleased", start[0] - 40, start[1] + 24)
                continue  # this grab point missed the handle: try the next one
            seen = app.readings["link3"].copy()
            try:  # held until the loop (its own thread, slow under load) has moved the robot
                _until(lambda: not np.allclose(app.q, q0, atol=1e-3), PATIENCE, "the robot to move")
            finally:
                browser.mouse("mouseReleased", start[0] - 40, start[1] + 24)
            break
        assert np.hypot(seen[0], seen[1]) > 1e-3, "dragging the gizmo gave no reading"
        assert not np.allclose(app.q, q0, atol=1e-3)
        # Let go: the shell springs back, the command goes to rest. The headless page can miss
        # a release event while it is busy (seen once in four full-suite runs at load ~1): the
        # release is sent again until the shell is back, as a person would let go again.
        released = lambda: bool(np.all(app.readings["link3"] == 0))  # noqa: E731
        for _ in range(3):
            try:
                _until(released, 15.0, "the release")
                break
            except AssertionError:
                browser.mouse("mouseReleased", start[0] - 40, start[1] + 24)
        _until(released, PATIENCE, "the release")
        _until(lambda: float(np.linalg.norm(app.qdot)) < 1e-6, PATIENCE, "the robot to stop")
        assert app.loop.error is None
    finally:
        app.close()
        server.stop()


#: The scenario selector: the combobox input the ``scenario`` label names (or null).
FIND_SELECTOR = """const label = [...document.querySelectorAll('label')].find(
    l => l.textContent.trim() === 'scenario');
  const input = label && document.getElementById(label.htmlFor);"""
#: The centre of the scenario selector, or null while it is not laid out.
SELECTOR_JS = f"""(() => {{
  {FIND_SELECTOR}
  if (!input) return null;
  const r = input.getBoundingClientRect();
  return r.width > 0 ? [r.left + r.width / 2, r.top + r.height / 2] : null;
}})()"""
#: The scenario the page's selector shows.
SELECTOR_VALUE_JS = f"(() => {{ {FIND_SELECTOR} return input ? input.value : null; }})()"
#: The centre of the visible option called %s of an open selector's list, or null.
OPTION_JS = """(() => {
  const option = [...document.querySelectorAll('[role=option]')].find(
    o => o.textContent.trim() === %s && o.getBoundingClientRect().width > 0);
  if (!option) return null;
  const r = option.getBoundingClientRect();
  return [r.left + r.width / 2, r.top + r.height / 2];
})()"""


def _click(browser: Browser, x: float, y: float) -> None:
    browser.mouse("mouseMoved", x, y, buttons=0)
    browser.mouse("mousePressed", x, y)
    browser.mouse("mouseReleased", x, y)


def _choose(browser: Browser, option: str) -> None:
    """Open the scenario selector with a click and click ``option`` in its list, as a person
    does (the list opens on the next frame: waited for, the click repeated if it was lost)."""
    found: list[list[float]] = []

    def list_open() -> bool:
        at = browser.evaluate(OPTION_JS % repr(option))
        if at is None:
            return False
        found.append(at)
        return True

    _until(lambda: browser.evaluate(SELECTOR_JS) is not None, PATIENCE, "the scenario selector")
    end = time.monotonic() + PATIENCE
    while not found:
        _click(browser, *browser.evaluate(SELECTOR_JS))
        try:
            _until(list_open, 10.0, f"the selector's option {option!r}")
        except AssertionError:
            if time.monotonic() > end:
                raise
    _click(browser, *found[-1])


def test_a_multi_scenario_page_switches_scenario(browser: Browser, tmp_path: Path) -> None:
    """The README's ``compare A B --out results/cmp`` then ``view results/cmp``: a person
    clicks the scenario selector and chooses the second scenario; the page shows it."""
    from tests.view.test_multi import _compare_two

    from shellguide.view.multi import MultiReplayApp, load_replays

    server = start_server("127.0.0.1", 0)
    app = MultiReplayApp(server, load_replays(_compare_two(tmp_path)))
    try:
        browser.navigate(server_url(server))
        first_q = app.app.methods["dls"].run.q[0]
        at_first = _pixels(app.app, app.robot_of("first"), first_q)
        first = _wait_drawn(browser, at_first)
        assert str(app.selector.value) == "first"
        before = app.app
        _choose(browser, "second")
        _until(lambda: app.app is not before, PATIENCE, "the server to show the second scenario")
        assert app.scenario == "second" and str(app.selector.value) == "second"
        second_q = app.app.methods["dls"].run.q[0]
        at_second = _pixels(app.app, app.robot_of("second"), second_q)
        assert np.max(np.linalg.norm(at_second - at_first, axis=1)) > 5  # a visible change
        moved = _wait_drawn(browser, at_second)
        changed = np.any(first[:, :PANEL_X] != moved[:, :PANEL_X], axis=2)
        robot_area = coloured_mask(first)[:, :PANEL_X] | coloured_mask(moved)[:, :PANEL_X]
        assert changed[robot_area].mean() > 0.2, "the drawn robot did not change"
        _until(
            lambda: (
                browser.evaluate(
                    SELECTOR_JS.replace(
                        "return r.width > 0 ? [r.left + r.width / 2, r.top + r.height / 2] : null;",
                        "return input.value;",
                    )
                )
                == "second"
            ),
            PATIENCE,
            "the page's selector to show 'second'",
        )
    finally:
        app.close()
        server.stop()
