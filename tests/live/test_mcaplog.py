"""Issue 22 item 9: a live log a person can use: MCAP, crash-safe, exported to CSV without
padding, replayed by ``view``."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import shellguide as sg
from shellguide.live.csvlog import header
from shellguide.live.mcaplog import McapLog, export_csv, read_ticks
from shellguide.view.data import load_replay


def _write(path: Path, robot: sg.Robot, ticks: int, close: bool = True) -> McapLog:
    log = McapLog(path, robot, flush_interval=0.0, rate=200.0)
    for k in range(ticks):
        readings = {"link3": (0.01, 0.0, 0.0), "link5": None}
        live = (k, 0.0, 0.0, 0.0, 0, 0)
        q = [0.0, np.pi, 0.0, np.pi / 2, 0.01 * k]
        log.row(
            k * 5e-3, q, [0.2] * 5, readings, set(), 0, False, 1e-5, [0.0] * 5, live,
            [1.0, 1.0], "qp/daqp", "",
        )  # fmt: skip
        log.maybe_flush(float(k))
    if close:
        log.close()
    return log


def test_every_column_per_tick_and_a_csv_without_padding(
    tmp_path: Path, paper_robot: sg.Robot
) -> None:
    _write(tmp_path / "run.mcap", paper_robot, 50)
    meta, rows = read_ticks(tmp_path / "run.mcap")
    assert meta["rate_hz"] == "200" and meta["robot"].endswith("robot_5dof.yaml")
    assert len(rows) == 50 and list(rows[0]) == header(paper_robot)
    assert rows[3]["state_seq"] == 3 and rows[3]["deflection_link5"] is None  # NaN: null
    assert export_csv(tmp_path / "run.mcap", tmp_path / "run.csv") == 50
    lines = (tmp_path / "run.csv").read_text().splitlines()
    assert len(lines) == 51 and all(lines)  # no blank lines
    r = list(csv.DictReader(lines))[7]
    assert float(r["q_joint5"]) == pytest.approx(0.07) and r["solver"] == "qp/daqp"


def test_a_killed_run_leaves_every_flushed_tick(tmp_path: Path, paper_robot: sg.Robot) -> None:
    """No summary, no footer (the process was killed), and half a record at the end."""
    path = tmp_path / "run.mcap"
    _write(path, paper_robot, 40, close=False)
    data = path.read_bytes()
    path.write_bytes(data[:-25])  # the kill landed inside the last record's write
    _, rows = read_ticks(path)
    assert [r["state_seq"] for r in rows] == list(range(39))


def test_view_replays_a_live_log(tmp_path: Path, paper_robot: sg.Robot) -> None:
    _write(tmp_path / "run.mcap", paper_robot, 30)
    replay = load_replay(tmp_path / "run.mcap")
    run = replay.runs["live"]
    assert run.n_ticks == 30 and run.q.shape == (30, 5)
    assert run.q[10, 4] == pytest.approx(0.1) and replay.robot.name == paper_robot.name
    assert run.readings["link3"][0, 0] == pytest.approx(0.01)


def test_live_writes_an_mcap_log(tmp_path: Path) -> None:
    from tests.live.support import finish, run_client, start_live

    log = tmp_path / "run.mcap"
    live, port = start_live(tmp_path, "--log", str(log), "--duration", "0.4")
    client = run_client(tmp_path, "push", port, "robot", "--push-time", "2", "--until-final")
    status, _, err = finish(live)
    assert status == 0, err
    assert client.wait(timeout=20) == 0
    _, rows = read_ticks(log)
    assert len(rows) > 20 and any(r["qdot_joint1"] for r in rows)


def test_live_export_writes_the_csv_from_the_command_line(
    tmp_path: Path, paper_robot: sg.Robot, capsys: pytest.CaptureFixture[str]
) -> None:
    from shellguide.cli import main

    _write(tmp_path / "run.mcap", paper_robot, 20)
    out = tmp_path / "run.csv"
    assert main(["live-export", str(tmp_path / "run.mcap"), "--csv", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}: 20 ticks"
    rows = list(csv.DictReader(out.read_text().splitlines()))
    assert len(rows) == 20 and float(rows[4]["q_joint5"]) == pytest.approx(0.04)


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (None, "not found"),
        (b"t,q_joint1\n0,0\n", "not an MCAP file"),
        (b"\x89MCAP0\r\n" + b"\x00garbage" * 20, "no tick messages"),
    ],
)
def test_live_export_of_a_missing_or_garbled_log_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes | None, expected: str
) -> None:
    from shellguide.cli import main

    log = tmp_path / "run.mcap"
    if content is not None:
        log.write_bytes(content)
    assert main(["live-export", str(log), "--csv", str(tmp_path / "out.csv")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"shellguide: error: LOG: {log}")
    assert expected in err[0]
    assert not (tmp_path / "out.csv").exists()


def test_live_export_to_a_missing_directory_is_one_line(
    tmp_path: Path, paper_robot: sg.Robot, capsys: pytest.CaptureFixture[str]
) -> None:
    from shellguide.cli import main

    _write(tmp_path / "run.mcap", paper_robot, 5)
    out = tmp_path / "no_dir" / "run.csv"
    assert main(["live-export", str(tmp_path / "run.mcap"), "--csv", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("shellguide: error: ") and "no_dir" in err[0]
