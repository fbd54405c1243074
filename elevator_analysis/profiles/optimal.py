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
>>> from elevator_analysis.profiles.optimal import optimal_profile
>>> from elevator_analysis.profiles.reference import min_time
>>> prof = optimal_profile(13.2075, v_max=2.5, a_max=1.2, j_max=1.0)
>>> abs(prof.duration / min_time(13.2075, 2.5, 1.2, 1.0) - 1) < 1e-6
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import casadi as ca
import numpy as np

from elevator_analysis.errors import check_range
from elevator_analysis.profiles.minimum_time import (  # noqa: F401 - shared with flexible
    _CACHE,
    MinimumTimeProblem,
    _check,
    _propagate,
    ipopt_options,
    set_ipopt,
    solve_opti,
)
from elevator_analysis.profiles.reference import Profile, min_time

__all__ = [
    "MinimumTimeProblem",
    "MinimumJerkProblem",
    "optimal_profile",
    "min_jerk_profile",
    "pareto_front",
    "ipopt_options",
    "solve_opti",
]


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
        docs: theory/profiles).
    j_max : float
        Jerk limit [m/s³], in [1e-3, 500] (see
        :data:`elevator_analysis.profiles.reference.LIMIT_RANGES`).
    t_end : float, optional
        End of the run [s], at least the trip's duration (a rest segment is appended).
    verbose : bool
        Print IPOPT's log.
    flexible : bool
        Optimise for the car on its elastic rope instead (see
        :func:`elevator_analysis.profiles.flexible.optimal_flexible_profile`, which also
        takes ``params`` and ``**flexible_options``); its results are copied into ``info``.
    params : ElevatorParams, optional
        With ``flexible=True``: the elevator (nominal by default).
    **flexible_options
        With ``flexible=True``: keyword arguments of
        :func:`~elevator_analysis.profiles.flexible.optimal_flexible_profile` (``a_car_max``,
        ``residual_tol``, ``car_start``, ``vibration_weight``, ``n``, ``passes``).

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
        from elevator_analysis.profiles.flexible import optimal_flexible_profile

        res = optimal_flexible_profile(distance, v_max, a_max, j_max, params=params,
                                       t_end=t_end, verbose=verbose, **flexible_options)
        return replace(res.profile, info=dict(res.profile.info, **res.to_dict()))
    if params is not None or flexible_options:
        raise ValueError("params and flexible options need flexible=True")
    from elevator_analysis.profiles.reference import _check_limits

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
        set_ipopt(opti, *ipopt_options(verbose, tol=1e-9))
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
        (:func:`elevator_analysis.profiles.reference.min_time`; on the ``n``-interval grid the
        feasible
        time is slightly longer).
    v_max, a_max, j_max : float
        Limits [m/s], [m/s²], [m/s³].
    n : int
        Number of constant-jerk intervals.
    t_end : float, optional
        End of the run [s], as for :func:`optimal_profile`.
    verbose : bool
        Print IPOPT's log.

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
    verbose : bool
        Print IPOPT's log.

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
