"""Controller tick benchmark: ``python -m benchmarks.tick`` (``make bench``).

Measures, in one process, interleaved tick by tick, after a warm-up (docs/performance.md):

1. ``Controller.step`` with the QP on every installed back-end (velocity and acceleration
   limits, both shells of the paper's robot active, Table 3 trajectory 2, on which the limits
   saturate part of the time: the share is reported);
2. ``Controller.step`` with closed-form damped least squares (``dls``);
3. the same problem by ``mink.solve_ik`` (MJCF exported from the same config) and
   ``pink.solve_ik`` (same Pinocchio model), and a bare Pinocchio + NumPy DLS tick;
4. closed-loop simulation throughput over the three Table 3 trajectories;
5. scaling with the number of joints (5, 7, 12, 24) and of shells (1 to 6).

It also checks every back-end's QP answer against an exact active-set solution (quadprog)
of the same QP, and mink's and pink's against shellguide's QP with their (velocity-only) box.
Results: a table on stdout, everything in a JSON file (``--json``).
"""

from __future__ import annotations

import argparse
import gc
import importlib.metadata
import json
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import shellguide as sg
from benchmarks.baselines import (
    BareDlsTick,
    MinkTick,
    PinkTick,
    exact_box_qp,
    exact_box_qp_daqp,
    within_range,
)
from benchmarks.scenarios import PAPER_ROBOT, Q0, TABLE3, Recording, chain_config, record
from shellguide.solvers.backends import (
    QPBackend,
    QpsolversBackend,
    available_backends,
    make_backend,
)

Array = NDArray[np.float64]

#: QP back-ends benchmarked when installed, the default first.
QP_BACKENDS = ("daqp", "proxqp", "osqp", "quadprog")
DEFAULT_BACKEND = sg.ControllerConfig().backend


@dataclass
class Case:
    """A timed tick: ``step(k)`` runs tick ``k`` of the recording; ``reset()`` starts over."""

    label: str
    step: Callable[[int], object]
    reset: Callable[[], None]
    times_ns: list[int] = field(default_factory=list)

    def stats(self) -> dict[str, float]:
        """Median, p90, p99, min and mean in microseconds."""
        t = np.asarray(self.times_ns, dtype=np.float64) / 1e3
        return {
            "median_us": float(np.median(t)),
            "p90_us": float(np.percentile(t, 90)),
            "p99_us": float(np.percentile(t, 99)),
            "min_us": float(t.min()),
            "mean_us": float(t.mean()),
            "n": int(t.size),
        }


def controller_case(label: str, robot: sg.Robot, rec: Recording, **config: Any) -> Case:
    """A case running ``Controller.step`` on the recording."""
    ctrl = sg.Controller(robot, **config)
    q, readings, dt = rec.q, rec.readings, rec.dt

    def step(k: int) -> object:
        return ctrl.step(q[k], readings[k], dt)

    return Case(label, step, ctrl.reset)


def library_case(tick: MinkTick | PinkTick | BareDlsTick, rec: Recording) -> Case:
    """A case running another library's tick on the recording."""
    q, readings, dt = rec.q, rec.readings, rec.dt

    def step(k: int) -> object:
        return tick.step(q[k], readings[k], dt)

    reset = tick.reset if isinstance(tick, BareDlsTick) else (lambda: None)
    return Case(tick.label, step, reset)


def run_interleaved(cases: Sequence[Case], n: int, warmup: int) -> None:
    """Warm up every case on the first ``warmup`` ticks, then time ticks ``0..n-1``.

    Each tick runs every case once, in an order rotated by one per tick, so that slow drifts
    of the machine (other load, frequency scaling) hit every case alike.
    """
    perf = time.perf_counter_ns
    for case in cases:
        for k in range(warmup):
            case.step(k)
        case.reset()
        case.times_ns.clear()
    m = len(cases)
    for k in range(n):
        for i in range(m):
            case = cases[(i + k) % m]
            t0 = perf()
            case.step(k)
            case.times_ns.append(perf() - t0)


def summarise(cases: Sequence[Case], baseline: str, reference: str | None) -> list[dict[str, Any]]:
    """Per-case statistics with ratios of medians to ``baseline`` (and ``reference``)."""
    by_label = {c.label: c.stats() for c in cases}
    rows = []
    for c in cases:
        s = dict(by_label[c.label])
        s["label"] = c.label
        s["vs_" + baseline] = s["median_us"] / by_label[baseline]["median_us"]
        if reference is not None and reference in by_label:
            s["vs_" + reference] = s["median_us"] / by_label[reference]["median_us"]
        s["p99_over_median"] = s["p99_us"] / s["median_us"]
        rows.append(s)
    return rows


def print_table(title: str, rows: Sequence[dict[str, Any]], extra: Sequence[str] = ()) -> None:
    """A fixed-width table of the summary rows."""
    ratio_keys = [k for k in rows[0] if k.startswith("vs_")]
    head = f"{'case':34s} {'median':>8s} {'p90':>8s} {'p99':>8s} {'p99/med':>7s}"
    head += "".join(f" {k:>12s}" for k in ratio_keys) + "".join(f" {k:>10s}" for k in extra)
    print(f"\n## {title}  (microseconds per tick)")
    print(head)
    print("-" * len(head))
    for r in rows:
        line = (
            f"{r['label']:34s} {r['median_us']:8.1f} {r['p90_us']:8.1f} {r['p99_us']:8.1f}"
            f" {r['p99_over_median']:7.2f}"
        )
        line += "".join(f" {r.get(k, float('nan')):12.2f}" for k in ratio_keys)
        for k in extra:
            v = r.get(k)
            line += f" {v:10.3g}" if isinstance(v, float) else f" {v!s:>10s}"
        print(line)


# ---------------------------------------------------------------- accuracy
def qp_accuracy(
    robot: sg.Robot, rec: Recording, backend: str | None, qpsolvers_defaults: bool = False
) -> dict[str, Any]:
    """Replay ``rec`` with one back-end and compare each tick with an exact solution.

    The reference solves the tick's own QP (``H``, ``g`` and box of that controller's tick) by
    quadprog (by a cold daqp solve for the quadprog back-end itself). ``qpsolvers_defaults``
    runs the back-end through qpsolvers with the solver's own default tolerances, to show what
    shellguide's settings buy.
    """
    name = backend or DEFAULT_BACKEND
    chosen: str | QPBackend = name
    if qpsolvers_defaults:
        generic = QpsolversBackend(name)
        generic.settings = {}
        chosen = generic
    ctrl = sg.Controller(robot, backend=chosen)
    assert ctrl.qp is not None
    # The back-end's own answer (before the controller's bound check, fallback and clip), from
    # a second instance fed the same QPs (qpsolvers' calls keep no state: one instance).
    raw_backend = generic if qpsolvers_defaults else make_backend(name, robot.nv)
    reference = exact_box_qp_daqp if name == "quadprog" else exact_box_qp
    worst = worst_saturated = worst_raw = 0.0
    saturated = fallbacks = 0
    for q, readings in zip(rec.q, rec.readings, strict=True):
        out = ctrl.step(q, readings, rec.dt)
        if out.info.solver == "rest":
            continue
        H, g = ctrl.qp.H, ctrl.qp.g
        lower, upper = ctrl.limits.lower, ctrl.limits.upper
        x = reference(H, g, lower, upper)
        err = float(np.max(np.abs(out.qdot - x)))
        worst = max(worst, err)
        if out.info.active_limits:
            saturated += 1
            worst_saturated = max(worst_saturated, err)
        fallbacks += out.info.fallback
        raw = raw_backend.solve(H, g, lower, upper, out.qdot).x
        if raw is not None:
            worst_raw = max(worst_raw, float(np.max(np.abs(raw - x))))
    return {
        "backend": name,
        "settings": "solver defaults via qpsolvers" if qpsolvers_defaults else "shellguide",
        "worst_error_rad_s": worst,
        "worst_error_saturated_rad_s": worst_saturated,
        "worst_backend_answer_error_rad_s": worst_raw,
        "saturated_share": saturated / len(rec),
        "fallbacks": fallbacks,
    }


def library_agreement(robot: sg.Robot, rec: Recording) -> dict[str, float]:
    """Worst difference of mink's and pink's velocities from shellguide's least-squares QP
    (the objective they can express) with their box."""
    ctrl = sg.Controller(robot, objective="least_squares")
    assert ctrl.qp is not None
    ticks = {"mink": MinkTick(robot), "pink": PinkTick(robot)}
    worst = dict.fromkeys(ticks, 0.0)
    violation = dict.fromkeys(ticks, 0.0)
    v = robot.velocity_limit
    for q, readings in zip(rec.q, rec.readings, strict=True):
        ctrl.step(q, readings, rec.dt)  # builds H and g for these inputs
        x = exact_box_qp(ctrl.qp.H, ctrl.qp.g, -v, v)
        for name, tick in ticks.items():
            y = tick.step(q, readings, rec.dt)
            worst[name] = max(worst[name], float(np.max(np.abs(y - x))))
            violation[name] = max(violation[name], float(np.max(np.abs(y) - v)))
    out = {f"{k}_worst_difference_rad_s": val for k, val in worst.items()}
    out.update({f"{k}_worst_velocity_limit_excess_rad_s": val for k, val in violation.items()})
    return out


# ---------------------------------------------------------------- simulation throughput
def simulation_throughput() -> list[dict[str, Any]]:
    """Ticks per second of ``shellguide reproduce``'s simulation: every method of the three
    Table 3 scenarios (``scenarios/paper_trajectory{1,2,3}.yaml``) through
    :func:`shellguide.sim.runner.run_method` (eqs. 30-33 person model, ``Controller.step``,
    integration, per-tick metrics), without writing files."""
    from shellguide.scenario import load_scenario
    from shellguide.sim.runner import run_method

    root = Path(__file__).resolve().parent.parent / "scenarios"
    rows = []
    for k in (1, 2, 3):
        scenario = load_scenario(root / f"paper_trajectory{k}.yaml")
        dt = float(scenario.spec.dt)
        for method in scenario.methods:
            t0 = time.perf_counter()
            result = run_method(scenario, method)
            elapsed = time.perf_counter() - t0
            n = len(result.t)
            rows.append(
                {
                    "trajectory": f"trajectory{k}",
                    "solver": method,
                    "ticks": n,
                    "ticks_per_s": n / elapsed,
                    "realtime_factor": n * dt / elapsed,
                }
            )
    return rows


# ---------------------------------------------------------------- scaling
def scaling(
    n_ticks: int,
    warmup: int,
    joints: Sequence[int],
    shells: Sequence[int],
    shell_chain: int,
    with_mink: bool,
) -> list[dict[str, Any]]:
    """Tick time against the number of joints (2 shells) and of shells (on one chain)."""
    rows: list[dict[str, Any]] = []
    configs = [(n, 2, "joints") for n in joints] + [(shell_chain, s, "shells") for s in shells]
    for n_joints, n_shells, axis in configs:
        robot = sg.robot_from_config(chain_config(n_joints, n_shells))
        rec = record(robot, f"chain{n_joints}", *TABLE3["trajectory2"], n_ticks + warmup)
        cases = [
            controller_case(f"qp/{DEFAULT_BACKEND}", robot, rec),
            controller_case("dls", robot, rec, solver="dls"),
        ]
        if with_mink:
            cases.append(library_case(MinkTick(robot), rec))
        run_interleaved(cases, n_ticks, warmup)
        for s in summarise(cases, "dls", "mink.solve_ik" if with_mink else None):
            rows.append({"axis": axis, "joints": n_joints, "shells": n_shells, **s})
    return rows


# ---------------------------------------------------------------- environment
def environment() -> dict[str, Any]:
    """Versions, BLAS kernel in use (threadpoolctl) and the OpenBLAS variables."""
    import threadpoolctl

    def version(dist: str) -> str:
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"

    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "load_average": os.getloadavg(),
        "numpy": np.__version__,
        **{
            name: version(name)
            for name in (
                "pin",
                "daqp",
                "proxsuite",
                "osqp",
                "quadprog",
                "qpsolvers",
                "mink",
                "mujoco",
                "pin-pink",
            )
        },
        "blas": [
            {k: info.get(k) for k in ("internal_api", "version", "architecture", "num_threads")}
            for info in threadpoolctl.threadpool_info()
        ],
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "OPENBLAS_L2_SIZE": os.environ.get("OPENBLAS_L2_SIZE"),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; see ``--help``."""
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.tick",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--ticks", type=int, default=2000, help="timed ticks per case")
    parser.add_argument("--warmup", type=int, default=300, help="untimed ticks first")
    parser.add_argument("--scaling-ticks", type=int, default=600)
    parser.add_argument("--json", type=Path, default=Path("results/bench_tick.json"))
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="BLAS threads (a controller runs single-threaded; 0: leave as is)",
    )
    parser.add_argument("--skip", nargs="*", default=[], choices=["scaling", "sim", "accuracy"])
    parser.add_argument(
        "--realtime",
        type=int,
        default=0,
        metavar="PRIORITY",
        help="run under SCHED_FIFO at this priority (1-99), as a 1 kHz control "
        "loop would, so that other processes do not preempt a tick "
        "(needs the permission; 0: normal scheduling)",
    )
    parser.add_argument(
        "--no-gc",
        action="store_true",
        help="gc.freeze() and gc.disable() before timing, as a control loop may",
    )
    args = parser.parse_args(argv)
    if args.ticks < 10 or args.warmup < 1:
        parser.error("--ticks must be >= 10 and --warmup >= 1")

    import mink  # noqa: F401 - load every native library before limiting BLAS threads
    import pink  # noqa: F401
    import threadpoolctl

    limiter = threadpoolctl.threadpool_limits(args.threads) if args.threads > 0 else None
    env = environment()
    env["realtime_priority"] = 0
    if args.realtime:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.realtime))
            env["realtime_priority"] = args.realtime
        except (PermissionError, OSError) as exc:
            print(f"warning: SCHED_FIFO not available ({exc}); normal scheduling", file=sys.stderr)
    env["gc"] = "frozen and disabled" if args.no_gc else "enabled"
    print("# shellguide tick benchmark")
    print(json.dumps(env, indent=None, default=str))
    robot = sg.load_robot(PAPER_ROBOT)
    rec = record(robot, "trajectory2", *TABLE3["trajectory2"], args.ticks + args.warmup, q0=Q0)
    assert all(
        within_range(robot.shell(n), r)
        for rd in rec.readings
        for n, r in rd.items()
        if r is not None
    ), "recorded readings must be within the shells' range"
    backends = [b for b in QP_BACKENDS if b in available_backends()]
    cases = [controller_case(f"qp/{b}", robot, rec, backend=b) for b in backends]
    # The least-squares QP: the formulation before the direction-keeping default (issue 10).
    cases.append(
        controller_case(
            f"qp/{DEFAULT_BACKEND} least_squares", robot, rec, objective="least_squares"
        )
    )
    cases.append(controller_case("dls", robot, rec, solver="dls"))
    cases += [
        library_case(MinkTick(robot), rec),
        library_case(PinkTick(robot), rec),
        library_case(BareDlsTick(robot), rec),
    ]
    if args.no_gc:
        gc.collect()
        gc.freeze()
        gc.disable()
    run_interleaved(cases, args.ticks, args.warmup)
    tick_rows = summarise(cases, "dls", "mink.solve_ik")
    result: dict[str, Any] = {
        "environment": env,
        "ticks": args.ticks,
        "warmup": args.warmup,
        "trajectory": "trajectory2",
        "tick": tick_rows,
    }
    # The same cases one at a time (no other case between two ticks: warm caches), to show
    # what the interleaving costs each of them.
    solo_labels = (f"qp/{DEFAULT_BACKEND}", "dls", "mink.solve_ik", "pink.solve_ik")
    solo_cases = [c for c in cases if c.label in solo_labels]
    # SNS (issue 10's baseline) only alone: its ~1 ms LAPACK-heavy ticks, interleaved, shifted
    # every other case's median by up to 2x.
    solo_cases.append(controller_case("sns", robot, rec, solver="sns"))
    for case in solo_cases:
        run_interleaved([case], args.ticks, args.warmup)
    result["tick_solo"] = summarise(solo_cases, "dls", "mink.solve_ik")

    if "accuracy" not in args.skip:
        acc = [qp_accuracy(robot, rec, b) for b in backends]
        with warnings.catch_warnings():  # qpsolvers' dense-to-sparse notice for osqp
            warnings.simplefilter("ignore")
            acc += [
                qp_accuracy(robot, rec, b, qpsolvers_defaults=True)
                for b in ("proxqp", "osqp")
                if b in backends
            ]
        result["accuracy"] = acc
        result["library_agreement"] = library_agreement(robot, rec)
        by_backend = {a["backend"]: a for a in acc if a["settings"] == "shellguide"}
        for r in tick_rows:
            b = r["label"].removeprefix("qp/")
            if b in by_backend:
                r["worst_err"] = by_backend[b]["worst_error_rad_s"]
                r["saturated"] = by_backend[b]["saturated_share"]
    print_table(
        "tick: paper robot, 2 shells, velocity + acceleration limits, trajectory 2",
        tick_rows,
        extra=("worst_err", "saturated") if "accuracy" not in args.skip else (),
    )
    print_table("the same, each case run alone (not interleaved)", result["tick_solo"])
    if "accuracy" in result:
        print("\n## accuracy against an exact active-set solution of the same QP (rad/s)")
        for a in result["accuracy"]:
            print(
                f"{a['backend']:10s} {a['settings']:30s}"
                f" command: worst {a['worst_error_rad_s']:.2e}"
                f" (saturated ticks {a['worst_error_saturated_rad_s']:.2e}),"
                f" back-end answer: worst {a['worst_backend_answer_error_rad_s']:.2e},"
                f" fallbacks {a['fallbacks']}"
            )
        print("mink/pink vs shellguide QP with velocity box only:", result["library_agreement"])

    if "sim" not in args.skip:
        sim = simulation_throughput()
        result["simulation"] = sim
        print("\n## simulation throughput: shellguide reproduce's runs (shellguide.sim.runner)")
        for s in sim:
            print(
                f"{s['trajectory']:12s} {s['solver']:20s} {s['ticks_per_s']:9.0f} ticks/s"
                f"  ({s['realtime_factor']:.1f}x real time at 1 kHz)"
            )

    if "scaling" not in args.skip:
        sc = scaling(
            args.scaling_ticks,
            min(args.warmup, 200),
            (5, 7, 12, 24),
            range(1, 7),
            12,
            with_mink=True,
        )
        result["scaling"] = sc
        print("\n## scaling (median us; ratio to dls and to mink in the same run)")
        print(
            f"{'joints':>6s} {'shells':>6s} {'case':16s} {'median':>8s} {'p99':>8s}"
            f" {'vs_dls':>7s} {'vs_mink':>7s}"
        )
        for s in sc:
            vs_mink = s.get("vs_mink.solve_ik", float("nan"))
            print(
                f"{s['joints']:6d} {s['shells']:6d} {s['label']:16s} {s['median_us']:8.1f}"
                f" {s['p99_us']:8.1f} {s['vs_dls']:7.2f} {vs_mink:7.2f}"
            )

    if limiter is not None:
        limiter.restore_original_limits()
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2, default=str) + "\n", encoding="utf-8")
    print(f"\nJSON written to {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
