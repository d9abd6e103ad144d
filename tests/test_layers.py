"""The package's layering rule (docs/architecture.md): import-linter's contracts, no import-time
side effect."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_LINT = "import sys; from importlinter.cli import lint_imports_command as c; sys.exit(c())"

# Imports every module of the package in a fresh process and prints what changed in os.environ.
_IMPORT_ALL = """
import importlib, json, os, pkgutil, sys
before = dict(os.environ)
import shellguide
failed = []
for info in pkgutil.walk_packages(shellguide.__path__, "shellguide."):
    importlib.import_module(info.name)
after = dict(os.environ)
changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
print(json.dumps(changed))
"""


def test_the_import_contracts_of_pyproject_hold() -> None:
    """``lint-imports`` with pyproject.toml's contracts: every layer imports only downward."""
    proc = subprocess.run(
        [sys.executable, "-c", _LINT, "--config", str(ROOT / "pyproject.toml")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout


def test_importing_any_module_changes_nothing_in_the_environment() -> None:
    """No side effect at import: not even ``MUJOCO_GL`` (the command line sets that on start)."""
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    proc = subprocess.run(
        [sys.executable, "-c", _IMPORT_ALL],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.splitlines()[-1]) == []
