"""``shellguide view``: the sub-command, registered on the main parser by :func:`register`.

* ``shellguide view RESULT_DIR``: replay a run or comparison in a local web page (a
  directory of several scenarios' results: a selector switches between them).
* ``shellguide view --live ROBOT.yaml`` (or a scenario file): drag a shell, the controller
  follows at its rate.

The page is served on 127.0.0.1 (this machine only) unless ``--host`` says otherwise. The
command runs until interrupted (Ctrl-C, exit 0). Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from shellguide.core.errors import ConfigError
from shellguide.results.cli_scenarios import parse_joint_values
from shellguide.view.server import DEFAULT_HOST, DEFAULT_PORT
from shellguide.view.view_errors import ViewError

__all__ = ["parse_q", "register", "run_view"]


def register(subparsers: Any) -> None:
    """Add the ``view`` sub-command; its handler is ``args.handler`` (returns the exit code)."""
    p = subparsers.add_parser(
        "view",
        help="3-D replay of a result directory in a local web page, or --live guidance",
        description="Replay RESULT_DIR (written by run/compare/reproduce) in 3-D, or with "
        "--live drag a shell of a robot (or scenario) file and watch the controller follow.",
    )
    p.add_argument("path", type=Path, help="result directory, or with --live a robot/scenario file")
    p.add_argument("--live", action="store_true", help="live guidance instead of a replay")
    p.add_argument("--robot", type=Path, help="robot file to draw (default: metadata.json's)")
    p.add_argument(
        "--host",
        default=DEFAULT_HOST,
        help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 exposes the "
        "page, unauthenticated, to the network: see docs/view.md)",
    )
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help="TCP port (0: any free one)")
    p.add_argument("--skeleton", action="store_true", help="simple link geometry, no URDF visuals")
    p.add_argument(
        "--package-path",
        action="append",
        type=Path,
        default=[],
        metavar="DIR",
        help="a directory holding the ROS packages a URDF's package:// meshes name (repeatable; "
        "also $ROS_PACKAGE_PATH; the URDF's directory and its two parents are searched too)",
    )
    p.add_argument("--shadows", action="store_true", help="cast shadows (slow without a GPU)")
    p.add_argument("--solver", help="--live: initial strategy (default: the config's)")
    p.add_argument("--rate", type=float, default=1000.0, help="--live: controller rate, Hz")
    p.add_argument("--page-rate", type=float, default=50.0, help="--live: page updates, Hz")
    p.add_argument(
        "--realtime",
        action="store_true",
        help="--live: run the controller thread under SCHED_FIFO (root or CAP_SYS_NICE)",
    )
    p.add_argument("--q0", help="--live: initial configuration, e.g. '0 pi 0 pi/2 0'")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.set_defaults(handler=run_view)


def parse_q(text: str, nq: int) -> list[float]:
    """``'0 pi 0 pi/2 0'`` (spaces or commas) to floats; ``ViewError`` unless ``nq`` finite."""
    try:
        return parse_joint_values(text, nq, "--q0")
    except ValueError as exc:
        raise ViewError(str(exc)) from None


def _serve(server: Any, app: Any, url: str, host: str, stop: threading.Event) -> int:
    from shellguide.view.server import exposure_warning

    warning = exposure_warning(host)
    if warning:
        print(warning, file=sys.stderr)
    print(f"shellguide view: {url}  (Ctrl-C to stop)", flush=True)
    try:
        while not stop.wait(3600.0):
            pass
        return 0
    finally:
        app.close()
        server.stop()


def _live_inputs(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """Robot, initial q and controller config from a robot file or a scenario file."""
    import numpy as np

    from shellguide import load_robot
    from shellguide.model.robot_file import load_yaml

    path: Path = args.path
    if not path.is_file():
        raise ViewError(f"{path}: no such file (--live takes a robot or scenario YAML file)")
    data = load_yaml(path)
    if isinstance(data, dict) and "robot" in data and "initial_q" in data:
        from shellguide.scenarios.scenario import load_scenario

        sc = load_scenario(path)
        robot, q0, config = sc.robot, sc.q0, sc.method(sc.methods[0])
    else:
        robot, q0, config = load_robot(path), None, None
    if args.q0 is not None:
        q0 = np.array(parse_q(args.q0, robot.nq))
    return robot, q0, config


def _check(args: argparse.Namespace) -> None:
    if not (args.rate > 0 and args.rate <= 10000):
        raise ViewError(f"--rate {args.rate}: give a controller rate in (0, 10000] Hz")
    if not (args.page_rate > 0 and args.page_rate <= 240):
        raise ViewError(f"--page-rate {args.page_rate}: give a page rate in (0, 240] Hz")
    if args.live and args.robot is not None:
        raise ViewError("--robot is for replays; with --live the file given is the robot")
    if args.solver is not None:
        from shellguide import SOLVERS

        if args.solver not in SOLVERS:
            raise ViewError(f"--solver {args.solver!r}: valid strategies are {list(SOLVERS)}")


def _package_path(dirs: list[Path]) -> None:
    """Put ``--package-path`` directories first on ``$ROS_PACKAGE_PATH`` (mesh look-up)."""
    import os

    from shellguide.view.geometry import PACKAGE_PATH_ENV

    for d in dirs:
        if not d.is_dir():
            raise ViewError(f"--package-path {d}: no such directory")
    if dirs:
        old = [p for p in os.environ.get(PACKAGE_PATH_ENV, "").split(os.pathsep) if p]
        os.environ[PACKAGE_PATH_ENV] = os.pathsep.join([*(str(d) for d in dirs), *old])


def build_app(args: argparse.Namespace, server_factory: Callable[..., Any]) -> tuple[Any, Any]:
    """Load the inputs, then start the server and the app (inputs fail before the server)."""
    _check(args)
    _package_path(list(getattr(args, "package_path", [])))
    if args.live:
        from shellguide.view.live import LiveApp

        robot, q0, config = _live_inputs(args)
        server = server_factory(args.host, args.port)
        app = LiveApp(
            server,
            robot,
            q0=q0,
            config=config,
            solver=args.solver,
            rate=args.rate,
            page_hz=args.page_rate,
            skeleton=args.skeleton,
            shadows=args.shadows,
            realtime=args.realtime,
        )
        app.start()
        return server, app
    from shellguide.view.multi import MultiReplayApp, load_replays

    replays = load_replays(args.path, args.robot)
    server = server_factory(args.host, args.port)
    return server, MultiReplayApp(server, replays, skeleton=args.skeleton, shadows=args.shadows)


def run_view(args: argparse.Namespace) -> int:
    """Handler of ``shellguide view``: serve until interrupted; 2 on bad input.

    Ctrl-C / SIGTERM only set an event, from the command's start: one during start-up can
    no longer be swallowed by an import that catches it (issue 21: the server kept serving),
    and the shutdown runs without a KeyboardInterrupt landing in the middle of it."""
    from shellguide.runtime.signals import handle_signals

    stop = threading.Event()
    with handle_signals(lambda _signum, _frame: stop.set()):
        return _start_and_serve(args, stop)


def _start_and_serve(args: argparse.Namespace, stop: threading.Event) -> int:
    from shellguide.view.server import server_url, start_server

    try:
        server, app = build_app(args, start_server)
    except (ViewError, ConfigError) as exc:
        if args.debug:
            raise
        text = " ".join(str(exc).split())
        print(f"shellguide view: error: {text}", file=sys.stderr)
        return 2
    if args.live and args.realtime:
        time.sleep(0.05)  # the controller thread asks for the policy as it starts
        if app.loop.realtime_error:
            print(f"shellguide view: note: {app.loop.realtime_error}", file=sys.stderr)
    return _serve(server, app, server_url(server), args.host, stop)
