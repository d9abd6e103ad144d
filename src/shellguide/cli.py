"""Command line: ``shellguide run | compare | reproduce | validate | view | live | sim-robot |
sweep | atlas``.

* ``shellguide run SCENARIO [--out DIR] [--method NAME] [--set KEY=VALUE]...``: one method
  (default: the first).
* ``shellguide compare SCENARIO... [--method NAME]... [--set KEY=VALUE]...``: every method
  each scenario lists (or the ``--method`` ones), same input.
* ``shellguide reproduce``: the paper's three trajectories (Table 3) with damped least
  squares, the Jacobian transpose, the variably damped SVD, SNS, the least-squares QP and the
  default (direction-keeping) QP.
* ``shellguide validate FILE...``: check scenario and robot files without running anything.
* ``shellguide view RESULT_DIR`` / ``view --live ROBOT.yaml``: 3-D replay or live guidance in
  a local web page (:mod:`shellguide.view.view_cli`, docs/view.md).
* ``shellguide live ROBOT --driver URI`` and ``shellguide sim-robot SCENARIO --connect
  HOST:PORT``: :mod:`shellguide.live.live_cli` (docs/live.md).
* ``shellguide sweep SWEEP.yaml --out DIR`` and ``shellguide atlas DIR``:
  :mod:`shellguide.sweep.sweep_cli` (docs/sweeps.md).

``--out`` defaults to ``results``: each scenario's results go to ``<out>/<scenario name>``.
``--set inputs.0.amplitude=0.05`` overrides any scenario field before validation
(:mod:`shellguide.scenarios.overrides`), reported under the same path as a value in the file.

Exit status: 0 success, 2 a configuration/scenario/argument error (one message naming the
file, the field and what is valid; a traceback only with ``--debug``), 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import socket
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from shellguide.core.errors import ConfigError, error_lines
from shellguide.core.guards import GuardSettingError
from shellguide.physics import prefer_offscreen_rendering
from shellguide.results.cli_scenarios import (
    DEFAULT_OUT,
    UsageError,
    formats_argument,
    load_with_overrides,
    prepare_default_out,
    validate_files,
)

__all__ = ["PAPER_SCENARIOS", "build_parser", "main"]

#: The scenario files ``reproduce`` runs (Table 3): the repository's ``scenarios/``, shipped in
#: the package as ``shellguide/resources/scenarios`` (a link to it in a checkout).
PAPER_SCENARIOS = ("paper_trajectory1.yaml", "paper_trajectory2.yaml", "paper_trajectory3.yaml")


def _default_scenarios_dir() -> Path:
    return Path(__file__).resolve().parent / "resources" / "scenarios"


def _common_options() -> argparse.ArgumentParser:
    """The options ``run``, ``compare`` and ``reproduce`` share (a parent parser)."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory; each scenario's results go to <out>/<scenario name> "
        f"(default: {DEFAULT_OUT}/)",
    )
    common.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty --out (each scenario's results are replaced)",
    )
    common.add_argument("--no-plots", action="store_true", help="skip the figures")
    common.add_argument(
        "--format",
        dest="formats",
        type=formats_argument,
        default=("png",),
        metavar="LIST",
        help="figure formats, comma-separated among png, svg, pdf (default: png)",
    )
    common.add_argument(
        "--figure-width",
        type=float,
        default=7.16,
        metavar="INCHES",
        help="figure width: 7.16 (default) spans a two-column page, 3.5 fits one column",
    )
    common.add_argument("--no-progress", action="store_true", help="no progress bar")
    common.add_argument("--debug", action="store_true", help="show tracebacks")
    common.add_argument(
        "--max-ticks",
        type=int,
        default=None,
        metavar="N",
        help="refuse scenarios of more than N control ticks (duration / dt; default 1000000)",
    )
    common.add_argument(
        "--physics",
        action="store_true",
        help="simulate in MuJoCo (springs, hand impedance, servos; docs/physics.md) "
        "whatever the scenario's 'simulation' field says",
    )
    common.add_argument(
        "--render",
        type=int,
        default=None,
        metavar="N",
        help="physics runs: N offscreen frames per method (frames_<method>.png)",
    )
    return common


def _add_scenario_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """``run``, ``compare``, ``validate`` and ``reproduce``, in this order (of ``--help``)."""
    common = _common_options()
    overrides = argparse.ArgumentParser(add_help=False)
    overrides.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario field before validation, e.g. controller.damping=0.05 or "
        "inputs.0.amplitude=0.05 (value read as YAML; repeatable)",
    )
    run = sub.add_parser("run", parents=[common, overrides], help="run one method of a scenario")
    run.add_argument("scenario", type=Path, help="scenario file (YAML, docs/scenarios.md)")
    run.add_argument(
        "--method",
        dest="methods",
        action="append",
        metavar="NAME",
        help="run this method (repeatable: every one named runs; default: the first method)",
    )
    cmp_ = sub.add_parser(
        "compare", parents=[common, overrides], help="compare the methods of scenarios"
    )
    cmp_.add_argument(
        "scenarios", type=Path, nargs="+", help="scenario files (YAML, docs/scenarios.md)"
    )
    cmp_.add_argument(
        "--method",
        dest="methods",
        action="append",
        metavar="NAME",
        help="run only this method (repeatable; default: every method of each scenario)",
    )
    val = sub.add_parser(
        "validate",
        parents=[overrides],
        help="check scenario and robot files without running (exit 2 if any is invalid)",
    )
    val.add_argument("files", type=Path, nargs="+", help="scenario or robot files (YAML) to check")
    val.add_argument("--debug", action="store_true", help="show tracebacks")
    rep = sub.add_parser(
        "reproduce",
        parents=[common],
        help="the paper's three trajectories (Table 3) with dls, Jacobian "
        "transpose, variably damped SVD, SNS, the least-squares QP and the default QP",
    )
    rep.add_argument(
        "--scenarios-dir",
        type=Path,
        default=None,
        help="where the paper_trajectory*.yaml files are (default: the repository's scenarios/)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    parser = argparse.ArgumentParser(
        prog="shellguide",
        description="Simulate a person guiding a robot through its link shells and compare "
        "inverse-kinematics strategies (paper section 6).",
    )
    from shellguide import __version__

    parser.add_argument("--version", action="version", version=f"shellguide {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_scenario_commands(sub)
    from shellguide.frames import register as register_frames
    from shellguide.live.live_cli import register as register_live
    from shellguide.sweep.sweep_cli import register as register_sweep
    from shellguide.view.view_cli import register as register_view

    # view, live + sim-robot, sweep + atlas, frames (docs/view.md, live.md, sweeps.md, urdf.md)
    for register in (register_view, register_live, register_sweep, register_frames):
        register(sub)
    return parser


def _prepare_out(out: Path, force: bool) -> None:
    """Check ``--out`` before anything runs: a writable directory (created if missing),
    without results unless ``--force``; leftovers of a killed run are removed."""
    import shutil
    import tempfile

    from shellguide.core.io import STAGING_MARK, is_nonempty_dir, remove_stale_staging

    if out.is_symlink() and not out.exists():
        raise UsageError(f"--out {out}: is a symbolic link to nothing ({os.readlink(out)})")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    try:
        remove_stale_staging(out)
        if is_nonempty_dir(out) and not force:
            raise UsageError(
                f"--out {out}: directory is not empty; pass --force to replace the "
                "results in it (or choose another directory)"
            )
        out.mkdir(parents=True, exist_ok=True)
        probe = Path(tempfile.mkdtemp(prefix=f"{STAGING_MARK}probe-", dir=out))
        try:
            (probe / "probe").write_bytes(b"\0" * 4096)
        finally:
            shutil.rmtree(probe, ignore_errors=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write results there ({_os_reason(exc)})") from None


def _os_reason(exc: OSError) -> str:
    """The short reason of an ``OSError`` (``Permission denied``, ``Read-only file system``)."""
    where = f": {exc.filename}" if exc.filename else ""
    return f"{exc.strerror}{where}" if exc.strerror else str(exc)


#: Arguments that name a host, in the order an error is attributed to them.
_HOST_ARGUMENTS = ("connect", "scheduler", "host")


def _os_problem(exc: OSError, args: argparse.Namespace) -> str:
    """What an ``OSError`` that reached :func:`main` means: a host that does not resolve or
    answer names the argument that gave it (it used to say "cannot write results")."""
    if isinstance(exc, socket.gaierror | ConnectionError | TimeoutError):
        given = [(n, getattr(args, n)) for n in _HOST_ARGUMENTS if getattr(args, n, None)]
        what = f"--{given[0][0]} {given[0][1]}" if given else "network"
        return f"{what}: cannot reach the host ({exc.strerror or exc})"
    return f"cannot write results ({_os_reason(exc)})"


#: Runs shorter than this many ticks get no progress bar.
LONG_RUN_TICKS = 5000


def _progress_bar(total: int, desc: str, enabled: bool):  # type: ignore[no-untyped-def]
    from tqdm import tqdm

    enabled = enabled and total >= LONG_RUN_TICKS
    # disable=None: tqdm turns itself off when stderr is not a terminal.
    return tqdm(
        total=total,
        desc=desc,
        unit="tick",
        leave=False,
        file=sys.stderr,
        disable=None if enabled else True,
        mininterval=0.2,
    )


def _run_scenarios(
    paths: Sequence[Path], args: argparse.Namespace, methods: Sequence[str] | None
) -> int:
    from shellguide.core.guards import repeated
    from shellguide.frames import unsensed_pushes
    from shellguide.results import dispatch
    from shellguide.results.report import format_table, write_results
    from shellguide.sim.runner import RunResult

    if args.render is not None and args.render < 0:
        raise UsageError(f"--render {args.render}: the number of frames must be >= 0")
    overrides = getattr(args, "overrides", [])
    # every file (and --out) checked before any work
    scenarios = [load_with_overrides(p, overrides, args.max_ticks) for p in paths]
    warned: dict[str, list[str]] = {}
    for s in scenarios:
        dispatch.check(s, args.physics)
        warned[s.name] = unsensed_pushes(s)  # pushes a shell cannot read (docs/urdf.md)
        for line in warned[s.name]:  # printed here, kept in metadata.json's "warnings"
            print(f"shellguide: warning: {line}", file=sys.stderr)
    if dup := repeated([s.name for s in scenarios]):
        raise UsageError(f"two scenarios have the same name {dup}: their results would collide")
    methods_of = {}
    flag = "--method"
    for s in scenarios:
        unknown = [m for m in methods or () if m not in s.methods]
        if unknown:
            raise UsageError(f"{flag} {unknown[0]!r}: scenario {s.file} has methods {s.methods}")
        chosen = list(dict.fromkeys(methods)) if methods else s.methods
        # ``run`` without --method runs the first method; every --method named runs
        methods_of[s.name] = chosen if args.command != "run" or methods else chosen[:1]
    if args.out is None:
        args.out = DEFAULT_OUT
        prepare_default_out(args.out, [s.name for s in scenarios], args.force)
    else:
        _prepare_out(args.out, args.force)
    from shellguide.results.plots import PlotStyle

    if not 1.0 <= args.figure_width <= 20.0:
        raise UsageError(f"--figure-width {args.figure_width}: give inches in [1, 20]")
    style = PlotStyle(width=args.figure_width)
    t0 = time.perf_counter()
    for s in scenarios:
        results: dict[str, RunResult] = {}
        methods = methods_of[s.name]
        with _progress_bar(s.n_ticks * len(methods), s.name, not args.no_progress) as bar:
            for m in methods:
                bar.set_postfix_str(m, refresh=False)
                done = [0]

                def advance(k: int, _bar=bar, _done=done) -> None:  # type: ignore[no-untyped-def]
                    _bar.update(k - _done[0])
                    _done[0] = k

                results[m] = dispatch.simulate(
                    s, m, physics=args.physics, progress=advance, frames=args.render
                )
        messages = dispatch.notes(s, results)
        extra = dispatch.extra_files(s, results, plots=not args.no_plots, messages=messages)
        where = write_results(
            args.out,
            s,
            results,
            plots=not args.no_plots,
            extra_files=extra,
            formats=args.formats,
            style=style,
            warnings=warned[s.name],
        )
        summaries = {m: r.summary for m, r in results.items()}
        print(format_table(s.name, summaries))
        forces = dispatch.format_force_table(s.name, summaries)
        if forces:
            print(forces)
        for line in messages:
            print(line)
        print(f"results: {where}\n")
    print(f"wall time: {time.perf_counter() - t0:.1f} s")
    return 0


def _dispatch(args: argparse.Namespace) -> int:
    handler = getattr(args, "handler", None)
    if handler is not None:  # sub-commands registered by subpackages (view, live, sweep)
        return int(handler(args))
    if args.command == "run":
        return _run_scenarios([args.scenario], args, args.methods)
    if args.command == "compare":
        return _run_scenarios(args.scenarios, args, args.methods)
    if args.command == "validate":
        return validate_files(args.files, args.overrides, debug=args.debug)
    base = args.scenarios_dir or _default_scenarios_dir()
    paths = [base / name for name in PAPER_SCENARIOS]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        raise UsageError(f"paper scenarios not found: {missing}; pass --scenarios-dir")
    return _run_scenarios(paths, args, None)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``shellguide`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    prefer_offscreen_rendering()
    try:
        return _dispatch(args)
    except (ConfigError, UsageError, GuardSettingError) as exc:  # one line per problem, one format
        if args.debug:
            raise
        print(error_lines(exc), file=sys.stderr)
        return 2
    except BrokenPipeError:  # stdout piped into e.g. head: not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except MemoryError:  # e.g. --max-ticks raised beyond what the history fits in
        if args.debug:
            raise
        print(
            "shellguide: error: out of memory for this run (lower the scenario's duration / dt "
            "or --max-ticks)",
            file=sys.stderr,
        )
        return 2
    except OSError as exc:  # e.g. the file system filled up while the results were written
        if args.debug:
            raise
        print(f"shellguide: error: {_os_problem(exc, args)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("shellguide: interrupted; previous results left as they were", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
