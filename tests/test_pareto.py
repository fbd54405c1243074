"""Pareto-front tuning: one search-space rule and one budget for every controller, a small
front recomputed end to end, the JSON contract, the loaders and their errors, the
equal-effort comparison and its sentence generators, and the shipped fronts re-simulated
from their gains."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import elevator_analysis.robustness.pareto as pareto
import elevator_analysis.robustness.pareto_space as pareto_space
import elevator_analysis.robustness.pareto_tuner as tuner
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.gain_classes import ObserverGains
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.report.fair_text import (
    dominance_sentence,
    equal_effort_sentence,
    hypervolume_sentence,
)
from elevator_analysis.robustness.pareto import (
    BOUNDARY_LAYER_RANGE,
    SEARCH_FACTOR,
    SEARCH_SPACE,
    best_within,
    dominance_shares,
    effort_budgets,
    equal_effort_table,
    hypervolumes,
    save_fronts,
    search_space,
    shipped_fronts,
    tune_pareto,
)
from elevator_analysis.simulation.cases import Case, Noise
from elevator_analysis.simulation.loop import simulate
from elevator_analysis.simulation.spec import Spec

SPEC_OFF = Spec(max_rmse=math.inf, max_saturated_fraction=1.0, max_oscillation=math.inf,
                max_stop_error=math.inf, max_rollback=math.inf)

POINT_KEYS = {"gains", "rmse", "torque_variation", "car_rmse", "held_out_rmse",
              "held_out_torque_variation", "held_out_car_rmse", "held_out_realistic_rmse",
              "held_out_realistic_torque_variation", "held_out_realistic_car_rmse"}


# ---------------------------------------------------------------- the search-space rule
def test_the_table_declares_the_five_controllers():
    assert set(SEARCH_SPACE) == {"fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"}
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        search_space("lqr")


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_same_search_space_rule_for_every_controller(name):
    sp = search_space(name)
    assert [d.name for d in sp.dims] == list(SEARCH_SPACE[name])
    for d in sp.dims:
        if d.kind == "loop":
            # a factor 30 either side of the designed value (or of N·ω_c if it is 0)
            assert d.centre == (d.designed if d.designed > 0 else pareto_space._fast_rate())
            assert math.exp(d.high) / d.centre == pytest.approx(SEARCH_FACTOR, rel=1e-12)
            assert d.centre / math.exp(d.low) == pytest.approx(SEARCH_FACTOR, rel=1e-12)
        else:
            assert d.name == "boundary_layer"
            lo, hi = BOUNDARY_LAYER_RANGE
            assert (d.low, d.high) == (math.log10(lo) - 1, math.log10(hi))
            # the bottom decade is sign switching, the rest soft layers
            assert d.value(np.array([d.low, math.log10(lo) - 1e-9]))[0] == 0.0
            assert d.value(np.array([d.high]))[0] == pytest.approx(hi)
    # the designed gains are a point of the space and decode to themselves (a loop gain
    # designed as 0 is not representable: it starts at the bottom of its range)
    g = sp.gains(sp.designed_x())[0]
    zero = {d.name for d in sp.dims if d.kind == "loop" and d.designed <= 0}
    assert {k: v for k, v in g.items() if k not in zero} == pytest.approx(
        {k: v for k, v in sp.defaults.items() if k not in zero}, rel=1e-12)
    # every gains key is one controller() accepts
    controller(name, **g)


def test_sliding_mode_laws_share_the_boundary_layer_and_observer_rules():
    spaces = [search_space(n) for n in CONTROLLER_NAMES]
    layers = {(d.low, d.high) for sp in spaces for d in sp.dims if d.kind == "layer"}
    assert len(layers) == 1
    observer = [{d.name for d in sp.dims if d.name in OBSERVER_FIELDS} for sp in spaces
                if sp.controller.endswith("-obs")]
    assert len(observer) == 2 and observer[0] == observer[1]
    assert "estimate_linear_gain" in observer[0]


OBSERVER_FIELDS = {f.name for f in dataclasses.fields(ObserverGains)}


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_every_searched_gain_changes_the_ride(name):
    # a decision variable the ride does not depend on spends the budget on nothing: each
    # dimension moved from its designed value to the top of its range must change the
    # torque of a short noisy ride (the same noise for both)
    sp = search_space(name)
    case = Case("probe", payload=325.0, h=2e-3, duration=1.0, noise=Noise(1e-3, seed=5))
    base_x = sp.designed_x()
    ref = simulate(case, controller(name, **sp.gains(base_x)[0])).torque
    for i, d in enumerate(sp.dims):
        x = base_x.copy()
        x[..., i] = d.high
        torque = simulate(case, controller(name, **sp.gains(x)[0])).torque
        assert not np.array_equal(torque, ref), f"{name}: {d.name} changes nothing"


# ---------------------------------------------------------------- a small front end to end
@pytest.fixture(scope="module")
def small_fronts():
    # tiny budget, short rides, coarse h, few Monte Carlo runs: the whole procedure, not
    # its numbers; a spec that counts divergence only, so that 12 candidates on 0.6 s rides
    # leave every controller a front
    return tune_pareto(budget=12, population=4, seed=3, duration=0.6, h=2e-3,
                       monte_carlo_runs=2, spec=SPEC_OFF)


def test_small_front_contract_and_budget(small_fronts):
    fr = small_fronts
    assert set(fr) == {"controllers", "settings"}
    assert set(fr["controllers"]) == set(CONTROLLER_NAMES)
    evals = {n: e["evaluations"] for n, e in fr["controllers"].items()}
    assert set(evals.values()) == {12}, evals          # the same budget for all
    st = fr["settings"]
    assert (st["budget"], st["seed"], st["population"]) == (12, 3, 4)
    assert len(st["heldout"]) == 6 and len(st["training"]["runs"]) == 8
    assert len(st["heldout_realistic"]) == 6 and len(st["robustness"]) == 16
    assert st["information"] == "paper" and len(st["budgets"]) == 3
    assert st["spec"]["text"] == SPEC_OFF.describe()
    for name, entry in fr["controllers"].items():
        assert entry["front"], name
        assert len(entry["front"]) <= entry["feasible"] <= entry["evaluations"]
        F = np.array([[p["rmse"], p["torque_variation"]] for p in entry["front"]])
        for i, fi in enumerate(F):          # no front point dominates another
            others = np.delete(F, i, axis=0)
            assert not np.any(np.all(others <= fi, axis=1) & np.any(others < fi, axis=1))
        for p in entry["front"]:
            assert POINT_KEYS <= set(p)
            controller(name, **p["gains"])  # keys are exactly what controller() accepts


def test_small_front_points_reproduce_from_their_gains(small_fronts):
    st = small_fronts["settings"]
    train = pareto.training_cases(st["h"], st["duration"])
    held = pareto.heldout_cases(st["h"], st["duration"])
    real = pareto.heldout_cases(st["h"], st["duration"], drive="realistic")
    for name, entry in small_fronts["controllers"].items():
        if not entry["front"]:
            continue
        p = entry["front"][-1]
        # a single gain set, in a batch of its own: a run does not depend on the batch's
        # other runs, so the means agree to the round-off of the mean (1e-12 relative)
        tr = tuner._summarise(tuner._evaluate(name, [p["gains"]], train)[0], SPEC_OFF)
        ho = tuner._summarise(tuner._evaluate(name, [p["gains"]], held)[0])
        hr = tuner._summarise(tuner._evaluate(name, [p["gains"]], real)[0])
        assert tr["out_of_spec"] == 0
        assert tr["rmse"] == pytest.approx(p["rmse"], rel=1e-12)
        assert tr["torque_variation"] == pytest.approx(p["torque_variation"], rel=1e-12)
        assert ho["rmse"] == pytest.approx(p["held_out_rmse"], rel=1e-12)
        assert ho["car_rmse"] == pytest.approx(p["held_out_car_rmse"], rel=1e-12)
        assert hr["rmse"] == pytest.approx(p["held_out_realistic_rmse"], rel=1e-12)
        assert hr["car_rmse"] == pytest.approx(p["held_out_realistic_car_rmse"], rel=1e-12)


def test_bad_budget_and_population():
    with pytest.raises(ValueError, match="budget"):
        tune_pareto(["fosmc"], budget=10, population=4)
    with pytest.raises(ValueError, match="population"):
        tune_pareto(["fosmc"], budget=12, population=3)
    with pytest.raises(ValueError, match="unknown controller"):
        tune_pareto(["lqr"], budget=8, population=4)
    with pytest.raises(ValueError, match="information must be one of"):
        tune_pareto(["pi"], budget=8, population=4, information="full")


def test_cli_tune_pareto_json_and_bad_input(tmp_path, capsys):
    from elevator_analysis.cli import main

    out = tmp_path / "fr.json"
    rc = main(["tune", "--pareto", "--controller", "pismc", "--budget", "8",
               "--population", "4", "--duration", "0.4", "--h", "0.002", "--json",
               "--quiet", "--out", str(out)])
    # (the Monte Carlo of the chosen points runs at the default size: 64 short runs)
    assert rc == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["controllers"]["pismc"]["evaluations"] == 8
    assert printed["settings"]["information"] == "paper"
    assert "front" in json.loads(out.read_text())["controllers"]["pismc"]
    rc = main(["tune", "--pareto", "--controller", "pismc", "--budget", "9",
               "--population", "4", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "budget" in err and "Traceback" not in err


# ---------------------------------------------------------------- loading
def _synthetic(tv=(1e5, 1e6, 1e7), rmse=(3e-3, 2e-3, 1e-3)):
    base = controller("pismc").gains.to_dict()
    front = [{"gains": {**base, "integral_gain": 5.0 + i}, "rmse": r, "torque_variation": t,
              "car_rmse": 2 * r, "held_out_rmse": r, "held_out_torque_variation": t,
              "held_out_car_rmse": 2 * r} for i, (t, r) in enumerate(zip(tv, rmse, strict=True))]
    return {"controllers": {"pismc": {"evaluations": 3, "front": front}},
            "settings": {"budget": 3, "information": "paper"}}


def test_controller_loads_a_front_point(tmp_path):
    path = save_fronts(tmp_path / "fr.json", _synthetic())
    assert controller("pismc", gains=path, point=2).gains.integral_gain == 7.0
    assert controller("pismc", gains=str(path), point=0).gains.integral_gain == 5.0
    # lowest training RMSE within the training effort: point 1 (2e-3 at 1e6), not 2 (1e7)
    assert controller("pismc", gains=path, max_torque_variation=2e6).gains.integral_gain == 6
    # explicit overrides still win
    assert controller("pismc", gains=path, point=0, switching_gain=3.0).gains.switching_gain == 3


@pytest.mark.parametrize("kwargs, match", [
    ({"point": 3}, r"point must be a whole number in \[0, 2\]"),
    ({"point": -1}, r"point must be"),
    ({"point": 1.5}, r"point must be"),
    ({"max_torque_variation": 1e4}, r"no point .* within 1e\+04 N·m; the smallest is 1e\+05"),
    ({"max_torque_variation": -1.0}, r"max_torque_variation must be in \(0, inf\) N·m"),
    ({"point": 0, "max_torque_variation": 1e6}, "exactly one"),
    ({}, "Pareto-front file: give point=K"),
])
def test_front_loading_errors(tmp_path, kwargs, match):
    path = save_fronts(tmp_path / "fr.json", _synthetic())
    with pytest.raises(ValueError, match=match):
        controller("pismc", gains=path, **kwargs)


def test_front_file_without_that_controller(tmp_path):
    path = save_fronts(tmp_path / "fr.json", _synthetic())
    with pytest.raises(ValueError, match="no front for 'fosmc'"):
        controller("fosmc", gains=path, point=0)


def test_a_file_neither_gains_nor_front_is_refused_and_a_gains_file_takes_no_point(tmp_path):
    from elevator_analysis.controllers.gains import default_gains, save_gains

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"foo": {"bar": 1}}))
    with pytest.raises(ValueError, match="neither a gains file .* nor a Pareto-front file"):
        controller("pismc", gains=bad)
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    with pytest.raises(ValueError, match="not valid JSON"):
        controller("pismc", gains=broken, point=0)
    plain = save_gains(tmp_path / "gains.json", default_gains())
    assert controller("pismc", gains=plain).gains == controller("pismc").gains
    with pytest.raises(ValueError, match="gains file, not a Pareto-front file"):
        controller("pismc", gains=plain, point=0)
    with pytest.raises(ValueError, match="give gains=FILE"):
        controller("pismc", point=0)


# ---------------------------------------------------------------- equal effort
def _two(a_tv, a_rmse, b_tv, b_rmse):
    def front(tv, rm):
        return [{"gains": {}, "rmse": r, "torque_variation": t, "car_rmse": r,
                 "held_out_rmse": r, "held_out_torque_variation": t, "held_out_car_rmse": r}
                for t, r in zip(tv, rm, strict=True)]
    return {"controllers": {"a": {"front": front(a_tv, a_rmse)},
                            "b": {"front": front(b_tv, b_rmse)}}, "settings": {}}


def test_budgets_and_best_within():
    fr = _two([1e5, 1e6], [4e-3, 1e-3], [3e5, 3e6], [2e-3, 5e-4])
    with pytest.raises(ValueError, match="no torque-variation budgets"):
        effort_budgets(fr)
    fr["settings"]["budgets"] = [3e5, 6e5, 1.5e6]
    assert effort_budgets(fr) == [3e5, 6e5, 1.5e6]
    rows = equal_effort_table(fr)
    by = {(r["budget"], r["controller"]): r for r in rows}
    assert by[(3e5, "a")]["held_out_rmse"] == 4e-3 and by[(3e5, "b")]["held_out_rmse"] == 2e-3
    assert by[(1.5e6, "a")]["held_out_rmse"] == 1e-3 and by[(1.5e6, "b")]["point"] == 0
    assert best_within(fr["controllers"]["a"]["front"], 5e4) is None


def test_equal_effort_sentence_flips_with_the_numbers():
    rows = [{"budget": 1e6, "controller": "fosmc-obs", "held_out_rmse": 1e-3},
            {"budget": 1e6, "controller": "pismc", "held_out_rmse": 2e-3}]
    s = equal_effort_sentence(rows)
    assert "FOSMC + observer has the lowest" in s and "50.0 % below" in s and "PISMC" in s
    rows[1]["held_out_rmse"] = 5e-4
    s = equal_effort_sentence(rows)
    assert "PISMC has the lowest" in s and "50.0 % below the next best, FOSMC + observer" in s
    rows[1]["held_out_rmse"] = 1e-3
    assert "tie" in equal_effort_sentence(rows)
    rows[1]["held_out_rmse"] = math.nan
    s = equal_effort_sentence(rows)
    assert "only FOSMC + observer has a point" in s and "PISMC has no point" in s


def test_dominance_shares_and_sentence():
    fr = _two([1e5, 1e6], [4e-3, 1e-3], [1e5, 1e6], [3e-3, 5e-4])   # b dominates a
    sh = dominance_shares(fr)
    assert sh == {"a": {"b": 1.0}, "b": {"a": 0.0}}
    assert dominance_sentence(sh).startswith("b's front dominates all of a's points")
    fr = _two([1e5, 1e6], [1e-3, 1e-3], [1e5, 1e6], [3e-3, 5e-4])   # a's first beats b's
    sh = dominance_shares(fr)
    assert sh == {"a": {"b": 0.5}, "b": {"a": 0.5}}
    assert dominance_sentence(sh).startswith("No front dominates another entirely")
    s = dominance_sentence({"a": {"b": 0.0}, "b": {"a": 1.0}})
    assert s.startswith("a's front dominates all of b's points")


def test_hypervolume_analytic_and_sentence():
    # one point (1e-3 m/s, 1e5 N·m): reference (1e-2 m/s, 2e5 N·m), so the box is
    # 1 decade × log10(2) decades, exactly
    fr = {"controllers": {"a": {"front": [{"held_out_rmse": 1e-3,
                                            "held_out_torque_variation": 1e5}]}}}
    hv, ref = hypervolumes(fr)
    assert hv["a"] == pytest.approx(math.log10(2.0), rel=1e-12)
    assert ref == pytest.approx((-2.0, math.log10(2e5)), rel=1e-12)
    # a point worse than the reference RMSE adds nothing
    fr["controllers"]["b"] = {"front": [{"held_out_rmse": 0.5, "held_out_torque_variation": 1e3}]}
    hv, _ = hypervolumes(fr)
    assert hv["b"] == 0.0
    assert hypervolume_sentence(hv, ref).endswith("a covers the most.")
    assert hypervolume_sentence({"a": 1.0, "b": 2.0}, ref).endswith("b covers the most.")


# ---------------------------------------------------------------- the shipped fronts
@pytest.mark.parametrize("level", ["paper", "nominal", "weighing"])
def test_shipped_fronts_structure_and_equal_budget(level):
    fr = shipped_fronts(level)
    st = fr["settings"]
    assert st["information"] == level
    assert st["budget"] >= 1000 and st["optimiser"] == "pymoo NSGA2"
    assert st["revision"] and st["command"].startswith("elevator-analysis tune --pareto")
    assert f"--information {level}" in st["command"]
    evals = {e["evaluations"] for e in fr["controllers"].values()}
    assert evals == {st["budget"]}
    assert set(fr["controllers"]) == set(CONTROLLER_NAMES)
    for name, entry in fr["controllers"].items():
        for p in entry["front"]:
            assert POINT_KEYS <= set(p)
            assert set(p["gains"]) <= set(search_space(name).defaults) | {"boundary_layer"}


@pytest.mark.slow
@pytest.mark.parametrize("level", ["paper", "nominal", "weighing"])
def test_every_shipped_point_reproduces_from_its_gains(level):
    fr = shipped_fronts(level)
    st = fr["settings"]
    train = pareto.training_cases(st["h"], st["duration"], draws=st["training"]["draws"])
    held = pareto.heldout_cases(st["h"], st["duration"])
    real = pareto.heldout_cases(st["h"], st["duration"], drive="realistic")
    for name, entry in fr["controllers"].items():
        if not entry["front"]:
            continue
        gains = [p["gains"] for p in entry["front"]]
        tr = [tuner._summarise(m) for m in tuner._evaluate(name, gains, train, level)]
        ho = [tuner._summarise(m) for m in tuner._evaluate(name, gains, held + real, level)]
        for p, t, h in zip(entry["front"], tr, ho, strict=True):
            # same code and cases: a run does not depend on the other runs of its
            # batch and the means are summed in the same order, so the numbers agree bit
            # for bit here; 1e-9 relative leaves room for another CPU/libm (numba and numpy
            # differ by ~6e-13 relative on the rim speed, benchmarks/README.md) and is
            # still far tighter than anything a changed law or case would move
            assert t["out_of_spec"] == 0, name
            for key, got in (("rmse", t["rmse"]), ("torque_variation", t["torque_variation"]),
                             ("car_rmse", t["car_rmse"])):
                assert got == pytest.approx(p[key], rel=1e-9), (name, key)
            assert h["rmse"] == pytest.approx(
                np.mean([p["held_out_rmse"], p["held_out_realistic_rmse"]]), rel=1e-9)


def test_paper_setup_sentence_flips_with_the_numbers():
    from elevator_analysis.report.fair_text import paper_setup_sentence

    def rows(obs_rmse):
        return [{"case": c, "controller": n, "mae": v, "rmse": v, "car_rmse": v}
                for c in (1, 2) for n, v in (("fosmc-obs", obs_rmse[c - 1]), ("pismc", 2.0))]

    assert paper_setup_sentence(rows([1.0, 1.0]), "X") == (
        "X, FOSMC + observer has the smallest rim-speed MAE and RMSE in every case, and the "
        "smallest car-speed RMSE in every case.")
    s = paper_setup_sentence(rows([3.0, 1.0]), "X")
    assert "in case 2 only (of 1–2)" in s
    s = paper_setup_sentence(rows([3.0, 3.0]), "X")
    assert "MAE and RMSE in no case" in s and "car-speed RMSE in no case" in s


def test_fair_comparison_text_is_generated_and_flips():
    from elevator_analysis.report.fair_text import fair_comparison_markdown

    def two(*args):
        fr = _two(*args)
        fr["settings"].update(budgets=[2e5, 2e6], information="paper")
        return fr

    a_wins = fair_comparison_markdown(two([1e5, 1e6], [1e-3, 5e-4], [1e5, 1e6], [2e-3, 1e-3]))
    b_wins = fair_comparison_markdown(two([1e5, 1e6], [2e-3, 1e-3], [1e5, 1e6], [1e-3, 5e-4]))
    assert "| paper | ideal | 2e+05 | a 0.001 | a 0.001 |" in a_wins
    assert "| paper | ideal | 2e+05 | b 0.001 | b 0.001 |" in b_wins
    assert "'paper' on the ideal drive, a has the lowest" in a_wins
    assert "'paper' on the ideal drive, b has the lowest" in b_wins


def test_report_block_reads_the_shipped_fronts_without_tuning(monkeypatch):
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Section
    from elevator_analysis.report.sections.fair import add_fair_comparison

    def no_tuning(*args, **kwargs):
        raise AssertionError("the report must not rerun the tuning")

    monkeypatch.setattr(pareto, "tune_pareto", no_tuning)
    monkeypatch.setattr(tuner, "tune_pareto", no_tuning)
    sec = Section("comparison", "c")
    m = add_fair_comparison(ReportContext(), sec)
    for level in ("paper", "nominal", "weighing"):
        fr = shipped_fronts(level)
        assert m["levels"][level]["budgets"] == effort_budgets(fr)
        assert m["levels"][level]["hypervolume"] == hypervolumes(fr)[0]
    names = [getattr(b, "name", None) for b in sec.blocks]
    assert {"comparison_winners", "comparison_equal_effort_paper",
            "comparison_dominance_weighing", "comparison_fronts_nominal",
            "comparison_search_space"} <= set(names)
    assert len(m["winners"]) == 3 * 2 * 3            # levels × drives × budgets


# ---------------------------------------------------------------- the observer's own gains
@pytest.mark.parametrize("name", ["fosmc-obs", "pismc-obs"])
def test_observer_variants_search_the_estimate_updates_own_gains_by_the_loop_rule(name):
    sp = search_space(name)
    dims = {d.name: d for d in sp.dims}
    own = ("estimate_high_gain", "estimate_low_gain", "adaptation_rate")
    assert set(own) <= set(dims)
    designed = controller(name).observer.gains
    for field in own:
        d = dims[field]
        assert d.kind == "loop" and d.designed == getattr(designed, field)
        # the loop-gain rule: ln g in [ln(g0/30), ln(30 g0)] at the paper level
        assert d.low == pytest.approx(math.log(d.designed / SEARCH_FACTOR), rel=1e-12)
        assert d.high == pytest.approx(math.log(d.designed * SEARCH_FACTOR), rel=1e-12)
    # the auxiliary loop's power-law gains shape only e_o, never the estimate: not searched
    assert not {"error_high_gain", "error_low_gain", "adaptive_gain_initial"} & set(dims)


def test_a_searched_observer_gain_reaches_the_observer():
    sp = search_space("fosmc-obs")
    g = sp.gains(sp.designed_x()[None])[0]
    g["adaptation_rate"] = 0.5
    assert controller("fosmc-obs", **g).observer.gains.adaptation_rate == 0.5


# ---------------------------------------------------------------- a front's level is kept
def test_a_front_file_keeps_its_level(tmp_path):
    path = save_fronts(tmp_path / "fr.json", _synthetic())
    assert controller("pismc", gains=path, point=0).information == "paper"
    assert controller("pismc", gains=path, point=0, information="paper").information == "paper"
    with pytest.raises(ValueError, match=r"information='weighing'.*tuned at information "
                                         r"level 'paper'"):
        controller("pismc", gains=path, point=0, information="weighing")


def test_tune_pareto_over_levels_returns_fronts_per_level(monkeypatch):
    calls = []

    def one(names, *, information, **kw):     # the per-level tuning, recorded
        calls.append(information)
        return {"settings": {"information": information}, "controllers": {}}

    real = tuner.tune_pareto

    def dispatch(names=None, **kw):
        if kw.get("information") in ("paper", "nominal", "weighing"):
            return one(names, **kw)
        return real(names, **kw)

    monkeypatch.setattr(tuner, "tune_pareto", dispatch)
    out = real(["pi"], budget=8, population=4, information="all")
    assert list(out) == ["paper", "nominal", "weighing"] == calls
    assert all(f["settings"]["information"] == lv for lv, f in out.items())
    calls.clear()
    out = real(["pi"], budget=8, population=4, information=("weighing", "paper"))
    assert list(out) == ["weighing", "paper"] == calls
    with pytest.raises(ValueError, match="information must be one of"):
        real(["pi"], budget=8, population=4, information=["paper", "full"])


# ---------------------------------------------------------------- the elevator and trip
def test_tune_pareto_on_a_configured_elevator_and_trip_records_and_rides_them():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip

    small = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                           sheave_radius=0.20)
    trip = Trip(rated_speed=1.0, acceleration=0.8, jerk=0.8, distance=3.0)
    # tiny budget, coarse h, short rides: the plumbing, not the numbers
    fr = tune_pareto(["pi"], budget=8, population=4, h=2e-3, params=small, trip=trip,
                     monte_carlo_runs=1, spec=SPEC_OFF)
    st = fr["settings"]
    assert st["params"] == small.to_dict() and st["trip"] == trip.to_dict()
    assert st["duration"] == trip.run_duration and "--config" in st["command"]
    # the search space centres on the gains designed for that elevator and trip
    from elevator_analysis.controllers.gains import designed_gain_set

    pi = designed_gain_set(small, trip)["pi"]["gains"]
    assert [d["designed"] for d in st["search_space"]["pi"]] == [
        pi.proportional_gain, pi.integral_gain]
    assert pi != controller("pi").gains
    # the runs ride the trip's S-curves, not the paper's profiles
    assert all(name.endswith(("comfort", "fast")) for name in st["training"]["runs"])
    train = pareto.training_cases(2e-3, trip.run_duration, small, trip=trip)
    held = pareto.heldout_cases(2e-3, trip.run_duration, small, trip=trip)
    mc = pareto.monte_carlo_cases(1, 2e-3, trip.run_duration, small, trip=trip)
    for c in (*train, *held, *mc):
        assert c.profile.name in ("comfort trip", "fast trip")
        assert c.params.sheave_radius == 0.20
    top = max(float(c.profile.velocity(c.times).max()) for c in train if "comfort" in
              c.profile.name)
    # the S-curve reaches the trip's rated speed to the solver's sampling (1e-9 m/s)
    assert top == pytest.approx(trip.rated_speed, abs=1e-9)


def test_shipped_style_fronts_default_to_the_nominal_elevator_on_the_paper_trip():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip

    st = tuner._settings(locals_=dict(
        seed=0, budget=8, population=4, n_gen=2, h=1e-3, duration=10.0,
        information="paper", spec=Spec(), spaces={}, train=[], robust=[], held=[],
        held_real=[], mc=[], budgets=[1.0], timings={}, revision="r", draws=8,
        params=ElevatorParams(), trip=Trip()))
    assert st["params"] == ElevatorParams().to_dict() and st["trip"] == Trip().to_dict()
    assert "--config" not in st["command"]


def test_tune_pareto_config_end_to_end_and_a_report_on_those_fronts_has_no_caveat(
        tmp_path, capsys):
    from elevator_analysis.cli import main
    from elevator_analysis.config import load_config
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Section
    from elevator_analysis.report.findings import fronts_caveat
    from elevator_analysis.report.sections.fair import add_fair_comparison

    cfg = tmp_path / "small.toml"
    cfg.write_text("[elevator]\ncar_mass = 1000.0\nrated_load = 630.0\n"
                   "counterweight_mass = 1250.0\nsheave_radius = 0.20\n"
                   "[trip]\nrated_speed = 1.6\ndistance = 9.0\n")
    out = tmp_path / "fronts.json"
    # a tiny budget, coarse h: the plumbing end to end, not the numbers
    rc = main(["tune", "--pareto", "--controller", "pi", "--budget", "8", "--population",
               "4", "--h", "0.002", "--quiet", "--config", str(cfg), "--out", str(out)])
    assert rc == 0
    fr = json.loads(out.read_text())
    loaded = load_config(cfg)
    st = fr["settings"]
    assert st["params"] == loaded["params"].to_dict()
    assert st["trip"] == loaded["trip"].to_dict()
    assert st["duration"] == loaded["trip"].run_duration
    # the caveat: none for fronts of the configured elevator and trip, one for the shipped
    assert fronts_caveat(loaded["params"], st["params"], trip=loaded["trip"],
                         fronts_trip=st["trip"]) == ""
    assert "nominal elevator's" in fronts_caveat(loaded["params"], trip=loaded["trip"])
    assert "the trip" in fronts_caveat(loaded["params"], st["params"], fronts_trip=st["trip"])
    # the report's fair comparison on those fronts ([report] fronts, relative to the file)
    cfg.write_text(cfg.read_text() + '[report]\nfronts = "fronts.json"\n')
    loaded = load_config(cfg)
    ctx = ReportContext(params=loaded["params"], config=loaded)
    m = add_fair_comparison(ctx, Section("comparison", "c"))
    assert list(m["levels"]) == ["paper"]
    assert fronts_caveat(ctx.params, m["settings"]["params"], trip=ctx.trip,
                         fronts_trip=m["settings"]["trip"]) == ""
    assert not capsys.readouterr().err.count("Traceback")


def test_fronts_by_level_reads_one_file_or_the_levels_beside_a_name(tmp_path):
    from elevator_analysis.controllers.fronts import fronts_by_level, shipped_fronts_path

    assert list(fronts_by_level(shipped_fronts_path("weighing"))) == ["weighing"]
    save_fronts(tmp_path / "f-nominal.json", shipped_fronts("nominal"))
    assert list(fronts_by_level(tmp_path / "f.json")) == ["nominal"]
    with pytest.raises(ValueError, match=r"g\.json: no fronts file, nor any of"):
        fronts_by_level(tmp_path / "g.json")
    save_fronts(tmp_path / "f-paper.json", shipped_fronts("weighing"))   # misnamed
    with pytest.raises(ValueError, match="has no fronts at information level 'paper'"):
        fronts_by_level(tmp_path / "f.json")


def test_the_theory_notes_observer_counts_are_the_shipped_fronts():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "theory" / "fair.rst").read_text()
    para = text.split("At 1000 candidates the shipped")[1].split("\n\n")[0]
    para = " ".join(para.split())
    feas = {lv: {n: shipped_fronts(lv)["controllers"][n]["feasible"]
                 for n in ("fosmc-obs", "pismc-obs")} for lv in ("paper", "nominal",
                                                                "weighing")}
    assert (f"{feas['paper']['fosmc-obs']} (FOSMC + observer) and "
            f"{feas['paper']['pismc-obs']} (PISMC + observer) feasible") in para
    assert f"{feas['weighing']['fosmc-obs']} and {feas['weighing']['pismc-obs']} at" in para
    assert feas["nominal"] == {"fosmc-obs": 0, "pismc-obs": 0} and "none at" in para
    osc = [shipped_fronts("nominal")["controllers"][n]["training_violations"]["oscillation"]
           for n in ("fosmc-obs", "pismc-obs")]
    assert f"{osc[0]} and {osc[1]} of the 1000" in para


def test_report_with_a_missing_fronts_file_is_one_line_before_any_work(tmp_path, capsys):
    from elevator_analysis.cli import main

    cfg = tmp_path / "c.toml"
    cfg.write_text('[report]\nfronts = "nowhere.json"\n')
    rc = main(["report", "--config", str(cfg), "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "[report] fronts" in err and "nowhere.json" in err
    assert not (tmp_path / "r").exists()


def test_the_no_front_sentence_names_the_criterion_the_counts_make_ruling():
    from elevator_analysis.report.fair_text import empty_fronts_sentence, ruling_criterion

    def fronts(violations, robust):
        return {"paper": {"controllers": {"fosmc-obs": {
            "evaluations": 100, "feasible": 0, "front": [],
            "training_violations": violations, "robustness_failures": robust}}}}

    text = empty_fronts_sentence(fronts({"oscillation": 40, "rmse": 10}, 55))
    assert ruling_criterion(fronts({"oscillation": 40}, 55)["paper"]["controllers"][
        "fosmc-obs"]) == ("robustness", 55)
    assert "the robustness runs (clean in training), failed by 55 of its 100" in text
    # the counts flip, the criterion flips
    text = empty_fronts_sentence(fronts({"oscillation": 40, "rmse": 70}, 5))
    assert "the rim-RMSE limit, broken by 70 of its 100 candidates" in text
    text = empty_fronts_sentence(fronts({"oscillation": 100, "rmse": 70}, 0))
    assert "the oscillation limit, broken by every candidate" in text
    assert empty_fronts_sentence({"paper": {"controllers": {"pi": {
        "evaluations": 4, "feasible": 4, "front": [{}]}}}}) == ""
