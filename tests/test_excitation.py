"""The commissioning excitation: the PRBS is maximal-length and binary, the chirp sweeps its
band, a case carries it into the drive's command, and a frequency response measured with it
finds the rope's anti-resonance and resonance."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis._kernels.excitation import PRBS_TAPS


@pytest.mark.parametrize("bits", sorted(PRBS_TAPS))
def test_prbs_register_is_maximal_length(bits):
    taps, r, period = PRBS_TAPS[bits], 1, 0
    while True:
        bit, r = r & 1, r >> 1
        if bit:
            r ^= taps
        period += 1
        if r == 1:
            break
    assert period == 2 ** bits - 1


def test_prbs_is_binary_holds_its_bits_and_repeats_with_its_period():
    e = ea.excitation("prbs", 40.0, (0.5, 50.0), start=0.5)
    bits, hold = e.prbs_shape(1e-3)
    u = e.torque(1e-3, 500 + 3 * (2 ** bits - 1) * hold)
    assert np.all(u[:500] == 0.0)
    body = u[500:]
    assert set(np.unique(body)) == {-40.0, 40.0}
    assert np.all(body.reshape(-1, hold) == body.reshape(-1, hold)[:, :1])   # held bits
    n = (2 ** bits - 1) * hold
    assert np.array_equal(body[:n], body[n:2 * n])                            # periodic
    # a maximal-length sequence has one more +1 than −1 bit per period
    assert abs(body[:n].sum() / (40.0 * hold)) == 1.0


def test_chirp_sweeps_its_band_logarithmically():
    h, T = 1e-3, 10.0
    e = ea.excitation("chirp", 1.0, (1.0, 20.0), start=0.0, duration=T)
    u = e.torque(h, int(T / h) + 100)
    assert np.all(u[int(T / h):] == 0.0)
    # the instantaneous frequency from the zero crossings, against f0 (f1/f0)^(t/T)
    t = np.arange(len(u)) * h
    up = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))[1:]
    f_inst = 1.0 / np.diff(t[up])
    t_mid = 0.5 * (t[up][1:] + t[up][:-1])
    expected = 1.0 * 20.0 ** (t_mid / T)
    # 3 %: the zero crossings are found to the sample (1 ms in periods of 50 ms or more)
    # and a period's mean frequency lies slightly off its midpoint's
    assert np.max(np.abs(f_inst / expected - 1.0)) < 0.03


def test_case_without_excitation_runs_as_one_with_zero_amplitude():
    base = dataclasses.replace(ea.paper_cases(duration=2.0)[2], drive=ea.realistic_drive())
    zero = dataclasses.replace(base, excitation=ea.excitation("prbs", 0.0, (0.5, 50.0)))
    a = ea.simulate(base, ea.controller("fosmc-obs"))
    b = ea.simulate(zero, ea.controller("fosmc-obs"))
    assert np.array_equal(a.torque, b.torque) and np.array_equal(a.v_sheave, b.v_sheave)


def test_excitation_enters_the_drive_command_before_the_current_loop():
    # the ideal PI on a held reference: its command reacts only from the next sample, so
    # the first excited sample's applied torque differs from the unexcited run by the
    # excitation itself (the ideal drive applies the command at once)
    case = ea.Case("hold", profile=ea.scurve(distance=1.0, v_max=0.5, a_max=0.5, j_max=1.0),
                   duration=1.0)
    e = ea.excitation("prbs", 25.0, (0.5, 50.0), start=0.3)
    plain = ea.simulate(case, ea.controller("pi"))
    excited = ea.simulate(dataclasses.replace(case, excitation=e), ea.controller("pi"))
    k = 300
    assert np.array_equal(plain.torque[:k], excited.torque[:k])
    assert abs(excited.torque[k] - plain.torque[k]) == pytest.approx(25.0, abs=1e-9)


def test_case_reads_its_excitation_from_toml():
    from elevator_analysis.simulation.cases import cases_from_mapping

    cases = cases_from_mapping({"x": {"excitation": {"kind": "chirp", "amplitude": 20.0,
                                                     "band": [1.0, 30.0], "duration": 5.0}}})
    assert cases["x"].excitation == ea.excitation("chirp", 20.0, (1.0, 30.0), duration=5.0)
    with pytest.raises(ValueError, match=r"\[cases.x\] excitation.band must be two numbers"):
        cases_from_mapping({"x": {"excitation": {"band": [1.0]}}})


def test_frequency_identification_finds_the_rope_pair_of_a_hidden_elevator():
    truth = ea.ElevatorParams(sheave_inertia=29.0, rope_axial_stiffness=3.3e7,
                              rope_retardation_time=2.1e-3)
    prof = ea.scurve(distance=13.0, v_max=0.5, a_max=0.5, j_max=1.0)      # inspection speed
    e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=4.0, duration=20.0)
    case = ea.Case("excited", payload=480.0, params=truth, profile=prof, duration=24.0,
                   drive=ea.realistic_drive(), noise=ea.Noise(1e-3, seed=4), excitation=e)
    run = ea.simulate(case, ea.controller("pi"))
    k0 = 4000
    log = ea.RideLog(run.t[k0:], run.torque[k0:], run.v_meas[k0:], None, run.x_car[k0:])
    fr = ea.identify_frequency(log, ea.ElevatorParams().with_payload(480.0),
                               excitation=dataclasses.replace(e, start=0.0))
    x = float(np.mean(run.x_car[k0:]))
    true_pair = ea.resonance_pair(case.params, x)
    # 3 %: the car travels 10 m during the log, which moves the car-side mode by about
    # ±2 %; the fit is of the mean position's model
    assert fr.antiresonance_hz == pytest.approx(true_pair.antiresonance_hz, rel=0.03)
    assert fr.resonance_hz == pytest.approx(true_pair.resonance_hz, rel=0.03)
    assert fr.estimates["rope_axial_stiffness"] == pytest.approx(3.3e7, rel=0.05)
    assert fr.estimates["sheave_inertia"] == pytest.approx(29.0, rel=0.02)
    assert len(fr.plot().axes) == 3
    # the same from the log's own excitation column, through a CSV file
    full = ea.RideLog.from_result(run)
    sub = dataclasses.replace(log, excitation=full.excitation[k0:])
    again = ea.identify_frequency(sub, ea.ElevatorParams().with_payload(480.0), band=e.band)
    assert again.settings["reference"] == "the log's excitation column"
    assert again.estimates == pytest.approx(fr.estimates, rel=1e-9)   # the same reference
    assert list(fr.to_pandas().columns)[:2] == ["f", "measured_magnitude"]
