"""Shared robots, hypothesis strategies and the command checks of the safety tests.

Every property test states its own ``max_examples`` (:func:`examples`: a CI count and a
long-run count); all use :data:`SAFETY`, the hypothesis profile chosen by the environment
variable ``SHELLGUIDE_HYPOTHESIS`` (docs/safety.md, "Running the tests"):

* ``ci`` (default): derandomized, no example database, no deadline: CI sees the same examples
  on every run;
* ``explore``: random examples, a new set each run, with hypothesis's example database in
  ``.hypothesis/`` (a failure found once is replayed first next time).

``SHELLGUIDE_LONG=1`` (``make test-long``) runs every property test at its long-run count.
"""

from __future__ import annotations

import copy
import functools
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.database import DirectoryBasedExampleDatabase
from numpy.typing import NDArray

import shellguide as sg
from shellguide.control import StepResult
from shellguide.model.robot_file import load_yaml
from shellguide.solvers.qp import available_backends

ROOT = Path(__file__).resolve().parents[2]
PAPER_FILE = ROOT / "configs" / "robot_5dof.yaml"
IIWA_FILE = ROOT / "tests" / "data" / "robot_iiwa7.yaml"
ROBOT_FILES = {"paper": PAPER_FILE, "iiwa": IIWA_FILE}

_HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large]
settings.register_profile(
    "ci", derandomize=True, deadline=None, database=None, suppress_health_check=_HEALTH
)
settings.register_profile(
    "explore",
    derandomize=False,
    deadline=None,
    database=DirectoryBasedExampleDatabase(str(ROOT / ".hypothesis" / "examples")),
    suppress_health_check=_HEALTH,
)
#: The profile in use: ``SHELLGUIDE_HYPOTHESIS`` (``ci`` or ``explore``).
PROFILE = os.environ.get("SHELLGUIDE_HYPOTHESIS", "ci")
if PROFILE not in ("ci", "explore"):
    raise ValueError(f"SHELLGUIDE_HYPOTHESIS must be 'ci' or 'explore', got {PROFILE!r}")

#: The safety tests' hypothesis settings (the profile); tests add ``max_examples``.
SAFETY = settings.get_profile(PROFILE)

#: Whether the long-run counts apply (``SHELLGUIDE_LONG=1``, ``make test-long``).
LONG = os.environ.get("SHELLGUIDE_LONG", "") == "1"


def examples(ci: int, long: int) -> int:
    """``max_examples``: ``ci`` in ``make test``, ``long`` under ``SHELLGUIDE_LONG=1``."""
    return long if LONG else ci


#: Tolerance of every bound check (rad/s).
TOL = 1e-9

#: Every QP back-end the brief names that is installed here, and every solver label.
QP_BACKENDS = tuple(b for b in ("daqp", "proxqp", "osqp", "quadprog") if b in available_backends())
SOLVER_CASES: tuple[tuple[str, str], ...] = tuple(
    [("qp", b) for b in QP_BACKENDS] + [(s, "daqp") for s in sg.SOLVERS if s != "qp"]
)
SOLVER_IDS = [f"qp-{b}" if s == "qp" else s for s, b in SOLVER_CASES]

Array = NDArray[np.float64]


# ---------------------------------------------------------------- robots
@functools.cache
def base_config(kind: str) -> dict[str, Any]:
    """The shipped configuration of ``kind`` (``"paper"`` or ``"iiwa"``) as a raw dict."""
    data = load_yaml(ROBOT_FILES[kind])
    assert isinstance(data, dict)
    return data


@functools.lru_cache(maxsize=64)
def robot_variant(
    kind: str,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
    position_limits: tuple[tuple[float, float], ...] | None = None,
) -> sg.Robot:
    """A shipped robot with its limits changed through :func:`robot_from_config`.

    ``velocity_scale`` and ``acceleration_scale`` multiply every joint's limit;
    ``position_limits`` (one ``(lower, upper)`` per joint) replaces the position limits.
    """
    base = sg.load_robot(ROBOT_FILES[kind])
    data = copy.deepcopy(base_config(kind))
    joints = []
    for k, name in enumerate(base.joint_names):
        entry: dict[str, Any] = {
            "name": name,
            "velocity_limit": float(base.velocity_limit[k] * velocity_scale),
            "acceleration_limit": float(base.acceleration_limit[k] * acceleration_scale),
        }
        if position_limits is not None:
            entry["position_limit"] = list(position_limits[k])
        elif base.position_lower is not None and base.position_upper is not None:
            entry["position_limit"] = [float(base.position_lower[k]), float(base.position_upper[k])]
        joints.append(entry)
    data["joints"] = joints
    return sg.robot_from_config(data, file=ROBOT_FILES[kind])


def position_limits_of(robot: sg.Robot) -> tuple[Array, Array]:
    """Position bounds with ``-inf``/``inf`` where a joint has none."""
    if robot.position_lower is None or robot.position_upper is None:
        return np.full(robot.nq, -np.inf), np.full(robot.nq, np.inf)
    return robot.position_lower, robot.position_upper


# ---------------------------------------------------------------- strategies
finite_small = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def robots(draw: st.DrawFn) -> sg.Robot:
    """A shipped robot, as is or with scaled limits and (for the 5-DOF one) position limits."""
    kind = draw(st.sampled_from(["paper", "iiwa"]))
    if not draw(st.booleans()):
        return robot_variant(kind)
    vs = draw(st.sampled_from([0.05, 0.3, 1.0, 2.0]))
    acc = draw(st.sampled_from([0.1, 1.0, 5.0]))
    limits = None
    if kind == "paper" and draw(st.booleans()):
        # Position limits that leave the paper's singular poses inside or just outside.
        width = draw(st.sampled_from([0.2, 1.0, 2.0, 3.0]))
        centre = draw(st.sampled_from([0.0, 0.5, -1.0]))
        limits = tuple((centre - width, centre + width) for _ in range(5))
    return robot_variant(kind, vs, acc, limits)


def singular_configurations(nq: int) -> list[Array]:
    """Exactly singular poses: q = 0 and the paper's pi/2-style poses (link-3 singular)."""
    out = [np.zeros(nq)]
    for j in range(min(nq, 4)):
        for sign in (1.0, -1.0):
            q = np.zeros(nq)
            q[j] = sign * math.pi / 2
            out.append(q)
    q = np.zeros(nq)
    q[1] = math.pi / 2
    q[3] = -math.pi / 2
    out.append(q)
    q = np.zeros(nq)
    q[1:3] = math.pi
    out.append(q)
    return out


@st.composite
def configurations(draw: st.DrawFn, robot: sg.Robot) -> Array:
    """Random or exactly singular configurations, inside or beyond the position limits."""
    nq = robot.nq
    choice = draw(st.sampled_from(["singular", "uniform", "near_limit"]))
    if choice == "singular":
        return draw(st.sampled_from(singular_configurations(nq))).copy()
    if choice == "uniform":
        vals = draw(st.lists(st.floats(-math.pi, math.pi), min_size=nq, max_size=nq))
        return np.array(vals)
    lo, hi = position_limits_of(robot)
    q = np.zeros(nq)
    for j in range(nq):
        offset = draw(st.sampled_from([0.0, 1e-6, 1e-3, 0.05, -1e-4, -0.02]))
        if np.isfinite(hi[j]) and draw(st.booleans()):
            q[j] = hi[j] - offset
        elif np.isfinite(lo[j]):
            q[j] = lo[j] + offset
        else:
            q[j] = draw(st.floats(-math.pi, math.pi))
    return q


@st.composite
def reading_values(draw: st.DrawFn, shell: sg.Shell) -> Any:
    """One shell's reading: absent (``None``), in range, beyond range, or non-finite."""
    n = shell.n_dofs
    kind = draw(st.sampled_from(["none", "in_range", "in_range", "beyond", "non_finite", "huge"]))
    if kind == "none":
        return None
    scale = np.where(
        np.isin(np.arange(n), shell.translation_index),
        shell.range_translation,
        shell.range_rotation,
    )
    r = np.array(draw(st.lists(finite_small, min_size=n, max_size=n))) * scale
    if kind == "beyond":
        r = r * draw(st.sampled_from([1.5, 10.0, 1e3]))
    elif kind == "huge":
        r = r * 1e300
    elif kind == "non_finite":
        r[draw(st.integers(0, n - 1))] = draw(non_finite)
    return r


@st.composite
def readings_for(draw: st.DrawFn, robot: sg.Robot) -> dict[str, Any]:
    """Readings for some of the robot's shells (a shell may be left out)."""
    out: dict[str, Any] = {}
    for name, shell in robot.shells.items():
        if draw(st.integers(0, 5)) == 0:
            continue  # left out entirely
        out[name] = draw(reading_values(shell))
    return out


@st.composite
def previous_commands(draw: st.DrawFn, robot: sg.Robot) -> Array:
    """A previous command inside today's velocity limits (at rest, random, or at a bound)."""
    v = robot.velocity_limit
    kind = draw(st.sampled_from(["rest", "random", "bound"]))
    if kind == "rest":
        return np.zeros(robot.nv)
    fr = np.array(draw(st.lists(finite_small, min_size=robot.nv, max_size=robot.nv)))
    if kind == "bound":
        fr = np.sign(fr) + (fr == 0)
    return np.asarray(fr * v, dtype=np.float64)


dts = st.sampled_from([1e-4, 5e-4, 1e-3, 2e-3, 4e-3, 0.01, 0.02]) | st.floats(1e-4, 0.05)


# ---------------------------------------------------------------- checks
def make_controller(robot: sg.Robot, solver: str, backend: str, **kw: Any) -> sg.Controller:
    """A controller for ``(solver, backend)`` (the back-end only matters for the QP)."""
    if solver == "qp":
        return sg.Controller(robot, solver="qp", backend=backend, **kw)
    return sg.Controller(robot, solver=solver, **kw)


def assert_command_safe(
    robot: sg.Robot,
    out: StepResult,
    qdot_prev: Array,
    dt: float,
    q: Array | None = None,
) -> None:
    """The hard guarantees of one tick.

    * ``qdot`` is finite, of shape (nv,);
    * ``|qdot - qdot_prev| <= a_max dt`` always (the acceleration box has priority);
    * ``|qdot| <= v_max`` where that box is reachable from ``qdot_prev``; elsewhere the joint
      is flagged ``velocity_unreachable`` and decelerates at exactly ``a_max``;
    * with position limits and ``q`` inside them: ``q + qdot dt`` stays inside, unless the
      joint is flagged ``position_unreachable`` (then it brakes at ``a_max``).
    """
    qdot = out.qdot
    info = out.info
    assert qdot.shape == (robot.nv,)
    assert np.all(np.isfinite(qdot)), qdot
    a_step = robot.acceleration_limit * dt
    v = robot.velocity_limit
    acc_lo, acc_hi = qdot_prev - a_step, qdot_prev + a_step
    slack = TOL + 1e-12 * np.abs(qdot_prev)
    assert np.all(qdot >= acc_lo - slack), (qdot, qdot_prev, a_step, info)
    assert np.all(qdot <= acc_hi + slack), (qdot, qdot_prev, a_step, info)
    flags = set(info.flags)
    for j, name in enumerate(robot.joint_names):
        reachable = acc_hi[j] >= -v[j] and acc_lo[j] <= v[j]
        if reachable:
            assert abs(qdot[j]) <= v[j] + TOL, (j, qdot, v, info)
            assert f"velocity_unreachable:{name}" not in flags
        else:
            assert f"velocity_unreachable:{name}" in flags, (j, info)
            nearest = acc_lo[j] if acc_lo[j] > v[j] else acc_hi[j]
            assert abs(qdot[j] - nearest) <= slack[j], (j, qdot, nearest)
    if q is None or robot.position_lower is None or not np.all(np.isfinite(q)):
        return
    lo, hi = position_limits_of(robot)
    for j, name in enumerate(robot.joint_names):
        if f"position_unreachable:{name}" in flags or f"velocity_unreachable:{name}" in flags:
            continue
        if lo[j] <= q[j] <= hi[j]:
            q_next = q[j] + qdot[j] * dt
            assert lo[j] - TOL <= q_next <= hi[j] + TOL, (j, q[j], qdot[j], dt, lo[j], hi[j], info)


def rest_command(robot: sg.Robot, qdot_prev: Array, dt: float) -> Array:
    """Where a tick with no demand must go: the point nearest zero of the acceleration box
    (intersected with the velocity box where reachable), i.e. braking at ``a_max``."""
    a_step = robot.acceleration_limit * dt
    return np.asarray(np.clip(0.0, qdot_prev - a_step, qdot_prev + a_step), dtype=np.float64)


def readings_all(robot: sg.Robot, value: Any) -> Mapping[str, Any]:
    """The same reading for every shell."""
    return {name: value for name in robot.shells}
