"""``sim://SCENARIO.yaml``: the UDP driver, talking to a ``shellguide sim-robot`` it starts.

The simulated robot is a separate process (so a live run against it exercises the real client
and server code paths over loopback). Its own counts (commands lost, reordered, answering an
old state) join the closing summary under ``sim_robot``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from shellguide.live.auth import KEY_ENV
from shellguide.live.udp import UdpDriver

__all__ = ["SimDriver"]


class SimDriver(UdpDriver):
    """A :class:`UdpDriver` on ``127.0.0.1`` (free port) plus the ``sim-robot`` process.

    Parameters
    ----------
    scenario
        The scenario file the simulated robot runs.
    key
        The shared key (text), handed to the process in its environment.
    kwargs
        Passed to :class:`UdpDriver` (``layout``, ``shells``, ``resync_after``).
    """

    def __init__(self, scenario: Path, key: str = "", **kwargs: Any) -> None:
        super().__init__("127.0.0.1", 0, **kwargs)
        self.scenario = scenario
        self.key = key
        self._proc: subprocess.Popen[str] | None = None
        fd, name = tempfile.mkstemp(prefix="shellguide-sim-", suffix=".json")
        os.close(fd)
        self._stats_file = Path(name)
        self._report: dict[str, Any] = {}

    def open(self) -> None:
        """Bind, then start the simulated robot pointed at the bound port."""
        super().open()
        host, port = self.address
        cmd = [
            sys.executable, "-m", "shellguide.cli", "sim-robot", str(self.scenario),
            "--connect", f"{host}:{port}", "--stats", str(self._stats_file), "--quiet",
            *([] if self.key else ["--no-auth"]),
        ]  # fmt: skip
        env = {**os.environ, KEY_ENV: self.key}
        # Its own session: a Ctrl-C at the terminal (SIGINT to the whole foreground process
        # group) must reach only the loop, which brakes to rest and then sends the FINAL
        # command the simulated robot exits on; a sim-robot killed with it would miss them.
        self._proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, text=True, start_new_session=True, env=env
        )

    def describe(self) -> str:
        return f"sim://{self.scenario} via {super().describe()}"

    def close(self) -> None:
        """Close the socket and wait for the simulated robot (it exits on the FINAL command
        or, failing that, after its idle timeout; it is terminated after 10 s)."""
        super().close()
        proc = self._proc
        if proc is None:
            return
        self._proc = None
        try:
            proc.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            proc.terminate()
            proc.wait(timeout=5.0)
        try:
            self._report = json.loads(self._stats_file.read_text() or "{}")
        except (OSError, ValueError):
            self._report = {"error": f"sim-robot exited with status {proc.returncode}, no stats"}
        self._stats_file.unlink(missing_ok=True)

    def report(self) -> dict[str, Any]:
        return {"sim_robot": self._report} if self._report else {}
