"""Fair tuning: same budget for every controller, the optimiser improves a known objective,
the defaults compete, tuned gains round-trip through the gains file."""

from __future__ import annotations

import json
import math

import pytest

from elevator_analysis.controllers.factory import controller
from elevator_analysis.robustness.tuning import (
    POPULATION,
    TUNABLE_GAINS,
    heldout_cases,
    load_tuned_gains,
    save_tuned_gains,
    training_cases,
    tune,
)

TARGET = 3.0


def bowl(name, sets, cases):
    """Stand-in evaluation: RMSE grows with the squared log-distance of every gain to 3."""
    out = []
    for g in sets:
        v = sum((math.log(x) - math.log(TARGET)) ** 2 for x in g.values())
        out.append([{"rmse": 1e-3 * (1 + v), "mae": 1e-3, "car_rmse": 1e-3, "peak_torque": 1.0,
                     "torque_variation": 1.0, "saturated_fraction": 0.0, "diverged": False}
                    for _ in cases])
    return out


@pytest.mark.parametrize("name", ["fosmc-obs", "fosmc", "pismc"])
def test_same_budget_and_improvement(name):
    r = tune(name, budget=40, seed=1, evaluate=bowl, duration=1.0, h=2e-3)
    assert r.evaluations == 40                    # identical for every controller
    assert r.objective <= r.objective_before      # the defaults are in the first population
    assert r.objective < r.objective_before       # and the bowl is not centred on them
    assert set(r.settings["tuned"]) == set(TUNABLE_GAINS[name])


def test_penalties_act_as_constraints():
    def saturating(name, sets, cases):
        rows = bowl(name, sets, cases)
        for g, ms in zip(sets, rows, strict=True):
            big = max(g.values()) > 2 * TARGET           # large gains saturate the drive
            for m in ms:
                m["saturated_fraction"] = 0.5 if big else 0.0
        return rows

    r = tune("pismc", budget=40, evaluate=saturating, duration=1.0, h=2e-3)
    assert max(r.gains[k] for k in TUNABLE_GAINS["pismc"]) <= 2 * TARGET


def test_budget_and_controller_checks():
    with pytest.raises(ValueError, match="budget"):
        tune("fosmc", budget=POPULATION, evaluate=bowl)
    with pytest.raises(ValueError, match="multiple of"):   # 25 would silently run 20
        tune("fosmc", budget=2 * POPULATION + 5, evaluate=bowl)
    with pytest.raises(ValueError, match="unknown controller"):
        tune("lqr", evaluate=bowl)


def test_training_and_heldout_are_disjoint():
    train, held = training_cases(duration=1.0), heldout_cases(duration=1.0)
    assert {c.payload for c in train}.isdisjoint({c.payload for c in held})
    assert {c.profile.name for c in held} - {c.profile.name for c in train}   # a new profile


def test_tuned_gains_file_roundtrip(tmp_path):
    r = tune("fosmc", budget=20, evaluate=bowl, duration=1.0, h=2e-3)
    path = save_tuned_gains(tmp_path / "tuned.json", {"fosmc": r})
    loaded = load_tuned_gains(path)
    assert set(loaded) == {"fosmc"}
    built = controller("fosmc", **loaded["fosmc"])
    assert built.gains.to_dict() == r.gains                      # exact JSON round trip
    assert controller("fosmc", gains=str(path)).gains.to_dict() == r.gains
    record = json.loads((tmp_path / "tuned.tuning.json").read_text())
    assert record["fosmc"]["evaluations"] == 20
