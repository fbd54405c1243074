"""Identification from ride logs: hidden parameters recovered within their own intervals,
from the toolkit's simulator with the realistic drive and from an independent integration
of the continuous plant; undetermined fields reported; bad logs named to the row."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis.identification.fit import identify
from elevator_analysis.identification.logs import RideLog, read_log

# Tolerances, each the accuracy a commissioning engineer needs: the inertia
# sets the speed loop's gain (2 %), the rope stiffness its mode (5 %: about 2.5 % in
# frequency), friction only the feed-forward (20 %); the payload is read against the rated
# load (1 %, 16 kg: a quarter of a passenger); the rope's retardation time sets a damping
# ratio of about 2 %, which 40 % still places.
TOLERANCE = {"sheave_inertia": 0.02, "rope_axial_stiffness": 0.05, "viscous_friction": 0.20,
             "coulomb_friction": 0.20, "rope_retardation_time": 0.40}
PAYLOAD_TOLERANCE = 0.01


def hidden_elevator(seed: int) -> ea.ElevatorParams:
    """An elevator whose fitted fields differ from the nominal by up to ±30 %, drawn."""
    rng = np.random.default_rng(seed)
    nominal = ea.ElevatorParams()
    return dataclasses.replace(nominal, **{
        name: getattr(nominal, name) * float(rng.uniform(0.7, 1.3)) for name in TOLERANCE})


def check_recovered(idf, truth: ea.ElevatorParams, payload: float) -> None:
    for name in idf.names:
        lo, hi = idf.intervals[name]
        if name.startswith("payload["):
            assert lo <= payload <= hi, (name, payload, idf.intervals[name])
            assert abs(idf.estimates[name] - payload) <= PAYLOAD_TOLERANCE * truth.rated_load
            continue
        true = getattr(truth, name)
        assert lo <= true <= hi, (name, true, idf.intervals[name])
        assert abs(idf.estimates[name] / true - 1.0) <= TOLERANCE[name], (
            name, idf.estimates[name], true)


@pytest.fixture(scope="module")
def realistic_log():
    truth = hidden_elevator(2024)
    case = ea.Case("hidden", payload=740.0, params=truth, duration=6.0,
                   drive=ea.realistic_drive(), noise=ea.Noise(1e-3, seed=11))
    run = ea.simulate(case, ea.controller("fosmc-obs"))
    return truth, 740.0, RideLog.from_result(run, accelerometer=False)


def test_identify_recovers_hidden_elevator_from_realistic_drive_log(realistic_log):
    truth, payload, log = realistic_log
    idf = identify(log)                          # the nominal elevator as the base
    assert not idf.undetermined
    assert set(idf.names) == {*TOLERANCE, "payload[hidden]"}
    check_recovered(idf, truth, payload)
    # the residual is the log's noise: the encoder's count difference and 1 mm/s
    quantum = truth.sheave_radius * 2 * math.pi / 2 ** 20 / 1e-3
    expected = math.sqrt(1e-3 ** 2 + quantum ** 2 / 6)
    assert idf.noise["hidden:v_sheave"] == pytest.approx(expected, rel=0.1)  # 10 %: 6000
    # samples of a noise whose level is estimated


def _continuous_log(truth, payload, torque, h, n, seed):
    """The continuous plant integrated by ``solve_ivp`` sample by sample on a held torque,
    with continuous friction and stiffness; measured by a 2^20-count encoder with 1 mm/s
    noise. The equations are written here from the model's theory note, not taken from
    the toolkit."""
    from scipy.integrate import solve_ivp

    p = truth.with_payload(payload)
    R, g = p.sheave_radius, 9.81
    m_w, m_c, J = p.counterweight_mass, p.car_total_mass, p.sheave_inertia
    Tg = (m_c - m_w) * g * R

    def rhs(t, x, u):
        x1, v1, x2, v2, th, om = x
        k1 = p.rope_axial_stiffness / (p.counterweight_rope_length_start + x2)
        k2 = p.rope_axial_stiffness / (p.car_rope_length_start - x2)
        F1 = k1 * (R * th - x1) + p.rope_retardation_time * k1 * (R * om - v1)
        F2 = k2 * (R * th - x2) + p.rope_retardation_time * k2 * (R * om - v2)
        Tf = p.coulomb_friction * math.tanh(om / p.friction_smoothing_speed)
        return [v1, F1 / m_w, v2, F2 / m_c, om,
                (u - p.viscous_friction * om - R * F1 - R * F2 - Tg - Tf) / J]

    x = np.zeros(6)
    theta = np.zeros(n)
    for k in range(n - 1):
        sol = solve_ivp(rhs, (0.0, h), x, args=(float(torque[k]),), rtol=1e-10, atol=1e-13)
        x = sol.y[:, -1]
        theta[k + 1] = x[4]
    counts = np.floor(theta * 2 ** 20 / (2 * math.pi) + 0.5)
    v = np.concatenate(([0.0], np.diff(counts))) * R * 2 * math.pi / 2 ** 20 / h
    v += 1e-3 * np.random.default_rng(seed).standard_normal(n)
    return RideLog(np.arange(n) * h, torque[:n], v, name="ivp", source="solve_ivp")


def test_identify_recovers_elevator_from_independent_continuous_integration():
    truth = hidden_elevator(7)
    payload = 300.0
    # a plausible torque: the applied torque of a closed loop on the same elevator
    case = ea.Case("drive", payload=payload, params=truth, duration=6.0,
                   drive=ea.realistic_drive())
    torque = ea.simulate(case, ea.controller("pi")).torque
    log = _continuous_log(truth, payload, torque, 1e-3, 6001, seed=5)
    # a commissioning ride with known test weights: the payload is given, not fitted (one
    # ride's Coulomb friction and payload trade against each other through the gravity
    # torque, 2.55 N·m per kg, and only their sum is sharp)
    fields = ("sheave_inertia", "viscous_friction", "coulomb_friction",
              "rope_axial_stiffness", "rope_retardation_time")
    idf = identify(log, base=ea.ElevatorParams().with_payload(payload), fit=fields)
    assert not idf.undetermined
    check_recovered(idf, truth, payload)


def test_rope_undetermined_by_a_quasi_static_log_is_reported_not_guessed():
    # a slow, smooth torque ramp never rings the rope: its stiffness is not in the log
    h, n = 1e-3, 1501
    t = np.arange(n) * h
    p = ea.ElevatorParams().with_payload(800.0)
    torque = p.gravity_torque + 300.0 * np.clip(t - 0.2, 0.0, None)
    base_log = _continuous_log(p, 800.0, torque, h, n, seed=1)
    log = dataclasses.replace(base_log, v_sheave=base_log.v_sheave
                              + np.random.default_rng(2).normal(0.0, 0.02, n))
    idf = identify(log, base=p, fit=("sheave_inertia", "rope_axial_stiffness"),
                   drive=ea.realistic_drive())
    assert "rope_axial_stiffness" in idf.undetermined
    assert idf.params.rope_axial_stiffness == p.rope_axial_stiffness     # kept, not fitted
    assert "sheave_inertia" in idf.names
    rows = {r["name"]: r for r in idf.rows()}
    assert rows["rope_axial_stiffness"]["determined"] is False


def test_identification_writes_a_configuration_every_config_reads(realistic_log, tmp_path):
    _, _, log = realistic_log
    idf = identify(log, fit=("sheave_inertia", "payload"), drive=ea.realistic_drive())
    path = tmp_path / "mine.toml"
    idf.to_toml(path)
    from elevator_analysis.config import load_config

    loaded = load_config(path)["params"]
    assert loaded == idf.params
    frame = idf.to_pandas()
    assert list(frame["name"]) == idf.names
    import io

    import pandas as pd

    back = pd.read_csv(io.StringIO(idf.to_csv()))
    pd.testing.assert_frame_equal(frame, back, check_dtype=False)
    assert "sheave_inertia" in repr(idf)
    fig = idf.plot()
    assert len(fig.axes) == 2


# ------------------------------------------------------------------------ bad logs
GOOD = "t,torque,v_sheave\n" + "".join(f"{k * 1e-3!r},{100.0 + k},{0.001 * k}\n"
                                         for k in range(400))


@pytest.mark.parametrize(("edit", "message"), [
    (lambda s: s.replace("0.002,", "0.001,", 1), "column 't', row 3: time does not increase"),
    (lambda s: s.replace("0.005,", "0.0056,", 1), "column 't', row 6: irregular sampling"),
    (lambda s: s.replace(",0.01\n", ",nan\n", 1), "column 'v_sheave', row 11: NaN"),
    (lambda s: s.replace("t,torque,v_sheave", "t,torque,speed"),
     "missing required column 'v_sheave'"),
    (lambda s: s.replace(",0.3\n", ",300.0\n", 1), "column 'v_sheave', row 301: 300 is not"),
    (lambda s: s.replace(",105.0,", ",x,", 1), "column 'torque', row 6: 'x' is not a number"),
])
def test_bad_log_is_named_by_file_column_and_row(tmp_path, edit, message):
    path = tmp_path / "bad.csv"
    path.write_text(edit(GOOD))
    with pytest.raises(ValueError, match="bad.csv: " + message.replace("(", r"\(")):
        read_log(path)


def test_too_short_log_is_refused_naming_the_row(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text("\n".join(GOOD.splitlines()[:201]) + "\n")
    with pytest.raises(ValueError, match=r"short.csv: column 't', row 200: .*too short"):
        identify(read_log(path), fit=("sheave_inertia", "viscous_friction",
                                      "coulomb_friction", "rope_axial_stiffness",
                                      "rope_retardation_time", "payload"))


def test_a_log_that_does_not_start_at_rest_is_refused_naming_the_row(tmp_path):
    path = tmp_path / "moving.csv"
    path.write_text("t,torque,v_sheave\n" + "".join(f"{k * 1e-3!r},100.0,2.5\n"
                                                     for k in range(400)))
    with pytest.raises(ValueError, match=r"moving.csv: column 'v_sheave', row 1: .* from rest"):
        identify(read_log(path), fit=("sheave_inertia",))


def test_excitation_above_nyquist_is_refused_by_the_case():
    with pytest.raises(ValueError, match=r"excitation band upper edge .* Nyquist"):
        ea.Case("x", h=5e-3, excitation=ea.excitation("prbs", 10.0, (1.0, 150.0)))


def test_identify_command_prints_one_line_and_exits_2_on_a_bad_log(tmp_path):
    path = tmp_path / "rpm.csv"
    path.write_text(GOOD.replace(",0.3\n", ",300.0\n", 1))
    proc = subprocess.run([sys.executable, "-m", "elevator_analysis", "identify", str(path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "rpm.csv" in lines[0] and "row 301" in lines[0]
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_identify_command_writes_a_configuration_the_report_reads(realistic_log, tmp_path):
    import json

    _, _, log = realistic_log
    csv = tmp_path / "ride.csv"
    log.to_csv(csv)
    mine, fig = tmp_path / "mine.toml", tmp_path / "fit.png"
    proc = subprocess.run([sys.executable, "-m", "elevator_analysis", "identify", str(csv),
                           "--fit", "sheave_inertia,viscous_friction,payload", "--out",
                           str(mine), "--plot", str(fig), "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    names = [r["name"] for r in out["rows"] if r["determined"]]
    assert names == ["sheave_inertia", "viscous_friction", "payload[ride]"]
    assert fig.stat().st_size > 0
    report = tmp_path / "report"
    proc = subprocess.run([sys.executable, "-m", "elevator_analysis", "report", "--quick",
                           "--config", str(mine), "--section", "model", "--out", str(report)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    inertia = out["params"]["sheave_inertia"]
    assert f"{inertia:.4g}" in (report / "report.md").read_text()


def test_a_commanded_torque_goes_through_the_drives_delay_and_current_loop():
    from elevator_analysis.identification.fit import applied_torque

    h, tau = 1e-3, 1e-3
    t = np.arange(50) * h
    cmd = np.where(t >= 0.01, 500.0, 100.0)
    log = RideLog(t, cmd, np.zeros_like(t), torque_kind="commanded")
    out = applied_torque(log, ea.realistic_drive(), 8000.0)
    # the exact discretisation of the lag held over each sample, one sample of delay,
    # started in the steady state of the first command
    a = math.exp(-h / tau)
    y, expected = 100.0, []
    for k in range(len(t)):
        u = cmd[max(k - 1, 0)]
        expected.append(u + (y - u) * tau * (1 - a) / h)
        y = u + (y - u) * a
    assert np.allclose(out, expected, rtol=0, atol=1e-9)    # the same arithmetic, rounding


def test_encoder_counts_stand_for_the_speed(tmp_path):
    n = 2 ** 20
    counts = np.array([0, 10, 30, 60, 100]).cumsum()
    rows = "".join(f"{k * 1e-3!r},0.0,{c}\n" for k, c in enumerate(counts))
    path = tmp_path / "counts.csv"
    path.write_text("t,torque,counts\n" + rows)
    log = read_log(path, counts_per_rev=n, sheave_radius=0.26)
    quantum = 0.26 * 2 * math.pi / n / 1e-3
    assert np.allclose(log.v_sheave, np.concatenate(([0.0], np.diff(counts))) * quantum)
    with pytest.raises(ValueError, match="counts.csv: column 'counts' needs the encoder"):
        read_log(path)



def test_a_log_repr_is_one_short_line_naming_its_samples_duration_and_columns():
    t = np.arange(10_001) * 1e-3
    log = RideLog.from_arrays(t, torque=np.zeros_like(t), v_sheave=np.zeros_like(t),
                              a_car=np.zeros_like(t), name="ride-1")
    text = repr(log)
    assert text == ("RideLog('ride-1': 10001 samples at 1 ms, 10 s; applied torque; "
                    "columns t, torque, v_sheave, a_car)")
    # no array is printed: a 10 s log at 1 kHz would be tens of thousands of characters
    assert "array" not in text and len(text) < 120 and "\n" not in text

@pytest.mark.slow
def test_the_optional_report_section_says_what_its_table_shows(tmp_path):
    out = tmp_path / "report"
    ea.build_report(out, quick=True, sections=["identification"])
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    finding = metrics["findings"][0]["text"]
    table = (out / "tables" / "identification_fields.csv").read_text().splitlines()[1:]
    inside = sum(line.rstrip().endswith("yes") for line in table)
    assert finding.startswith(f"{inside} of {len(table)} identified quantities")


def _excited_csv(tmp_path, name: str = "excited.csv"):
    e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=2.0, duration=10.0)
    prof = ea.scurve(distance=6.0, v_max=0.5, a_max=0.5, j_max=1.0)
    run = ea.simulate(ea.Case("x", profile=prof, duration=12.0, excitation=e),
                      ea.controller("pi"))
    path = tmp_path / name
    RideLog.from_result(run).to_csv(path)
    return path


def test_identify_in_frequency_fits_the_fields_named_by_fit(tmp_path, capsys):
    import json

    from elevator_analysis.cli import main

    csv = _excited_csv(tmp_path)
    code = main(["identify", str(csv), "--frequency", "--drive", "ideal", "--fit",
                 "sheave_inertia", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert list(out[0]["estimates"]) == ["sheave_inertia"]
    # 2 %: the tolerance of the inertia above (the speed loop's gain)
    assert out[0]["estimates"]["sheave_inertia"] == pytest.approx(25.0, rel=0.02)


@pytest.mark.parametrize("extra, fragment", [
    (["--band", "1", "20"], "--band is the band of the frequency fit: give it with "
                            "--frequency"),
    (["--frequency", "--out", "{tmp}/mine.toml"], "--out with --frequency writes one log's "
                                                  "elevator, got 2 logs"),
])
def test_identify_refuses_options_it_would_ignore_in_one_line(tmp_path, capsys, extra,
                                                                 fragment):
    from elevator_analysis.cli import main

    logs = [str(tmp_path / "a.csv"), str(tmp_path / "b.csv")]      # never read: refused first
    code = main(["identify", *logs, *[a.replace("{tmp}", str(tmp_path)) for a in extra]])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and fragment in err, err
    assert not (tmp_path / "mine.toml").exists()


def test_a_frequency_fit_of_the_payload_may_start_from_an_empty_car(tmp_path):
    # the empty car is the lower bound of the payload's search: the fit starts there and
    # its 95 % interval holds the true 0 kg
    log = read_log(_excited_csv(tmp_path))
    fr = ea.identify_frequency(log, ea.ElevatorParams(), ("sheave_inertia", "payload"),
                               drive=ea.Drive())
    lo, hi = fr.intervals["payload"]
    assert lo <= 0.0 <= hi
    assert fr.estimates["sheave_inertia"] == pytest.approx(25.0, rel=0.02)
