"""Braking-aware velocity dampers on the distances of collision pairs (no QP here).

For every checked pair with distance ``d < d_i`` (influence distance) the builder gives one
linear inequality on the joint velocity command (docs/obstacles.md has the derivation):

.. math:: \\dot d = n^T \\big(J_a(p_a) - J_b(p_b)\\big)\\, \\dot q \\;\\ge\\; -u(d),
          \\qquad u(d) = \\min\\Big(\\xi\\,\\frac{d - d_s}{d_i - d},\\;
          v_{brake}(d - d_s,\\; f \\textstyle\\sum_j |A_j|\\, a_{max,j},\\; dt)\\Big)

with ``p_a, p_b`` coal's witness points, ``n = (p_a - p_b)/d`` the unit normal from ``b`` to
``a``, ``J(p)`` the world-axes linear Jacobian of a point fixed on the body. The first term is
Faverjon and Tournassoud's velocity damper (their ``xi (d - d_s)/(d_i - d_s)`` near ``d_s``,
rising to no bound at ``d_i`` so that a row fades in continuously); the second is the position
box's braking bound (:func:`shellguide.limits.position.braking_speed`) with the distance's
deceleration ``sum_j |A_j| a_max_j`` (every joint braking at its limit in the sign that
helps), of which the share ``f`` (``braking_fraction``) is counted on; the rest is margin for
the Jacobian's change while braking and for the other limits. Below ``d_s``, ``u = 0``: the
pair may separate or stay, never approach (the robot never moves by itself).
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.geometry.witness import CapsuleEnds, Witnesses, sweep_radius
from shellguide.limits.position import braking_speed

__all__ = ["CollisionConstraint", "CollisionRows", "scale_into"]


@dataclass(eq=False)
class CollisionRows:
    """This tick's rows ``lower <= A qdot <= upper``, fixed-size and reused every tick.

    Each active pair gives one row per witness (coal's closest points, and the end caps of
    its capsules within ``d_i``: :mod:`shellguide.geometry.witness`). The first ``count``
    rows are set; the others are ``A = 0, lower = -inf, upper = inf`` and bind nothing, so a
    solver can take the whole fixed-shape arrays.

    Attributes
    ----------
    A, lower, upper
        ``(max_rows, nv)``, ``(max_rows,)``, ``(max_rows,)``.
    count
        Number of active rows.
    witnesses
        Per row: the pair, distance, witness points, normal and joints.
    all_distances
        ``(n_pairs,)``: every checked pair's distance (m) this tick.
    min_distance, closest_pair
        Over all checked pairs (``inf`` and ``-1`` without pairs).
    below_safety
        Number of pairs closer than the safety distance.
    """

    A: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    witnesses: Witnesses
    all_distances: NDArray[np.float64]
    count: int = 0
    min_distance: float = float("inf")
    closest_pair: int = -1
    below_safety: int = 0

    @property
    def pairs(self) -> NDArray[np.intp]:
        """Per row, the index of its pair in :attr:`CollisionModel.pairs`."""
        return self.witnesses.pair

    @property
    def distance(self) -> NDArray[np.float64]:
        """Per row, its witness distance (m)."""
        return self.witnesses.distance


def _column_masks(model: pin.Model) -> NDArray[np.float64]:
    """``(njoints, nv)``: 1 where a velocity column moves joint ``j``'s body (its support)."""
    masks = np.zeros((model.njoints, model.nv))
    for j in range(1, model.njoints):
        for k in model.supports[j]:
            if k > 0:
                start = int(model.idx_vs[k])
                masks[j, start : start + int(model.nvs[k])] = 1.0
    return masks


class CollisionConstraint:
    """The constraint builder: distances, witness points, normals and damper rows per tick.

    Parameters
    ----------
    collision
        The collision model (robot shapes, obstacles, pairs).
    acceleration_limit
        ``(nv,)`` joint acceleration limits of the braking bound; default the robot's.
    safety_distance, influence_distance, damper_gain, braking_fraction
        ``d_s``, ``d_i``, ``xi`` and ``f`` of the module docstring; default the spec's.
    max_rows
        Size of the row arrays; default the number of pairs. When more pairs are within
        ``d_i`` than rows, the closest ones are kept.
    """

    def __init__(
        self,
        collision: CollisionModel,
        acceleration_limit: NDArray[np.float64] | None = None,
        *,
        safety_distance: float | None = None,
        influence_distance: float | None = None,
        damper_gain: float | None = None,
        braking_fraction: float | None = None,
        max_rows: int | None = None,
    ) -> None:
        spec = collision.spec
        robot = collision.robot
        self.collision = collision
        self.model = robot.model
        self.data = robot.model.createData()
        self.geometry = collision.geometry
        self.geometry_data = collision.create_data()
        a = robot.acceleration_limit if acceleration_limit is None else acceleration_limit
        self.acceleration_limit = np.array(a, dtype=np.float64)
        self.safety_distance = spec.safety_distance if safety_distance is None else safety_distance
        self.influence_distance = (
            spec.influence_distance if influence_distance is None else influence_distance
        )
        if not 0.0 <= self.safety_distance < self.influence_distance:
            raise ValueError(
                f"need 0 <= safety_distance < influence_distance, got {self.safety_distance} "
                f"and {self.influence_distance}"
            )
        self.damper_gain = spec.damper_gain if damper_gain is None else damper_gain
        self.braking_fraction = (
            spec.braking_fraction if braking_fraction is None else braking_fraction
        )
        n_pairs = len(collision.pairs)
        self.ends = CapsuleEnds(self.geometry)
        per_pair = [
            1 + 2 * ((p.geom_a in self.ends.ends) + (p.geom_b in self.ends.ends))
            for p in collision.pairs
        ]
        size = sum(per_pair) if max_rows is None else max_rows
        nv = robot.nv
        self.rows = CollisionRows(
            np.zeros((size, nv)),
            np.full(size, -np.inf),
            np.full(size, np.inf),
            Witnesses.empty(size),
            np.full(n_pairs, np.inf),
        )
        self._masks = _column_masks(self.model)
        self._results: list[coal.DistanceResult] = [coal.DistanceResult()] * n_pairs
        self._gap = np.zeros(size)
        self._bound = np.zeros(size)
        self._zero_v = np.zeros(nv)
        self._motion = np.zeros((self.model.njoints, 4, 3))
        objects = self.geometry.geometryObjects
        self._radii = [
            (sweep_radius(objects[p.geom_a].geometry), sweep_radius(objects[p.geom_b].geometry))
            for p in collision.pairs
        ]

    def update_distances(self, q: NDArray[np.float64]) -> None:
        """Forward kinematics, joint Jacobians and every pair's distance at ``q`` (coal)."""
        model, data, gmodel, gdata = self.model, self.data, self.geometry, self.geometry_data
        pin.computeJointJacobians(model, data, q)
        pin.updateGeometryPlacements(model, data, gmodel, gdata)
        distances = self.rows.all_distances
        for k in range(len(distances)):
            result = pin.computeDistance(gmodel, gdata, k)
            self._results[k] = result
            distances[k] = result.min_distance

    def compute_rows(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> CollisionRows:
        """This tick's rows ``-u(d) <= n^T (J_1(p_1) - J_2(p_2)) qdot``, one per witness of
        every pair within ``d_i``.

        ``qdot_prev`` (the previous command, this tick's best guess of the speed) gives the
        witnesses' drift acceleration, which the braking bound's deceleration discounts. The
        returned object is the same every tick, filled in place.
        """
        self.update_distances(q)
        rows = self.rows
        distances = rows.all_distances
        n_pairs = len(distances)
        rows.below_safety = int(np.count_nonzero(distances < self.safety_distance))
        rows.closest_pair = int(np.argmin(distances)) if n_pairs else -1
        rows.min_distance = float(distances[rows.closest_pair]) if n_pairs else float("inf")
        near = np.flatnonzero(distances < self.influence_distance)
        near = near[np.argsort(distances[near], kind="stable")]  # closest first when full
        witnesses = rows.witnesses
        witnesses.count = 0
        for k in near.tolist():
            pair = self.collision.pairs[k]
            joints = (pair.joint_a, pair.joint_b)
            radii = self._radii[k]
            witnesses.add(k, self._results[k], joints, radii)
            self.ends.add_witnesses(
                witnesses,
                k,
                self.geometry,
                self.geometry_data,
                (pair.geom_a, pair.geom_b),
                joints,
                radii,
            )
        m = rows.count = witnesses.count
        self._fill_rows(m)
        self._brake(q, qdot_prev, m, dt)
        rows.A[m:] = 0.0
        rows.lower[m:] = -np.inf
        return rows

    def _fill_rows(self, m: int) -> None:
        """``A = n^T (J_1(p_1) - J_2(p_2))`` for the ``m`` active rows."""
        if m == 0:
            return
        w = self.rows.witnesses
        J = self.data.J  # world frame: a point p on the body moves at v + w x p
        Jv, Jw = J[:3], J[3:]
        n = w.normal[:m]
        row_1 = (n @ Jv + _cross(w.point_1[:m], n) @ Jw) * self._masks[w.joint_1[:m]]
        row_2 = (n @ Jv + _cross(w.point_2[:m], n) @ Jw) * self._masks[w.joint_2[:m]]
        np.subtract(row_1, row_2, out=self.rows.A[:m])

    def _brake(
        self,
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        m: int,
        dt: float,
    ) -> None:
        """The bounds ``-u(d)`` of the ``m`` active rows (module docstring)."""
        if m == 0:
            return
        rows = self.rows
        gap = self._gap[:m]
        np.subtract(rows.distance[:m], self.safety_distance, out=gap)
        np.maximum(gap, 0.0, out=gap)
        deceleration = self.braking_fraction * (np.abs(rows.A[:m]) @ self.acceleration_limit)
        if np.any(qdot != 0.0):  # the drift pulling the pair together is not available
            deceleration += np.minimum(self._drift(q, qdot, m), 0.0)
            np.maximum(deceleration, 0.0, out=deceleration)
        bound = self._bound[:m]
        room = self.influence_distance - rows.distance[:m]
        bound[:] = np.inf  # an end cap beyond d_i: no bound from the damper
        with np.errstate(divide="ignore", invalid="ignore"):
            np.divide(self.damper_gain * gap, room, out=bound, where=room > 0.0)
            np.minimum(bound, braking_speed(gap, deceleration, dt), out=bound)
        np.negative(bound, out=rows.lower[:m])
        rows.upper[:m] = np.inf

    def _drift(
        self, q: NDArray[np.float64], qdot: NDArray[np.float64], m: int
    ) -> NDArray[np.float64]:
        """``n^T (a_1 - a_2)`` per active row: the relative acceleration of the witnesses'
        core points (a capsule's or sphere's witness moved by its radius onto the segment or
        centre, whose distance is the pair's plus the radii) at joint speed ``qdot`` and zero
        joint acceleration (centripetal and Coriolis terms)."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, qdot, self._zero_v)
        motion = self._motion  # per joint, world axes at the world origin: v, w, a, alpha
        for j in range(1, model.njoints):
            placement = data.oMi[j]
            v, a = placement.act(data.v[j]), placement.act(data.a[j])
            motion[j, 0], motion[j, 1] = v.linear, v.angular
            motion[j, 2], motion[j, 3] = a.linear, a.angular
        w = self.rows.witnesses
        total = np.zeros((m, 3))
        n = w.normal[:m]
        sides = ((w.joint_1, w.point_1, w.radius_1, 1.0), (w.joint_2, w.point_2, w.radius_2, -1.0))
        for joints, points, radii, sign in sides:
            per = motion[joints[:m]]
            p = points[:m] + sign * radii[:m, None] * n  # the core: away from the other body
            omega = per[:, 1]
            point_v = per[:, 0] + _cross(omega, p)
            total += sign * (per[:, 2] + _cross(per[:, 3], p) + _cross(omega, point_v))
        return np.asarray(np.einsum("ij,ij->i", n, total), dtype=np.float64)


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross products of (m, 3) arrays (``np.cross`` costs ~10x more here)."""
    return np.asarray(a[:, _I1] * b[:, _I2] - a[:, _I2] * b[:, _I1], dtype=np.float64)


_I1 = np.array([1, 2, 0])
_I2 = np.array([2, 0, 1])


def scale_into(qdot: NDArray[np.float64], A: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """Scale ``qdot`` in place by the largest ``s`` in [0, 1] with ``A (s qdot) <= b``.

    Returns ``s``.

    For a closed-form strategy's limiter: the direction is kept, only the speed drops. With
    ``b >= 0`` (rest satisfies every row, as :class:`CollisionConstraint`'s rows do, written
    ``-A qdot <= -lower``) the answer is feasible and ``s`` is a continuous function of
    ``qdot``, ``A`` and ``b``; a row with ``b < 0`` that rest does not satisfy gives ``s = 0``.
    Rows of zeros with ``b = inf`` (unused) bind nothing.
    """
    rates = A @ qdot
    if np.any(b < 0.0):
        s = 0.0
    else:
        over = rates > b
        s = float(np.min(b[over] / rates[over])) if np.any(over) else 1.0
    qdot *= s
    return s
