"""Tests of the fixed-time bound formulas (elevator_analysis.verification.bounds).

References are hand-computed values of the closed-form expressions
(docs: theory/fixed_time) and a direct numerical integration of the comparison ODE
``V̇ = −aV^p − bV^q`` (an independent method).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from elevator_analysis.verification.bounds import (
    SettlingBounds,
    lemma3_time,
    observer_constants,
    observer_time_bound,
    reaching_time_bound,
    settling_bounds,
    sliding_time_bound,
)

GAINS = dict(k1=1.0, k2=1.0, k3=1.0, k4=3.0, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1.0)
OBS = dict(beta2=1.0, gamma2=1.0, alpha2=1.0, phi2=1.5, varphi2=0.5)


def test_sliding_time_hand_value():
    # 2/(1*0.5) + 2/(1*0.5) = 8 s exactly; tolerance is round-off only.
    assert sliding_time_bound(1.0, 1.0, 0.5, 1.5) == pytest.approx(8.0, rel=1e-15)
    # k1 = 2, alpha1 = 0.75, k2 = 4, alpha2 = 2: 2/(2*0.25) + 2/(4*1) = 4.5 s
    assert sliding_time_bound(2.0, 4.0, 0.75, 2.0) == pytest.approx(4.5, rel=1e-15)


def test_reaching_time_hand_value():
    # sqrt(2)/(3-1) + 2^(3/4)/1
    assert reaching_time_bound(1.0, 3.0, 1.0) == pytest.approx(
        math.sqrt(2) / 2 + 2 ** 0.75, rel=1e-15)


def test_reaching_bound_equals_lemma3_with_paper_coefficients():
    # Eq. 61: a = 2^{5/4} k3, p = 5/4, b = sqrt2 (k4 - d), q = 1/2: the paper's constant
    # (Eq. 62) is exactly Lemma 3 with zeta = 1 (no discrepancy).
    k3, k4, d = 7.0, 12.0, 4.0
    direct = lemma3_time(2 ** 1.25 * k3, 1.25, math.sqrt(2) * (k4 - d), 0.5)
    assert reaching_time_bound(k3, k4, d) == pytest.approx(direct, rel=1e-14)


@pytest.mark.parametrize("a,p,b,q", [(1.0, 2.0, 1.0, 0.5), (3.0, 1.25, 0.5, 0.5),
                                     (0.2, 1.5, 4.0, 0.8)])
def test_lemma3_bounds_exact_time_from_infinity(a, p, b, q):
    # Time of V' = -aV^p - bV^q from V = inf to 0 is int_0^inf dV/(aV^p + bV^q), computed
    # by quadrature (independent of the formula); the bound must exceed it.
    exact = quad(lambda v: 1.0 / (a * v ** p + b * v ** q), 0, 1)[0] + \
        quad(lambda v: 1.0 / (a * v ** p + b * v ** q), 1, np.inf)[0]
    assert exact <= lemma3_time(a, p, b, q)
    assert exact > 0.3 * lemma3_time(a, p, b, q)  # and it is not absurdly loose


def test_observer_constants_and_forms_hand_values():
    c = observer_constants(**OBS)
    # L1 = min(2^{1.25}, 1) = 1, L2 = min(2^{0.75}, 1) = 1, L3 = min(2, 1) = 1
    assert (c["L1"], c["L2"], c["L3"]) == (1.0, 1.0, 1.0)
    assert c["L4"] == pytest.approx(2 ** -0.25, rel=1e-15)
    L4 = 2 ** -0.25
    t = observer_time_bound(**OBS, splitting=0.5)
    assert t["T_d1"] == pytest.approx(4 * math.log(1 + 1 / (0.5 * L4)) + 4 * math.log(2),
                                      rel=1e-14)
    assert t["T_d2"] == pytest.approx(4 * math.log(1 + 1 / L4) + 4 * math.log(3), rel=1e-14)
    assert t["T_d3"] == pytest.approx(8 * math.log(1 + 0.5 / L4) + 8 * math.log(1.5),
                                      rel=1e-14)
    assert t["T_d"] == max(t["T_d1"], t["T_d2"], t["T_d3"])


def test_observer_form_bounds_ode_with_linear_term():
    # (★): time of V' = -aV^p - bV^q - cV from inf to 0 is below the log formula
    # (quadrature, an independent method); tolerance 1e-9 covers quad error only.
    a, b, c, phi2, varphi2 = 0.4, 0.7, 0.9, 1.6, 0.4
    p, q = (phi2 + 1) / 2, (varphi2 + 1) / 2
    f = lambda v: 1.0 / (a * v ** p + b * v ** q + c * v)  # noqa: E731
    exact = quad(f, 0, 1)[0] + quad(f, 1, np.inf)[0]
    from elevator_analysis.verification.bounds import _form
    bound = _form(a, b, c, phi2, varphi2)
    assert exact <= bound + 1e-9
    # above 1 and below 1 separately the formula is the exact time of the split ODEs
    above = quad(lambda v: 1.0 / (a * v ** p + c * v), 1, np.inf)[0]
    below = quad(lambda v: 1.0 / (b * v ** q + c * v), 0, 1)[0]
    assert above + below == pytest.approx(bound, rel=1e-7)  # quad accuracy


def test_settling_bounds_dataclass_and_dict():
    b = settling_bounds(GAINS, d_max=1.0, observer=OBS)
    assert isinstance(b, SettlingBounds)
    d = b.to_dict()
    for key in ("reaching_time_bound", "sliding_time_bound", "observer_time_bound", "d_max",
                "gains"):
        assert key in d
    for key in ("k1", "k2", "k3", "k4", "alpha0", "alpha1", "alpha2", "rho"):
        assert key in d["gains"]
    assert d["sliding_time_bound"] == pytest.approx(8.0)
    assert b.sliding_time_integer == pytest.approx(4.0)  # 1/(0.5) + 1/(0.5)
    assert b.total_time == pytest.approx(b.reaching_time + 8.0)
    with pytest.raises(AttributeError):
        b.d_max = 3.0  # frozen


def test_settling_bounds_accepts_objects_and_nested_observer():
    class G:
        def to_dict(self):
            return dict(GAINS, observer=OBS)

    b = settling_bounds(G(), d_max=0.5)
    assert b.observer_time == pytest.approx(observer_time_bound(**OBS)["T_d"])


@pytest.mark.parametrize("change,d_max,match", [
    (dict(k4=5.0), 8.0, r"premise k4 > d_max fails: k4 = 5 m/s², d_max = 8 m/s²"),
    (dict(alpha1=1.2), 0.0, r"premise 0 < alpha1 < 1 fails"),
    (dict(alpha2=0.9), 0.0, r"premise alpha2 > 1 fails"),
    (dict(alpha0=1.0), 0.0, r"premise 0 < alpha0 < 1 fails"),
    (dict(k1=0.0), 0.0, r"premise k1 > 0 fails"),
    (dict(k3=-1.0), 0.0, r"premise k3 > 0 fails"),
])
def test_failed_premise_is_named(change, d_max, match):
    with pytest.raises(ValueError, match=match):
        settling_bounds(dict(GAINS, **change), d_max=d_max)


def test_failed_observer_premises():
    with pytest.raises(ValueError, match="premise 0 < rho < 1 fails"):
        settling_bounds(GAINS, 0.0, OBS, splitting=1.0)
    with pytest.raises(ValueError, match="premise phi2 > 1 fails"):
        settling_bounds(GAINS, 0.0, dict(OBS, phi2=1.0))
    with pytest.raises(ValueError, match="premise 0 < varphi2 < 1 fails"):
        settling_bounds(GAINS, 0.0, dict(OBS, varphi2=1.5))
    with pytest.raises(ValueError, match="observer gains lack beta2"):
        settling_bounds(GAINS, 0.0, {"gamma2": 1.0})
    with pytest.raises(ValueError, match="gains lack k2, k3"):
        settling_bounds({"k1": 1.0}, 0.0)


# ------------------------------------------------------------------ simulated convergence
def test_settle_time_helper():
    from elevator_analysis.verification.fixed_time import settle_time

    t = np.arange(6.0)
    x = np.array([[3.0, 0.0], [2.0, 0.0], [0.5, 0.0], [2.0, 0.0], [0.1, 0.0], [0.1, 2.0]])
    out = settle_time(t, x, 1.0)
    assert out[0] == 4.0 and np.isnan(out[1])


def test_ideal_loop_converges_within_the_bounds():
    # The ideal (nominal, unsaturated) loop with the library's FOSMC + FASMO at h = 0.2 ms:
    # the bounds are for the continuous loop; the sampled loop's band is ~k4 h = 1.7e-4 m/s,
    # well inside the 1e-3 m/s convergence band, so the measured times must not exceed them.
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.verification.fixed_time import ideal_convergence

    e0 = np.array([1e-2, 1.0, 10.0])
    b = settling_bounds(controller("fosmc-obs"), 0.0)        # D = 0 in the ideal loop
    # run until every point has settled, for at most the bound it checks
    out = ideal_convergence(e0, laws={"fosmc-obs": ("fosmc-obs", {})}, h=2e-4,
                            duration=b.total_time, band=1e-3,
                            until_settled=True)["fosmc-obs"]
    assert np.all(np.isfinite(out.settling_time))
    assert np.all(out.reaching_time <= b.reaching_time)
    assert np.all(out.settling_time <= b.total_time)
    assert np.all(out.final_error < 1e-3)


def test_observer_converges_within_its_bound_and_beats_linear():
    from elevator_analysis.verification.fixed_time import observer_convergence

    out = observer_convergence([1.0, 100.0], h=1e-3, duration=0.5, band=1e-2)
    from elevator_analysis.controllers.gains import default_gains
    og = default_gains()["fosmc-obs"]["observer"]
    Td = settling_bounds(GAINS, 0.0, og).observer_time
    assert np.all(out["fasmo"].settling_time <= Td)
    # fixed time: 100x larger error, (almost) the same time; the linear observer is slower
    # and its time grows with ln(d0) (the 1 ms grid resolves it: times differ by > 10 samples)
    assert out["fasmo"].settling_time[1] <= 1.2 * out["fasmo"].settling_time[0] + 0.005
    assert out["linear"].settling_time[1] > out["linear"].settling_time[0] + 0.01
    assert out["linear"].settling_time[1] > out["fasmo"].settling_time[1]


def test_design_disturbance_matches_the_gain_design():
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.verification.bounds import design_disturbance

    # the designed k4 is 1.2 x the disturbance it faces (gains.py step 3), to 4 digits
    for name in ("fosmc-obs", "fosmc"):
        k4 = controller(name).gains.switching_gain
        assert k4 == pytest.approx(1.2 * design_disturbance(name)["d_max"], rel=1e-3)


# ------------------------------------------------------------------------------- CLI
def _cli(capsys, *argv):
    from elevator_analysis.cli import main

    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_bounds_json_keys(capsys):
    import json

    rc, out, _ = _cli(capsys, "bounds", "--json", "--lyapunov-starts", "1")
    assert rc == 0
    d = json.loads(out)
    for key in ("reaching_time_bound", "sliding_time_bound", "observer_time_bound", "d_max",
                "gains", "lyapunov_check"):
        assert key in d
    for key in ("k1", "k2", "k3", "k4", "alpha0", "alpha1", "alpha2", "rho"):
        assert key in d["gains"]
    kinds = {r["kind"] for r in d["lyapunov_check"]}
    assert {"reaching", "observer", "sliding"} <= kinds


@pytest.mark.slow
def test_cli_fixed_time_json(capsys):
    import json

    rc, out, _ = _cli(capsys, "fixed-time", "--quick", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["bound"] > 0
    assert len(d["points"]) >= 3
    assert {"initial_error", "settling_time"} <= set(d["points"][0])


@pytest.mark.parametrize("argv", [("bounds", "--d-max", "5", "--lyapunov-starts", "0"),
                                  ("bounds", "--splitting", "1.5", "--lyapunov-starts", "0")])
def test_cli_failed_premise_one_line_exit_2(capsys, argv):
    rc, out, err = _cli(capsys, *argv)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "error" in err
    assert "premise" in err or "splitting" in err


@pytest.mark.parametrize("argv", [("bounds", "--controller", "lqr"),
                                  ("fixed-time", "--h", "-1"),
                                  ("fixed-time", "--points", "zero")])
def test_cli_bad_arguments_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        _cli(capsys, *argv)
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_settle_time_needs_a_dwell_inside_the_band():
    # a signal inside the band only for its last samples has not settled (was reported as
    # settling at the horizon)
    from elevator_analysis.verification.fixed_time import settle_time

    t = np.linspace(0.0, 10.0, 101)
    x = np.ones_like(t)
    x[-3:] = 0.0
    assert np.isnan(settle_time(t, x, 0.5))
    x[-30:] = 0.0
    assert abs(settle_time(t, x, 0.5) - t[-30]) < 1e-12


def test_total_time_bounds_the_reduced_motion_for_small_rho():
    # Eq. 55 as printed has no rho: with rho = 0.2, k1 = k2 = 1, alpha1 = 0.5, alpha2 = 1.5
    # it gives 8 s, while the reduced motion e' = -rho g(e) from e0 -> inf takes pi/rho s.
    import math

    from elevator_analysis.verification.bounds import settling_bounds

    gains = {"k1": 1.0, "k2": 1.0, "k3": 10.0, "k4": 2.0, "alpha0": 0.8, "alpha1": 0.5,
             "alpha2": 1.5, "rho": 0.2}
    b = settling_bounds(gains, 1.0)
    assert b.sliding_time == pytest.approx(8.0)
    assert b.total_time - b.reaching_time >= math.pi / 0.2
