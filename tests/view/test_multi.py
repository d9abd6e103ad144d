"""A directory of several scenarios' results (the README's ``compare ... --out results/cmp``)
replayed in one page with a scenario selector."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
from tests.helpers import scenario_dict, scenario_writer

from shellguide.cli import main

pytest.importorskip("viser", reason="the view extra (viser) is not installed")

from shellguide.view.multi import MultiReplayApp, load_replays
from shellguide.view.server import start_server
from shellguide.view.view_cli import build_app


def _compare_two(tmp_path: Path) -> Path:
    write = scenario_writer(tmp_path)
    first = write(scenario_dict(name="first"), "first.yaml")
    second = scenario_dict(name="second", initial_q=[0, "pi", 0.3, "pi/2", 0])
    second["methods"] = second["methods"][:2]
    out = tmp_path / "cmp"
    argv = ["compare", str(first), str(write(second, "second.yaml")), "--out", str(out)]
    assert main([*argv, "--no-plots"]) == 0
    return out


def _args(path: Path) -> argparse.Namespace:
    from shellguide.view.view_cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    return parser.parse_args(["view", str(path), "--port", "0"])


def test_the_readmes_compare_output_opens_with_a_scenario_selector(tmp_path: Path) -> None:
    out = _compare_two(tmp_path)
    server, app = build_app(_args(out), start_server)
    try:
        assert isinstance(app, MultiReplayApp)
        assert app.selector is not None and tuple(app.selector.options) == ("first", "second")
        assert app.app.replay.scenario == "first" and len(app.app.methods) == 4
        app.selector.value = "second"  # as the page does
        assert app.scenario == "second"
        assert app.app.replay.scenario == "second" and set(app.app.methods) == {
            "dls",
            "jacobian_transpose",
        }
        assert app.selector.value == "second"  # the rebuilt page shows what it holds
        app.show("first")
        assert app.app.replay.directory == out / "first"
    finally:
        app.close()
        server.stop()


def test_one_scenario_has_no_selector(tmp_path: Path) -> None:
    out = _compare_two(tmp_path)
    replays = load_replays(out / "second")
    assert list(replays) == ["second"]
    server = start_server("127.0.0.1", 0)
    app = MultiReplayApp(server, replays)
    try:
        assert app.selector is None
    finally:
        app.close()
        server.stop()


def test_a_broken_scenario_fails_before_the_server_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _compare_two(tmp_path)
    (out / "second" / "timeseries_dls.csv").unlink()
    assert main(["view", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "second/timeseries_dls.csv: missing" in err
