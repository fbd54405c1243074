r"""Numerical checks of the fixed-time Lyapunov inequalities and a worst-case search.

Lyapunov checks (:func:`lyapunov_check`)
    For each bound the inequality ``V̇ ≤ −aV^p − bV^q (− cV + ξ)`` is turned into the margin
    ``F = V̇ + aV^p + bV^q (+ cV − ξ)``, with ``V̇`` computed *symbolically from the closed
    loop* of :mod:`.closed_loop` (chain rule along its vector field, ``ca.jtimes``), and
    ``F`` is maximised by IPOPT from many seeded starting points over a box of states,
    references, parameters and disturbances. ``max F ≤ 0`` means the inequality held
    everywhere searched.

    ``"reaching"`` (Eq. 61)
        ``V1 = s²/2``, ``a = 2^{5/4}k3``, ``p = 5/4``, ``b = √2(k4 − d_max)``, ``q = 1/2``.
        Premise: ``|d| ≤ d_max`` with ``d = D̂ − D`` (observer on) or ``−D`` (off), the
        disturbance acting on ``ṡ``.
    ``"observer"`` (Eq. 37, 44)
        ``V = s_o²/2 + Θ̃²/(2ϑ)``, ``s_o = D̂ − D``, ``Θ̃ = Θ − Θ̂``, ``a = L4``,
        ``p = (ϕ2+1)/2``, ``b = L2``, ``q = (φ2+1)/2``, ``c = L3`` and the residual ``ξ(Θ̃)``.
        ``Ḋ`` is the exact derivative of the plant's lumped disturbance along the loop.
        Premise: ``|Ḋ| ≤ Θ`` (``theta_bound``).
    ``"sliding"`` (Eq. 54, on ``s = 0``)
        ``V = e²/2``, ``ė = −ρ D^{1−α0} g(e)`` (ideal sliding, ``ṡ = 0``) with the SOE
        history states in the box of reachable magnitudes, and the paper's
        ``a = k2``, ``p = (1+α2)/2``, ``b = k1``, ``q = (1+α1)/2``.
        ``"sliding-integer"`` is the integer-order reduction ``ė = −ρ g(e)`` the bound of
        Eq. 55 really rests on.

    The NLP is smooth: ``sgn → tanh(·/ε)``, ``|x| → √(x² + ε²)``; the worst point is then
    re-evaluated with ``ε → 0`` (``worst_exact``) so smoothing artefacts are visible.
    Saturation is removed (the bounds assume none).
Worst case (:func:`worst_case_search`)
    The largest tracking RMSE over the uncertainty box (payload 0 … rated, EA ±30 %,
    J ±20 %, friction ±50 %) for each controller: Latin-hypercube sampling evaluated in one
    batch of the numpy simulator (``simulate_batch``, the reference loop: sampled, saturated,
    with the exact sgn), then a seeded coordinate refinement around the worst samples. The
    numpy batch evaluator is used, not the CasADi loop, because RMSE of a sampled sliding-mode
    loop is non-smooth in the parameters (gradients are noise) and one batch of B runs costs
    about one run.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from elevator_analysis.errors import deferred_interrupts
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.verification.closed_loop import (
    PARAMETER_NAMES,
    SymbolicLoop,
    parameter_vector,
    symbolic_loop,
)

__all__ = ["CheckBox", "LyapunovCheckResult", "lyapunov_check", "lyapunov_checks",
           "CHECK_KINDS", "WorstCaseResult", "worst_case_search", "UNCERTAINTY_BOX"]

CHECK_KINDS = ("reaching", "observer", "sliding", "sliding-integer")
#: Smoothing width standing for "exact" when the worst point is re-evaluated: far below
#: every state scale, yet its square and inverse powers stay inside double range.
_EPS_EXACT = 1e-12
#: Torque limit standing for "none" [N·m] (set in the parameter vector directly; an
#: ElevatorParams would refuse it).
_NO_LIMIT = 1e30
#: Relative round-off allowance of a margin (the terms cancel to ~1e-16 of their size; the
#: SOE sums and chain-rule products lose a few digits more).
_ROUNDOFF = 1e-8
_UNCERTAIN = ("rope_axial_stiffness", "rope_retardation_time", "sheave_inertia",
              "viscous_friction", "car_total_mass", "coulomb_friction", "external_torque")


@dataclass(frozen=True)
class CheckBox:
    """The box searched by the Lyapunov checks (SI units; factors relative to nominal).

    Attributes
    ----------
    stretch, stretch_rate : float
        ``|δ_i| ≤`` [m], ``|δ̇_i| ≤`` [m/s] (rope stretch from static, both ropes).
    speed, error : float
        ``|v_s| ≤`` [m/s], ``|e| = |v_ref − v_s| ≤`` [m/s].
    accel, jerk : float
        ``|v̇_ref| ≤`` [m/s²], ``|v̈_ref| ≤`` [m/s³].
    observer_error, d_hat : float
        ``|e_o| ≤`` [m/s], ``|D̂| ≤`` [m/s²].
    history : float
        Horizon [s] for the SOE state bound ``|z_j| ≤ g_max (1 − e^{−λ_j T})/λ_j``.
    ea, inertia, friction, damping : (float, float)
        Factor ranges of ``EA``, ``J``, ``H`` and ``T_c``, and ``τ_r``.
    external_torque : float
        ``|T_ext| ≤`` [N·m].
    """

    stretch: float = 0.03
    stretch_rate: float = 0.2
    speed: float = 4.0
    error: float = 0.5
    accel: float = 1.5
    jerk: float = 1.3
    observer_error: float = 0.1
    d_hat: float = 40.0
    history: float = 10.0
    ea: tuple = (0.7, 1.3)
    inertia: tuple = (0.8, 1.2)
    friction: tuple = (0.5, 1.5)
    damping: tuple = (0.5, 2.0)
    external_torque: float = 200.0


@dataclass
class LyapunovCheckResult:
    """Outcome of one multistart Lyapunov check.

    Attributes
    ----------
    kind : str
        One of :data:`CHECK_KINDS`.
    premise_constrained : bool
        Whether the premise was imposed as a constraint of the search.
    worst : float
        Largest margin ``F`` found (smoothed problem).
    worst_exact : float
        ``F`` at the same point with the exact ``sgn``/``|·|``.
    premise_name : str
        E.g. ``"|d| <= d_max"``.
    premise_value, premise_bound : float
        Left and right side of the premise at the worst point.
    premise_holds : bool
    point : dict
        The worst point in physical terms (``s``, ``e``, payload, EA …).
    n_starts, n_solved : int
        Starting points and IPOPT runs that ended with success.
    n_run : int
        Starting points actually run (fewer than ``n_starts`` when interrupted).
    interrupted : bool
        The multistart was stopped early (``stop`` or Ctrl-C); the result is the best of
        the ``n_run`` starts that finished.
    """

    kind: str
    premise_constrained: bool
    worst: float
    worst_exact: float
    premise_name: str
    premise_value: float
    premise_bound: float
    premise_holds: bool
    point: dict
    n_starts: int
    n_solved: int
    settings: dict = field(default_factory=dict)
    n_run: int = -1
    interrupted: bool = False

    @property
    def holds(self) -> bool | None:
        """The inequality held at the worst point, exactly: ``worst_exact ≤ 1e-8 (1 + scale)``
        (``scale`` = sum of the magnitudes of the terms; round-off allowance). ``None`` when
        IPOPT converged from no start: then nothing was decided."""
        if self.n_solved == 0:
            return None
        return self.worst_exact <= _ROUNDOFF * (1.0 + self.point.get("scale_exact", 0.0))

    @property
    def holds_smoothed(self) -> bool:
        """Same for the smoothed problem IPOPT searched (``tanh`` for ``sgn``)."""
        return self.worst <= _ROUNDOFF * (1.0 + self.point.get("scale", 0.0))

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in (
            "kind", "premise_constrained", "worst", "worst_exact", "premise_name",
            "premise_value", "premise_bound", "premise_holds", "point", "n_starts",
            "n_solved", "n_run", "interrupted")} | {"holds": self.holds,
                                                   "holds_smoothed": self.holds_smoothed}


def _spow(x2, a):
    """``(x²)^a`` for a symbolic square ``x2 ≥ 0`` (smooth for ``a ≥ 1``)."""
    return x2 ** a


@functools.lru_cache(maxsize=16)
def _problem(kind: str, constrained: bool, loop_id: int):
    """Build (once) the NLP of one check; parameters: ``P`` nominal, box, and constants."""
    loop: SymbolicLoop = _LOOPS[loop_id]
    m = loop.lam.size
    nw = 12 + m + len(_UNCERTAIN)
    w = ca.SX.sym("w", nw)
    lo = ca.SX.sym("lo", nw)
    hi = ca.SX.sym("hi", nw)
    Pn = ca.SX.sym("Pn", len(PARAMETER_NAMES))
    # constants: d_max, theta_bound
    cst = ca.SX.sym("c", 2)
    v = lo + (hi - lo) * (w + 1) / 2
    xc, d1, d2, vs, dd1, dd2, e, a_ref, j_ref, e_o, d_hat, th_hat = (v[i] for i in range(12))
    z = v[12:12 + m]
    unc = v[12 + m:]
    P = ca.SX(Pn)
    for i, name in enumerate(_UNCERTAIN):
        P[PARAMETER_NAMES.index(name)] = unc[i]
    R = Pn[PARAMETER_NAMES.index("sheave_radius")]
    x = ca.vertcat(xc + d2 - d1, vs - dd1, xc, vs - dd2, (xc + d2) / R, vs / R,
                   e_o + vs, d_hat, th_hat, z)
    r = ca.vertcat(vs + e, a_ref)
    rdot = ca.vertcat(a_ref, j_ref)

    def ev(expr):
        return ca.substitute([expr], [loop.x, loop.P, loop.r], [x, P, r])[0]

    def ddt(expr):
        """Total time derivative along the continuous closed loop."""
        xdot = loop.expr["xdot"]
        d = ca.jtimes(expr, loop.x, xdot) + ca.jtimes(expr, loop.r, ca.vertcat(r[1], 0))
        d = ca.substitute([d], [loop.x, loop.P, loop.r], [x, P, r])[0]
        # the reference's own derivative: v̇_ref = a_ref (in r[1]), v̈_ref = j_ref
        return d + ca.substitute([ca.jacobian(expr, loop.r[1])], [loop.x, loop.P, loop.r],
                                 [x, P, r])[0] * (rdot[1])

    g = []
    lbg, ubg = [], []
    p = {n: P[i] for i, n in enumerate(PARAMETER_NAMES)}
    eps = p["eps_sign"]
    if kind == "reaching":
        s = ev(loop.expr["s"])
        sdot = ddt(loop.expr["s"])
        V = s * s / 2
        a = 2 ** 1.25 * p["k3"]
        b = math.sqrt(2) * (p["k4"] - cst[0])
        # smooth √V at V = 0 for IPOPT, minus its offset b·ε/√2 so the smoothed margin is
        # not positive by construction at s = 0
        F = (s * sdot + a * _spow(V, 1.25)
             + b * (ca.sqrt(V + eps * eps / 2) - eps / math.sqrt(2)))
        scale = ca.fabs(s * sdot) + a * _spow(V, 1.25) + ca.fabs(b) * ca.sqrt(V)
        prem = ev(p["use_observer"] * loop.expr["d_hat"] - loop.expr["D"])
        bound = cst[0]
    elif kind == "observer":
        so = ev(loop.expr["s_obs"])
        sodot = ddt(loop.expr["s_obs"])
        Theta = cst[1]
        vt = p["vartheta"]
        tt = Theta - th_hat
        th_dot = vt * ca.sqrt(so * so + eps * eps)
        V = so * so / 2 + tt * tt / (2 * vt)
        Vdot = so * sodot - tt * th_dot / vt
        ph, vp = p["phi2"], p["varphi2"]
        # L constants (symbolic version of bounds.observer_constants)
        L1 = ca.fmin(2 ** ((ph + 1) / 2) * p["beta2"], 1)
        L2 = ca.fmin(2 ** ((vp + 1) / 2) * p["gamma2"], 1)
        L3 = ca.fmin(2 * p["lin2"], 1)
        L4 = L1 * 2 ** ((1 - ph) / 2)
        W = tt * tt / (2 * vt)
        xi = W ** ((ph + 1) / 2) + (W + 1e-30) ** ((vp + 1) / 2) + W
        F = Vdot + L4 * V ** ((ph + 1) / 2) + L2 * (V + 1e-30) ** ((vp + 1) / 2) + L3 * V - xi
        scale = ca.fabs(Vdot) + F - Vdot + 2 * xi
        prem = ddt(loop.expr["D"])
        bound = Theta
    elif kind in ("sliding", "sliding-integer"):
        ee = ev(loop.expr["e"])
        V = ee * ee / 2
        if kind == "sliding":
            edot = -p["rho"] * ev(loop.expr["ydot"])
            g.append(ev(loop.expr["s"]))           # on the surface
            lbg.append(0.0)
            ubg.append(0.0)
        else:
            edot = -p["rho"] * ev(loop.expr["g"])
        F = (ee * edot + p["k1"] * (V + 1e-30) ** ((1 + p["alpha1"]) / 2)
             + p["k2"] * V ** ((1 + p["alpha2"]) / 2))
        scale = ca.fabs(ee * edot) + F - ee * edot
        prem = ca.SX(0.0)
        bound = ca.SX(0.0)
    else:
        raise ValueError(f"kind must be one of {CHECK_KINDS}, got {kind!r}")
    if constrained and kind in ("reaching", "observer"):
        g.append(prem - bound)
        g.append(prem + bound)
        lbg += [-math.inf, 0.0]
        ubg += [0.0, math.inf]
    pvec = ca.vertcat(lo, hi, Pn, cst)
    nlp = {"x": w, "p": pvec, "f": -F, "g": ca.vertcat(*g) if g else ca.SX(0, 1)}
    from elevator_analysis.profiles.minimum_time import stop_callback

    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": 300,
            "ipopt.tol": 1e-8, "ipopt.sb": "yes",
            # Ctrl-C or SIGTERM stops IPOPT at its next iteration (see lyapunov_check)
            "iteration_callback": stop_callback(w.numel(), nlp["g"].numel(), pvec.numel())}
    solver = ca.nlpsol("check_" + kind.replace("-", "_"), "ipopt", nlp, opts)
    info = ca.Function("info", [w, pvec], [F, prem, bound, ev(loop.expr["s"]),
                                           ev(loop.expr["e"]), scale])
    return solver, info, nw, (lbg, ubg)


_LOOPS: dict[int, SymbolicLoop] = {}


def _box(loop: SymbolicLoop, P: np.ndarray, box: CheckBox, params: ElevatorParams):
    m = loop.lam.size
    pn = dict(zip(PARAMETER_NAMES, P, strict=True))
    e_max = box.error
    g_max = pn["k1"] * e_max ** pn["alpha1"] + pn["k2"] * e_max ** pn["alpha2"]
    lam = loop.lam
    zmax = np.where(lam > 0, g_max * -np.expm1(-lam * box.history) / np.maximum(lam, 1e-300),
                    g_max * box.history)
    Theta = 1.0
    lo = [0.0, -box.stretch, -box.stretch, -box.speed, -box.stretch_rate, -box.stretch_rate,
          -e_max, -box.accel, -box.jerk, -box.observer_error, -box.d_hat, 0.0]
    hi = [params.travel, box.stretch, box.stretch, box.speed, box.stretch_rate,
          box.stretch_rate, e_max, box.accel, box.jerk, box.observer_error, box.d_hat, Theta]
    lo += list(-zmax)
    hi += list(zmax)
    unc_lo = [pn["rope_axial_stiffness"] * box.ea[0], pn["rope_retardation_time"] * box.damping[0],
              pn["sheave_inertia"] * box.inertia[0], pn["viscous_friction"] * box.friction[0],
              params.car_mass, pn["coulomb_friction"] * box.friction[0], -box.external_torque]
    unc_hi = [pn["rope_axial_stiffness"] * box.ea[1], pn["rope_retardation_time"] * box.damping[1],
              pn["sheave_inertia"] * box.inertia[1], pn["viscous_friction"] * box.friction[1],
              params.car_mass + params.rated_load, pn["coulomb_friction"] * box.friction[1],
              box.external_torque]
    assert len(lo) == 12 + m
    return np.array(lo + unc_lo), np.array(hi + unc_hi)


def lyapunov_check(kind: str, controller_gains, observer_gains=None, *, d_max: float,
                   theta_bound: float = 100.0, use_observer: bool = True,
                   constrained: bool = True, params: ElevatorParams | None = None,
                   box: CheckBox | None = None, n_starts: int = 16, seed: int = 0,
                   eps: float = 1e-4, stop=None) -> LyapunovCheckResult:
    """Maximise one Lyapunov margin by multistart IPOPT (module docstring).

    Parameters
    ----------
    kind : str
        ``"reaching"``, ``"observer"``, ``"sliding"`` or ``"sliding-integer"``.
    controller_gains : FOSMCGains or mapping
        As for :func:`.closed_loop.parameter_vector`.
    observer_gains : ObserverGains or mapping, optional
        As for :func:`.closed_loop.parameter_vector`.
    d_max : float
        Disturbance bound of the reaching inequality [m/s²] (< ``k4``).
    theta_bound : float
        ``Θ``, the assumed bound of ``|Ḋ|`` [m/s³] (observer check; ``Θ̂`` is searched in
        ``[0, 2Θ]``).
    use_observer : bool
        FOSMC with (``d = D̂ − D``) or without (``d = −D``) the observer.
    constrained : bool
        Impose the premise as a constraint (True) or search the whole box and report
        whether the premise holds at the worst point (False).
    params : ElevatorParams, optional
        Nominal elevator (the controller's design model; the box is around it).
    box : CheckBox, optional
        The box of states searched (by default :class:`CheckBox` around ``params``).
    n_starts : int
        Seeded uniform starting points in the box.
    seed : int
        Seed of the starting points.
    eps : float
        Smoothing width of ``sgn`` and ``|·|`` in the NLP.
    stop : callable, optional
        ``stop() -> bool``, asked before each start: True ends the multistart there and
        returns the best of the starts that finished (``interrupted``). A Ctrl-C
        (KeyboardInterrupt) or a SIGTERM the command line raises as
        :class:`~elevator_analysis.errors.Terminated` during a start does the same, stopping
        IPOPT at its next iteration.

    Returns
    -------
    LyapunovCheckResult

    Raises
    ------
    KeyboardInterrupt
        Interrupted before any start finished (``Terminated`` for SIGTERM).

    Examples
    --------
    >>> g = dict(k1=2.0, k2=1.0, k3=5.0, k4=2.0, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1.0)
    >>> res = lyapunov_check("sliding-integer", g, d_max=0.0, n_starts=3)
    >>> res.worst_exact <= 0
    True
    """
    if kind not in CHECK_KINDS:
        raise ValueError(f"kind must be one of {', '.join(CHECK_KINDS)}, got {kind!r}")
    params = params or ElevatorParams()
    box = box or CheckBox()
    loop = symbolic_loop()
    _LOOPS[id(loop)] = loop
    solver, info, nw, (lbg, ubg) = _problem(kind, bool(constrained), id(loop))
    P = parameter_vector(params, controller_gains, observer_gains, design=params,
                         use_observer=use_observer, eps_sign=eps, eps_sig=eps)
    P[PARAMETER_NAMES.index("torque_limit")] = _NO_LIMIT     # the bounds assume no saturation
    lo, hi = _box(loop, P, box, params)
    lo[11], hi[11] = 0.0, 2.0 * theta_bound
    pv = np.concatenate([lo, hi, P, [d_max, theta_bound]])
    P_exact = P.copy()
    P_exact[PARAMETER_NAMES.index("eps_sign")] = _EPS_EXACT
    P_exact[PARAMETER_NAMES.index("eps_sig")] = _EPS_EXACT
    pv_exact = np.concatenate([lo, hi, P_exact, [d_max, theta_bound]])
    rng = np.random.default_rng(seed)
    best = None
    n_solved = n_run = 0
    interrupted = False
    signal_exc: KeyboardInterrupt = KeyboardInterrupt()
    for _ in range(int(n_starts)):
        if stop is not None and stop():
            interrupted = True
            break
        w0 = rng.uniform(-1, 1, nw)
        try:
            # an interrupt inside IPOPT is held (CasADi would swallow it), stops IPOPT at
            # its next iteration and is raised here
            with deferred_interrupts():
                sol = solver(x0=w0, p=pv, lbx=-1, ubx=1, lbg=lbg, ubg=ubg)
        except KeyboardInterrupt as exc:
            interrupted, signal_exc = True, exc
            break
        except RuntimeError:
            if stop is not None and stop():
                interrupted = True
                break
            n_run += 1
            continue
        n_run += 1
        stats = solver.stats()
        if stats.get("success"):
            n_solved += 1
        wopt = np.array(sol["x"]).ravel()
        if lbg:
            gv = np.array(sol["g"]).ravel()
            viol = np.max(np.maximum(np.array(lbg) - gv, gv - np.array(ubg)))
            if viol > 1e-6:
                continue
        val = -float(sol["f"])
        if math.isfinite(val) and (best is None or val > best[0]):
            best = (val, wopt)
    if best is None and interrupted:
        # the same kind of interrupt (Ctrl-C or SIGTERM's Terminated)
        raise type(signal_exc)(f"{kind} check interrupted before any start finished")
    if best is None:
        from elevator_analysis.errors import OptimizationError
        raise OptimizationError(f"no feasible IPOPT solution in {n_starts} starts for the "
                                f"{kind} check", solver.stats().get("return_status"))
    val, wopt = best
    F_sm, prem, bnd, s_val, e_val, scale = (float(v) for v in info(wopt, pv))
    F_ex, prem_ex, _, _, _, scale_ex = (float(v) for v in info(wopt, pv_exact))
    phys = lo + (hi - lo) * (wopt + 1) / 2
    m = loop.lam.size
    unc = dict(zip(_UNCERTAIN, phys[12 + m:].tolist(), strict=True))
    point = {"s": s_val, "e": e_val, "d_hat": float(phys[10]), "theta_hat": float(phys[11]),
             "payload": unc["car_total_mass"] - params.car_mass} | unc
    names = {"reaching": "|d| <= d_max", "observer": "|dD/dt| <= Theta"}
    pname = names.get(kind, "s = 0" if kind == "sliding" else "none")
    # IPOPT meets the premise constraint to its tolerance (~1e-8): allow 1e-6 relative
    holds = abs(prem) <= bnd * (1 + 1e-6) + 1e-9 if kind in names else True
    point["premise_value_exact"] = abs(prem_ex)
    point["premise_holds_exact"] = bool(abs(prem_ex) <= bnd * (1 + 1e-6) + 1e-9
                                        if kind in names else True)
    point["scale"] = scale
    point["scale_exact"] = scale_ex
    return LyapunovCheckResult(kind, bool(constrained), F_sm, F_ex, pname, abs(prem), bnd,
                               bool(holds), point, int(n_starts), n_solved,
                               {"d_max": d_max, "theta_bound": theta_bound, "eps": eps,
                                "seed": seed, "use_observer": use_observer},
                               n_run, interrupted)


def lyapunov_checks(controller_gains, observer_gains=None, *, d_max: float,
                    theta_bound: float = 100.0, n_starts: int = 16, seed: int = 0,
                    params: ElevatorParams | None = None) -> list[LyapunovCheckResult]:
    """All checks: each kind with the premise imposed, and reaching/observer over the whole
    box (premise reported at the worst point).

    Parameters
    ----------
    controller_gains : FOSMCGains or mapping
        As for :func:`lyapunov_check`.
    observer_gains : ObserverGains or mapping, optional
        As for :func:`lyapunov_check`.
    d_max : float
        Disturbance bound of the reaching inequality [m/s²].
    theta_bound : float
        ``Θ``, the assumed bound of ``|Ḋ|`` [m/s³].
    n_starts : int
        Seeded starting points of each check.
    seed : int
        Seed of the starting points.
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).

    Returns
    -------
    list of LyapunovCheckResult
        One per check, in :data:`CHECK_KINDS` order (reaching and observer twice: with the
        premise imposed, then over the whole box).

    Examples
    --------
    >>> g = dict(k1=2.0, k2=1.0, k3=5.0, k4=2.0, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1.0)
    >>> [r.kind for r in lyapunov_checks(g, d_max=0.5, n_starts=2)]
    ['reaching', 'reaching', 'observer', 'observer', 'sliding', 'sliding-integer']
    """
    out = []
    for kind in CHECK_KINDS:
        out.append(lyapunov_check(kind, controller_gains, observer_gains, d_max=d_max,
                                  theta_bound=theta_bound, n_starts=n_starts, seed=seed,
                                  params=params))
        if kind in ("reaching", "observer"):
            out.append(lyapunov_check(kind, controller_gains, observer_gains, d_max=d_max,
                                      theta_bound=theta_bound, n_starts=n_starts, seed=seed,
                                      params=params, constrained=False))
    return out


# ------------------------------------------------------------------------ worst case
UNCERTAINTY_BOX = {"payload": (0.0, 1.0), "rope_axial_stiffness": (0.7, 1.3),
                   "sheave_inertia": (0.8, 1.2), "friction": (0.5, 1.5)}
"""Worst-case box: payload as a fraction of the rated load, the others as factors of the
nominal value (``friction`` scales both ``H`` and ``T_c``)."""


@dataclass
class WorstCaseResult:
    """Worst tracking RMSE of one controller over :data:`UNCERTAINTY_BOX`.

    Attributes
    ----------
    controller : str
    rmse : float
        Worst rim-speed RMSE found [m/s].
    parameters : dict
        Payload [kg] and the factors at the worst point.
    nominal_rmse : float
        RMSE at the nominal point [m/s].
    n_evaluations : int
    """

    controller: str
    rmse: float
    parameters: dict
    nominal_rmse: float
    n_evaluations: int
    samples: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 5)))

    def to_dict(self) -> dict:
        return {"controller": self.controller, "rmse": self.rmse,
                "parameters": dict(self.parameters), "nominal_rmse": self.nominal_rmse,
                "n_evaluations": self.n_evaluations}


def _box_params(base: ElevatorParams, u: np.ndarray) -> ElevatorParams:
    """Elevator at normalised box coordinates ``u ∈ [0, 1]^4`` (payload, EA, J, friction)."""
    import dataclasses

    lo = np.array([UNCERTAINTY_BOX[k][0] for k in UNCERTAINTY_BOX])
    hi = np.array([UNCERTAINTY_BOX[k][1] for k in UNCERTAINTY_BOX])
    f = lo + (hi - lo) * np.clip(u, 0.0, 1.0)
    return dataclasses.replace(
        base, payload=float(f[0] * base.rated_load),
        rope_axial_stiffness=base.rope_axial_stiffness * f[1],
        sheave_inertia=base.sheave_inertia * f[2],
        viscous_friction=base.viscous_friction * f[3],
        coulomb_friction=base.coulomb_friction * f[3])


def _latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    cols = [(rng.permutation(n) + rng.uniform(size=n)) / n for _ in range(d)]
    return np.column_stack(cols)


def worst_case_search(names=("fosmc-obs", "fosmc", "pismc"), *, n_samples: int = 16,
                      refine_rounds: int = 1, profile: str = "fast", h: float = 1e-3,
                      duration: float = 9.0, seed: int = 0,
                      params: ElevatorParams | None = None) -> dict[str, WorstCaseResult]:
    """Largest rim-speed RMSE of each controller over :data:`UNCERTAINTY_BOX`.

    Latin-hypercube samples (seeded) plus the nominal point are simulated for all
    controllers in **one** batch (``simulate_batch`` with a ``ControllerGroup``); each
    refinement round then tries ``±step`` along every coordinate around each controller's
    worst point (one more batch) and halves the step. The controllers keep the gains designed
    on the nominal elevator; only the true plant varies.

    Parameters
    ----------
    names : sequence of str
        Controllers.
    n_samples : int
        Latin-hypercube samples.
    refine_rounds : int
        Coordinate-refinement rounds (each one batch of ``8 × len(names)`` runs).
    profile : str
        Reference profile of the runs (``"fast"``: the paper's harder one).
    h, duration : float
        Sample period and horizon [s].
    seed : int
        Seed of the Latin hypercube.
    params : ElevatorParams, optional
        Nominal elevator.

    Returns
    -------
    dict of WorstCaseResult

    Examples
    --------
    >>> out = worst_case_search(("pismc",), n_samples=2, refine_rounds=0, duration=1.0)
    >>> out["pismc"].rmse >= out["pismc"].nominal_rmse
    True
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import Case
    from elevator_analysis.simulation.simulator import ControllerGroup, simulate_batch

    base = params or ElevatorParams()
    rng = np.random.default_rng(seed)
    d = len(UNCERTAINTY_BOX)
    nominal = np.array([base.payload / base.rated_load, 0.5, 0.5, 0.5])
    pts = np.vstack([nominal, _latin_hypercube(int(n_samples), d, rng)])

    def evaluate(points_per_name: dict) -> dict:
        parts, cases, owners = [], [], []
        for name, P in points_per_name.items():
            parts.append((controller(name, design=base), len(P)))
            for u in P:
                bp = _box_params(base, u)
                cases.append(Case(f"{name} wc", payload=bp.payload, profile=profile, h=h,
                                  duration=duration, params=bp))
                owners.append(name)
        res = simulate_batch(cases, ControllerGroup(parts), on_divergence="mark", ride=False)
        rm = np.array([r.metrics["rmse"] for r in res], dtype=float)
        rm[~np.isfinite(rm)] = np.inf            # a diverged run is the worst case
        out, i = {}, 0
        for name, P in points_per_name.items():
            out[name] = rm[i:i + len(P)]
            i += len(P)
        return out

    first = evaluate({n: pts for n in names})
    samples = {n: np.column_stack([pts, first[n]]) for n in names}
    best = {n: (pts[int(np.argmax(first[n]))], float(np.max(first[n]))) for n in names}
    step = 0.25
    for _ in range(int(refine_rounds)):
        trial = {}
        for n in names:
            u0 = best[n][0]
            cand = []
            for j in range(d):
                for sgn in (-1.0, 1.0):
                    u = u0.copy()
                    u[j] = np.clip(u[j] + sgn * step, 0.0, 1.0)
                    cand.append(u)
            trial[n] = np.array(cand)
        vals = evaluate(trial)
        for n in names:
            samples[n] = np.vstack([samples[n], np.column_stack([trial[n], vals[n]])])
            k = int(np.argmax(vals[n]))
            if vals[n][k] > best[n][1]:
                best[n] = (trial[n][k], float(vals[n][k]))
        step /= 2
    out = {}
    for n in names:
        u, val = best[n]
        bp = _box_params(base, u)
        out[n] = WorstCaseResult(n, val, {
            "payload": bp.payload,
            "rope_axial_stiffness_factor": bp.rope_axial_stiffness / base.rope_axial_stiffness,
            "sheave_inertia_factor": bp.sheave_inertia / base.sheave_inertia,
            "friction_factor": bp.viscous_friction / base.viscous_friction},
            float(first[n][0]), int(samples[n].shape[0]), samples[n])
    return out
