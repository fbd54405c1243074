"""The simulator's time loop: prepare the records of every block, run them, assemble the
results.

:func:`simulate_batch` is the one path (:func:`simulate` is its batch of one):

1. **prepare** — the references, and each block's per-run records from its own
   ``prepare(cases, h)``: the controllers' and observers'
   (:meth:`~elevator_analysis.controllers.speed.SpeedController.prepare`), the drives'
   (:meth:`~elevator_analysis.simulation.drive.Drive.prepare`) and the plants'
   (:meth:`~elevator_analysis.model.plant.SampledPlant.prepare`); they go into one
   :data:`~elevator_analysis._kernels.RUN_DTYPE` record per run. Nothing the caller gave is
   changed: a controller object can be reused, shared between threads, and gives the same
   result every time. A controller written in Python (:class:`~.groups.Block`) is reset.
2. **run** — the compiled loop (:func:`~elevator_analysis._kernels.run_batch`), or, with a
   controller written in Python, the same per-sample kernels with its ``step`` in between.
3. **assemble** — divergence messages, signals and metrics into a
   :class:`~elevator_analysis.simulation.results.BatchResult`.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

import elevator_analysis._kernels as K
from elevator_analysis.controllers.speed import SpeedController
from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.model.plant import DEFAULT_GRID_STEP, SampledPlant
from elevator_analysis.simulation._metrics import ride_metrics
from elevator_analysis.simulation.cases import Case
from elevator_analysis.simulation.drive import Drive
from elevator_analysis.simulation.groups import describe, leaves
from elevator_analysis.simulation.results import METRICS, BatchResult, SimulationResult

__all__ = ["simulate", "simulate_batch", "warm_up", "ROPE_STRETCH_BOUND", "START_JERK_WINDOW",
           "OSCILLATION_MIN_WINDOW", "oscillation_window"]

ROPE_STRETCH_BOUND = 0.25
"""|δ| [m] beyond which a run counts as diverged: about 6× the static stretch of a fully
loaded car on the 65 m rope (4.4 cm), far beyond any physical rope (it would have broken or
gone slack long before)."""

START_JERK_WINDOW = 0.5
"""The ``start_jerk`` metric is the peak car jerk over ``t ≤ START_JERK_WINDOW`` [s]."""

OSCILLATION_MIN_WINDOW = 0.25
"""Shortest window of the ``oscillation`` metric [s]: about one period of the lowest rope
mode of the shipped elevator (4.5 Hz) with margin; a run whose final constant-reference
phase is shorter than twice this has ``oscillation = NaN``."""


def oscillation_window(vref, aref, h: float) -> int:
    """First sample of the ``oscillation`` metric's window, −1 when there is none.

    The window is the second half of the reference's final constant phase (the samples
    from which on ``v_ref`` stays at its last value and ``a_ref`` at 0: the standstill
    after a ride, or a cruise the run ends in), so that the transient of arriving at it
    has had the first half to decay; what is left is sustained (docs: theory/spec,
    oscillation).

    Parameters
    ----------
    vref, aref : numpy.ndarray
        The reference speed [m/s] and acceleration [m/s²], (N,).
    h : float
        Sample period [s].

    Returns
    -------
    int
        The window's first sample, or −1 if the window would be shorter than
        :data:`OSCILLATION_MIN_WINDOW`.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.r_[np.linspace(0.0, 1.0, 100), np.ones(1000)]
    >>> oscillation_window(v, np.r_[np.ones(100), np.zeros(1000)], 1e-3)
    600
    >>> oscillation_window(v[:400], np.r_[np.ones(100), np.zeros(300)], 1e-3)
    -1
    """
    v = np.asarray(vref, dtype=float)
    a = np.asarray(aref, dtype=float)
    # equal to the last value up to rounding of the profile's arithmetic
    moving = (np.abs(v - v[-1]) > 1e-9 * max(1.0, abs(v[-1]))) | (np.abs(a) > 1e-9)
    idx = np.flatnonzero(moving)
    first = int(idx[-1]) + 1 if idx.size else 0
    start = first + (v.size - first) // 2
    if (v.size - start) * h < OSCILLATION_MIN_WINDOW - 1e-12:
        return -1
    return start


def _sampled(profile, t: np.ndarray, h: float):
    """A profile's velocity, acceleration and position at ``t = arange(N) h``, and its
    position at the last sample (a :class:`~elevator_analysis.profiles.reference.Profile`
    keeps them per grid; a reference without ``position`` is integrated by trapezoids)."""
    if callable(getattr(profile, "sampled", None)):
        v, a, pos = profile.sampled(h, t.size)
        return v, a, pos, pos[-1]
    v = np.asarray(profile.velocity(t), dtype=float)
    a = np.asarray(profile.acceleration(t), dtype=float)
    if callable(getattr(profile, "position", None)):
        pos = np.asarray(profile.position(t), dtype=float)
        return v, a, pos, pos[-1]
    pos = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    return v, a, pos, float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))


def _reference(cases: Sequence[Case], t: np.ndarray, h: float):
    """Distinct references ``(P, N)`` of speed and acceleration, each run's index into them,
    the car position range (B, 2) of each run's profile and each run's reference position
    at the last sample [m]."""
    which: dict[int, int] = {}
    uniq = []
    col = np.empty(len(cases), dtype=np.int64)
    for r, c in enumerate(cases):
        key = id(c.profile)
        if key not in which:
            which[key] = len(uniq)
            uniq.append(c.profile)
        col[r] = which[key]
    sampled = [_sampled(p, t, h) for p in uniq]
    V = np.array([s[0] for s in sampled])
    A = np.array([s[1] for s in sampled])
    rng = np.array([(s[2].min(), s[2].max()) for s in sampled]).reshape(len(uniq), 2)
    end = np.array([s[3] for s in sampled])
    return np.ascontiguousarray(V), np.ascontiguousarray(A), col, rng[col], end[col]


def _cause(what: str, h: float) -> str:
    return (f"{what}: the observer or controller gains are likely unstable at "
            f"h = {h * 1e3:g} ms; try a smaller h or smaller gains")


def _what(code: int, value: float, chk) -> str:
    """The divergence cause of a ``CHECK_DTYPE`` record, in words."""
    cause = K.CAUSES[code]
    if cause == "d_hat":
        return "observer estimate d_hat non-finite"
    if cause == "torque":
        return "controller torque non-finite"
    if cause == "speed_nonfinite":
        return "sheave speed non-finite"
    if cause == "speed":
        return (f"sheave speed {value:.3g} m/s beyond the bound {chk.speed_bound:.3g} m/s "
                "(3 × max reference + 1 m/s)")
    if cause == "state":
        return "plant state non-finite"
    if cause == "stretch":
        return f"rope stretch {value:.3g} m beyond {ROPE_STRETCH_BOUND:g} m"
    return (f"car position {value:.3g} m outside the hoistway "
            f"[{chk.pos_lo:g}, {chk.pos_hi:.3g}] m")


def _trip(vref, aref, profile, x_end):
    """Each run's travel direction (±1) from its reference's end position [m] at the last
    sample, and whether the reference has stopped by then (for ``rollback`` and
    ``stop_error``)."""
    direction = np.where(x_end < 0.0, -1.0, 1.0)
    stopped = (vref[profile, -1] == 0.0) & (aref[profile, -1] == 0.0)
    return direction, np.array(x_end, dtype=float), stopped


def _check_cases(cases, on_divergence):
    cases = list(cases)
    if not cases:
        raise ValueError("cases must hold at least one Case")
    for c in cases:
        if not isinstance(c, Case):
            raise ValueError(f"cases must be Case objects, got {type(c).__name__}")
    if on_divergence not in ("raise", "mark"):
        raise ValueError(f"on_divergence must be 'raise' or 'mark', got {on_divergence!r}")
    h, duration = cases[0].h, cases[0].duration
    for c in cases[1:]:
        if c.h != h or c.duration != duration:
            raise ValueError(f"all cases of a batch must share h and duration: case "
                             f"{c.name!r} has h = {c.h:g} s, duration = {c.duration:g} s, "
                             f"case {cases[0].name!r} h = {h:g} s, duration = {duration:g} s")
    return cases


@dataclass
class _Loop:
    """Everything one batched time loop works on (:func:`_prepare` → :func:`_run`)."""

    cases: list
    t: np.ndarray
    h: float
    runs: np.recarray             # (B,) RUN_DTYPE
    ops: np.ndarray               # (B, 2, 3, rows)
    tables: tuple                 # the plant's (table, dtable)
    reference: tuple              # (vref, aref), (P, N) each
    inputs: tuple                 # (noise, ext), (B, N) or (B, 0) each
    logs: np.ndarray              # (B, slots, N or 0)
    slot: np.ndarray              # the log slot of each signal of K.LOGGED (−1: none)
    foreign: list                 # (block, lo, hi) of the controllers written in Python
    mask: np.ndarray              # (B,) runs of the toolkit's controllers
    per_run: list                 # (name, gains, design, information) of each run's controller
    x_end: np.ndarray
    stopped: np.ndarray


def _controller_records(cases, controller, h: float):
    """The controllers' records of the batch (each toolkit controller's own, from its
    ``prepare``; zeros for a controller written in Python, which is reset instead)."""
    B = len(cases)
    parts, foreign = [], []
    for c, lo, hi in leaves(controller, B):
        if isinstance(c, SpeedController):
            parts.append((lo, hi, c.prepare(cases[lo:hi], h)))
        else:
            foreign.append((c, lo, hi))
    ctrl = K.records(K.CONTROLLER_DTYPE, B)
    obs = K.records(K.OBSERVER_DTYPE, B)
    rows = max([1] + [rec.ops.shape[3] for _, _, rec in parts])
    ops = np.zeros((B, 2, 3, rows))
    mask = np.zeros(B, dtype=np.bool_)
    for lo, hi, rec in parts:
        ctrl[lo:hi], obs[lo:hi] = rec.ctrl, rec.obs
        ops[lo:hi, :, :, :rec.ops.shape[3]] = rec.ops
        mask[lo:hi] = True
    for c, lo, hi in foreign:
        c.reset(hi - lo, h)
    return ctrl, obs, ops, mask, foreign


def _prepare(cases, controller, grid_step, ride, store_signals) -> _Loop:
    """Step 1: references, noise and disturbance, and every block's records."""
    B = len(cases)
    h = cases[0].h
    t = cases[0].times
    N = t.size
    vref, aref, profile, pos_range, end = _reference(cases, t, h)
    direction, x_end, stopped = _trip(vref, aref, profile, end)
    ext = np.zeros((B, 0))
    if any(c.disturbance is not None and c.disturbance.active for c in cases):
        ext = np.zeros((B, N))
        for r, c in enumerate(cases):
            if c.disturbance is not None:
                ext[r] = c.disturbance.torque(t)
    noise = np.zeros((B, 0))
    if any(c.noise is not None and c.noise.std > 0 for c in cases):
        noise = np.zeros((B, N))
        for r, c in enumerate(cases):
            if c.noise is not None:
                noise[r] = c.noise.sample(N)
    per_run = describe(controller, B)
    designs = [p[2] for p in per_run]

    plant = SampledPlant.prepare(cases, h, position_range=pos_range, grid_step=grid_step)
    ctrl, obs, ops, mask, foreign = _controller_records(cases, controller, h)
    runs = K.records(K.RUN_DTYPE, B)
    run = K.Fields(runs)
    run.ctrl, run.obs, run.plant = ctrl, obs, plant.records
    run.drive = Drive.prepare(cases, h)
    run.profile = profile
    m = K.Fields(runs["met"])
    # d_true on each controller's nominal model: the toolkit's, of its information level; a
    # controller written in Python, its design's sheave alone (the paper's)
    c = K.Fields(ctrl)
    m.a_nom = np.where(mask, c.a, [d.viscous_friction / d.sheave_inertia for d in designs])
    m.b_nom = np.where(mask, c.b, [d.control_gain for d in designs])
    m.g_nom = np.where(mask, c.gravity, 0.0)
    # time at the limit counts against whichever clips first: the drive or the controller
    limit = np.array([c.params.torque_limit for c in cases])
    m.sat_limit = np.minimum(limit, [d.torque_limit for d in designs])
    m.direction = direction
    m.jerk_end = int(math.floor(START_JERK_WINDOW / h + 1e-9))
    m.inv_h = 1.0 / h
    windows = np.array([oscillation_window(vref[q], aref[q], h) for q in range(vref.shape[0])],
                       dtype=np.int64)
    m.tail_start = windows[profile]
    ck = K.Fields(runs["chk"])
    ck.speed_bound = 3.0 * np.max(np.abs(vref), axis=1)[profile] + 1.0
    ck.pos_lo = -1.0
    L2s = np.array([c.params.car_rope_length_start for c in cases])
    ck.pos_hi = np.minimum(np.array([c.params.travel for c in cases]) + 1.0, L2s - 0.05)
    ck.stretch_bound = ROPE_STRETCH_BOUND
    ck.k = -1

    # log slots: every loop signal when stored (v_meas only with noise or an encoder), else
    # the car's speed and acceleration for the ride quality, else none
    if store_signals:
        seen = noise.shape[1] or any(c.drive.encoder_counts_per_rev for c in cases)
        kept = [n for n in K.LOGGED if n != "v_meas" or seen]
    elif ride:
        kept = ["v_car", "a_car"]
    else:
        kept = []
    slot = np.array([kept.index(n) if n in kept else -1 for n in K.LOGGED], dtype=np.int64)
    logs = np.empty((B, len(kept), N if kept else 0))
    return _Loop(list(cases), t, h, runs, ops, (plant.table, plant.dtable), (vref, aref),
                 (noise, ext), logs, slot, foreign, mask, per_run, x_end, stopped)


def _run(L: _Loop, progress) -> float:
    """Step 2: the time loop, compiled (or calling a Python controller at every sample)."""
    N = L.t.size
    t0 = _time.perf_counter()
    if not L.foreign:
        # one call for the whole run, or one per simulated second when progress is reported
        step = N if progress is None else max(1, int(round(1.0 / L.h)))
        # one run: no thread pool (faster, and keeps the process fork-safe for a sweep)
        run = K.run_serial if len(L.cases) == 1 else K.run_batch
        for k0 in range(0, N, step):
            k1 = min(N, k0 + step)
            run(k0, k1, L.runs, L.ops, L.tables, L.reference, L.inputs, L.logs, L.slot)
            if progress is not None:
                progress(f"simulated {L.t[k1 - 1]:.1f} s of {L.t[-1]:g} s "
                         f"({len(L.cases)} runs)")
        return _time.perf_counter() - t0
    _run_python(L, progress)
    return _time.perf_counter() - t0


def _run_python(L: _Loop, progress) -> None:
    """The time loop with a controller written in Python: the same per-sample kernels, the
    Python controllers' ``step`` in between."""
    B, N = len(L.cases), L.t.size
    v_s, v_m, u = np.empty(B), np.empty(B), np.empty(B)
    d_hat, s = np.zeros(B), np.zeros(B)
    alive = np.ones(B, dtype=np.bool_)
    vref, aref = (x[L.runs.profile] for x in L.reference)
    noise, ext = L.inputs
    report_every = max(1, int(round(1.0 / L.h)))
    with np.errstate(all="ignore"):
        for k in range(N):
            K.sample_measure(k, L.runs, noise, v_s, v_m)
            vr = np.ascontiguousarray(vref[:, k])
            ar = np.ascontiguousarray(aref[:, k])
            K.sample_control(L.runs, L.ops, L.mask, vr, ar, v_m, u, d_hat, s)
            for c, lo, hi in L.foreign:
                u[lo:hi] = c.step(float(L.t[k]), vr[lo:hi], ar[lo:hi], v_m[lo:hi].copy())
                last = getattr(c, "last", None) or {}
                d_hat[lo:hi] = last.get("d_hat", 0.0)
                s[lo:hi] = last.get("s", 0.0)
            K.sample_finish(k, alive, u, v_s, v_m, vr, d_hat, s, L.runs, L.tables, ext,
                            L.logs, L.slot)
            if progress is not None and (k + 1) % report_every == 0:
                progress(f"simulated {L.t[k]:.1f} s of {L.t[-1]:g} s ({B} runs)")


def _assemble(L: _Loop, on_divergence, ride, store_signals, elapsed) -> BatchResult:
    """Step 3: divergence messages, signals and metrics."""
    B = len(L.cases)
    names = [p[0] for p in L.per_run]
    chk_rec = L.runs["chk"]
    chk = K.Fields(chk_rec)
    diverged = chk.k >= 0
    messages: list[str | None] = [None] * B
    times: list[float | None] = [None] * B
    for r in np.flatnonzero(diverged):
        k = int(chk.k[r])
        t = k * L.h
        case = L.cases[r]
        who = (f"run {r} (case {case.name!r}, controller {names[r]!r})" if B > 1 else
               f"case {case.name!r}, controller {names[r]!r}")
        what = _what(int(chk.code[r]), float(chk.value[r]), chk_rec[r])
        messages[r] = f"{who}: {_cause(f'{what} at t = {t:.3f} s', L.h)}"
        times[r] = t
    if on_divergence == "raise" and diverged.any():
        first = min(np.flatnonzero(diverged), key=lambda r: (chk.k[r], r))
        raise SimulationDivergedError(messages[first], time=times[first])

    signals: dict[str, np.ndarray | None] = {n: None for n in K.LOGGED}
    for name, j in zip(K.LOGGED, L.slot, strict=True):
        if j >= 0:
            signals[name] = L.logs[:, j, :].T           # (N, B) view of the per-run rows
    if signals["v_meas"] is None and store_signals:
        signals["v_meas"] = signals["v_sheave"]
    N = L.t.size
    vref, aref = L.reference
    profile = L.runs.profile
    if vref.shape[0] == 1:      # one profile: a read-only broadcast view, no (N, B) memory
        signals["v_ref"] = np.broadcast_to(vref[0][:, None], (N, B))
        signals["a_ref"] = np.broadcast_to(aref[0][:, None], (N, B))
    else:
        signals["v_ref"] = vref[profile].T
        signals["a_ref"] = aref[profile].T

    m = K.Fields(L.runs["met"])
    n = np.maximum(m.n, 1)
    tail_n = np.where(m.tail_start >= 0, m.n - m.tail_start, 0).astype(float)
    with np.errstate(all="ignore"):
        values = {
            "mae": m.sum_abs_e / n, "rmse": np.sqrt(m.sum_sq_e / n),
            "car_mae": m.sum_abs_ec / n, "car_rmse": np.sqrt(m.sum_sq_ec / n),
            "max_error": np.array(m.max_e), "final_error": np.array(m.final_e),
            "peak_torque": np.array(m.max_u), "torque_variation": np.array(m.tv),
            "saturated_fraction": m.n_sat / n,
            "disturbance_rmse": np.sqrt(m.sum_sq_d / n),
            "rollback": np.array(m.rollback) + 0.0,          # no -0.0 at rest
            "stop_error": np.where(L.stopped, np.abs(m.final_x - L.x_end), np.nan),
            "start_jerk": np.array(m.start_jerk),
            "oscillation": np.where(tail_n >= 2.0,
                                    np.sqrt(m.tail_m2 / np.maximum(tail_n, 1.0)), np.nan),
        }
        if ride:
            values.update(ride_metrics(L.t, signals["a_car"], signals["v_car"], L.cases,
                                       diverged))
        for v in values.values():
            v[diverged] = np.nan
    values["diverged"] = diverged.astype(float)
    # in the order of the one list of metrics, every one of it (the ride's when computed)
    metrics = {q.name: values.pop(q.name) for q in METRICS if ride or q.source != "ride"}
    if values:
        raise RuntimeError(f"metrics outside the list of metrics: {sorted(values)}")
    if not store_signals:
        signals = {k: v for k, v in signals.items() if k in ("v_ref", "a_ref")}
    return BatchResult(L.t, signals, metrics, diverged, messages, times, L.cases, names,
                       [p[1] for p in L.per_run], [p[2] for p in L.per_run], elapsed,
                       information=[p[3] for p in L.per_run])


def simulate_batch(cases: Sequence[Case], controller, *, on_divergence: str = "raise",
                   grid_step: float = DEFAULT_GRID_STEP, ride: bool = True,
                   store_signals: bool = True,
                   progress: Callable[[str], None] | None = None) -> BatchResult:
    """Simulate ``B = len(cases)`` closed loops in one time loop.

    The runs are independent: the compiled loop runs them in parallel (``numba.prange``),
    each from its own records, so a batch equals its runs one by one bit for bit.

    Parameters
    ----------
    cases : sequence of Case
        One per run; they may differ in payload, profile, elevator parameters, external
        torque and noise, but must share ``h`` and ``duration``.
    controller : SpeedController, ControllerGroup or Block
        The controller of every run (gains may be (B,) arrays), or a group of them. A
        toolkit controller gives its records (``prepare(cases, h)``) and is not changed; any
        other object with the :class:`~.groups.Block` interface is reset to its runs and
        stepped from Python, in a slower path.
    on_divergence : {"raise", "mark"}
        ``raise``: :class:`~elevator_analysis.errors.SimulationDivergedError` naming the run,
        the time and the likely cause (the earliest divergence of the batch). ``mark``:
        stop that run, set its signals from the divergence on and its metrics to NaN, flag
        it (``result.diverged``, ``metrics["diverged"] = 1``) and go on.
    grid_step : float
        Stiffness-grid spacing in ``ln(L1/L2)``
        (:class:`~elevator_analysis.model.plant.SampledPlant`).
    ride : bool
        Compute the ride-quality metrics (``ride_*``; about 2 ms per run).
    store_signals : bool
        Keep the ``(N, B)`` signals (default). ``False`` keeps only the metrics (and the car
        speed and acceleration when ``ride``): for large sweeps. The metrics are the same
        bit for bit either way.
    progress : callable, optional
        Called with a message every second of simulated time.

    Returns
    -------
    BatchResult
        A sequence of :class:`SimulationResult` (``batch[i]``) with ``(N, B)`` signals.

    Raises
    ------
    ValueError
        For no cases, cases of different ``h`` or ``duration``, or a bad ``on_divergence``.
    SimulationDivergedError
        When a run diverges and ``on_divergence="raise"``.

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> cases = [Case("a", payload=p, h=2e-3, duration=1.0) for p in (0.0, 325.0)]
    >>> batch = simulate_batch(cases, controller("fosmc-obs"), ride=False)
    >>> len(batch), batch[1].torque.shape
    (2, (501,))
    """
    cases = _check_cases(cases, on_divergence)
    loop = _prepare(cases, controller, grid_step, ride, store_signals)
    elapsed = _run(loop, progress)
    return _assemble(loop, on_divergence, ride, store_signals, elapsed)


def simulate(case: Case, controller, **kwargs) -> SimulationResult:
    """Simulate one closed loop: ``simulate_batch([case], controller, **kwargs)[0]``.

    Parameters
    ----------
    case : Case
        What to simulate.
    controller : SpeedController, ControllerGroup or Block
        As :func:`simulate_batch` takes it (not changed, unless written in Python).
    **kwargs
        See :func:`simulate_batch` (``on_divergence``, ``grid_step``, ``ride``, ``progress``).

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> r = simulate(Case("demo", payload=325.0, h=2e-3, duration=4.0), controller("fosmc"))
    >>> sorted(r.signals)[:4]
    ['a_car', 'a_ref', 'a_sheave', 'car_error']
    """
    return simulate_batch([case], controller, **kwargs)[0]


def warm_up() -> None:
    """Compile (or load from the disk cache) the single-run time loop in this process.

    A sweep calls it before it starts its worker processes, so that they load the compiled
    code from the cache instead of each compiling it at once. It runs one 10 ms closed loop
    (one run: no thread pool is started, so the process stays fork-safe).

    Examples
    --------
    >>> warm_up()
    """
    from elevator_analysis.controllers.factory import controller

    simulate(Case("warm-up", h=1e-3, duration=0.01), controller("fosmc-obs"), ride=False)
