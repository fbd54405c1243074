"""The drive as built: encoder, delay, current-loop lag, load weighing, rope mass,
and the rollback / stop_error / start_jerk metrics."""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis.controllers.factory import controller
from elevator_analysis.model.params import GRAVITY, ElevatorParams
from elevator_analysis.model.plant import SampledPlant
from elevator_analysis.simulation.cases import cases_from_mapping
from elevator_analysis.simulation.drive import Drive, realistic_drive
from elevator_analysis.simulation.results import LOOP_SIGNALS
from elevator_analysis.simulation.simulator import Case, compare, paper_cases, simulate

REFERENCE = Path(__file__).parent / "data" / "ideal_drive_reference.json"
sys.path.insert(0, str(REFERENCE.parent))
from machine import fingerprint  # noqa: E402


class Sequence:
    """A Python block that commands a fixed torque sequence, whatever it measures."""

    name = "sequence"

    def __init__(self, torques):
        self.torques = np.asarray(torques, dtype=float)

    def reset(self, batch_size, h):
        self.k = 0
        self.h = h

    def step(self, t, v_ref, a_ref, v_meas):
        u = np.full(np.shape(v_meas), self.torques[self.k])
        self.k += 1
        return u


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize("kw, words", [
    ({"encoder_counts_per_rev": -1}, ("encoder_counts_per_rev", "counts/rev", "[0, ")),
    ({"encoder_counts_per_rev": 2}, ("encoder_counts_per_rev", "counts/rev", "[4, ")),
    ({"encoder_counts_per_rev": 10.5}, ("encoder_counts_per_rev", "whole")),
    ({"torque_time_constant": 0.5}, ("torque_time_constant", "s", "[0, 0.1]")),
    ({"torque_time_constant": -1e-3}, ("torque_time_constant", "s")),
    ({"delay_samples": 17}, ("delay_samples", "samples", "[0, 16]")),
    ({"load_weighing_error": 2.0}, ("load_weighing_error", "rated load", "[-1, 1]")),
    ({"speed_filter_time_constant": 0.0}, ("speed_filter_time_constant", "s", "(0, 0.1]")),
    ({"speed_estimator": "pll"}, ("speed_estimator", "difference")),
    ({"pre_torque": 1}, ("pre_torque",)),
])
def test_bad_drive_values_name_field_unit_and_range(kw, words):
    with pytest.raises(ValueError) as info:
        Drive(**kw)
    for w in words:
        assert w in str(info.value)


def test_realistic_drive_values():
    d = realistic_drive()
    assert (d.encoder_counts_per_rev, d.torque_time_constant, d.delay_samples,
            d.load_weighing_error) == (2 ** 20, 1e-3, 1, 0.05)
    assert not d.is_ideal and Drive().is_ideal
    assert ea.Drive is Drive and ea.realistic_drive is realistic_drive


# ------------------------------------------------------------- the ideal drive
def _digest(a):
    return hashlib.sha256(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes()
                          ).hexdigest()


def _same_kind(a, b) -> bool:
    """Two fingerprints of the same kind of machine: the same kernels, the same numpy."""
    return a is not None and all(a[k] == b[k] for k in ("machine", "blas_core", "simd",
                                                         "numpy"))


def test_ideal_drive_is_bit_identical_to_the_results_from_before():
    """Digests of every logged signal and metric of the 4 × 5 comparison (clean and
    disturbed variants, 6 s), made at commit 07cd647 before the drive existed.

    A digest holds for one kind of machine (``tests/data/machine.py``): the results must
    equal one stored reference bit for bit, and must equal it if one was made on this kind
    of machine. On a kind no reference was made on, every metric must agree with each
    stored reference to 1e-6 relative: the only difference seen between two kinds (an
    AVX-512 machine with OpenBLAS's SkylakeX or Haswell kernels) is the fractional
    operator's offline fit, which changes the FOSMC metrics by at most 1.1e-9 relative; a
    change of the loop itself moves them by far more.

    The reference's PI weighs its payload: it is the PI at the ``"weighing"`` information
    level, whose ``d_true`` (and so ``disturbance_rmse``) is taken on its own nominal model
    rather than the sheave's, so those two are not compared for it.
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.controllers.registry import CONTROLLER_NAMES

    ref = json.loads(REFERENCE.read_text())
    ctrls = {n: controller(n, information="weighing" if n == "pi" else "paper")
             for n in CONTROLLER_NAMES}
    got = {}
    for variant in ("clean", "disturbed"):
        cases = paper_cases(variant=variant, duration=6.0)
        assert all(c.drive == Drive() for c in cases.values())
        for (case, name), r in compare(cases, controllers=ctrls).items():
            got[f"{variant}/{case}/{name}"] = r

    def other_model(key):
        return {"d_true", "disturbance_rmse"} if key.endswith("/pi") else set()

    mismatches = []
    for reference in ref["references"]:
        wrong = []
        for key, want in reference["runs"].items():
            r, skip = got[key], other_model(key)
            wrong += [(key, s) for s in LOOP_SIGNALS
                      if s not in skip and _digest(getattr(r, s)) != want["signals"][s]]
            wrong += [(key, m) for m, v in want["metrics"].items()
                      if m not in skip and float(r.metrics[m]).hex() != v]
        if not wrong:
            return
        mismatches.append((reference["machine"], wrong))
    here = fingerprint()
    same = [(m, w) for m, w in mismatches if _same_kind(m, here)]
    assert not same, f"a reference of this kind of machine ({here}) differs: {same[0][1][:8]}"
    for reference in ref["references"]:
        for key, want in reference["runs"].items():
            for m, v in want["metrics"].items():
                if m in other_model(key):
                    continue
                a, b = float(got[key].metrics[m]), float.fromhex(v)
                assert (a != a and b != b) or abs(a - b) <= 1e-6 * max(abs(b), 1e-300), (
                    key, m, a, b, here)


# ------------------------------------------------------------------ encoder
@pytest.mark.parametrize("counts", [4096, 2 ** 20])
def test_encoder_speed_lies_on_its_quantisation_grid(counts):
    case = dataclasses.replace(paper_cases(duration=3.0)[2],
                               drive=Drive(encoder_counts_per_rev=counts))
    r = simulate(case, controller("fosmc-obs"))
    quantum = case.params.sheave_radius * (2 * math.pi / counts) / case.h
    n = r.v_meas / quantum
    # each sample is (integer count difference) × quantum, one rounding: n is an integer
    # to a few ulps of n (a 4096-count encoder at 1 kHz has a quantum of 0.4 m/s, a handful
    # of counts per sample; 2^20 counts: 1.6 mm/s, up to ~1300 counts per sample)
    assert np.max(np.abs(n - np.round(n))) < 1e-12 * max(1.0, float(np.max(np.abs(n))))
    assert len(np.unique(np.round(n))) >= 5            # it moved through several levels
    # the count difference tracks the true speed: within one quantum plus the speed change
    # over a sample (|a| ≤ 2 m/s² for 1 ms) of the mean speed over the last sample
    mean_speed = np.r_[r.v_sheave[0], 0.5 * (r.v_sheave[1:] + r.v_sheave[:-1])]
    assert np.max(np.abs(r.v_meas - mean_speed)) < quantum + 2.0 * case.h


def test_noise_is_added_on_top_of_the_encoder():
    counts = 2 ** 20
    noise = ea.Noise(0.002, seed=7)
    case = dataclasses.replace(paper_cases(duration=2.0)[2], noise=noise,
                               drive=Drive(encoder_counts_per_rev=counts))
    r = simulate(case, controller("fosmc-obs"))
    quantum = case.params.sheave_radius * (2 * math.pi / counts) / case.h
    n = (r.v_meas - noise.sample(case.n_samples)) / quantum
    # (count difference × quantum + noise) − noise: the grid to the round-off of the sum
    # (|v_meas| ≤ 2.6 m/s: ulp 4e-16 m/s, 3e-13 counts)
    assert np.max(np.abs(n - np.round(n))) < 1e-9


def test_filtered_estimator_is_the_exact_low_pass_of_the_count_difference():
    counts, tau = 4096, 2e-3
    base = dataclasses.replace(paper_cases(duration=2.0)[2],
                               drive=Drive(encoder_counts_per_rev=counts))
    seq = Sequence(np.full(base.n_samples, base.params.gravity_torque + 300.0))
    raw = simulate(base, seq).v_meas
    filt_case = dataclasses.replace(base, drive=Drive(encoder_counts_per_rev=counts,
                                                      speed_estimator="filtered",
                                                      speed_filter_time_constant=tau))
    filt = simulate(filt_case, Sequence(seq.torques)).v_meas
    a = math.exp(-base.h / tau)
    want = np.empty_like(raw)
    y = 0.0
    for k, v in enumerate(raw):           # the open-loop plant is the same in both runs
        y = v + (y - v) * a
        want[k] = y
    np.testing.assert_allclose(filt, want, rtol=0, atol=1e-12)   # same operations, round-off


# ------------------------------------------------------------------ delay, lag
def test_a_pure_delay_shifts_the_torque_by_exactly_its_samples():
    base = paper_cases(duration=1.0)[2]
    rng = np.random.default_rng(3)
    torques = base.params.gravity_torque + rng.uniform(-500.0, 500.0, base.n_samples)
    ideal = simulate(base, Sequence(torques))
    np.testing.assert_array_equal(ideal.torque, torques)
    for d in (1, 3, 16):
        drive = Drive(delay_samples=d)
        r = simulate(dataclasses.replace(base, drive=drive), Sequence(torques))
        np.testing.assert_array_equal(r.torque[d:], torques[:-d])
        # before the first command arrives, the drive holds the weighed-load pre-torque
        np.testing.assert_array_equal(r.torque[:d], drive.held_torque(base.params))
    r = simulate(dataclasses.replace(base, drive=Drive(delay_samples=2, pre_torque=False)),
                 Sequence(torques))
    np.testing.assert_array_equal(r.torque[:2], 0.0)


def test_lag_step_response_is_the_analytic_first_order_solution():
    """Exact ZOH of ``τ ẏ = u − y``: the torque held over sample k is the mean of the
    continuous step response ``U(1 − e^{−t/τ})`` over ``[kh, (k+1)h]``."""
    base = paper_cases(duration=0.05)[2]
    h = base.h
    U = 3000.0
    for tau in (1e-3, 2.5e-3, 1e-2):
        drive = Drive(torque_time_constant=tau, pre_torque=False)
        r = simulate(dataclasses.replace(base, drive=drive),
                     Sequence(np.full(base.n_samples, U)))
        k = np.arange(base.n_samples)
        want = U - U * tau / h * (np.exp(-k * h / tau) - np.exp(-(k + 1) * h / tau))
        # the recurrence and the closed form differ by round-off, growing with k·ε
        np.testing.assert_allclose(r.torque, want, rtol=1e-12, atol=1e-9)
    # with a pre-torque the lag starts from it: the response to a step from T_pre to U
    drive = Drive(torque_time_constant=1e-3)
    T0 = drive.held_torque(base.params)
    r = simulate(dataclasses.replace(base, drive=drive), Sequence(np.full(base.n_samples, U)))
    k = np.arange(base.n_samples)
    want = U + (T0 - U) * 1e-3 / h * (np.exp(-k * h / 1e-3) - np.exp(-(k + 1) * h / 1e-3))
    np.testing.assert_allclose(r.torque, want, rtol=1e-12, atol=1e-9)


def test_pi_gets_the_weighed_payload():
    case = dataclasses.replace(paper_cases(duration=0.2)[2],
                               drive=Drive(load_weighing_error=0.05))
    c = controller("pi", information="weighing")
    p = case.params
    weighed = p.payload + 0.05 * p.rated_load
    want = (p.car_mass + weighed - p.counterweight_mass) * GRAVITY * p.sheave_radius
    assert float(c.prepare([case], case.h).ctrl.gravity[0]) == pytest.approx(want, rel=1e-15)
    assert case.drive.weighed_payload(p) == pytest.approx(405.0)


# ------------------------------------------------------------------ rope mass
@pytest.mark.parametrize("x", [0.0, 12.5, 30.0, 47.0, 60.0])
def test_static_balance_with_rope_mass_matches_a_hand_computation(x):
    mu, mu_c = 2.1, 1.4            # 6 ropes × 0.35 kg/m; a lighter compensation chain
    p = ElevatorParams(rope_linear_mass=mu, compensation_linear_mass=mu_c, payload=325.0)
    L2 = 65.0 - x                  # car-side hoist rope; the chain's car leg is L1 long
    L1 = 5.0 + x
    car_side = 1000.0 + 325.0 + mu * L2 + mu_c * L1
    cwt_side = 1800.0 + mu * L1 + mu_c * L2
    hand = (car_side - cwt_side) * 9.81 * 0.26
    assert p.gravity_torque_at(x) == pytest.approx(hand, rel=1e-13)
    plant = SampledPlant([p], 1e-3)
    plant.reset()
    plant.z[0, [0, 2]] = x          # at rest at x, ropes at their static stretch
    plant.z[0, 4] = x / p.sheave_radius
    a_car, a_rim = plant.step(np.array([hand]))
    # the held torque balances the weights: accelerations vanish to round-off
    # (torques ~1e4 N·m, R/J' ~ 1e-2: 1e-9 m/s² is ~1e4 × the round-off)
    assert abs(float(a_car[0])) < 1e-9 and abs(float(a_rim[0])) < 1e-9
    # and 1 N·m off balance accelerates the rim by R/J' with J' the lumped inertia
    plant.reset()
    plant.z[0, [0, 2]] = x
    plant.z[0, 4] = x / p.sheave_radius
    _, a_rim = plant.step(np.array([hand + 1.0]))
    J = 25.0 + 0.26 ** 2 * (2.0 / 3.0) * mu * (L1 + L2)
    # (the same 1e-9 m/s² round-off of the cancelling rope terms k·x ~ 1e8 N, against 8e-3)
    assert float(a_rim[0]) == pytest.approx(0.26 / J, abs=1e-9)


def test_massless_ropes_keep_the_constant_gravity_torque():
    p = ElevatorParams(payload=650.0)
    for x in (0.0, 33.0, 60.0):
        assert p.gravity_torque_at(x) == p.gravity_torque
    assert p.lumped_masses(20.0) == (1800.0, 1650.0, 25.0)


@pytest.mark.slow
def test_rope_mass_lowers_the_car_rope_mode_as_rayleigh_says():
    """With a near-fixed sheave (J at its maximum) the car-rope mode tends to
    ``sqrt(k2/(m_car + μ L2/3))``: Rayleigh's third of the span at the car."""
    from elevator_analysis.model.analysis import find_mode, modal_table

    mu = 10.0
    stiff = dict(sheave_inertia=1e4, rope_retardation_time=0.0)
    p0 = ElevatorParams(**stiff)
    p1 = ElevatorParams(rope_linear_mass=mu, **stiff)
    f0 = find_mode(modal_table(p0, 0.0), "car-side rope").frequency_hz
    f1 = find_mode(modal_table(p1, 0.0), "car-side rope").frequency_hz
    k2 = 3.8e7 / 65.0
    want0 = math.sqrt(k2 / 1000.0) / (2 * math.pi)
    want1 = math.sqrt(k2 / (1000.0 + mu * 65.0 / 3.0)) / (2 * math.pi)
    # the sheave's equivalent mass J/R² ≈ 1.5e5 kg moves a little: about 0.5 % high
    assert f0 == pytest.approx(want0, rel=1e-2)
    assert f1 == pytest.approx(want1, rel=1e-2)
    assert f1 < f0


# ------------------------------------------------------------------ metrics from CSV
def _csv_columns(text):
    rows = list(csv.reader(io.StringIO(text)))
    head = rows[0]
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, j] for j, name in enumerate(head)}


@pytest.mark.parametrize("name", ["fosmc", "pismc", "fosmc-obs"])
@pytest.mark.slow
def test_rollback_stop_error_and_start_jerk_recomputed_from_the_csv(name):
    case = dataclasses.replace(paper_cases()[4], drive=realistic_drive())
    r = simulate(case, controller(name))
    col = _csv_columns(r.to_csv())
    assert "x_car" in col and "v_meas" in col
    t, x, v_ref, a_car = col["t"], col["x_car"], col["v_ref"], col["a_car"]
    h = t[1] - t[0]
    end = float(np.sum(0.5 * (v_ref[1:] + v_ref[:-1]) * np.diff(t)))
    direction = 1.0 if end >= 0 else -1.0
    rollback = max(0.0, float(np.max(-direction * x)))
    assert r.metrics["rollback"] == rollback           # the same samples, exactly
    assert rollback > 0.0                              # the heavy car rolls back a little
    # stop_error against the profile's exact end position; the trapezoid of the sampled
    # speed differs from it by at most T h² max|jerk| / 12 = 8.6 s · 1e-6 s² · 1.3 / 12 m
    assert r.metrics["stop_error"] == pytest.approx(abs(x[-1] - end), abs=1e-6)
    k_end = int(round(0.5 / h))
    jerk = np.abs(np.diff(a_car[:k_end + 1])) / h
    assert r.metrics["start_jerk"] == pytest.approx(float(np.max(jerk)), rel=1e-12)


def test_stop_error_is_nan_while_the_reference_still_moves():
    r = simulate(paper_cases(duration=4.0)[2], controller("fosmc"))
    assert math.isnan(r.metrics["stop_error"])
    assert r.metrics["rollback"] >= 0.0


# ------------------------------------------------------------------ TOML
def test_toml_drive_table_and_its_errors():
    cases = cases_from_mapping({
        "a": {"payload": 325.0, "drive": {"encoder_counts_per_rev": 65536,
                                          "torque_time_constant": 0.002}},
        "b": {"drive": "realistic"},
        "c": {"drive": {"preset": "realistic", "delay_samples": 2}},
    })
    assert cases["a"].drive == Drive(encoder_counts_per_rev=65536, torque_time_constant=2e-3)
    assert cases["b"].drive == realistic_drive()
    assert cases["c"].drive.delay_samples == 2 and cases["c"].drive.torque_time_constant == 1e-3
    with pytest.raises(ValueError, match=r"\[cases.x\] drive: torque_time_constant must be in "
                                         r"\[0, 0.1\] s"):
        cases_from_mapping({"x": {"drive": {"torque_time_constant": 1.0}}})
    with pytest.raises(ValueError, match="drive.lag: unknown key"):
        cases_from_mapping({"x": {"drive": {"lag": 1.0}}})
    with pytest.raises(ValueError, match="drive must be one of"):
        cases_from_mapping({"x": {"drive": "perfect"}})


def test_case_rejects_a_non_drive():
    with pytest.raises(ValueError, match="drive must be a Drive"):
        Case("x", drive="realistic")


# ------------------------------------------------------------------ CLI
def test_cli_simulate_and_compare_take_drive(capsys):
    from elevator_analysis.cli import main

    assert main(["simulate", "--case", "4", "--controller", "pi", "--drive", "realistic",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["case"]["drive"] == realistic_drive().to_dict()
    assert {"rollback", "stop_error", "start_jerk"} <= set(out["metrics"])
    assert main(["compare", "--drive", "ideal", "--h", "0.005", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    assert len(rows) == 20 and all("rollback" in r for r in rows)


def test_cli_bad_drive_table_is_one_line_and_exit_2(tmp_path, capsys):
    from elevator_analysis.cli import main

    f = tmp_path / "bad.toml"
    f.write_text("[cases.slow]\npayload = 325.0\n[cases.slow.drive]\n"
                 "delay_samples = 40\n")
    assert main(["simulate", "--cases", str(f), "--case", "slow", "--controller", "pi"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "delay_samples" in err and "samples" in err and "[0, 16]" in err


def test_realistic_example_elevator_loads_with_rope_mass_and_drives():
    from elevator_analysis.config import load_cases

    cases = load_cases(Path(__file__).parents[1] / "examples" / "realistic_elevator.toml")
    assert set(cases) == {"empty-up", "full-up", "coarse-encoder"}
    for c in cases.values():
        assert (c.params.rope_linear_mass, c.params.compensation_linear_mass) == (2.1, 1.4)
    assert cases["empty-up"].drive == realistic_drive()
    assert cases["full-up"].drive.load_weighing_error == -0.05
    assert cases["coarse-encoder"].drive.speed_estimator == "filtered"


# ------------------------------------------------------------------ study and section
def test_drive_section_sentences_follow_from_its_rows(quick_sections):
    from elevator_analysis.report.sections import SECTION_IDS
    from elevator_analysis.robustness.drive_study import EFFECTS, PAPER_THREE

    assert "drive" in SECTION_IDS
    sec = quick_sections["drive"]
    assert sec.id == "drive" and sec.title == "The drive as built"
    m = sec.metrics
    assert m["diverged_runs"] == 0
    effects = {r["effect"] for r in m["effects_default"]}
    assert effects == set(EFFECTS)
    assert {r["controller"] for r in m["effects_default"]} == set(ea.CONTROLLER_NAMES)
    # recompute "FOSMC + obs best on rim RMSE" per case from a second, independent run
    from elevator_analysis.robustness.drive_study import drive_as_built

    out = drive_as_built(h=2e-3, tuned=False, names=PAPER_THREE)
    wins = {}
    for effect in ("ideal", "all together"):
        wins[effect] = 0
        for case in (1, 2, 3, 4):
            sel = {r["controller"]: r["rmse"] for r in out["rows"]
                   if r["effect"] == effect and r["case"] == case}
            wins[effect] += min(sel, key=sel.get) == "fosmc-obs"
    assert (f"in {wins['ideal']} of 4 cases with the ideal drive and in "
            f"{wins['all together']} of 4 with the realistic drive") in out["sentences"][0]
    survives = wins["ideal"] == 4 and wins["all together"] == 4
    assert ("the paper's ranking survives the drive as built." in out["sentences"][0]) \
        == survives
    assert out["sentences"][0] in m["sentences"]
    # the runs out of spec: each limit the rows show broken is named, and the sentence
    # counts the rows so judged
    spec = ea.Spec()
    for r in out["rows"]:
        for metric, limit in spec.limits.items():
            if metric in r and r[metric] > limit and not r["diverged"]:
                assert metric in r["out_of_spec"], (r, metric)
    real = [r for r in out["rows"] if r["effect"] == "all together"]
    bad = sum(bool(r["out_of_spec"]) for r in real)
    assert f", {bad} of {len(real)} runs are out of spec" in out["spec_sentences"][0]
    assert m["out_of_spec_runs"] >= m["diverged_runs"]
    assert any(m["spec_sentences"][-1] in f.text for f in sec.findings)


@pytest.mark.parametrize("ideal, real, verdict", [
    (4, 4, "survives the drive as built."),
    (4, 2, "survives the drive as built only in part."),
    (4, 0, "does not survive the drive as built."),
    (0, 4, "yet it holds with the drive as built."),
    (1, 3, "moves FOSMC + observer up."),
    (3, 1, "moves FOSMC + observer down."),
    (0, 0, "does not hold here with either drive."),
    (2, 2, "only in part, with either drive."),
])
def test_ranking_sentence_verdicts(ideal, real, verdict):
    from elevator_analysis.robustness.drive_study import ranking_sentence

    def entry(n):
        return {"winners": ["fosmc-obs"] * n + ["pismc"] * (4 - n), "fosmc_obs_wins": n}

    s = ranking_sentence({"ideal": entry(ideal), "all together": entry(real)}, "of x", 4)
    assert s.endswith(verdict)
    assert f"in {ideal} of 4 cases with the ideal drive and in {real} of 4" in s


def test_sweep_spec_carries_the_drive_and_records_none_without_one():
    from elevator_analysis.robustness.distributions import sample_runs
    from elevator_analysis.robustness.sweep import SweepSpec, build_cases

    plain = SweepSpec(controllers=("fosmc",))
    assert "drive" not in plain.to_dict()
    assert "rope_linear_mass" not in plain.to_dict()["params"]
    spec = SweepSpec(controllers=("fosmc",), drive=realistic_drive(), duration=2.0)
    assert spec.to_dict()["drive"] == realistic_drive().to_dict()
    samples = sample_runs([0, 1], spec.seed, spec.uncertainty)
    assert all(c.drive == realistic_drive() for c in build_cases(spec, samples))


@pytest.mark.parametrize("name", ["fosmc-obs", "pismc-obs"])
def test_observer_preset_commands_the_weighed_pre_torque_at_release(name):
    base = dataclasses.replace(paper_cases(duration=1.0)[4],
                               drive=Drive(load_weighing_error=0.05, observer_pre_torque=True))
    r = simulate(base, controller(name))
    # at rest with a_ref = 0 every law term is 0 but −D̂/b: the torque is T_pre
    # (one multiply and one divide by b = R/J of round-off)
    want = base.drive.weighed_torque(base.params)
    assert r.torque[0] == pytest.approx(want, rel=1e-14)
    assert r.d_hat[0] == pytest.approx(-base.params.control_gain * want, rel=1e-14)
    plain = simulate(dataclasses.replace(base, drive=Drive(load_weighing_error=0.05)),
                     controller(name))
    assert abs(plain.torque[0]) < 0.01 * abs(want)        # the paper's start: from 0


def test_drive_section_says_so_without_shipped_fronts(monkeypatch):
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Text
    from elevator_analysis.report.sections import available_sections
    from elevator_analysis.robustness import drive_study

    monkeypatch.setattr(drive_study, "shipped_fronts_path_exists", lambda: False)
    sec = available_sections()["drive"](ReportContext(quick=True))
    text = "\n".join(b.markdown for b in sec.blocks if isinstance(b, Text))
    assert "Fair-tuned points:** none — the shipped fronts file is absent." in text
    assert sec.metrics["effects_tuned"] == []
