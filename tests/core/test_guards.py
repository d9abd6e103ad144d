"""Files and runs too large to handle end in a one-line error, exit 2 (issue 9 item 8)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from tests.helpers import scenario_dict

from shellguide.cli import main
from shellguide.core.guards import MAX_FILE_BYTES, MAX_TICKS, repeated


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], *needles: str) -> str:
    """``main(argv)`` exits 2 with a short message (no traceback) containing ``needles``."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert len(err) < 1500, len(err)
    for needle in needles:
        assert needle in err, err
    return err


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    return path


def _run(path: Path, tmp_path: Path, *extra: str) -> list[str]:
    return ["run", str(path), "--out", str(tmp_path / "out"), "--no-plots", *extra]


def test_deeply_nested_lists_are_a_config_error(capsys, tmp_path) -> None:
    """``initial_q`` nested 500 deep (about 1 kB): RecursionError traceback before issue 9."""
    text = yaml.safe_dump(scenario_dict()).replace(
        "initial_q:", "initial_q: " + "[" * 500 + "]" * 500 + "\nold_initial_q:", 1
    )
    _one_line_error(capsys, _run(_write(tmp_path, text), tmp_path), "nested deeper than")


@pytest.mark.parametrize(
    "expression",
    ["-" * 990 + "1", "+".join(["pi"] * 991), "-" * 100_000 + "1"],
    ids=["990_minus", "991_terms", "100k_minus"],
)
def test_number_string_bombs_are_a_config_error(capsys, tmp_path, expression: str) -> None:
    """Number strings that hit the recursion limit or a MemoryError in the expression parser
    (before issue 9), and a 100 kB value, give a short message naming the field."""
    path = _write(tmp_path, yaml.safe_dump(scenario_dict(dt=expression)))
    _one_line_error(capsys, _run(path, tmp_path), "dt", "at most 100 characters")


def test_file_over_the_size_limit_is_refused_before_parsing(capsys, tmp_path, monkeypatch) -> None:
    """A file over MAX_FILE_BYTES (a 50 MB ``initial_q`` took minutes and 3.6 GB before) is
    refused by its size, unread; ``SHELLGUIDE_MAX_FILE_BYTES`` sets the limit."""
    text = yaml.safe_dump(scenario_dict()) + "# " + "x" * MAX_FILE_BYTES + "\n"
    big = tmp_path / "big.yaml"
    big.write_text(text)
    _one_line_error(capsys, _run(big, tmp_path), "bytes", "SHELLGUIDE_MAX_FILE_BYTES")
    small = _write(tmp_path, yaml.safe_dump(scenario_dict()))
    monkeypatch.setenv("SHELLGUIDE_MAX_FILE_BYTES", "100")
    _one_line_error(capsys, _run(small, tmp_path), "more than the 100 bytes")
    monkeypatch.delenv("SHELLGUIDE_MAX_FILE_BYTES")
    assert main(_run(small, tmp_path)) == 0


@pytest.mark.parametrize("setting", ["lots", "-5", "0", "1.5", ""])
def test_invalid_max_file_bytes_setting_is_one_line(capsys, tmp_path, monkeypatch, setting) -> None:  # type: ignore[no-untyped-def]
    """An invalid ``SHELLGUIDE_MAX_FILE_BYTES`` was ignored silently (issue 21 item 9)."""
    small = _write(tmp_path, yaml.safe_dump(scenario_dict()))
    monkeypatch.setenv("SHELLGUIDE_MAX_FILE_BYTES", setting)
    err = _one_line_error(capsys, _run(small, tmp_path), "SHELLGUIDE_MAX_FILE_BYTES", ">= 1")
    assert err.count("\n") == 1


@pytest.mark.parametrize(("duration", "dt"), [(1e12, 0.001), (0.02, 1e-12), (1e5, 0.001)])
def test_too_many_ticks_are_refused_before_running(capsys, tmp_path, duration, dt) -> None:
    """``duration: 1e12`` or ``dt: 1e-12`` allocated petabytes up front, ``duration: 1e5`` ran
    for hours (before issue 9): refused, naming ``duration`` and the override."""
    path = _write(tmp_path, yaml.safe_dump(scenario_dict(duration=duration, dt=dt)))
    _one_line_error(capsys, _run(path, tmp_path), "duration", f"limit of {MAX_TICKS}")


def test_max_ticks_overrides_the_cap(capsys, tmp_path) -> None:
    path = _write(tmp_path, yaml.safe_dump(scenario_dict(duration=0.02)))  # 20 ticks
    _one_line_error(capsys, _run(path, tmp_path, "--max-ticks", "10"), "limit of 10")
    assert main(_run(path, tmp_path, "--max-ticks", "20")) == 0


def test_many_method_names_are_checked_in_linear_time(capsys, tmp_path) -> None:
    """2,000 method names, one repeated (20,000 took 66 s of ``list.count`` before issue 9):
    the duplicate is reported. ``repeated`` compares each name with a hash lookup, not with
    every other name."""
    methods = [{"name": f"m{k}", "controller": {"solver": "dls"}} for k in range(2000)]
    methods.append({"name": "m7", "controller": {"solver": "dls"}})
    path = _write(tmp_path, yaml.safe_dump(scenario_dict(methods=methods)))
    _one_line_error(capsys, _run(path, tmp_path), "repeated: ['m7']")

    class Name(str):
        comparisons = 0

        def __eq__(self, other: object) -> bool:
            Name.comparisons += 1
            return str.__eq__(self, other)

        __hash__ = str.__hash__

    names = [Name(f"n{k}") for k in range(2000)] + [Name("n3")]
    assert repeated(names) == ["n3"]
    assert Name.comparisons < 10 * len(names)  # list.count per name: ~4,000,000


def test_run_too_large_for_memory_is_one_line(capsys, tmp_path) -> None:
    """The cap raised far beyond memory (``--max-ticks`` 10**13, 10**12 ticks): the history
    cannot be allocated; one line, exit 2, instead of a MemoryError traceback."""
    path = _write(tmp_path, yaml.safe_dump(scenario_dict(duration=1e9, dt=0.001)))
    _one_line_error(capsys, _run(path, tmp_path, "--max-ticks", str(10**13)), "out of memory")
