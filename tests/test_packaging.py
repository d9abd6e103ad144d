"""What a non-editable install carries: the scenario and robot files ``reproduce`` runs."""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

import shellguide
from shellguide.cli import PAPER_SCENARIOS, _default_scenarios_dir

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(shellguide.__file__).resolve().parent


def _package_data() -> set[Path]:
    """The files pyproject.toml's package-data globs put into the wheel (inside the package)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["shellguide"]
    return {p.resolve() for pattern in globs for p in PACKAGE.glob(pattern)}


def test_reproduce_reads_its_scenarios_from_inside_the_package() -> None:
    """``reproduce`` looks next to the installed modules, not at a checkout's root."""
    base = _default_scenarios_dir()
    assert base.is_relative_to(PACKAGE)
    shipped = _package_data()
    for name in PAPER_SCENARIOS:
        path = base / name
        assert path.resolve() in shipped, f"{path} is not package data"
        robot = (path.parent / yaml.safe_load(path.read_text())["robot"]).resolve()
        assert robot in shipped, f"{name}'s robot file {robot} is not package data"


def test_every_scenario_and_config_of_the_repository_is_shipped() -> None:
    """The packaged copies are the repository's files (links), so there is one of each."""
    shipped = _package_data()
    for folder in ("scenarios", "configs"):
        for path in (ROOT / folder).glob("*.yaml"):
            assert path.resolve() in shipped, f"{path} is not package data"
