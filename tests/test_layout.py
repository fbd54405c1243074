"""The house's layout rules hold: import-linter's contracts are kept, modules stay small, and
CONTRIBUTING's layout table names every subpackage and module (so it cannot drift from the
code again)."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "elevator_analysis"

#: The house rule is one role per module, each under about this many lines of code. Lines
#: of docstrings are not counted: the numpydoc sections every public name must have
#: (tests/test_docstrings.py) add documentation, not responsibilities.
MAX_LINES = 600

#: Modules allowed above MAX_LINES, each with the reason it is one file.
LONG_MODULES: dict[str, str] = {}

_LINT = ("import sys; from importlinter.cli import lint_imports_command; "
         "sys.exit(lint_imports_command())")


def _lint_imports(*args: str) -> subprocess.CompletedProcess:
    """import-linter's command line on this tree (``PYTHONPATH`` so the package analysed is
    this checkout's, not an installed copy), without its on-disk cache."""
    pytest.importorskip("importlinter")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])}
    return subprocess.run([sys.executable, "-c", _LINT, "--no-cache", *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=300)


def test_import_contracts_are_kept():
    out = _lint_imports()
    report = out.stdout + out.stderr
    assert out.returncode == 0, "import-linter found a broken contract:\n" + report
    assert re.search(r"Contracts: (\d+) kept, 0 broken", report), report


def test_a_broken_contract_fails(tmp_path):
    """The check above can fail: a contract the code breaks (the CLI imports the errors
    module) is reported as broken, with a non-zero exit."""
    config = tmp_path / "broken.toml"
    config.write_text(
        '[tool.importlinter]\nroot_package = "elevator_analysis"\n\n'
        '[[tool.importlinter.contracts]]\nname = "deliberately broken"\ntype = "forbidden"\n'
        'source_modules = ["elevator_analysis.cli"]\n'
        'forbidden_modules = ["elevator_analysis.errors"]\n')
    out = _lint_imports("--config", str(config))
    assert out.returncode != 0
    assert "BROKEN" in out.stdout


def _modules() -> list[str]:
    return sorted(p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py")
                  if "__pycache__" not in p.parts)


def _subpackages() -> list[str]:
    return sorted(p.parent.relative_to(PACKAGE).as_posix() + "/"
                  for p in PACKAGE.rglob("__init__.py") if p.parent != PACKAGE)


def test_walks_find_the_package():
    """Guard: an empty walk would make the checks below pass vacuously."""
    assert "simulation/simulator.py" in _modules() and "_kernels/control.py" in _modules()
    assert "controllers/" in _subpackages()


def _code_lines(path: Path) -> int:
    """Lines of a module outside its docstrings (module, class and function docstrings)."""
    source = path.read_text()
    docs: set[int] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                    and isinstance(first.value.value, str)):
                docs.update(range(first.lineno, first.end_lineno + 1))
    return len(source.splitlines()) - len(docs)


def test_code_lines_leave_out_docstrings_only():
    """The measure on a known text: 2 of its 6 lines are docstring."""
    import tempfile

    text = 'def f():\n    """Doc."""\n    return 1\n\n\nx = """not a docstring"""\n'
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.py"
        path.write_text('"""Module doc."""\n' + text)
        assert _code_lines(path) == 7 - 2


def test_modules_are_small_or_listed_with_a_reason():
    lengths = {m: _code_lines(PACKAGE / m) for m in _modules()}
    too_long = {m: n for m, n in lengths.items() if n > MAX_LINES and m not in LONG_MODULES}
    assert not too_long, (f"modules over {MAX_LINES} lines of code: {too_long}; split them by "
                          "role or add them to LONG_MODULES with the reason they are one file")
    stale = [m for m in LONG_MODULES if m not in lengths or lengths[m] <= MAX_LINES]
    assert not stale, f"LONG_MODULES lists modules that are gone or short now: {stale}"


def _layout_rows(path: Path) -> dict[str, str]:
    """The layout table of a Markdown file's "## Layout" section: ``{folder: row}`` for each
    folder its first cell names (a cell "report/, report/sections/" names two)."""
    text = path.read_text()
    match = re.search(r"^## Layout\n(.*?)(?=^## |\Z)", text, flags=re.S | re.M)
    assert match, f"{path.name} has no '## Layout' section"
    rows = {}
    for line in match.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) > 1 and not set(cells[0]) <= set("-: "):
            for folder in cells[0].split(","):
                rows[folder.strip().strip("`")] = line
    return rows


def test_contributing_layout_names_every_subpackage_and_module():
    """One row per folder (first cell ``folder/``, the package's top level as
    ``elevator_analysis/``), naming every module of that folder as ``name.py``; and no row
    names a module that does not exist."""
    rows = _layout_rows(ROOT / "CONTRIBUTING.md")
    problems = []
    for module in _modules():
        folder, _, name = module.rpartition("/")
        key = f"{folder}/" if folder else "elevator_analysis/"
        if key not in rows:
            problems.append(f"no row for folder {key}")
        elif f"`{name}`" not in rows[key]:
            problems.append(f"row {key} does not name `{name}`")
    for key, row in rows.items():
        if key.endswith("/") and key != "elevator_analysis/":
            for name in re.findall(r"`([\w]+\.py)`", row):
                if not (PACKAGE / key / name).exists():
                    problems.append(f"row {key} names `{name}`, which does not exist")
    for key in rows:
        if key.endswith("/") and key != "elevator_analysis/" and not (PACKAGE / key).is_dir():
            problems.append(f"row {key} is not a folder of the package")
    assert not sorted(set(problems)), "\n".join(sorted(set(problems)))


def test_readme_layout_names_every_subpackage():
    rows = _layout_rows(ROOT / "README.md")
    missing = [p for p in _subpackages() if p not in rows]
    assert not missing, f"README's layout table has no row for {missing}"
