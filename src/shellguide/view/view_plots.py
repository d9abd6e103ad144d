"""psi(t) and joint-velocity plots (uPlot in the viser panel), synchronised with the slider.

Each method is drawn twice: its whole run faint, and up to the slider's time bold, so the
bold curves end where the 3-D view is. Series are downsampled to at most ``MAX_POINTS``
samples, keeping each bin's extreme so that a spike of psi is never dropped.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shellguide.view.data import RunData

__all__ = ["MAX_POINTS", "ReplayPlots", "downsample"]

Array = NDArray[np.float64]

#: Samples per plotted curve.
MAX_POINTS = 500


def downsample(n: int, values: Array, max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples of ``values[:n]``: per bin, the extreme."""
    if n <= max_points:
        return np.arange(n, dtype=np.intp)
    edges = np.linspace(0, n, max_points + 1).astype(np.intp)
    out = np.empty(max_points, dtype=np.intp)
    absv = np.abs(np.nan_to_num(values[:n], nan=0.0))
    for b in range(max_points):
        lo, hi = int(edges[b]), int(edges[b + 1])
        out[b] = lo + int(np.argmax(absv[lo:hi])) if hi > lo else lo
    return out


def _hex(color: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*color)


class ReplayPlots:
    """The two plots of a replay: psi of the psi shell, and one joint's velocity."""

    def __init__(
        self,
        gui: Any,
        runs: dict[str, RunData],
        colors: dict[str, tuple[int, int, int]],
        joint_names: Sequence[str],
        velocity_limit: Array,
        duration: float,
    ) -> None:
        import viser.uplot as up

        self._up = up
        self.gui = gui
        self.runs = runs
        self.colors = colors
        self.joint_names = list(joint_names)
        self.velocity_limit = velocity_limit
        self.duration = duration
        first = next(iter(runs.values()))
        # One time grid for every method (they share dt and duration in a comparison).
        self.n = min(r.n_ticks for r in runs.values())
        psi = np.nan_to_num(np.stack([r.psi_deg[: self.n] for r in runs.values()]), nan=0.0)
        self.idx = downsample(self.n, psi.max(axis=0))
        self.x = first.t[self.idx]
        self.joint = 0
        psi_max = max(float(np.nanmax(np.r_[r.psi_deg, 0.0])) for r in runs.values())
        self.psi = gui.add_uplot(
            self._psi_data(self.n),
            self._series("psi [deg]"),
            title="psi [deg] (angle between link velocity and push)",
            scales={
                "x": up.Scale(time=False, auto=False, range=(0.0, duration)),
                "y": up.Scale(auto=False, range=(0.0, max(10.0, 1.05 * psi_max))),
            },
            legend=up.Legend(show=False),
            aspect=1.8,
        )
        self.joint_select = gui.add_dropdown(
            "velocity of", tuple(self.joint_names), initial_value=self.joint_names[0]
        )
        self.qdot = gui.add_uplot(
            self._qdot_data(self.n),
            self._series("qdot", limits=True),
            title=self._qdot_title(),
            scales={
                "x": up.Scale(time=False, auto=False, range=(0.0, duration)),
                "y": up.Scale(auto=False, range=self._qdot_range()),
            },
            legend=up.Legend(show=False),
            aspect=1.8,
        )
        self._last_k = self.n
        self.joint_select.on_update(lambda _e: self._joint_changed())

    def _series(self, label: str, limits: bool = False) -> tuple[Any, ...]:
        up = self._up
        out = [up.Series(label="t [s]")]
        for m in self.runs:
            c = _hex(self.colors[m])
            out.append(up.Series(label=f"{m} (run)", stroke=c, width=1, alpha=0.3))
            out.append(up.Series(label=m, stroke=c, width=2))
        if limits:
            out.append(up.Series(label="+limit", stroke="#000000", width=1, dash=(4.0, 4.0)))
            out.append(up.Series(label="-limit", stroke="#000000", width=1, dash=(4.0, 4.0)))
        return tuple(out)

    def _cut(self, values: Array, k: int) -> Array:
        v: Array = np.array(values[self.idx], dtype=np.float64)
        v[self.idx > k] = np.nan
        return v

    def _psi_data(self, k: int) -> tuple[Array, ...]:
        cols: list[Array] = [self.x]
        for r in self.runs.values():
            full = r.psi_deg[self.idx]
            cols += [full, self._cut(r.psi_deg, k)]
        return tuple(cols)

    def _qdot_data(self, k: int) -> tuple[Array, ...]:
        j = self.joint
        cols: list[Array] = [self.x]
        for r in self.runs.values():
            cols += [r.qdot[self.idx, j], self._cut(r.qdot[:, j], k)]
        lim = float(self.velocity_limit[j])
        cols += [np.full(self.x.shape, lim), np.full(self.x.shape, -lim)]
        return tuple(cols)

    def _qdot_range(self) -> tuple[float, float]:
        lim = float(self.velocity_limit[self.joint])
        peak = max(float(np.max(np.abs(r.qdot[:, self.joint]))) for r in self.runs.values())
        top = 1.1 * max(min(lim, 4.0 * max(peak, 1e-3)), peak)
        return (-top, top)

    def _qdot_title(self) -> str:
        return f"qdot of {self.joint_names[self.joint]} [rad/s] (dashed: limit)"

    def _joint_changed(self) -> None:
        self.joint = self.joint_names.index(str(self.joint_select.value))
        self.qdot.title = self._qdot_title()
        self.qdot.scales = {
            "x": self._up.Scale(time=False, auto=False, range=(0.0, self.duration)),
            "y": self._up.Scale(auto=False, range=self._qdot_range()),
        }
        self.qdot.data = self._qdot_data(self._last_k)

    def show_until(self, k: int) -> None:
        """Bold curves up to tick ``k`` (the slider's)."""
        self._last_k = k
        self.psi.data = self._psi_data(k)
        self.qdot.data = self._qdot_data(k)
