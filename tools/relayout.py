"""Move shellguide into its layers (docs/architecture.md); run once at the repository root.

    python tools/relayout.py            # move, rewrite, write the contracts, then ruff --fix
    python tools/relayout.py --dry-run  # print what it would do (nothing once it is done)

Idempotent: a done move (source gone, target there) is skipped and no new name starts with an
old one. Every move is a ``git mv``; unknown modules stay where they are, and one at the top
level is reported (the ``exhaustive`` layers contract fails until LAYERS places it). One mapping
(old dotted module -> new) rewrites src/, tests/, benchmarks/, examples/, docs/, README.md,
Makefile and pyproject.toml: ``from shellguide.x import y``, ``import shellguide.x``, ``from
shellguide import x`` of a module, dotted strings (``mock.patch`` targets, ``python -m``,
``:mod:``) and file paths (``src/shellguide/x.py``, ``tests/test_x.py``); tests move with their
modules, so the test tree mirrors the source tree. Not shipped: tools/ is outside the package.
"""

from __future__ import annotations

import argparse
import io
import re
import shutil
import subprocess
import sys
import tokenize
from collections.abc import Iterable
from pathlib import Path

#: New packages and their one-line docstrings.
PACKAGES = {
    "core": "Foundations every layer may use: errors, number checks, guards, diagnostics, files.",
    "model": "The robot: DH rows or URDF, shells, the Pinocchio model, kinematics, its files.",
    "hand": "The person's hand: paths in the shell frame or the world, the input kinds (eq. 30).",
    "scenarios": "Scenario files: schema, hand inputs, dotted overrides, the physics block.",
    "results": "Results on disk: time series, summaries, figures, the CLI's scenario options.",
}

_S = "shellguide."
#: Old dotted module -> new dotted module (a package's modules not listed stay where they are).
MODULES: dict[str, str] = {
    **{_S + m: _S + "core." + m for m in ("errors", "numbers", "guards", "diagnostics")},
    **{_S + m: _S + "core." + m for m in ("fastpath", "exposure", "io")},
    **{_S + m: _S + "model." + m for m in ("dh", "urdf", "robot", "shells", "kinematics")},
    **{_S + m: _S + "model." + m for m in ("loading", "export")},
    _S + "config": _S + "model.robot_file",
    _S + "shaping": _S + "tasks.shaping",
    _S + "tasks.base": _S + "tasks.task",
    _S + "limits.base": _S + "limits.limit",
    _S + "solvers.protocol": _S + "solvers.backend_protocol",
    _S + "control.config": _S + "control.controller_config",
    _S + "paths": _S + "hand.paths",
    _S + "sim.inputs": _S + "hand.inputs",
    _S + "scenario": _S + "scenarios.scenario",
    _S + "input_spec": _S + "scenarios.input_spec",
    _S + "overrides": _S + "scenarios.overrides",
    _S + "physics.config": _S + "scenarios.physics_spec",
    **{_S + "physics." + m: _S + "physics.physics_" + m for m in ("metrics", "runner", "plots")},
    _S + "report": _S + "results.report",
    _S + "plots": _S + "results.plots",
    _S + "cli_scenarios": _S + "results.cli_scenarios",
    **{_S + "live." + m: _S + "live.live_" + m for m in ("cli", "config", "loop")},
    _S + "live.protocol": _S + "live.wire_protocol",
    **{_S + "view." + m: _S + "view.view_" + m for m in ("cli", "errors", "loop", "plots")},
    _S + "sweep.cli": _S + "sweep.sweep_cli",
    # Tooling and studies leave the package.
    _S + "view.browser": "tests.view.browser",
    _S + "view.probe": "tests.view.probe",
    _S + "sim.sensitivity": "benchmarks.sensitivity",
}

#: Modules removed (a re-export kept for old code), with what their references become.
REMOVED = {_S + "controller": _S + "control"}

#: Test files whose name is not ``test_<module>.py`` of a moved module.
TEST_MOVES = {
    "tests/test_controller.py": "tests/control/test_controller_api.py",
    "tests/test_limits_intersection.py": "tests/limits/test_intersection.py",
}

#: Literal fix-ups after the moves: (file, old text, new text).
FIXUPS = (
    ("benchmarks/sensitivity.py", "parents[3]", "parents[1]"),
    (
        "docs/reproduction.md",
        "`sim/sensitivity.py` (the study above)",
        "`benchmarks/sensitivity.py` (the study above)",
    ),
    (
        "docs/architecture.md",
        "This page describes the package as `tools/relayout.py` lays it out. Until the script has "
        "run on a\ncheckout, the modules still sit at their old places; its `MODULES` table gives "
        "the old name of\nevery module below.\n\n",
        "",
    ),
    (
        "docs/api.md",
        "`shellguide.control` re-exports the controller names for code written before the split."
        "\n\n",
        "",
    ),
)

#: The layers, top to bottom; ``|`` separates independent siblings, ``(x)`` is optional.
LAYERS = (
    "cli",
    "live | view | sweep",
    "(runtime)",
    "results",
    "physics",
    "sim",
    "scenarios",
    "control | hand",
    "solvers",
    "tasks | limits",
    "(geometry)",
    "model",
    "core",
)

#: Type-only imports closing a cycle (a summary names its runner's type; issue 19 item 2).
TYPE_ONLY_CYCLES = (
    "shellguide.sim.metrics -> shellguide.sim.runner",
    "shellguide.physics.physics_metrics -> shellguide.physics.physics_runner",
)

BEGIN, END = "# >>> import contracts", "# <<< import contracts"
TEXT_ROOTS = ("src", "tests", "benchmarks", "examples", "docs")
TEXT_FILES = ("README.md", "Makefile", "pyproject.toml")
SUFFIXES = {".py", ".md", ".toml", ".yaml", ".yml", ".cfg", ".txt", ".ini"}
SELF = {"tools/relayout.py", "tests/tools/test_relayout.py"}

_DOTTED = re.compile(r"(?<![\w.])shellguide(?:\.[A-Za-z_]\w*)+")
_FROM = re.compile(
    r"^(?P<indent>[ \t]*)from[ \t]+(?P<pkg>shellguide(?:\.\w+)*)[ \t]+import[ \t]+"
    r"(?P<names>\([^)]*\)|[^\n]*)",
    re.MULTILINE,
)
_PATH = re.compile(r"(?<![\w/.])(?:src/)?shellguide/[\w/]+\.py|(?<![\w/.])tests/[\w/]+\.py")


def mapping() -> dict[str, str]:
    """Every old dotted name -> its new one (moves and removed modules)."""
    return {**MODULES, **REMOVED}


def module_file(dotted: str) -> str:
    """``shellguide.a.b`` -> ``src/shellguide/a/b.py``; ``tests.x`` -> ``tests/x.py``."""
    rel = dotted.replace(".", "/") + ".py"
    return "src/" + rel if dotted.startswith(_S) else rel


def test_file(dotted: str) -> str | None:
    """Where the tests of a module live: ``tests/<package path>/test_<name>.py``."""
    parts = dotted.split(".")
    if parts[0] == "shellguide":
        return "/".join(["tests", *parts[1:-1], f"test_{parts[-1]}.py"])
    if parts[0] == "benchmarks":
        return f"tests/benchmarks/test_{parts[-1]}.py"
    return None  # tooling moved into tests/ keeps its tests where they are


def file_moves() -> dict[str, str]:
    """Every file move: modules, then their tests (old path -> new path)."""
    moves = {module_file(o): module_file(n) for o, n in MODULES.items()}
    for old, new in MODULES.items():
        old_test, new_test = test_file(old), test_file(new)
        if old_test and new_test and old_test != new_test:
            moves[old_test] = new_test
    moves.update(TEST_MOVES)
    return moves


def rename_dotted(name: str, table: dict[str, str]) -> str:
    """``name`` with its longest old-module prefix (whole components) replaced."""
    parts = name.split(".")
    for k in range(len(parts), 1, -1):
        new = table.get(".".join(parts[:k]))
        if new is not None:
            return ".".join([new, *parts[k:]])
    return name


def _split_names(names: str) -> tuple[list[str], str]:
    """The imported names of ``a, b as c`` or ``(a,\n b)``, and a trailing ``# comment``."""
    body, comment = names, ""
    if not body.lstrip().startswith("(") and "#" in body:
        body, comment = body.split("#", 1)
        comment = "  #" + comment
    body = "\n".join(line.split("#", 1)[0] for line in body.strip().strip("()").splitlines())
    return [n.strip() for n in body.replace("\n", ",").split(",") if n.strip()], comment


def _rewrite_from(match: re.Match[str], table: dict[str, str]) -> str:
    """``from pkg import a, b``: names that are moved modules go to their new package."""
    pkg, indent = match["pkg"], match["indent"]
    names, comment = _split_names(match["names"])
    if not any(f"{pkg}.{n.partition(' as ')[0].strip()}" in table for n in names):
        return match[0]
    kept: list[str] = []
    lines: list[str] = []
    for item in names:
        name, _, alias = (s.strip() for s in item.partition(" as "))
        target = table.get(f"{pkg}.{name}")
        if target is None:
            kept.append(item)
            continue
        parent, leaf = target.rsplit(".", 1)
        local = alias or name
        rename = f" as {local}" if local != leaf else ""
        lines.append(f"{indent}from {parent} import {leaf}{rename}")
    if kept:
        lines.insert(0, f"{indent}from {pkg} import {', '.join(kept)}")
    lines[0] += comment
    return "\n".join(lines)


def rewrite_text(text: str, table: dict[str, str], paths: dict[str, str]) -> str:
    """Every reference of ``text`` to an old module or file, rewritten to the new one."""
    text = _FROM.sub(lambda m: _rewrite_from(m, table), text)
    text = _DOTTED.sub(lambda m: rename_dotted(m[0], table), text)

    def path(m: re.Match[str]) -> str:
        src = m[0].startswith("src/")
        key = m[0] if m[0].startswith("tests/") else "src/" + m[0].removeprefix("src/")
        new = paths.get(key)
        if new is None:
            return m[0]
        return new if src or not new.startswith("src/") else new.removeprefix("src/")

    return _PATH.sub(path, text)


def _prose_rows(text: str) -> dict[int, str]:
    """Rows (0-based) of docstrings and comment lines, each with its continuation prefix."""
    rows: dict[int, str] = {}
    lines = text.splitlines()
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.COMMENT and lines[tok.start[0] - 1].lstrip().startswith("#"):
            line = lines[tok.start[0] - 1]
            rows[tok.start[0] - 1] = line[: len(line) - len(line.lstrip())] + "# "
        elif tok.type == tokenize.STRING and tok.string.lstrip("rbuRBU")[:3] in ('"""', "'''"):
            first = lines[tok.start[0] - 1]
            indent = first[: len(first) - len(first.lstrip())]
            start = tok.start[0] - (0 if first.lstrip() == tok.string.splitlines()[0] else -1)
            for row in range(start - 1, tok.end[0]):
                rows[row] = indent
    return rows


def wrap_long_lines(text: str, limit: int = 100) -> str:
    """Docstring and comment lines that a longer module name pushed past ``limit``, wrapped."""
    try:
        rows = _prose_rows(text)
    except (tokenize.TokenError, SyntaxError, IndentationError):
        return text
    out: list[str] = []
    for row, line in enumerate(text.split("\n")):
        prefix = rows.get(row)
        while prefix is not None and len(line) > limit and "noqa" not in line:
            cut = line.rfind(" ", len(prefix) + 1, limit + 1)
            if cut <= len(prefix):
                break
            out.append(line[:cut].rstrip())
            line = prefix + line[cut + 1 :]
        out.append(line)
    return "\n".join(out)


def contracts_block() -> str:
    """The import-linter contracts of the layered package (between the markers)."""
    layers = "\n".join(f'    "{layer}",' for layer in LAYERS)
    ignored = "\n".join(f'    "{i}",' for i in TYPE_ONLY_CYCLES)
    return f"""{BEGIN} (tools/relayout.py writes this block; docs/architecture.md)
[tool.importlinter]
root_package = "shellguide"

[[tool.importlinter.contracts]]
name = "each layer imports only the layers below it"
type = "layers"
containers = ["shellguide"]
exhaustive = true
layers = [
{layers}
]

[[tool.importlinter.contracts]]
name = "no import cycle between the modules (or packages) of one package"
type = "acyclic_siblings"
ancestors = ["shellguide"]
ignored_imports = [
{ignored}
]
unmatched_ignored_imports_alerting = "none"
{END}"""


def write_contracts(pyproject: str) -> str:
    """pyproject.toml's text with the contracts block replaced (or appended)."""
    block = contracts_block()
    start, end = pyproject.find(BEGIN), pyproject.find(END)
    if start >= 0 and end > start:
        return pyproject[:start] + block + pyproject[end + len(END) :]
    return pyproject.rstrip("\n") + "\n\n" + block + "\n"


def _git(*args: str, dry: bool) -> None:
    print("git", *args)
    if not dry:
        subprocess.run(["git", *args], check=True)


def move_files(root: Path, dry: bool) -> None:
    """``git mv`` every known file whose target is not there yet."""
    for pkg, doc in PACKAGES.items():
        init = root / "src/shellguide" / pkg / "__init__.py"
        if not init.exists():
            print("create", init.relative_to(root))
            if not dry:
                init.parent.mkdir(parents=True, exist_ok=True)
                init.write_text(f'"""{doc}"""\n')
                _git("add", str(init.relative_to(root)), dry=dry)
    for old, new in file_moves().items():
        src, dst = root / old, root / new
        if src.exists() and dst.exists():
            raise SystemExit(f"relayout: both {old} and {new} exist; merge them by hand")
        if src.exists():
            if not dry:
                dst.parent.mkdir(parents=True, exist_ok=True)
            _git("mv", old, new, dry=dry)
    for old in REMOVED:
        if (root / module_file(old)).exists():
            _git("rm", "-q", module_file(old), dry=dry)


def text_files(root: Path) -> Iterable[Path]:
    """The files whose references are rewritten (tracked or new, never .venv or results)."""
    for top in TEXT_ROOTS:
        for path in sorted((root / top).rglob("*")):
            rel = path.relative_to(root).as_posix()
            skip = rel in SELF or ".egg-info" in rel or "__pycache__" in rel
            if path.is_file() and path.suffix in SUFFIXES and not skip:
                yield path
    for name in TEXT_FILES:
        if (root / name).is_file():
            yield root / name


def rewrite_files(root: Path, dry: bool) -> None:
    """Rewrite the references, apply the fix-ups and write the contracts."""
    table, paths = mapping(), file_moves()
    for path in text_files(root):
        old = path.read_text()
        new = rewrite_text(old, table, paths)
        if path.suffix == ".py" and new != old:
            new = wrap_long_lines(new)
        if path.name == "pyproject.toml":
            new = write_contracts(new)
        if new != old:
            print("rewrite", path.relative_to(root))
            if not dry:
                path.write_text(new)
    for rel, before, after in FIXUPS:
        path = root / rel
        if path.is_file() and before in (text := path.read_text()):
            print("fix-up", rel)
            if not dry:
                path.write_text(text.replace(before, after))


def unplaced(root: Path) -> list[str]:
    """Top-level modules or packages of src/shellguide that no layer names."""
    named = {t.strip(" ()") for layer in LAYERS for t in layer.split("|")}
    found = {p.stem for p in (root / "src/shellguide").glob("*.py") if p.stem != "__init__"}
    found |= {p.parent.name for p in (root / "src/shellguide").glob("*/__init__.py")}
    return sorted(found - named)


def main(argv: list[str] | None = None) -> int:
    """Command line; returns 1 if a top-level module is left outside the layers."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dry-run", action="store_true", help="print, change nothing")
    args = parser.parse_args(argv)
    root = Path.cwd()
    if not (root / "src/shellguide/__init__.py").is_file() or not (root / ".git").exists():
        raise SystemExit("relayout: run me at the root of a shellguide git checkout")
    move_files(root, args.dry_run)
    rewrite_files(root, args.dry_run)
    ruff = shutil.which("ruff") or str(Path(sys.executable).parent / "ruff")
    if not args.dry_run and Path(ruff).exists():
        targets = [t for t in ("src", "tests", "benchmarks", "examples") if (root / t).is_dir()]
        subprocess.run([ruff, "check", "--select", "I", "--fix", "-q", *targets], check=False)
        subprocess.run([ruff, "format", "-q", *targets], check=False)
    left = unplaced(root)
    if left:
        print(f"relayout: top-level modules in no layer: {', '.join(left)}; add them to LAYERS")
    return 1 if left else 0


if __name__ == "__main__":
    raise SystemExit(main())
