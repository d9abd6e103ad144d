"""The input gate: argument checks, reading sanitising, the clock and stale input.

Everything a tick receives passes here first. Programming errors (wrong shapes, unknown shells,
non-numeric values, a bad ``dt`` or clock) raise ``ValueError`` and leave the clock unchanged;
problems of the data itself (non-finite or out-of-range readings, stale readings, no fresh
input at all, a non-finite ``q``) are handled and reported as
:class:`~shellguide.core.diagnostics.Flag` values.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from shellguide.core.diagnostics import Flag
from shellguide.core.errors import UnknownShellError, check_shell, short_repr
from shellguide.core.numbers import real_float

if TYPE_CHECKING:
    from shellguide.model.robot import Robot
    from shellguide.model.shells import Shell
    from shellguide.tasks import TickContext

__all__ = ["FUTURE_TOLERANCE", "InputGate", "real_array"]

Array = NDArray[np.float64]

_READING_FLAGS = (
    "no_reading",
    "reading_nonfinite",
    "reading_stale",
    "reading_future",
    "reading_clamped",
)

#: How far (s) a stamp may be ahead of the controller's clock and still count (as taken now).
#: A stamp further ahead (a sensor clock ahead, nanoseconds for seconds, a clock that restarted
#: at ``reset()``) is flagged ``reading_future`` and the reading makes no demand.
FUTURE_TOLERANCE = 1e-3
#: Without ``input_timeout``, a stamped reading older than this (s) is still flagged
#: ``reading_stale`` and makes no demand (a stamp is checked whenever one is given).
STALE_TOLERANCE = 0.1
INPUT_TIMEOUT = Flag("input_timeout")
_F64 = np.dtype(np.float64)
Q_NONFINITE = Flag("q_nonfinite")


class InputGate:
    """Checks and cleans one tick's inputs into a :class:`~shellguide.tasks.TickContext`.

    Parameters
    ----------
    robot
        The robot (its shells define the valid readings).
    input_timeout
        ``ControllerConfig.input_timeout``.

    Attributes
    ----------
    clock
        The controller's time (s): advanced by ``dt``, or set from ``now``.
    last_fresh
        Per shell, the stamp of its last fresh reading (for the input timeout).
    """

    def __init__(self, robot: Robot, input_timeout: float | None) -> None:
        self.robot = robot
        self.timeout = input_timeout
        self.shells = robot.shells
        self.clock = 0.0
        self.last_fresh: dict[str, float] = {}
        self._q_shape = (robot.nq,)
        self._inputs = [
            (
                name,
                shell,
                (shell.n_dofs,),
                tuple(shell.translation_index.tolist()),
                tuple(shell.rotation_index.tolist()),
                {kind: Flag(kind, name) for kind in _READING_FLAGS},
                _picker(shell.translation_index.tolist()),
            )
            for name, shell in robot.shells.items()
        ]

    def reset(self) -> None:
        """Clock to zero, no reading seen yet."""
        self.clock = 0.0
        self.last_fresh.clear()

    def admit(
        self,
        q: ArrayLike,
        readings: Mapping[str, ArrayLike | None] | None,
        dt: float,
        now: float | None,
        stamps: Mapping[str, float] | None,
        ctx: TickContext,
        flags: list[Flag],
    ) -> bool:
        """Check and clean the inputs into ``ctx`` (``q``, ``dt``, ``time``, ``readings``,
        ``input_timeout``) and ``flags``; whether ``q`` is finite. ``ctx.dt`` is ``dt`` as a
        Python float (a float32 or float16 ``dt`` would otherwise reach the limits).

        Raises
        ------
        ValueError
            On a programming error (see the module docstring); the clock is then unchanged.
        """
        q_arr, dt = self._check_q_dt(q, dt)
        now_value = None if now is None else self._check_now(now)
        stamp_values = None if stamps is None else self._check_stamps(stamps)
        previous = self.clock
        self.clock = self.clock + dt if now_value is None else now_value
        try:
            timed_out = self._sanitise(readings, stamp_values, ctx.readings, flags)
        except ValueError:
            self.clock = previous  # a rejected call is not a tick
            raise
        ctx.q, ctx.dt, ctx.time, ctx.input_timeout = q_arr, dt, self.clock, timed_out
        if timed_out:
            flags.append(INPUT_TIMEOUT)
        # The sum is finite exactly when every entry is (an inf or nan propagates); only an
        # overflow of finite entries needs the elementwise test.
        q_finite = math.isfinite(sum(q_arr.tolist())) or bool(np.all(np.isfinite(q_arr)))
        if not q_finite:
            flags.append(Q_NONFINITE)
        return q_finite

    def _check_q_dt(self, q: ArrayLike, dt: float) -> tuple[Array, float]:
        # A float64 array of the right shape and a float dt (the usual call) are used as
        # they are; anything else is converted and checked.
        nq = self.robot.nq
        if type(q) is np.ndarray and q.dtype is _F64 and q.shape == self._q_shape:
            q_arr: Array = q
        else:
            checked = real_array(q)
            if checked is None:
                raise ValueError(f"q must be an array of {nq} real numbers, got {short_repr(q)}")
            if checked.shape != (nq,):
                raise ValueError(f"q must have shape ({nq},), got shape {checked.shape}")
            q_arr = checked
        value = dt if type(dt) is float else real_float(dt)
        if value is None:
            raise ValueError(f"dt must be a number of seconds > 0, got {short_repr(dt)}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"dt must be a finite number of seconds > 0, got {short_repr(dt)}")
        return q_arr, value

    @staticmethod
    def _check_now(now: float | None) -> float | None:
        if now is None:
            return None
        value = real_float(now)
        if value is None or not math.isfinite(value):
            raise ValueError(
                f"now must be a finite number of seconds or None, got {short_repr(now)}"
            )
        return value

    def _check_stamps(self, stamps: Mapping[str, float]) -> dict[str, float]:
        if not isinstance(stamps, Mapping):
            raise ValueError(
                f"stamps must be a mapping of shell name to time (s), got {type(stamps).__name__}"
            )
        out: dict[str, float] = {}
        for name, stamp in stamps.items():
            check_shell(name, self.shells, "stamps")
            value = real_float(stamp)
            if value is None:
                raise ValueError(
                    f"stamps[{name!r}] must be a time in seconds (a float), got {short_repr(stamp)}"
                )
            out[name] = value  # a non-finite stamp makes the reading stale
        return out

    def _check_readings(
        self, readings: Mapping[str, ArrayLike | None] | None
    ) -> Mapping[str, ArrayLike | None]:
        """``readings`` (``None``: no reading), checked to be a mapping of known shells."""
        if readings is None:
            readings = {}
        if type(readings) is not dict and not isinstance(readings, Mapping):  # (dict: fast)
            raise ValueError(
                "readings must be a mapping of shell name to reading, "
                f"got {type(readings).__name__}"
            )
        shells = self.shells
        for name in readings:
            if name not in shells:
                raise UnknownShellError(name, shells, "readings")
        return readings

    def _sanitise(
        self,
        readings: Mapping[str, ArrayLike | None] | None,
        stamps: Mapping[str, float] | None,
        store: dict[str, list[float] | None],
        flags: list[Flag],
    ) -> bool:
        """Fill ``store`` with the usable readings (Python floats, clamped to the shell's
        range) or ``None``; whether the input timed out altogether."""
        readings = self._check_readings(readings)
        timeout, clock = self.timeout, self.clock
        fresh: dict[str, float] = {}  # committed only once every reading has been accepted
        for name, shell, shape, t_index, r_index, texts, t_pick in self._inputs:
            value = readings.get(name)
            if value is None:
                store[name] = None
                flags.append(texts["no_reading"])
                continue
            r: Array | None = None
            if type(value) is np.ndarray and value.dtype is _F64 and value.shape == shape:
                values = value.tolist()  # the usual float64 array: read, not copied
            else:
                r = _reading_array(name, shell, shape, value)
                # Python floats: a reading has a handful of entries, where NumPy calls cost more.
                values = r.tolist()
            if not all(map(math.isfinite, values)):
                store[name] = None
                flags.append(texts["reading_nonfinite"])
                continue
            if timeout is not None or (stamps is not None and name in stamps):
                stamp = clock if stamps is None or name not in stamps else stamps[name]
                stale_after = STALE_TOLERANCE if timeout is None else timeout
                if not math.isfinite(stamp) or clock - stamp > stale_after:
                    store[name] = None
                    flags.append(texts["reading_stale"])
                    continue
                if stamp > clock + FUTURE_TOLERANCE:
                    store[name] = None
                    flags.append(texts["reading_future"])
                    continue
                fresh[name] = min(stamp, clock)  # never fresher than now
            clamped = False
            if t_index:
                # math.hypot: no overflow for readings near 1e300
                norm = math.hypot(*t_pick(values))
                if norm > shell.range_translation:
                    if r is None:  # a float64 array read as it is: clamp a copy
                        r = np.array(values, dtype=np.float64)
                    ti = shell.translation_index
                    r[ti] = r[ti] * (shell.range_translation / norm)
                    clamped = True
            if r_index:
                limit = shell.range_rotation
                for i in r_index:
                    if abs(values[i]) > limit:
                        if r is None:
                            r = np.array(values, dtype=np.float64)
                        ri = shell.rotation_index
                        r[ri] = np.clip(r[ri], -limit, limit)
                        clamped = True
                        break
            if clamped:
                assert r is not None
                flags.append(texts["reading_clamped"])
                values = r.tolist()
            store[name] = values
        last_fresh = self.last_fresh
        last_fresh.update(fresh)
        if timeout is not None and all(v is None for v in store.values()):
            # A clock set back (``now`` decreasing) leaves stamps ahead of it: they do not
            # count, or the timeout would wait for the clock to catch up with them.
            newest = max((t for t in last_fresh.values() if t <= clock), default=-math.inf)
            return clock - newest > timeout
        return False


def _reading_array(name: str, shell: Shell, shape: tuple[int], value: object) -> Array:
    """A reading that is not the usual float64 array, as a float64 copy, checked to be real
    numbers of the shell's shape (the slow path of ``InputGate._sanitise``).

    Raises
    ------
    ValueError
        Naming ``readings[name]``, the shell's DOFs and what was given.
    """
    r = real_array(value, copy=True)
    if r is None:
        raise ValueError(
            f"readings[{name!r}] must be {shell.n_dofs} numbers {list(shell.dofs)} "
            f"(real: no booleans, strings or complex), got {short_repr(value)}"
        )
    if r.shape != shape:
        raise ValueError(
            f"readings[{name!r}] must have shape ({shell.n_dofs},) for DOFs "
            f"{list(shell.dofs)}, got shape {r.shape}"
        )
    return r


def _picker(index: list[int]) -> Callable[[list[float]], tuple[float, ...]]:
    """``values -> tuple(values[i] for i in index)`` as one C call (``operator.itemgetter``)."""
    if len(index) <= 1:  # (itemgetter needs an index and returns a bare value for one)
        return lambda values: tuple(values[i] for i in index)
    return operator.itemgetter(*index)  # type: ignore[return-value]


_BOOLEANS = (bool, np.bool_)


def real_array(value: object, copy: bool = False) -> Array | None:
    """``value`` as a float64 array if it holds only real numbers, else ``None``.

    Strings, complex numbers, objects and **any** boolean element are refused (NumPy turns
    ``[0, True, 0]`` into the integers ``[0, 1, 0]``: a boolean in a list would read as 1 m
    or 1 rad); so are integers too large for a float (an object array).
    """
    if isinstance(value, (list, tuple)):
        for v in value:
            if isinstance(v, _BOOLEANS):
                return None
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        return None
    if arr.dtype.kind not in "iuf":
        return None
    return np.array(arr, dtype=np.float64) if copy else arr.astype(np.float64, copy=False)
