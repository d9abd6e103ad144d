"""Several scenarios' results in one replay page: a selector switches between them.

``shellguide compare A.yaml B.yaml --out results/cmp`` writes one directory per scenario
under ``results/cmp``; ``shellguide view results/cmp`` loads every one of them first (a
broken one is one line, exit 2, before the server starts) and shows the first; the
``scenario`` dropdown at the top of the panel rebuilds the page for another.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from shellguide.view.data import Replay, find_result_dir, load_replay
from shellguide.view.replay import ReplayApp
from shellguide.view.view_errors import ViewError

__all__ = ["MultiReplayApp", "load_replays", "scenario_dirs"]


def scenario_dirs(path: Path) -> list[Path]:
    """The scenario result directories ``path`` holds: itself, or each subdirectory."""
    if path.is_dir() and not (path / "summary.json").is_file():
        subs = sorted(p for p in path.iterdir() if (p / "summary.json").is_file())
        if len(subs) > 1:
            return subs
    return [find_result_dir(path)]


def load_replays(path: Path, robot_file: Path | None = None) -> dict[str, Replay]:
    """Every scenario of ``path`` read for replay, by scenario directory name."""
    replays: dict[str, Replay] = {}
    for directory in scenario_dirs(path):
        replays[directory.name] = load_replay(directory, robot_file)
    if not replays:  # scenario_dirs raises first; kept for the type checker
        raise ViewError(f"{path}: holds no scenario result")
    return replays


class MultiReplayApp:
    """A :class:`ReplayApp` of one scenario at a time, with a ``scenario`` dropdown."""

    def __init__(
        self,
        server: Any,
        replays: dict[str, Replay],
        *,
        skeleton: bool = False,
        shadows: bool = False,
    ) -> None:
        self.server = server
        self.replays = replays
        self._options = {"skeleton": skeleton, "shadows": shadows}
        self._lock = threading.Lock()
        self.scenario = next(iter(replays))
        self.selector: Any = None
        self.app = self._open(self.scenario)

    def _header(self, gui: Any) -> None:
        if len(self.replays) < 2:
            return
        self.selector = gui.add_dropdown(
            "scenario", tuple(self.replays), initial_value=self.scenario
        )
        self.selector.on_update(lambda _e: self.show(str(self.selector.value)))

    def _open(self, name: str) -> ReplayApp:
        return ReplayApp(self.server, self.replays[name], header=self._header, **self._options)

    def show(self, name: str) -> None:
        """Rebuild the page for scenario ``name`` (a key of :attr:`replays`)."""
        if name not in self.replays:
            raise ViewError(f"scenario {name!r}: valid are {list(self.replays)}")
        with self._lock:
            if name == self.scenario:
                return
            self.app.close()
            self.server.scene.reset()
            self.server.gui.reset()
            self.scenario = name
            self.app = self._open(name)

    def robot_of(self, name: str) -> Any:
        """The robot scenario ``name`` is drawn with."""
        return self.replays[name].robot

    @property
    def camera(self) -> Any:
        """The shown scenario's camera (position, look-at)."""
        return self.app.camera

    def close(self) -> None:
        """Stop the shown replay's playback thread."""
        self.app.close()
