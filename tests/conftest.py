"""Shared test configuration: a non-interactive matplotlib backend, and the quick report
built once per test session for every test that only reads it (such a test is marked
``slow`` here, so the quick subset ``pytest -m "not slow"`` never builds it).

``quick_report`` is the folder ``build_report(quick=True)`` wrote; ``quick_sections`` and
``quick_context`` are the very :class:`~elevator_analysis.report.document.Section` objects
and the :class:`~elevator_analysis.report.ReportContext` that same call built (its
builders are wrapped to keep what they return, nothing else changes). A test that needs a
section built from other inputs (a configuration, a patched module) builds its own.
"""

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def _quick_build(tmp_path_factory):
    import elevator_analysis.report.sections as sections_module
    from elevator_analysis.report import build_report

    built: dict = {}
    contexts: list = []
    real = sections_module.available_sections

    def keeping_builders():
        def keep(sid, builder):
            def build(ctx):
                section = builder(ctx)
                built[sid] = section
                contexts.append(ctx)
                return section
            return build
        return {sid: keep(sid, builder) for sid, builder in real().items()}

    out = tmp_path_factory.mktemp("quick_report")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sections_module, "available_sections", keeping_builders)
        paths = build_report(out, quick=True)
    assert len({id(c) for c in contexts}) == 1, "every section shares one ReportContext"
    return out, paths, built, contexts[0]


@pytest.fixture(scope="session")
def quick_report(_quick_build):
    """``(folder, paths)`` of a complete ``elevator-analysis report --quick`` (built once)."""
    out, paths, _, _ = _quick_build
    return out, paths


@pytest.fixture(scope="session")
def quick_sections(_quick_build) -> dict:
    """``{section id: Section}`` of the quick report, as its builders returned them."""
    return _quick_build[2]


@pytest.fixture(scope="session")
def quick_context(_quick_build):
    """The ``ReportContext`` the quick report's sections were built with (its ``cache``)."""
    return _quick_build[3]


QUICK_REPORT_FIXTURES = {"quick_report", "quick_sections", "quick_context", "_quick_build"}
"""The fixtures of the session's quick report: a test that takes one is ``slow``."""


def pytest_collection_modifyitems(config, items):
    """Mark ``slow`` every test that takes the session's quick report (building it costs
    about a minute on 2 shared cores), so that ``pytest -m "not slow"``, the README's quick
    subset, never builds it; the full suite (CI) runs them all."""
    for item in items:
        if QUICK_REPORT_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
