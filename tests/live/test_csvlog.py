"""The live CSV log: shellguide run's columns first, whole rows even when the process is killed."""

from __future__ import annotations

import csv
import math
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from tests.helpers import wait_until

import shellguide as sg
from shellguide.live.csvlog import PAGE, TickLog, header
from shellguide.results.report import timeseries_csv
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import run_method

ROOT = Path(__file__).resolve().parents[2]


def test_columns_are_run_columns_then_live_then_the_two_text_columns(tmp_path: Path) -> None:
    # A scenario that drives every shell of the robot: run's header has every shell's columns.
    text = (
        (ROOT / "scenarios" / "two_shells.yaml")
        .read_text()
        .replace("duration: 2.0", "duration: 0.01")
    )
    (tmp_path / "s.yaml").write_text(text.replace("../configs/", str(ROOT / "configs") + "/"))
    scenario = load_scenario(tmp_path / "s.yaml")
    run_header = timeseries_csv(scenario, run_method(scenario, "qp")).splitlines()[0].split(",")
    live_header = header(scenario.robot)
    numeric = run_header[:-2]
    assert live_header[: len(numeric)] == numeric
    assert live_header[-2:] == run_header[-2:] == ["solver", "active_limits"]
    assert "state_age" in live_header and "compute_time" in live_header


def test_rows_parse_and_nan_where_live_has_no_value(tmp_path: Path, paper_robot: sg.Robot) -> None:
    log = TickLog(tmp_path / "l.csv", paper_robot, flush_interval=10.0)
    row = dict(
        q=[0.0] * 5, qdot=[0.1] * 5, readings={"link3": (0.03, 0.04, 0.1), "link5": None},
        clamped={"link3"}, n_active=1, fallback=False, solve_time=1e-5, qdot_measured=[0.0] * 5,
        live=(7.0, 0.001, 1e-5, 2e-4, 0, 0), scales=[1.0, 0.5], solver="qp/daqp",
        active_limits="joint1:acceleration_upper",
    )  # fmt: skip
    log.row(0.005, **row)  # type: ignore[arg-type]
    log.close()
    rows = list(csv.DictReader((tmp_path / "l.csv").open()))
    assert len(rows) == 1
    r = rows[0]
    assert float(r["deflection_link3"]) == pytest.approx(0.05)
    assert float(r["rotation_link3"]) == pytest.approx(0.1)
    assert r["clamps_link3"] == "1" and math.isnan(float(r["deflection_link5"]))
    assert math.isnan(float(r["psi_deg"])) and r["singularity_scale_link5"] == "0.5"
    assert r["solver"] == "qp/daqp" and r["active_limits"] == "joint1:acceleration_upper"


def test_no_row_straddles_a_page(tmp_path: Path, paper_robot: sg.Robot) -> None:
    log = TickLog(tmp_path / "l.csv", paper_robot, flush_interval=0.0)
    for k in range(300):
        readings = {"link3": (0.01, 0.0, 0.0), "link5": None}
        live = (k, 0.0, 0.0, 0.0, 0, 0)
        log.row(
            k * 1e-3, [0.1] * 5, [0.2] * 5, readings, set(), 0, False, 1e-5, [0.0] * 5, live,
            [1.0, 1.0], "qp/daqp", "",
        )  # fmt: skip
        if k % 7 == 0:
            log.maybe_flush(float(k))
    log.close()
    data = (tmp_path / "l.csv").read_bytes()
    assert len(data) > 10 * PAGE
    for k in range(1, len(data) // PAGE + 1):
        assert data[k * PAGE - 1 : k * PAGE] == b"\n"  # every page ends at a line end
    rows = list(csv.DictReader((tmp_path / "l.csv").open()))  # skips the blank lines
    assert [int(float(r["state_seq"])) for r in rows] == list(range(300))


_WRITER = """
import sys, time
import shellguide as sg
from shellguide.live.csvlog import TickLog
robot = sg.load_robot(sys.argv[1])
log = TickLog(sys.argv[2], robot, flush_interval=0.01)
print("ready", flush=True)
k = 0
while True:
    log.row(k * 1e-3, [0.0] * 5, [0.1] * 5, {"link3": (0.01, 0.0, 0.0), "link5": None}, set(), 0,
            False, 0.0, [0.0] * 5, (k, 0.0, 0.0, 0.0, 0, 0), [1.0, 1.0], "qp/daqp", "")
    log.maybe_flush(time.perf_counter())
    k += 1
"""


def test_killed_process_leaves_whole_rows(tmp_path: Path) -> None:
    path = tmp_path / "killed.csv"
    robot = ROOT / "configs" / "robot_5dof.yaml"
    proc = subprocess.Popen(
        [sys.executable, "-c", _WRITER, str(robot), str(path)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    assert wait_until(lambda: sum(map(bool, path.read_text().splitlines())) > 110)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    text = path.read_text()
    assert text.endswith("\n")
    rows = [r for r in csv.reader(text.splitlines()) if r]  # blank lines pad to page ends
    assert len(rows) > 100
    assert all(len(r) == len(rows[0]) for r in rows)
    seq = [int(float(r[rows[0].index("state_seq")])) for r in rows[1:]]
    assert seq == list(range(len(seq)))
