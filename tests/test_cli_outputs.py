"""Output paths: checked before the simulation runs, one line and exit 2 when unusable;
leftovers of killed runs do not block the next one (issue 9 item 8)."""

from __future__ import annotations

import errno
import os

import pytest
from tests.helpers import scenario_dict

import shellguide.core.io as io
import shellguide.sim.runner as runner
from shellguide.cli import main
from shellguide.core.io import STAGING_MARK


def _error(capsys: pytest.CaptureFixture[str], argv: list[str], *needles: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any simulation started fails the test: output paths must be checked before it."""

    def forbidden(*args: object, **kwargs: object) -> None:
        raise AssertionError("the simulation ran before --out was checked")

    monkeypatch.setattr(runner, "run_method", forbidden)


def test_out_under_an_existing_file(capsys, write_scenario, tmp_path, no_simulation) -> None:
    (tmp_path / "file").write_text("x")
    argv = ["run", str(write_scenario()), "--out", str(tmp_path / "file" / "sub")]
    _error(capsys, argv, "--out", "cannot write results there")


def test_out_a_dangling_symlink(capsys, write_scenario, tmp_path, no_simulation) -> None:
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere")
    _error(capsys, ["run", str(write_scenario()), "--out", str(link)], "symbolic link to nothing")


def test_out_on_a_file_system_that_refuses_writes(capsys, write_scenario, no_simulation) -> None:
    """/proc refuses new directories (as a read-only or permission-denied location would,
    which root cannot reproduce): one line, exit 2, nothing simulated."""
    _error(capsys, ["run", str(write_scenario()), "--out", "/proc/shellguide-out"], "--out")


def test_write_failure_after_the_run_is_one_line(capsys, write_scenario, tmp_path, monkeypatch):
    """The file system filling up while results are written: exit 2, one line."""

    def full(path: object, data: bytes) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(io, "atomic_write_bytes", full)  # text files and figures write through it
    argv = ["run", str(write_scenario()), "--out", str(tmp_path / "out"), "--no-plots"]
    _error(capsys, argv, "No space left on device")
    assert not (tmp_path / "out" / "short").exists()


def test_leftover_staging_dir_does_not_block_the_next_run(write_scenario, tmp_path) -> None:
    """A killed run's hidden staging directory holds no results: the next run without
    ``--force`` proceeds and removes it (before issue 9 it refused: "not empty")."""
    out = tmp_path / "out"
    leftover = out / f"{STAGING_MARK}short.tmp-abc"
    leftover.mkdir(parents=True)
    (leftover / "summary.json").write_text("{")
    argv = ["run", str(write_scenario()), "--out", str(out), "--no-plots"]
    assert main(argv) == 0
    assert sorted(p.name for p in out.iterdir()) == ["short"]


def test_planted_result_symlink_is_replaced_without_leftovers(write_scenario, tmp_path) -> None:
    """``out/short`` a symlink to another directory: replaced by the results, the link's
    target untouched, no ``.old-`` symlink left behind."""
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (elsewhere / "keep.txt").write_text("mine")
    (out / "short").symlink_to(elsewhere, target_is_directory=True)
    argv = ["run", str(write_scenario()), "--out", str(out), "--no-plots", "--force"]
    assert main(argv) == 0
    assert sorted(p.name for p in out.iterdir()) == ["short"]
    assert not (out / "short").is_symlink() and (out / "short" / "summary.json").is_file()
    assert sorted(p.name for p in elsewhere.iterdir()) == ["keep.txt"]


def test_long_offending_value_is_cut(capsys, write_scenario, tmp_path) -> None:
    """A 100 kB offending value is not repeated whole in the error line."""
    path = write_scenario(scenario_dict(psi={"definition": "x" * 100_000}))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "psi.definition" in err and "chars)" in err, err
    assert len(err) < 1000, len(err)
