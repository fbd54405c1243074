"""The Python API: sizes refused before anything is allocated, loose types and values named
with their range, and the fronts and gains files read into clean ``ValueError``s."""

from __future__ import annotations

import json
import math

import pytest
from test_sweep import fake_run

from elevator_analysis.robustness.sweep import SweepSpec, run_sweep

SPEC = SweepSpec(chunk_size=4, seed=3)


def test_sizes_are_refused_before_allocation():
    from elevator_analysis.profiles.reference import MAX_PROFILE_SAMPLES, scurve
    from elevator_analysis.robustness.sweep import MAX_RUNS
    from elevator_analysis.simulation.cases import MAX_SAMPLES, Case

    with pytest.raises(ValueError, match="MAX_SAMPLES"):
        Case(h=1e-9)
    Case(h=1e-3, duration=3600.0)                        # an hour at 1 ms is allowed
    assert Case(h=1e-3, duration=3600.0).n_samples <= MAX_SAMPLES + 1
    with pytest.raises(ValueError, match=r"runs must be > 0 and <= 1000000"):
        run_sweep(MAX_RUNS + 1, SPEC, run_fn=fake_run, workers=1)
    with pytest.raises(ValueError, match="MAX_PROFILE_SAMPLES"):
        scurve(13.2, 2.5, 1.5, 1.0).sample(1e-8)
    assert scurve(13.2, 2.5, 1.5, 1.0).sample(1e-3)["t"].size < MAX_PROFILE_SAMPLES
    with pytest.raises(ValueError, match="chunk_size"):
        SweepSpec(chunk_size=10_000, duration=3600.0)    # 1e4 runs x 3.6e6 samples a batch


@pytest.mark.parametrize("call, exc, name", [
    (lambda: __import__("elevator_analysis").ElevatorParams(car_mass=True), ValueError,
     "car_mass"),
    (lambda: SweepSpec(params={}), TypeError, "params"),
    (lambda: SweepSpec(uncertainty="uniform(0, 1)"), TypeError, "uncertainty"),
    (lambda: SweepSpec(seed=True), ValueError, "seed"),
    (lambda: SweepSpec(h=True), ValueError, "h"),
    (lambda: SweepSpec(gains=[1]), TypeError, "gains"),
    (lambda: run_sweep(True, SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep(2.5, SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep("4", SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep([0, 1.5], SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep(4, {"seed": 1}, run_fn=fake_run, workers=1), TypeError, "spec"),
    (lambda: __import__("elevator_analysis").modal_table({}), TypeError, "params"),
    (lambda: __import__("elevator_analysis").build_report("unused", params={}), TypeError,
     "params"),
    (lambda: __import__("elevator_analysis").build_report("unused", sections="model"),
     TypeError, "sections"),
])
def test_loose_api_types_name_the_argument(call, exc, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(exc, match=name):
        call()
    assert not (tmp_path / "unused").exists()


def test_an_optimal_profile_refuses_an_end_before_arrival():
    from elevator_analysis.profiles.optimal import optimal_profile
    from elevator_analysis.profiles.reference import min_time, scurve

    with pytest.raises(ValueError, match="t_end must be at least"):
        optimal_profile(13.2, t_end=1.0)
    with pytest.raises(ValueError, match="t_end must be at least"):
        scurve(13.2, 2.5, 1.5, 1.0, t_end=1.0)
    T = min_time(13.2, 2.5, 1.5, 1.0)
    assert scurve(13.2, 2.5, 1.5, 1.0, t_end=T).t_end == pytest.approx(T, rel=1e-12)


@pytest.mark.parametrize("kw", [{"j_max": 1e300}, {"a_max": 1e-300}, {"v_max": 1e300},
                                {"distance": 1e300}])
def test_extreme_profile_limits_are_range_errors(kw):
    from elevator_analysis.profiles.reference import min_time, scurve

    args = {"distance": 13.2, "v_max": 2.5, "a_max": 1.5, "j_max": 1.0, **kw}
    name = next(iter(kw))
    for fn in (min_time, scurve):
        with pytest.raises(ValueError, match=rf"{name} must be in"):
            fn(**args)


def test_the_grid_step_is_validated_with_its_range():
    """``simulate_batch(grid_step=-1)`` names the argument and its range."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import simulate_batch

    case = paper_cases(h=5e-3, duration=0.1)[1]
    for bad in (-1.0, 0.0, 5.0, float("nan")):
        with pytest.raises(ValueError, match=r"grid_step must be in \(0, 1\]"):
            simulate_batch([case], controller("pismc"), grid_step=bad)


# ============================================================ fronts and gains files
def _fronts_file(tmp_path, change=None):
    from elevator_analysis.controllers.fronts import shipped_fronts

    data = json.loads(json.dumps(shipped_fronts("weighing")))   # its PISMC front has points
    if change is not None:
        change(data["controllers"]["pismc"]["front"])
    path = tmp_path / "fronts.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("point", [math.inf, -math.inf, math.nan, -1, 1.5, 10**30, True,
                                   "3", None], ids=repr)
def test_a_front_point_index_is_a_whole_number_in_range(tmp_path, point):
    from elevator_analysis.controllers.factory import controller

    path = _fronts_file(tmp_path)
    kwargs = {"point": point} if point is not None else {}
    with pytest.raises(ValueError, match="point" if point is not None else "Pareto-front"):
        controller("pismc", gains=path, **kwargs)


def _drop(key):
    def change(front):
        del front[2][key]
    return change


def _held_out_nan(front):
    front[0]["held_out_rmse"] = float("nan")     # the best point, by far, is NaN


@pytest.mark.parametrize("change, fragment", [
    (_drop("gains"), "point 2: no 'gains'"),
    (_drop("held_out_rmse"), "point 2: no 'held_out_rmse'"),
    (_drop("torque_variation"), "point 2: no 'torque_variation'"),
    (lambda f: f[1].update(gains=[1, 2]), "point 1: 'gains' must map gain names to numbers"),
    (lambda f: f[1].update(rmse="low"), "point 1: 'rmse' must be a number"),
    (lambda f: f.__setitem__(0, 7), "point 0 is a value of type int, not a mapping"),
], ids=["no-gains", "no-held-out-rmse", "no-torque-variation", "gains-a-list",
        "a-metric-text", "a-point-a-number"])
def test_a_damaged_front_file_is_a_value_error_naming_the_point(tmp_path, change, fragment):
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.controllers.fronts import load_fronts

    path = _fronts_file(tmp_path, change)
    for call in (lambda: load_fronts(path),
                 lambda: controller("pismc", gains=path, point=0),
                 lambda: controller("pismc", gains=path, max_torque_variation=1e6)):
        with pytest.raises(ValueError) as err:
            call()
        assert "fronts.json" in str(err.value) and fragment in str(err.value)


def test_a_front_point_whose_training_rmse_is_nan_is_never_the_best(tmp_path):
    from elevator_analysis.controllers.fronts import best_within, front_point, load_fronts

    fronts = load_fronts(_fronts_file(tmp_path))
    front = fronts["controllers"]["pismc"]["front"]
    finite = [p["rmse"] for p in front]
    best_index = min(range(len(front)), key=finite.__getitem__)
    front[best_index]["rmse"] = float("nan")
    chosen = best_within(front, math.inf)
    assert chosen is not front[best_index] and math.isfinite(chosen["rmse"])
    assert chosen["rmse"] == min(v for k, v in enumerate(finite) if k != best_index)
    for p in front:
        p["rmse"] = float("nan")
    with pytest.raises(ValueError, match="no point of the 'pismc' front"):
        front_point(fronts, "pismc", max_torque_variation=1e9)


@pytest.mark.parametrize("data, fragment", [
    ({"pismc": {"gains": [1, 2]}}, "'pismc' 'gains' must be a mapping"),
    ({"pismc": {"gains": "fast"}}, "'pismc' 'gains' must be a mapping"),
    ({"fosmc-obs": {"observer": 3}}, "'fosmc-obs' 'observer' must be a mapping"),
    ({"pismc": {"gains": {"integral_gain": [1, [2]]}}}, "integral_gain"),
    ({"pismc": {"gains": {"integral_gain": math.inf}}}, "integral_gain"),
    ({"pismc": [1]}, "gains for 'pismc' must be a mapping"),
], ids=["gains-a-list", "gains-a-text", "observer-a-number", "a-nested-list", "inf",
        "an-entry-a-list"])
def test_a_bad_gains_mapping_is_a_clean_value_error(tmp_path, data, fragment):
    from elevator_analysis.controllers.gains import gains_from_dict, load_gains

    with pytest.raises(ValueError) as err:
        gains_from_dict(data)
    assert fragment in str(err.value), err.value
    path = tmp_path / "g.json"
    path.write_text(json.dumps(data, allow_nan=True).replace("Infinity", "1e999"))
    with pytest.raises(ValueError, match=r"g\.json"):
        load_gains(path)


def test_every_controller_can_be_tuned_by_name():
    from elevator_analysis.controllers.registry import CONTROLLER_NAMES
    from elevator_analysis.robustness.tuning import TUNABLE_GAINS

    assert set(TUNABLE_GAINS) == set(CONTROLLER_NAMES)
    from elevator_analysis.controllers.factory import controller

    for name, keys in TUNABLE_GAINS.items():
        assert set(keys) <= set(controller(name).gains.to_dict()), name


@pytest.mark.parametrize("runs", [[-1], [10**24], [0, 2**70], [1_000_000]], ids=repr)
def test_run_indices_out_of_range_are_refused_before_anything_runs(runs):
    with pytest.raises(ValueError, match=r"run indices must be in \[0, 999999\]"):
        run_sweep(runs, SPEC, run_fn=fake_run, workers=1)


def test_the_readme_reliability_table_names_only_tests_that_exist():
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "README.md").read_text()
    section = text[text.index("## Reliability"):text.index("## How the results compare")]
    named = set(re.findall(r"`(test_\w+)`", section))
    defined = {m for p in (root / "tests").glob("test_*.py")
               for m in re.findall(r"^def (test_\w+)", p.read_text(), flags=re.M)}
    assert len(named) > 40
    assert not named - defined, f"the README names tests that do not exist: {named - defined}"
