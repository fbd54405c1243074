"""Time-domain identification: ``ElevatorParams`` fields fitted to logged rides by CasADi.

The fit is output-error least squares by multiple shooting (docs: theory/identification,
The fit): the ride is cut into intervals of a few samples, each interval's start state is a
variable, continuity joins them, and the plant (:mod:`.model`) runs over each interval on
the logged torque. The residuals are the measured channels minus the model's, each
weighted by its noise level. IPOPT solves the problem, built once per log layout with the
data as parameters. The curvature of the problem then gives the standard errors (a
Newey–West sandwich, so that correlated residuals widen the intervals instead of being
counted as independent), and a field whose 95 % interval is wider than the stated fraction
of its scale is reported as undetermined and kept at its base value, not guessed.
"""

from __future__ import annotations

import dataclasses
import math
import time

import casadi as ca
import numpy as np

from elevator_analysis.errors import OptimizationError, check_range, deferred_interrupts
from elevator_analysis.identification.logs import RideLog
from elevator_analysis.identification.model import (
    PLANT_PARAMETERS,
    STATE_SCALE,
    parameter_vector,
    step_function,
)
from elevator_analysis.identification.result import Z95, Identification
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.profiles.minimum_time import ipopt_options, stop_callback
from elevator_analysis.simulation.drive import Drive, realistic_drive

__all__ = ["identify", "FITTABLE", "DEFAULT_FIT", "DEFAULT_NOISE",
           "applied_torque", "speed_model"]

FITTABLE = ("sheave_inertia", "viscous_friction", "coulomb_friction",
            "friction_smoothing_speed", "rope_axial_stiffness", "rope_retardation_time",
            "payload", "car_mass", "counterweight_mass")
"""The fields :func:`identify` can fit (``payload``: one per log)."""

DEFAULT_FIT = ("sheave_inertia", "viscous_friction", "coulomb_friction",
               "rope_axial_stiffness", "rope_retardation_time", "payload")
"""The fields fitted by default: what data sheets do not give."""

DEFAULT_NOISE = {"v_sheave": 1e-3, "a_car": 0.02, "x_car": 1e-3}
"""Noise levels [m/s, m/s², m] that weight the channels unless given: a differentiated
encoder at 1 kHz, a ride-quality accelerometer, a shaft encoder's position."""

START_SPEED = 0.05
"""Largest mean rim speed [m/s] over a log's first 10 samples: a ride starts at rest at
brake release (an encoder's noise and a roll-back stay far below it)."""

_BOUNDS = {"payload": (0.0, 1.25), "car_mass": (0.5, 2.0), "counterweight_mass": (0.5, 2.0)}
"""Search bounds of the scaled fields [-] (a field divided by its scale); others lie in
[0.1, 10] × their base value (a base from data sheets is rarely a factor of 10 off)."""


def applied_torque(log: RideLog, drive: Drive, torque_limit: float) -> np.ndarray:
    """The torque applied over each sample [N·m]: the log's own, or its command run
    through the drive's saturation, delay and current loop (the drive stage of the compiled
    loop, started in the steady state of the first command)."""
    if log.torque_kind == "applied" or drive.is_ideal:
        return np.asarray(log.torque, dtype=float)
    import elevator_analysis._kernels as K

    rec = K.records(K.DRIVE_DTYPE, 1)
    f = K.Fields(rec)
    u0 = min(max(float(log.torque[0]), -torque_limit), torque_limit)
    f.limit = torque_limit
    f.u_applied = u0
    if drive.torque_time_constant > 0.0:
        a = drive.lag_factor(log.h)
        f.has_lag, f.lag_a, f.lag_y = 1, a, u0
        f.lag_mean = drive.torque_time_constant * (1.0 - a) / log.h
    f.delay = drive.delay_samples
    rec["line"][0, :] = u0
    out = np.empty(log.n_samples)
    K.drive_series(rec[0], np.asarray(log.torque, dtype=float), out)
    return out


def speed_model(drive: Drive) -> str:
    """How the drive measures the rim speed: ``"difference"`` (an encoder's count
    difference over each sample, the model's mean rim speed over it) or ``"instantaneous"``
    (the ideal sensor, ``R θ̇`` at the sample)."""
    return "difference" if drive.encoder_counts_per_rev else "instantaneous"


def _measured_speed(log: RideLog, drive: Drive) -> np.ndarray:
    """The log's speed undone of the drive's low-pass, if it has one: the filter
    ``v_f ← v + (v_f − v) a`` inverted, ``v = (v_f,k − a v_f,k−1)/(1 − a)``."""
    v = np.asarray(log.v_sheave, dtype=float)
    if not drive.encoder_counts_per_rev or drive.speed_estimator != "filtered":
        return v
    a = math.exp(-log.h / drive.speed_filter_time_constant)
    out = v.copy()
    out[1:] = (v[1:] - a * v[:-1]) / (1.0 - a)
    return out


@dataclasses.dataclass
class _Layout:
    """What the NLP's shape depends on."""

    h: float
    interval: int
    n_intervals: tuple[int, ...]
    channels: tuple[tuple[str, ...], ...]
    globals_: tuple[str, ...]
    payload: bool
    speed: str
    substeps: int

    def key(self):
        return dataclasses.astuple(self)


class _Problem:
    """The multiple-shooting NLP of one layout, built once (data as parameters)."""

    def __init__(self, lay: _Layout):
        self.lay = lay
        M = lay.interval
        F = step_function(lay.h, lay.substeps)
        s0 = ca.SX.sym("s0", 6)
        U = ca.SX.sym("U", M)
        P = ca.SX.sym("P", len(PLANT_PARAMETERS))
        s, ys = s0, []
        for i in range(M):
            s, y = F(s, U[i], P)
            ys.append(y)
        fint = ca.Function("interval", [s0, U, P], [s, ca.horzcat(*ys)])
        n_par = len(lay.globals_) + (len(lay.n_intervals) if lay.payload else 0)
        theta = ca.MX.sym("theta", n_par)
        scales = ca.MX.sym("scales", n_par)
        fixed = ca.MX.sym("fixed", len(PLANT_PARAMETERS))       # base plant vector
        car_mass = ca.MX.sym("car_mass")
        w, g, resid, pars = [theta], [], [], [scales, fixed, car_mass]
        self.slices = []
        n_total = sum(K * M for K in lay.n_intervals)
        scale5 = STATE_SCALE[5]
        for ell, K in enumerate(lay.n_intervals):
            S = ca.MX.sym(f"S{ell}", 6, K + 1)
            Ud = ca.MX.sym(f"U{ell}", M, K)
            x0 = ca.MX.sym(f"x0_{ell}")
            pv = self._plant(theta, scales, fixed, car_mass, ell)
            Sn, Y = fint.map(K)(S[:, :K], Ud, pv)
            g.append(ca.vec(Sn - S[:, 1:]))
            w.append(ca.vec(S))
            pars += [Ud, x0]
            xr = ca.reshape(Y[1, :], M, K)
            for ch in lay.channels[ell]:
                data = ca.MX.sym(f"{ch}{ell}", M, K)
                weight = ca.MX.sym(f"w_{ch}{ell}")
                pars += [data, weight]
                if ch == "v_sheave" and lay.speed == "difference":
                    prev = ca.vertcat(S[5, :K] * scale5, xr[:-1, :])
                    model = (xr - prev) / lay.h
                else:
                    row = {"v_sheave": 0, "a_car": 2, "x_car": 3}[ch]
                    model = ca.reshape(Y[row, :], M, K)
                resid.append(ca.vec(ca.sqrt(weight / n_total) * (model - data)))
            self.slices.append(K)
        self.n_par = n_par
        x = ca.vertcat(*[ca.vec(v) for v in w])
        p = ca.vertcat(*[ca.vec(v) for v in pars])
        self.par_syms = pars
        r = ca.vertcat(*resid)
        nlp = {"x": x, "p": p, "f": 0.5 * ca.sumsqr(r), "g": ca.vertcat(*g)}
        plugin, ipopt = ipopt_options(False, tol=1e-9, max_iter=300)
        # Gauss-Newton: the Hessian of the Lagrangian is taken as JᵀJ of the residuals (the
        # constraints' curvature and the residuals' own left out), positive semidefinite
        # and a fraction of the exact Hessian's cost
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp["g"].numel())
        Jr = ca.jacobian(r, x)
        H = lam_f * ca.mtimes(Jr.T, Jr)
        plugin["hess_lag"] = ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [ca.triu(H)],
                                         ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
        plugin["iteration_callback"] = stop_callback(x.numel(), nlp["g"].numel(), p.numel())
        ipopt.update({"mu_strategy": "adaptive"})
        self.solver = ca.nlpsol("identify", "ipopt", nlp, dict(plugin, ipopt=ipopt))
        self.nx, self.ng = x.numel(), nlp["g"].numel()

    def _plant(self, theta, scales, fixed, car_mass, ell):
        """The plant vector of log ``ell``: the base values with the fitted fields."""
        lay = self.lay
        entries = [fixed[i] for i in range(len(PLANT_PARAMETERS))]
        idx = {n: i for i, n in enumerate(PLANT_PARAMETERS)}
        cm = car_mass
        for j, name in enumerate(lay.globals_):
            value = theta[j] * scales[j]
            if name == "car_mass":
                cm = value
            elif name in idx:
                entries[idx[name]] = value
        payload_now = fixed[idx["car_total_mass"]] - car_mass
        if lay.payload:
            j = len(lay.globals_) + ell
            payload_now = theta[j] * scales[j]
        entries[idx["car_total_mass"]] = cm + payload_now
        return ca.vertcat(*entries)


_PROBLEMS: dict[tuple, _Problem] = {}


def _problem(lay: _Layout) -> _Problem:
    key = lay.key()
    if key not in _PROBLEMS:
        if len(_PROBLEMS) > 8:
            _PROBLEMS.clear()
        _PROBLEMS[key] = _Problem(lay)
    return _PROBLEMS[key]


def field_scale(name: str, base: ElevatorParams) -> float:
    """The scale a fitted field is divided by [its unit]: the rated load for ``payload``,
    else its base value (1 for a base of 0)."""
    if name == "payload":
        return base.rated_load
    value = float(getattr(base, name))
    return value if value > 0 else 1.0


def field_bounds(name: str) -> tuple[float, float]:
    """The search bounds of a field divided by its :func:`field_scale` [-]."""
    return _BOUNDS.get(name, (0.1, 10.0))


class _Data:
    """One log prepared for the fit: applied torque, measured channels, noise weights."""

    def __init__(self, log, drive, base, interval, start_position, noise):
        self.log = log
        self.torque = applied_torque(log, drive, base.torque_limit)
        self.meas = {"v_sheave": _measured_speed(log, drive)}
        for ch in ("a_car", "x_car"):
            if getattr(log, ch) is not None:
                self.meas[ch] = np.asarray(getattr(log, ch), dtype=float)
        self.channels = tuple(self.meas)
        self.K = (log.n_samples - 1) // interval
        self.n = self.K * interval + 1
        self.start = float(start_position if log.x_car is None else log.x_car[0])
        self.sigma = {ch: float(noise.get(ch, DEFAULT_NOISE[ch])) for ch in self.channels}


def _simulate(F, data: _Data, pv, speed: str, h: float):
    """Single shooting over the whole log: the model's channels, shape (n−1,) each."""
    n = data.n
    sim = F.mapaccum("ride", n - 1)
    s0 = np.zeros(6)
    s0[5] = data.start / STATE_SCALE[5]
    _, Y = sim(s0, ca.DM(data.torque[: n - 1]).T, pv)
    return Y


def _channels(Y, data: _Data, speed: str, h: float, start):
    out = {}
    for ch in data.channels:
        if ch == "v_sheave" and speed == "difference":
            xr = Y[1, :]
            prev = ca.horzcat(start, xr[:, :-1])
            out[ch] = ((xr - prev) / h).T
        else:
            out[ch] = Y[{"v_sheave": 0, "a_car": 2, "x_car": 3}[ch], :].T
    return out


def _sensitivity(lay, datas, base, theta, names, scales, speed):
    """Model channels and their Jacobian in the scaled parameters, by single shooting."""
    F = step_function(lay.h, lay.substeps)
    th = ca.MX.sym("th", len(theta))
    rows = []
    for ell, d in enumerate(datas):
        pv = _plant_vector(base, names, th, scales, ell, lay)
        Y = _simulate(F, d, pv, speed, lay.h)
        chans = _channels(Y, d, speed, lay.h, d.start)
        for ch in d.channels:
            rows.append((ell, ch, chans[ch]))
    values = ca.vertcat(*[r[2] for r in rows])
    fn = ca.Function("sens", [th], [values, ca.jacobian(values, th)])
    with deferred_interrupts():
        v, J = fn(theta)
    v, J = np.asarray(v).ravel(), np.asarray(J)
    out, i = [], 0
    for ell, ch, _ in rows:
        n = datas[ell].n - 1
        out.append((ell, ch, v[i:i + n], J[i:i + n]))
        i += n
    return out


def _plant_vector(base, names, th, scales, ell, lay):
    entries = parameter_vector(base)
    idx = {n: i for i, n in enumerate(PLANT_PARAMETERS)}
    cm, payload = base.car_mass, base.payload
    for j, name in enumerate(lay.globals_):
        value = th[j] * scales[j]
        if name == "car_mass":
            cm = value
        else:
            entries[idx[name]] = value
    if lay.payload:
        j = len(lay.globals_) + ell
        payload = th[j] * scales[j]
    entries[idx["car_total_mass"]] = cm + payload
    return ca.vertcat(*entries)


def _newey_west(scores: np.ndarray, lag: int) -> np.ndarray:
    """``Σ_{|l| ≤ L} (1 − |l|/(L+1)) Σ_k s_k s_{k+l}ᵀ`` of per-sample scores (N, P)."""
    B = scores.T @ scores
    for ell in range(1, lag + 1):
        G = scores[ell:].T @ scores[:-ell]
        B += (1.0 - ell / (lag + 1.0)) * (G + G.T)
    return B


def _lag(res: np.ndarray) -> int:
    """Newey–West bandwidth [samples]: twice the first lag at which the residuals'
    autocorrelation falls below 0.05, at least 1, at most a tenth of the log."""
    r = res - res.mean()
    n = len(r)
    cap = max(1, n // 10)
    var = float(r @ r)
    if var == 0.0:
        return 1
    spec = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(spec * np.conj(spec))[:cap + 1] / var
    below = np.flatnonzero(np.abs(acf[1:]) < 0.05)
    first = int(below[0]) + 1 if below.size else cap
    return int(min(max(1, 2 * first), cap))


def _inverse(A: np.ndarray) -> np.ndarray:
    """``A⁻¹`` of a symmetric curvature, its near-null directions kept finite but huge
    (eigenvalues floored at 1e-14 of the largest), so that an undeterminable combination
    shows as a huge standard error instead of a failed inversion."""
    lam, V = np.linalg.eigh(0.5 * (A + A.T))
    top = max(float(lam.max()), 1e-300)
    lam = np.maximum(lam, 1e-14 * top)
    return (V / lam) @ V.T


def _covariance(sens, datas, n_par, robust: bool):
    """Curvature ``A = Σ JᵀJ/σ²``, the sandwich covariance ``A⁻¹ B A⁻¹`` (Newey–West ``B``
    from the residuals) and the residual levels."""
    A = np.zeros((n_par, n_par))
    B = np.zeros((n_par, n_par))
    sig, lags = {}, {}
    for ell, ch, model, J in sens:
        d = datas[ell]
        meas = d.meas[ch][1:d.n]
        w = 1.0 / d.sigma[ch] ** 2
        A += w * (J.T @ J)
        res = meas - model
        sig[(ell, ch)] = float(np.sqrt(np.mean(res ** 2)))
        if robust:
            lag = _lag(res)
            lags[(ell, ch)] = lag
            B += _newey_west(w * J * res[:, None], lag)
    Ai = _inverse(A)
    cov = Ai @ B @ Ai if robust else Ai
    return cov, sig, lags


def identify(logs, base: ElevatorParams | None = None, fit=DEFAULT_FIT, *,
             drive: Drive | None = None, start_position: float = 0.0,
             noise: dict | None = None, interval: int = 10, threshold: float = 0.5,
             substeps: int = 1):
    """Fit ``ElevatorParams`` fields to one or more logged rides.

    Each ride starts at rest at brake release (ropes at their static stretch) and runs on
    its logged torque; the model's rim speed (as the drive measures it: the count
    difference of an encoder, else the instantaneous speed), and the car's acceleration and
    position where logged, are fitted to the log by least squares (multiple shooting,
    IPOPT). The curvature gives standard errors, 95 % intervals and correlations; a field
    whose 95 % interval is wider than ``threshold`` × its scale (its base value; the rated
    load for ``payload``) is undetermined by these logs: it is reported, kept at its base
    value and left out of the fit (docs: theory/identification).

    Parameters
    ----------
    logs : RideLog, path or DataFrame, or a sequence of them
        The rides (:func:`~elevator_analysis.identification.logs.read_log` reads a file).
    base : ElevatorParams, optional
        The elevator's known values, and the start of the fit (the nominal elevator by
        default).
    fit : sequence of str
        Fields to fit, from :data:`FITTABLE` (``payload``: one per log).
    drive : Drive, optional
        The drive that made the logs (:func:`~elevator_analysis.realistic_drive` by default):
        its encoder says how the speed was measured, its delay and current loop turn a
        commanded torque into the applied one.
    start_position : float
        Car position at the start [m] (a log's ``x_car`` column overrides it), in [0, travel].
    noise : dict, optional
        Noise level of each channel (:data:`DEFAULT_NOISE`), the weights of the fit.
    interval : int
        Samples per shooting interval, in [1, 200].
    threshold : float
        Largest relative half-width of a determined field's 95 % interval, in (0, 10].
    substeps : int
        Runge–Kutta steps per sample, in [1, 8].

    Returns
    -------
    Identification

    Raises
    ------
    ValueError
        An unknown field, logs of different sample periods, a log too short for the fields
        asked, a setting out of range.
    OptimizationError
        IPOPT did not converge.

    Examples
    --------
    >>> import dataclasses, elevator_analysis as ea
    >>> truth = ea.ElevatorParams(sheave_inertia=28.0)
    >>> case = ea.Case("ride", payload=325.0, params=truth, duration=6.0)
    >>> log = RideLog.from_result(ea.simulate(case, ea.controller("pi")))
    >>> idf = identify(log, fit=("sheave_inertia", "payload"), drive=ea.Drive())
    >>> round(idf.params.sheave_inertia, 1), round(idf.payloads[0])
    (28.0, 325)
    """
    from elevator_analysis.identification.logs import read_log

    t_start = time.perf_counter()
    base = base or ElevatorParams()
    drive = drive or realistic_drive()
    if isinstance(logs, RideLog | str) or hasattr(logs, "to_numpy") or hasattr(
            logs, "__fspath__"):
        logs = [logs]
    logs = [lg if isinstance(lg, RideLog) else read_log(lg) for lg in logs]
    if not logs:
        raise ValueError("logs: at least one ride log is needed")
    fit = tuple(dict.fromkeys(fit))
    bad = [f for f in fit if f not in FITTABLE]
    if bad or not fit:
        raise ValueError(f"fit: unknown field(s) {bad}; choose from {FITTABLE}")
    interval = int(check_range("interval", interval, "samples", 1, 200, low_inclusive=True))
    substeps = int(check_range("substeps", substeps, "steps", 1, 8, low_inclusive=True))
    threshold = check_range("threshold", threshold, "(relative half-width)", 0.0, 10.0)
    check_range("start_position", start_position, "m", 0.0, base.travel, low_inclusive=True)
    noise = dict(noise or {})
    for k, v in noise.items():
        if k not in DEFAULT_NOISE:
            raise ValueError(f"noise: unknown channel {k!r}; expected one of "
                             f"{tuple(DEFAULT_NOISE)}")
        check_range(f"noise {k}", v, {"v_sheave": "m/s", "a_car": "m/s²", "x_car": "m"}[k],
                    0.0, 100.0)
    h = logs[0].h
    for lg in logs[1:]:
        if abs(lg.h - h) > 1e-9 * h:
            raise ValueError(f"{lg.source}: column 't': sample period {lg.h:g} s differs from "
                             f"{logs[0].source}'s {h:g} s; identify logs of one period "
                             "together")
    datas = [_Data(lg, drive, base, interval, start_position, noise) for lg in logs]
    n_needed = 50 * (len(fit) + len(logs))
    for d in datas:
        if d.n < max(n_needed, 2 * interval + 1):
            raise ValueError(f"{d.log.source}: column 't', row {d.log.n_samples}: the log has "
                             f"{d.log.n_samples} samples, too short to identify {len(fit)} "
                             f"field(s); at least {max(n_needed, 2 * interval + 1)} are needed")
    for d in datas:
        start = np.abs(d.meas["v_sheave"][:10])
        if float(start.mean()) > START_SPEED:
            raise ValueError(f"{d.log.source}: column 'v_sheave', row 1: the ride moves at "
                             f"{float(start.mean()):.3g} m/s at its start; identify fits rides "
                             f"from rest at brake release (|v| <= {START_SPEED:g} m/s over the "
                             "first 10 samples)")
    speed = speed_model(drive)
    active = list(fit)
    undetermined: dict[str, str] = {}
    rounds = 0
    while True:
        rounds += 1
        globals_ = tuple(f for f in active if f != "payload")
        lay = _Layout(h, interval, tuple(d.K for d in datas), tuple(d.channels for d in datas),
                      globals_, "payload" in active, speed, substeps)
        names = list(globals_) + ([f"payload[{d.log.name}]" for d in datas]
                                  if lay.payload else [])
        scales = np.array([field_scale(f, base) for f in globals_]
                          + ([base.rated_load] * len(datas) if lay.payload else []))
        theta0 = np.array([getattr(base, f) for f in globals_]
                          + ([base.payload] * len(datas) if lay.payload else [])) / scales
        if rounds == 1:
            # local identifiability at the base values: the curvature of the fit there
            sens = _sensitivity(lay, datas, base, theta0, names, scales, speed)
            cov, _, _ = _covariance(sens, datas, len(theta0), robust=False)
            drop = _undetermined(cov, scales, names, threshold, "at the base values")
            if drop:
                undetermined.update(drop)
                active = [f for f in active if f not in drop
                          and not (f == "payload" and any(k.startswith("payload[")
                                                          for k in drop))]
                if not active:
                    break
                continue
        theta, stats = _staged_solve(lay, datas, base, theta0, scales, globals_)
        sens = _sensitivity(lay, datas, base, theta, names, scales, speed)
        cov, sig, lags = _covariance(sens, datas, len(theta), robust=True)
        drop = _undetermined(cov, scales, names, threshold, "after the fit")
        if not drop or rounds > len(fit) + 1:
            break
        undetermined.update(drop)
        active = [f for f in active if f not in drop
                  and not (f == "payload" and any(k.startswith("payload[") for k in drop))]
        if not active:
            break
    if not active:
        raise ValueError(f"fit: no field of {list(fit)} can be determined from these logs "
                         f"({'; '.join(f'{k}: {v}' for k, v in undetermined.items())})")
    return Identification._build(
        base=base, fit=fit, names=names, globals_=globals_, payload=lay.payload,
        theta=theta, scales=scales, cov=cov, sens=sens, datas=datas, sigma=sig, lags=lags,
        undetermined=undetermined, stats=stats, drive=drive, speed=speed,
        settings={"interval": interval, "threshold": threshold, "substeps": substeps,
                  "start_position": start_position, "wall_time": time.perf_counter() - t_start})


def _undetermined(cov, scales, names, threshold, when):
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    out = {}
    for i, name in enumerate(names):
        rel = Z95 * se[i]
        if not (rel <= threshold):
            field = "payload" if name.startswith("payload[") else name
            out[name if field == "payload" else field] = (
                f"95 % half-width {rel:.3g} × its scale {when} (> {threshold:g})")
    return out


ROPE_FIELDS = ("rope_axial_stiffness", "rope_retardation_time")
"""The fields of the rope modes, fitted in a second stage."""


def _staged_solve(lay, datas, base, theta0, scales, globals_):
    """The fit in two stages when it has rope fields and others: first the rigid body (the
    rope at its base values), then everything from there. Fitted at once from base values
    that are tens of per cent off, the rope's oscillation can lock onto a wrong cycle, a
    local minimum (seen: a rope ten times too stiff, so rigid that it cannot ring); with the
    rigid body right first, the rope starts near its own minimum."""
    rope = [i for i, g in enumerate(globals_) if g in ROPE_FIELDS]
    if not rope or len(rope) == len(theta0):
        return _solve(lay, datas, base, theta0, scales, globals_)
    keep = [i for i in range(len(theta0)) if i not in rope]
    rigid = dataclasses.replace(lay, globals_=tuple(g for g in globals_ if g not in ROPE_FIELDS))
    th1, st1 = _solve(rigid, datas, base, theta0[keep], scales[keep], rigid.globals_)
    start = theta0.copy()
    start[keep] = th1
    theta, st2 = _solve(lay, datas, base, start, scales, globals_)
    st2 = dict(st2, iter_count=st1.get("iter_count", 0) + st2.get("iter_count", 0),
               wall_time=st1["wall_time"] + st2["wall_time"])
    return theta, st2


def _solve(lay, datas, base, theta0, scales, globals_):
    """Solve the NLP of ``lay`` from ``theta0``; the scaled estimates and IPOPT's stats."""
    prob = _problem(lay)
    M = lay.interval
    pvals = [scales, np.array(parameter_vector(base), dtype=float), base.car_mass]
    x0, lbx, ubx = [theta0], [], []
    names = list(globals_) + (["payload"] * len(datas) if lay.payload else [])
    for name in names:
        lo, hi = field_bounds(name)
        lbx.append(lo)
        ubx.append(hi)
    lbx, ubx = [np.array(lbx)], [np.array(ubx)]
    scale = np.array(STATE_SCALE)
    for d in datas:
        K = d.K
        v = d.meas["v_sheave"][: d.n]
        xr = d.start + np.concatenate(([0.0], np.cumsum(v[1:]) * lay.h))
        S = np.zeros((6, K + 1))
        S[4] = v[::M][: K + 1] / scale[4]
        S[5] = xr[::M][: K + 1] / scale[5]
        S[:, 0] = 0.0
        S[5, 0] = d.start / scale[5]
        lo = np.full((6, K + 1), -np.inf)
        hi = np.full((6, K + 1), np.inf)
        lo[:, 0] = hi[:, 0] = S[:, 0]
        x0.append(S.ravel(order="F"))
        lbx.append(lo.ravel(order="F"))
        ubx.append(hi.ravel(order="F"))
        U = d.torque[: d.n - 1].reshape(K, M).T
        pvals += [U, d.start]
        for ch in d.channels:
            meas = d.meas[ch][1:d.n].reshape(K, M).T
            pvals += [meas, 1.0 / d.sigma[ch] ** 2]
    p = np.concatenate([np.ravel(np.asarray(v, dtype=float), order="F") for v in pvals])
    t0 = time.perf_counter()
    with deferred_interrupts():
        sol = prob.solver(x0=np.concatenate(x0), lbx=np.concatenate(lbx),
                          ubx=np.concatenate(ubx), lbg=0.0, ubg=0.0, p=p)
    stats = dict(prob.solver.stats())
    stats["wall_time"] = time.perf_counter() - t0
    if not stats.get("success", False):
        raise OptimizationError("identification did not converge", stats.get("return_status"))
    theta = np.asarray(sol["x"]).ravel()[: len(theta0)]
    return theta, {k: stats[k] for k in ("return_status", "iter_count", "wall_time")
                   if k in stats}
