"""The ``live`` and ``sim-robot`` commands (registered by :func:`register`).

* ``shellguide live ROBOT.yaml --driver URI``: the fixed-rate loop against ``udp://HOST:PORT``
  or ``sim://SCENARIO.yaml`` (docs/live.md).
* ``shellguide sim-robot SCENARIO.yaml --connect HOST:PORT``: the simulated robot and person.
* ``shellguide live-export LOG.mcap --csv OUT.csv``: a live MCAP log as CSV (no padding lines).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

from shellguide.results.cli_scenarios import UsageError

__all__ = ["make_driver", "register"]


def register(sub: Any) -> None:
    """Add ``live`` and ``sim-robot`` to the ``shellguide`` subcommands."""
    live = sub.add_parser(
        "live",
        help="run the controller against a robot at a fixed rate (docs/live.md)",
        description="Run the controller against a robot driver at a fixed rate, with the "
        "watchdogs of docs/live.md. Ctrl-C or SIGTERM: brake to rest, send a zero command, "
        "close the log, exit 0.",
    )
    live.add_argument("robot", type=Path, help="robot configuration (YAML)")
    live.add_argument(
        "--driver", required=True, help="udp://HOST:PORT (listen there) or sim://SCENARIO.yaml"
    )
    live.add_argument("--config", type=Path, help="live configuration file (live:, controller:)")
    live.add_argument("--rate", type=float, help="loop rate in Hz (default 1000)")
    live.add_argument("--duration", type=float, help="stop (braking) after this many seconds")
    live.add_argument(
        "--log", type=Path, help="per-tick log: FILE.csv (shellguide run's columns) or FILE.mcap"
    )
    live.add_argument("--summary", type=Path, help="write the closing summary as JSON")
    _key_options(live)
    live.add_argument("--debug", action="store_true", help="show tracebacks")
    live.set_defaults(handler=run_live_command)

    sim = sub.add_parser(
        "sim-robot",
        help="a simulated robot and person (scenario) speaking the live UDP protocol",
    )
    sim.add_argument("scenario", type=Path)
    sim.add_argument("--connect", required=True, help="HOST:PORT of the live loop")
    sim.add_argument("--session", type=int, help="session id (default: random)")
    sim.add_argument("--seq-start", type=int, default=1, help="first sequence number")
    sim.add_argument("--max-wait", type=float, default=0.05, help="s to wait for a command")
    sim.add_argument("--idle-timeout", type=float, default=5.0, help="exit after s silence")
    sim.add_argument("--stats", type=Path, help="write the counts as JSON here")
    sim.add_argument("--record", type=Path, help="CSV of every command received")
    sim.add_argument(
        "--physics", action="store_true", help="the scenario's MuJoCo model (docs/physics.md)"
    )
    sim.add_argument("--quiet", action="store_true", help="no JSON on stdout")
    _key_options(sim)
    sim.add_argument("--debug", action="store_true", help="show tracebacks")
    sim.set_defaults(handler=run_sim_robot)

    export = sub.add_parser(
        "live-export",
        help="write a live MCAP log (live --log FILE.mcap) as CSV (docs/live.md)",
        description="Write the ticks of a live MCAP log as the CSV log's columns, without the "
        "CSV log's padding lines; a log cut short by a kill exports up to its last flush.",
    )
    export.add_argument("log", type=Path, help="the MCAP log (shellguide live --log FILE.mcap)")
    export.add_argument("--csv", type=Path, required=True, help="the CSV file to write")
    export.add_argument("--debug", action="store_true", help="show tracebacks")
    export.set_defaults(handler=run_live_export)


#: The first bytes of every MCAP file (the format's magic).
_MCAP_MAGIC = b"\x89MCAP0\r\n"


def run_live_export(args: argparse.Namespace) -> int:
    """``shellguide live-export LOG.mcap --csv OUT.csv``: one line naming the argument for a
    missing, unreadable, non-MCAP or empty log."""
    from shellguide.live.mcaplog import export_csv

    log: Path = args.log
    if not log.is_file():
        what = "is a directory" if log.is_dir() else "not found"
        raise UsageError(f"LOG: {log}: {what} (give the file 'shellguide live --log X.mcap' wrote)")
    try:
        with open(log, "rb") as fh:
            magic = fh.read(len(_MCAP_MAGIC))
    except OSError as exc:
        raise UsageError(f"LOG: {log}: cannot be read ({exc.strerror})") from None
    if magic != _MCAP_MAGIC:
        raise UsageError(
            f"LOG: {log}: not an MCAP file (it does not start with MCAP's magic bytes); give a "
            "log written by 'shellguide live --log X.mcap'"
        )
    try:
        rows = export_csv(log, args.csv)
    except ValueError as exc:
        raise UsageError(f"LOG: {exc} (the log is garbled or holds no tick)") from None
    print(f"wrote {args.csv}: {rows} ticks")
    return 0


def _key_options(parser: Any) -> None:
    parser.add_argument(
        "--key-file",
        type=Path,
        help="the shared key that signs every message (default: $SHELLGUIDE_LIVE_KEY)",
    )
    parser.add_argument("--no-auth", action="store_true", help="no key (loopback addresses only)")


def _key(args: argparse.Namespace, host: str) -> bytes:
    from shellguide.live.auth import resolve_key

    try:
        return resolve_key(args.key_file, args.no_auth, host)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def make_driver(uri: str, robot: Any, resync_after: float, args: Any = None) -> Any:
    """The driver for ``--driver URI`` (not opened); ``args``: ``--key-file``/``--no-auth``
    (``None``: the key of the environment, else none on loopback)."""
    from shellguide.live.auth import KEY_ENV, new_key
    from shellguide.live.simdriver import SimDriver
    from shellguide.live.simrobot import layout_of
    from shellguide.live.udp import UdpDriver, parse_udp_uri

    if uri.startswith("udp://"):
        try:
            host, port = parse_udp_uri(uri)
        except ValueError as exc:
            raise UsageError(f"--driver {exc}") from None
    elif uri.startswith("sim://"):
        host, port = "127.0.0.1", 0
    else:
        raise UsageError(f"--driver {uri!r}: expected udp://HOST:PORT or sim://SCENARIO.yaml")
    if args is None:
        args = argparse.Namespace(key_file=None, no_auth=not os.environ.get(KEY_ENV))
    sim_key = ""
    if uri.startswith("sim://"):
        sim_key = new_key()  # a fresh key, shared with the process it starts only
        key = sim_key.encode()
    else:
        key = _key(args, host)
    try:
        layout = layout_of(robot, key)
    except ValueError as exc:  # a robot too large for one datagram
        raise UsageError(f"{robot.source}: {exc}") from None
    common: dict[str, Any] = {
        "layout": layout,
        "shells": tuple(robot.shells),
        "resync_after": resync_after,
        "session": int.from_bytes(os.urandom(4), "little"),
    }
    if uri.startswith("udp://"):
        return UdpDriver(host, port, **common)
    from shellguide.scenarios.scenario import load_scenario

    path = Path(uri[len("sim://") :])
    scenario = load_scenario(path)  # a ConfigError names the file and field
    from shellguide.frames import unsensed_pushes

    for line in unsensed_pushes(scenario):  # the simulated person pushes where no reading is
        print(f"shellguide: warning: {line}", file=sys.stderr)
    sim = scenario.robot
    if (sim.nq, sim.nv, [s.n_dofs for s in sim.shells.values()]) != (
        robot.nq,
        robot.nv,
        [s.n_dofs for s in robot.shells.values()],
    ) or list(sim.shells) != list(robot.shells):
        raise UsageError(
            f"--driver {uri}: the scenario's robot ({sim.nq} joints, shells "
            f"{list(sim.shells)}) does not match {robot.source} ({robot.nq} joints, "
            f"shells {list(robot.shells)})"
        )
    return SimDriver(path, key=sim_key, **common)


def run_live_command(args: argparse.Namespace) -> int:
    """``shellguide live``."""
    from shellguide import load_robot
    from shellguide.live.csvlog import TickLog
    from shellguide.live.live_config import load_live_config
    from shellguide.live.live_loop import LiveLoop
    from shellguide.live.mcaplog import McapLog
    from shellguide.runtime.signals import StopRequest, stop_on_signals

    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration {args.duration}: must be a number of seconds > 0")
    if args.rate is not None and not (math.isfinite(args.rate) and 0 < args.rate <= 20000):
        raise UsageError(f"--rate {args.rate}: must be a rate in Hz in (0, 20000]")
    for opt, path in (("--log", args.log), ("--summary", args.summary)):
        if path is not None and not path.parent.resolve().is_dir():
            raise UsageError(f"{opt} {path}: directory {path.parent} does not exist")
    robot = load_robot(args.robot)
    settings, config = load_live_config(args.config, robot, rate=args.rate)
    driver = make_driver(args.driver, robot, settings.state_timeout, args)
    stop = StopRequest()
    with stop_on_signals(stop):  # from here on Ctrl-C / SIGTERM brake instead of killing
        try:
            driver.open()
        except OSError as exc:
            raise UsageError(f"--driver {args.driver}: {exc}") from None
        warning = driver.exposure_warning()
        if warning:
            print(warning, file=sys.stderr, flush=True)
        log = None
        try:
            if args.log is not None:
                try:
                    log = (
                        McapLog(args.log, robot, settings.log_flush, settings.rate)
                        if args.log.suffix == ".mcap"
                        else TickLog(args.log, robot, settings.log_flush)
                    )
                except OSError as exc:
                    raise UsageError(
                        f"--log {args.log}: cannot write it ({exc.strerror})"
                    ) from None
                except ImportError:
                    raise UsageError(
                        f"--log {args.log}: an MCAP log needs the mcap package "
                        "(pip install 'shellguide[live]'), or give FILE.csv"
                    ) from None
            loop = LiveLoop(robot, settings, config, driver, log)
            print(
                f"live: {driver.describe()} rate {settings.rate:g} Hz, "
                f"state timeout {settings.state_timeout * 1e3:g} ms",
                file=sys.stderr,
                flush=True,
            )
            summary = loop.run(args.duration, stop)
        finally:
            if log is not None:
                log.close()
            driver.close()
    summary.update(driver.report())
    if args.summary is not None:
        try:
            args.summary.write_text(json.dumps(summary, indent=2) + "\n")
        except OSError as exc:  # the run is over and the robot at rest: say so, exit 2
            print(_format_summary(summary))
            raise UsageError(
                f"--summary {args.summary}: cannot write it ({exc.strerror})"
            ) from None
    print(_format_summary(summary))
    from shellguide.live.events import EXIT_VERDICT

    return 0 if summary["verdict"]["ok"] else EXIT_VERDICT


def _format_summary(s: dict[str, Any]) -> str:
    j, c = s["jitter"], s["compute"]

    def f(d: dict[str, Any], k: str) -> str:
        return "-" if d[k] is None else f"{d[k]:.0f}"

    lines = [
        f"live: {s['ticks']} ticks in {s['elapsed_s']:.2f} s at {s['rate_hz']:g} Hz ({s['end']})",
        f"  jitter  p50/p99/max {f(j, 'p50_us')}/{f(j, 'p99_us')}/{f(j, 'max_us')} us",
        f"  compute p50/p99/max {f(c, 'p50_us')}/{f(c, 'p99_us')}/{f(c, 'max_us')} us",
        f"  deadline misses {s['deadline_misses']} + skipped {s['skipped_ticks']} "
        f"({100 * s['deadline_miss_fraction']:.3f}%), overrun brakes {s['overrun_brakes']}",
        f"  braking ticks {s['braking_ticks']}, watchdog events {s['watchdog_events']}",
        f"  driver {s['driver_counters']}",
    ]
    if "sim_robot" in s:
        lines.append(f"  sim-robot {s['sim_robot'].get('counts')}")
    if s["flags"]:
        lines.append(f"  flags {s['flags']}")
    v = s["verdict"]
    lines.append(
        "live: verdict: ok"
        if v["ok"]
        else f"live: verdict: FAILED: {'; '.join(v['problems'])} (docs/live.md, 'Verdict')"
    )
    return "\n".join(lines)


def run_sim_robot(args: argparse.Namespace) -> int:
    """``shellguide sim-robot``."""
    from shellguide.live.simrobot import write_stats
    from shellguide.scenarios.scenario import load_scenario

    host, _, port_text = args.connect.rpartition(":")
    if not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise UsageError(f"--connect {args.connect!r}: expected HOST:PORT, e.g. 127.0.0.1:47000")
    for opt in ("max_wait", "idle_timeout"):
        value = getattr(args, opt)
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"--{opt.replace('_', '-')} {value}: must be seconds > 0")
    if args.session is not None and not 0 <= args.session < 2**32:
        raise UsageError(f"--session {args.session}: must be an integer in [0, 4294967295]")
    if not 0 <= args.seq_start < 2**64 - 2**32:
        raise UsageError(f"--seq-start {args.seq_start}: must be an integer in [0, 2^64 - 2^32)")
    key = _key(args, host)
    scenario = load_scenario(args.scenario)
    from shellguide.results import dispatch

    dispatch.check(scenario, args.physics)  # a bad physics block: ConfigError, exit 2
    from shellguide.runtime.signals import StopRequest, stop_on_signals

    with stop_on_signals(StopRequest()) as stop:
        stats = _serve(args, scenario, host, int(port_text), key, stop)
    if args.quiet:
        if args.stats is not None:
            args.stats.write_text(json.dumps(stats, indent=2) + "\n")
    else:
        write_stats(stats, args.stats)
    return 0


def _serve(
    args: argparse.Namespace, scenario: Any, host: str, port: int, key: bytes, stop: Any
) -> dict[str, Any]:
    from shellguide.live.simrobot import serve

    return serve(
        scenario,
        host,
        port,
        session=args.session,
        seq_start=args.seq_start,
        max_wait=args.max_wait,
        idle_timeout=args.idle_timeout,
        record=args.record,
        physics=args.physics,
        key=key,
        stop=stop,
    )
