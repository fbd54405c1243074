"""Margins of the speed loop: against closed forms and against second methods."""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis.verification import margins as M

H = 1e-3


def _p_loop(kp: float):
    """A proportional law on a rigid, frictionless sheave: ``L(z) = k_p h/(z − 1)``."""
    return control.ss(control.tf([kp * H], [1.0, -1.0], dt=H))


def _rigid_loop(kp: float, ki: float):
    """The PI on a rigid, frictionless sheave ``R/(J s)``, ``J`` the PI's own nominal
    inertia: ``L(z) = (k_p + k_i h z/(z − 1)) h/(z − 1)``."""
    rec = ea.controller("pi", proportional_gain=kp, integral_gain=ki).prepare(1, H)
    c = rec.ctrl[0]
    plant = control.c2d(control.ss(0.0, 1.0 / float(c["inv_b"]), 1.0, 0.0), H, "zoh")
    return control.series(control.ss(M._controller_tf(rec, H)), plant)


def test_a_proportional_loop_on_a_rigid_sheave_has_its_closed_form_margins():
    # k_p h = c: GM = 2/c at the Nyquist frequency, PM = 90° − asin(c/2), MM = 1 − c/2
    kp = 500.0
    c = kp * H
    m = M._margins(_p_loop(kp))
    # the bisections stop after 60 halvings, the golden section after 60 steps
    assert m["gain_margin"] == pytest.approx(2.0 / c, rel=1e-6)
    assert m["phase_margin"] == pytest.approx(90.0 - math.degrees(math.asin(c / 2)),
                                              rel=1e-6)
    assert m["modulus_margin"] == pytest.approx(1.0 - c / 2, rel=1e-6)
    assert m["phase_crossover"] == pytest.approx(0.5 / H)       # the Nyquist frequency [Hz]
    assert m["stable"]


def test_the_pi_gain_margin_on_a_rigid_sheave_is_its_closed_form():
    # L(−1) = −(h/2)(k_p + k_i h/2): GM = 2/(h (k_p + k_i h/2))
    kp, ki = 300.0, 4e4
    m = M._margins(_rigid_loop(kp, ki))
    assert m["gain_margin"] == pytest.approx(2.0 / (H * (kp + ki * H / 2)), rel=1e-9)


# python-control evaluates the loop at z = 1 (the sheave's pole) on its way: 1/0 warnings
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_python_control_agrees_on_low_order_loops():
    # where python-control's polynomial route is exact (first and second order), its phase
    # and modulus margins agree; 60 bisections and a golden section of 60 steps: ~1e-9.
    # Its gain margin misses the phase crossover at the Nyquist frequency itself (z = −1,
    # where this loop crosses: inf), which the closed form above confirms
    L = _p_loop(400.0)
    gm, pm, sm, *_ = control.stability_margins(L)
    m = M._margins(L)
    assert (m["phase_margin"], m["modulus_margin"]) == pytest.approx((pm, sm), rel=1e-6)
    assert gm == math.inf and m["gain_margin"] == pytest.approx(2.0 / (400.0 * H))
    # with the integral the phase tends to −180° as ω → 0, which python-control counts as
    # a phase crossover of gain margin → 0; the gain margin here is the one nearest to 1
    L = _rigid_loop(400.0, 2e4)
    gm, pm, sm, *_ = control.stability_margins(L)
    m = M._margins(L)
    assert (m["phase_margin"], m["modulus_margin"]) == pytest.approx((pm, sm), rel=1e-6)


@pytest.fixture(scope="module")
def weighing_realistic():
    # the PI knowing the weighed payload, on the drive as built: the smallest margins found
    drive = ea.realistic_drive()
    L = M.loop_transfer("pi", information="weighing", payload=1600.0, position=60.0,
                        drive=drive)
    return L, M._margins(L)


def test_the_modulus_margin_is_the_nyquist_curves_distance_from_minus_one(weighing_realistic):
    L, m = weighing_realistic
    # a second method: python-control's own evaluation of the StateSpace, frequency by
    # frequency, on 100 000 linear frequencies up to Nyquist (0.031 rad/s apart)
    w = np.linspace(1e-3, math.pi / H, 100_000)
    resp = np.squeeze(L(np.exp(1j * w * H)))
    dense = float(np.min(np.abs(1.0 + resp)))
    # the grid samples the minimum from above; the refined value lies at or just below it
    assert m["modulus_margin"] <= dense * (1 + 1e-12)
    assert m["modulus_margin"] == pytest.approx(dense, rel=1e-4)
    assert 0.0 < m["modulus_margin"] < 0.5                 # this loop is the tight one


def test_the_gain_margin_is_where_the_closed_loop_poles_leave_the_unit_circle(
        weighing_realistic):
    L, m = weighing_realistic
    gm = m["gain_margin"]
    assert gm > 1.0

    def radius(k):
        return float(np.max(np.abs(np.linalg.eigvals(
            np.asarray(control.feedback(k * L, 1).A)))))

    assert radius(1.0) < 1.0
    lo, hi = 1.0, 2.0 * gm
    assert radius(hi) > 1.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
    # a second method (eigenvalues, no frequency response): 50 halvings of [1, 2 GM]
    assert gm == pytest.approx(lo, rel=1e-6)


@pytest.mark.parametrize("name, gains, words", [
    ("fosmc", None, "FOSMC is not linear at e = 0"),
    ("fosmc-obs", None, "FASMO observer"),
    ("pismc-obs", {"boundary_layer": 0.02}, "FASMO observer"),
    ("pismc", {"boundary_layer": 0.0}, "φ = 0 is not linear at e = 0"),
])
def test_a_law_not_linear_at_zero_error_says_so(name, gains, words):
    m = ea.loop_margins(name, gains)
    assert not m.applicable and words in m.reason
    assert math.isnan(m.gain_margin) and math.isnan(m.modulus_margin) and not m.stable
    assert words in repr(m)
    with pytest.raises(ValueError, match="not linear at e = 0"):
        M.loop_transfer(name, gains)


def test_the_result_keeps_the_worst_of_the_grid_and_where(weighing_realistic):
    m = ea.loop_margins("pi", information="weighing", drive=ea.realistic_drive())
    assert len(m.rows) == 6                                  # {0, half, rated} × {0, top}
    df = m.to_pandas()
    assert m.modulus_margin == df["modulus_margin"].min()
    assert m.phase_margin == df["phase_margin"].min()
    w = m.worst["modulus_margin"]
    assert (w["payload"], w["position"]) == (1600.0, 60.0)
    assert w["value"] == pytest.approx(weighing_realistic[1]["modulus_margin"], rel=1e-12)
    assert df.attrs["units"]["phase_margin"] == "deg"
    assert "MM" in repr(m) and "\n" not in repr(m)
    from elevator_analysis.io import to_jsonable

    stored = json.loads(json.dumps(to_jsonable(m.to_dict())))
    assert stored["modulus_margin"] == m.modulus_margin and stored["applicable"]


@pytest.mark.parametrize("kw, words", [
    ({"positions": [61.0]}, "position must be in [0, 60] m"),
    ({"h": 0.02}, "h must be in (0, 0.01] s"),
    ({"payloads": [-1.0]}, "payload"),
    ({"information": "psychic"}, "information must be one of"),
])
def test_bad_values_name_the_field_unit_and_range(kw, words):
    with pytest.raises(ValueError) as err:
        ea.loop_margins("pi", **kw)
    assert words in str(err.value)
