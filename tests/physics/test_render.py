"""Offscreen pictures: a real image where EGL/OSMesa works, one line where none does."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mujoco
import pytest
from tests.physics.helpers import physics_dict, scenario, write

from shellguide.cli import main
from shellguide.physics.physics_runner import run_physics


def test_cli_renders_frames_in_a_fresh_process(tmp_path: Path) -> None:
    """As a user runs it: MUJOCO_GL defaults to egl without a display (this machine has EGL)."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    path = write(tmp_path, physics_dict(duration=0.02, methods=physics_dict()["methods"][:1]))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "shellguide.cli",
            "run",
            str(path),
            "--out",
            str(tmp_path / "o"),
            "--render",
            "2",
            "--no-plots",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    frames = tmp_path / "o" / "phys" / "frames_dls.png"
    skipped = [x for x in proc.stdout.splitlines() if x.startswith("rendering skipped:")]
    assert frames.exists() != bool(skipped)  # a picture, or exactly one line saying why not
    if frames.exists():
        assert frames.read_bytes().startswith(b"\x89PNG") and frames.stat().st_size > 5000


def test_frames_are_evenly_spaced_snapshots(tmp_path: Path) -> None:
    r = run_physics(scenario(tmp_path, duration=0.02), "dls", frames=3)
    assert [k for k, *_ in r.frames] == [0, 10, 19]
    assert all(q.shape == (r.physics_model.model.nq,) for _, q, *_ in r.frames)  # type: ignore[union-attr]
    assert run_physics(scenario(tmp_path, duration=0.02), "dls").frames == []


def test_no_backend_is_one_line_and_the_run_still_completes(
    capsys, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_gl(*args: object, **kwargs: object) -> None:
        raise mujoco.FatalError("gladLoadGL error")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    path = write(tmp_path, physics_dict(duration=0.02, methods=physics_dict()["methods"][:1]))
    argv = ["compare", str(path), "--out", str(tmp_path / "o"), "--render", "2", "--no-plots"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    lines = [x for x in out.splitlines() if "rendering skipped" in x]
    assert len(lines) == 1 and "libegl1" in lines[0] and "gladLoadGL error" in lines[0]
    assert (tmp_path / "o" / "phys" / "summary.json").exists()
    assert not list((tmp_path / "o" / "phys").glob("frames_*.png"))
