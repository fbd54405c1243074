"""The sampled-data simulator: one code path, batches, divergence, results, CLI."""

from __future__ import annotations

import csv
import dataclasses
import io
import json

import numpy as np
import pytest

from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.simulation.cases import Case, Disturbance, Noise, paper_cases
from elevator_analysis.simulation.results import CSV_COLUMNS
from elevator_analysis.simulation.simulator import (
    ControllerGroup,
    compare,
    simulate,
    simulate_batch,
)


class StandInPI:
    """A plain PI speed controller with acceleration feed-forward on the block interface.

    Linear (no switching), so the closed loop converges cleanly as h is halved.
    """

    name = "stand-in-pi"

    def __init__(self, kp=4000.0, ki=40000.0, design=None):
        self.design = design or ElevatorParams()
        self.kp, self.ki = kp, ki

        class _G:
            def to_dict(_self):
                return {"kp": kp, "ki": ki}

        self.gains = _G()

    def reset(self, batch_size, h):
        self.h = h
        self._i = np.zeros(batch_size)
        self.last = {}

    def step(self, t, v_ref, a_ref, v_meas):
        d = self.design
        e = v_ref - v_meas
        self._i = self._i + self.h * e
        m = (d.sheave_inertia + (d.counterweight_mass + d.car_total_mass)
             * d.sheave_radius ** 2) / d.sheave_radius
        u = m * a_ref + self.kp * e + self.ki * self._i
        u = np.clip(u, -d.torque_limit, d.torque_limit)
        self.last = {"s": e, "d_hat": np.zeros_like(e), "torque_unsat": u}
        return u


def _same_metrics(a, b):
    return a.keys() == b.keys() and all(
        a[k] == b[k] or (np.isnan(a[k]) and np.isnan(b[k])) for k in a)


def unstable_observer_controller():
    """FOSMC + FASMO with the explicit Euler observer and an absurd β2: D̂ blows up."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.controllers.observer import FASMO, ObserverGains
    from elevator_analysis.controllers.speed import FOSMC

    return FOSMC(controller("fosmc-obs").gains,
                 observer=FASMO(ObserverGains(estimate_high_gain=1e6), scheme="explicit"))


def short_case(payload=325.0, **kw):
    kw.setdefault("h", 2e-3)
    kw.setdefault("duration", 4.0)
    return Case(f"p{payload:g}", payload=payload, profile="comfort", **kw)


# ------------------------------------------------------------------ one code path
def test_result_signals_metrics_and_units():
    res = simulate(short_case(), StandInPI())
    n = res.case.n_samples
    for name in CSV_COLUMNS:
        arr, unit = res.signals[name]
        assert arr.shape == (n,) and isinstance(unit, str)
    for key in ("mae", "rmse", "car_mae", "car_rmse", "peak_torque", "torque_variation",
                "saturated_fraction", "ride_max_accel", "ride_max_jerk", "ride_a95"):
        assert np.isfinite(res.metrics[key]), key
    # the 4 s run ends during the deceleration: no cruise region to take a vibration from
    assert "ride_peak_to_peak" in res.metrics
    # metrics are what their names say, from the logged signals
    e = res.v_ref - res.v_sheave
    assert res.metrics["mae"] == pytest.approx(np.mean(np.abs(e)), rel=1e-12)
    assert res.metrics["rmse"] == pytest.approx(np.sqrt(np.mean(e ** 2)), rel=1e-12)
    assert res.metrics["peak_torque"] == pytest.approx(np.max(np.abs(res.torque)))
    assert res.controller == "stand-in-pi" and res.gains == {"kp": 4000.0, "ki": 40000.0}
    # the PI tracks the comfort profile within a few cm/s
    assert res.metrics["rmse"] < 0.05


def test_d_true_is_the_lumped_disturbance_of_the_nominal_model():
    res = simulate(short_case(), StandInPI())
    p = res.design
    expected = res.a_sheave - (-(p.viscous_friction / p.sheave_inertia) * res.v_sheave
                               + p.control_gain * res.torque)
    assert np.allclose(res.d_true, expected, rtol=0, atol=1e-12)
    # at brake release (rest, δ = 0) D is the gravity imbalance and the friction at rest
    # (tanh(0) = 0): D_0 = −T_g R / J
    assert res.d_true[0] == pytest.approx(-res.params.gravity_torque * p.sheave_radius
                                          / p.sheave_inertia, rel=1e-9)


def test_single_run_is_a_batch_of_one():
    c = short_case()
    a = simulate(c, StandInPI())
    b = simulate_batch([c], StandInPI())[0]
    for name in CSV_COLUMNS:
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True)


def test_batch_needs_shared_h_and_duration():
    with pytest.raises(ValueError, match="share h and duration"):
        simulate_batch([short_case(h=1e-3), short_case(h=2e-3)], StandInPI())
    with pytest.raises(ValueError, match="at least one"):
        simulate_batch([], StandInPI())
    with pytest.raises(ValueError, match="on_divergence"):
        simulate_batch([short_case()], StandInPI(), on_divergence="ignore")


def test_noise_is_seeded_and_only_in_the_measurement():
    c = short_case(noise=Noise(0.01, seed=5))
    a, b = simulate(c, StandInPI()), simulate(c, StandInPI())
    assert np.array_equal(a.v_meas, b.v_meas)
    assert np.std(a.v_meas - a.v_sheave) == pytest.approx(0.01, rel=0.05)  # 2001 samples
    clean = simulate(short_case(), StandInPI())
    assert np.array_equal(clean.v_meas, clean.v_sheave)


def test_external_torque_enters_the_true_disturbance():
    c0 = short_case()
    c1 = dataclasses.replace(c0, disturbance=Disturbance("pulse", 500.0, start=2.0,
                                                         width=0.5))
    r0, r1 = simulate(c0, StandInPI()), simulate(c1, StandInPI())
    k = int(2.0 / c0.h)
    assert np.array_equal(r0.torque[:k + 1], r1.torque[:k + 1])   # causal
    # at the onset the extra load decelerates the rim by T_ext R / J at once
    jump = (r1.d_true[k] - r0.d_true[k])
    p = c0.params
    assert jump == pytest.approx(-500.0 * p.sheave_radius / p.sheave_inertia, rel=1e-6)


def test_closed_loop_metrics_converge_as_h_is_halved():
    vals = []
    for h in (4e-3, 2e-3, 1e-3):
        r = simulate(short_case(h=h, duration=4.0), StandInPI(), ride=False)
        vals.append((r.metrics["car_rmse"], r.metrics["peak_torque"]))
    for j in range(2):
        d1 = abs(vals[0][j] - vals[1][j])
        d2 = abs(vals[1][j] - vals[2][j])
        # each halving at least halves the change (first-order sampled loop: ratio ≈ 2);
        # 1.4 leaves room for the rounding of the paper profile's breakpoints to samples
        assert d2 < d1 / 1.4, (j, vals)


# ------------------------------------------------------------------ divergence
def test_saturated_absurd_gains_stay_bounded():
    # the drive limit bounds the torque, so a bang-bang PI does not diverge the plant
    res = simulate(short_case(), StandInPI(kp=1e9, ki=0.0))
    assert res.metrics["saturated_fraction"] > 0.5 and not res.diverged


def test_divergence_raises_with_time_and_cause():
    with pytest.raises(SimulationDivergedError) as err:
        simulate(short_case(), unstable_observer_controller())
    msg = str(err.value)
    assert err.value.time is not None and 0.0 < err.value.time < 0.1
    assert f"t = {err.value.time:.3f} s" in msg
    assert "observer estimate d_hat non-finite" in msg
    assert "gains are likely unstable at h = 2 ms" in msg
    assert "case 'p325'" in msg


def test_divergence_in_a_batch_names_the_run_and_mark_mode_counts_it():
    from elevator_analysis.controllers.factory import controller

    cases = [short_case(0.0), short_case(325.0)]
    group = ControllerGroup([(controller("pismc"), 1), (unstable_observer_controller(), 1)])
    with pytest.raises(SimulationDivergedError, match="run 1 "):
        simulate_batch(cases, group)
    group = ControllerGroup([(controller("pismc"), 1), (unstable_observer_controller(), 1)])
    batch = simulate_batch(cases, group, on_divergence="mark")
    assert batch.failures == [1]
    assert batch[1].diverged and "run 1" in batch[1].divergence
    assert np.isnan(batch[1].metrics["rmse"]) and batch[1].metrics["diverged"] == 1.0
    assert np.isnan(batch[1].v_sheave[-1])
    # the healthy run is untouched by its diverging neighbour
    alone = simulate(cases[0], controller("pismc"))
    assert np.array_equal(batch[0].torque, alone.torque)
    assert batch[0].metrics["diverged"] == 0.0


# ------------------------------------------------------------------ comparison
def test_compare_runs_all_pairs_in_one_loop_like_separate_runs():
    from elevator_analysis.controllers.factory import controller

    cases = {1: short_case(0.0, duration=2.0), 4: short_case(1300.0, duration=2.0)}
    res = compare(cases, ride=False)
    names = ["fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"]
    assert list(res) == [(c, n) for c in (1, 4) for n in names]
    single = simulate(cases[4], controller("fosmc"), ride=False)
    assert np.array_equal(res[(4, "fosmc")].torque, single.torque)
    assert res[(4, "fosmc")].controller == "fosmc"


def test_paper_case_one_with_the_observer_tracks_better_than_without():
    # the claim of the paper, on our plant, at h = 2 ms over the first 4 s
    cases = {1: dataclasses.replace(paper_cases()[1], h=2e-3, duration=4.0)}
    res = compare(cases, ride=False)
    assert res[(1, "fosmc-obs")].metrics["rmse"] < res[(1, "fosmc")].metrics["rmse"]
    assert res[(1, "fosmc-obs")].metrics["rmse"] < res[(1, "pismc")].metrics["rmse"]


# ------------------------------------------------------------------ export
def test_csv_and_json_export(tmp_path):
    res = simulate(short_case(duration=1.0), StandInPI())
    path = tmp_path / "run.csv"
    text = res.to_csv(path)
    assert path.read_text() == text
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0][:9] == ["t", "v_ref", "a_ref", "v_sheave", "v_meas", "v_car", "x_car",
                           "a_car", "a_sheave"]
    for col in ("t", "v_ref", "v_sheave", "v_car", "a_car", "torque", "d_hat", "d_true", "s"):
        assert col in rows[0]
    assert len(rows) == res.case.n_samples + 1
    assert float(rows[-1][rows[0].index("torque")]) == res.torque[-1]   # full precision
    d = json.loads(res.to_json(tmp_path / "m.json"))
    assert d["metrics"]["rmse"] == res.metrics["rmse"]
    assert d["metric_units"]["rmse"] == "m/s"
    assert d["settings"]["controller"] == "stand-in-pi"


# ------------------------------------------------------------------ CLI
def _cli(capsys, *argv):
    from elevator_analysis.cli import main

    try:
        code = main(list(argv))
    except SystemExit as exc:              # argparse's own errors exit directly
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "--case", "5", "--controller", "fosmc"], "unknown case '5'"),
    (["simulate", "--case", "x", "--controller", "fosmc"], "unknown case 'x'"),
    (["simulate", "--case", "1", "--controller", "lqr"], "invalid choice: 'lqr'"),
    (["simulate", "--case", "1", "--controller", "fosmc", "--h", "0"], "h must be in (0, 0.01]"),
    (["simulate", "--case", "1", "--controller", "fosmc", "--h", "-0.001"], "h must be in"),
    (["simulate", "--case", "1", "--controller", "fosmc", "--h", "0.02"], "h must be in"),
    (["simulate", "--case", "1", "--controller", "fosmc", "--payload", "-1"],
     "payload must be in [0, 2000] kg"),
    (["simulate", "--case", "1", "--controller", "fosmc", "--h", "abc"], "expected a number"),
    (["compare", "--h", "0.5"], "h must be in (0, 0.01]"),
])
def test_cli_bad_input_is_one_line_and_nonzero(capsys, argv, fragment):
    code, out, err = _cli(capsys, *argv)
    assert code != 0 and out == ""
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_cli_unknown_case_in_a_cases_file(capsys, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[cases.light]\npayload = 100.0\n")
    code, _, err = _cli(capsys, "simulate", "--cases", str(path), "--case", "heavy",
                        "--controller", "pismc")
    assert code == 2 and "unknown case 'heavy'" in err and "light" in err


def test_cli_simulate_json_and_csv(capsys, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[cases.short]\npayload = 325.0\nh = 0.004\nduration = 3.0\n")
    csv_path = tmp_path / "out" / "run.csv"
    code, out, err = _cli(capsys, "simulate", "--cases", str(path), "--case", "short",
                          "--controller", "fosmc-obs", "--json", "--csv", str(csv_path))
    assert code == 0 and "simulating" in err              # progress on stderr only
    d = json.loads(out)
    assert set(d) == {"case", "controller", "gains", "information", "metrics", "backend"}
    assert d["controller"] == "fosmc-obs" and d["case"]["h"] == 0.004
    for key in ("mae", "rmse", "car_mae", "car_rmse", "peak_torque", "torque_variation"):
        assert isinstance(d["metrics"][key], float)
    header = csv_path.read_text().splitlines()[0].split(",")
    assert header[:4] == ["t", "v_ref", "a_ref", "v_sheave"]


def test_cli_compare_json_keys(capsys):
    code, out, _ = _cli(capsys, "compare", "--json", "--h", "0.01")
    assert code == 0
    d = json.loads(out)
    assert len(d["results"]) == 20                  # 4 cases x 5 controllers
    for row in d["results"]:
        assert {"case", "controller", "mae", "rmse", "car_mae", "car_rmse",
                "peak_torque"} <= set(row)
    assert [(r["case"], r["controller"]) for r in d["results"][:3]] == [
        (1, "fosmc-obs"), (1, "fosmc"), (1, "pismc")]
    assert {r["paper"] for r in d["reductions"] if r["case"] == 1} == {32.71, 69.98, 42.25,
                                                                       60.42}


def test_metrics_only_mode_gives_the_same_metrics():
    cases = [short_case(0.0), short_case(1300.0, noise=Noise(0.003, 1))]
    full = simulate_batch(cases, StandInPI())
    lean = simulate_batch(cases, StandInPI(), store_signals=False)
    for i in range(2):
        assert _same_metrics(full[i].metrics, lean[i].metrics)
        assert not lean[i].stored and "torque" not in lean[i].signals
    with pytest.raises(ValueError, match="not stored"):
        lean[0].to_csv()


def test_saturated_fraction_counts_the_controllers_own_limit():
    # the controller clips at its design limit (2500 N·m) below the drive's 8000 N·m; the
    # time spent at that limit must show
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import simulate

    case = paper_cases(h=2e-3, duration=3.0)[4]
    res = simulate(case, controller("pismc", design=ElevatorParams(torque_limit=2500.0)))
    assert res.metrics["peak_torque"] <= 2500.0 + 1e-9
    assert res.metrics["saturated_fraction"] > 0.5


def test_controller_group_reports_unsaturated_torque():
    import numpy as np

    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.simulator import ControllerGroup

    group = ControllerGroup([(controller("fosmc"), 1), (controller("pismc"), 1)])
    group.reset(2, 1e-3)
    group.step(0.0, np.ones(2), np.zeros(2), np.zeros(2))
    assert np.all(group.last["torque_unsat"] != 0.0)
