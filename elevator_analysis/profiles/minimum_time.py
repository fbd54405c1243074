"""The rigid minimum-time trip as an IPOPT problem, built once and cached, with the IPOPT helpers
the profile optimisers share (:mod:`.optimal`, :mod:`.flexible`).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from elevator_analysis.errors import (
    OptimizationError,
    check_range,
    deferred_interrupts,
    interrupt_pending,
)
from elevator_analysis.profiles.reference import Profile

__all__ = ["MinimumTimeProblem", "ipopt_options", "solve_opti", "stop_callback",
           "set_ipopt"]


_CACHE: dict[tuple, object] = {}


def ipopt_options(verbose: bool = False, tol: float = 1e-10, max_iter: int = 500
                  ) -> tuple[dict, dict]:
    """CasADi plugin options and IPOPT options: silent unless ``verbose``."""
    plugin = {"print_time": bool(verbose), "error_on_fail": False}
    ipopt = {"print_level": 5 if verbose else 0, "sb": "yes", "tol": tol,
             "max_iter": int(max_iter)}
    return plugin, ipopt


class _StopOnInterrupt(ca.Callback):
    """IPOPT's iteration callback: ask IPOPT to stop once an interrupt is pending.

    Ctrl-C or SIGTERM during a solve is held by :func:`~elevator_analysis.errors.
    deferred_interrupts` (CasADi would swallow it); at the next iteration this callback
    returns 1, IPOPT ends with ``User_Requested_Stop`` and the interrupt is raised.
    """

    def __init__(self, nx: int, ng: int, np_: int):
        ca.Callback.__init__(self)
        self._sizes = {"x": nx, "lam_x": nx, "g": ng, "lam_g": ng, "lam_p": np_, "f": 1}
        self.construct(f"stop_on_interrupt_{nx}_{ng}_{np_}", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "stop"

    def get_sparsity_in(self, i: int):
        n = self._sizes.get(ca.nlpsol_out(i))
        return ca.Sparsity(0, 0) if n is None else ca.Sparsity.dense(n)

    def eval(self, arg):
        return [1 if interrupt_pending() else 0]


_STOPS: dict[tuple[int, int, int], _StopOnInterrupt] = {}


def stop_callback(nx: int, ng: int, np_: int) -> ca.Callback:
    """The iteration callback (``iteration_callback`` of ``nlpsol``) that stops IPOPT at the
    next iteration once an interrupt is pending, for a problem of ``nx`` variables, ``ng``
    constraints and ``np_`` parameters (kept alive here, as CasADi needs)."""
    key = (int(nx), int(ng), int(np_))
    if key not in _STOPS:
        _STOPS[key] = _StopOnInterrupt(*key)
    return _STOPS[key]


def set_ipopt(opti: ca.Opti, plugin: dict, ipopt: dict) -> None:
    """``opti.solver("ipopt", plugin, ipopt)`` with the interrupt-stopping callback."""
    plugin = dict(plugin, iteration_callback=stop_callback(opti.nx, opti.ng, opti.np))
    opti.solver("ipopt", plugin, ipopt)


def solve_opti(opti: ca.Opti, what: str) -> tuple[ca.OptiSol | None, dict]:
    """Solve ``opti``; return ``(solution, stats)`` or raise :class:`OptimizationError`.

    The error carries IPOPT's ``return_status`` (read from ``opti.stats()``, the debug stats
    after a failed solve). Ctrl-C or SIGTERM during the solve stops IPOPT at its next
    iteration (with :func:`set_ipopt`'s callback) and is raised as the interrupt it is.
    """
    t0 = time.perf_counter()
    try:
        with deferred_interrupts():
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
        set_ipopt(opti, plugin, ipopt)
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
