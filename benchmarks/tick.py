"""Controller tick benchmark: ``python -m benchmarks.tick`` (``make bench``).

Measures, in one process, interleaved tick by tick, after a warm-up (docs/performance.md):

1. the headline ratios (:mod:`benchmarks.headline`): a fixed case set (shellguide's QP and
   DLS, mink, pink, and the floor, a hand-written Pinocchio + daqp tick with no checks) on the
   paper's robot and on the position-limited 7-DOF iiwa7 arm: QP / floor beside mink / QP,
   with the load average;
2. ``Controller.step`` with the QP on every installed back-end (velocity and acceleration
   limits, both shells of the paper's robot active, Table 3 trajectory 2, on which the limits
   saturate part of the time: the share is reported), closed-form ``dls``, ``mink.solve_ik``,
   ``pink.solve_ik`` and a bare Pinocchio + NumPy DLS tick, interleaved and each alone;
3. closed-loop simulation throughput over the three Table 3 trajectories;
4. scaling with the number of joints (5, 7, 12, 24) and of shells (1 to 6).

It also checks every back-end's QP answer against an exact active-set solution (quadprog)
of the same QP, mink's and pink's against shellguide's QP with their (velocity-only) box, and
the floor's commands against shellguide's. Results: tables on stdout, everything in a JSON
file (``--json``). Where a tick's time goes: ``python -m benchmarks.profile_tick``.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import shellguide as sg
from benchmarks.accuracy import DEFAULT_BACKEND, library_agreement, qp_accuracy
from benchmarks.baselines import BareDlsTick, MinkTick, PinkTick
from benchmarks.cases import controller_case, library_case, print_table, run_interleaved, summarise
from benchmarks.environment import environment
from benchmarks.headline import headline, print_headline, recording
from benchmarks.scenarios import PAPER_ROBOT, Q0
from benchmarks.throughput import scaling, simulation_throughput
from shellguide.solvers.backends import available_backends

#: QP back-ends benchmarked when installed, the default first.
QP_BACKENDS = ("daqp", "proxqp", "osqp", "quadprog")


def _backends(args: argparse.Namespace) -> dict[str, Any]:
    """Every installed back-end beside dls, mink, pink and the bare DLS tick on the paper's
    robot (interleaved, then the main cases each alone), and the accuracy checks."""
    robot = sg.load_robot(PAPER_ROBOT)
    rec = recording(robot, Q0, args.ticks + args.warmup)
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
    load_before = os.getloadavg()
    run_interleaved(cases, args.ticks, args.warmup)
    tick_rows = summarise(cases, "dls", "mink.solve_ik")
    result: dict[str, Any] = {
        "trajectory": "trajectory2",
        "tick": tick_rows,
        "tick_load_average": (load_before, os.getloadavg()),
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
    return result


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
    parser.add_argument(
        "--skip",
        nargs="*",
        default=[],
        choices=["headline", "backends", "scaling", "sim", "accuracy"],
    )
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
    result: dict[str, Any] = {"environment": env, "ticks": args.ticks, "warmup": args.warmup}
    if args.no_gc:
        gc.collect()
        gc.freeze()
        gc.disable()
    if "headline" not in args.skip:
        result["headline"] = headline(args.ticks, args.warmup)
        print_headline(result["headline"])
    if "backends" not in args.skip:
        result.update(_backends(args))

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
