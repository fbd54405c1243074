r"""The convergence runs of the fixed-time experiment and their analysis: when a signal has
settled, how the time grows with the initial error.

Ideal loop (the bounds' own setting)
    The nominal rim-speed model ``v̇ = −(H/J) v + (R/J) u + D`` (docs: theory/model) with a
    constant ``D``, integrated exactly over each sample (ZOH), driven by the library's own
    control laws (:func:`elevator_analysis.controllers.factory.controller`, one code path)
    at a small ``h`` and **without saturation**. The drive limit cannot be lifted inside
    :class:`~elevator_analysis.model.params.ElevatorParams` (``torque_limit ≤ 1e6`` N·m), so
    the ideal design is the exactly equivalent copy with ``J`` and ``H`` divided by 1000: the
    laws and the model only see ``a = H/J`` (unchanged) and ``b = R/J`` (×1000), and ``u b``
    — the acceleration the loop applies — is the same, while the limit is effectively ×1000.
    Initial errors ``e(0) = v_ref − v(0)`` span decades; the *reaching time* is when ``|s|``
    enters ``band`` for good, the *settling time* when ``|e|`` does.
Deciding every point
    A point has settled once it has stayed in its band for ``max(MIN_DWELL,
    DWELL_FRACTION · t)``. The growth exponent ``p`` of ``time ≈ c · e0^p`` over the top two
    decades (:func:`growth_exponent`) tells fixed-time behaviour (``p → 0``) from growth.
Laws (:data:`DEFAULT_LAWS`)
    ``"fosmc-obs"``: the paper's law (α0 = 0.8). ``"integer-order"``: the same gains with
    ``α0 = 1`` exactly, the integer-order law the proof of Eq. 55 holds for (its integral
    is the ordinary one; the nonexistence theorem applies to every α0 < 1, however close).
    ``"finite-time"``: the same FOSMC without its fixed-time terms (``k2, k3 → 1e-9``): the
    reaching time grows like ``s0/k4`` and the sliding time like ``e0^{1−α1}``.
    ``"pismc"``: the linear PI surface with a boundary layer ``φ = 0.05`` m/s (``sgn →
    sat(s/φ)``; without it its large ``K`` chatters over a band ``≈ K h`` wider than the
    convergence band): a linear law whose time grows like ``ln(e0/band)/k_i``.
Observer
    FASMO alone on the nominal model with ``D = d0`` constant and ``D̂(0) = 0`` (so the
    initial estimation error is ``d0``), against a linear observer (``β2, γ2, ϑ → 1e-9``).
Physical plant
    :func:`elevator_analysis.simulation.simulator.simulate_batch` — sampled at 1 ms,
    saturated at the drive limit, rope-elastic, brake release at rest — with a speed step
    ``v_ref = e0`` as the initial error. Saturation makes the time grow with ``e0`` again
    (the torque, hence the acceleration, is bounded) and the sampled loop only reaches an
    ``h``-dependent band.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from elevator_analysis.model.params import ElevatorParams

__all__ = ["ideal_design", "settle_time", "growth_exponent", "ConvergenceCurve",
           "observer_residual", "MIN_DWELL", "DWELL_FRACTION", "ideal_convergence",
           "observer_convergence", "physical_convergence", "StepProfile", "DEFAULT_LAWS"]

#: Laws of the ideal-loop experiment: label → (controller name, gain overrides).
DEFAULT_LAWS = {
    "fosmc-obs": ("fosmc-obs", {}),
    "integer-order": ("fosmc-obs", {"surface_order": 1.0}),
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
