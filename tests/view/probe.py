"""Where the robot should appear in a screenshot, and whether it does.

The page's camera is known (position, look-at point, vertical field of view, +z up), so the
world points of the robot (joint origins, link mid-points) project to known pixels. A
point counts as drawn when a *coloured* or dark pixel (unlike the white background and the
light grey grid) lies within a few pixels of its projection.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.model.robot import Robot

__all__ = ["coloured_mask", "drawn_fraction", "project", "robot_points"]

Array = NDArray[np.float64]


def project(
    points: Array,
    position: Sequence[float],
    look_at: Sequence[float],
    fov: float,
    width: int,
    height: int,
) -> Array:
    """Pixel coordinates (x right, y down) of world ``points`` (n x 3) for a +z-up camera."""
    pos = np.asarray(position, dtype=np.float64)
    fwd = np.asarray(look_at, dtype=np.float64) - pos
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    d = np.asarray(points, dtype=np.float64) - pos
    z = d @ fwd
    f = 1.0 / np.tan(fov / 2.0)
    ndc_x = f * (d @ right) / z / (width / height)
    ndc_y = f * (d @ up) / z
    return np.column_stack([(ndc_x + 1.0) * width / 2.0, (1.0 - ndc_y) * height / 2.0])


def robot_points(robot: Robot, q: Array, offset: Sequence[float] = (0.0, 0.0, 0.0)) -> Array:
    """World points on the drawn robot: each joint origin and the mid-point to the next."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, np.asarray(q, dtype=np.float64))
    origins = [np.asarray(data.oMi[j].translation) for j in range(1, robot.model.njoints)]
    pts = list(origins)
    pts += [0.5 * (a + b) for a, b in itertools.pairwise(origins)]
    out: Array = np.asarray(pts, dtype=np.float64) + np.asarray(offset, dtype=np.float64)
    return out


def coloured_mask(
    image: NDArray[np.uint8], min_saturation: int = 60, max_dark: int = 80
) -> NDArray[np.bool_]:
    """Pixels that are neither background nor grid: saturated (max - min channel above
    ``min_saturation``) or dark (every channel below ``max_dark``; the grid is lighter grey)."""
    img = image.astype(np.int16)
    saturated = (img.max(axis=2) - img.min(axis=2)) > min_saturation
    dark = img.max(axis=2) < max_dark
    return saturated | dark  # type: ignore[no-any-return]


def drawn_fraction(
    image: NDArray[np.uint8], pixels: Array, radius: int = 6, exclude_x_from: int | None = None
) -> float:
    """Fraction of ``pixels`` with a coloured pixel within ``radius`` (inside the image).

    ``exclude_x_from`` drops points right of that column (the control panel covers them).
    """
    mask = coloured_mask(image)
    h, w = mask.shape
    hits = total = 0
    for x, y in pixels:
        xi, yi = round(float(x)), round(float(y))
        if not (0 <= xi < w and 0 <= yi < h):
            continue
        if exclude_x_from is not None and xi >= exclude_x_from:
            continue
        total += 1
        win = mask[max(0, yi - radius) : yi + radius + 1, max(0, xi - radius) : xi + radius + 1]
        hits += bool(win.any())
    return hits / total if total else 0.0
