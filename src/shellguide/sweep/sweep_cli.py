"""``shellguide sweep`` and ``shellguide atlas``: registered into the main parser by
:func:`register`.

* ``shellguide sweep SWEEP.yaml --out DIR [--resume|--force] [--dry-run] [--workers N |
  --scheduler tcp://HOST:PORT]``: run every cell, results in ``DIR/results.parquet``;
* ``shellguide atlas DIR [--metric M] [--x AXIS] [--y AXIS]``: heat maps, distributions and
  the table of which method wins where, in ``DIR/atlas/``.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections import Counter
from pathlib import Path
from types import FrameType
from typing import Any

from shellguide.results.cli_scenarios import UsageError

__all__ = ["register"]


def _require_sweep_extra(command: str) -> None:
    """One line naming the extra when Dask or pyarrow is not installed (``make demo``'s
    install has neither)."""
    import importlib.util

    missing = [m for m in ("distributed", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise UsageError(
            f"shellguide {command} needs {' and '.join(missing)}: "
            "pip install 'shellguide[sweep]' (or make install)"
        )


def register(sub: Any) -> None:
    """Add the ``sweep`` and ``atlas`` sub-commands to ``shellguide``'s sub-parsers."""
    sw = sub.add_parser(
        "sweep",
        help="run a sweep file's cells (locally or on a Dask cluster) into DIR/results.parquet",
        description="Run every cell of a sweep file: one simulation per combination of the "
        "axes (docs/sweeps.md).",
    )
    sw.add_argument("sweep", type=Path, help="the sweep file (YAML)")
    sw.add_argument("--out", type=Path, help="output directory (required unless --dry-run)")
    mode = sw.add_mutually_exclusive_group()
    mode.add_argument("--resume", action="store_true", help="continue an interrupted sweep")
    mode.add_argument("--force", action="store_true", help="replace a previous sweep in --out")
    sw.add_argument("--dry-run", action="store_true", help="print the cells and a time estimate")
    where = sw.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        help="local worker processes (default: one per core; 0: in this process, no Dask)",
    )
    where.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT")
    sw.add_argument("--chunk", type=int, help="cells per task (default: automatic, <= 32)")
    sw.add_argument(
        "--flush-seconds",
        type=float,
        default=2.0,
        help="write finished cells to disk at least this often (default 2)",
    )
    sw.add_argument(
        "--max-ticks",
        type=int,
        default=None,
        metavar="N",
        help="refuse cells of more than N control ticks (duration / dt; default 1000000)",
    )
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    sw.add_argument("--debug", action="store_true", help="show tracebacks")
    sw.set_defaults(handler=_sweep)

    at = sub.add_parser(
        "atlas",
        help="heat maps and per-method distributions of a sweep's results",
        description="Plot a metric of a finished sweep over two of its axes, per method.",
    )
    at.add_argument("dir", type=Path, help="a sweep's output directory")
    at.add_argument("--metric", default=None, help="metric column (default: max psi, moving)")
    at.add_argument("--x", default=None, help="parameter on the x axis")
    at.add_argument("--y", default=None, help="parameter on the y axis")
    at.add_argument(
        "--reduce", default="max", choices=["max", "mean", "median", "min"], help="over the rest"
    )
    at.add_argument("--methods", nargs="+", help="methods to show (default: all)")
    at.add_argument("--better", choices=["low", "high"], default="low", help="which wins")
    at.add_argument(
        "--tie", type=float, default=0.01, help="within this fraction of the best: a tie (0.01)"
    )
    at.add_argument("--out", type=Path, help="figure directory (default: DIR/atlas)")
    at.add_argument("--format", nargs="+", default=["png", "svg"], choices=["png", "svg", "pdf"])
    at.add_argument("--debug", action="store_true", help="show tracebacks")
    at.set_defaults(handler=_atlas)


def _prepare(args: argparse.Namespace, plan: Any) -> tuple[Path, bool]:
    """Check ``--out`` against ``--resume``/``--force``; returns (out, resuming)."""
    from shellguide.sweep import store

    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    try:
        manifest = store.read_manifest(out) if out.is_dir() else None
    except store.StoreError as exc:
        raise UsageError(f"--out {out}: {exc}; move it away or choose another --out") from None
    nonempty = out.is_dir() and any(out.iterdir())
    if manifest is not None and args.resume:
        if manifest.get("digest") != plan.digest:
            raise UsageError(
                f"--resume {out}: it holds sweep {manifest.get('name')!r} started from other "
                "inputs (the sweep, scenario or robot file changed); use another --out or --force"
            )
        return out, True
    if args.force and nonempty:
        if manifest is None or manifest.get("name") != plan.name:
            what = "no sweep" if manifest is None else f"sweep {manifest.get('name')!r}"
            raise UsageError(
                f"--force {out}: the directory holds {what}, not sweep {plan.name!r}; --force "
                "only replaces this sweep's own files: choose an empty or new directory"
            )
        store.remove_own_files(out)
        nonempty = any(out.iterdir())
    if nonempty:
        hint = "pass --resume to continue it or --force to replace it" if manifest else ""
        raise UsageError(
            f"--out {out}: directory is not empty"
            + (f" (it holds sweep {manifest.get('name')!r}; {hint})" if manifest else "")
            + ("" if manifest else "; choose an empty or new directory")
        )
    return out, False


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def _check_arguments(args: argparse.Namespace) -> str | None:
    """One line naming the argument for a bad one; returns the checked ``--scheduler``."""
    from shellguide.sweep.address import SchedulerAddressError, check_scheduler

    if args.workers is not None and args.workers < 0:
        raise UsageError(f"--workers {args.workers}: must be >= 0 (0 runs in this process)")
    if args.chunk is not None and args.chunk < 1:
        raise UsageError(f"--chunk {args.chunk}: must be >= 1")
    if args.flush_seconds <= 0:
        raise UsageError(f"--flush-seconds {args.flush_seconds}: must be > 0")
    if args.max_ticks is not None and args.max_ticks < 1:
        raise UsageError(f"--max-ticks {args.max_ticks}: must be >= 1")
    if args.scheduler is None:
        return None
    try:  # before any file is written: a bad address leaves --out as it was
        return check_scheduler(args.scheduler)
    except SchedulerAddressError as exc:
        raise UsageError(str(exc)) from None


def _sweep(args: argparse.Namespace) -> int:
    _require_sweep_extra("sweep")
    from shellguide import __version__
    from shellguide.core.guards import MAX_TICKS
    from shellguide.runtime.signals import handle_signals
    from shellguide.sweep import store
    from shellguide.sweep.engine import ExecOptions, SweepSetupError, execute
    from shellguide.sweep.estimate import estimate, format_estimate
    from shellguide.sweep.partcheck import part_metadata
    from shellguide.sweep.spec import load_sweep
    from shellguide.sweep.todo import Todo

    scheduler = _check_arguments(args)
    plan = load_sweep(
        args.sweep,
        max_ticks=args.max_ticks or MAX_TICKS,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
    )
    if plan.method_axis.skipped:
        print(f"optional methods not registered, skipped: {list(plan.method_axis.skipped)}")
    if args.dry_run:
        run_on = ExecOptions(args.workers, scheduler, args.chunk, progress=False)
        try:
            print(format_estimate(estimate(plan, run_on)))
        except SweepSetupError as exc:
            raise UsageError(str(exc)) from None
        return 0
    if args.out is None:
        raise UsageError("--out DIR is required (except with --dry-run)")
    out, resuming = _prepare(args, plan)
    writer = store.PartWriter(
        out, flush_s=args.flush_seconds, meta=part_metadata(plan.name, plan.digest)
    )
    done: set[int] = set()
    # a batch system's stop (SIGTERM) saves first; the handler it replaced comes back after
    with handle_signals(_terminate, (signal.SIGTERM,)):
        try:
            if not resuming:
                store.start(out, plan, __version__)
            done = store.done_cells(out, plan, lambda line: print(line, file=sys.stderr))
            todo = Todo.of(plan.n_cells, done)
            done = set(todo.done)
            if resuming:
                print(
                    f"resuming {plan.name}: {len(done)} of {plan.n_cells} cells done, "
                    f"{len(todo)} to run",
                    flush=True,
                )
            opts = ExecOptions(args.workers, scheduler, args.chunk, not args.no_progress)
            stats = execute(plan, todo, writer, opts, done_before=len(done))
            table = store.consolidate(out, plan)  # atomic: an interrupt leaves the parts
        except KeyboardInterrupt:
            print(
                f"shellguide: interrupted; {len(done) + writer.written} of {plan.n_cells} cells "
                f"saved in {out}; continue with --resume",
                file=sys.stderr,
            )
            return 130
        except SweepSetupError as exc:
            raise UsageError(str(exc)) from None
        except OSError as exc:  # the results could not be written (full disk, permissions)
            reason = exc.strerror or " ".join(str(exc).split())
            file = f" ({exc.filename})" if exc.filename else ""
            raise UsageError(
                f"--out {out}: cannot write the sweep's files: {reason}{file}"
            ) from None
    rate = stats.ran / stats.wall_s if stats.wall_s > 0 else float("nan")
    print(
        f"{plan.name}: {stats.ran} cells run in {stats.wall_s:.1f} s on {stats.workers} "
        f"worker(s) ({rate:.1f} cells/s); {table.num_rows} of {plan.n_cells} cells in "
        f"{out / store.RESULTS}"
    )
    errors = [e for e in table.column("error").to_pylist() if e is not None]
    if errors:
        print(f"{len(errors)} cell(s) raised (see the 'error' column); most frequent:")
        for msg, k in Counter(errors).most_common(3):
            print(f"  {k} x {msg}")
    return 0


def _atlas(args: argparse.Namespace) -> int:
    _require_sweep_extra("atlas")
    from shellguide.sweep.atlas import AtlasError, make_atlas

    try:
        written, summary = make_atlas(
            args.dir,
            metric=args.metric,
            x=args.x,
            y=args.y,
            reduce=args.reduce,
            methods=args.methods,
            better=args.better,
            tie=args.tie,
            out_dir=args.out,
            formats=tuple(args.format),
        )
    except AtlasError as exc:
        raise UsageError(str(exc)) from None
    print(summary)
    for path in written:
        print(f"wrote {path}")
    return 0
