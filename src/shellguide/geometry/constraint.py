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

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from shellguide.geometry.model import CollisionModel
from shellguide.limits.position import braking_speed

__all__ = ["CollisionConstraint", "CollisionRows", "scale_into"]


@dataclass(eq=False)
class CollisionRows:
    """This tick's rows ``lower <= A qdot <= upper``, fixed-size and reused every tick.

    The first ``count`` rows are the active pairs (closest first is *not* implied: pair
    order); the others are ``A = 0, lower = -inf, upper = inf`` and bind nothing, so a solver
    can take the whole fixed-shape arrays.

    Attributes
    ----------
    A, lower, upper
        ``(max_rows, nv)``, ``(max_rows,)``, ``(max_rows,)``.
    count
        Number of active rows.
    pairs
        ``(max_rows,)`` index into :attr:`CollisionModel.pairs` of each active row.
    distance, normal, witness_a, witness_b
        Per active row: ``d`` (m), unit normal from ``b`` to ``a``, witness points (world).
    min_distance, closest_pair
        Over *all* checked pairs this tick (``inf`` and ``-1`` without pairs).
    below_safety
        Number of pairs closer than the safety distance this tick.
    """

    A: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    pairs: NDArray[np.intp]
    distance: NDArray[np.float64]
    normal: NDArray[np.float64]
    witness_a: NDArray[np.float64]
    witness_b: NDArray[np.float64]
    count: int = 0
    min_distance: float = float("inf")
    closest_pair: int = -1
    below_safety: int = 0
    all_distances: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))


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
        rows = n_pairs if max_rows is None else max_rows
        nv = robot.nv
        self.rows = CollisionRows(
            np.zeros((rows, nv)),
            np.full(rows, -np.inf),
            np.full(rows, np.inf),
            np.zeros(rows, dtype=np.intp),
            np.zeros(rows),
            np.zeros((rows, 3)),
            np.zeros((rows, 3)),
            np.zeros((rows, 3)),
            all_distances=np.full(n_pairs, np.inf),
        )
        masks = _column_masks(self.model)
        self._mask_a = masks[[p.joint_a for p in collision.pairs]]
        self._mask_b = masks[[p.joint_b for p in collision.pairs]]
        # per-pair witness points and normals of every pair (filled each tick)
        self._pa = np.zeros((n_pairs, 3))
        self._pb = np.zeros((n_pairs, 3))
        self._n = np.zeros((n_pairs, 3))
        self._gap = np.zeros(rows)
        self._bound = np.zeros(rows)

    def update_distances(self, q: NDArray[np.float64]) -> None:
        """Forward kinematics, joint Jacobians and every pair's distance at ``q`` (coal)."""
        model, data, gmodel, gdata = self.model, self.data, self.geometry, self.geometry_data
        pin.computeJointJacobians(model, data, q)
        pin.updateGeometryPlacements(model, data, gmodel, gdata)
        distances = self.rows.all_distances
        for k in range(len(self.collision.pairs)):
            result = pin.computeDistance(gmodel, gdata, k)
            d = float(result.min_distance)
            distances[k] = d
            self._pa[k] = result.getNearestPoint1()
            self._pb[k] = result.getNearestPoint2()
            # coal's normal points from a to b, also when touching or penetrating
            self._n[k] = result.normal
        np.negative(self._n, out=self._n)

    def compute_rows(
        self, q: NDArray[np.float64], qdot_prev: NDArray[np.float64], dt: float
    ) -> CollisionRows:
        """This tick's rows ``-u(d) <= n^T (J_a - J_b) qdot`` for the pairs within ``d_i``.

        ``qdot_prev`` is unused (the bound depends on the distance only; the signature is the
        limits' one). The returned object is the same every tick, filled in place.
        """
        del qdot_prev
        self.update_distances(q)
        rows = self.rows
        distances = rows.all_distances
        n_pairs = len(distances)
        rows.below_safety = int(np.count_nonzero(distances < self.safety_distance))
        rows.closest_pair = int(np.argmin(distances)) if n_pairs else -1
        rows.min_distance = float(distances[rows.closest_pair]) if n_pairs else float("inf")
        near = np.flatnonzero(distances < self.influence_distance)
        if len(near) > len(rows.lower):
            near = near[np.argsort(distances[near])[: len(rows.lower)]]
        m = len(near)
        rows.count = m
        rows.pairs[:m] = near
        rows.distance[:m] = distances[near]
        rows.normal[:m] = self._n[near]
        rows.witness_a[:m] = self._pa[near]
        rows.witness_b[:m] = self._pb[near]
        self._fill_rows(near, m, dt)
        rows.A[m:] = 0.0
        rows.lower[m:] = -np.inf
        return rows

    def _fill_rows(self, near: NDArray[np.intp], m: int, dt: float) -> None:
        """``A = n^T (J_a(p_a) - J_b(p_b))`` and the damper bounds of the ``m`` active rows."""
        rows = self.rows
        if m == 0:
            return
        J = self.data.J  # world frame: a point p on the body moves at v + w x p
        Jv, Jw = J[:3], J[3:]
        n = rows.normal[:m]
        A = rows.A[:m]
        row_a = (n @ Jv + np.cross(rows.witness_a[:m], n) @ Jw) * self._mask_a[near]
        row_b = (n @ Jv + np.cross(rows.witness_b[:m], n) @ Jw) * self._mask_b[near]
        np.subtract(row_a, row_b, out=A)
        gap = self._gap[:m]
        np.subtract(rows.distance[:m], self.safety_distance, out=gap)
        np.maximum(gap, 0.0, out=gap)
        deceleration = self.braking_fraction * (np.abs(A) @ self.acceleration_limit)
        bound = self._bound[:m]
        with np.errstate(divide="ignore", invalid="ignore"):
            np.divide(
                self.damper_gain * gap, self.influence_distance - rows.distance[:m], out=bound
            )
            np.minimum(bound, braking_speed(gap, deceleration, dt), out=bound)
        np.negative(bound, out=rows.lower[:m])
        rows.upper[:m] = np.inf


def scale_into(
    qdot: NDArray[np.float64], A: NDArray[np.float64], b: NDArray[np.float64]
) -> float:
    """Scale ``qdot`` in place by the largest ``s`` in [0, 1] with ``A (s qdot) <= b``; return ``s``.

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
