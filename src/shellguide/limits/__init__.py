"""Hard joint limits as box bounds on the commanded joint velocity.

Each limit turns the state into a box ``lower <= qdot <= upper``:

* :class:`AccelerationLimit`: ``|qdot - qdot_prev| <= a_max dt`` (Table 2);
* :class:`VelocityLimit`: ``|qdot| <= v_max`` (Table 2);
* :class:`PositionLimit`: ``q + qdot dt`` stays inside ``[q_min, q_max]`` and, after the
  tick, the distance left covers the continuous stopping distance ``qdot^2 / (2 a_max)``, so
  the joint can brake before the limit whatever the later ticks' dt (and symmetrically).

:class:`LimitSet` intersects them **in priority order** (acceleration, then velocity, then
position). The acceleration box always contains a command the drive can execute; where a later
box does not meet the current one (a previous command faster than today's velocity limit, a
joint already beyond a position limit), the command goes to the nearest point of the current
box, i.e. it decelerates as fast as the acceleration limit allows, and the joint is flagged.
"""

from shellguide.limits.intersection import CONFLICT_TOLERANCE, LimitSet
from shellguide.limits.limit import AccelerationLimit, Limit, VelocityLimit
from shellguide.limits.position import PositionLimit

__all__ = [
    "CONFLICT_TOLERANCE",
    "AccelerationLimit",
    "Limit",
    "LimitSet",
    "PositionLimit",
    "VelocityLimit",
]
