"""The robot type: Pinocchio model, link and shell frames, joint limits.

Loading robot files (DH rows or URDF) is :mod:`shellguide.model.loading`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.core.errors import UnknownShellError
from shellguide.model.dh import DHParameters
from shellguide.model.mimic import MimicJoint
from shellguide.model.shells import Shell

__all__ = ["Robot"]


@dataclass(eq=False)
class Robot:
    """A serial robot with its shells and hard joint limits.

    Attributes
    ----------
    name
        Robot name from the configuration.
    model
        Pinocchio model, with a body frame per link and a frame per shell point.
    joint_names, link_names
        Actuated joints (velocity order) and links that shells may sit on.
    velocity_limit, acceleration_limit
        Hard limits per joint, ``|qdot_j| <= v_max_j`` and ``|qddot_j| <= a_max_j`` (Table 2).
    position_lower, position_upper
        Joint position limits; both ``None`` when no joint has one, otherwise arrays with
        ``-inf``/``inf`` for the joints without.
    shells
        Shells by name, in configuration order.
    dh
        DH rows (Table 1) when the robot was given by DH parameters.
    urdf
        The URDF file when the robot was given by one.
    source
        File the robot was loaded from, if any.
    mimics
        The URDF's mimic joints left on the chain (:mod:`shellguide.model.mimic`): not in
        ``joint_names`` (no velocity of their own), moved by their drivers' columns.
    collision, obstacles
        The robot file's ``collision:`` section and ``obstacles:`` list as written (validated
        by :func:`shellguide.geometry.collision_model_for`, docs/obstacles.md).
    """

    name: str
    model: pin.Model
    joint_names: tuple[str, ...]
    link_names: tuple[str, ...]
    velocity_limit: NDArray[np.float64]
    acceleration_limit: NDArray[np.float64]
    position_lower: NDArray[np.float64] | None
    position_upper: NDArray[np.float64] | None
    shells: dict[str, Shell]
    dh: tuple[DHParameters, ...] | None = None
    source: Path | None = None
    urdf: Path | None = None
    mimics: tuple[MimicJoint, ...] = ()
    collision: dict[str, Any] | None = None
    obstacles: tuple[Any, ...] = ()

    @property
    def nq(self) -> int:
        """Number of configuration variables."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Number of joint velocities (the controller's decision variables)."""
        return int(self.model.nv)

    @property
    def all_joint_names(self) -> tuple[str, ...]:
        """``joint_names`` then the mimic joints': the order of :meth:`with_mimics`."""
        return self.joint_names + tuple(m.name for m in self.mimics)

    def with_mimics(
        self, values: NDArray[np.float64], *, positions: bool = False
    ) -> NDArray[np.float64]:
        """A joint velocity (or, with ``positions``, a configuration) ``values`` of the
        ``nv`` independent joints with every mimic joint's appended (:attr:`all_joint_names`
        order): ``qdot_mimic = multiplier * qdot_driver`` (``q_mimic = multiplier * q_driver
        + offset``), for a robot that commands its mimic joints itself."""
        v = np.asarray(values, dtype=np.float64)
        if v.shape != (self.nv,):
            raise ValueError(f"values must have shape ({self.nv},), got {v.shape}")
        extra = [
            m.multiplier * v[m.driver_index] + (m.offset if positions else 0.0) for m in self.mimics
        ]
        return np.concatenate([v, np.asarray(extra, dtype=np.float64)])

    def neutral(self) -> NDArray[np.float64]:
        """Neutral configuration (all zeros for revolute joints)."""
        return np.asarray(pin.neutral(self.model), dtype=np.float64)

    def shell(self, name: str) -> Shell:
        """The shell called ``name``; :class:`~shellguide.core.errors.UnknownShellError` (a
        ``ValueError``) naming the valid ones otherwise."""
        try:
            return self.shells[name]
        except KeyError:
            raise UnknownShellError(name, self.shells) from None

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of a link, shell (``<shell>_shell``) or ``flange`` frame."""
        if not self.model.existFrame(name):
            raise ValueError(f"unknown frame {name!r}; links are {list(self.link_names)}")
        return int(self.model.getFrameId(name))

    def frame_pose(self, q: NDArray[np.float64], name: str) -> pin.SE3:
        """World pose of frame ``name`` at configuration ``q``."""
        from shellguide.model.kinematics import Configuration  # (kinematics builds on this module)

        return Configuration(self, q).frame_pose(name).copy()

    def position_limit_violations(self, q: NDArray[np.float64]) -> list[str]:
        """``"<joint> = <q> not in [<lower>, <upper>]"`` for every joint of ``q`` outside its
        position limits (empty when all are inside)."""
        lo, hi = self.position_lower, self.position_upper
        if lo is None or hi is None:
            return []
        return [
            f"{self.joint_names[j]} = {q[j]:.6g} not in [{lo[j]:.6g}, {hi[j]:.6g}]"
            for j in range(len(q))
            if not lo[j] <= q[j] <= hi[j]
        ]

    @property
    def has_position_limits(self) -> bool:
        """Whether any joint has a finite position limit."""
        return self.position_lower is not None
