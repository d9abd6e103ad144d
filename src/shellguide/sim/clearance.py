"""Every checked pair's distance and witness points at a configuration (issue 23, item 4).

What the time series, the summary, ``shellguide view`` and the MuJoCo checks read of a
:class:`~shellguide.geometry.CollisionModel`: after :meth:`Clearance.update` (one
``pin.computeDistances``, coal's distances of the model's pairs) :attr:`Clearance.distance`
holds every pair's distance (m), :attr:`Clearance.point_a` / :attr:`Clearance.point_b` its
closest points (world, m; ``a`` on the robot link, ``b`` on the other link or obstacle),
:attr:`Clearance.min_distance` the smallest (``+inf`` when the model checks no pair: nothing
is ever near) and :attr:`Clearance.closest` its pair (``-1`` without pairs).

:func:`config_collision` (a robot and a controller configuration) and
:func:`scenario_collision` (a scenario's method) are where a run, the view and the MuJoCo plant
find the collision model (``None``: no geometry configured; no distance column is written).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.geometry.query import collision_model_for

if TYPE_CHECKING:
    from shellguide.control.controller_config import ControllerConfig
    from shellguide.model.robot import Robot
    from shellguide.scenarios.scenario import Scenario

__all__ = ["Clearance", "config_collision", "scenario_collision"]

Array = NDArray[np.float64]


class Clearance:
    """Distances and closest points of a collision model's pairs (module docstring).

    Parameters
    ----------
    collision
        The robot's collision model (shapes, obstacles, pairs); its Pinocchio data are this
        object's own.
    """

    def __init__(self, collision: CollisionModel) -> None:
        self.collision = collision
        self.model = collision.robot.model
        self.data = self.model.createData()
        self.geometry = collision.geometry
        self.geometry_data = collision.create_data()
        n = len(collision.pairs)
        self.names = collision.pair_names()
        self.distance: Array = np.full(n, np.inf)
        self.point_a: Array = np.zeros((n, 3))
        self.point_b: Array = np.zeros((n, 3))

    @property
    def n_pairs(self) -> int:
        """Number of checked pairs."""
        return len(self.names)

    @property
    def closest(self) -> int:
        """Index of the closest pair at the last update (``-1`` without pairs)."""
        return int(np.argmin(self.distance)) if self.n_pairs else -1

    @property
    def min_distance(self) -> float:
        """Smallest distance at the last update (m; ``+inf`` without pairs)."""
        return float(self.distance.min()) if self.n_pairs else float("inf")

    def update(self, q: Array) -> float:
        """Every pair's distance and closest points at ``q``; returns the smallest."""
        pin.computeDistances(
            self.model,
            self.data,
            self.geometry,
            self.geometry_data,
            np.asarray(q, dtype=np.float64),
        )
        for k, result in enumerate(self.geometry_data.distanceResults):
            self.distance[k] = result.min_distance
            self.point_a[k] = result.getNearestPoint1()
            self.point_b[k] = result.getNearestPoint2()
        return self.min_distance

    def within(self, influence: float) -> NDArray[np.intp]:
        """Indices of the pairs closer than ``influence`` (m), closest first."""
        near = np.flatnonzero(self.distance < influence)
        return near[np.argsort(self.distance[near], kind="stable")]


def config_collision(
    robot: Robot, config: ControllerConfig | None = None, file: Path | None = None
) -> CollisionModel | None:
    """The collision model a controller of ``config`` on ``robot`` checks, or ``None``
    without geometry: the robot file's ``collision:``/``obstacles:`` plus the configuration's
    ``obstacles`` (given in ``file``), the same model the controller's collision limit is
    built from."""
    obstacles = config.obstacles if config is not None else ()
    return collision_model_for(robot, obstacles, obstacles_file=file)


def scenario_collision(scenario: Scenario, method: str) -> CollisionModel | None:
    """The collision model a run of ``method`` on ``scenario`` checks
    (:func:`config_collision` of the method's controller configuration), or ``None``."""
    return config_collision(scenario.robot, scenario.method(method), scenario.file)
