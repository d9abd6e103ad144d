"""``shellguide view --live ROBOT.yaml``: drag a shell in the page, the controller follows.

Each shell carries a gizmo (viser transform controls) in its own frame, restricted to the
DOFs the shell senses: translation in its plane (``tx, ty``, within ``range_translation``)
and rotation about its axis (``rz``). The gizmo's offset *is* the shell reading. A
:class:`~shellguide.runtime.scheduler.FixedRateLoop` steps the controller at its rate (default
1 kHz), ``Controller.step`` then integration of the command over ``dt``, while a second
thread draws the robot at ``page_hz``. Releasing a gizmo lets the shell spring back to
neutral (unless "hold on release" is ticked). The solver selector swaps the controller
between ticks, handing it the current joint velocity so acceleration limits still hold.
With collision geometry (the robot file's, the configuration's ``obstacles``) the obstacles
are drawn and, each page frame, the segments between the witness points of the pairs within
the influence distance, the nearest in red (:mod:`.obstacle_view`).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide import SOLVERS, Controller, ControllerConfig
from shellguide.geometry.model import CollisionModel
from shellguide.model.robot import Robot
from shellguide.runtime.scheduler import FixedRateLoop
from shellguide.sim.clearance import config_collision
from shellguide.sim.loop import run_tick
from shellguide.sim.plant import HeldReadingsPlant
from shellguide.view.geometry import CAMERA_FOV, look_direction, pose_points, robot_drawing
from shellguide.view.obstacle_view import ObstacleView
from shellguide.view.scene import Arrow, RobotView, setup_scene

__all__ = ["LiveApp"]

Array = NDArray[np.float64]

#: Drawn length of the shell-point velocity arrow per m/s (m).
VELOCITY_SCALE = 0.3


class LiveApp:
    """Live guidance on a running ``viser.ViserServer``.

    Parameters
    ----------
    server
        The viser server.
    robot
        The robot to drive.
    q0
        Initial configuration (default: the model's neutral one).
    config
        Controller configuration (default: ``ControllerConfig()``); ``solver`` overrides it.
    rate
        Controller rate (Hz); ``dt = 1 / rate``.
    page_hz
        Page updates per second.
    skeleton, shadows
        Simple link geometry instead of URDF visuals; cast shadows.
    realtime
        Run the controller thread under ``SCHED_FIFO`` (:class:`FixedRateLoop`).
    collision
        The collision geometry drawn; default the robot's and ``config``'s
        (:func:`~shellguide.sim.clearance.config_collision`).
    """

    def __init__(
        self,
        server: Any,
        robot: Robot,
        *,
        q0: Array | None = None,
        config: ControllerConfig | None = None,
        solver: str | None = None,
        rate: float = 1000.0,
        page_hz: float = 50.0,
        skeleton: bool = False,
        shadows: bool = False,
        realtime: bool = False,
        collision: CollisionModel | None = None,
    ) -> None:
        self.server = server
        self.robot = robot
        self.config = config or ControllerConfig()
        self.dt = 1.0 / float(rate)
        self.q0 = robot.neutral() if q0 is None else np.asarray(q0, dtype=np.float64).copy()
        self.plant = HeldReadingsPlant(robot, self.q0, lambda: self.readings)
        self._ticks = 0
        self.ctrl = Controller(robot, solver=solver, config=self.config)
        self._next_ctrl: Controller | None = None
        self.readings: dict[str, Array] = {n: np.zeros(s.n_dofs) for n, s in robot.shells.items()}
        self.last_solver = self.ctrl.config.solver
        self._lock = threading.Lock()
        self._reset_due = False
        self.page_frames = 0
        self.drawing = robot_drawing(robot, skeleton=skeleton)
        scene = server.scene
        reach = self.drawing.reach
        setup_scene(scene, reach, shadows=shadows)
        self.view = RobotView(scene, "/robot", robot, self.drawing, (228, 120, 30))
        r = self.drawing.radius
        self.velocity = {
            s: Arrow(scene, f"/robot/velocity_{s}", (40, 190, 40), 0.6 * r) for s in robot.shells
        }
        self.gizmos = {s: self._gizmo(scene, s) for s in robot.shells}
        if collision is None:
            collision = config_collision(robot, self.config)
        self.obstacles = (
            None if collision is None else ObstacleView(scene, "/robot", collision, 4.0 * reach)
        )
        self.nearest = float("inf")
        self.velocity_scale = VELOCITY_SCALE
        position, look_at = look_direction(reach, points=pose_points(robot, self.q))
        self.camera = (position, look_at)
        server.initial_camera.fov = CAMERA_FOV
        server.initial_camera.position = tuple(position)
        server.initial_camera.look_at = tuple(look_at)
        self._build_gui()
        self.view.set_pose(self.q, self.readings)
        self.loop = FixedRateLoop(
            self._tick, self.dt, name="shellguide-controller", realtime=realtime
        )
        self._stop = threading.Event()
        self._page = threading.Thread(
            target=self._page_loop, args=(page_hz,), daemon=True, name="shellguide-page"
        )

    # ------------------------------------------------------------------ setup
    def _gizmo(self, scene: Any, name: str) -> Any:
        shell = self.robot.shells[name]
        node = self.view.shell_nodes[name]
        rt, rr = shell.range_translation, shell.range_rotation
        has = set(shell.dofs)
        gizmo = scene.add_transform_controls(
            f"{node.name}/grab",
            scale=self.drawing.gizmo_scale,
            active_axes=("tx" in has, "ty" in has, "rz" in has),
            disable_sliders=not {"tx", "ty"} <= has,
            disable_rotations="rz" not in has,
            translation_limits=((-rt, rt), (-rt, rt), (0.0, 0.0)),
            rotation_limits=((0.0, 0.0), (0.0, 0.0), (-rr, rr)),
            depth_test=False,
        )

        async def moved(event: Any, _name: str = name, _g: Any = gizmo) -> None:
            # async: viser awaits it on its event loop, so the phases arrive in order (a plain
            # callback runs in a thread pool, where an "update" can land after the "end" and
            # leave the shell pushed after the person let go)
            if event.phase == "end" and not self.hold.value:
                self.release(_name)
                return
            self.set_reading(_name, np.asarray(_g.position), np.asarray(_g.wxyz))

        gizmo.on_update(moved)
        return gizmo

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="large", show_share_button=False)
        gui.add_markdown(
            f"**{self.robot.name}**: drag a shell's gizmo; the controller runs at "
            f"{1.0 / self.dt:.0f} Hz"
        )
        self.solver = gui.add_dropdown("solver", SOLVERS, initial_value=self.ctrl.config.solver)
        self.hold = gui.add_checkbox("hold on release", initial_value=False)
        self.reset_button = gui.add_button("reset pose")
        self.status = gui.add_markdown("")
        self.solver.on_update(lambda _e: self.set_solver(str(self.solver.value)))
        self.reset_button.on_click(lambda _e: self.reset())

    # ------------------------------------------------------------------ inputs
    def set_reading(self, name: str, position: Array, wxyz: Array) -> None:
        """Shell reading from a gizmo pose in the shell frame (clamped to the shell's range)."""
        shell = self.robot.shells[name]
        tx, ty = float(position[0]), float(position[1])
        norm = math.hypot(tx, ty)
        if norm > shell.range_translation:
            tx, ty = tx * shell.range_translation / norm, ty * shell.range_translation / norm
        w, z = float(wxyz[0]), float(wxyz[3])
        rz = 2.0 * math.atan2(z, w)
        rz = math.atan2(math.sin(rz), math.cos(rz))
        rz = min(max(rz, -shell.range_rotation), shell.range_rotation)
        values = {"tx": tx, "ty": ty, "rz": rz}
        reading = np.array([values.get(d, 0.0) for d in shell.dofs])
        if not np.all(np.isfinite(reading)):
            reading[:] = 0.0
        self.readings = {**self.readings, name: reading}  # one reference swap: no torn reads

    def release(self, name: str) -> None:
        """The hand lets go: the shell's springs bring it back to neutral."""
        shell = self.robot.shells[name]
        self.readings = {**self.readings, name: np.zeros(shell.n_dofs)}
        gizmo = self.gizmos[name]
        gizmo.position = (0.0, 0.0, 0.0)
        gizmo.wxyz = (1.0, 0.0, 0.0, 0.0)

    def set_solver(self, solver: str) -> None:
        """Switch strategy at the next tick (the new controller starts from the current qdot)."""
        self._next_ctrl = Controller(self.robot, solver=solver, config=self.config)

    def reset(self) -> None:
        """Back to the initial configuration, at rest, every shell released."""
        for name in self.robot.shells:
            self.release(name)
        self._reset_due = True

    # ------------------------------------------------------------------ threads
    @property
    def q(self) -> Array:
        """The robot's configuration (the plant's)."""
        return self.plant.q

    @property
    def qdot(self) -> Array:
        """The last command."""
        return self.plant.qdot

    def _tick(self) -> None:
        nxt = self._next_ctrl
        if nxt is not None:
            nxt.reset(self.qdot)
            self.ctrl, self._next_ctrl = nxt, None
        if self._reset_due:
            self._reset_due = False
            self.ctrl.reset()
            self.plant.reset()
        else:  # the closed loop's one tick (shellguide.sim.loop)
            tick = run_tick(self.plant, self.ctrl, self._ticks, self.dt)
            self.last_solver = tick.info.solver
            self._ticks += 1

    def _page_loop(self, hz: float) -> None:
        period = 1.0 / hz
        next_t = time.perf_counter()
        last_status = 0.0
        while not self._stop.is_set():
            next_t += period
            self.draw()
            now = time.perf_counter()
            if now - last_status > 0.5:
                last_status = now
                self.status.content = self.status_text()
            delay = next_t - time.perf_counter()
            if delay > 0:
                self._stop.wait(delay)
            else:
                next_t = time.perf_counter()

    def draw(self) -> None:
        """Draw the robot at the controller's latest state."""
        q, qdot, readings = self.q, self.qdot, self.readings
        with self.server.atomic():
            self.view.set_pose(q, readings)
            model, data = self.robot.model, self.view.data
            for s, arrow in self.velocity.items():
                shell = self.robot.shells[s]
                J = pin.computeFrameJacobian(
                    model, data, q, shell.frame_id, pin.LOCAL_WORLD_ALIGNED
                )
                p = self.view.shell_pose(s).translation
                arrow.set(p, self.velocity_scale * (J[:3] @ qdot))
            if self.obstacles is not None:
                self.nearest = self.obstacles.set_pose(q)
        self.page_frames += 1

    def status_text(self) -> str:
        """Controller rate and timing, the solver that produced the last command."""
        st = self.loop.stats()
        err = f"  \n**controller stopped: {self.loop.error!r}**" if self.loop.error else ""
        if self.loop.realtime:
            err += "  \nreal-time: " + (self.loop.realtime_error or "SCHED_FIFO")
        return (
            f"controller {st.rate_hz():.0f} Hz (target {1.0 / self.dt:.0f}), step p99 "
            f"{1e6 * st.compute.percentile(99):.0f} us, late p99 "
            f"{1e6 * st.lateness.percentile(99):.0f} us, skipped "
            f"{st.skipped}  \nlast command: {self.last_solver}{err}"
            + (f"  \nnearest pair {100.0 * self.nearest:.1f} cm" if self.obstacles else "")
        )

    def start(self) -> None:
        """Start the controller and page threads."""
        self.loop.start()
        self._page.start()

    def close(self) -> None:
        """Stop both threads."""
        self._stop.set()
        self.loop.stop()
        if self._page.is_alive():
            self._page.join(timeout=2.0)
