"""``shellguide live`` / ``sim-robot`` argument and configuration errors: one line, exit 2."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from tests.live.support import write_config

import shellguide as sg
from shellguide.cli import main
from shellguide.live.live_cli import make_driver

ROOT = Path(__file__).resolve().parents[2]
ROBOT = str(ROOT / "configs" / "robot_5dof.yaml")


def _fails(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    assert main(list(argv)) == 2
    return capsys.readouterr().err


def test_bad_driver_uri(capsys: pytest.CaptureFixture[str]) -> None:
    err = _fails(capsys, "live", ROBOT, "--driver", "tcp://x:1")
    assert "expected udp://HOST:PORT or sim://SCENARIO.yaml" in err
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1")
    assert "is not udp://HOST:PORT" in err


def test_bad_rate_and_duration(capsys: pytest.CaptureFixture[str]) -> None:
    assert "--rate -5.0: must be" in _fails(
        capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--rate", "-5"
    )
    assert "--duration 0.0" in _fails(
        capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--duration", "0"
    )


def test_config_errors_name_the_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = tmp_path / "live.yaml"
    cfg.write_text("live:\n  state_timout: 0.1\n")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--config", str(cfg))
    assert f"{cfg}: live.state_timout" in err
    cfg.write_text("live:\n  singularity_lower: 40\n  singularity_hard: 30\n")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--config", str(cfg))
    assert "singularity_hard (30.0) must be greater than singularity_lower (40.0)" in err
    cfg.write_text("controller:\n  solver: magic\n")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--config", str(cfg))
    assert "controller.solver: solver must be one of" in err and "got 'magic'" in err
    cfg.write_text("controller:\n  weights: {link9: {translation: 1}}\n")
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--config", str(cfg))
    assert "controller.weights.link9: unknown shell 'link9'" in err


def test_port_in_use(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        err = _fails(capsys, "live", ROBOT, "--driver", f"udp://127.0.0.1:{port}")
    assert f"cannot listen on udp://127.0.0.1:{port}" in err


def test_sim_scenario_for_another_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    other = tmp_path / "robot.yaml"
    text = (ROOT / "configs" / "robot_5dof.yaml").read_text()
    other.write_text(
        text.split("shells:")[0] + "shells:\n  - {name: link3, link: link3, dofs: [tx, ty]}\n"
    )
    scen = str(ROOT / "scenarios" / "two_shells.yaml")
    err = _fails(capsys, "live", str(other), "--driver", f"sim://{scen}")
    assert "does not match" in err


def test_sim_robot_bad_connect(capsys: pytest.CaptureFixture[str]) -> None:
    scen = str(ROOT / "scenarios" / "two_shells.yaml")
    assert "expected HOST:PORT" in _fails(capsys, "sim-robot", scen, "--connect", "nowhere")


def test_log_that_cannot_be_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "a_directory.csv"
    target.mkdir()
    err = _fails(capsys, "live", ROBOT, "--driver", "udp://127.0.0.1:0", "--log", str(target))
    assert f"--log {target}: cannot write it" in err


def test_listening_beyond_loopback_warns_in_one_line(tmp_path: Path) -> None:
    """Like ``shellguide view --host``: a UDP port other machines can reach is said once."""
    cfg = write_config(tmp_path / "live.yaml")
    cmd = [sys.executable, "-m", "shellguide.cli", "live", ROBOT, "--driver", "udp://0.0.0.0:0"]
    proc = subprocess.Popen([*cmd, "--config", str(cfg)], stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    lines = []
    try:
        for line in proc.stderr:
            lines.append(line)
            if "waiting for the robot" in line:
                break
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=20)
    warnings = [x for x in lines if "warning" in x]
    assert len(warnings) == 1, lines
    assert warnings[0].startswith("live: warning: listening on udp://0.0.0.0:")
    assert "holding the key" in warnings[0] and "network you trust" in warnings[0]
    assert proc.returncode == 0


def test_loopback_and_sim_drivers_do_not_warn() -> None:
    robot = sg.load_robot(ROBOT)
    for uri in (
        "udp://127.0.0.1:0",
        "udp://localhost:0",
        f"sim://{ROOT}/scenarios/two_shells.yaml",
    ):
        assert make_driver(uri, robot, 0.02).exposure_warning() is None
    assert make_driver("udp://10.0.0.5:0", robot, 0.02).exposure_warning() is not None
