"""The comparison at equal information: the budgets are fixed before tuning, the choice
within a budget uses the training values alone, the robustness constraint makes a
candidate infeasible, every controller meets the same draws, the fronts load per level
with one-line errors, and the generated table's sentences follow its numbers."""

from __future__ import annotations

import copy
import dataclasses
import json
import math

import numpy as np
import pytest

import elevator_analysis.robustness.pareto_tuner as tuner
from elevator_analysis.controllers.fronts import (
    best_within,
    fronts_level,
    load_fronts,
    shipped_fronts,
    shipped_fronts_path,
)
from elevator_analysis.report.fair_text import (
    boundary_layer_sentence,
    level_sentence,
    margins_sentence,
    winners_table,
)
from elevator_analysis.robustness.pareto import (
    effort_budgets,
    equal_effort_table,
    heldout_cases,
    robustness_cases,
    search_space,
    torque_budgets,
    training_cases,
    tune_pareto,
)
from elevator_analysis.simulation.cases import Case, Disturbance
from elevator_analysis.simulation.spec import Spec

H, DURATION = 2e-3, 0.6       # short, coarse rides: the procedure, not its numbers


@pytest.fixture(scope="module")
def tiny():
    return tune_pareto(["pi", "pismc"], budget=8, population=4, seed=1, h=H,
                       duration=DURATION, monte_carlo_runs=2)


# ------------------------------------------------------------------ budgets
def test_budgets_are_fixed_before_tuning_and_no_front_moves_them(tiny):
    before = torque_budgets(training_cases(H, DURATION))
    assert tiny["settings"]["budgets"] == before
    # 10, 30, 100 times one number, the ideal feed-forward's torque variation
    assert [b / before[0] for b in before] == pytest.approx([1.0, 3.0, 10.0], rel=1e-12)
    changed = copy.deepcopy(tiny)
    for entry in changed["controllers"].values():
        for p in entry["front"]:
            p["torque_variation"] *= 7.0
            p["held_out_torque_variation"] *= 0.1
            p["rmse"] *= 3.0
        entry["front"] = entry["front"][:1]
    assert effort_budgets(changed) == effort_budgets(tiny) == before


def test_the_feedforward_effort_is_the_sum_of_the_torque_steps():
    # an acceleration trapezoid (jerk j for 1 s, hold for 1 s, −j for 1 s) on the nominal
    # elevator: T_ff = K a + c v + T_c sgn(v) + T_g with K = J_eq/R, c = H/R, constant T_g
    # (massless ropes). a rises by A and falls by A while v only grows, so the variation is
    # K A + c v1 (rise), c (v2 − v1) (hold), K A − c (v3 − v2) (fall: K j > c a, the
    # acceleration term wins every step), plus the one step T_c at the start
    from elevator_analysis.controllers.information import nominal_model
    from elevator_analysis.profiles.reference import Profile

    j = 0.5
    profile = Profile.from_jerk([1.0, 1.0, 1.0], [j, 0.0, -j], t_end=3.0)
    case = Case(profile=profile, duration=3.0, h=1e-3, payload=400.0)
    p = case.params
    K = float(nominal_model(p, "weighing", p.payload, [case], 1).inv_b[0])
    c = p.viscous_friction / p.sheave_radius
    A, v1, v2, v3 = j, 0.5 * j, 1.5 * j, 2.0 * j
    expected = (K * A + c * v1) + c * (v2 - v1) + (K * A - c * (v3 - v2)) + p.coulomb_friction
    # the samples fall on the phase boundaries; round-off of 3000 sums only
    assert torque_budgets([case], (1.0,))[0] == pytest.approx(expected, rel=1e-9)


# ------------------------------------------------------------------ selection
def test_the_choice_within_a_budget_uses_the_training_values_alone(tiny):
    for name, entry in tiny["controllers"].items():
        front = entry["front"]
        if len(front) < 2:
            continue
        chosen = [front.index(best_within(front, b)) if best_within(front, b) else None
                  for b in tiny["settings"]["budgets"]]
        shuffled = copy.deepcopy(front)
        keys = [k for k in shuffled[0] if k.startswith("held_out_")]
        order = np.random.default_rng(0).permutation(len(shuffled))[::-1]
        for k in keys:                           # permute every held-out value
            vals = [shuffled[i][k] for i in order]
            for p, v in zip(shuffled, vals, strict=True):
                p[k] = v
        again = [shuffled.index(best_within(shuffled, b)) if best_within(shuffled, b)
                 else None for b in tiny["settings"]["budgets"]]
        assert again == chosen, name


def test_best_within_takes_the_lowest_training_rmse_not_the_held_out():
    front = [{"rmse": 2e-3, "torque_variation": 1e5, "held_out_rmse": 1e-4},
             {"rmse": 1e-3, "torque_variation": 2e5, "held_out_rmse": 9e-3},
             {"rmse": 5e-4, "torque_variation": 9e5, "held_out_rmse": 1e-5}]
    assert best_within(front, 3e5) is front[1]         # not the held-out best, front[0]
    assert best_within(front, 1e6) is front[2]
    assert best_within(front, 5e4) is None
    front[1]["rmse"] = math.nan                         # no training result: never chosen
    assert best_within(front, 3e5) is front[0]


# ------------------------------------------------------------------ robustness
def test_a_candidate_failing_the_robustness_runs_is_infeasible():
    train = heldout_cases(H, DURATION)[:2]              # calm rides, ideal drive
    # a robustness run no gain set survives in spec: a torque step far above the limit
    kick = dataclasses.replace(train[0], name="kick", disturbance=Disturbance(
        "step", 1e5, start=0.0))
    lenient = Spec(max_rmse=math.inf, max_oscillation=math.inf, max_stop_error=math.inf,
                   max_rollback=math.inf)                # the torque limit alone
    sp = search_space("pi")
    problem = tuner.ParetoProblem("pi", sp, train, [kick], "weighing", lenient)
    out = {}
    problem._evaluate(sp.designed_x()[None, :], out)
    m = problem.archive[0]
    assert m["out_of_spec"] == 0                        # in spec on every training run
    assert m["robust_out_of_spec"] == 1 and out["G"][0, 1] > 0   # but not on the kick
    assert not tuner._feasible(m)
    # without the kick the same candidate is feasible
    calm = tuner.ParetoProblem("pi", sp, train, [train[1]], "weighing", lenient)
    out = {}
    calm._evaluate(sp.designed_x()[None, :], out)
    assert tuner._feasible(calm.archive[0]) and np.all(out["G"][0] <= 0)


def test_robustness_runs_are_made_only_for_candidates_clean_in_training():
    train = heldout_cases(H, DURATION)[:1]
    strict = Spec(max_rmse=0.0)                          # nothing is in spec
    sp = search_space("pi")
    problem = tuner.ParetoProblem("pi", sp, train, train, "paper", strict)
    out = {}
    problem._evaluate(sp.designed_x()[None, :], out)
    assert problem.archive[0]["out_of_spec"] == 1
    assert problem.archive[0]["robust_out_of_spec"] is None      # not run
    assert out["G"][0, 1] > 0                            # and not counted as feasible


def test_robustness_cases_add_a_sample_of_delay_and_take_the_corners():
    from elevator_analysis.robustness.distributions import Uncertainty

    train = training_cases(H, DURATION)
    rob = robustness_cases(train)
    assert len(rob) == 2 * len(train)
    for c, r in zip(train, rob[:len(train)], strict=True):
        assert r.drive.delay_samples == c.drive.delay_samples + 1 and r.params == c.params
    u = Uncertainty()
    corners = {(r.params.rope_axial_stiffness, r.params.sheave_inertia)
               for r in rob[len(train):]}
    ea, J = u.rope_axial_stiffness.support, u.sheave_inertia.support
    assert corners == {(e, j) for e in ea for j in J}


# ------------------------------------------------------------------ common random numbers
def test_every_controller_and_candidate_meets_the_same_draws(monkeypatch):
    seen: dict[str, list] = {}
    real = tuner._evaluate

    def key(c):          # everything a run is made of (the profile by its name)
        return (c.name, c.payload, c.profile.name, c.h, c.duration, c.disturbance, c.noise,
                c.params, c.drive)

    def spy(name, gain_sets, cases, information="paper", design=None):
        seen.setdefault(name, []).append([key(c) for c in cases])
        return real(name, gain_sets, cases, information, design)

    monkeypatch.setattr(tuner, "_evaluate", spy)
    tune_pareto(["pi", "fosmc"], budget=8, population=4, seed=2, h=H, duration=DURATION,
                monte_carlo_runs=1)
    train = [key(c) for c in training_cases(H, DURATION)]
    for name in ("pi", "fosmc"):
        assert seen[name][0] == train                     # the first generation's runs
        trainings = [c for c in seen[name] if c == train]
        assert len(trainings) >= 2, name                  # every generation, the same
    # the draws differ from each other (a real sample), with a weighing error each
    assert len({c.params.payload for c in training_cases(H, DURATION)}) == 8
    assert all(abs(c.drive.load_weighing_error) <= 0.05 and c.drive.delay_samples == 1
               for c in training_cases(H, DURATION))


# ------------------------------------------------------------------ levels
@pytest.mark.parametrize("level", ["paper", "nominal", "weighing"])
def test_each_level_loads_with_its_level(level):
    fr = shipped_fronts(level)
    assert fr["settings"]["information"] == level
    assert shipped_fronts_path(level).name == f"fronts-{level}.json"
    from elevator_analysis.controllers.factory import controller

    for name, entry in fr["controllers"].items():
        if entry["front"]:
            c = controller(name, gains=shipped_fronts_path(level), point=0)
            assert c.information == level


def test_an_unknown_level_or_one_a_file_lacks_is_a_one_line_error(tmp_path, capsys):
    with pytest.raises(ValueError, match="information must be one of"):
        shipped_fronts("full")
    with pytest.raises(ValueError, match="has no fronts at information level 'weighing'"):
        fronts_level(shipped_fronts("paper"), "weighing", "x.json")
    from elevator_analysis.cli import main

    for argv in (["tune", "--pareto", "--information", "full", "--quiet"],
                 ["tune", "--information", "paper", "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "information" in err and "Traceback" not in err


def test_all_levels_write_one_file_each(tmp_path):
    from elevator_analysis.cli.sweep import level_path, pareto_levels

    levels = pareto_levels("all")
    assert levels == ["paper", "nominal", "weighing"]
    assert [level_path(tmp_path / "f.json", lv, levels).name for lv in levels] == [
        "f-paper.json", "f-nominal.json", "f-weighing.json"]
    assert level_path(tmp_path / "f.json", "nominal", ["nominal"]).name == "f.json"


def test_a_fronts_file_round_trips_with_its_level(tiny, tmp_path):
    path = tuner.save_fronts(tmp_path / "f.json", tiny)
    back = load_fronts(path)
    assert json.loads(json.dumps(back)) == json.loads(json.dumps(tiny))
    assert fronts_level(back, "paper") is back


# ------------------------------------------------------------------ the generated table
def _fronts(values, budgets=(1e5,)):
    """Fronts of one point per controller: ``values[name] = (rim, car, realistic rim,
    realistic car, out-of-spec rate)``."""
    ctrl = {}
    for name, (r, c, rr, rc, oos) in values.items():
        ctrl[name] = {"front": [{"gains": {}, "rmse": r, "torque_variation": 1.0,
                                 "car_rmse": c, "held_out_rmse": r, "held_out_car_rmse": c,
                                 "held_out_torque_variation": 1.0,
                                 "held_out_realistic_rmse": rr,
                                 "held_out_realistic_car_rmse": rc,
                                 "monte_carlo": {"runs": 4, "out_of_spec_rate": oos,
                                                 "diverged_rate": 0.0}}]}
    return {"controllers": ctrl, "settings": {"budgets": list(budgets)}}


def test_the_winners_table_and_its_sentences_follow_the_numbers():
    fr = _fronts({"pi": (1e-3, 4e-3, 2e-3, 5e-3, 0.25),
                  "pismc": (2e-3, 3e-3, 1e-3, 6e-3, 0.0)})
    win = winners_table({"weighing": fr})
    ideal, real = win
    assert (ideal["drive"], ideal["rim"], ideal["car"]) == ("ideal", "pi", "pismc")
    assert (real["drive"], real["rim"], real["car"]) == ("realistic", "pismc", "pi")
    assert ideal["rim_out_of_spec_rate"] == 0.25 and real["rim_out_of_spec_rate"] == 0.0
    s = level_sentence(win, "weighing", "ideal")
    assert "PI has the lowest held-out rim-speed RMSE within every budget" in s
    assert "out of spec in 25 %" in s and "on car speed PISMC within every budget" in s
    s = level_sentence(win, "weighing", "realistic")
    assert "PISMC has the lowest" in s and "out of spec in 0 %" in s and "car speed PI " in s
    # flip the rim numbers: the sentence flips
    fr["controllers"]["pi"]["front"][0]["held_out_rmse"] = 5e-3
    assert "PISMC has the lowest" in level_sentence(winners_table({"weighing": fr}),
                                                    "weighing", "ideal")


def test_the_finding_counts_the_cells_the_paper_method_wins():
    from elevator_analysis.report.findings import fair_finding

    fr = _fronts({"fosmc-obs": (1e-3, 4e-3, 2e-3, 5e-3, 0.5),
                  "pi": (2e-3, 3e-3, 1e-3, 6e-3, 0.0)})
    text = fair_finding(winners_table({"paper": fr}))
    assert "lowest rim-speed RMSE in 1 of the 2 level × drive × budget cells" in text
    assert "FOSMC + observer has the lowest held-out rim-speed RMSE" in text
    fr["controllers"]["fosmc-obs"]["front"][0]["held_out_rmse"] = 9e-3
    assert "in none of the 2" in fair_finding(winners_table({"paper": fr}))


def test_a_boundary_layer_and_a_small_modulus_margin_are_said():
    rows = [{"controller": "pismc", "budget": 1e5, "point": 0, "boundary_layer": 3e-3,
             "margins": {"modulus_margin": 0.3, "phase_margin": 25.0, "gain_margin": 1.6}},
            {"controller": "pi", "budget": 1e5, "point": 0, "boundary_layer": math.nan,
             "margins": {"modulus_margin": 0.7, "phase_margin": 50.0, "gain_margin": 2.8}},
            {"controller": "fosmc", "budget": 1e5, "point": 0, "boundary_layer": 0.0,
             "margins": None}]
    s = boundary_layer_sentence(rows)
    assert "PISMC (φ = 0.003 m/s" in s and "forfeits finite-time reaching" in s
    assert "FOSMC" not in s and "PI " not in s
    m = margins_sentence(rows)
    assert "Modulus margin below 0.5:** PISMC within 1e+05 N·m." in m
    assert "FOSMC has no margins: the law is not linear at e = 0" in m
    rows[0]["margins"]["modulus_margin"] = 0.6
    assert "below 0.5" not in margins_sentence(rows)


def test_every_chosen_point_without_stored_margins_is_named_whatever_its_law():
    rows = [{"controller": n, "budget": 1e5, "point": 0, "boundary_layer": 0.0,
             "margins": None} for n in ("pismc-obs", "pismc", "fosmc")]
    rows.append({"controller": "pi", "budget": 1e5, "point": None, "margins": None})
    named = margins_sentence(rows).split(" have no margins")[0]
    assert named == "FOSMC, PISMC and PISMC + observer"


def test_the_equal_effort_rows_carry_both_drives(tiny):
    rows = equal_effort_table(tiny)
    assert {"held_out_realistic_rmse", "held_out_realistic_car_rmse", "out_of_spec_rate",
            "margins", "boundary_layer"} <= set(rows[0])


# ------------------------------------------------------------------ the search range per level
def test_the_search_range_reaches_down_by_the_levels_inertia_ratio():
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.pareto import SEARCH_FACTOR, inertia_ratio

    p = ElevatorParams()
    # J_eq at the design payload (half the rated load) over the sheave's J, by hand
    m_d = 0.5 * p.rated_load
    J_eq = p.sheave_inertia + p.sheave_radius ** 2 * (
        p.car_total_mass - p.payload + m_d + p.counterweight_mass)
    assert inertia_ratio("paper") == 1.0
    for level in ("nominal", "weighing"):
        r = inertia_ratio(level)
        assert r == pytest.approx(J_eq / p.sheave_inertia, rel=1e-12)
        for name in ("pi", "pismc", "fosmc-obs"):
            paper, here = search_space(name), search_space(name, level)
            for a, b in zip(paper.dims, here.dims, strict=True):
                if a.kind == "layer":
                    assert (a.low, a.high) == (b.low, b.high)     # φ is in m/s: unchanged
                    continue
                assert b.high == a.high and b.centre == a.centre
                assert math.exp(b.low) == pytest.approx(b.centre / (SEARCH_FACTOR * r),
                                                        rel=1e-12)


def test_each_front_says_why_candidates_were_infeasible(tiny):
    for name, entry in tiny["controllers"].items():
        v = entry["training_violations"]
        assert all(0 < k <= entry["evaluations"] for k in v.values()), name
        assert set(v) <= {"diverged", *Spec().limits}
        # a candidate is feasible, out of spec in training, or clean there and not robust
        assert entry["feasible"] + entry["robustness_failures"] <= entry["evaluations"]
    assert tuner._why([{"violations": ["rmse"], "out_of_spec": 1, "robust_out_of_spec": None},
                       {"violations": [], "out_of_spec": 0, "robust_out_of_spec": 2},
                       {"violations": [], "out_of_spec": 0, "robust_out_of_spec": 0}]) == {
        "training_violations": {"rmse": 1}, "robustness_failures": 1}


def test_the_shared_budget_holds_a_point_of_every_front_chosen_by_training_values():
    from elevator_analysis.controllers.fronts import best_within, shipped_fronts
    from elevator_analysis.robustness.pareto_effort import effort_budgets, shared_budget

    for level in ("paper", "nominal", "weighing"):
        fronts = shipped_fronts(level)
        budget = shared_budget(fronts)
        assert budget in effort_budgets(fronts)
        with_front = [e["front"] for e in fronts["controllers"].values() if e["front"]]
        assert all(best_within(f, budget) is not None for f in with_front), level
        smaller = [b for b in effort_budgets(fronts) if b < budget]
        # the smallest such budget: a smaller one leaves some front without a point
        assert all(any(best_within(f, b) is None for f in with_front) for b in smaller)


# ------------------------------------------------------------------ the seed check
def _toy(seed: int, rmse: dict, budgets=(2.0,)) -> dict:
    return {"settings": {"budgets": list(budgets), "seed": seed}, "controllers": {
        n: {"front": [{"gains": {}, "rmse": x, "torque_variation": 1.0, "held_out_rmse": x,
                       "held_out_car_rmse": x, "held_out_realistic_rmse": x,
                       "held_out_realistic_car_rmse": x}] if x is not None else []}
        for n, x in rmse.items()}}


@pytest.mark.parametrize("level", ["paper", "nominal", "weighing"])
def test_the_chosen_points_alone_choose_as_the_whole_fronts(level):
    from elevator_analysis.robustness.pareto import chosen_points

    fr = shipped_fronts(level)
    small = chosen_points(fr)
    assert winners_table({level: small}) == winners_table({level: fr})
    assert equal_effort_table(small) == [
        {**r, "point": None if r["point"] is None else
         small["controllers"][r["controller"]]["front"].index(
             fr["controllers"][r["controller"]]["front"][r["point"]])}
        for r in equal_effort_table(fr)]
    assert small["settings"]["chosen_only"] == effort_budgets(fr)


def test_the_seed_check_sentence_counts_moved_winners_and_flips_with_the_numbers():
    from elevator_analysis.report.fair_text import seed_check_sentence

    same = seed_check_sentence({"paper": _toy(0, {"pi": 1e-3, "pismc": 2e-3})},
                               {"paper": _toy(1, {"pi": 1.1e-3, "pismc": 2e-3})})
    assert "median of 5 % and at most +10 % (PI at level 'paper' within 2 N·m)" in same
    assert "another controller in 0 of the 2 level × drive × budget cells" in same
    moved = seed_check_sentence({"paper": _toy(0, {"pi": 1e-3, "pismc": 2e-3})},
                                {"paper": _toy(1, {"pi": 1e-3, "pismc": 0.5e-3})})
    assert "at most -75 % (PISMC" in moved
    assert ("rim-speed RMSE goes to another controller in 2 of the 2 level × drive × budget "
            "cells (paper, ideal drive, 2 N·m: PISMC instead of PI; paper, realistic drive, "
            "2 N·m: PISMC instead of PI)") in moved
    lost = seed_check_sentence({"paper": _toy(0, {"pi": 1e-3, "pismc": 2e-3})},
                               {"paper": _toy(1, {"pi": 1e-3, "pismc": None})})
    assert "1 of the 2 level × budget × controller choices have a point with one seed only" \
        in lost


def test_a_seed_check_at_other_budgets_or_controllers_is_refused():
    from elevator_analysis.robustness.pareto import seed_spread

    with pytest.raises(ValueError, match="other budgets"):
        seed_spread({"paper": _toy(0, {"pi": 1e-3})},
                    {"paper": _toy(1, {"pi": 1e-3}, budgets=(3.0,))})
    with pytest.raises(ValueError, match="other controllers"):
        seed_spread({"paper": _toy(0, {"pi": 1e-3})}, {"paper": _toy(1, {"pismc": 1e-3})})
    with pytest.raises(ValueError, match="other levels"):
        seed_spread({"paper": _toy(0, {"pi": 1e-3})}, {"weighing": _toy(1, {"pi": 1e-3})})


@pytest.mark.parametrize("level", ["paper", "nominal", "weighing"])
def test_the_shipped_seed_check_is_the_shipped_tuning_with_another_seed(level):
    from elevator_analysis.controllers.fronts import shipped_seed_check

    fr, check = shipped_fronts(level), shipped_seed_check(level)
    own = {"seed", "seconds", "revision", "command", "versions", "chosen_only"}
    a, b = fr["settings"], check["settings"]
    assert {k: v for k, v in a.items() if k not in own} == {
        k: v for k, v in b.items() if k not in own}
    assert b["seed"] != a["seed"] and b["chosen_only"] == effort_budgets(fr)
    for name, entry in check["controllers"].items():
        assert len(entry["front"]) <= len(b["chosen_only"]), name
