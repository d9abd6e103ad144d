"""tools/relayout.py's mapping and rewriting (the moves themselves run once, on merged main)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]


def _load() -> ModuleType:
    spec = importlib.util.spec_from_file_location("relayout", ROOT / "tools" / "relayout.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


R = _load()
TABLE = R.mapping()
PATHS = R.file_moves()


def rewrite(text: str) -> str:
    return str(R.rewrite_text(text, TABLE, PATHS))


def test_new_module_names_are_unique_and_never_start_with_an_old_one() -> None:
    """Unique leaf names; no new name begins with an old one, so a second run changes nothing."""
    new = [n for n in R.MODULES.values() if n.startswith("shellguide.")]
    leaves = [n.rsplit(".", 1)[1] for n in new]
    assert len(leaves) == len(set(leaves))
    for name in set(R.MODULES.values()) | set(R.REMOVED.values()):
        parts = name.split(".")
        prefixes = {".".join(parts[:k]) for k in range(2, len(parts) + 1)}
        assert not prefixes & set(TABLE), name


def test_every_target_package_is_in_a_layer() -> None:
    named = {t.strip(" ()") for layer in R.LAYERS for t in layer.split("|")}
    for name in R.MODULES.values():
        if name.startswith("shellguide."):
            assert name.split(".")[1] in named, name
    assert set(R.PACKAGES) <= named


def test_from_imports_of_modules_move_with_them() -> None:
    text = (
        "from shellguide import fastpath  # noqa: F401\n"
        "from shellguide import Controller, loading as ld\n"
        "    from shellguide.physics import config, model\n"
        "from shellguide.config import (\n    ShellSpec,\n    load_yaml,\n)\n"
    )
    assert rewrite(text) == (
        "from shellguide.core import fastpath  # noqa: F401\n"
        "from shellguide import Controller\nfrom shellguide.model import loading as ld\n"
        "    from shellguide.physics import model\n"
        "    from shellguide.scenarios import physics_spec as config\n"
        "from shellguide.model.robot_file import (\n    ShellSpec,\n    load_yaml,\n)\n"
    )


def test_dotted_strings_whole_components_only() -> None:
    text = (
        'mock.patch("shellguide.physics.runner._read")\n'
        "python -m shellguide.sim.sensitivity --out x\n"
        "import shellguide.scenario as sc\n"
        "from shellguide.controller import StepResult\n"
        "shellguide.control.controller shellguide.scenarios shellguide.sim.runner\n"
        ":mod:`shellguide.view.browser`\n"
    )
    assert rewrite(text) == (
        'mock.patch("shellguide.physics.physics_runner._read")\n'
        "python -m benchmarks.sensitivity --out x\n"
        "import shellguide.scenarios.scenario as sc\n"
        "from shellguide.control import StepResult\n"
        "shellguide.control.controller shellguide.scenarios shellguide.sim.runner\n"
        ":mod:`tests.view.browser`\n"
    )


def test_file_paths_and_tests_follow_their_modules() -> None:
    assert PATHS["tests/test_export.py"] == "tests/model/test_export.py"
    assert PATHS["tests/physics/test_runner.py"] == "tests/physics/test_physics_runner.py"
    assert PATHS["tests/sim/test_sensitivity.py"] == "tests/benchmarks/test_sensitivity.py"
    assert PATHS["src/shellguide/view/probe.py"] == "tests/view/probe.py"
    text = "see src/shellguide/config.py, shellguide/physics/config.py and tests/test_paths.py"
    assert rewrite(text) == (
        "see src/shellguide/model/robot_file.py, shellguide/scenarios/physics_spec.py and "
        "tests/hand/test_paths.py"
    )


def test_rewriting_twice_is_rewriting_once() -> None:
    text = "\n".join(f"from {o} import x\n'{o}.y'\n{R.module_file(o)}" for o in TABLE)
    once = rewrite(text)
    assert rewrite(once) == once
    assert "shellguide.config" not in once.split()


def test_contracts_block_is_replaced_in_place_and_is_toml() -> None:
    before = "[project]\nname = 'x'\n\n" + R.BEGIN + "\nold\n" + R.END + "\n\n[tool.ruff]\n"
    after = R.write_contracts(before)
    assert R.write_contracts(after) == after
    assert "old" not in after and after.endswith("[tool.ruff]\n")
    config = tomllib.loads(after)["tool"]["importlinter"]
    assert config["contracts"][0]["layers"][0] == "cli"
    assert R.write_contracts("[project]\n").count(R.BEGIN) == 1


def test_long_docstring_and_comment_lines_wrap_code_does_not() -> None:
    long = "word " * 25
    text = f'def f() -> None:\n    """{long}end."""\n    # {long}\n    x = "{long}"\n'
    out = R.wrap_long_lines(text)
    assert all(len(line) <= 100 for line in out.splitlines()[:4])
    assert out.splitlines()[-1] == f'    x = "{long}"'
    compile(out, "x", "exec")
