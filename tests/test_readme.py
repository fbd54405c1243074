"""The README's numbers and code are checked against the library, so they cannot go stale:
the Python API example runs, the table of reductions is what the simulator computes, and the
generated blocks (search space, fair comparison, the paper setup's ranking) are what the
library generates. ``python tests/test_readme.py --write`` regenerates those blocks."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_python_api_example_runs(tmp_path, monkeypatch, capsys):
    code = re.search(r"## The Python API in ten lines\n\n```python\n(.+?)```", README, re.S)
    assert code, "README has the Python API example"
    lines = [ln for ln in code.group(1).splitlines() if ln.strip()]
    assert len(lines) <= 12
    monkeypatch.chdir(tmp_path)
    exec(compile(code.group(1), "README.md", "exec"), {})
    assert (tmp_path / "case2.csv").exists()
    assert "car-side rope" in capsys.readouterr().out


def _readme_table():
    block = README.split("<!-- reductions-table:start -->")[1].split(
        "<!-- reductions-table:end -->")[0]
    rows = {}
    for line in block.strip().splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[int(cells[0])] = [[float(x) for x in c.split("/")] for c in cells[1:]]
    return rows


@pytest.mark.slow
def test_reduction_table_matches_the_simulator():
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import PAPER_REDUCTIONS, paper_cases
    from elevator_analysis.simulation.simulator import compare, reductions

    names = ("fosmc-obs", "fosmc", "pismc")
    cases = paper_cases()
    sgn = {(r["case"], r["metric"], r["versus"]): r["ours"]
           for r in reductions(compare(cases, names, ride=False))}
    h = cases[1].h
    smooth = {n: controller(n, boundary_layer=controller(n).gains.switching_gain * h)
              for n in names}
    phi = {(r["case"], r["metric"], r["versus"]): r["ours"]
           for r in reductions(compare(cases, controllers=smooth, ride=False))}
    table = _readme_table()
    assert sorted(table) == [1, 2, 3, 4]
    columns = [("mae", "fosmc"), ("mae", "pismc"), ("rmse", "fosmc"), ("rmse", "pismc")]
    for case, cells in table.items():
        for (metric, other), (paper, ours_sgn, ours_phi) in zip(columns, cells, strict=True):
            assert paper == PAPER_REDUCTIONS[case][(metric, other)]
            # the README prints one decimal: agreement to half a unit in the last digit
            # (plus a hair for binary rounding) is exact agreement
            assert abs(ours_sgn - sgn[(case, metric, other)]) <= 0.051
            assert abs(ours_phi - phi[(case, metric, other)]) <= 0.051


# ------------------------------------------------------------ generated blocks
def _block(text: str, marker: str) -> str:
    return text.split(f"<!-- {marker}:start -->")[1].split(f"<!-- {marker}:end -->")[0].strip()


def _paper_setup_block() -> str:
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.report.fair_text import paper_setup_sentence
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import compare, comparison_rows

    names = ("fosmc-obs", "fosmc", "pismc")
    cases = paper_cases()
    h = cases[1].h
    sgn = comparison_rows(compare(cases, names, ride=False))
    smooth = {n: controller(n, boundary_layer=controller(n).gains.switching_gain * h)
              for n in names}
    phi = comparison_rows(compare(cases, controllers=smooth, ride=False))
    return (paper_setup_sentence(sgn, "With the paper's sign switching") + " "
            + paper_setup_sentence(phi, "With the boundary layer φ = k4·h"))


def _generated_blocks(slow: bool = True) -> dict[str, str]:
    from elevator_analysis.controllers.fronts import (
        SHIPPED_LEVELS,
        shipped_fronts,
        shipped_seed_check,
    )
    from elevator_analysis.report.fair_text import fair_comparison_markdown, search_space_markdown

    out = {"search-space": search_space_markdown(),
           "fair-comparison": fair_comparison_markdown(
               {lv: shipped_fronts(lv) for lv in SHIPPED_LEVELS},
               {lv: shipped_seed_check(lv) for lv in SHIPPED_LEVELS})}
    if slow:
        out["paper-setup"] = _paper_setup_block()
    return out


def test_readme_fair_comparison_is_generated_from_the_shipped_fronts():
    for marker, text in _generated_blocks(slow=False).items():
        assert _block(README, marker) == text, (
            f"README block {marker!r} is stale: run python tests/test_readme.py --write")


@pytest.mark.slow
def test_readme_paper_setup_ranking_is_computed():
    assert _block(README, "paper-setup") == _paper_setup_block(), (
        "README block 'paper-setup' is stale: run python tests/test_readme.py --write")


def test_readme_has_no_typed_ranking():
    section = README.split("## How the results compare with the paper's")[1].split("\n## ")[0]
    assert "The paper's ranking holds" not in section
    # every sentence naming a winner sits inside a generated block
    outside = section
    for marker in ("search-space", "fair-comparison", "paper-setup", "reductions-table"):
        outside = outside.replace(_block(section, marker), "")
    for claim in ("has the smallest", "has the lowest", "is the best", "is *not* the best",
                  "beats", "covers the most", "dominates"):
        assert claim not in outside, claim


def test_the_quick_subset_command_names_a_marker_that_pyproject_declares():
    import tomllib

    commands = re.findall(r'python -m pytest -q -m "not (\w+)"', README)
    assert commands, "README documents a quick subset: python -m pytest -q -m \"not MARK\""
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"][
        "ini_options"]["markers"]
    names = {m.split(":")[0].strip() for m in declared}
    for mark in commands:
        assert mark in names, f"README's quick subset deselects {mark!r}, not a marker"
    # the full command CI runs selects every test: no marker filter
    ci = (ROOT / ".ci" / "run").read_text()
    assert "python -m pytest -q\n" in ci and "-m " not in ci.split("python -m pytest -q")[1][:5]


if __name__ == "__main__":
    import sys

    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/test_readme.py --write")
    text = README
    for marker, block in _generated_blocks().items():
        head, rest = text.split(f"<!-- {marker}:start -->")
        _, tail = rest.split(f"<!-- {marker}:end -->")
        text = f"{head}<!-- {marker}:start -->\n{block}\n<!-- {marker}:end -->{tail}"
    from elevator_analysis.io import atomic_write_text

    atomic_write_text(ROOT / "README.md", text)
    print("README.md blocks regenerated")
