"""The public seam of the collision geometry: a robot's collision model from its files, and
every checked pair's distance and witness points at a configuration.

* :func:`collision_model_for`: the robot file's ``collision:`` section and ``obstacles:``
  list (kept on :class:`~shellguide.model.robot.Robot` as written) plus a scenario's
  ``obstacles:``, validated (errors name the file and field: ``collision.radius``,
  ``obstacles[1].size``), as a :class:`~shellguide.geometry.model.CollisionModel`; ``None``
  when nothing is configured (no ``collision:`` section, no obstacle).
* :func:`pair_distances` / :class:`CollisionQuery`: per checked pair, its names, kind,
  distance (m, signed: negative when penetrating) and the two witness points (world, m).

Used by the controller's collision limit (:mod:`shellguide.control.wiring`), the view and
the recorder (docs/obstacles.md). This interface is kept stable.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from pydantic import Field

from shellguide.geometry.model import CollisionModel
from shellguide.geometry.schema import CollisionSpec, MeshObstacle, Obstacle, parse_obstacles
from shellguide.model.robot import Robot
from shellguide.model.robot_file import _Strict, validate_file

__all__ = [
    "CollisionQuery",
    "PairDistance",
    "absolute_paths",
    "collision_model_for",
    "pair_distances",
]


class _RobotCollision(_Strict):
    collision: CollisionSpec = Field(default_factory=CollisionSpec)
    obstacles: list[Obstacle] = Field(default_factory=list)


def _absolute(obstacle: Obstacle, base_dir: Path | None) -> Obstacle:
    """A mesh obstacle's relative ``file`` made absolute against ``base_dir``."""
    if isinstance(obstacle, MeshObstacle) and obstacle.file is not None and base_dir is not None:
        path = Path(obstacle.file)
        if not path.is_absolute():
            return obstacle.model_copy(update={"file": str(base_dir / path)})
    return obstacle


def absolute_paths(obstacles: Iterable[Obstacle], base_dir: Path | None) -> list[Obstacle]:
    """``obstacles`` with relative mesh ``file`` paths made absolute against ``base_dir``
    (the directory of the file they were written in)."""
    return [_absolute(o, base_dir) for o in obstacles]


def collision_model_for(
    robot: Robot,
    obstacles: Iterable[Obstacle | Mapping[str, Any]] = (),
    *,
    obstacles_file: str | Path | None = None,
) -> CollisionModel | None:
    """The robot's collision model with ``obstacles`` added, or ``None`` without any.

    Parameters
    ----------
    robot
        A loaded robot; its ``collision`` and ``obstacles`` (the robot file's sections) are
        validated here, errors naming ``robot.source`` and the field.
    obstacles
        More obstacles (a scenario's): parsed models or mappings as written in YAML.
    obstacles_file
        The file ``obstacles`` come from (error messages; relative mesh paths).

    Returns
    -------
    CollisionModel or None
        ``None`` when the robot file has no ``collision:`` section and there is no obstacle
        at all: then nothing about the controller changes.
    """
    extra = list(obstacles)
    if robot.collision is None and not robot.obstacles and not extra:
        return None
    data = {"collision": robot.collision or {}, "obstacles": list(robot.obstacles)}
    parsed = validate_file(_RobotCollision, data, robot.source)
    robot_dir = robot.source.parent if robot.source is not None else None
    scenario_dir = Path(obstacles_file).parent if obstacles_file is not None else None
    raw = [o for o in extra if isinstance(o, Mapping)]
    given = [o for o in extra if not isinstance(o, Mapping)]
    if raw:
        given += parse_obstacles(raw, obstacles_file)
    world = [_absolute(o, robot_dir) for o in parsed.obstacles]
    world += [_absolute(o, scenario_dir) for o in given]
    return CollisionModel(robot, parsed.collision, world)


@dataclass(frozen=True)
class PairDistance:
    """One checked pair at a configuration.

    ``name_a`` is a robot link, ``name_b`` a link or an obstacle; ``kind`` is ``"self"`` or
    ``"world"``; ``point_a``/``point_b`` are the witness points (world, m) on ``a``/``b``;
    ``distance`` (m) is negative when the shapes overlap.
    """

    name_a: str
    name_b: str
    kind: str
    distance: float
    point_a: NDArray[np.float64] = field(repr=False)
    point_b: NDArray[np.float64] = field(repr=False)


class CollisionQuery:
    """Distances of one collision model's pairs, with its own Pinocchio data (one per user)."""

    def __init__(self, collision: CollisionModel) -> None:
        self.collision = collision
        self.model = collision.robot.model
        self.data = self.model.createData()
        self.geometry_data = collision.create_data()

    def pairs(self, q: Sequence[float] | NDArray[np.float64]) -> list[PairDistance]:
        """Every checked pair at ``q`` (order of :attr:`CollisionModel.pairs`)."""
        qa = np.asarray(q, dtype=np.float64)
        gmodel, gdata = self.collision.geometry, self.geometry_data
        pin.updateGeometryPlacements(self.model, self.data, gmodel, gdata, qa)
        out = []
        for k, info in enumerate(self.collision.pairs):
            result = pin.computeDistance(gmodel, gdata, k)
            out.append(
                PairDistance(
                    info.name_a,
                    info.name_b,
                    info.kind,
                    float(result.min_distance),
                    np.array(result.getNearestPoint1(), dtype=np.float64),
                    np.array(result.getNearestPoint2(), dtype=np.float64),
                )
            )
        return out


def pair_distances(
    collision: CollisionModel, q: Sequence[float] | NDArray[np.float64]
) -> list[PairDistance]:
    """Every checked pair's names, distance and witness points at ``q`` (a fresh
    :class:`CollisionQuery`; keep one for repeated calls)."""
    return CollisionQuery(collision).pairs(q)
