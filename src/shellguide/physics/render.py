"""Offscreen pictures of a physics run (MuJoCo's renderer on EGL or OSMesa).

MuJoCo chooses its OpenGL back-end from ``MUJOCO_GL`` when it is first imported; without a
display shellguide sets ``MUJOCO_GL=egl`` unless the variable is already set
(:mod:`shellguide.physics`). Debian packages: ``libegl1`` and ``libegl-mesa0`` (EGL, with
``libgl1-mesa-dri``), or ``libosmesa6`` (``MUJOCO_GL=osmesa``). Where no back-end works,
:func:`render_frames` says so in one line instead of failing the run.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from shellguide.physics.model import PhysicsModel
from shellguide.scenarios.physics_spec import RenderSpec

__all__ = ["RenderUnavailableError", "render_frames", "strip_png"]

Image = NDArray[np.uint8]


class RenderUnavailableError(RuntimeError):
    """No OpenGL back-end could be started (the message is one line)."""


def render_frames(
    pm: PhysicsModel,
    frames: Sequence[tuple[int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]],
    spec: RenderSpec,
) -> list[Image]:
    """Images of the snapshots ``(tick, qpos, mocap_pos, mocap_quat)`` of a run.

    Raises
    ------
    RenderUnavailableError
        If MuJoCo cannot create an OpenGL context (no EGL/OSMesa library, no display).
    """
    model = pm.model
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, spec.height, spec.width)
    except Exception as exc:  # MuJoCo raises several types, all meaning "no context"
        backend = os.environ.get("MUJOCO_GL", "glfw")
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RenderUnavailableError(
            f"rendering skipped: no OpenGL back-end (MUJOCO_GL={backend}: {first}); install "
            "libegl1 libegl-mesa0 (MUJOCO_GL=egl) or libosmesa6 (MUJOCO_GL=osmesa)"
        ) from None
    camera = mujoco.MjvCamera()
    images: list[Image] = []
    try:
        for _, qpos, mocap_pos, mocap_quat in frames:
            data.qpos[:] = qpos
            data.mocap_pos[:] = mocap_pos
            data.mocap_quat[:] = mocap_quat
            mujoco.mj_forward(model, data)
            robot_bodies = data.xpos[1:]
            camera.lookat[:] = 0.5 * (robot_bodies.min(axis=0) + robot_bodies.max(axis=0))
            camera.distance = float(spec.distance)
            camera.azimuth = float(spec.azimuth)
            camera.elevation = float(spec.elevation)
            renderer.update_scene(data, camera)
            images.append(np.asarray(renderer.render(), dtype=np.uint8).copy())
    finally:
        renderer.close()
    return images


def strip_png(images: Sequence[Image], labels: Sequence[str] | None = None) -> bytes:
    """The images side by side as one PNG (with a caption under each if given)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(images)
    h, w = images[0].shape[:2]
    fig, axes = plt.subplots(1, n, figsize=(w * n / 100.0, h / 100.0 + 0.3), dpi=100)
    for i, ax in enumerate(np.atleast_1d(axes)):
        ax.imshow(images[i])
        ax.set_axis_off()
        if labels is not None:
            ax.set_title(labels[i], fontsize=8)
    fig.tight_layout(pad=0.2)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()
