"""Collision geometry and the QP-free part of collision constraints (issue 23, docs/obstacles.md).

* :mod:`.schema`: the ``collision:`` section and obstacle specs (pydantic).
* :mod:`.shapes`: capsules derived from DH rows or a URDF chain, obstacle shapes (coal).
* :mod:`.model`: :class:`CollisionModel`, the Pinocchio ``GeometryModel`` and its pairs.
* :mod:`.constraint`: :class:`CollisionConstraint`, distances and braking-aware damper rows,
  and :func:`scale_into` for closed-form limiters.
"""

from shellguide.geometry.constraint import CollisionConstraint, CollisionRows, scale_into
from shellguide.geometry.model import CollisionModel, PairInfo
from shellguide.geometry.schema import CollisionSpec, parse_collision, parse_obstacles

__all__ = [
    "CollisionConstraint",
    "CollisionModel",
    "CollisionRows",
    "CollisionSpec",
    "PairInfo",
    "parse_collision",
    "parse_obstacles",
    "scale_into",
]
