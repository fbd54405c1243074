"""The report writer: every format, every table as CSV, every figure as PNG and SVG, the
settings and versions that make it reproducible, and the CLI's behaviour."""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from elevator_analysis.cli import main
from elevator_analysis.plots import new_figure
from elevator_analysis.report.document import FigureBlock, Section, Table, Text
from elevator_analysis.report.render import FigureWriter, write_outputs
from elevator_analysis.report.sections import SECTION_IDS


def test_quick_report_has_every_section_and_format(quick_report):
    out, paths = quick_report
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    metrics = json.loads((out / "metrics.json").read_text())
    for sid in SECTION_IDS + ["reproducibility"]:
        assert f'id="{sid}"' in html
        assert f'<a id="{sid}"></a>' in md
        assert sid in metrics
    for key in ("elevator_analysis", "git_revision", "control", "casadi", "numpy", "date"):
        assert metrics["meta"][key]
    assert metrics["meta"]["quick"] is True


def test_every_figure_has_png_and_svg_and_is_on_both_pages(quick_report):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    pngs = sorted((out / "figures").glob("*.png"))
    assert pngs
    for png in pngs:
        assert png.with_suffix(".svg").stat().st_size > 0
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        rel = f"figures/{png.name}"
        assert f'src="{rel}"' in html and f"]({rel})" in md


def test_every_table_has_a_csv_that_matches_its_page_table(quick_report):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    ids = re.findall(r'<table id="table-([^"]+)"', html)
    assert ids
    for name in ids:
        path = out / "tables" / f"{name}.csv"
        rows = list(csv.reader(path.open()))
        n_html = html.split(f'<table id="table-{name}"')[1].split("</table>")[0].count("<tr>")
        assert len(rows) == n_html  # header + body rows on both


def test_no_placeholder_or_nan_text_on_the_page(quick_report):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    for marker in ("TODO", "TBD", "XXX", "lorem"):
        assert marker not in html


def _open_details_before(html: str, pos: int) -> int:
    """How many <details> are open (not yet closed) at position ``pos`` of ``html``."""
    head = html[:pos]
    return head.count("<details") - head.count("</details>")


def test_long_and_secondary_tables_fold_with_their_csv_in_the_summary(quick_report,
                                                                      quick_sections):
    from elevator_analysis.report.render import FOLD_ROWS

    out, _ = quick_report
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    folded = visible = 0
    for sec in quick_sections.values():
        for b in sec.blocks:
            if not isinstance(b, Table):
                continue
            at = html.index(f'<table id="table-{b.name}"')
            if len(b.rows) > FOLD_ROWS or b.fold:
                folded += 1
                start = html.rindex("<details", 0, at)
                summary = html[start:at]
                assert f'id="fold-{b.name}"' in summary
                assert f'href="tables/{b.name}.csv"' in summary and f"{len(b.rows)} rows" in summary
                line = next(x for x in md.splitlines() if f"tables/{b.name}.csv" in x)
                assert line.startswith("<details><summary>"), b.name
            else:
                visible += 1
                assert _open_details_before(html, at) == 0, b.name
    assert folded >= 8 and visible >= 10


def test_findings_and_every_sections_headline_stay_visible(quick_report, quick_sections):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    summary = html.split('<section id="summary">')[1].split("</section>")[0]
    assert "<details" not in summary and summary.count("<li>") >= 5
    for sid, sec in quick_sections.items():
        body = html.split(f'<section id="{sid}">')[1].split("</section>")[0]
        figures = [b for b in sec.blocks if isinstance(b, FigureBlock)]
        # a section with figures shows at least one of them unfolded, and its first paragraph
        assert not figures or any(not f.fold for f in figures), sid
        for f in figures:
            assert (_open_details_before(body, body.index(f'id="fig-{f.name}"')) > 0) == f.fold
        assert _open_details_before(body, body.index("<p>")) == 0, sid


def test_text_columns_are_left_and_number_columns_right_aligned(quick_report):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    table = html.split('<table id="table-comparison_errors"')[1].split("</table>")[0]
    heads = re.findall(r"<th( class=\"num\")?>([^<]*)</th>", table)
    assert [h for cls, h in heads if not cls] == ["controller"]
    assert {h for cls, h in heads if cls} >= {"case", "MAE [m/s]", "RMSE [m/s]"}
    md = (out / "report.md").read_text()
    line = md.split("| case | controller | MAE [m/s]")[1].splitlines()[1]
    assert line.startswith("|---:|:---|---:|")


def test_dominance_is_a_matrix_of_shares(quick_sections):
    sec = quick_sections["comparison"]
    table = next(b for b in sec.blocks if isinstance(b, Table)
                 and b.name == "comparison_dominance_weighing")
    names = [row[0] for row in table.rows]
    assert table.columns[1:-1] == [f"dominated by {n}" for n in names]
    shares = sec.metrics["fair"]["levels"]["weighing"]["dominance"]
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            cell = table.rows[i][1 + j]
            if a == b:
                assert cell == ""
            else:
                if shares[a][b] != shares[a][b]:          # A has no front: undefined
                    assert cell != cell and table.format_cell(cell) == "–"
                    continue
                assert cell == shares[a][b]
                assert table.format_cell(cell) == f"{100 * shares[a][b]:.0f} %"
    text = " ".join(b.markdown for b in sec.blocks if isinstance(b, Text))
    assert "'s front dominates" not in text       # the matrix, not a sentence per pair


def _section(name="s", fig_names=("a",)):
    sec = Section(name, f"Section {name}", metrics={"x": np.float64(1.5)}, settings={"h": 1e-3})
    sec.text("Some **bold** and `code`.\n\n- one\n- two")
    for f in fig_names:
        fig, ax = new_figure()
        ax.plot(np.arange(5))
        sec.figure(f"{name}_{f}", fig, "caption")
    sec.table(f"{name}_t", ["k", "v [m]"], [["a", 1.0], ["b", 2.0]], "A table")
    return sec


@pytest.mark.parametrize("workers", [0, 2])
def test_writer_serial_and_parallel_write_the_same_files(tmp_path, workers):
    out = tmp_path / f"w{workers}"
    writer = FigureWriter(out, workers=workers)
    paths = write_outputs(out, "T", [_section()], {"m": 1}, writer=writer)
    assert paths["figures"] == ["figures/s_a.png"]
    assert (out / "figures" / "s_a.svg").exists()
    assert json.loads((out / "metrics.json").read_text())["s"]["metrics"] == {"x": 1.5}
    assert (out / "tables" / "s_t.csv").read_text().splitlines() == ["k,v [m]", "a,1.0",
                                                                    "b,2.0"]
    html = (out / "index.html").read_text()
    assert "<strong>bold</strong>" in html and "<code>code</code>" in html
    assert "<li>one</li>" in html
    assert not list(out.rglob(".*"))  # no temporary files left behind


def test_duplicate_block_names_are_rejected(tmp_path):
    with pytest.raises(ValueError, match="duplicate report block name"):
        write_outputs(tmp_path, "T", [_section("s"), _section("s")], {})


def test_report_cli_unknown_section_is_one_line(capsys, tmp_path):
    code = main(["report", "--out", str(tmp_path), "--section", "nope"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "unknown report section" in err[0]


def test_report_cli_bad_config_is_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[elevator]\nsheave_radius = -1\n")
    code = main(["report", "--out", str(tmp_path / "r"), "--config", str(bad)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "sheave_radius" in err[0]
    assert not (tmp_path / "r").exists()  # nothing half-written


@pytest.mark.slow
def test_report_cli_with_config_builds_selected_section(capsys, tmp_path):
    cfg = tmp_path / "e.toml"
    cfg.write_text("[elevator]\ncar_mass = 1100.0\ncounterweight_mass = 1900.0\n"
                   "[report]\nquick = true\nsections = ['model']\n")
    code = main(["report", "--out", str(tmp_path / "r"), "--config", str(cfg)])
    assert code == 0
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert metrics["meta"]["params"]["car_mass"] == 1100.0
    assert set(metrics) == {"meta", "findings", "summary", "model", "reproducibility"}


def test_comparison_section_runs_configured_cases_and_the_boundary_layer_variant():
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Table
    from elevator_analysis.report.sections.comparison import build
    from elevator_analysis.simulation.cases import cases_from_mapping

    cases = cases_from_mapping({"hop": {"payload": 100.0, "duration": 3.0, "h": 0.002,
                                        "profile": {"distance": 2.0, "v_max": 1.0,
                                                    "a_max": 1.0, "j_max": 1.0}}})
    sec = build(ReportContext(quick=True, config={"cases": cases}))
    tables = {b.name: b for b in sec.blocks if isinstance(b, Table)}
    assert [r[0] for r in tables["comparison_user_cases"].rows] == ["hop"] * 5
    bl = tables["comparison_boundary_layer"]
    assert len(bl.rows) == 20                      # 4 cases x 5 controllers
    # the boundary layer must cut the chattering measure of every sliding-mode run (it
    # replaces sgn); the PI has no switching function and runs unchanged
    assert all(row[6] < row[7] for row in bl.rows if row[1] != "pi")
    assert all(row[6] == row[7] for row in bl.rows if row[1] == "pi")
    assert len(sec.metrics["boundary_layer"]["reductions"]) == 16
