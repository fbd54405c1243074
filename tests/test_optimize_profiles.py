"""Tests of the CasADi profile optimisation (rigid, minimum jerk, Pareto, rope-flexible)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from elevator_analysis.cli import main
from elevator_analysis.errors import OptimizationError
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_state_matrices
from elevator_analysis.profiles.flexible import (
    car_response,
    optimal_flexible_profile,
)
from elevator_analysis.profiles.optimal import (
    MinimumTimeProblem,
    min_jerk_profile,
    optimal_profile,
    pareto_front,
)
from elevator_analysis.profiles.reference import min_time, scurve, scurve_regime

CASES = [
    (13.2075, 2.5, 1.2, 1.0),   # comfort limits: regime (i)
    (18.98, 4.0, 1.5, 1.3),     # fast limits
    (13.2075, 2.5, 1.5, 5.0),   # stiff jerk
    (20.0, 1.0, 1.5, 1.0),      # (ii) a_max not reached
    (6.0, 4.0, 1.0, 2.0),       # (iii) v_max not reached
    (1.0, 2.5, 1.5, 1.0),       # (iv) short trip
    (0.01, 2.5, 1.5, 1.0),      # very short trip
    (60.0, 2.5, 1.5, 1.0),      # long trip
]


@pytest.mark.parametrize("case", CASES)
def test_optimal_profile_matches_closed_form(case):
    prof = optimal_profile(*case)
    T = min_time(*case)
    # 1e-6 relative: IPOPT tol 1e-10 plus its bound relaxation (1e-8) on the constraints;
    # the target is 1e-4.
    assert prof.duration == pytest.approx(T, rel=1e-6)
    assert prof.info["ipopt_status"] == "Solve_Succeeded"
    D, V, A, J = case
    assert prof.position(prof.duration) == pytest.approx(D, rel=1e-7, abs=1e-9)
    lim = prof.limits()
    # limits hold up to IPOPT's relaxation of the bounds (1e-6 relative)
    assert lim["max_velocity"] <= V * (1 + 1e-6)
    assert lim["max_acceleration"] <= A * (1 + 1e-6)
    assert lim["max_jerk"] <= J * (1 + 1e-6)
    # it is the S-curve: velocity agrees with the closed form everywhere (the phase times
    # agree to IPOPT's tolerance, so 1e-4 m/s is generous)
    s = scurve(*case)
    t = np.linspace(0, min(prof.duration, s.duration), 2001)
    np.testing.assert_allclose(prof.velocity(t), s.velocity(t), atol=1e-4 * max(1, V))
    assert scurve_regime(*case) in "i ii iii iv".split()


def test_optimal_profile_random_trips():
    # 40 seeded random trips over four decades of distance and wide limits
    rng = np.random.default_rng(2024)
    for _ in range(40):
        D = 10 ** rng.uniform(-2, 2)
        V, A, J = rng.uniform(0.5, 6), rng.uniform(0.3, 3), rng.uniform(0.3, 6)
        T = optimal_profile(D, V, A, J).duration
        # 1e-5: IPOPT's tolerances (see above) with margin; the target is 1e-4
        assert T == pytest.approx(min_time(D, V, A, J), rel=1e-5), (D, V, A, J)


def test_problem_is_built_once():
    p1 = MinimumTimeProblem.cached()
    optimal_profile(5.0, 2.5, 1.5, 1.0)
    assert MinimumTimeProblem.cached() is p1


@pytest.mark.parametrize("kw,msg", [
    ({"distance": -1.0}, r"distance must be in \(0, 10000\] m"),
    ({"distance": 0.0}, r"distance must be in \(0, 10000\] m"),
    ({"a_max": 0.0}, r"a_max must be in \[0.001, 50\] m/s²"),
    ({"v_max": math.nan}, r"v_max must be in \[0.001, 50\] m/s"),
    ({"j_max": math.inf}, r"j_max must be in \[0.001, 500\] m/s³"),
    ({"j_max": 1e300}, r"j_max must be in \[0.001, 500\] m/s³"),      # finite, far past the limit
    ({"a_max": 1e-300}, r"a_max must be in \[0.001, 50\] m/s²"),
    ({"t_end": 1.0}, r"t_end must be at least the minimum trip time"),  # an end before arrival
])
def test_optimal_profile_bad_input(kw, msg):
    args = {"distance": 10.0, "v_max": 2.5, "a_max": 1.5, "j_max": 1.0, **kw}
    with pytest.raises(ValueError, match=msg):
        optimal_profile(**args)


def test_min_jerk_unconstrained_matches_quintic():
    # With inactive limits the minimum-jerk rest-to-rest move is the quintic
    # p = D(10s³ − 15s⁴ + 6s⁵), s = t/T, with ∫j² dt = 720 D²/T⁵.
    D, T = 13.2075, 20.0
    prof = min_jerk_profile(D, T, v_max=2.5, a_max=1.5, j_max=1.0, n=100)
    assert prof.position(T) == pytest.approx(D, rel=1e-9)
    # piecewise-constant jerk on 100 intervals approximates the smooth optimum to O(1/n²)
    assert prof.info["jerk_energy"] == pytest.approx(720 * D**2 / T**5, rel=2e-3)
    s = np.linspace(0, 1, 101)
    np.testing.assert_allclose(prof.position(s * T), D * (10 * s**3 - 15 * s**4 + 6 * s**5),
                               atol=2e-3 * D)


def test_min_jerk_constrained_and_infeasible():
    D, V, A, J = 13.2075, 2.5, 1.5, 1.0
    Tmin = min_time(D, V, A, J)
    prof = min_jerk_profile(D, Tmin + 0.5, V, A, J)
    lim = prof.limits()
    # node constraints: v may exceed v_max between nodes by O(j h²) = 1e-3 m/s
    assert lim["max_velocity"] <= V + 2e-3
    assert lim["max_acceleration"] <= A * (1 + 1e-6)     # a is linear per interval: exact
    assert lim["max_jerk"] <= J * (1 + 1e-6)
    with pytest.raises(OptimizationError) as err:
        min_jerk_profile(D, 0.95 * Tmin, V, A, J)
    assert err.value.status == "Infeasible_Problem_Detected"
    assert "Infeasible_Problem_Detected" in str(err.value)
    with pytest.raises(ValueError, match=r"T must be in \(0, inf\) s"):
        min_jerk_profile(D, -1.0, V, A, J)


def test_pareto_front():
    a = [0.8, 1.0, 1.2, 1.5, 2.0]
    front = pareto_front(13.2075, a, v_max=2.5, j_max=1.0)
    assert front.shape == (5, 3)
    np.testing.assert_allclose(front[:, 1], front[:, 2], rtol=1e-6)   # IPOPT vs closed form
    assert np.all(np.diff(front[:, 1]) <= 1e-9)                          # more comfort, slower


# ------------------------------------------------------------------------- flexible
def _independent_car(profile, params, t_stop):
    """solve_ivp on the car row of coupled_state_matrices, the sheave kinematically driven."""
    R = params.sheave_radius

    def row(x2):
        k1, k2 = params.rope_stiffness(x2)
        c1, c2 = params.rope_damping(x2)
        A, _ = coupled_state_matrices(params.counterweight_mass, params.car_total_mass,
                                      params.sheave_inertia, params.viscous_friction, R,
                                      k1, k2, c1, c2)
        return A[3]

    def rhs(t, y):
        a = row(y[0])
        theta, omega = profile.position(t) / R, profile.velocity(t) / R
        return [y[1], a[2] * y[0] + a[3] * y[1] + a[4] * theta + a[5] * omega]

    t_eval = np.arange(0, t_stop, 1e-3)
    sol = solve_ivp(rhs, (0, t_stop), [0.0, 0.0], t_eval=t_eval, method="LSODA",
                    rtol=1e-9, atol=1e-12, max_step=2e-3)
    acc = np.array([rhs(t, y)[1] for t, y in zip(sol.t, sol.y.T, strict=True)])
    return sol.t, acc


@pytest.fixture(scope="module")
def flexible():
    return optimal_flexible_profile(13.2075, 2.5, 1.5, 1.0, residual_tol=0.01, n=100)


@pytest.mark.slow
def test_flexible_meets_constraints_in_independent_integrator(flexible):
    params = ElevatorParams()
    res = flexible
    assert res.stats["ipopt_status"] == "Solve_Succeeded"
    T = res.duration
    # the rigid problem is a relaxation of the flexible one
    assert T >= optimal_profile(13.2075, 2.5, 1.5, 1.0).duration - 1e-6
    assert res.profile.position(T) == pytest.approx(13.2075, rel=1e-8)
    t, acc = _independent_car(res.profile, params, T + 2.0)
    # 5e-3 m/s²: the NLP imposes the limit at 4 RK4 substeps per interval (~16 per rope
    # period) with the stiffness piecewise constant, so a peak in between can exceed it
    # by a fraction of the ~0.04 m/s² rope oscillation.
    assert np.max(np.abs(acc)) <= 1.5 + 5e-3
    # residual vibration after arrival: tolerance 0.01 m/s²; +20 % for the RK4 model's
    # phase error and the undamped amplitude formula used in the NLP.
    assert np.max(np.abs(acc[t >= T])) <= 0.012
    # the library's own integrator agrees with this independent one (1e-3 m/s²: LSODA vs
    # DOP853 at their tolerances, sampled on the same 1 ms grid)
    r = car_response(res.profile, params, dwell=2.0)
    assert r["max_car_acceleration"] == pytest.approx(np.max(np.abs(acc)), abs=1e-3)


def test_rigid_optimum_vibrates_on_flexible_plant(flexible):
    rigid = optimal_profile(13.2075, 2.5, 1.5, 1.0)
    r = car_response(rigid, ElevatorParams(), dwell=2.0)
    # the rigid optimum's jerk steps excite the ~3.9 Hz rope mode: J/ω ≈ 0.04 m/s² overshoot
    assert r["max_car_acceleration"] > 1.5 + 0.02
    assert r["residual_vibration"] > 3 * flexible.residual_vibration


def test_optimal_profile_flexible_flag(flexible):
    prof = optimal_profile(13.2075, 2.5, 1.5, 1.0, flexible=True, n=100)
    assert prof.duration == pytest.approx(flexible.duration, rel=1e-9)    # same problem
    assert prof.info["residual_vibration"] <= 0.01 * (1 + 1e-4)
    with pytest.raises(ValueError, match="flexible=True"):
        optimal_profile(10.0, params=ElevatorParams())


def test_flexible_bad_input():
    with pytest.raises(ValueError, match="n must be >= 6"):       # too coarse for the rope
        optimal_flexible_profile(13.2075, n=20)
    with pytest.raises(ValueError, match="distance"):
        optimal_flexible_profile(100.0)                 # beyond the 60 m travel
    with pytest.raises(ValueError, match="residual_tol"):
        optimal_flexible_profile(10.0, residual_tol=0.0)


# ------------------------------------------------------------------------------ CLI
def test_cli_json(capsys):
    rc = main(["optimize-profile", "--distance", "10", "--a-max", "1.2", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("duration", "distance", "max_velocity", "max_acceleration", "max_jerk",
                "closed_form_duration", "ipopt_status"):
        assert key in out
    assert out["duration"] == pytest.approx(min_time(10, 2.5, 1.2, 1.0), rel=1e-6)


def test_cli_flexible_csv(tmp_path, capsys):
    path = tmp_path / "p.csv"
    rc = main(["optimize-profile", "--flexible", "--intervals", "80", "--csv", str(path),
               "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert {"max_car_acceleration", "residual_vibration"} <= set(out)
    header = path.read_text().splitlines()[0]
    assert header == "t,position,velocity,acceleration,jerk,car_acceleration"


def _exit_code(argv):
    try:
        return main(argv)
    except SystemExit as exc:          # argparse rejects a bad number itself
        return exc.code


@pytest.mark.parametrize("argv", [
    ["optimize-profile", "--distance", "-1"],
    ["optimize-profile", "--a-max", "0"],
    ["optimize-profile", "--distance", "100", "--flexible"],    # beyond the 60 m travel
])
def test_cli_errors(argv, capsys):
    assert _exit_code(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_minimum_time_never_returns_a_profile_that_breaks_its_request():
    # Extreme, cruise-dominated trips (scaled distance ~1e5 and a small scaled speed limit)
    # can come back from IPOPT "successful" but 17 % over v_max and short of the distance.
    # The answer is checked after every solve: it meets the request to 1e-6 relative
    # (the check's own tolerance) or the call raises with IPOPT's status.
    from elevator_analysis.errors import OptimizationError
    from elevator_analysis.profiles.optimal import optimal_profile
    from elevator_analysis.profiles.reference import min_time

    rng = np.random.default_rng(7)
    trips = [(9627.344304142081, 0.0554353678047134, 5.83419463423186, 0.20311074494636658)]
    trips += [(10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-1.5, 1.5),
               10 ** rng.uniform(-1.5, 1), 10 ** rng.uniform(-1.5, 1.5)) for _ in range(40)]
    solved = 0
    for D, V, A, J in trips:
        try:
            p = optimal_profile(D, V, A, J)
        except OptimizationError as exc:
            assert exc.status
            continue
        solved += 1
        lim = p.limits()
        assert lim["max_velocity"] <= V * (1 + 1e-6)
        assert lim["max_acceleration"] <= A * (1 + 1e-6)
        assert lim["max_jerk"] <= J * (1 + 1e-6)
        assert abs(p.position(p.duration) - D) <= 1e-6 * D
        assert abs(p.duration / min_time(D, V, A, J) - 1) <= 1e-4
    assert solved >= 35  # the failures are rare extremes, not the rule
