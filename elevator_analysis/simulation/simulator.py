"""The sampled-data simulator: one time loop for B closed loops of any speed controller.

Sample ``k`` at ``t_k = k h`` (spec §1, TEAM interface):

1. measure the rim speed ``v_k = R θ̇_k`` (plus the case's seeded noise);
2. the controller (with its observer) computes the saturated torque ``u_k``;
3. the drive limits it to the true plant's ``±torque_limit``;
4. the physical plant holds ``u_k`` and ``T_load,k = T_g + T_f(θ̇_k) + T_ext(t_k)`` over
   ``[t_k, t_{k+1}]`` (exact ZOH, :class:`~elevator_analysis.model.plant.SampledPlant`).

The run starts at rest at brake release: ropes at their static stretch (δ = 0). The case's
:class:`~elevator_analysis.simulation.drive.Drive` adds the encoder to step 1 and the computation
delay
and current-loop lag to step 3; a drive with a lag or a delay holds the weighed load's
pre-torque before the first sample (the ideal default drive applies the first command at
once, so nothing is held).

:func:`simulate_batch` runs ``B = len(cases)`` loops at once with parameters that differ from
run to run; :func:`simulate` is ``simulate_batch([case], controller)[0]`` (one code path).
:class:`ControllerGroup` runs several controllers over slices of one batch, and
:func:`compare` uses it to run the paper's 4 cases × 3 controllers in a single time loop.

Examples
--------
>>> from elevator_analysis.simulation.cases import paper_cases
>>> from elevator_analysis.controllers.factory import controller
>>> res = simulate(paper_cases(h=2e-3)[1], controller("pismc"))
>>> res.metrics["rmse"] < 0.05, res.signals["torque"][1]
(True, 'N·m')
"""

from __future__ import annotations

import math
import os
import time as _time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

import elevator_analysis._kernels as K
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.controllers.speed import PI, SpeedController
from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import DEFAULT_GRID_STEP, SampledPlant
from elevator_analysis.simulation._metrics import ride_metrics
from elevator_analysis.simulation.cases import Case, Disturbance, Noise, paper_cases
from elevator_analysis.simulation.results import (
    LOOP_SIGNALS,
    BatchResult,
    ComparisonResult,
    SimulationResult,
)

__all__ = [
    "Case", "Disturbance", "Noise", "paper_cases",
    "simulate", "simulate_batch", "compare", "ControllerGroup", "comparison_rows",
    "reductions", "Block",
    "SimulationResult", "BatchResult", "ComparisonResult", "ROPE_STRETCH_BOUND", "CHECK_EVERY",
]

assert K.LOGGED == LOOP_SIGNALS, "the loop's log slots must be sim_result.SIGNALS' loop signals"

ROPE_STRETCH_BOUND = 0.25
"""|δ| [m] beyond which a run counts as diverged: about 6× the static stretch of a fully
loaded car on the 65 m rope (4.4 cm), far beyond any physical rope (it would have broken or
gone slack long before)."""

START_JERK_WINDOW = 0.5
"""The ``start_jerk`` metric is the peak car jerk over ``t ≤ START_JERK_WINDOW`` [s] (issue 15)."""

CHECK_EVERY = 1
"""Samples between two divergence checks: the compiled loop checks every sample, so a
divergence is located at its exact sample."""


@runtime_checkable
class Block(Protocol):
    """A speed controller block of the closed loop: what :func:`simulate_batch` requires.

    A controller of your own needs exactly these two methods. The toolkit's controllers
    (:class:`~elevator_analysis.controllers.speed.SpeedController`) also run in the compiled loop;
    any other block runs in a slower path that calls its :meth:`step` from Python at every
    sample (about 10 µs per sample and controller, plus the step itself). Optional
    attributes, read when present: ``name`` (str, default the class name), ``design`` (the
    :class:`~elevator_analysis.model.params.ElevatorParams` of the nominal model used for
    ``d_true``; default nominal), ``gains`` (a mapping or an object with ``to_dict()``,
    default ``{}``) and ``last`` (a dict with ``"s"`` and ``"d_hat"``, (B,) arrays after each
    step; default zeros).

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> isinstance(controller("fosmc"), Block)
    True
    """

    def reset(self, batch_size: int, h: float) -> None:
        """Start ``batch_size`` independent loops sampled every ``h`` [s]."""

    def step(self, t: float, v_ref, a_ref, v_meas):
        """Torque [N·m] (B,) for the sample at ``t`` [s] from the (B,) reference speed [m/s],
        acceleration [m/s²] and measured rim speed [m/s]."""


# ---------------------------------------------------------------- controller group
class ControllerGroup:
    """Several controllers acting on consecutive slices of one batch.

    It implements the closed-loop controller interface, so :func:`simulate_batch` can run,
    say, FOSMC + observer, FOSMC and PISMC side by side in one time loop.

    Parameters
    ----------
    parts : sequence of (controller, int)
        Each controller with the number of consecutive runs it drives.

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> g = ControllerGroup([(controller("fosmc"), 2), (controller("pismc"), 1)])
    >>> g.reset(3, 1e-3)
    >>> g.step(0.0, np.zeros(3), np.zeros(3), np.zeros(3)).shape
    (3,)
    """

    name = "group"

    def __init__(self, parts):
        self.parts = [(c, int(n)) for c, n in parts]
        if not self.parts or any(n < 1 for _, n in self.parts):
            raise ValueError("parts must be a non-empty list of (controller, count >= 1)")
        self.size = sum(n for _, n in self.parts)
        self.slices = []
        start = 0
        for _, n in self.parts:
            self.slices.append(slice(start, start + n))
            start += n
        self.design = getattr(self.parts[0][0], "design", None)
        self.gains = None
        self.last: dict[str, np.ndarray] = {}

    def reset(self, batch_size: int, h: float) -> None:
        """Reset every member on its slice; ``batch_size`` must equal the total count.

        Parameters
        ----------
        batch_size : int
            Number of runs, equal to the group's total count.
        h : float
            Sample period [s].
        """
        if batch_size != self.size:
            raise ValueError(f"the controller group drives {self.size} runs, got a batch "
                             f"of {batch_size}")
        for c, n in self.parts:
            c.reset(n, h)
        self.last = {"s": np.zeros(self.size), "d_hat": np.zeros(self.size),
                     "torque_unsat": np.zeros(self.size)}

    def step(self, t, v_ref, a_ref, v_meas):
        """Step every member on its slice and gather torques and ``last`` signals.

        Parameters
        ----------
        t : float
            Sample time [s].
        v_ref : array_like
            Reference speed [m/s], (B,) or scalar.
        a_ref : array_like
            Reference acceleration [m/s²], (B,) or scalar.
        v_meas : array_like
            Measured rim speed [m/s], (B,) or scalar.

        Returns
        -------
        numpy.ndarray
            Torque commands [N·m], shape (B,).
        """
        B = self.size

        def batch(x):
            return np.broadcast_to(np.asarray(x, dtype=float), (B,))

        v_ref, a_ref, v_meas = batch(v_ref), batch(a_ref), batch(v_meas)
        u = np.empty(B)
        for (c, _), sl in zip(self.parts, self.slices, strict=True):
            u[sl] = c.step(t, v_ref[sl], a_ref[sl], v_meas[sl])
        self.last["torque_unsat"][:] = u      # kept for a foreign member that reports none
        self.sync_last()
        return u

    def sync_last(self) -> None:
        """The group's :attr:`last` from its members' (after :meth:`step` or a simulation)."""
        for (c, _), sl in zip(self.parts, self.slices, strict=True):
            for key, value in getattr(c, "last", {}).items():
                if key in self.last:
                    self.last[key][sl] = value

    def per_run(self) -> list[tuple[str, dict, object]]:
        """``(name, gains dict, design)`` of each run's controller.

        Returns
        -------
        list of tuple
            One ``(name, gains, design)`` per run, in batch order.
        """
        out = []
        for c, n in self.parts:
            out.extend(_describe(c, n))
        return out


def _leaves(c, n: int, offset: int = 0) -> list[tuple[Any, int, int]]:
    """The controllers of ``c`` driving ``n`` runs from ``offset`` (a group's members,
    recursively) as ``(c, lo, hi)``."""
    if isinstance(c, ControllerGroup):
        out = []
        for (m, count), sl in zip(c.parts, c.slices, strict=True):
            out.extend(_leaves(m, count, offset + sl.start))
        return out
    return [(c, offset, offset + n)]


def _describe(c, n: int) -> list[tuple[str, dict, object]]:
    """Per-run (name, gains, design) of a controller driving ``n`` runs."""
    if isinstance(c, ControllerGroup):
        return c.per_run()
    gains = getattr(c, "gains", None)
    gains = gains.to_dict() if callable(getattr(gains, "to_dict", None)) else dict(gains or {})
    observer = getattr(c, "observer", None)
    if observer is not None:
        gains = dict(gains, **{f"observer_{k}": v for k, v in observer.gains.to_dict().items()})
    name = getattr(c, "name", None) or type(c).__name__
    design = getattr(c, "design", None) or ElevatorParams()
    rows = []
    for i in range(n):
        g = {k: (v[i] if isinstance(v, list | np.ndarray) and len(v) == n else v)
             for k, v in gains.items()}
        rows.append((name, g, design))
    return rows


# ------------------------------------------------------------------------ batch loop
def _reference(cases: Sequence[Case], t: np.ndarray):
    """Distinct references ``(P, N)`` of speed and acceleration, each run's index into them,
    and the car position range (B, 2) of each run's profile."""
    which: dict[int, int] = {}
    uniq = []
    col = np.empty(len(cases), dtype=np.int64)
    for r, c in enumerate(cases):
        key = id(c.profile)
        if key not in which:
            which[key] = len(uniq)
            uniq.append(c.profile)
        col[r] = which[key]
    V = np.array([np.asarray(p.velocity(t), dtype=float) for p in uniq])
    A = np.array([np.asarray(p.acceleration(t), dtype=float) for p in uniq])
    rng = np.empty((len(uniq), 2))
    for j, p in enumerate(uniq):
        if callable(getattr(p, "position", None)):
            pos = np.asarray(p.position(t), dtype=float)
        else:
            v = V[j]
            pos = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        rng[j] = pos.min(), pos.max()
    return np.ascontiguousarray(V), np.ascontiguousarray(A), col, rng[col]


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


@dataclass
class _Loop:
    """Everything one batched time loop works on (:func:`_prepare` → :func:`_run`)."""

    cases: list
    t: np.ndarray
    h: float
    vref: np.ndarray
    aref: np.ndarray
    profile: np.ndarray
    plant: SampledPlant
    leaves: list
    foreign: list
    mask: np.ndarray
    ctrl: np.recarray
    obs: np.recarray
    ops: np.ndarray
    nexp: np.ndarray
    nrows: np.ndarray
    drive: np.recarray
    met: np.recarray
    chk: np.recarray
    noise: np.ndarray
    ext: np.ndarray
    logs: np.ndarray
    slot: np.ndarray
    per_run: list
    x_end: np.ndarray
    stopped: np.ndarray


def _trip(cases, t, vref, aref, profile):
    """Each run's travel direction (±1), its reference's end position [m] at the last sample
    and whether the reference has stopped by then (for ``rollback`` and ``stop_error``)."""
    B = len(cases)
    direction = np.ones(B)
    x_end = np.empty(B)
    stopped = np.empty(B, dtype=bool)
    for r, c in enumerate(cases):
        v = vref[profile[r]]
        if callable(getattr(c.profile, "position", None)):
            end = float(np.asarray(c.profile.position(t[-1:]), dtype=float)[-1])
        else:
            end = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))
        x_end[r] = end
        direction[r] = -1.0 if end < 0.0 else 1.0
        stopped[r] = v[-1] == 0.0 and aref[profile[r]][-1] == 0.0
    return direction, x_end, stopped


def _drive_records(cases, h: float, limit: np.ndarray) -> np.recarray:
    """The batch's drive records (:data:`._kernels.DRIVE_DTYPE`) from each case's
    :class:`~elevator_analysis.simulation.drive.Drive`; the held pre-torque fills the lag and the
    delay line (brake release at t = 0)."""
    B = len(cases)
    rec = K.records(K.DRIVE_DTYPE, B)
    rec.limit = limit
    for r, c in enumerate(cases):
        d = c.drive
        if d.is_ideal:
            continue          # the paper's drive: saturation only (pre-torque acts on nothing)
        held = min(max(d.held_torque(c.params), -limit[r]), limit[r])
        rec.u_applied[r] = held
        if d.encoder_counts_per_rev:
            N = float(d.encoder_counts_per_rev)
            rec.counts_per_rad[r] = N / (2.0 * math.pi)
            rec.speed_quantum[r] = c.params.sheave_radius * (2.0 * math.pi / N) / h
            if d.speed_estimator == "filtered":
                rec.filter_a[r] = math.exp(-h / d.speed_filter_time_constant)
        if d.torque_time_constant > 0.0:
            a = d.lag_factor(h)
            rec.has_lag[r] = 1
            rec.lag_a[r] = a
            rec.lag_mean[r] = d.torque_time_constant * (1.0 - a) / h
            rec.lag_y[r] = held
        rec.delay[r] = d.delay_samples
        rec.line[r, :] = held
    return rec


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


def _controller_records(leaves, B: int):
    """The batch's controller records: the toolkit controllers' own, zeros for the others."""
    ctrl = K.records(K.CONTROLLER_DTYPE, B)
    obs = K.records(K.OBSERVER_DTYPE, B)
    rows = max([1] + [c.kernel_records()[2].shape[3] for c, _, _ in leaves
                      if isinstance(c, SpeedController)])
    ops = np.zeros((B, 2, 3, rows))
    nexp = np.zeros((B, 2), dtype=np.int64)
    nrows = np.zeros((B, 2), dtype=np.int64)
    mask = np.zeros(B, dtype=np.bool_)
    foreign = []
    for c, lo, hi in leaves:
        if isinstance(c, SpeedController):
            cr, orec, op, ne, nr = c.kernel_records()
            ctrl[lo:hi], obs[lo:hi] = cr, orec
            ops[lo:hi, :, :, :op.shape[3]] = op
            nexp[lo:hi], nrows[lo:hi] = ne, nr
            mask[lo:hi] = True
        else:
            foreign.append((c, lo, hi))
    return ctrl, obs, ops, nexp, nrows, mask, foreign


def _prepare(cases, controller, grid_step, ride, store_signals) -> _Loop:
    """Step 1: references, plant tables, noise and disturbance, controller and loop records."""
    B = len(cases)
    h = cases[0].h
    t = cases[0].times
    N = t.size
    vref, aref, profile, pos_range = _reference(cases, t)
    direction, x_end, stopped = _trip(cases, t, vref, aref, profile)
    plant = SampledPlant([c.params for c in cases], h, pos_range, grid_step)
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
    per_run = _describe(controller, B)
    designs = [p[2] for p in per_run]

    # the controllers: the PI's load-weighing signal is each run's weighed payload
    leaves = _leaves(controller, B)
    for c, lo, hi in leaves:
        if isinstance(c, PI):
            c.weighed_payload = np.array([cases[r].drive.weighed_payload(cases[r].params)
                                          for r in range(lo, hi)])
    controller.reset(B, h)
    plant.reset()
    ctrl, obs, ops, nexp, nrows, mask, foreign = _controller_records(leaves, B)
    for c, lo, hi in leaves:      # observers preset from the weighed load (issue 15)
        if isinstance(c, SpeedController) and c.observer is not None:
            b = c.design.control_gain
            for r in range(lo, hi):
                d = cases[r].drive
                if d.observer_pre_torque:
                    obs.d_hat[r] = -b * d.weighed_torque(cases[r].params)

    limit = np.array([c.params.torque_limit for c in cases])
    drive = _drive_records(cases, h, limit)
    met = K.records(K.METRICS_DTYPE, B)
    m = K.Fields(met)
    m.a_nom = [d.viscous_friction / d.sheave_inertia for d in designs]
    m.b_nom = [d.control_gain for d in designs]
    # time at the limit counts against whichever clips first: the drive or the controller
    m.sat_limit = np.minimum(limit, [d.torque_limit for d in designs])
    m.direction = direction
    m.jerk_end = int(math.floor(START_JERK_WINDOW / h + 1e-9))
    m.inv_h = 1.0 / h
    chk = K.records(K.CHECK_DTYPE, B)
    ck = K.Fields(chk)
    ck.speed_bound = 3.0 * np.max(np.abs(vref), axis=1)[profile] + 1.0
    ck.pos_lo = -1.0
    ck.pos_hi = np.minimum(np.array([c.params.travel for c in cases]) + 1.0, plant.L2s - 0.05)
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
    return _Loop(list(cases), t, h, vref, aref, profile, plant, leaves, foreign, mask, ctrl,
                 obs, ops, nexp, nrows, drive, met, chk, noise, ext, logs, slot, per_run,
                 x_end, stopped)


def _run(L: _Loop, progress) -> float:
    """Step 2: the time loop, compiled (or calling a Python controller at every sample)."""
    N = L.t.size
    rec, z, zn, table, dtable = L.plant.kernel_arrays()
    t0 = _time.perf_counter()
    if not L.foreign:
        # one call for the whole run, or one per simulated second when progress is reported
        step = N if progress is None else max(1, int(round(1.0 / L.h)))
        # one run: no thread pool (faster, and keeps the process fork-safe for a sweep)
        run = K.run_serial if len(L.cases) == 1 else K.run_batch
        for k0 in range(0, N, step):
            k1 = min(N, k0 + step)
            run(k0, k1, L.ctrl, L.obs, L.ops, L.nexp, L.nrows, rec, z, zn, table,
                        dtable, L.drive, L.met, L.chk, L.vref, L.aref, L.profile, L.noise,
                        L.ext, L.logs, L.slot)
            if progress is not None:
                progress(f"simulated {L.t[k1 - 1]:.1f} s of {L.t[-1]:g} s "
                         f"({len(L.cases)} runs)")
        return _time.perf_counter() - t0
    _run_python(L, progress, rec, z, zn, table, dtable)
    return _time.perf_counter() - t0


def _run_python(L: _Loop, progress, rec, z, zn, table, dtable) -> None:
    """The time loop with a controller written in Python: the same per-sample kernels, the
    Python controllers' ``step`` in between."""
    B, N = len(L.cases), L.t.size
    v_s, v_m, u = np.empty(B), np.empty(B), np.empty(B)
    d_hat, s = np.zeros(B), np.zeros(B)
    alive = np.ones(B, dtype=np.bool_)
    vref, aref = L.vref[L.profile], L.aref[L.profile]
    report_every = max(1, int(round(1.0 / L.h)))
    with np.errstate(all="ignore"):
        for k in range(N):
            K.sample_measure(k, rec, L.drive, z, L.noise, v_s, v_m)
            vr = np.ascontiguousarray(vref[:, k])
            ar = np.ascontiguousarray(aref[:, k])
            K.sample_control(L.ctrl, L.obs, L.ops, L.nexp, L.nrows, L.mask, vr, ar, v_m,
                             L.drive, u, d_hat, s)
            for c, lo, hi in L.foreign:
                u[lo:hi] = c.step(float(L.t[k]), vr[lo:hi], ar[lo:hi], v_m[lo:hi].copy())
                last = getattr(c, "last", None) or {}
                d_hat[lo:hi] = last.get("d_hat", 0.0)
                s[lo:hi] = last.get("s", 0.0)
            K.sample_finish(k, alive, u, v_s, v_m, vr, d_hat, s, rec, z, zn, table, dtable,
                            L.drive, L.met, L.chk, L.ext, L.logs, L.slot)
            if progress is not None and (k + 1) % report_every == 0:
                progress(f"simulated {L.t[k]:.1f} s of {L.t[-1]:g} s ({B} runs)")


def _assemble(L: _Loop, controller, on_divergence, ride, store_signals,
              elapsed) -> BatchResult:
    """Step 3: divergence messages, signals, metrics, and the controllers' final state."""
    B = len(L.cases)
    names = [p[0] for p in L.per_run]
    chk = K.Fields(L.chk)
    diverged = chk.k >= 0
    messages: list[str | None] = [None] * B
    times: list[float | None] = [None] * B
    for r in np.flatnonzero(diverged):
        k = int(chk.k[r])
        t = k * L.h
        case = L.cases[r]
        who = (f"run {r} (case {case.name!r}, controller {names[r]!r})" if B > 1 else
               f"case {case.name!r}, controller {names[r]!r}")
        what = _what(int(chk.code[r]), float(chk.value[r]), L.chk[r])
        messages[r] = f"{who}: {_cause(f'{what} at t = {t:.3f} s', L.h)}"
        times[r] = t
    if on_divergence == "raise" and diverged.any():
        first = min(np.flatnonzero(diverged), key=lambda r: (chk.k[r], r))
        raise SimulationDivergedError(messages[first], time=times[first])

    # the controllers keep the state of their runs (their ``last`` is the last sample)
    for c, lo, hi in L.leaves:
        if isinstance(c, SpeedController):
            c.load_records(L.ctrl[lo:hi], L.obs[lo:hi], L.ops[lo:hi])
    if isinstance(controller, ControllerGroup):
        controller.sync_last()

    signals: dict[str, np.ndarray | None] = {n: None for n in K.LOGGED}
    for name, j in zip(K.LOGGED, L.slot, strict=True):
        if j >= 0:
            signals[name] = L.logs[:, j, :].T           # (N, B) view of the per-run rows
    if signals["v_meas"] is None and store_signals:
        signals["v_meas"] = signals["v_sheave"]
    N = L.t.size
    if L.vref.shape[0] == 1:     # one profile: a read-only broadcast view, no (N, B) memory
        signals["v_ref"] = np.broadcast_to(L.vref[0][:, None], (N, B))
        signals["a_ref"] = np.broadcast_to(L.aref[0][:, None], (N, B))
    else:
        signals["v_ref"] = L.vref[L.profile].T
        signals["a_ref"] = L.aref[L.profile].T

    m = K.Fields(L.met)
    n = np.maximum(m.n, 1)
    with np.errstate(all="ignore"):
        metrics = {
            "mae": m.sum_abs_e / n, "rmse": np.sqrt(m.sum_sq_e / n),
            "car_mae": m.sum_abs_ec / n, "car_rmse": np.sqrt(m.sum_sq_ec / n),
            "max_error": np.array(m.max_e), "final_error": np.array(m.final_e),
            "peak_torque": np.array(m.max_u), "torque_variation": np.array(m.tv),
            "saturated_fraction": m.n_sat / n,
            "disturbance_rmse": np.sqrt(m.sum_sq_d / n),
            "rollback": np.array(m.rollback) + 0.0,          # no -0.0 at rest
            "stop_error": np.where(L.stopped, np.abs(m.final_x - L.x_end), np.nan),
            "start_jerk": np.array(m.start_jerk),
        }
        if ride:
            metrics.update(ride_metrics(L.t, signals["a_car"], signals["v_car"], L.cases,
                                        diverged))
        for v in metrics.values():
            v[diverged] = np.nan
    metrics["diverged"] = diverged.astype(float)
    if not store_signals:
        signals = {k: v for k, v in signals.items() if k in ("v_ref", "a_ref")}
    return BatchResult(L.t, signals, metrics, diverged, messages, times, L.cases, names,
                       [p[1] for p in L.per_run], [p[2] for p in L.per_run], elapsed,
                       backend="numba")


def _deprecated_backend(backend) -> None:
    if backend is not None:
        warnings.warn("backend= is deprecated and ignored: the laws always run compiled by "
                      "numba (NUMBA_DISABLE_JIT=1 runs them as Python)", DeprecationWarning,
                      stacklevel=3)
    elif os.environ.get("ELEVATOR_ANALYSIS_BACKEND"):
        warnings.warn("ELEVATOR_ANALYSIS_BACKEND is deprecated and ignored: the laws always "
                      "run compiled by numba", DeprecationWarning, stacklevel=3)


def simulate_batch(cases: Sequence[Case], controller, *, on_divergence: str = "raise",
                   grid_step: float = DEFAULT_GRID_STEP, ride: bool = True,
                   store_signals: bool = True,
                   progress: Callable[[str], None] | None = None,
                   backend: str | None = None) -> BatchResult:
    """Simulate ``B = len(cases)`` closed loops in one time loop.

    The runs are independent: the compiled loop runs them in parallel (``numba.prange``),
    each from its own records, so a batch equals its runs one by one bit for bit.

    Parameters
    ----------
    cases : sequence of Case
        One per run; they may differ in payload, profile, elevator parameters, external
        torque and noise, but must share ``h`` and ``duration``.
    controller : SpeedController, ControllerGroup or Block
        Reset to ``B`` runs before the loop (gains may be (B,) arrays). Any object with the
        :class:`Block` interface runs, in a slower path that calls it from Python.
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
    backend : str, optional
        Deprecated and ignored (a ``DeprecationWarning``): the laws always run compiled.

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
    _deprecated_backend(backend)
    cases = _check_cases(cases, on_divergence)
    loop = _prepare(cases, controller, grid_step, ride, store_signals)
    elapsed = _run(loop, progress)
    return _assemble(loop, controller, on_divergence, ride, store_signals, elapsed)


def simulate(case: Case, controller, **kwargs) -> SimulationResult:
    """Simulate one closed loop: ``simulate_batch([case], controller, **kwargs)[0]``.

    Parameters
    ----------
    case : Case
        What to simulate.
    controller : SpeedController
        Reset before the run.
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


def compare(cases: Mapping | Sequence[Case] | None = None,
            names: Sequence[str] = CONTROLLER_NAMES, *,
            controllers: Mapping[str, object] | None = None, **kwargs
            ) -> ComparisonResult:
    """Run every case with every controller in **one** time loop.

    Parameters
    ----------
    cases : mapping or sequence of Case, optional
        Default :func:`paper_cases`. The keys of a mapping (else the case names) label the
        results.
    names : sequence of str
        Controllers by name (:func:`elevator_analysis.controllers.factory.controller`).
    controllers : mapping name → controller, optional
        Use these controller objects instead of building them by name.
    **kwargs
        Passed to :func:`simulate_batch`.

    Returns
    -------
    ComparisonResult
        A ``dict`` ``{(case_key, controller_name): SimulationResult}`` in case-major order,
        with ``.plot()``, ``.to_pandas()`` and ``.to_csv()``.

    Examples
    --------
    >>> res = compare(paper_cases(h=5e-3, duration=2.0), ride=False)
    >>> sorted({name for _, name in res})
    ['fosmc', 'fosmc-obs', 'pi', 'pismc', 'pismc-obs']
    """
    if cases is None:
        cases = paper_cases()
    if isinstance(cases, Mapping):
        keys, case_list = list(cases), list(cases.values())
    else:
        case_list = list(cases)
        keys = [c.name for c in case_list]
    if controllers is None:
        from elevator_analysis.controllers.factory import controller as make

        controllers = {n: make(n) for n in names}
    else:
        names = list(controllers)
    n = len(case_list)
    group = ControllerGroup([(controllers[name], n) for name in names])
    batch = simulate_batch(case_list * len(names), group, **kwargs)
    out = ComparisonResult()
    for ci, key in enumerate(keys):
        for ni, name in enumerate(names):
            out[(key, name)] = batch[ni * n + ci]
    return out


def comparison_rows(results: Mapping[tuple, SimulationResult]) -> list[dict]:
    """``[{"case", "controller", "mae", "rmse", "car_mae", "car_rmse", "peak_torque", …}]``.

    Errors in m/s, torques in N·m, ``rollback`` and ``stop_error`` in m, ``start_jerk`` in
    m/s³; one row per ``(case, controller)`` of :func:`compare`.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}``, as :func:`compare` returns.

    Returns
    -------
    list of dict
        One row per ``(case, controller)``, in the order of ``results``.

    Examples
    --------
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ["fosmc", "pi"], ride=False)
    >>> [(r["case"], r["controller"]) for r in comparison_rows(res)]
    [(1, 'fosmc'), (1, 'pi')]
    """
    rows = []
    for (case, name), r in results.items():
        m = r.metrics
        rows.append({"case": case, "controller": name,
                     **{k: m[k] for k in ("mae", "rmse", "car_mae", "car_rmse",
                                          "peak_torque", "torque_variation",
                                          "saturated_fraction", "rollback", "stop_error",
                                          "start_jerk")},
                     "diverged": r.diverged})
    return rows


def reductions(results: Mapping[tuple, SimulationResult], ours: str = "fosmc-obs",
               benchmarks: Sequence[str] = ("fosmc", "pismc")) -> list[dict]:
    """Our reductions [%] of MAE and RMSE of ``ours`` against each benchmark, per case.

    Rows ``{"case", "metric", "versus", "ours", "paper"}`` with ``paper`` the paper's value
    (:data:`~elevator_analysis.simulation.cases.PAPER_REDUCTIONS`) for the paper's cases 1–4, else
    None.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}``, as :func:`compare` returns.
    ours : str
        The controller whose reductions are reported.
    benchmarks : sequence of str
        The controllers it is compared against.

    Returns
    -------
    list of dict
        One row per case, metric and benchmark.

    Examples
    --------
    >>> res = compare(paper_cases(h=5e-3, duration=2.0), ride=False)
    >>> rows = reductions(res)
    >>> rows[0]["case"], rows[0]["metric"], rows[0]["versus"], rows[0]["paper"]
    (1, 'mae', 'fosmc', 32.71)
    """
    from elevator_analysis.simulation.cases import PAPER_REDUCTIONS
    from elevator_analysis.simulation.metrics import reduction_percent

    cases = list(dict.fromkeys(case for case, _ in results))
    rows = []
    for case in cases:
        if (case, ours) not in results:
            continue
        for metric in ("mae", "rmse"):
            for other in benchmarks:
                if (case, other) not in results:
                    continue
                value = reduction_percent(results[(case, ours)].metrics[metric],
                                          results[(case, other)].metrics[metric])
                paper = PAPER_REDUCTIONS.get(case, {}).get((metric, other))
                rows.append({"case": case, "metric": metric, "versus": other,
                             "ours": value, "paper": paper})
    return rows
