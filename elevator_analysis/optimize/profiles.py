"""Optimal reference profiles with CasADi + IPOPT (rigid car): minimum time, minimum jerk,
and the trade-off of trip time against the comfort limit.

Formulations
------------
**Minimum time** (:class:`MinimumTimeProblem`, :func:`optimal_profile`) — a *multiple-phase
problem with exact integration*, an NLP over phase durations. The move is split into 7 phases
with free durations ``Δt_k ≥ 0`` [s] and the jerk pattern ``+j, 0, −j, 0, −j, 0, +j`` of a
jerk-limited move. Position, velocity and acceleration are propagated *exactly* from phase to
phase (``a⁺ = a + jΔt``, ``v⁺ = v + aΔt + jΔt²/2``, ``p⁺ = p + vΔt + aΔt²/2 + jΔt³/6``).
Constraints: rest at both ends, ``p_end = distance``; the acceleration is ≥ 0 on the first
three phases and ≤ 0 on the last three (so the velocity is monotone on each phase and its node
values bound it exactly); ``|a| ≤ a_max`` at the nodes (exact: ``a`` is linear per phase);
``v ≤ v_max`` at the cruise. Objective: ``Σ Δt_k``. IPOPT decides which phases vanish and how
long the others last: nothing of the closed form is used, except to *check* the answer in the
tests.

**Minimum jerk energy** (:class:`MinimumJerkProblem`, :func:`min_jerk_profile`) — for a fixed
trip time ``T`` the jerk is piecewise constant on ``N`` equal intervals (a direct multiple
shooting transcription whose interval map is exact); minimise ``∫ j² dt`` subject to
``|v| ≤ v_max``, ``|a| ≤ a_max`` at the nodes and ``|j| ≤ j_max``. A ``T`` below the
minimum time is infeasible and raises :class:`~elevator_analysis.errors.OptimizationError`
with IPOPT's status.

Each problem is built once with ``opti.parameter()`` for the data and cached at module level
(keyed by its structure); later calls only set parameter values and solve. IPOPT is silent
unless ``verbose=True``.

Examples
--------
>>> from elevator_analysis.optimize.profiles import optimal_profile
>>> from elevator_analysis.profiles import min_time
>>> prof = optimal_profile(13.2075, v_max=2.5, a_max=1.2, j_max=1.0)
>>> abs(prof.duration / min_time(13.2075, 2.5, 1.2, 1.0) - 1) < 1e-6
True
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import casadi as ca
import numpy as np

from ..errors import OptimizationError, check_range
from ..profiles import Profile, min_time

__all__ = [
    "MinimumTimeProblem",
    "MinimumJerkProblem",
    "optimal_profile",
    "min_jerk_profile",
    "pareto_front",
    "ipopt_options",
    "solve_opti",
]

_CACHE: dict[tuple, object] = {}


def ipopt_options(verbose: bool = False, tol: float = 1e-10, max_iter: int = 500
                  ) -> tuple[dict, dict]:
    """CasADi plugin options and IPOPT options: silent unless ``verbose``."""
    plugin = {"print_time": bool(verbose), "error_on_fail": False}
    ipopt = {"print_level": 5 if verbose else 0, "sb": "yes", "tol": tol,
             "max_iter": int(max_iter)}
    return plugin, ipopt


def solve_opti(opti: ca.Opti, what: str) -> tuple[ca.OptiSol | None, dict]:
    """Solve ``opti``; return ``(solution, stats)`` or raise :class:`OptimizationError`.

    The error carries IPOPT's ``return_status`` (read from ``opti.stats()``, the debug stats
    after a failed solve).
    """
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
        stats = sol.stats()
    except RuntimeError as exc:  # CasADi raises when error_on_fail is on or on a crash
        try:
            stats = opti.stats()
        except RuntimeError:
            stats = {}
        raise OptimizationError(f"{what} failed", stats.get("return_status", "unknown")
                                ) from exc
    stats = dict(stats, wall_time=time.perf_counter() - t0)
    if not stats.get("success", False):
        raise OptimizationError(f"{what} did not converge", stats.get("return_status"))
    return sol, stats


def _check(distance, v_max, a_max, j_max):
    return (check_range("distance", distance, "m", 0.0, None),
            check_range("v_max", v_max, "m/s", 0.0, None),
            check_range("a_max", a_max, "m/s²", 0.0, None),
            check_range("j_max", j_max, "m/s³", 0.0, None))


def _propagate(p, v, a, j, dt):
    """Exact state map of constant jerk ``j`` over ``dt``."""
    return (p + v * dt + a * dt**2 / 2 + j * dt**3 / 6, v + a * dt + j * dt**2 / 2, a + j * dt)


# ============================================================== minimum time
class MinimumTimeProblem:
    """Minimum-time rest-to-rest move as an NLP over 7 phase durations (built once).

    The jerk follows the bang-bang pattern ``+j, 0, −j, 0, −j, 0, +j`` of a jerk-limited
    rest-to-rest move; the decisions are the 7 phase durations ``Δt_k ≥ 0``. States are
    propagated exactly between phases. Constraints: ``0 ≤ a ≤ a_max`` at the nodes of the
    accelerating phases and ``−a_max ≤ a ≤ 0`` on the decelerating ones (the velocity is then
    monotone on each phase, so ``v ≤ v_max`` at the cruise bounds it everywhere), rest at both
    ends and ``p(T) = distance``; objective ``Σ Δt_k``. Which phases vanish (short trips) and
    how long the others last is left to IPOPT.

    The problem is solved in units where ``a_max = j_max = 1`` (time unit ``a_max/j_max``,
    length unit ``a_max³/j_max²``), so that one parametrised problem is well scaled for every
    trip. (A variant with the jerk of each phase also a decision in ``[−j_max, j_max]`` was
    tried; it is bilinear and IPOPT stalls in local solutions for a few % of random trips, so
    the pattern is fixed.)

    Parameters
    ----------
    verbose : bool
        Print IPOPT's iteration log.

    Examples
    --------
    >>> prob = MinimumTimeProblem.cached()
    >>> round(prob.solve(10.0, 2.5, 1.5, 1.0).duration, 6)
    7.166667
    """

    N_PHASES = 7
    PATTERN = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)     # jerk / j_max in each phase
    _SIGN = (1, 1, 1, 0, -1, -1, -1)                    # acceleration sign on each phase

    def __init__(self, verbose: bool = False):
        opti = ca.Opti()
        self.distance, self.v_max = opti.parameter(), opti.parameter()   # scaled units
        self.dt = opti.variable(self.N_PHASES)
        p = v = a = 0
        nodes = []
        for k in range(self.N_PHASES):
            p, v, a = _propagate(p, v, a, self.PATTERN[k], self.dt[k])
            nodes.append((p, v, a))
        opti.subject_to(self.dt >= 0)
        for k, (_, vk, ak) in enumerate(nodes[:-1]):
            if self._SIGN[k] > 0:
                opti.subject_to(opti.bounded(0, ak, 1))
            if self._SIGN[k + 1] < 0:
                opti.subject_to(opti.bounded(-1, ak, 0))
            opti.subject_to(vk >= 0)
        # relative forms: the scaled distance and speed limit span many decades, and an
        # absolute constraint tolerance would be loose next to a small limit
        opti.subject_to(nodes[2][1] / self.v_max <= 1)   # cruise speed
        pT, vT, aT = nodes[-1]
        opti.subject_to(pT / self.distance == 1)
        opti.subject_to(vT == 0)
        opti.subject_to(aT == 0)
        opti.minimize(ca.sum1(self.dt))
        plugin, ipopt = ipopt_options(verbose)
        # no silent relaxation of the bounds, and a tight feasibility tolerance
        ipopt.update({"bound_relax_factor": 0.0, "constr_viol_tol": 1e-10})
        opti.solver("ipopt", plugin, ipopt)
        self.opti = opti

    @classmethod
    def cached(cls, verbose: bool = False) -> MinimumTimeProblem:
        """The module-level instance (built on first use)."""
        key = ("min_time", cls.N_PHASES, bool(verbose))
        if key not in _CACHE:
            _CACHE[key] = cls(verbose)
        return _CACHE[key]

    def solve(self, distance: float, v_max: float, a_max: float, j_max: float, *,
              t_end: float | None = None) -> Profile:
        """Solve for one set of limits; see :func:`optimal_profile`."""
        D, V, A, J = _check(distance, v_max, a_max, j_max)
        t_unit = A / J
        Ds, Vs = D / (A * t_unit**2), V / (A * t_unit)
        o = self.opti
        o.set_value(self.distance, Ds)
        o.set_value(self.v_max, Vs)
        # neutral initial guess: seven equal phases on a crude time scale of the trip; if
        # IPOPT fails from there or its answer does not check out (seen for cruise-dominated
        # trips whose scaled distance is 1e5 or more), retry once from a kinematic guess
        # (ramps to the speed limit, then cruise). A trip that fails both raises.
        tj = min(1.0, float(np.sqrt(Vs)))
        ta = max(Vs - tj * tj, 0.0) / tj
        cruise = max(Ds / Vs - (2 * tj + ta), 0.0)
        floor = 1e-3 * (tj + ta + cruise)
        guesses = ([(Ds / Vs + Vs + 1.0) / 6.0] * self.N_PHASES,
                   [max(x, floor) for x in (tj, ta, tj, cruise, tj, ta, tj)])
        for attempt, guess in enumerate(guesses):
            try:
                return self._solve_from(guess, t_unit, D, V, A, J, t_end)
            except OptimizationError:
                if attempt == len(guesses) - 1:
                    raise
        raise AssertionError("unreachable")  # pragma: no cover

    def _solve_from(self, guess, t_unit, D, V, A, J, t_end) -> Profile:
        o = self.opti
        o.set_initial(self.dt, guess)
        sol, stats = solve_opti(o, "minimum-time profile")
        dt = np.maximum(np.asarray(sol.value(self.dt), float).ravel(), 0.0) * t_unit
        jerk = J * np.array(self.PATTERN)
        T = float(dt.sum())
        info = {"ipopt_status": stats["return_status"], "iterations": stats.get("iter_count"),
                "solve_time": stats["wall_time"], "phase_durations": dt.tolist(),
                "phase_jerks": jerk.tolist(), "distance": D, "v_max": V, "a_max": A,
                "j_max": J, "formulation": "NLP over 7 phase durations, exact integration"}
        prof = Profile.from_jerk(dt, jerk, t_end=t_end, name="minimum time (IPOPT)",
                                 info=info, min_width=1e-9 * T)
        _verify(prof, D, V, A, J, stats["return_status"])
        return prof


def _verify(prof: Profile, D: float, V: float, A: float, J: float, status: str,
            rtol: float = 1e-6) -> None:
    """Check a solved profile against its request; IPOPT's own success is not enough.

    ``rtol`` [-] is relative to each limit: well above the round-off of the exact phase
    integration (about 1e-12) and well below any error a user could see.
    """
    lim = prof.limits()
    errors = []
    reached = float(prof.position(prof.duration))
    if abs(reached - D) > rtol * D:
        errors.append(f"travels {reached:.9g} m instead of {D:.9g} m")
    for key, bound, unit in (("max_velocity", V, "m/s"), ("max_acceleration", A, "m/s²"),
                             ("max_jerk", J, "m/s³")):
        if lim[key] > bound * (1 + rtol):
            errors.append(f"{key} {lim[key]:.9g} {unit} exceeds {bound:.9g} {unit}")
    if errors:
        raise OptimizationError("minimum-time profile does not meet its request: "
                                + "; ".join(errors), status=status)


def optimal_profile(distance: float, v_max: float = 2.5, a_max: float = 1.5,
                    j_max: float = 1.0, *, t_end: float | None = None,
                    verbose: bool = False, flexible: bool = False, params=None,
                    **flexible_options) -> Profile:
    """Minimum-time rest-to-rest profile under speed, acceleration and jerk limits (IPOPT).

    Parameters
    ----------
    distance : float
        Travel [m], in (0, 1e4].
    v_max : float
        Speed limit [m/s], in [1e-3, 50].
    a_max : float
        Acceleration limit [m/s²], in [1e-3, 50] (1.5 m/s² is the passenger comfort limit,
        spec §3).
    j_max : float
        Jerk limit [m/s³], in [1e-3, 500] (see
        :data:`elevator_analysis.profiles.LIMIT_RANGES`).
    t_end : float, optional
        End of the run [s], at least the trip's duration (a rest segment is appended).
    verbose : bool
        Print IPOPT's log.
    flexible : bool
        Optimise for the car on its elastic rope instead (see
        :func:`elevator_analysis.optimize.flexible.optimal_flexible_profile`, which also
        takes ``params`` and ``**flexible_options``); its results are copied into ``info``.

    Returns
    -------
    Profile
        With ``duration`` the minimum time; ``info`` holds ``ipopt_status``, ``solve_time``
        [s], ``iterations`` and the phase durations and jerks (rigid), or
        ``max_car_acceleration`` and ``residual_vibration`` (flexible).

    Raises
    ------
    ValueError
        Invalid input (e.g. ``"distance must be in (0, inf) m, got -1"``).
    OptimizationError
        IPOPT failed; ``.status`` is its return status.

    Examples
    --------
    >>> p = optimal_profile(1.0, 2.5, 1.5, 1.0)      # short trip: neither limit reached
    >>> round(p.duration, 6)
    3.174802
    """
    if flexible:
        from .flexible import optimal_flexible_profile

        res = optimal_flexible_profile(distance, v_max, a_max, j_max, params=params,
                                       t_end=t_end, verbose=verbose, **flexible_options)
        return replace(res.profile, info=dict(res.profile.info, **res.to_dict()))
    if params is not None or flexible_options:
        raise ValueError("params and flexible options need flexible=True")
    from ..profiles import _check_limits

    _check_limits(distance, v_max, a_max, j_max)
    if t_end is not None:
        shortest = min_time(distance, v_max, a_max, j_max)
        # refused before the solve: a run cannot end before the car can arrive
        if check_range("t_end", t_end, "s", 0.0, None) < shortest * (1 - 1e-9):
            raise ValueError(f"t_end must be at least the minimum trip time {shortest:.6g} s "
                             f"for these limits, got {t_end!r}")
    return MinimumTimeProblem.cached(verbose).solve(distance, v_max, a_max, j_max, t_end=t_end)


# ============================================================== minimum jerk
class MinimumJerkProblem:
    """Minimum ``∫ j² dt`` for a fixed trip time, jerk piecewise constant on ``n`` intervals.

    Parameters
    ----------
    n : int
        Number of intervals (default 100).
    verbose : bool
        Print IPOPT's log.
    """

    def __init__(self, n: int = 100, verbose: bool = False):
        self.n = int(n)
        opti = ca.Opti()
        self.distance, self.T = opti.parameter(), opti.parameter()
        self.v_max, self.a_max, self.j_max = opti.parameter(), opti.parameter(), opti.parameter()
        X = opti.variable(3, self.n + 1)        # position, velocity, acceleration at nodes
        self.jerk = opti.variable(self.n)
        h = self.T / self.n
        for i in range(self.n):
            nxt = _propagate(X[0, i], X[1, i], X[2, i], self.jerk[i], h)
            opti.subject_to(X[:, i + 1] == ca.vertcat(*nxt))
        opti.subject_to(X[:, 0] == 0)
        opti.subject_to(X[0, -1] == self.distance)
        opti.subject_to(X[1:, -1] == 0)
        opti.subject_to(opti.bounded(-self.v_max, X[1, :], self.v_max))
        opti.subject_to(opti.bounded(-self.a_max, X[2, :], self.a_max))
        opti.subject_to(opti.bounded(-self.j_max, self.jerk, self.j_max))
        opti.minimize(h * ca.sumsqr(self.jerk))
        opti.solver("ipopt", *ipopt_options(verbose, tol=1e-9))
        self.X, self.opti = X, opti

    @classmethod
    def cached(cls, n: int = 100, verbose: bool = False) -> MinimumJerkProblem:
        """The module-level instance for ``n`` intervals."""
        key = ("min_jerk", int(n), bool(verbose))
        if key not in _CACHE:
            _CACHE[key] = cls(n, verbose)
        return _CACHE[key]

    def solve(self, distance, T, v_max, a_max, j_max, *, t_end=None) -> Profile:
        """Solve for one trip; see :func:`min_jerk_profile`."""
        D, V, A, J = _check(distance, v_max, a_max, j_max)
        T = check_range("T", T, "s", 0.0, None)
        o = self.opti
        for par, val in ((self.distance, D), (self.T, T), (self.v_max, V), (self.a_max, A),
                         (self.j_max, J)):
            o.set_value(par, val)
        o.set_initial(self.X, 0)
        o.set_initial(self.jerk, 0)
        sol, stats = solve_opti(o, f"minimum-jerk profile (T = {T:g} s)")
        jerk = np.asarray(sol.value(self.jerk), float).ravel()
        info = {"ipopt_status": stats["return_status"], "solve_time": stats["wall_time"],
                "iterations": stats.get("iter_count"), "jerk_energy": float(sol.value(o.f)),
                "T": T, "n": self.n}
        return Profile.from_jerk(np.full(self.n, T / self.n), jerk, t_end=t_end,
                                 name=f"minimum jerk (T = {T:g} s)", info=info)


def min_jerk_profile(distance: float, T: float, v_max: float = 2.5, a_max: float = 1.5,
                     j_max: float = 1.0, *, n: int = 100, t_end: float | None = None,
                     verbose: bool = False) -> Profile:
    """Rest-to-rest profile of minimum jerk energy ``∫ j² dt`` [m²/s⁵] for a fixed time ``T``.

    Parameters
    ----------
    distance : float
        Travel [m], in (0, inf).
    T : float
        Trip time [s], in (0, inf); it must not be below the minimum time of the limits
        (:func:`elevator_analysis.profiles.min_time`; on the ``n``-interval grid the feasible
        time is slightly longer).
    v_max, a_max, j_max : float
        Limits [m/s], [m/s²], [m/s³].
    n : int
        Number of constant-jerk intervals.
    t_end, verbose
        See :func:`optimal_profile`.

    Returns
    -------
    Profile
        ``info["jerk_energy"]`` is the objective.

    Raises
    ------
    OptimizationError
        E.g. ``T`` below the minimum time: status ``"Infeasible_Problem_Detected"``.

    Examples
    --------
    >>> p = min_jerk_profile(13.2075, 10.0, 2.5, 1.5, 1.0)
    >>> round(float(p.position(10.0)), 9)
    13.2075
    """
    return MinimumJerkProblem.cached(n, verbose).solve(distance, T, v_max, a_max, j_max,
                                                       t_end=t_end)


# ==================================================================== Pareto
def pareto_front(distance: float, a_limits: Sequence[float], v_max: float = 2.5,
                 j_max: float = 1.0, *, verbose: bool = False) -> np.ndarray:
    """Minimum trip time against the comfort (acceleration) limit.

    Parameters
    ----------
    distance : float
        Travel [m].
    a_limits : sequence of float
        Acceleration limits [m/s²].
    v_max, j_max : float
        Speed [m/s] and jerk [m/s³] limits.

    Returns
    -------
    ndarray, shape (n, 3)
        Columns: ``a_max`` [m/s²], minimum trip time by IPOPT [s], closed form [s].

    Examples
    --------
    >>> front = pareto_front(13.2075, [1.0, 1.5])
    >>> bool(front[0, 1] > front[1, 1])
    True
    """
    rows = []
    for a in a_limits:
        prof = optimal_profile(distance, v_max, a, j_max, verbose=verbose)
        rows.append([float(a), prof.duration, min_time(distance, v_max, a, j_max)])
    return np.array(rows).reshape(-1, 3)
