r"""The fixed-time experiment: convergence time against the initial error, set against the bounds.

Ideal loop (the bounds' own setting)
    The nominal rim-speed model ``v̇ = −(H/J) v + (R/J) u + D`` (spec §4) with a constant
    ``D``, integrated exactly over each sample (ZOH), driven by the library's own control
    laws (:func:`elevator_analysis.controllers.factory.controller`, one code path) at a small ``h``
    and **without saturation**. The drive limit cannot be lifted inside
    :class:`~elevator_analysis.model.params.ElevatorParams` (``torque_limit ≤ 1e6`` N·m), so the
    ideal design is the exactly equivalent copy with ``J`` and ``H`` divided by 1000: the laws
    and the model only see ``a = H/J`` (unchanged) and ``b = R/J`` (×1000), and ``u b`` — the
    acceleration the loop applies — is the same, while the limit is effectively ×1000.
    Initial errors ``e(0) = v_ref − v(0)`` span decades; the *reaching time* is when ``|s|``
    enters ``band`` for good, the *settling time* when ``|e|`` does.
Deciding every point
    A point has settled once it has stayed in its band for ``max(MIN_DWELL,
    DWELL_FRACTION · t)``. :func:`fixed_time_experiment` runs until every point has settled,
    and for at least the bound it checks (``T1 + T``) when one has not: a point is NaN
    (JSON ``null``) only if it did not settle within a horizon as long as the bound, and it
    then counts as a violation. The growth exponent ``p`` of ``time ≈ c · e0^p`` over the
    top two decades (:func:`growth_exponent`) tells fixed-time behaviour (``p → 0``) from
    growth.
What holds (spec §8)
    Reaching the surface is an integer-order law, fixed-time under ``k4 > d_max`` (Eq. 62).
    On ``s = 0`` the error obeys ``e = −ρ I^{α0} g(e)``, and for ``α0 < 1`` it cannot
    vanish in finite time (Shen & Lam, Automatica 50 (2014) 547–551; Muñoz-Vázquez,
    Martínez-Fuentes and Fernández-Anaya, Fractal Fract. 7 (2023) 320): Eq. 55 does not
    apply, and the tracking error converges only practically, into a band. The
    integer-order reduction ``α0 → 1`` (``"integer-order"``) has the fixed-time sliding
    phase. :func:`convergence_claims` states what the results show, sentence by sentence.
Contrast laws (:data:`DEFAULT_LAWS`; the experiment runs the first two by default)
    ``"finite-time"``: the same FOSMC without its fixed-time terms (``k2, k3 → 1e-9``): the
    reaching time grows like ``s0/k4`` and the sliding time like ``e0^{1−α1}``.
    ``"integer-order"``: the same gains with ``α0 = 0.999`` (the surface the proof of Eq. 55
    reduces to). ``"pismc"``: the linear PI surface with a boundary layer ``φ = 0.05`` m/s
    (``sgn → sat(s/φ)``; without it its large ``K`` chatters over a band ``≈ K h`` wider
    than the convergence band): a linear law whose time grows like ``ln(e0/band)/k_i``.
Observer
    FASMO alone on the nominal model with ``D = d0`` constant and ``D̂(0) = 0`` (so the
    initial estimation error is ``d0``), against a linear observer (``β2, γ2, ϑ → 1e-9``).
Physical plant
    :func:`elevator_analysis.simulation.simulator.simulate_batch` — sampled at 1 ms, saturated at
    the
    drive limit, rope-elastic, brake release at rest — with a speed step ``v_ref = e0`` as
    the initial error. Saturation makes the time grow with ``e0`` again (the torque, hence
    the acceleration, is bounded) and the sampled loop only reaches an ``h``-dependent band.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.verification.bounds import (
    SettlingBounds,
    design_disturbance,
    settling_bounds,
)

__all__ = ["ideal_design", "settle_time", "growth_exponent", "ConvergenceCurve",
           "FixedTimeResult", "observer_residual", "MIN_DWELL", "DWELL_FRACTION",
           "ideal_convergence", "observer_convergence", "physical_convergence",
           "fixed_time_experiment", "StepProfile", "DEFAULT_LAWS", "convergence_claims",
           "FLAT_EXPONENT", "MAX_POINTS"]

#: Laws of the ideal-loop experiment: label → (controller name, gain overrides).
DEFAULT_LAWS = {
    "fosmc-obs": ("fosmc-obs", {}),
    "integer-order": ("fosmc-obs", {"surface_order": 0.999}),
    "finite-time": ("fosmc-obs", {"high_power_gain": 1e-9, "reaching_gain": 1e-9}),
    "pismc": ("pismc", {"boundary_layer": 0.05}),
}


def ideal_design(params: ElevatorParams | None = None) -> ElevatorParams:
    """The unsaturated equivalent of ``params`` for the ideal loop (module docstring).

    Examples
    --------
    >>> p = ideal_design()
    >>> round(p.viscous_friction / p.sheave_inertia, 6), round(p.control_gain, 3)
    (0.32, 10.4)
    """
    p = params or ElevatorParams()
    return dataclasses.replace(p, sheave_inertia=p.sheave_inertia / 1000,
                               viscous_friction=p.viscous_friction / 1000,
                               torque_limit=1e6)


def settle_time(t: np.ndarray, x: np.ndarray, band: float,
                min_dwell: float | None = None) -> np.ndarray:
    """Time [s] after which ``|x| ≤ band`` for good (NaN if it does not stay long enough).

    Parameters
    ----------
    t : ndarray (N,)
        Sample times [s].
    x : ndarray (N,) or (N, B)
        Signal.
    band : float
        Band half-width (units of ``x``).
    min_dwell : float, optional
        The signal must stay inside for at least this long [s] before the end of the run,
        or its settling time is NaN: a run that is inside only for its last few samples has
        not shown that it settled. Default 10 % of the run.

    Returns
    -------
    ndarray (B,) or float
        ``t`` of the first sample of the last entry into the band.

    Examples
    --------
    >>> t = np.arange(6.0)
    >>> settle_time(t, np.array([3.0, 2.0, 0.5, 2.0, 0.1, 0.1]), 1.0)
    4.0
    >>> settle_time(t, np.array([3.0, 2.0, 0.5, 2.0, 2.0, 0.1]), 1.0)  # inside at the end only
    nan
    """
    t = np.asarray(t, dtype=float)
    dwell = 0.1 * (t[-1] - t[0]) if min_dwell is None else float(min_dwell)
    x2 = np.abs(np.asarray(x, dtype=float))
    one = x2.ndim == 1
    x2 = x2.reshape(x2.shape[0], -1)
    out = np.empty(x2.shape[1])
    for j in range(x2.shape[1]):
        outside = np.flatnonzero(~(x2[:, j] <= band))
        if outside.size == 0:
            out[j] = t[0]
        elif outside[-1] == x2.shape[0] - 1:
            out[j] = math.nan
        else:
            out[j] = t[outside[-1] + 1]
        if t[-1] - out[j] < dwell:
            out[j] = math.nan
    return float(out[0]) if one else out


def growth_exponent(initial_errors, times, decades: float = 2.0) -> float:
    """Least-squares exponent ``p`` of ``time ≈ c · e0^p`` over the top ``decades``.

    A fixed-time property shows ``p → 0`` (the time levels off as ``e0`` grows); a finite-
    time or asymptotic law gives ``p > 0``.

    Parameters
    ----------
    initial_errors : array_like (B,)
        ``e0`` [m/s], > 0.
    times : array_like (B,)
        Convergence times [s]; NaN (not settled) or non-positive entries are left out.
    decades : float
        The fit uses the points with ``e0 ≥ max(e0) / 10^decades``, > 0.

    Returns
    -------
    float
        ``p`` [-], the slope of ``log t`` against ``log e0``; NaN with fewer than two
        usable points (or if a point of the range did not settle: a fit over the points
        that settled would hide the ones that did not).

    Examples
    --------
    >>> round(growth_exponent([1.0, 10.0, 100.0], [1.0, 2.0, 4.0]), 4)   # 2 = 10^0.30103
    0.301
    >>> growth_exponent([1.0, 10.0, 100.0], [1.0, 1.0, 1.0])
    0.0
    """
    e0 = np.asarray(initial_errors, dtype=float)
    t = np.asarray(times, dtype=float)
    if not decades > 0:
        raise ValueError(f"decades must be > 0, got {decades!r}")
    sel = e0 >= e0.max() / 10.0 ** decades * (1 - 1e-12)
    if np.any(~np.isfinite(t[sel])):
        return math.nan
    sel &= t > 0
    if sel.sum() < 2:
        return math.nan
    x, y = np.log(e0[sel]), np.log(t[sel])
    x = x - x.mean()
    return float(np.dot(x, y - y.mean()) / np.dot(x, x)) + 0.0


@dataclass
class ConvergenceCurve:
    """Convergence times of one law over the initial errors.

    Attributes
    ----------
    label : str
    initial_errors : ndarray (B,)
        ``e(0)`` [m/s] (observer: ``D̂(0) − D`` [m/s²]).
    settling_time : ndarray (B,)
        Time to ``|e| ≤ band`` for good [s] (NaN: not within the horizon).
    reaching_time : ndarray (B,)
        Time to ``|s| ≤ band`` for good [s] (NaN where undefined).
    final_error : ndarray (B,)
        ``max |e|`` over the last 10 % of the horizon (the sampled band) [m/s].
    horizon : float
        Length of the run [s] (NaN if not recorded).
    """

    label: str
    initial_errors: np.ndarray
    settling_time: np.ndarray
    reaching_time: np.ndarray
    final_error: np.ndarray
    horizon: float = math.nan

    def points(self) -> list[dict]:
        return [{"initial_error": float(e), "settling_time": float(ts),
                 "reaching_time": float(tr), "final_error": float(fe)}
                for e, ts, tr, fe in zip(self.initial_errors, self.settling_time,
                                         self.reaching_time, self.final_error, strict=True)]

    def growth_exponent(self, attr: str = "settling_time", decades: float = 2.0) -> float:
        """Exponent ``p`` of ``time ≈ c · e0^p`` fitted over the top ``decades`` of the
        initial errors (see :func:`growth_exponent`)."""
        return growth_exponent(self.initial_errors, getattr(self, attr), decades)

    @property
    def spread(self) -> float:
        """``max/min`` of the settling times (1 for a perfectly fixed time)."""
        ts = self.settling_time[np.isfinite(self.settling_time) & (self.settling_time > 0)]
        return float(ts.max() / ts.min()) if ts.size else math.nan


#: The settling rule of the ideal-loop experiment: a signal has *settled* at ``t_s`` when it
#: stays inside its band from ``t_s`` on and has been seen inside for at least
#: ``max(MIN_DWELL, DWELL_FRACTION · t_s)`` before the run ends (a fixed dwell alone would
#: accept a slow tail that has only just dipped in; the fraction scales it with ``t_s``).
MIN_DWELL = 0.2
DWELL_FRACTION = 0.5


def _dwell(ts: np.ndarray) -> np.ndarray:
    return np.maximum(MIN_DWELL, DWELL_FRACTION * ts)


def _nominal_loop(controllers: dict, e0: np.ndarray, *, h: float, horizon: float,
                  design: ElevatorParams, disturbance: float, band: float,
                  repeat: dict | None = None, until_settled: bool = True):
    """Run each controller on the nominal model from ``v(0) = −e0``, ``v_ref = 0``
    (``repeat[key]`` copies of ``e0`` for a batched controller), for ``horizon`` s or until
    every ``|e|`` and ``|s|`` has settled into ``band`` (:data:`MIN_DWELL`, checked every
    0.1 s). Returns the times, the logs and, per key, the index after the last sample
    outside the band of ``e`` and of ``s`` (0: never outside)."""
    a = design.viscous_friction / design.sheave_inertia
    b = design.control_gain
    decay = math.exp(-a * h)
    hold = -math.expm1(-a * h) / a if a > 0 else h
    N = int(round(horizon / h)) + 1
    check = max(1, int(round(0.1 / h)))
    state = {}
    for label, c in controllers.items():
        x0 = np.tile(e0.astype(float), (repeat or {}).get(label, 1))
        c.reset(x0.size, h)
        state[label] = (c, -x0, np.empty((N, x0.size)), np.empty((N, x0.size)),
                        np.zeros(x0.size), np.zeros(x0.size, dtype=np.int64),
                        np.zeros(x0.size, dtype=np.int64))
    n_run = N
    for k in range(N):
        t = k * h
        for c, v, S, E, zero, last_e, last_s in state.values():
            u = c.step(t, zero, zero, v)
            S[k] = c.last["s"]
            E[k] = -v
            last_e[~(np.abs(E[k]) <= band)] = k + 1
            last_s[~(np.abs(S[k]) <= band)] = k + 1
            v *= decay
            v += hold * (b * u + disturbance)
        if until_settled and k % check == 0 and k > 0:
            done = True
            for *_, last_e, last_s in state.values():
                for last in (last_e, last_s):
                    if np.any(last > k) or np.any(k * h - last * h < _dwell(last * h)):
                        done = False
                        break
                if not done:
                    break
            if done:
                n_run = k + 1
                break
    t = np.arange(n_run) * h
    return t, {key: (S[:n_run], E[:n_run], last_e, last_s)
               for key, (_, _, S, E, _, last_e, last_s) in state.items()}


def _settled_times(t: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Settling times from the index after the last sample outside the band (NaN where
    the rule of :data:`MIN_DWELL` is not met by the end of ``t``)."""
    h = t[1] - t[0] if t.size > 1 else 0.0
    n = t.size
    ts = last * h
    ok = (last < n) & (t[-1] - ts >= _dwell(ts) - 1e-9 * max(t[-1], 1.0))
    return np.where(ok, ts, math.nan)


def ideal_convergence(initial_errors, *, laws: dict | None = None, h: float = 1e-4,
                      duration: float = 4.0, band: float = 1e-3, disturbance: float = 0.0,
                      params: ElevatorParams | None = None,
                      until_settled: bool = False) -> dict[str, ConvergenceCurve]:
    """Convergence times of each law on the ideal (nominal, unsaturated) loop.

    Parameters
    ----------
    initial_errors : array_like
        ``e(0)`` [m/s], > 0.
    laws : dict, optional
        ``label → (controller name, overrides)``; default :data:`DEFAULT_LAWS`.
    h : float
        Sample period [s].
    duration : float
        Horizon [s]: the run stops there, or earlier with ``until_settled``.
    band : float
        Convergence band of ``|e|`` and ``|s|`` [m/s].
    disturbance : float
        Constant ``D`` [m/s²].
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    until_settled : bool
        Stop as soon as every ``|e|`` and ``|s|`` of every law has settled.

    Returns
    -------
    dict of ConvergenceCurve
        A time is NaN when the signal had not settled by the end of the run: inside the
        band for good and for at least ``max(MIN_DWELL, DWELL_FRACTION · t)`` (see
        :data:`MIN_DWELL`). ``ConvergenceCurve.horizon`` is the length of the run [s].

    Examples
    --------
    >>> out = ideal_convergence([0.01, 1.0], laws={"fosmc-obs": ("fosmc-obs", {})},
    ...                         h=1e-3, duration=0.5, band=1e-2)
    >>> bool(np.all(out["fosmc-obs"].reaching_time < 0.1))
    True
    """
    e0 = np.asarray(initial_errors, dtype=float)
    design = ideal_design(params)
    laws = DEFAULT_LAWS if laws is None else laws
    groups = _batched_controllers(laws, e0.size, design)
    ctrls = {key: c for key, (c, _) in groups.items()}
    t, logs = _nominal_loop(ctrls, e0, h=h, horizon=duration, band=band,
                            design=design, disturbance=disturbance, repeat={
                                key: len(labels) for key, (_, labels) in groups.items()},
                            until_settled=until_settled)
    tail = t >= 0.9 * t[-1]
    out = {}
    n = e0.size
    for key, (_, labels) in groups.items():
        S, E, last_e, last_s = logs[key]
        for i, label in enumerate(labels):
            sl = slice(i * n, (i + 1) * n)
            out[label] = ConvergenceCurve(label, e0, _settled_times(t, last_e[sl]),
                                          _settled_times(t, last_s[sl]),
                                          np.max(np.abs(E[tail, sl]), axis=0),
                                          horizon=float(t[-1]))
    return {label: out[label] for label in laws}


def _batched_controllers(laws: dict, n: int, design: ElevatorParams) -> dict:
    """One controller per (name, α0) group, its gains per-run arrays (one code path, one
    step call per group and sample)."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.controllers.gains import default_gains

    groups: dict[tuple, list[str]] = {}
    for label, (name, ov) in laws.items():
        key = (name, float(ov.get("surface_order", -1.0)))
        groups.setdefault(key, []).append(label)
    out = {}
    for key, labels in groups.items():
        name = key[0]
        base = default_gains()[name]
        fields = dict(base["gains"].to_dict())
        if "observer" in base:
            fields.update(base["observer"].to_dict())
        merged = {}
        for f, v0 in fields.items():
            vals = [laws[lb][1].get(f, v0) for lb in labels]
            if f == "surface_order":
                merged[f] = float(vals[0])
            elif any(v != v0 for v in vals):
                merged[f] = np.concatenate([np.full(n, float(v)) for v in vals])
        out[key] = (controller(name, design=design, **merged), labels)
    return out


def observer_convergence(initial_errors, *, h: float = 1e-4, duration: float = 1.0,
                         band: float = 1e-3, params: ElevatorParams | None = None,
                         observer_gains=None) -> dict[str, ConvergenceCurve]:
    """Time for ``|D̂ − D| ≤ band`` [m/s²] on the nominal model with ``D = d0`` constant.

    ``"fasmo"`` uses the designed gains; ``"linear"`` the same with the power terms and the
    adaptation off (``β2, γ2, ϑ = 1e-9``; time ≈ ``ln(d0/band)/α2``; with ``ϑ`` on, ``Θ̂``
    grows with the error and acts as a switching gain).

    Parameters
    ----------
    initial_errors : array_like
        The constant disturbances ``d0`` [m/s²] (the observer's initial error).
    h : float
        Sample period [s].
    duration : float
        Horizon [s].
    band : float
        Convergence band of ``|D̂ − D|`` [m/s²].
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    observer_gains : ObserverGains, optional
        The designed observer gains by default.

    Returns
    -------
    dict of str to ConvergenceCurve
        ``{"fasmo": ..., "linear": ...}``; a time is NaN when the error had not settled.

    Examples
    --------
    >>> out = observer_convergence([1.0, 10.0], duration=0.3, h=1e-3)
    >>> bool(np.all(np.isfinite(out["fasmo"].settling_time)))
    True
    """
    from elevator_analysis.controllers.gains import default_gains
    from elevator_analysis.controllers.observer import FASMO

    d0 = np.asarray(initial_errors, dtype=float)
    p = params or ElevatorParams()
    og = observer_gains or default_gains()["fosmc-obs"]["observer"]
    variants = {"fasmo": og, "linear": og.replace(estimate_high_gain=1e-9,
                                                  estimate_low_gain=1e-9,
                                                  adaptation_rate=1e-9)}
    a, b = p.viscous_friction / p.sheave_inertia, p.control_gain
    decay, hold = math.exp(-a * h), -math.expm1(-a * h) / a
    N = int(round(duration / h)) + 1
    t = np.arange(N) * h
    out = {}
    u = np.full(d0.size, 100.0)
    for label, g in variants.items():
        obs = FASMO(g, design=p)
        obs.reset(d0.size, h, v0=np.zeros(d0.size))
        v = np.zeros(d0.size)
        err = np.empty((N, d0.size))
        err[0] = -d0
        for k in range(1, N):
            v = decay * v + hold * (b * u + d0)
            err[k] = obs.step(v, u) - d0
        tail = t >= 0.9 * t[-1]
        ts = settle_time(t, err, band)
        out[label] = ConvergenceCurve(label, d0, ts, np.full(d0.size, math.nan),
                                      np.max(np.abs(err[tail]), axis=0))
    return out


@dataclass(frozen=True)
class StepProfile:
    """A constant speed reference ``v_ref = speed`` from ``t = 0`` (a speed step at brake
    release: the initial error of the physical-plant experiment)."""

    speed: float
    name: str = "step"

    def velocity(self, t):
        return np.full(np.shape(t), self.speed, dtype=float)

    def acceleration(self, t):
        return np.zeros(np.shape(t))

    def position(self, t):
        return self.speed * np.asarray(t, dtype=float)


def physical_convergence(initial_errors, *, names=("fosmc-obs", "fosmc"), h: float = 1e-3,
                         duration: float = 2.0, band: float = 0.05,
                         params: ElevatorParams | None = None) -> dict[str, ConvergenceCurve]:
    """Convergence times in the physical plant (``simulate_batch``: sampled, saturated,
    rope-elastic) for a speed step of each size; diverged runs are marked (NaN).

    Parameters
    ----------
    initial_errors : array_like
        Speed-step sizes [m/s], > 0.
    names : sequence of str
        Controllers.
    h : float
        Sample period [s].
    duration : float
        Horizon [s].
    band : float
        Convergence band of ``|e|`` [m/s].
    params : ElevatorParams, optional
        The elevator (nominal by default).

    Returns
    -------
    dict of str to ConvergenceCurve
        One per controller name.

    Examples
    --------
    >>> out = physical_convergence([0.1, 0.5], duration=0.5)
    >>> bool(np.all(out["fosmc-obs"].settling_time < 0.5))
    True
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import Case
    from elevator_analysis.simulation.simulator import simulate_batch

    e0 = np.asarray(initial_errors, dtype=float)
    p = params or ElevatorParams()
    cases = [Case(f"step {e:g}", payload=p.payload, profile=StepProfile(float(e)), h=h,
                  duration=duration, params=p) for e in e0]
    out = {}
    for name in names:
        res = simulate_batch(cases, controller(name, design=p), on_divergence="mark",
                             ride=False)
        t = res.t
        E = np.column_stack([r.v_ref - r.v_sheave for r in res])
        S = np.column_stack([r.s for r in res])
        tail = t >= 0.9 * t[-1]
        out[name] = ConvergenceCurve(name, e0, settle_time(t, E, band), settle_time(t, S, band),
                                     np.max(np.abs(E[tail]), axis=0))
    return out


def observer_residual(params: ElevatorParams | None = None, *, skip: float = 0.2,
                      h: float = 1e-3) -> dict:
    """Measured residual ``|D̂ − D|`` of FOSMC + FASMO on the paper's four cases.

    The physical loop (:func:`~elevator_analysis.simulation.simulator.simulate_batch`: sampled,
    saturated, rope-elastic) with the designed gains; the first ``skip`` s (brake release,
    while the observer converges from ``D̂(0) = 0``) are left out.

    Parameters
    ----------
    params : ElevatorParams, optional
        The elevator (its payload is replaced by each case's).
    skip : float
        Time left out after brake release [s], in [0, 5).
    h : float
        Sample period [s].

    Returns
    -------
    dict
        ``{"cases": {case: {"peak", "rms"}}, "peak", "k4", "skip"}`` in m/s² (``peak``:
        the largest over the cases) and ``"premise_holds"``: ``peak < k4``, the premise
        ``k4 > d_max`` of the reaching bound with ``d_max`` the measured peak.

    Examples
    --------
    >>> r = observer_residual()                      # doctest: +SKIP
    >>> r["peak"] > 0                                # doctest: +SKIP
    True
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.errors import check_range
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import simulate_batch

    check_range("skip", skip, "s", 0.0, 5.0, low_inclusive=True, high_inclusive=False)
    p = params or ElevatorParams()
    cases = paper_cases(h=h, params=p)
    c = controller("fosmc-obs", design=p)
    res = simulate_batch(list(cases.values()), c, ride=False)
    out = {}
    for case, r in zip(cases, res, strict=True):
        keep = r.t >= skip
        d = np.abs(r.d_hat[keep] - r.d_true[keep])
        out[case] = {"peak": float(d.max()), "rms": float(np.sqrt(np.mean(d ** 2)))}
    peak = max(v["peak"] for v in out.values())
    k4 = float(c.gains.switching_gain)
    return {"cases": out, "peak": peak, "k4": k4, "skip": float(skip),
            "premise_holds": bool(peak < k4)}


@dataclass
class FixedTimeResult:
    """Everything the fixed-time experiment measured.

    Attributes
    ----------
    bounds : SettlingBounds
        Bounds of the main law with ``d_max = |D|`` of the ideal loop (0 by default).
    design_bounds : SettlingBounds
        Bounds with the design's ``d_max``
        (:func:`~elevator_analysis.verification.bounds.design_disturbance`).
    ideal : dict of ConvergenceCurve
    observer : dict of ConvergenceCurve
    physical : dict of ConvergenceCurve
    settings : dict
        ``horizon`` is the length of the ideal-loop run [s] (it stops once every point has
        settled, and runs to at least the bound it checks when one has not).

    Examples
    --------
    Seconds of simulation, so not run here:

    >>> res = fixed_time_experiment(quick=True)  # doctest: +SKIP
    >>> bool(res.within_bound().all())  # doctest: +SKIP
    True
    """

    bounds: SettlingBounds
    design_bounds: SettlingBounds
    ideal: dict
    observer: dict
    physical: dict
    settings: dict = field(default_factory=dict)

    @property
    def bound(self) -> float:
        """``T1 + T`` [s] of the ideal loop (``T1`` with the ideal loop's ``d_max``)."""
        return self.bounds.total_time

    def __repr__(self) -> str:
        e = np.concatenate([np.ravel(cv.initial_errors) for cv in self.ideal.values()]) \
            if self.ideal else np.zeros(0)
        span = f" {e.min():g}-{e.max():g} m/s" if e.size else ""
        inside = ""
        if "fosmc-obs" in self.ideal:
            ok = self.within_bound("fosmc-obs")
            inside = f", fosmc-obs within it at {int(ok.sum())}/{ok.size} points"
        return (f"FixedTimeResult(ideal loop: {len(self.ideal)} laws, initial errors{span}; "
                f"bound T1 + T = {self.bound:.3g} s{inside}; {len(self.observer)} observers, "
                f"{len(self.physical)} physical-plant controllers)")

    @property
    def horizon(self) -> float:
        """Length of the ideal-loop run [s]."""
        return float(self.ideal["fosmc-obs"].horizon)

    def within_bound(self, label: str = "fosmc-obs") -> np.ndarray:
        """Per point: settled, and no later than :attr:`bound` (an unsettled point is a
        violation: it did not settle within a horizon at least as long as the bound).

        Parameters
        ----------
        label : str
            A law of the ideal loop (a key of ``ideal``).

        Returns
        -------
        numpy.ndarray of bool
            One entry per initial error.
        """
        ts = self.ideal[label].settling_time
        return np.isfinite(ts) & (ts <= self.bound)

    def growth_exponents(self, decades: float = 2.0) -> dict:
        """``{label: {"settling", "reaching"}}``: :func:`growth_exponent` of each law.

        Parameters
        ----------
        decades : float
            How many decades of the largest initial errors the exponent is fitted over.

        Returns
        -------
        dict of str to dict of str to float
            ``{label: {"settling": exponent, "reaching": exponent}}`` [-].
        """
        return {k: {"settling": v.growth_exponent("settling_time", decades),
                    "reaching": v.growth_exponent("reaching_time", decades)}
                for k, v in self.ideal.items()}

    def _points(self, label: str) -> list[dict]:
        pts = self.ideal[label].points()
        for pt, ok in zip(pts, self.within_bound(label), strict=True):
            pt["within_bound"] = bool(ok)
            pt["reaching_within_bound"] = bool(pt["reaching_time"] <= self.bounds.reaching_time)
        return pts

    def to_dict(self) -> dict:
        """JSON form (the ``fixed-time --json`` contract).

        Keys: ``bound`` [s], ``horizon`` [s], ``points`` (the main ideal law, each with
        ``initial_error`` [m/s], ``settling_time`` [s], ``reaching_time`` [s],
        ``within_bound``, ``reaching_within_bound``, ``final_error`` [m/s]),
        ``settling_growth_exponent``, ``reaching_growth_exponent`` (top two decades),
        ``contrast`` (the other laws' points), ``contrast_growth_exponents``, the bounds
        (``reaching_time_bound`` with d = 0, ``design_reaching_time_bound`` with the design
        ``d_max``, ...), ``observer``, ``physical`` and ``settings``.

        Returns
        -------
        dict
            JSON-serialisable.
        """
        ge = self.growth_exponents()
        main = ge["fosmc-obs"]
        return {
            "bound": self.bound,
            "horizon": self.horizon,
            "settling_growth_exponent": main["settling"],
            "reaching_growth_exponent": main["reaching"],
            "all_within_bound": bool(self.within_bound().all()),
            "reaching_time_bound": self.bounds.reaching_time,
            "sliding_time_bound": self.bounds.sliding_time,
            "sliding_time_bound_integer": self.bounds.sliding_time_integer,
            "observer_time_bound": self.bounds.observer_time,
            "design_d_max": self.design_bounds.d_max,
            "design_reaching_time_bound": self.design_bounds.reaching_time,
            "design_bound": self.design_bounds.total_time,
            "points": self._points("fosmc-obs"),
            "contrast": {k: self._points(k) for k in self.ideal if k != "fosmc-obs"},
            "contrast_growth_exponents": {k: v for k, v in ge.items() if k != "fosmc-obs"},
            "observer": {k: v.points() for k, v in self.observer.items()},
            "physical": {k: v.points() for k, v in self.physical.items()},
            "settings": dict(self.settings),
        }

    def to_pandas(self):
        """One row per (law, initial error) of the ideal loop, as a ``pandas.DataFrame``.

        Columns: ``law``, ``initial_error_m_s``, ``settling_time_s``, ``reaching_time_s``,
        ``final_error_m_s``, ``within_bound``; ``attrs`` hold ``bound_s``, ``horizon_s``
        and the growth exponents.

        Returns
        -------
        pandas.DataFrame
            One row per (law, initial error).

        Raises
        ------
        ImportError
            Without pandas: ``pip install pandas``.

        Examples
        --------
        >>> df = fixed_time_experiment(quick=True).to_pandas()     # doctest: +SKIP
        >>> sorted(df["law"].unique())                             # doctest: +SKIP
        ['fosmc-obs', 'integer-order']
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("FixedTimeResult.to_pandas needs pandas: pip install pandas"
                              ) from None
        rows = []
        for label, cv in self.ideal.items():
            wb = self.within_bound(label)
            for i, e in enumerate(cv.initial_errors):
                rows.append({"law": label, "initial_error_m_s": float(e),
                             "settling_time_s": float(cv.settling_time[i]),
                             "reaching_time_s": float(cv.reaching_time[i]),
                             "final_error_m_s": float(cv.final_error[i]),
                             "within_bound": bool(wb[i])})
        df = pd.DataFrame(rows)
        df.attrs.update({"bound_s": self.bound, "horizon_s": self.horizon,
                         "growth_exponents": self.growth_exponents(),
                         "band_m_s": self.settings.get("band")})
        return df

    def plot(self, ax=None):
        """Settling and reaching time against the initial error, with the bounds.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.bounds.plot_convergence_times` (never shown).
        """
        from elevator_analysis.plots.bounds import plot_convergence_times

        return plot_convergence_times(self, ax=ax)


#: α0 of the integer-order reduction in the quick experiment (its kernel builds fast).
QUICK_INTEGER_ORDER = 0.99
#: Largest number of initial errors of one experiment (sizes are checked before running).
MAX_POINTS = 200
#: The ideal-loop sample period is at most this [s] (the bounds are for the continuous loop).
MAX_H = 1e-3


def _check_h(h: float, e0_max: float, k3: float) -> float:
    """Refuse an ``h`` at which the sampled reaching law is unstable at the largest ``e0``.

    The explicit step of ``ṡ = −k3 |s|^{1/2} s`` is stable while
    ``1.5 h k3 |s|^{1/2} < 2`` (its local gain), and ``s(0) = e0``.
    """
    from elevator_analysis.errors import check_range

    check_range("h", h, "s", 0.0, MAX_H)
    h_max = 2.0 / (1.5 * k3 * math.sqrt(e0_max))
    if not h < h_max:
        raise ValueError(
            f"h = {h:g} s is too coarse for initial errors up to {e0_max:g} m/s: the sampled "
            f"reaching law k3|s|^(1/2)s (k3 = {k3:.4g}) is stable only for "
            f"h < 2/(1.5 k3 sqrt(e0)) = {h_max:.3g} s")
    return float(h)


def fixed_time_experiment(*, initial_errors=None, h: float | None = None,
                          duration: float | None = None, band: float | None = None,
                          observer_errors=None, physical_errors=None,
                          physical_duration: float = 2.0, physical_band: float = 0.05,
                          params: ElevatorParams | None = None, laws: dict | None = None,
                          quick: bool = False, progress=None) -> FixedTimeResult:
    """Run the whole fixed-time experiment (module docstring).

    The ideal loop runs until every point has settled (:data:`MIN_DWELL`), and for at least
    the bound it checks (``T1 + T``) when one has not: a point is ``NaN`` only if it did
    not settle within a horizon at least as long as the bound, and then counts as a
    violation (:meth:`FixedTimeResult.within_bound`).

    Parameters
    ----------
    initial_errors : array_like, optional
        Ideal-loop ``e(0)`` [m/s], at most :data:`MAX_POINTS`; default 13 values over
        1e-3 … 1e3 (6 decades; quick: 6 over 1e-3 … 1e2).
    h : float, optional
        Ideal-loop sample period [s], in (0, 1e-3] and small enough for the sampled
        reaching law at the largest ``e(0)`` (:func:`_check_h`); default 1e-4 (quick 2e-4).
    duration : float, optional
        The longest ideal-loop run [s]; default, and at least, the bound ``T1 + T`` (a
        shorter one is extended to the bound, ``settings["horizon_extended"]``).
    band : float, optional
        Ideal-loop band of ``|e|`` and ``|s|`` [m/s]; default 5e-4 (quick 2e-3).
    observer_errors : array_like, optional
        Initial ``|D̂ − D|`` [m/s²]; default 1e-2 … 1e2.
    physical_errors : array_like, optional
        Speed steps [m/s] for the physical plant; default 0.1 … 5.
    physical_duration : float
        Horizon of the physical runs [s].
    physical_band : float
        Band of the physical runs [m/s] (above the 1 ms chattering band ``≈ k4 h`` of FOSMC
        without observer, 0.04 m/s).
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    laws : dict, optional
        See :func:`ideal_convergence`; default the paper law and its integer-order
        reduction (``"fosmc-obs"``, ``"integer-order"`` of :data:`DEFAULT_LAWS`, α0 = 0.999;
        quick: α0 = :data:`QUICK_INTEGER_ORDER`).
    quick : bool
        Fewer points and a coarser ``h`` (the defaults above; explicit values win).
    progress : callable, optional
        ``progress(message)``, called once every input has been validated, before the runs.

    Returns
    -------
    FixedTimeResult

    Examples
    --------
    >>> res = fixed_time_experiment(quick=True)                # doctest: +SKIP
    >>> res.to_dict()["points"][0]["within_bound"]             # doctest: +SKIP
    True
    """
    from elevator_analysis.controllers.factory import controller

    p = params or ElevatorParams()
    if quick:
        e0 = np.logspace(-3, 2, 6) if initial_errors is None else initial_errors
        h = 2e-4 if h is None else h
        band = 2e-3 if band is None else band
        d0 = np.logspace(-1, 2, 3) if observer_errors is None else observer_errors
        pe = np.logspace(-1, 0.7, 3) if physical_errors is None else physical_errors
        physical_duration = min(physical_duration, 1.0)
    else:
        e0 = np.logspace(-3, 3, 13) if initial_errors is None else initial_errors
        h = 1e-4 if h is None else h
        band = 5e-4 if band is None else band
        d0 = np.logspace(-2, 2, 9) if observer_errors is None else observer_errors
        pe = np.logspace(-1, 0.7, 6) if physical_errors is None else physical_errors
    if laws is None:
        laws = {k: DEFAULT_LAWS[k] for k in ("fosmc-obs", "integer-order")}
        if quick:
            # the SOE kernel of order -0.999 takes ~10 s to build, -0.99 a fraction of it
            laws["integer-order"] = ("fosmc-obs", {"surface_order": QUICK_INTEGER_ORDER})
    if "fosmc-obs" not in laws:
        raise ValueError("laws must include 'fosmc-obs', the law whose bound is checked")
    e0, d0, pe = (np.asarray(x, dtype=float) for x in (e0, d0, pe))
    for what, x in (("initial_errors", e0), ("observer_errors", d0),
                    ("physical_errors", pe)):
        if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x) & (x > 0)):
            raise ValueError(f"{what} must be a non-empty list of numbers > 0 (m/s or "
                             f"m/s²), got {x!r}")
        if x.size > MAX_POINTS:
            raise ValueError(f"{what} has {x.size} values; at most {MAX_POINTS}")
    from elevator_analysis.errors import check_range

    check_range("band", band, "m/s", 0.0, 1.0)
    main = controller("fosmc-obs", design=p)
    h = _check_h(h, float(e0.max()), float(main.gains.reaching_gain))
    b0 = settling_bounds(main, 0.0)
    bound = b0.total_time
    if duration is not None:
        check_range("duration", duration, "s", 0.0, 3600.0)
    horizon = bound if duration is None else max(float(duration), bound)
    if horizon / h > 5e7:
        raise ValueError(f"duration / h = {horizon / h:.3g} samples; at most 5e7")
    if progress is not None:
        progress(f"fixed-time experiment: ideal loop ({e0.size} points up to {e0.max():g} m/s, "
                 f"h = {h:g} s, at most {horizon:.3g} s), observer, physical plant")
    ideal = ideal_convergence(e0, laws=laws, h=h, duration=horizon, band=band, params=p,
                              until_settled=True)
    obs = observer_convergence(d0, h=h, duration=1.0, band=band, params=p)
    phys = physical_convergence(pe, h=1e-3, duration=physical_duration,
                                band=physical_band, params=p)
    dd = design_disturbance("fosmc-obs", p, main.observer.gains)
    return FixedTimeResult(
        b0, settling_bounds(main, dd["d_max"]), ideal, obs, phys,
        {"h": h, "duration": horizon, "horizon": ideal["fosmc-obs"].horizon,
         "requested_duration": duration, "horizon_extended": bool(
             duration is not None and duration < bound),
         "band": band, "min_dwell": MIN_DWELL, "dwell_fraction": DWELL_FRACTION,
         "physical_h": 1e-3, "physical_band": physical_band,
         "physical_duration": physical_duration, "observer_duration": 1.0,
         "quick": quick, "ideal_design": "J, H / 1000 (unsaturated equivalent)",
         "design_d_max": dd["d_max"], "laws": list(laws),
         "law_overrides": {k: dict(v[1]) for k, v in laws.items()}})


#: A growth exponent below this counts as "levels off": over the two decades of the fit the
#: time grows by less than 100^0.15 ≈ 2× while the initial error grows 100×.
FLAT_EXPONENT = 0.15


def _levels_off(p: float) -> bool | None:
    return None if not math.isfinite(p) else bool(p < FLAT_EXPONENT)


def _g(x: float, digits: int = 2) -> str:
    """A number to ``digits`` significant digits (``nan`` for a missing one)."""
    return "nan" if not math.isfinite(x) else f"{x:.{digits}g}"


def _law_alpha0(result: FixedTimeResult, label: str) -> str:
    """α0 of a law of the experiment (its override, else the designed one)."""
    laws = result.settings.get("law_overrides", {})
    a0 = laws.get(label, {}).get("surface_order", result.bounds.gains["alpha0"])
    return f"{float(a0):g}"


def convergence_claims(result: FixedTimeResult, residual: dict | None = None) -> str:
    """The sentences about convergence, each generated from ``result`` (and ``residual``).

    Used verbatim by the report's bounds section, the ``fixed-time`` text output and the
    README's paragraph between the ``fixed-time-claims`` markers (a test regenerates it).

    Parameters
    ----------
    result : FixedTimeResult
    residual : dict, optional
        :func:`observer_residual`: adds the sentence on the premise ``k4 > d_max`` in the
        physical loop.

    Returns
    -------
    str
        Markdown, one bullet per claim.

    Examples
    --------
    >>> text = convergence_claims(fixed_time_experiment(quick=True))   # doctest: +SKIP
    >>> "growth exponent" in text                                      # doctest: +SKIP
    True
    """
    b0, bd = result.bounds, result.design_bounds
    main = result.ideal["fosmc-obs"]
    e0 = main.initial_errors
    ge = result.growth_exponents()
    band = result.settings.get("band", math.nan)
    wb = result.within_bound()
    lines = []
    tr = main.reaching_time
    p_r = ge["fosmc-obs"]["reaching"]
    flat_r = _levels_off(p_r)
    reach_in = bool(np.all(np.isfinite(tr) & (tr <= b0.reaching_time)))
    lines.append(
        f"- **Reaching the surface** (|s| ≤ {band:g} m/s, ideal loop, D = 0): over "
        f"e(0) = {e0.min():g} … {e0.max():g} m/s the reaching time "
        + {True: "levels off", False: "keeps growing", None: "is undecided"}[flat_r]
        + f" (growth exponent p = {_g(p_r)} over the top two decades) at no more than "
        f"{_g(float(np.nanmax(tr)))} s, "
        + ("within" if reach_in else "NOT within")
        + f" T1 = {_g(b0.reaching_time, 3)} s (Eq. 62 with d = 0). With the design "
        f"d_max = {_g(bd.d_max, 3)} m/s² the bound is T1 = {_g(bd.reaching_time, 3)} s. "
        + ("The measured times are consistent with fixed-time reaching, which Eq. 62 proves "
           "under its premise k4 > d_max." if flat_r and reach_in else
           "The measured times are not consistent with fixed-time reaching."))
    ts = main.settling_time
    p_s = ge["fosmc-obs"]["settling"]
    flat_s = _levels_off(p_s)
    fin = np.isfinite(ts)
    span = (f"from {_g(float(np.nanmin(ts[e0 >= e0.max() / 100])))} s at "
            f"e(0) = {e0[e0 >= e0.max() / 100].min():g} m/s to {_g(float(ts[-1]))} s at "
            f"{e0[-1]:g} m/s" if fin[-1] and fin[e0 >= e0.max() / 100].all() else
            "with points that did not settle")
    n_out = int((~wb).sum())
    lines.append(
        f"- **The tracking error** (|e| ≤ {band:g} m/s, fractional surface α0 = "
        f"{_g(b0.gains['alpha0'])}): its settling time "
        + ({True: "levels off", False: "keeps growing with e(0)", None: "is undecided"}[
            flat_s])
        + f", as e(0)^{_g(p_s)} over the top two decades ({span}). "
        + ("This is practical, band-limited convergence, not fixed-time convergence. "
           if flat_s is False else "")
        + (f"Every point settled within T1 + T = {_g(result.bound, 3)} s (d = 0), but this "
           "bound rests on Eq. 55, which does not apply to the fractional surface."
           if n_out == 0 else
           f"{n_out} of {e0.size} points did not settle within T1 + T = "
           f"{_g(result.bound, 3)} s (d = 0): violations."))
    integer = result.ideal.get("integer-order")
    if integer is not None:
        p_i = ge["integer-order"]["settling"]
        flat_i = _levels_off(p_i)
        lines.append(
            f"- **The integer-order reduction** (α0 = {_law_alpha0(result, 'integer-order')}"
            ", near the limit α0 → 1 that Eq. 55 is proved "
            "for): its settling time "
            + {True: "levels off", False: "keeps growing", None: "is undecided"}[flat_i]
            + f" (p = {_g(p_i)}) at no more than "
            f"{_g(float(np.nanmax(integer.settling_time)))} s"
            + (", as a fixed-time sliding phase should." if flat_i else "."))
    if residual is not None:
        holds = residual["premise_holds"]
        lines.append(
            f"- **The physical loop** (paper cases 1–4, after the first "
            f"{residual['skip']:g} s): the residual |D̂ − D| peaks at "
            f"{_g(residual['peak'], 3)} m/s², "
            + ("below" if holds else "above")
            + f" k4 = {_g(residual['k4'])} m/s², so the premise k4 > d_max of the reaching "
            "bound " + ("holds" if holds else "does not hold") + " there.")
    return "\n".join(lines)
