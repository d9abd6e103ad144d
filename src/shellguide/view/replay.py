"""``shellguide view RESULT_DIR``: a run replayed in 3-D, with a time slider and plots.

Per method: the robot at the slider's time, every shell (its sleeve displaced by the reading
the controller saw), the hand's push on each driven shell (blue arrow: the shell's
deflection, ``R_shell [tx, ty, 0]``), and the velocity of each driven shell's point produced
by the command (``J_shell qdot``, arrow coloured by psi: green 0 deg, red 90 deg); with
collision geometry, the obstacles and the segments between the witness points of the pairs
within the influence distance, the nearest pair in red (:mod:`.obstacle_view`). Methods
are overlaid or side by side; psi(t) and one joint's velocity are plotted under the panel,
synchronised with the slider.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.style import method_colours, rgb
from shellguide.model.kinematics import Configuration
from shellguide.view.data import Replay, RunData
from shellguide.view.geometry import (
    CAMERA_FOV,
    SCREEN_RIGHT,
    RobotDrawing,
    look_direction,
    pose_points,
    robot_drawing,
)
from shellguide.view.obstacle_view import ObstacleView
from shellguide.view.scene import Arrow, RobotView, psi_color, setup_scene
from shellguide.view.view_plots import ReplayPlots

__all__ = ["SPEEDS", "ReplayApp"]

Array = NDArray[np.float64]

#: Playback speeds offered (x real time).
SPEEDS = ("0.1x", "0.25x", "0.5x", "1x", "2x", "4x")
#: Frames per second of playback (the page's update rate).
PLAYBACK_HZ = 30.0
#: Plot refreshes per second at most while playing.
PLOT_HZ = 8.0

_PUSH_COLOR = (40, 90, 230)


class _MethodScene:
    """One method's robot and arrows."""

    def __init__(
        self, scene: Any, replay: Replay, run: RunData, drawing: RobotDrawing, color: Any
    ) -> None:
        self.run = run
        self.view = RobotView(scene, f"/{run.method}", replay.robot, drawing, color)
        r = drawing.radius
        base = f"/{run.method}"
        self.push = {
            s: Arrow(scene, f"{base}/push_{s}", _PUSH_COLOR, 0.6 * r) for s in run.readings
        }
        self.velocity = {
            s: Arrow(scene, f"{base}/velocity_{s}", (40, 190, 40), 0.6 * r) for s in replay.driven
        }
        self.label = scene.add_label(f"{base}/label", run.label, position=(0.0, 0.0, -0.08))
        self.jac = np.zeros((6, replay.robot.nv))
        collision = replay.collision.get(run.method)
        self.obstacles = (
            None
            if collision is None
            else ObstacleView(scene, base, collision, size=4.0 * drawing.reach)
        )


class ReplayApp:
    """The replay page's state and callbacks, on a running ``viser.ViserServer``."""

    def __init__(
        self,
        server: Any,
        replay: Replay,
        *,
        skeleton: bool = False,
        shadows: bool = False,
        header: Callable[[Any], None] | None = None,
    ) -> None:
        self.server = server
        self._header = header  # adds the page's first controls (the scenario selector)
        self.replay = replay
        self.robot = replay.robot
        self.drawing = robot_drawing(replay.robot, skeleton=skeleton)
        self.colors = {m: rgb(c) for m, c in method_colours(replay.runs).items()}
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._plot_due = True
        self.frames = 0
        scene = server.scene
        setup_scene(scene, self.drawing.reach, shadows=shadows)
        self.methods = {
            m: _MethodScene(scene, replay, run, self.drawing, self.colors[m])
            for m, run in replay.runs.items()
        }
        self.push_scale, self.velocity_scale = self._scales()
        qs = [r.q[:: max(1, r.n_ticks // 50)] for r in replay.runs.values()]
        self._points = pose_points(replay.robot, np.vstack(qs))  # framed by the camera
        self._build_gui()
        self.set_layout("overlay")
        self.render(float(self.slider.value))
        self._player = threading.Thread(
            target=self._play_loop, name="shellguide-replay", daemon=True
        )
        self._player.start()

    # ------------------------------------------------------------------ setup
    def _scales(self) -> tuple[float, float]:
        """Display scales: the largest push and speed of the replay drawn 0.25 reach long."""
        reach = self.drawing.reach
        defl = max(
            (
                float(np.max(np.hypot(v[:, 0], v[:, 1])))
                for r in self.replay.runs.values()
                for v in r.readings.values()
                if v.shape[1] >= 2
            ),
            default=0.0,
        )
        speed = 0.0
        state = Configuration(self.robot)
        for run in self.replay.runs.values():
            for k in np.linspace(0, run.n_ticks - 1, min(run.n_ticks, 150)).astype(int):
                state.update(run.q[k], frames=False)
                for s in self.replay.driven:
                    J = state.shell_jacobian(s, "world")
                    speed = max(speed, float(np.linalg.norm(J[:3] @ run.qdot[k])))
        push_scale = 0.25 * reach / defl if defl > 1e-9 else 1.0
        velocity_scale = 0.3 * reach / speed if speed > 1e-9 else 1.0
        return push_scale, velocity_scale

    def _build_gui(self) -> None:
        gui = self.server.gui
        rp = self.replay
        gui.configure_theme(control_width="large", show_share_button=False)
        if self._header is not None:
            self._header(gui)
        gui.add_markdown(f"**{rp.scenario}** ({len(rp.runs)} methods, {rp.duration:.2f} s)")
        self.slider = gui.add_slider(
            "time [s]",
            min=0.0,
            max=float(rp.duration),
            step=float(rp.dt),
            initial_value=float(next(iter(rp.runs.values())).t[0]),
        )
        self.play = gui.add_button("Play")
        self.speed = gui.add_dropdown("speed", SPEEDS, initial_value="1x")
        self.loop = gui.add_checkbox("loop", initial_value=False)
        self.layout = gui.add_dropdown(
            "layout", ("overlay", "side by side"), initial_value="overlay"
        )
        with gui.add_folder("methods"):
            self.shown = {
                m: gui.add_checkbox(f"{m}", initial_value=True, hint=run.label)
                for m, run in rp.runs.items()
            }
        self.readout = gui.add_markdown("")
        self.legend = gui.add_html(self._legend_html())
        with gui.add_folder("plots"):
            self.plots = ReplayPlots(
                gui,
                rp.runs,
                self.colors,
                self.robot.joint_names,
                self.robot.velocity_limit,
                rp.duration,
            )
        self.slider.on_update(lambda _e: self.render(float(self.slider.value)))
        self.play.on_click(lambda _e: self.toggle_play())
        self.layout.on_update(lambda _e: self.set_layout(str(self.layout.value)))
        for box in self.shown.values():
            box.on_update(lambda _e: self._refresh())

    def _legend_html(self) -> str:
        cells = " ".join(
            f'<span style="color:rgb{self.colors[m]};font-weight:bold">&#9632; {m}</span>'
            for m in self.replay.runs
        )
        return (
            f'<div style="font-size:0.8em">{cells}<br>'
            f'<span style="color:rgb{_PUSH_COLOR}">&#10230;</span> push (deflection, '
            f"1 cm drawn {100 * 0.01 * self.push_scale:.0f} cm); shell-point velocity coloured by "
            f"psi (green 0&deg;, red 90&deg;; 1 m/s drawn {100 * self.velocity_scale:.0f} cm); "
            "shell frames: x red, y green, z (shell axis) blue</div>"
        )

    # ------------------------------------------------------------------ layout
    def set_layout(self, layout: str) -> None:
        """``overlay`` (every robot at the origin) or ``side by side`` (across the screen)."""
        spacing = 1.2 * self.drawing.reach
        visible = [m for m in self.methods if self.shown[m].value]
        n = len(visible)
        side = layout == "side by side"
        with self._lock:
            for m, ms in self.methods.items():
                i = visible.index(m) if m in visible else 0
                offset = (i - (n - 1) / 2.0) * spacing * SCREEN_RIGHT if side else np.zeros(3)
                ms.view.root.position = tuple(float(x) for x in offset)
                ms.label.visible = side and m in visible
        width = spacing * max(n - 1, 0) if side else 0.0
        position, look_at = look_direction(self.drawing.reach, width, self._points)
        self.camera = (position, look_at)
        self.server.initial_camera.fov = CAMERA_FOV
        self.server.initial_camera.position = tuple(position)
        self.server.initial_camera.look_at = tuple(look_at)
        for client in self.server.get_clients().values():
            client.camera.position = tuple(position)
            client.camera.look_at = tuple(look_at)
        self._refresh()

    def _refresh(self) -> None:
        self.render(float(self.slider.value))

    # ------------------------------------------------------------------ frames
    def render(self, time_s: float) -> None:
        """Draw every shown method at ``time_s``."""
        with self._lock, self.server.atomic():
            lines = [f"t = {time_s:.3f} s"]
            model = self.robot.model
            k_plot = 0
            for m, ms in self.methods.items():
                shown = bool(self.shown[m].value)
                ms.view.set_visible(shown)
                if not shown:
                    continue
                run = ms.run
                k = run.index(time_s)
                k_plot = max(k_plot, k)
                readings = {s: v[k] for s, v in run.readings.items()}
                ms.view.set_pose(run.q[k], readings)
                if ms.obstacles is not None:
                    nearest = ms.obstacles.set_pose(run.q[k])
                    lines.append(f"{m}: nearest pair {100.0 * nearest:.1f} cm")
                for s in self.replay.driven:
                    pose = ms.view.shell_pose(s)
                    R, p = pose.rotation, pose.translation
                    ms.jac[:] = pin.computeFrameJacobian(
                        model,
                        ms.view.data,
                        run.q[k],
                        self.robot.shells[s].frame_id,
                        pin.LOCAL_WORLD_ALIGNED,
                    )
                    v = ms.jac[:3] @ run.qdot[k]
                    psi = run.psi_by_shell.get(
                        s, run.psi_deg if s == self.replay.psi_shell else None
                    )
                    psi_k = float(psi[k]) if psi is not None else float("nan")
                    ms.velocity[s].set(p, self.velocity_scale * v, psi_color(psi_k))
                    if s in ms.push:
                        d = R[:, :2] @ run.readings[s][k, :2]
                        push = self.push_scale * d
                        tip = p + d
                        ms.push[s].set(tip - push, push)
                    speed = float(np.linalg.norm(v))
                    lines.append(f"{m}, shell {s}: psi {psi_k:.1f} deg, |v| {speed:.3f} m/s")
            self.readout.content = "  \n".join(lines)
            self.frames += 1
            self._plot_k = k_plot
            self._plot_due = True

    def toggle_play(self) -> None:
        """Play from the slider's time, or pause."""
        playing = self.play.label == "Play"
        if playing and float(self.slider.value) >= self.replay.duration - 1e-9:
            self.slider.value = 0.0
        self.play.label = "Pause" if playing else "Play"

    @property
    def playing(self) -> bool:
        """Whether playback runs."""
        return bool(self.play.label == "Pause")

    def _play_loop(self) -> None:
        last = time.perf_counter()
        last_plot = 0.0
        period = 1.0 / PLAYBACK_HZ
        while not self._stop.wait(period):
            now = time.perf_counter()
            elapsed, last = now - last, now
            if self.playing:
                speed = float(str(self.speed.value).rstrip("x"))
                t = float(self.slider.value) + speed * elapsed
                if t >= self.replay.duration:
                    if self.loop.value:
                        t = 0.0
                    else:
                        t = self.replay.duration
                        self.play.label = "Play"
                self.slider.value = round(t / self.replay.dt) * self.replay.dt
            if self._plot_due and (not self.playing or now - last_plot >= 1.0 / PLOT_HZ):
                self._plot_due = False
                last_plot = now
                with self._lock:
                    self.plots.show_until(self._plot_k)

    def close(self) -> None:
        """Stop the playback thread (the server is the caller's)."""
        self._stop.set()
        self._player.join(timeout=2.0)
