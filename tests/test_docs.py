"""The documentation's sources and the packaging files: the API reference lists exactly the
public names, the theory notes have the anchors the package cites, the report and the
contributor's guide cite nothing outside the repository, and LICENSE, CHANGELOG and
py.typed agree with ``pyproject.toml``.

The site itself is built (with warnings as errors) by ``.ci/run``.
"""

from __future__ import annotations

import importlib.util
import re
import tomllib
from pathlib import Path

import elevator_analysis as ea

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


def _ea_docs():
    spec = importlib.util.spec_from_file_location("ea_docs", DOCS / "_ext" / "ea_docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_api_reference_lists_every_public_name_and_no_other():
    listed = _ea_docs().reference_names((DOCS / "reference.rst").read_text())
    assert listed == set(ea.__all__), (
        f"missing: {sorted(set(ea.__all__) - listed)}, extra: {sorted(listed - set(ea.__all__))}")


def test_reference_names_reads_every_autosummary_block():
    text = (".. autosummary::\n   :toctree: api\n\n   a\n   b\n\nProse c\n\n"
            ".. autosummary::\n\n   d\n")
    assert _ea_docs().reference_names(text) == {"a", "b", "d"}


def test_absolute_value_bars_are_escaped_outside_literals_only():
    bars = _ea_docs().absolute_value_bars
    assert bars(["the peak |a| ≤ 1.5", "``|x|`` and :math:`|s|`"]) == [
        "the peak \\|a\\| ≤ 1.5", "``|x|`` and :math:`|s|`"]
    assert bars([">>> abs(-1) | 0", "1", "", "Text::", "", "    a | b", "end |v|"]) == [
        ">>> abs(-1) | 0", "1", "", "Text::", "", "    a | b", "end \\|v\\|"]


# every section of the theory notes that the package's docstrings cite has its label
THEORY_LABELS = {
    "theory-plant", "theory-linear-models", "theory-nominal-elevator", "theory-profiles",
    "theory-paper-profiles", "theory-comfort-limit", "theory-nominal-model", "theory-metrics",
    "theory-laws", "theory-fasmo", "theory-fosmc", "theory-pismc", "theory-pi",
    "theory-equal-freedoms", "theory-gains", "theory-cases", "theory-paper-reductions",
    "theory-paper-figures", "theory-fixed-time", "theory-lemma-3", "theory-reaching-bound",
    "theory-sliding-phase", "theory-observer-bound", "theory-drive", "theory-drive-metrics",
    "theory-information-levels", "theory-in-spec", "theory-identification", "theory-spec",
    "theory-spec-oscillation", "theory-laws-margins",
}


def test_the_theory_notes_have_every_anchor_the_package_cites():
    labels = set()
    for page in (DOCS / "theory").glob("*.rst"):
        labels |= set(re.findall(r"^\.\. _([\w-]+):$", page.read_text(), re.M))
    assert THEORY_LABELS <= labels, sorted(THEORY_LABELS - labels)


def test_the_report_and_the_guides_cite_nothing_outside_the_repository():
    files = [*(ROOT / "elevator_analysis" / "report").rglob("*.py"),
             *(ROOT / "elevator_analysis" / "plots").rglob("*.py"),
             ROOT / "CONTRIBUTING.md", ROOT / "README.md", *DOCS.rglob("*.rst"),
             *DOCS.rglob("*.md")]
    cited = [f"{p.relative_to(ROOT)}:{i}" for p in files if "_build" not in p.parts
             and "auto_examples" not in p.parts
             for i, line in enumerate(p.read_text().splitlines(), 1)
             if re.search(r"\bspec(ification)?('s)? ?§|\bspec(ification)?'s\b|shared/spec",
                          line)]
    assert not cited, cited



def test_code_tests_studies_and_benchmarks_cite_no_specification_and_no_issue():
    # the theory notes are the reference ("docs: theory/laws, FASMO") and history is the
    # CHANGELOG's: no section of the specification, no issue or item by number, no test
    # named after a task's acceptance line (an upstream project's bug, cited by its "#"
    # number, is a reference, not history)
    files = [p for folder in ("elevator_analysis", "tests", "studies", "benchmarks", "examples")
             for p in (ROOT / folder).rglob("*") if p.suffix in {".py", ".md", ".toml"}]
    files += [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *DOCS.rglob("*.rst")]
    pattern = re.compile(r"\b[Ss]pec(ification)?('s)? ?(\(?§|\d)|\b[Ii]ssues? \d|"
                         r"\b[Ii]tems? \d|done[_]when")
    cited = [f"{p.relative_to(ROOT)}:{i}" for p in files if "_build" not in p.parts
             and "auto_examples" not in p.parts
             for i, line in enumerate(p.read_text().splitlines(), 1) if pattern.search(line)]
    assert not cited, cited

def test_license_changelog_and_typed_marker_match_the_project():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    meta = project["project"]
    license_text = (ROOT / "LICENSE").read_text()
    assert meta["license"]["text"] == "MIT" and license_text.startswith("MIT License")
    assert meta["authors"][0]["name"] in license_text.splitlines()[2]
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "## Unreleased" in changelog
    assert re.search(rf"^## {re.escape(ea.__version__)} - \d{{4}}-\d\d-\d\d$", changelog, re.M)
    assert (ROOT / "elevator_analysis" / "py.typed").is_file()
    data = project["tool"]["setuptools"]["package-data"]["elevator_analysis"]
    assert "py.typed" in data
    assert "docs" in meta["optional-dependencies"]


def test_the_observer_variants_feasible_counts_in_the_theory_notes_are_the_shipped_ones():
    from elevator_analysis.controllers.fronts import shipped_fronts

    text = " ".join((ROOT / "docs" / "theory" / "fair.rst").read_text().split())
    sentence = text.split("At 1000 candidates the shipped fronts have ")[1].split("; in the")[0]
    numbers = [int(n) for n in re.findall(r"\b\d+\b", sentence)]
    paper, weighing, nominal = (shipped_fronts(lv)["controllers"]
                                for lv in ("paper", "weighing", "nominal"))
    variants = ("fosmc-obs", "pismc-obs")
    expected = ([paper[n]["feasible"] for n in variants]
                + [weighing[n]["feasible"] for n in variants]
                + [nominal[n]["training_violations"]["oscillation"] for n in variants]
                + [nominal[n]["evaluations"] for n in variants[:1]])
    assert all(nominal[n]["feasible"] == 0 for n in variants)
    assert numbers == expected, (numbers, expected)
