"""The view's two targets, measured in headless Chromium: ``python -m benchmarks.view``.

1. **First frame of a replay** of a 2 s, 4-method run (Table 3 trajectory 2, as
   ``shellguide compare`` writes it): ``shellguide view DIR`` is started as a subprocess, the
   time to a listening server is taken, then an already running Chromium opens the page and
   screenshots are polled until the robot is drawn at its projected pixels. Baseline in the
   same process: an empty viser page holding one box, opened the same way (what viser and the
   browser cost by themselves).
2. **Live drag**: ``LiveApp`` on the paper's robot with a browser connected, a real mouse drag
   held on a shell's gizmo; over the window: controller ticks per second and lateness, page
   frames sent per second and web-socket frames the browser received per second. Baseline in
   the same process: the controller loop alone (no page thread, no browser) for as long.

``--figure PATH`` also writes the docs screenshot (side by side, mid-run). Load average
(``os.getloadavg``) is recorded before and after each part: the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from tests.view.browser import Browser
from tests.view.probe import coloured_mask, drawn_fraction, project, robot_points

import shellguide as sg
from shellguide.results.report import write_results
from shellguide.runtime.scheduler import FixedRateLoop
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import compare
from shellguide.view.data import load_replay
from shellguide.view.geometry import CAMERA_FOV, look_direction, robot_drawing
from shellguide.view.live import LiveApp
from shellguide.view.replay import ReplayApp
from shellguide.view.server import free_port, server_url, start_server

ROOT = Path(__file__).resolve().parents[1]
W, H = 1400, 900
PANEL_X = W - 430
Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def _wait_http(url: str, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            with urllib.request.urlopen(url, timeout=1.0):
                return
        except OSError:
            time.sleep(0.02)
    raise RuntimeError(f"{url}: not listening after {timeout} s")


def _until_drawn(b: Browser, pixels: np.ndarray, timeout: float = 90.0) -> float:
    """Seconds until the robot is drawn (screenshot polling: an upper bound)."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        if drawn_fraction(b.screenshot(), pixels, exclude_x_from=PANEL_X) >= 0.8:
            return time.perf_counter() - t0
    raise RuntimeError("robot not drawn")


def first_frame(b: Browser, result: Path, repeats: int) -> dict[str, Any]:
    """Replay command start to listening, page open to first frame; and the box baseline."""
    rp = load_replay(result)
    reach = robot_drawing(rp.robot).reach
    position, look_at = look_direction(reach)
    pixels = project(
        robot_points(rp.robot, rp.runs["qp"].q[0]), position, look_at, CAMERA_FOV, W, H
    )
    ready, frame, box = [], [], []
    load_before = _load()
    for _ in range(repeats):
        port = free_port()
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "shellguide.cli", "view", str(result), "--port", str(port)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            _wait_http(f"http://127.0.0.1:{port}/", 60.0)
            ready.append(time.perf_counter() - t0)
            b.navigate(f"http://127.0.0.1:{port}/")
            frame.append(_until_drawn(b, pixels))
        finally:
            proc.terminate()
            proc.wait(timeout=10)
        b.navigate("about:blank")
        # Baseline: an empty viser page with one box, same browser, same polling.
        server = start_server("127.0.0.1", 0)
        server.scene.configure_environment_map(None)
        server.scene.add_box("/box", color=(220, 40, 40), dimensions=(0.4, 0.4, 0.4))
        server.initial_camera.fov = CAMERA_FOV
        server.initial_camera.position = tuple(position)
        server.initial_camera.look_at = (0.0, 0.0, 0.0)
        centre = project(np.zeros((1, 3)), position, (0.0, 0.0, 0.0), CAMERA_FOV, W, H)
        try:
            b.navigate(server_url(server))
            box.append(_until_drawn(b, centre))
        finally:
            server.stop()
        b.navigate("about:blank")
    med = {k: float(np.median(v)) for k, v in (("ready", ready), ("frame", frame), ("box", box))}
    return {
        "command_to_listening_s": ready,
        "page_to_first_frame_s": frame,
        "baseline_box_page_to_first_frame_s": box,
        "median_command_to_first_frame_s": med["ready"] + med["frame"],
        "median_page_to_first_frame_s": med["frame"],
        "median_ratio_to_box_page": med["frame"] / med["box"],
        "load_before": load_before,
        "load_after": _load(),
    }


def live(b: Browser, seconds: float, realtime: bool = False) -> dict[str, Any]:
    """Controller and page rates while a gizmo is held displaced in the browser."""
    robot = sg.load_robot(ROOT / "configs" / "robot_5dof.yaml")
    # Baseline: the controller loop alone, same robot and solver, no page, no browser.
    alone_ctrl = sg.Controller(robot, solver="qp")
    state = {"q": Q0.copy()}
    reading = {"link3": np.array([0.01, 0.0, 0.0])}

    def tick() -> None:
        out = alone_ctrl.step(state["q"], reading, 1e-3)
        state["q"] = np.asarray(pin.integrate(robot.model, state["q"], out.qdot * 1e-3))

    load_before = _load()
    loop = FixedRateLoop(tick, 1e-3, realtime=realtime)
    loop.start()
    time.sleep(seconds)
    alone = loop.stats()
    loop.stop()

    server = start_server("127.0.0.1", 0)
    app = LiveApp(server, robot, q0=Q0, solver="qp", page_hz=50.0)
    app.loop = FixedRateLoop(
        app._tick,
        app.dt,
        name="shellguide-controller",
        realtime=realtime,
    )
    app.start()
    try:
        b.watch_websocket_frames()
        b.navigate(server_url(server))
        pixels = project(robot_points(robot, Q0), *app.camera, CAMERA_FOV, W, H)
        _until_drawn(b, pixels)
        pose = app.view.shell_pose("link3")
        scale = float(app.gizmos["link3"].scale)
        grab = pose.translation + 0.25 * scale * (pose.rotation[:, 0] + pose.rotation[:, 1])
        start = project(grab[None, :], *app.camera, CAMERA_FOV, W, H)[0]
        b.mouse("mouseMoved", *start, buttons=0)
        b.mouse("mousePressed", *start)
        for k in range(1, 9):
            b.mouse("mouseMoved", start[0] - 5 * k, start[1] + 3 * k)
        end = time.monotonic() + 5.0
        while not np.any(app.readings["link3"] != 0) and time.monotonic() < end:
            b.pump(0.05)
        held = bool(np.any(app.readings["link3"] != 0))
        t0, f0, k0 = time.perf_counter(), app.page_frames, app.loop.ticks
        b.pump(seconds)  # button still held: the shell stays displaced
        t1 = time.perf_counter()
        st = app.loop.stats()
        frames = b.frame_times(t0)
        b.mouse("mouseReleased", start[0] - 40, start[1] + 24)
        gaps = np.diff(frames) * 1e3 if frames.size > 2 else np.array([np.nan])
        moved = float(np.linalg.norm(app.q - Q0))
    finally:
        app.close()
        server.stop()
    return {
        "realtime": app.loop.realtime_active,
        "drag_held": held,
        "joint_motion_norm_rad": moved,
        "window_s": t1 - t0,
        "controller_ticks_per_s": (app.loop.ticks - k0) / (t1 - t0),
        "controller_stats": {**st.summary(), "rate_hz": st.rate_hz()},
        "page_frames_sent_per_s": (app.page_frames - f0) / (t1 - t0),
        "browser_ws_frames_per_s": frames.size / (t1 - t0),
        "browser_frame_gap_ms_p50_p99_max": [float(np.percentile(gaps, p)) for p in (50, 99, 100)],
        "baseline_controller_alone": {**alone.summary(), "rate_hz": alone.rate_hz()},
        "load_before": load_before,
        "load_after": _load(),
    }


def figure(b: Browser, result: Path, out: Path) -> None:
    """The docs screenshot: four methods side by side, mid-run."""
    server = start_server("127.0.0.1", 0)
    app = ReplayApp(server, load_replay(result))
    try:
        app.shown["variable_damping_svd"].value = True
        app.layout.value = "side by side"
        app.slider.value = 0.9
        b.navigate(server_url(server))
        time.sleep(1.0)
        end = time.monotonic() + 90.0
        while coloured_mask(b.screenshot())[:, :PANEL_X].sum() < 5000:
            if time.monotonic() > end:
                print("figure: the replay was not drawn within 90 s", file=sys.stderr)
                break
        b.evaluate(
            "document.querySelectorAll('.mantine-Notification-closeButton').forEach(e => e.click())"
        )
        time.sleep(1.5)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(b.screenshot_png())
    finally:
        app.close()
        server.stop()


def _print_live(key: str, lv: dict[str, Any]) -> None:
    cs, al = lv["controller_stats"], lv["baseline_controller_alone"]
    late = cs["jitter"]
    gaps = "/".join(f"{g:.0f}" for g in lv["browser_frame_gap_ms_p50_p99_max"])
    print(
        f"{key} drag (held: {lv['drag_held']}, SCHED_FIFO: {lv['realtime']}): controller "
        f"{lv['controller_ticks_per_s']:.1f} ticks/s, late p50/p99/max "
        f"{late['p50_us']:.0f}/{late['p99_us']:.0f}/{late['max_us']:.0f} us, "
        f"skipped {cs['skipped_ticks']}; page sent {lv['page_frames_sent_per_s']:.1f}/s, browser "
        f"received {lv['browser_ws_frames_per_s']:.1f} ws frames/s (gap p50/p99/max {gaps} ms)"
    )
    print(
        f"  baseline, controller alone: {al['rate_hz']:.1f} ticks/s, late p99 "
        f"{al['jitter']['p99_us']:.0f} us; load {lv['load_before']} -> {lv['load_after']}"
    )


def main(argv: list[str] | None = None) -> int:
    """Run both measurements; print a summary, write JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--repeats", type=int, default=3, help="first-frame repetitions")
    ap.add_argument("--seconds", type=float, default=5.0, help="live measurement window")
    ap.add_argument("--figure", type=Path, help="write the docs screenshot here")
    ap.add_argument("--realtime", action="store_true", help="also live with SCHED_FIFO")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        sc = load_scenario(ROOT / "scenarios" / "paper_trajectory2.yaml")
        result = write_results(Path(tmp), sc, compare(sc), plots=False)
        with Browser(W, H) as b:
            out: dict[str, Any] = {"cpus": os.cpu_count()}
            out["first_frame"] = first_frame(b, result, args.repeats)
            out["live"] = live(b, args.seconds)
            if args.realtime:
                out["live_realtime"] = live(b, args.seconds, realtime=True)
            report(out, args.json)
            if args.figure is not None:
                figure(b, result, args.figure)
    return 0


def report(out: dict[str, Any], path: Path | None) -> None:
    """Print the summary; write the JSON."""
    ff = out["first_frame"]
    print(
        f"replay first frame (2 s, 4 methods): command->listening "
        f"{np.median(ff['command_to_listening_s']):.2f} s, page->frame "
        f"{ff['median_page_to_first_frame_s']:.2f} s (empty viser page "
        f"{np.median(ff['baseline_box_page_to_first_frame_s']):.2f} s, ratio "
        f"{ff['median_ratio_to_box_page']:.2f}), total {ff['median_command_to_first_frame_s']:.2f}"
        f" s; load {ff['load_before']} -> {ff['load_after']}"
    )
    for key in ("live", "live_realtime"):
        if key in out:
            _print_live(key, out[key])
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    sys.exit(main())
