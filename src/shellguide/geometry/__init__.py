"""Collision geometry and the QP-free part of collision constraints (issue 23, docs/obstacles.md).

* :mod:`.schema`: the ``collision:`` section and obstacle specs (pydantic).
* :mod:`.shapes`: capsules derived from DH rows or a URDF chain, obstacle shapes (coal).
* :mod:`.model`: :class:`CollisionModel`, the Pinocchio ``GeometryModel`` and its pairs.
* :mod:`.constraint`: :class:`CollisionConstraint`, distances and braking-aware damper rows,
  and :func:`scale_into` for closed-form limiters.
* :mod:`.query`: :func:`collision_model_for` (a robot's and a scenario's files to a model)
  and :func:`pair_distances` (names, distance, witness points per pair): the public seam.
"""

from shellguide.geometry.constraint import CollisionConstraint, CollisionRows, scale_into
from shellguide.geometry.model import CollisionModel, PairInfo
from shellguide.geometry.query import (
    CollisionQuery,
    PairDistance,
    collision_model_for,
    pair_distances,
)
from shellguide.geometry.schema import CollisionSpec, parse_collision, parse_obstacles

__all__ = [
    "CollisionConstraint",
    "CollisionModel",
    "CollisionQuery",
    "CollisionRows",
    "CollisionSpec",
    "PairDistance",
    "PairInfo",
    "collision_model_for",
    "pair_distances",
    "parse_collision",
    "parse_obstacles",
    "scale_into",
]
