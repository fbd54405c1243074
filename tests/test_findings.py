"""The report's Findings block: it opens the report, has five to eight
bullets, every number in a bullet is in the section the bullet links to, the sentence
generators say the opposite when their inputs say the opposite, and a build of some sections
summarises only those."""

from __future__ import annotations

import json
import re

import pytest

from elevator_analysis.report import findings as fd
from elevator_analysis.report.document import Section, Table
from elevator_analysis.report.findings import findings_section
from elevator_analysis.report.sections import SECTION_IDS

# a number as the report prints it: 4.53, -0.13, 3.13e+05, 0.0005518 (not the 4 of k4 or
# the 1 of T1, which follow a letter)
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
LINK = re.compile(r"\[[^\]]*\]\(#[^)]*\)")


def _numbers(text: str) -> list[str]:
    return [n.lstrip("+") for n in NUMBER.findall(LINK.sub("", text).replace("**", ""))]


def _md_sections(md: str) -> dict[str, str]:
    """Section id -> its Markdown (text and tables) in report.md."""
    parts = re.split(r'<a id="([^"]+)"></a>', md)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def _appears(number: str, text: str) -> bool:
    return re.search(r"(?<![\d.])" + re.escape(number) + r"(?![\d])", text) is not None


def test_findings_block_opens_the_html_and_the_markdown(quick_report):
    out, _ = quick_report
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    assert re.findall(r'<section id="([^"]+)"', html)[0] == "summary"
    assert re.findall(r'<a id="([^"]+)"></a>', md)[0] == "summary"
    assert list(_md_sections(md))[:2] == ["summary", "model"]
    block = html.split('<section id="summary">')[1].split("</section>")[0]
    bullets = re.findall(r"<li>(.*?)</li>", block, re.S)
    assert 5 <= len(bullets) <= 8
    metrics = json.loads((out / "metrics.json").read_text())
    assert len(metrics["findings"]) == len(bullets)
    assert metrics["summary"]["metrics"]["findings"] == metrics["findings"]
    for bullet, f in zip(bullets, metrics["findings"], strict=True):
        # each bullet links to the section it comes from, which is on the page
        assert f'<a href="#{f["section"]}">' in bullet
        assert f'<section id="{f["section"]}">' in html


def test_every_number_of_a_finding_is_in_the_section_it_links_to(quick_report):
    out, _ = quick_report
    md = (out / "report.md").read_text()
    sections = _md_sections(md)
    metrics = json.loads((out / "metrics.json").read_text())
    summary = sections["summary"]
    assert {f["section"] for f in metrics["findings"]} == {"model", "profiles", "comparison",
                                                           "bounds", "robustness", "drive"}
    checked = 0
    for f in metrics["findings"]:
        assert f["text"] in summary                     # the bullet on the page is this one
        numbers = _numbers(f["text"])
        assert numbers, f"a finding without a computed number: {f['text']}"
        body = sections[f["section"]]
        missing = [n for n in numbers if not _appears(n, body)]
        assert not missing, f"{missing} of {f['text']!r} not in section {f['section']}"
        checked += len(numbers)
    assert checked >= 20


@pytest.mark.slow
def test_a_section_build_summarises_only_its_sections(tmp_path):
    from elevator_analysis.report import build_report

    build_report(tmp_path / "r", quick=True, sections=["model"])
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert metrics["summary"]["metrics"]["sections"] == ["model"]
    assert [f["section"] for f in metrics["findings"]] == ["model"]
    md = (tmp_path / "r" / "report.md").read_text()
    summary = _md_sections(md)["summary"]
    assert "summarises: [The elevator model" in summary
    assert "(#comparison)" not in summary and "(#robustness)" not in summary


def test_findings_section_collects_in_order_and_says_when_there_are_none():
    a = Section("a", "Alpha: first").finding("One 1.0.")
    b = Section("b", "Beta")                         # contributes nothing
    c = Section("c", "Gamma").finding("Three 3.0.").finding("")   # an empty one is dropped
    sec = findings_section([a, b, c])
    assert sec.id == fd.SUMMARY_ID
    assert sec.metrics["sections"] == ["a", "c"]
    assert [f["text"] for f in sec.metrics["findings"]] == ["One 1.0.", "Three 3.0."]
    bullets = sec.blocks[-1].markdown.splitlines()
    assert bullets == ["- One 1.0. ([Alpha](#a))", "- Three 3.0. ([Gamma](#c))"]
    empty = findings_section([b])
    assert empty.metrics == {"findings": [], "sections": []}
    assert "None of the sections" in empty.blocks[0].markdown


def test_links_render_as_page_anchors():
    from elevator_analysis.report.render import _inline_html

    assert _inline_html("see [the model](#model)") == 'see <a href="#model">the model</a>'
    # only in-page anchors become links
    assert "<a" not in _inline_html("[x](http://example.com)")


# ------------------------------------------------------------ the generators flip
def _win(cells):
    return [{"level": lv, "drive": d, "budget": b, "rim": r, "car": c,
             "rim_out_of_spec_rate": 0.0, "car_out_of_spec_rate": 0.0}
            for lv, d, b, r, c in cells]


def test_fair_finding_names_the_winner_per_level_and_drive_and_flips():
    same = _win([("weighing", "ideal", 1e5, "pi", "pi"), ("weighing", "ideal", 2e5, "pi", "pi"),
                 ("weighing", "realistic", 1e5, "pi", "pismc"),
                 ("weighing", "realistic", 2e5, "pi", "pismc")])
    text = fd.fair_finding(same)
    assert "At level 'weighing' on the ideal drive, PI has the lowest held-out rim-speed RMSE " \
           "within every budget" in text
    assert "on the realistic drive, PI has the lowest" in text
    assert "on car speed PISMC within every budget" in text
    assert "FOSMC + observer has the lowest rim-speed RMSE in none of the 4" in text
    flipped = _win([("paper", "ideal", 1e5, "pi", "pi"),
                    ("paper", "ideal", 2e5, "fosmc-obs", "pi")])
    text = fd.fair_finding(flipped)
    assert "goes to PI within 1e+05 N·m, FOSMC + observer within 2e+05 N·m" in text
    assert "in 1 of the 2 level × drive × budget cells" in text
    assert fd.fair_finding(_win([("paper", "ideal", 1e5, None, None)])) == ""


def test_paper_setup_finding_flips_with_the_ranking():
    def rows(ours):
        return [{"case": c, "controller": n, "mae": m, "rmse": m, "car_rmse": m}
                for c in (1, 2) for n, m in [("fosmc-obs", ours), ("fosmc", 2.0),
                                             ("pismc", 3.0), ("pi", 1.5)]]
    best = fd.paper_setup_finding(rows(1.0), [50.0], [31.65])
    assert "has the smallest rim-speed MAE and RMSE in every case" in best
    assert "PI, with designed gains too, has a lower" not in best
    worst = fd.paper_setup_finding(rows(4.0), [50.0], [31.65])
    assert "in no case" in worst
    assert "PI, with designed gains too, has a lower rim-speed RMSE in every case" in worst


def test_fixed_time_finding_flips_with_the_exponents():
    grow = fd.fixed_time_finding(0.04, 0.056, 1.63, 0.3, (10.0, 1.4, 1000.0, 6.1), 0.03)
    assert "**reaching time levels off**" in grow and "within T1 = 1.63 s" in grow
    assert "settling time keeps growing** as e(0)^0.3" in grow
    assert "not fixed-time convergence" in grow
    assert "integer-order law's (α0 = 1) settling time levels off (p = 0.03)" in grow
    flat = fd.fixed_time_finding(0.3, 2.0, 1.63, 0.05, None, 0.4)
    assert "**reaching time keeps growing**" in flat and "NOT within" in flat
    assert "settling time levels off**" in flat and "not fixed-time" not in flat
    assert "integer-order law's (α0 = 1) settling time keeps growing" in flat
    undecided = fd.fixed_time_finding(float("nan"), float("nan"), 1.63, float("nan"), None)
    assert undecided.count("is undecided") == 2


def test_flat_exponent_is_the_experiments_own():
    from elevator_analysis.verification.fixed_time import FLAT_EXPONENT

    assert fd.FLAT_EXPONENT == FLAT_EXPONENT


def test_premise_finding_flips_with_the_residual():
    assert "above k4 = 0.87 m/s²" in fd.premise_finding(1.01, 0.87)
    assert "**does not hold**" in fd.premise_finding(1.01, 0.87)
    holds = fd.premise_finding(0.5, 0.87)
    assert "below k4" in holds and "bound holds there" in holds


def test_profile_finding_picks_the_fastest_comfortable_drive():
    cands = [("paper's", 8.566, 1.26), ("rigid", 8.45, 1.55), ("rope-aware", 8.46, 1.49)]
    text = fd.profile_finding(8.566, cands, 1.5)
    assert text.startswith("The best drive for the comfort travel is **the rope-aware**: "
                           "8.46 s")
    assert "against the paper's 8.566 s" in text and "the rigid (8.45 s, 1.55 m/s²)" in text
    over = [("paper's", 8.566, 1.26), ("rigid", 8.45, 1.55), ("rope-aware", 8.46, 1.51)]
    text = fd.profile_finding(8.566, over, 1.5)
    assert "is **the paper's**" in text and "the rope-aware (8.46 s, 1.51 m/s²)" in text
    assert "None of the drives" in fd.profile_finding(8.566, over, 1.0)


def test_robustness_finding_reports_each_out_of_spec_rate_its_diverged_part_and_the_best():
    same = fd.robustness_finding(200, {"pi": 1.0, "fosmc": 1.0}, {"pi": 0.0, "fosmc": 0.0},
                                 "rim RMSE ≤ 5 mm/s")
    assert "out-of-spec rate" in same and "rim RMSE ≤ 5 mm/s" in same
    assert "is 1 for every controller, of which diverged 0 for every controller" in same
    assert "lowest out-of-spec" not in same                  # a tie names no one
    differ = fd.robustness_finding(200, {"pi": 0.2, "fosmc": 0.9}, {"pi": 0.0, "fosmc": 0.015},
                                   "rim RMSE ≤ 5 mm/s", 100, {"pi": 0.01, "fosmc": 0.5},
                                   {"pi": 0.01, "fosmc": 0.0}, {"pi": 2e-3, "fosmc": 1e-3})
    assert "0.2 for PI, 0.9 for FOSMC, of which diverged 0 for PI, 0.015 for FOSMC" in differ
    assert "PI has the lowest out-of-spec rate" in differ
    assert "it is 0.01 for PI, 0.5 for FOSMC, of which diverged 0.01 for PI, 0 for FOSMC" in differ
    assert "FOSMC has the lowest median rim-speed RMSE there (0.001 m/s)" in differ
    same_best = fd.robustness_finding(200, {"pi": 0.2, "fosmc": 0.9}, {"pi": 0.0, "fosmc": 0.0},
                                      "rim RMSE ≤ 5 mm/s", 100, {"pi": 0.0, "fosmc": 0.5},
                                      {"pi": 0.0, "fosmc": 0.0}, {"pi": 1e-3, "fosmc": 2e-3})
    assert same_best.endswith("PI has the lowest out-of-spec rate, and the lowest median "
                              "rim-speed RMSE there (0.001 m/s).")


def test_profile_finding_counts_a_limit_met_to_the_solver_model_accuracy_as_met():
    cands = [("paper's", 8.566, 1.26), ("rigid", 8.45, 1.55), ("rope-aware", 8.46, 1.501, 1e-3)]
    met = fd.profile_finding(8.566, cands, 1.5)
    assert "is **the rope-aware**" in met and "to the solver model's accuracy of 0.001" in met
    assert "Faster, but above the limit in the car: the rigid (8.45 s" in met
    # beyond the accuracy it is above the limit, as any other drive
    off = fd.profile_finding(8.566, [*cands[:2], ("rope-aware", 8.46, 1.502, 1e-3)], 1.5)
    assert "is **the paper's**" in off and "the rope-aware (8.46 s, 1.502 m/s²)" in off


def test_model_finding_prints_the_numbers_as_the_model_section_does():
    text = fd.model_finding(4.5312, 3.8511, 4.5299, 2.3888, 0.7963)
    assert _numbers(text) == ["4.53", "3.85", "4.53", "2.39", "0.80"]


@pytest.mark.parametrize("sid", SECTION_IDS)
def test_a_built_section_carries_its_findings(sid, quick_sections):
    sec = quick_sections[sid]
    assert sec.findings and all(f.section == sid for f in sec.findings)
    text = "\n".join(b.markdown for b in sec.blocks if hasattr(b, "markdown"))
    text += "\n".join(t.format_cell(v) for b in sec.blocks if isinstance(b, Table)
                      for t in [b] for row in b.rows for v in row)
    for f in sec.findings:
        assert all(_appears(n, text) for n in _numbers(f.text))


def test_the_fronts_caveat_names_the_differences_and_the_command_only_off_nominal():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.report.findings import fronts_caveat

    assert fronts_caveat(ElevatorParams()) == ""
    assert fronts_caveat(ElevatorParams().with_payload(325.0)) == ""   # a payload is no car
    small = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                           sheave_radius=0.20)
    text = fronts_caveat(small, source="my.toml")
    assert "it differs in car_mass" not in text              # the car is the nominal's
    assert "it differs in rated_load, counterweight_mass, sheave_radius)" in text
    assert "`elevator-analysis tune --pareto --config my.toml`" in text
    # no number in the sentence (every number of a bullet must appear in its section),
    # however many fields differ
    many = ElevatorParams(car_mass=800.0, rated_load=1000.0, counterweight_mass=1300.0,
                          sheave_radius=0.24, sheave_inertia=18.0, travel=40.0,
                          car_rope_length_start=45.0)
    text = fronts_caveat(many, source="cfg.toml")
    assert "and more" in text and not re.search(r"\d", text)
    # fronts tuned on the configured elevator itself need no caveat
    assert fronts_caveat(small, {"car_mass": 1000.0, "rated_load": 630.0,
                                 "counterweight_mass": 1250.0, "sheave_radius": 0.2}) == ""


def test_the_fronts_caveat_compares_the_trip_too():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip
    from elevator_analysis.report.findings import fronts_caveat

    slow = Trip(rated_speed=1.6, distance=12.0)
    text = fronts_caveat(ElevatorParams(), trip=slow, source="t.toml")
    assert "nominal elevator's" in text and "it differs in the trip)" in text
    # fronts tuned on that trip (a file recording it) need none; a file recording none is
    # the paper's trip
    assert fronts_caveat(ElevatorParams(), None, trip=slow, fronts_trip=slow.to_dict()) == ""
    assert fronts_caveat(ElevatorParams(), None, fronts_trip=Trip().to_dict()) == ""
    assert "another elevator's" in fronts_caveat(ElevatorParams(),
                                                 fronts_trip=slow.to_dict())


@pytest.mark.slow
def test_the_fair_comparison_bullet_itself_says_whose_fronts_it_shows():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.sections.comparison import build

    small = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                           sheave_radius=0.20)
    sec = build(ReportContext(params=small, quick=True, config={"source": "small.toml"}))
    fair = sec.findings[0].text
    assert "At equal information and equal effort" in fair
    assert "These fronts are the nominal elevator's" in fair
    assert "tune --pareto --config small.toml" in fair
