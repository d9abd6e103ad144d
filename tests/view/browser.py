"""Headless Chromium driven over the DevTools protocol, for tests, benchmarks and figures.

No WebDriver: Chromium is started with ``--remote-debugging-port=0``, the port it picked is
read from ``DevToolsActivePort`` in its fresh profile directory, and one page target is
driven over a web socket (the ``websockets`` package viser already depends on). WebGL runs
on SwiftShader (software), so no display or GPU is needed.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CHROMIUM_FLAGS", "Browser", "BrowserError", "find_chromium"]

#: Flags that work headless, as root, without a display, GPU, network or first-run UI.
CHROMIUM_FLAGS: tuple[str, ...] = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
)


class BrowserError(RuntimeError):
    """Chromium could not be started or did not answer."""


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable (``$SHELLGUIDE_CHROMIUM`` first), or None."""
    env = os.environ.get("SHELLGUIDE_CHROMIUM")
    if env:
        return env if Path(env).is_file() else None
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


class Browser:
    """One headless Chromium with one page; close it (or use ``with``).

    Parameters
    ----------
    width, height
        Viewport in CSS pixels (screenshots have this size).
    executable
        Chromium to run (default: :func:`find_chromium`).
    """

    def __init__(
        self, width: int = 1400, height: int = 900, *, executable: str | None = None
    ) -> None:
        from websockets.sync.client import connect

        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError("no chromium found (apt-get install chromium)")
        self.width, self.height = width, height
        self._profile = tempfile.mkdtemp(prefix="shellguide-chromium-")
        args = [
            exe,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={self._profile}",
            f"--window-size={width},{height}",
            "--remote-debugging-port=0",
            "about:blank",
        ]
        self._proc = subprocess.Popen(
            args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        self.events: list[tuple[float, dict[str, Any]]] = []
        self.record: set[str] = set()
        self._id = 0
        try:
            port = self._devtools_port(timeout=30.0)
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                targets = json.loads(r.read())
            page = next(t for t in targets if t.get("type") == "page")
            self._ws = connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=10)
            self.send(
                "Emulation.setDeviceMetricsOverride",
                width=width,
                height=height,
                deviceScaleFactor=1,
                mobile=False,
            )
        except BaseException:
            self.close()
            raise

    def _devtools_port(self, timeout: float) -> int:
        marker = Path(self._profile) / "DevToolsActivePort"
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self._proc.poll() is not None:
                raise BrowserError(f"chromium exited with status {self._proc.returncode}")
            if marker.is_file():
                text = marker.read_text().split()
                if text:
                    return int(text[0])
            time.sleep(0.05)
        raise BrowserError(f"chromium did not open its DevTools port within {timeout:.0f} s")

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ protocol
    def send(
        self, method: str, timeout: float = 30.0, session: str | None = None, **params: Any
    ) -> dict[str, Any]:
        """Call a DevTools method and return its result (events meanwhile are recorded).

        ``session`` addresses an attached target (a worker) instead of the page.
        """
        self._id += 1
        mid = self._id
        msg: dict[str, Any] = {"id": mid, "method": method, "params": params}
        if session is not None:
            msg["sessionId"] = session
        self._ws.send(json.dumps(msg))
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise BrowserError(f"{method}: no answer within {timeout:.0f} s")
            msg = json.loads(self._ws.recv(timeout=left))
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error'].get('message')}")
                result: dict[str, Any] = msg.get("result", {})
                return result
            self._on_event(msg)

    def pump(self, seconds: float) -> None:
        """Receive (and record) events for ``seconds``."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            try:
                msg = json.loads(self._ws.recv(timeout=left))
            except TimeoutError:
                return
            self._on_event(msg)

    def navigate(self, url: str, timeout: float = 30.0) -> None:
        """Open ``url``; returns at the page's load event (not when the 3-D scene is drawn)."""
        self.record.add("Page.loadEventFired")
        self.send("Page.enable")
        start = len(self.events)
        self.send("Page.navigate", url=url)
        end = time.monotonic() + timeout
        while not any(m.get("method") == "Page.loadEventFired" for _, m in self.events[start:]):
            if time.monotonic() > end:
                raise BrowserError(f"{url}: no load event within {timeout:.0f} s")
            self.pump(0.05)

    def watch_websocket_frames(self) -> None:
        """Record ``Network.webSocketFrameReceived`` of the page and of its workers (viser's
        web socket lives in a worker). Call before :meth:`navigate`."""
        self.record |= {"Network.webSocketFrameReceived", "Target.attachedToTarget"}
        self.send("Network.enable")
        self.send(
            "Target.setAutoAttach", autoAttach=True, waitForDebuggerOnStart=True, flatten=True
        )

    def _on_event(self, msg: dict[str, Any]) -> None:
        if msg.get("method") == "Target.attachedToTarget":
            session = msg["params"]["sessionId"]
            for method in ("Network.enable", "Runtime.runIfWaitingForDebugger"):
                self._ws.send(
                    json.dumps({"id": -1, "method": method, "params": {}, "sessionId": session})
                )
        if msg.get("method") in self.record:
            self.events.append((time.perf_counter(), msg))

    def frame_times(self, since: float = 0.0) -> NDArray[np.float64]:
        """Arrival times (perf_counter) of recorded web-socket frames after ``since``."""
        return np.array(
            [
                t
                for t, m in self.events
                if m.get("method") == "Network.webSocketFrameReceived" and t >= since
            ]
        )

    def evaluate(self, expression: str) -> Any:
        """Value of a JavaScript expression in the page (awaited if it is a promise)."""
        res = self.send(
            "Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True
        )
        if "exceptionDetails" in res:
            raise BrowserError(f"JavaScript error: {res['exceptionDetails'].get('text')}")
        return res.get("result", {}).get("value")

    def screenshot_png(self) -> bytes:
        """PNG of the viewport."""
        res = self.send("Page.captureScreenshot", format="png")
        return base64.b64decode(res["data"])

    def screenshot(self) -> NDArray[np.uint8]:
        """The viewport as an RGB array (height x width x 3)."""
        from PIL import Image

        with Image.open(io.BytesIO(self.screenshot_png())) as img:
            return np.asarray(img.convert("RGB"), dtype=np.uint8)

    def mouse(self, kind: str, x: float, y: float, buttons: int = 1) -> None:
        """One mouse event: ``mousePressed``, ``mouseMoved`` or ``mouseReleased`` (left)."""
        self.send(
            "Input.dispatchMouseEvent",
            type=kind,
            x=float(x),
            y=float(y),
            button="left" if kind != "mouseMoved" or buttons else "none",
            buttons=buttons if kind != "mouseReleased" else 0,
            clickCount=1 if kind != "mouseMoved" else 0,
        )

    def drag(self, path: Sequence[tuple[float, float]], step_delay: float = 0.02) -> None:
        """Press at the first point, move through the others, release at the last."""
        x0, y0 = path[0]
        self.mouse("mouseMoved", x0, y0, buttons=0)
        self.mouse("mousePressed", x0, y0)
        for x, y in path[1:]:
            time.sleep(step_delay)
            self.mouse("mouseMoved", x, y)
        self.mouse("mouseReleased", *path[-1])

    def close(self) -> None:
        """Stop Chromium and remove its profile."""
        ws = getattr(self, "_ws", None)
        if ws is not None:
            with contextlib.suppress(Exception):  # already gone
                ws.close()
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(timeout=5)
        shutil.rmtree(self._profile, ignore_errors=True)
