"""Minimum-time profiles for a car on an elastic rope (CasADi + IPOPT), and the car's response.

The sheave rim follows the planned profile kinematically (``s = Rθ``, ``ṡ``, ``s̈``, jerk
``j`` piecewise constant); the car follows through the rope, whose dynamics are the car row of
the coupled model (:func:`elevator_analysis.model.plant.coupled_state_matrices`, Eq. 2;
docs: theory/model, The plant):

``m_car ẍ2 = k2 (s − x2) + c2 (ṡ − ẋ2)``, i.e. with the rope stretch ``δ = s − x2``,
``δ̈ = s̈ − (k2/m_car) δ − (c2/m_car) δ̇`` and the acceleration felt in the car
``ẍ2 = (k2/m_car) δ + (c2/m_car) δ̇``.

With the sheave prescribed, the counterweight does not act on the car, so the car row is the
whole of the problem. The rope stiffness follows the car position (``k2 = EA / L2``,
``L2 = L2_start − x2``): it is piecewise constant per interval, taken from
``coupled_state_matrices`` at the planned position of the interval's midpoint; after a first
solve the positions are updated from the solution and the problem is solved once more
(warm-started).

Transcription (:class:`FlexibleProblem`): direct multiple shooting on ``N`` equal intervals
of free length ``T/N``; states ``[s, ṡ, s̈, δ, δ̇]`` at the nodes (stretch scaled to mm);
four RK4 substeps per interval on the 5-state linear system (exact for the polynomial sheave
states; for the rope mode ``ω h/4 ≈ 0.35`` at N = 150, checked against ``solve_ivp`` in the
tests). Constraints: ``|ṡ| ≤ v_max``, ``|s̈| ≤ a_max`` at the nodes, ``|ẍ2| ≤ a_car_max``
at every substep (18 points per rope period, so a peak between them is missed by < 2 % of the
oscillation amplitude), ``|j| ≤ j_max``; rest at the start, the sheave at rest at
``distance`` at ``T``; and the *residual vibration* after arrival — the amplitude of the
car's free oscillation of acceleration, ``ω² sqrt(δ² + (δ̇/ω)²)`` with ``ω² = k2/m_car`` at
the end — at most ``residual_tol`` [m/s²]. Objective: ``T`` + ``vibration_weight`` ·
``∫ (ẍ2 − s̈)² dt`` (the rope's oscillation felt in the car; weight 1 s per (m/s²)²·s by
default) + ``1e-4 Σ (Δj/j_max)²`` (removes chattering of the jerk). Without the vibration
term the minimum-time solution pre-excites the rope during the cruise (0.15 m/s²
peak-to-peak) to cancel the oscillation at arrival; the default weight brings that down to
~0.005 m/s² for 0.6 ms of trip time.

Examples
--------
>>> from elevator_analysis.profiles.flexible import optimal_flexible_profile
>>> res = optimal_flexible_profile(13.2075, n=100)                      # doctest: +SKIP
>>> res.residual_vibration <= 0.01 + 1e-6                                 # doctest: +SKIP
True
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from elevator_analysis._tabular import Tabular
from elevator_analysis.errors import check_range
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_state_matrices
from elevator_analysis.profiles.minimum_time import (
    _CACHE,
    MinimumTimeProblem,
    ipopt_options,
    set_ipopt,
    solve_opti,
)
from elevator_analysis.profiles.reference import Profile

__all__ = [
    "FlexibleProblem",
    "FlexibleOptimum",
    "optimal_flexible_profile",
    "car_rope_coefficients",
    "car_response",
]

_MM = 1e3          # rope stretch in mm inside the NLP
_OMEGA_H = 0.5     # ω·h per RK4 substep aimed at by the automatic n
_OMEGA_H_MAX = 1.0  # largest ω·h per RK4 substep accepted for an explicit n


def car_rope_coefficients(params: ElevatorParams, car_position) -> tuple[np.ndarray, np.ndarray]:
    """``(k2/m_car, c2/m_car)`` [1/s², 1/s] at car positions [m], from the coupled model's car row.

    Examples
    --------
    >>> k, c = car_rope_coefficients(ElevatorParams(), [0.0])
    >>> round(float(np.sqrt(k[0]) / (2 * np.pi)), 2)          # car-side rope mode [Hz]
    3.85
    """
    x = np.atleast_1d(np.asarray(car_position, float))
    k1, k2 = params.rope_stiffness(x)
    c1, c2 = params.rope_damping(x)
    A, _ = coupled_state_matrices(params.counterweight_mass, params.car_total_mass,
                                  params.sheave_inertia, params.viscous_friction,
                                  params.sheave_radius, k1, k2, c1, c2)
    return -A[..., 3, 2], -A[..., 3, 3]


@dataclass(frozen=True, eq=False)
class FlexibleOptimum(Tabular):
    """Result of :func:`optimal_flexible_profile`.

    ``to_pandas()`` / ``to_csv()`` give one row per RK4 substep time ``t`` [s]: the car
    acceleration ``car_acceleration`` (NLP model) and the sheave rim's ``sheave_position``
    [m], ``sheave_velocity`` [m/s], ``sheave_acceleration`` [m/s²] and ``sheave_jerk``
    [m/s³] (``attrs`` hold :meth:`to_dict` and the settings). :meth:`plot` draws the car's and
    the sheave's acceleration with the comfort limit.

    Attributes
    ----------
    profile : Profile
        The sheave rim's profile (position, speed, acceleration, jerk of ``R θ``).
    t : ndarray
        Times of the RK4 substeps [s] (``n · SUBSTEPS + 1`` points).
    car_acceleration : ndarray
        ``ẍ2`` at ``t`` [m/s²] (NLP model).
    max_car_acceleration : float
        max |ẍ2| over ``t`` [m/s²].
    residual_vibration : float
        Amplitude of the car's acceleration oscillation after arrival [m/s²].
    settings : dict
        Limits and options used.
    stats : dict
        ``ipopt_status``, ``solve_time`` [s] (all passes), ``iterations``, ``passes``.

    Examples
    --------
    >>> opt = optimal_flexible_profile(5.0, n=150, passes=1)
    >>> "rigid optimum" in repr(opt), list(opt.to_pandas().columns)[:2]
    (True, ['t', 'car_acceleration'])
    """

    profile: Profile
    t: np.ndarray
    car_acceleration: np.ndarray
    max_car_acceleration: float
    residual_vibration: float
    settings: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Trip time [s]."""
        return self.profile.duration

    def to_dict(self) -> dict:
        """Scalar results (JSON-friendly).

        Returns
        -------
        dict
            ``duration`` [s], ``max_car_acceleration``, ``residual_vibration`` [m/s²] and
            the :attr:`stats`.
        """
        return {"duration": self.duration, "max_car_acceleration": self.max_car_acceleration,
                "residual_vibration": self.residual_vibration, **self.stats}

    def __repr__(self) -> str:
        st = self.stats
        rigid = st.get("rigid_duration")
        solve = (f"; IPOPT {st.get('ipopt_status', '?')}, {st.get('passes', '?')} passes, "
                 f"{st['solve_time']:.3g} s" if "solve_time" in st else "")
        return (f"FlexibleOptimum(duration {self.duration:.4g} s"
                + (f" (rigid optimum {rigid:.4g} s)" if rigid is not None else "")
                + f", max |car acceleration| {self.max_car_acceleration:.4g} m/s², residual "
                f"vibration {self.residual_vibration:.3g} m/s²{solve})")

    def _table(self) -> tuple[dict, dict]:
        t, p = self.t, self.profile
        return ({"t": (t, "s"), "car_acceleration": (self.car_acceleration, "m/s²"),
                 "sheave_position": (p.position(t), "m"), "sheave_velocity": (p.velocity(t), "m/s"),
                 "sheave_acceleration": (p.acceleration(t), "m/s²"),
                 "sheave_jerk": (p.jerk(t), "m/s³")},
                {**self.to_dict(), "settings": dict(self.settings)})

    def plot(self, ax=None):
        """The car's acceleration (NLP model) and the sheave's, with the comfort limit.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_flexible_optimum` of this optimum.
        """
        from elevator_analysis.plots.profiles import plot_flexible_optimum

        return plot_flexible_optimum(self, ax=ax)


class FlexibleProblem:
    """The rope-flexible minimum-time NLP with ``n`` intervals (built once, parametrised).

    Parameters
    ----------
    n : int
        Number of shooting intervals (100–200).
    verbose : bool
        Print IPOPT's log.
    """

    SUBSTEPS = 4
    """RK4 substeps per interval; the car-acceleration limit is imposed at each substep."""

    def __init__(self, n: int = 150, verbose: bool = False):
        self.n = n = int(n)
        opti = ca.Opti()
        P = {k: opti.parameter() for k in ("distance", "v_max", "a_max", "j_max", "a_car_max",
                                           "residual_tol", "t_max", "vibration_weight")}
        self.kk = opti.parameter(n + 1)       # k2/m_car per interval (+ the end) [1/s²]
        self.cc = opti.parameter(n + 1)       # c2/m_car [1/s]
        self.T = opti.variable()
        self.X = X = opti.variable(5, n + 1)
        self.jerk = opti.variable(n)
        h = self.T / n
        x, u, kk, cc = ca.SX.sym("x", 5), ca.SX.sym("u"), ca.SX.sym("k"), ca.SX.sym("c")
        rhs = ca.vertcat(x[1], x[2], u, x[4], _MM * x[2] - kk * x[3] - cc * x[4])
        f = ca.Function("f", [x, u, kk, cc], [rhs])
        hs = ca.SX.sym("h")
        xs, acc, rel = x, [], []
        for _ in range(self.SUBSTEPS):       # RK4 substeps; car acceleration at each
            d = hs / self.SUBSTEPS
            r1 = f(xs, u, kk, cc)
            r2 = f(xs + d / 2 * r1, u, kk, cc)
            r3 = f(xs + d / 2 * r2, u, kk, cc)
            r4 = f(xs + d * r3, u, kk, cc)
            xs = xs + d / 6 * (r1 + 2 * r2 + 2 * r3 + r4)
            acc.append((kk * xs[3] + cc * xs[4]) / _MM)
            rel.append(acc[-1] - xs[2])
        step = ca.Function("rk4", [x, u, kk, cc, hs],
                           [xs, ca.vertcat(*acc), ca.vertcat(*rel)])
        nxt, a_sub, rel_sub = step.map(n)(X[:, :-1], self.jerk.T, self.kk[:-1].T,
                                          self.cc[:-1].T, h)
        opti.subject_to(X[:, 1:] == nxt)
        a_car = ca.horzcat(ca.DM.zeros(1, 1), ca.reshape(a_sub, 1, -1))
        opti.subject_to(X[:, 0] == 0)
        opti.subject_to(X[0, -1] == P["distance"])
        opti.subject_to(X[1:3, -1] == 0)
        opti.subject_to(opti.bounded(-P["v_max"], X[1, :], P["v_max"]))
        opti.subject_to(opti.bounded(-P["a_max"], X[2, :], P["a_max"]))
        opti.subject_to(opti.bounded(-P["a_car_max"], a_car, P["a_car_max"]))
        opti.subject_to(opti.bounded(-P["j_max"], self.jerk, P["j_max"]))
        kN = self.kk[-1]
        resid2 = (kN / _MM) ** 2 * (X[3, -1] ** 2 + X[4, -1] ** 2 / kN)
        opti.subject_to(resid2 <= P["residual_tol"] ** 2)
        opti.subject_to(opti.bounded(0.1, self.T, P["t_max"]))
        dj = (self.jerk[1:] - self.jerk[:-1]) / P["j_max"]
        # rope vibration: car acceleration relative to the sheave's, at every substep
        vib = h / self.SUBSTEPS * ca.sumsqr(rel_sub)
        opti.minimize(self.T + 1e-4 * ca.sumsqr(dj) + P["vibration_weight"] * vib)
        self.vibration = vib
        plugin, ipopt = ipopt_options(verbose, tol=1e-8, max_iter=1000)
        set_ipopt(opti, dict(plugin, expand=True), ipopt)
        self.opti, self.P, self.a_car, self.resid2 = opti, P, a_car, resid2

    @classmethod
    def cached(cls, n: int = 150, verbose: bool = False) -> FlexibleProblem:
        """Module-level instance for ``n`` intervals."""
        key = ("flexible", int(n), bool(verbose))
        if key not in _CACHE:
            _CACHE[key] = cls(n, verbose)
        return _CACHE[key]


def optimal_flexible_profile(distance: float, v_max: float = 2.5, a_max: float = 1.5,
                             j_max: float = 1.0, *, a_car_max: float | None = None,
                             residual_tol: float = 0.01, params: ElevatorParams | None = None,
                             car_start: float = 0.0, vibration_weight: float = 1.0,
                             n: int | None = None, passes: int = 2,
                             t_end: float | None = None, verbose: bool = False
                             ) -> FlexibleOptimum:
    """Minimum-time profile whose *car* (on its elastic rope) meets the comfort limit.

    Parameters
    ----------
    distance : float
        Upward travel of the car [m], with ``car_start + distance ≤ params.travel``.
    v_max, a_max, j_max : float
        Limits of the sheave rim motion [m/s], [m/s²], [m/s³].
    a_car_max : float, optional
        Limit of the acceleration felt in the car, |ẍ2| [m/s²]; defaults to ``a_max``
        (the comfort limit 1.5 m/s²).
    residual_tol : float
        Largest amplitude of the car's acceleration oscillation after arrival [m/s²].
    params : ElevatorParams, optional
        Elevator (nominal by default): car mass, rope EA, lengths and damping.
    car_start : float
        Car position at the start [m] above the bottom landing.
    vibration_weight : float
        Weight of ``∫ (ẍ2 − s̈)² dt`` in the objective [s per (m/s²)²·s], ≥ 0.
    n : int, optional
        Shooting intervals. By default the smallest multiple of 50 (at least 150) that keeps
        ``ω_max h / SUBSTEPS ≤ 0.5`` for the stiffest rope of the trip over 1.1 times the
        rigid trip time (RK4 accurate to well below 1e-3 of the oscillation per substep);
        an explicit ``n`` with ``ω_max h / SUBSTEPS > 1`` raises ``ValueError``.
    passes : int
        Solves with the stiffness updated from the previous solution's positions (≥ 1).
    t_end : float, optional
        End of the run [s], as for :func:`elevator_analysis.profiles.optimal.optimal_profile`.
    verbose : bool
        Print IPOPT's log.

    Returns
    -------
    FlexibleOptimum
        The profile, the car's response and IPOPT's statistics.

    Raises
    ------
    ValueError
        Invalid input.
    OptimizationError
        IPOPT failed (its status attached).

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import min_time
    >>> opt = optimal_flexible_profile(5.0, n=150, passes=1)
    >>> bool(opt.profile.duration >= min_time(5.0, 2.5, 1.5, 1.0))
    True
    >>> bool(opt.max_car_acceleration <= 1.5 + 1e-6)   # the comfort limit, to IPOPT's tolerance
    True
    """
    params = params or ElevatorParams()
    D = check_range("distance", distance, "m", 0.0, None)
    V = check_range("v_max", v_max, "m/s", 0.0, None)
    A = check_range("a_max", a_max, "m/s²", 0.0, None)
    J = check_range("j_max", j_max, "m/s³", 0.0, None)
    Ac = A if a_car_max is None else check_range("a_car_max", a_car_max, "m/s²", 0.0, None)
    tol = check_range("residual_tol", residual_tol, "m/s²", 0.0, None)
    car_start = check_range("car_start", car_start, "m", 0.0, params.travel, low_inclusive=True)
    check_range("distance", D, f"m (the travel left above car_start = {car_start:g} m)", 0.0,
                params.travel - car_start)
    passes = int(check_range("passes", passes, "-", 1, 5, low_inclusive=True))
    wv = check_range("vibration_weight", vibration_weight, "s/(m²/s³)", 0.0, None,
                     low_inclusive=True)
    rigid = MinimumTimeProblem.cached(False).solve(D, V, min(A, Ac), J)
    Tr = rigid.duration
    kk_max = float(np.max(car_rope_coefficients(params, [car_start, car_start + D])[0]))
    steps = np.sqrt(kk_max) * 1.1 * Tr / FlexibleProblem.SUBSTEPS
    n_min = int(np.ceil(steps / _OMEGA_H_MAX))
    if n is None:
        n = max(150, 50 * int(np.ceil(steps / _OMEGA_H / 50)))
    elif int(n) < n_min:
        raise ValueError(f"n must be >= {n_min} for this trip (rope mode up to "
                         f"{np.sqrt(kk_max):.3g} rad/s over ~{Tr:.3g} s), got {n}")
    prob = FlexibleProblem.cached(int(n), verbose)
    o = prob.opti
    for key, val in (("distance", D), ("v_max", V), ("a_max", A), ("j_max", J),
                     ("a_car_max", Ac), ("residual_tol", tol), ("t_max", 3 * Tr + 5),
                     ("vibration_weight", wv)):
        o.set_value(prob.P[key], val)
    # warm start from the rigid optimum (scaled to the n-interval grid)
    tk = np.linspace(0, Tr, prob.n + 1)
    tm = 0.5 * (tk[1:] + tk[:-1])
    x0 = np.vstack([rigid.position(tk), rigid.velocity(tk), rigid.acceleration(tk),
                    np.zeros_like(tk), np.zeros_like(tk)])
    o.set_initial(prob.T, Tr)
    o.set_initial(prob.X, x0)
    o.set_initial(prob.jerk, rigid.jerk(tm))
    pos = np.append(rigid.position(tm), D)
    total, iters, lam = 0.0, 0, None
    for _ in range(passes):
        kk, cc = car_rope_coefficients(params, car_start + np.clip(pos, 0, D))
        o.set_value(prob.kk, kk)
        o.set_value(prob.cc, cc)
        if lam is not None:
            o.set_initial(o.lam_g, lam)
        sol, stats = solve_opti(o, "rope-flexible minimum-time profile")
        total += stats["wall_time"]
        iters += int(stats.get("iter_count", 0))
        T = float(sol.value(prob.T))
        X = np.asarray(sol.value(prob.X), float)
        jerk = np.asarray(sol.value(prob.jerk), float).ravel()
        o.set_initial(prob.T, T)
        o.set_initial(prob.X, X)
        o.set_initial(prob.jerk, jerk)
        lam = sol.value(o.lam_g)
        pos = np.append(0.5 * (X[0, 1:] + X[0, :-1]), D)
    a_car = np.asarray(sol.value(prob.a_car), float).ravel()
    resid = float(np.sqrt(max(float(sol.value(prob.resid2)), 0.0)))
    prof = Profile.from_jerk(np.full(prob.n, T / prob.n), jerk, t_end=t_end,
                             name="minimum time, flexible rope (IPOPT)",
                             info={"ipopt_status": stats["return_status"]})
    settings = {"distance": D, "v_max": V, "a_max": A, "j_max": J, "a_car_max": Ac,
                "residual_tol": tol, "car_start": car_start, "n": prob.n, "passes": passes}
    run_stats = {"ipopt_status": stats["return_status"], "solve_time": total,
                 "iterations": iters, "passes": passes, "rigid_duration": Tr}
    t_fine = np.linspace(0, T, prob.n * prob.SUBSTEPS + 1)
    return FlexibleOptimum(prof, t_fine, a_car, float(np.max(np.abs(a_car))), resid,
                           settings, run_stats)


def car_response(profile: Profile, params: ElevatorParams | None = None, *,
                 car_start: float = 0.0, h: float = 1e-3, dwell: float = 2.0) -> dict:
    """The car on its elastic rope driven kinematically by the sheave following ``profile``.

    Integrates ``m_car ẍ2 = k2(x2) (s − x2) + c2(x2) (ṡ − ẋ2)`` (stiffness ``EA/L2`` at the
    current car position, Kelvin–Voigt damping) from rest over the profile's duration plus
    ``dwell`` seconds at rest, by classical RK4 with step ``h`` (``ω h ≈ 0.024`` for the
    nominal rope at 1 ms: the integration error is far below 1e-6 m/s²).

    Parameters
    ----------
    profile : Profile
        Sheave rim motion [m, m/s].
    params : ElevatorParams, optional
        Elevator (nominal by default).
    car_start : float
        Car position at the start [m].
    h : float
        Step and output sample period [s].
    dwell : float
        Time after arrival [s] that is simulated.

    Returns
    -------
    dict
        ``t`` [s], ``car_position`` [m, relative to the start], ``car_velocity`` [m/s],
        ``car_acceleration`` [m/s²], ``rope_stretch`` [m]; scalars ``max_car_acceleration``
        [m/s²] and ``residual_vibration`` (max |ẍ2| after arrival) [m/s²].

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import scurve
    >>> r = car_response(scurve(13.2075, 2.5, 1.5, 1.0))
    >>> bool(r["max_car_acceleration"] > 1.5)          # the rope overshoots the limit
    True
    """
    params = params or ElevatorParams()
    h = check_range("h", h, "s", 0.0, 0.01)
    T = profile.duration
    from elevator_analysis.profiles.reference import MAX_PROFILE_SAMPLES

    if (T + float(dwell)) / h > MAX_PROFILE_SAMPLES:
        raise ValueError(f"h = {h:g} s samples the {T + float(dwell):.4g} s response more than "
                         f"{MAX_PROFILE_SAMPLES} times (MAX_PROFILE_SAMPLES); use a larger h")
    n = int(round((T + float(dwell)) / h))
    t = np.arange(n + 1) * h
    th = np.arange(2 * n + 1) * (h / 2)
    s_all, sd_all = profile.position(th), profile.velocity(th)
    L2_0 = params.car_rope_length_start - car_start
    EA, tau, m = params.rope_axial_stiffness, params.rope_retardation_time, params.car_total_mass

    def acc(x2, v2, s, sd):
        k = EA / (L2_0 - x2)
        return (k * (s - x2) + tau * k * (sd - v2)) / m

    x = np.zeros(n + 1)
    v = np.zeros(n + 1)
    xi = vi = 0.0
    for i in range(n):
        s0, s1, s2 = s_all[2 * i], s_all[2 * i + 1], s_all[2 * i + 2]
        d0, d1, d2 = sd_all[2 * i], sd_all[2 * i + 1], sd_all[2 * i + 2]
        k1x, k1v = vi, acc(xi, vi, s0, d0)
        k2x, k2v = vi + h / 2 * k1v, acc(xi + h / 2 * k1x, vi + h / 2 * k1v, s1, d1)
        k3x, k3v = vi + h / 2 * k2v, acc(xi + h / 2 * k2x, vi + h / 2 * k2v, s1, d1)
        k4x, k4v = vi + h * k3v, acc(xi + h * k3x, vi + h * k3v, s2, d2)
        xi += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vi += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        x[i + 1], v[i + 1] = xi, vi
    s, sd = s_all[::2], sd_all[::2]
    a2 = acc(x, v, s, sd)
    after = t >= T
    return {"t": t, "car_position": x, "car_velocity": v, "car_acceleration": a2,
            "rope_stretch": s - x, "max_car_acceleration": float(np.max(np.abs(a2))),
            "residual_vibration": float(np.max(np.abs(a2[after]))) if after.any() else 0.0}


def _timed(fn, *args, **kwargs):  # pragma: no cover - helper for studies/benchmarks
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0
