"""The ``collision:`` section (robot file) and ``obstacles:`` (robot file or scenario).

Validated by pydantic with the same number parsing as the robot file (``pi/2`` and friends,
:mod:`shellguide.model.robot_file`); :func:`parse_collision` and :func:`parse_obstacles` turn a
mapping
into these models, with errors naming the file and the field (``obstacles[1].size``).
Units: m, rad.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from shellguide.model.robot_file import (
    FiniteNumber,
    NonNegativeNumber,
    PositiveNumber,
    Vector3,
    _Strict,
    validate_file,
)

__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "CollisionSpec",
    "LinkCollision",
    "MeshObstacle",
    "Obstacle",
    "PlaneObstacle",
    "SelfCollisionSpec",
    "SphereObstacle",
    "parse_collision",
    "parse_obstacles",
]

Segment = Annotated[list[Vector3], Field(min_length=2, max_length=2)]


class _Placed(_Strict):
    """An obstacle's pose in the world: ``position`` and roll-pitch-yaw ``rpy`` (URDF order:
    ``R = Rz(yaw) Ry(pitch) Rx(roll)``)."""

    name: str | None = None
    position: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    #: Robot links this obstacle is not checked against (the link the robot stands on).
    ignore_links: list[str] = Field(default_factory=list)


class PlaneObstacle(_Strict):
    """The half-space ``normal . x <= offset`` is solid (a table top, a wall, the floor)."""

    type: Literal["plane"]
    name: str | None = None
    normal: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    offset: FiniteNumber = 0.0
    ignore_links: list[str] = Field(default_factory=list)

    @field_validator("normal")
    @classmethod
    def _nonzero(cls, v: list[float]) -> list[float]:
        if math.fsum(c * c for c in v) < 1e-12:
            raise ValueError(f"must be a non-zero vector, got {v}")
        return v


class BoxObstacle(_Placed):
    """A box of full side lengths ``size`` centred on ``position``."""

    type: Literal["box"]
    size: Annotated[list[PositiveNumber], Field(min_length=3, max_length=3)]


class SphereObstacle(_Placed):
    """A sphere of ``radius`` centred on ``position``."""

    type: Literal["sphere"]
    radius: PositiveNumber


class CapsuleObstacle(_Strict):
    """All points within ``radius`` of the segment ``points[0]``-``points[1]`` (world, m)."""

    type: Literal["capsule"]
    name: str | None = None
    points: Segment
    radius: PositiveNumber
    ignore_links: list[str] = Field(default_factory=list)


class MeshObstacle(_Placed):
    """A triangle mesh: a ``file`` coal can read (STL, OBJ, DAE, relative to the YAML file),
    or inline ``vertices`` (m, in the obstacle frame) and ``triangles`` (vertex indices)."""

    type: Literal["mesh"]
    file: str | None = None
    scale: Vector3 = Field(default_factory=lambda: [1.0, 1.0, 1.0])
    vertices: list[Vector3] | None = None
    triangles: list[Annotated[list[int], Field(min_length=3, max_length=3)]] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> MeshObstacle:
        inline = self.vertices is not None or self.triangles is not None
        if (self.file is None) == (not inline):
            raise ValueError("give exactly one of 'file' and 'vertices' with 'triangles'")
        if inline:
            if not self.vertices or not self.triangles:
                raise ValueError("'vertices' and 'triangles' must both be given, non-empty")
            n = len(self.vertices)
            bad = [t for t in self.triangles if not all(0 <= i < n for i in t)]
            if bad:
                raise ValueError(f"triangles index vertices 0..{n - 1}, got {bad[0]}")
        return self


Obstacle = Annotated[
    PlaneObstacle | BoxObstacle | SphereObstacle | CapsuleObstacle | MeshObstacle,
    Field(discriminator="type"),
]


class LinkCollision(_Strict):
    """Overrides of one link's collision geometry (DH robots and URDF links without any).

    ``radius`` replaces the default capsule radius; ``segments`` (pairs of points in the
    link frame, m) replace the segments derived from the kinematics; ``enabled: false``
    gives the link no geometry.
    """

    radius: PositiveNumber | None = None
    segments: list[Segment] | None = None
    enabled: bool = True


class SelfCollisionSpec(_Strict):
    """Which pairs of robot links are checked against each other.

    Every pair of links is a candidate except links on the same or adjacent joints; the
    ``srdf`` file's ``disable_collisions`` pairs are removed, then ``exclude``, then
    ``include`` is added (adjacent pairs too). Names are link names.
    """

    enabled: bool = True
    srdf: str | None = None
    exclude: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list
    )
    include: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list
    )


class CollisionSpec(_Strict):
    """The robot file's ``collision:`` section.

    ``source``: ``auto`` takes the URDF's ``<collision>`` elements when it has some and
    capsules around the kinematic chain otherwise (always for DH robots); ``capsules``
    always derives capsules. ``radius`` is the default capsule radius; ``links`` overrides
    per link. ``safety_distance`` is the distance a pair must never fall below,
    ``influence_distance`` where its constraint starts, ``damper_gain`` the velocity damper's
    ``xi`` (m/s), ``braking_fraction`` the share of the joints' acceleration the braking bound
    counts on (docs/obstacles.md).
    """

    source: Literal["auto", "capsules"] = "auto"
    radius: PositiveNumber = 0.05
    links: dict[str, LinkCollision] = Field(default_factory=dict)
    self_collision: SelfCollisionSpec = Field(default_factory=SelfCollisionSpec)
    obstacles: list[Obstacle] = Field(default_factory=list)
    safety_distance: NonNegativeNumber = 0.02
    influence_distance: PositiveNumber = 0.15
    damper_gain: PositiveNumber = 0.5
    braking_fraction: Annotated[float, Field(gt=0.0, le=1.0)] = 0.5

    @model_validator(mode="after")
    def _ordered(self) -> CollisionSpec:
        if self.influence_distance <= self.safety_distance:
            raise ValueError(
                f"influence_distance ({self.influence_distance}) must exceed "
                f"safety_distance ({self.safety_distance})"
            )
        return self


def parse_collision(data: Any, file: str | Path | None = None) -> CollisionSpec:
    """Validate a ``collision:`` mapping; a :class:`~shellguide.core.errors.ConfigError` naming
    the field otherwise."""
    return validate_file(CollisionSpec, data, file)


class _ObstacleList(_Strict):
    obstacles: list[Obstacle] = Field(default_factory=list)


def parse_obstacles(data: Any, file: str | Path | None = None) -> list[Obstacle]:
    """Validate a list of obstacle mappings (a scenario's ``obstacles:``)."""
    return list(validate_file(_ObstacleList, {"obstacles": data}, file).obstacles)
