"""A robot's collision model: Pinocchio ``GeometryModel`` of link shapes and obstacles, and
the pairs to check (self-collision and world).

Link shapes come from the URDF's ``<collision>`` elements (``pin.buildGeomFromUrdf``) or are
capsules around the kinematic chain (:mod:`shellguide.geometry.shapes`); obstacles are
geometry objects on the universe joint. Distances are coal's (``pin.computeDistance``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
import pinocchio as pin

from shellguide.core.errors import ConfigError
from shellguide.geometry.schema import CollisionSpec, Obstacle
from shellguide.geometry.shapes import (
    capsule,
    capsule_placement,
    dh_link_segments,
    obstacle_shape,
    urdf_link_segments,
)
from shellguide.model.robot import Robot

__all__ = ["CollisionModel", "PairInfo"]


@dataclass(frozen=True, slots=True)
class PairInfo:
    """One checked pair: geometry objects ``a`` (a robot link) and ``b`` (a link or an
    obstacle), their names and joints (``joint_b = 0`` for an obstacle)."""

    index: int
    geom_a: int
    geom_b: int
    name_a: str
    name_b: str
    joint_a: int
    joint_b: int
    kind: str  # "self" or "world"


class CollisionModel:
    """Link shapes, obstacles and pairs of one robot.

    Parameters
    ----------
    robot
        The robot (its Pinocchio model is not modified).
    spec
        The ``collision:`` section (defaults: capsules of 5 cm radius, self-collision on).
    obstacles
        Obstacles added to ``spec.obstacles`` (a scenario's).
    base_dir
        Directory relative paths (SRDF, meshes) are read from; default: the robot file's.

    Attributes
    ----------
    geometry
        The ``pin.GeometryModel``: robot shapes first, then obstacles.
    link_of
        Per geometry object, the robot link it belongs to (``None`` for an obstacle).
    pairs
        The checked pairs, in the order of ``geometry.collisionPairs``.
    """

    def __init__(
        self,
        robot: Robot,
        spec: CollisionSpec | None = None,
        obstacles: Iterable[Obstacle] = (),
        base_dir: Path | None = None,
    ) -> None:
        self.robot = robot
        self.spec = spec = spec if spec is not None else CollisionSpec()
        self.file = robot.source
        self.base_dir = base_dir or (robot.source.parent if robot.source else None)
        self.geometry = pin.GeometryModel()
        self.link_of: list[str | None] = []
        self._check_links(spec.links, ["collision", "links"])
        self._add_robot_shapes()
        n_robot = len(self.link_of)
        self._add_self_pairs(n_robot)
        for k, obstacle in enumerate(spec.obstacles):
            self._add_obstacle(obstacle, ["collision", "obstacles", k], n_robot)
        for k, obstacle in enumerate(obstacles):
            self._add_obstacle(obstacle, ["obstacles", k], n_robot)
        self.pairs = self._pair_infos()

    # ---- robot shapes -------------------------------------------------------------------

    def _error(self, path: Sequence[str | int], msg: str) -> ConfigError:
        return ConfigError(self.file, [(list(path), msg)])

    def _check_links(self, names: Iterable[str], path: Sequence[str | int]) -> None:
        for name in names:
            if name not in self.robot.link_names:
                raise self._error(
                    [*path, name], f"unknown link; links are {list(self.robot.link_names)}"
                )

    def _add_robot_shapes(self) -> None:
        robot, spec = self.robot, self.spec
        from_urdf: set[str] = set()
        if robot.urdf is not None and spec.source == "auto":
            from_urdf = self._add_urdf_shapes(robot.urdf)
        for i, link in enumerate(robot.link_names):
            override = spec.links.get(link)
            if (override is not None and not override.enabled) or link in from_urdf:
                continue
            radius = override.radius if override and override.radius else spec.radius
            if override is not None and override.segments is not None:
                segments = [(np.asarray(p), np.asarray(q)) for p, q in override.segments]
            elif robot.dh is not None:
                segments = dh_link_segments(robot.dh[i])
            else:
                segments = urdf_link_segments(robot.model, link)
            self._add_link_capsules(link, segments, radius)

    def _add_link_capsules(
        self, link: str, segments: Sequence[tuple[np.ndarray, np.ndarray]], radius: float
    ) -> None:
        fid = self.robot.frame_id(link)
        frame = self.robot.model.frames[fid]
        for k, (p0, p1) in enumerate(segments):
            placement = frame.placement * capsule_placement(p0, p1)
            obj = pin.GeometryObject(
                f"{link}_{k}", int(frame.parentJoint), fid, placement, capsule(p0, p1, radius)
            )
            self.geometry.addGeometryObject(obj)
            self.link_of.append(link)

    def _add_urdf_shapes(self, urdf: Path) -> set[str]:
        """The URDF's ``<collision>`` shapes of the robot's links; the links that had some."""
        dirs = [str(urdf.parent)]
        try:
            full = pin.buildGeomFromUrdf(self.robot.model, str(urdf), pin.COLLISION, None, dirs)
        except (RuntimeError, ValueError) as exc:
            raise self._error(
                ["urdf"],
                f"cannot load the collision geometry of {str(urdf)!r} ({exc}); "
                "set collision.source: capsules to use capsules instead",
            ) from None
        names = {int(self.robot.model.getFrameId(n)): n for n in self.robot.link_names}
        found: set[str] = set()
        for obj in full.geometryObjects:
            link = names.get(int(obj.parentFrame))
            if link is None or not self._enabled(link):
                continue
            self.geometry.addGeometryObject(obj)
            self.link_of.append(link)
            found.add(link)
        return found

    def _enabled(self, link: str) -> bool:
        override = self.spec.links.get(link)
        return override is None or override.enabled

    # ---- pairs ------------------------------------------------------------------------------

    def _adjacent(self, a: int, b: int) -> bool:
        """Geometry objects on the same joint or on a joint and its parent."""
        parents = self.robot.model.parents
        ja = int(self.geometry.geometryObjects[a].parentJoint)
        jb = int(self.geometry.geometryObjects[b].parentJoint)
        return ja == jb or int(parents[ja]) == jb or int(parents[jb]) == ja

    def _add_self_pairs(self, n_robot: int) -> None:
        sc = self.spec.self_collision
        if not sc.enabled:
            return
        for a, b in combinations(range(n_robot), 2):
            if not self._adjacent(a, b):
                self.geometry.addCollisionPair(pin.CollisionPair(a, b))
        if sc.srdf is not None:
            path = Path(sc.srdf)
            if not path.is_absolute() and self.base_dir is not None:
                path = self.base_dir / path
            if not path.is_file():
                raise self._error(
                    ["collision", "self_collision", "srdf"], f"{str(path)!r} not found"
                )
            pin.removeCollisionPairs(self.robot.model, self.geometry, str(path), False)
        for key, pairs in (("exclude", sc.exclude), ("include", sc.include)):
            for k, (la, lb) in enumerate(pairs):
                self._check_links([la, lb], ["collision", "self_collision", key, k])
                for a, b in self._geometry_pairs(la, lb, n_robot):
                    pair = pin.CollisionPair(a, b)
                    if key == "exclude" and self.geometry.existCollisionPair(pair):
                        self.geometry.removeCollisionPair(pair)
                    elif key == "include" and not self.geometry.existCollisionPair(pair):
                        self.geometry.addCollisionPair(pair)

    def _geometry_pairs(self, la: str, lb: str, n_robot: int) -> list[tuple[int, int]]:
        ga = [i for i in range(n_robot) if self.link_of[i] == la]
        gb = [i for i in range(n_robot) if self.link_of[i] == lb]
        return [(min(a, b), max(a, b)) for a in ga for b in gb if a != b]

    def _add_obstacle(self, obstacle: Obstacle, path: list[str | int], n_robot: int) -> None:
        self._check_links(obstacle.ignore_links, [*path, "ignore_links"])
        try:
            shape, pose = obstacle_shape(obstacle, self.base_dir)
        except (ValueError, RuntimeError) as exc:
            raise self._error([*path, "file"], str(exc)) from None
        name = obstacle.name or f"{obstacle.type}{len(self.link_of) - n_robot}"
        obj = pin.GeometryObject(name, 0, 0, pose, shape)
        index = int(self.geometry.addGeometryObject(obj))
        self.link_of.append(None)
        for a in range(n_robot):
            if self.link_of[a] not in obstacle.ignore_links:
                self.geometry.addCollisionPair(pin.CollisionPair(a, index))

    def _pair_infos(self) -> list[PairInfo]:
        infos = []
        objects = self.geometry.geometryObjects
        for index, pair in enumerate(self.geometry.collisionPairs):
            a, b = int(pair.first), int(pair.second)
            link_b = self.link_of[b]
            infos.append(
                PairInfo(
                    index,
                    a,
                    b,
                    str(self.link_of[a]),
                    link_b if link_b is not None else str(objects[b].name),
                    int(objects[a].parentJoint),
                    int(objects[b].parentJoint),
                    "self" if link_b is not None else "world",
                )
            )
        return infos

    def pair_names(self) -> list[tuple[str, str]]:
        """``(name_a, name_b)`` of every checked pair (link or obstacle names)."""
        return [(p.name_a, p.name_b) for p in self.pairs]

    def create_data(self) -> pin.GeometryData:
        """A ``pin.GeometryData`` for this model (one per user, as ``pin.Data``)."""
        return pin.GeometryData(self.geometry)
