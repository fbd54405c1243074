"""The sampled-data simulator: one time loop for B closed loops of any speed controller.

Sample ``k`` at ``t_k = k h`` (spec §1, TEAM interface):

1. measure the rim speed ``v_k = R θ̇_k`` (plus the case's seeded noise);
2. the controller (with its observer) computes the saturated torque ``u_k``;
3. the drive limits it to the true plant's ``±torque_limit``;
4. the physical plant holds ``u_k`` and ``T_load,k = T_g + T_f(θ̇_k) + T_ext(t_k)`` over
   ``[t_k, t_{k+1}]`` (exact ZOH, :class:`~elevator_analysis.plant.SampledPlant`).

The run starts at rest at brake release: ropes at their static stretch (δ = 0), no
pre-torque (the torque "held" before the first sample is zero).

:func:`simulate_batch` runs ``B = len(cases)`` loops at once with parameters that differ from
run to run; :func:`simulate` is ``simulate_batch([case], controller)[0]`` (one code path).
:class:`ControllerGroup` runs several controllers over slices of one batch, and
:func:`compare` uses it to run the paper's 4 cases × 3 controllers in a single time loop.

Examples
--------
>>> from elevator_analysis.cases import paper_cases
>>> from elevator_analysis.controllers import controller
>>> res = simulate(paper_cases(h=2e-3)[1], controller("pismc"))
>>> res.metrics["rmse"] < 0.05, res.signals["torque"][1]
(True, 'N·m')
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from . import _laws
from ._kernel_state import ExternalPart, Logs
from ._sim_metrics import OnlineMetrics, ride_metrics
from .backend import laws as backend_laws
from .backend import resolve_backend
from .cases import Case, Disturbance, Noise, load_cases, paper_cases
from .errors import SimulationDivergedError
from .plant import DEFAULT_GRID_STEP, SampledPlant
from .sim_result import BatchResult, ComparisonResult, SimulationResult

__all__ = [
    "Case", "Disturbance", "Noise", "paper_cases", "load_cases",
    "simulate", "simulate_batch", "compare", "ControllerGroup", "comparison_rows",
    "reductions",
    "SimulationResult", "BatchResult", "ComparisonResult", "ROPE_STRETCH_BOUND", "CHECK_EVERY",
]

ROPE_STRETCH_BOUND = 0.25
"""|δ| [m] beyond which a run counts as diverged: about 6× the static stretch of a fully
loaded car on the 65 m rope (4.4 cm), far beyond any physical rope (it would have broken or
gone slack long before)."""

CHECK_EVERY = 100
"""Samples between two divergence checks. A non-finite value or a runaway speed is located at
its exact sample; a car position out of range or an over-stretched rope is reported at the
end of the chunk in which it is seen (at most ``CHECK_EVERY`` samples late)."""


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
    >>> from elevator_analysis.controllers import controller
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
        self.design = self.parts[0][0].design
        self.gains = None
        self.last: dict[str, np.ndarray] = {}

    def reset(self, batch_size: int, h: float) -> None:
        """Reset every member on its slice; ``batch_size`` must equal the total count."""
        if batch_size != self.size:
            raise ValueError(f"the controller group drives {self.size} runs, got a batch "
                             f"of {batch_size}")
        for c, n in self.parts:
            c.reset(n, h)
        self.last = {"s": np.zeros(self.size), "d_hat": np.zeros(self.size),
                     "torque_unsat": np.zeros(self.size)}

    def kernel_parts(self, offset: int = 0) -> tuple:
        """Every member as the parts of a batch from run ``offset`` on (after :meth:`reset`)."""
        return tuple(part for (c, _), sl in zip(self.parts, self.slices, strict=True)
                     for part in _parts(c, sl.stop - sl.start, offset + sl.start))

    def step(self, t, v_ref, a_ref, v_meas):
        """Step every member on its slice and gather torques and ``last`` signals."""
        B = self.size

        def batch(x):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (B,)))

        u, last = np.empty(B), self.last
        _laws.control_step(self.kernel_parts(), t, batch(v_ref), batch(a_ref), batch(v_meas),
                           u, last["s"], last["d_hat"])
        last["torque_unsat"][:] = u      # kept for a foreign member that reports none
        self.sync_last()
        return u

    def sync_last(self) -> None:
        """Every member's and the group's :attr:`last` from the laws' state (after the
        simulator's loop, which steps the state without calling :meth:`step`)."""
        for (c, _), sl in zip(self.parts, self.slices, strict=True):
            if hasattr(c, "sync_last"):
                c.sync_last()
            for key, value in c.last.items():
                if key in self.last:
                    self.last[key][sl] = value

    def per_run(self) -> list[tuple[str, dict, object]]:
        """``(name, gains dict, design)`` of each run's controller."""
        out = []
        for c, n in self.parts:
            out.extend(_describe(c, n))
        return out


def _parts(c, n: int, offset: int = 0) -> tuple:
    """The law parts of controller ``c`` driving runs ``[offset, offset + n)``."""
    if hasattr(c, "kernel_parts"):
        return tuple(c.kernel_parts(offset))
    return (ExternalPart(c, int(offset), int(offset) + int(n)),)


def _describe(c, n: int) -> list[tuple[str, dict, object]]:
    """Per-run (name, gains, design) of a plain controller driving ``n`` runs."""
    if hasattr(c, "per_run"):
        return c.per_run()
    gains = c.gains.to_dict() if hasattr(c.gains, "to_dict") else dict(c.gains or {})
    observer = getattr(c, "observer", None)
    if observer is not None and hasattr(observer.gains, "to_dict"):
        gains = dict(gains, **{f"observer_{k}": v for k, v in observer.gains.to_dict().items()})
    rows = []
    for i in range(n):
        g = {k: (v[i] if isinstance(v, list | np.ndarray) and len(v) == n else v)
             for k, v in gains.items()}
        rows.append((c.name, g, c.design))
    return rows


# ------------------------------------------------------------------------ batch loop
def _reference(cases: Sequence[Case], t: np.ndarray):
    """``v_ref, a_ref`` (N, B) and the car position range (B, 2) of each run's profile."""
    which: dict[int, int] = {}
    uniq = []
    col = np.empty(len(cases), dtype=np.intp)
    for r, c in enumerate(cases):
        key = id(c.profile)
        if key not in which:
            which[key] = len(uniq)
            uniq.append(c.profile)
        col[r] = which[key]
    V = np.column_stack([np.asarray(p.velocity(t), dtype=float) for p in uniq])
    A = np.column_stack([np.asarray(p.acceleration(t), dtype=float) for p in uniq])
    rng = np.empty((len(uniq), 2))
    for j, p in enumerate(uniq):
        if hasattr(p, "position"):
            pos = np.asarray(p.position(t), dtype=float)
        else:
            v = V[:, j]
            pos = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        rng[j] = pos.min(), pos.max()
    if len(uniq) == 1:     # one profile: a read-only broadcast view, no (N, B) memory
        shape = (t.size, len(cases))
        return np.broadcast_to(V, shape), np.broadcast_to(A, shape), rng[col]
    return np.ascontiguousarray(V[:, col]), np.ascontiguousarray(A[:, col]), rng[col]


def _cause(what: str, h: float) -> str:
    return (f"{what}: the observer or controller gains are likely unstable at "
            f"h = {h * 1e3:g} ms; try a smaller h or smaller gains")


class _Divergence:
    """Bounds of each run and the bookkeeping of diverged runs."""

    def __init__(self, cases, v_ref, plant, names, h, on_divergence):
        B = len(cases)
        self.h, self.mode, self.cases, self.names = h, on_divergence, cases, names
        self.speed_bound = 3.0 * np.max(np.abs(v_ref), axis=0) + 1.0
        travel = np.array([c.params.travel for c in cases])
        self.pos_lo = -1.0
        self.pos_hi = np.minimum(travel + 1.0, plant.L2s - 0.05)
        self.radius = plant.radius
        self.diverged = np.zeros(B, dtype=bool)
        self.first = np.full(B, -1, dtype=np.intp)
        self.messages: list[str | None] = [None] * B
        self.times: list[float | None] = [None] * B

    def check(self, k0: int, buf: dict, z: np.ndarray) -> None:
        """Check the chunk of samples from ``k0`` on (``buf``: its logs) and the state."""
        v = buf["v_sheave"]
        u = buf["torque"]
        dh = buf["d_hat"]
        k1 = k0 + v.shape[0]
        with np.errstate(invalid="ignore"):
            bad_v = ~np.isfinite(v) | (np.abs(v) > self.speed_bound)
            bad_u = ~np.isfinite(u)
            bad_d = ~np.isfinite(dh)
            x = z[:, :6]
            R = self.radius
            delta = np.maximum(np.abs(R * x[:, 4] - x[:, 0]), np.abs(R * x[:, 4] - x[:, 2]))
            bad_state = (~np.all(np.isfinite(x), axis=1) | (x[:, 2] < self.pos_lo)
                         | (x[:, 2] > self.pos_hi) | (delta > ROPE_STRETCH_BOUND))
        bad = bad_v | bad_u | bad_d
        runs = np.flatnonzero((bad.any(axis=0) | bad_state) & ~self.diverged)
        for r in runs:
            col = bad[:, r]
            j = int(np.argmax(col)) if col.any() else k1 - 1 - k0
            k = k0 + j
            t = k * self.h
            if bad_d[j, r]:
                what = "observer estimate d_hat non-finite"
            elif bad_u[j, r]:
                what = "controller torque non-finite"
            elif not np.isfinite(v[j, r]):
                what = "sheave speed non-finite"
            elif bad_v[j, r]:
                what = (f"sheave speed {v[j, r]:.3g} m/s beyond the bound "
                        f"{self.speed_bound[r]:.3g} m/s (3 × max reference + 1 m/s)")
            elif not np.all(np.isfinite(x[r])):
                what = "plant state non-finite"
            elif delta[r] > ROPE_STRETCH_BOUND:
                what = (f"rope stretch {delta[r]:.3g} m beyond {ROPE_STRETCH_BOUND:g} m")
            else:
                what = (f"car position {x[r, 2]:.3g} m outside the hoistway "
                        f"[{self.pos_lo:g}, {self.pos_hi[r]:.3g}] m")
            case = self.cases[r]
            who = (f"run {r} (case {case.name!r}, controller {self.names[r]!r})"
                   if len(self.cases) > 1 else
                   f"case {case.name!r}, controller {self.names[r]!r}")
            msg = f"{who}: {_cause(f'{what} at t = {t:.3f} s', self.h)}"
            if self.mode == "raise":
                raise SimulationDivergedError(msg, time=t)
            self.diverged[r] = True
            self.first[r] = k
            self.messages[r] = msg
            self.times[r] = t
        if self.diverged.any():
            z[self.diverged] = 0.0          # freeze diverged runs at rest (results are NaN)


def simulate_batch(cases: Sequence[Case], controller, *, on_divergence: str = "raise",
                   grid_step: float = DEFAULT_GRID_STEP, ride: bool = True,
                   store_signals: bool = True,
                   progress: Callable[[str], None] | None = None,
                   backend: str | None = None) -> BatchResult:
    """Simulate ``B = len(cases)`` closed loops in one time loop.

    Parameters
    ----------
    cases : sequence of Case
        One per run; they may differ in payload, profile, elevator parameters, external
        torque and noise, but must share ``h`` and ``duration``.
    controller : SpeedController or ControllerGroup
        Reset to ``B`` runs before the loop (gains may be (B,) arrays).
    on_divergence : {"raise", "mark"}
        ``raise``: :class:`~elevator_analysis.errors.SimulationDivergedError` naming the run,
        the time and the likely cause. ``mark``: freeze that run, set its signals from the
        divergence on and its metrics to NaN, flag it (``result.diverged``,
        ``metrics["diverged"] = 1``) and go on.
    grid_step : float
        Stiffness-grid spacing in ``ln(L1/L2)`` (:class:`~elevator_analysis.plant.SampledPlant`).
    ride : bool
        Compute the ride-quality metrics (``ride_*``; about 2 ms per run).
    store_signals : bool
        Keep the ``(N, B)`` signals (default). ``False`` keeps only the metrics (and the car
        speed and acceleration when ``ride``): for large sweeps, where the memory of the
        signals (≈ 0.1 GB per 100 runs of 10 s at 1 ms) and its page faults cost more than
        the loop. The metrics are the same bit for bit either way.
    progress : callable, optional
        Called with a message every second of simulated time.
    backend : {"auto", "numpy", "numba"}, optional
        Where the laws run (:mod:`elevator_analysis.backend`); default ``"auto"`` (numba
        when installed), or the ``ELEVATOR_ANALYSIS_BACKEND`` environment variable. A
        controller that is not one of the toolkit's laws runs on numpy.

    Returns
    -------
    BatchResult
        A sequence of :class:`SimulationResult` (``batch[i]``) with ``(N, B)`` signals.

    Raises
    ------
    ValueError
        For no cases, cases of different ``h`` or ``duration``, a bad ``on_divergence``, an
        unknown backend, or ``backend="numba"`` without numba or with a foreign controller.
    SimulationDivergedError
        When a run diverges and ``on_divergence="raise"``.
    """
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
    B = len(cases)
    t = cases[0].times
    N = t.size
    v_ref, a_ref, pos_range = _reference(cases, t)
    plant = SampledPlant([c.params for c in cases], h, pos_range, grid_step)
    ext = None
    if any(c.disturbance is not None and c.disturbance.active for c in cases):
        ext = np.zeros((N, B))
        for r, c in enumerate(cases):
            if c.disturbance is not None:
                ext[:, r] = c.disturbance.torque(t)
    noise = None
    if any(c.noise is not None and c.noise.std > 0 for c in cases):
        noise = np.zeros((N, B))
        for r, c in enumerate(cases):
            if c.noise is not None:
                noise[:, r] = c.noise.sample(N)
    resolve_backend(backend)        # a bad name fails before any work
    per_run = _describe(controller, B)
    names = [p[0] for p in per_run]
    div = _Divergence(cases, v_ref, plant, names, h, on_divergence)

    designs = [p[2] for p in per_run]
    a_nom = np.array([d.viscous_friction / d.sheave_inertia for d in designs])
    b_nom = np.array([d.control_gain for d in designs])
    limit = np.array([c.params.torque_limit for c in cases])
    # time at the limit counts against whichever clips first: the drive or the controller
    acc = OnlineMetrics(B, np.minimum(limit, [d.torque_limit for d in designs]))

    # logs: full (N, B) arrays when stored, else small chunk buffers reused every chunk
    keys = ("v_sheave", "v_meas", "v_car", "x_car", "a_car", "a_sheave", "torque", "d_hat",
            "s", "d_true")
    K = CHECK_EVERY
    full: dict[str, np.ndarray] = {}
    if store_signals:
        full = {k: np.empty((N, B)) for k in keys if k != "v_meas" or noise is not None}
    elif ride:
        full = {k: np.empty((N, B)) for k in ("v_car", "a_car")}
    chunk = {k: np.empty((K, B)) for k in keys}
    if noise is None:
        chunk["v_meas"] = chunk["v_sheave"]

    def buffers(k0, k1):
        if store_signals:
            out = {k: v[k0:k1] for k, v in full.items()}
            out["v_meas"] = out["v_sheave"] if noise is None else out["v_meas"]
            return out
        return {k: v[:k1 - k0] for k, v in chunk.items()}

    controller.reset(B, h)
    plant.reset()
    parts = _parts(controller, B)
    foreign = next((type(p.controller).__name__ for p in parts if isinstance(p, ExternalPart)),
                   None)
    name = resolve_backend(backend, foreign=foreign)
    laws = backend_laws(name)
    if name == "numba":
        from numba.typed import List

        typed = List()
        for part in parts:
            typed.append(part)
        parts = typed
    no_rows = np.zeros((0, B))
    report_every = max(1, int(round(1.0 / h)))
    t_start = _time.perf_counter()
    with np.errstate(all="ignore"):
        for k0 in range(0, N, K):
            k1 = min(N, k0 + K)
            buf = buffers(k0, k1)
            logs = Logs(**{f: buf[f] for f in Logs._fields})
            laws.run_chunk(plant.kernel, parts, limit, t[k0:k1],
                           np.array(v_ref[k0:k1], dtype=float),   # writable, C order
                           np.array(a_ref[k0:k1], dtype=float),
                           no_rows if noise is None else noise[k0:k1],
                           no_rows if ext is None else ext[k0:k1], logs)
            if progress is not None:
                for k in range(k0, k1):
                    if (k + 1) % report_every == 0:
                        progress(f"simulated {t[k]:.1f} s of {duration:g} s ({B} runs)")
            v_s, v_car, a_car, a_sh, tq, dh = (buf[k] for k in ("v_sheave", "v_car", "a_car",
                                                               "a_sheave", "torque", "d_hat"))
            # true lumped disturbance on each run's nominal model (spec §4):
            # D = a_sheave − (−(H/J) v + (R/J) u)
            d_true = buf["d_true"]
            np.multiply(v_s, a_nom, out=d_true)
            d_true += a_sh
            d_true -= b_nom * tq
            div.check(k0, buf, plant.z)
            acc.update(v_ref[k0:k1], v_s, v_car, tq, dh - d_true)
            if not store_signals and ride:
                full["v_car"][k0:k1] = v_car
                full["a_car"][k0:k1] = a_car
    if hasattr(controller, "sync_last"):
        controller.sync_last()          # ``last`` = the last sample, as a step() loop leaves it
    elapsed = _time.perf_counter() - t_start

    signals: dict[str, np.ndarray | None] = {k: None for k in keys}
    signals.update(full, v_ref=v_ref, a_ref=a_ref)
    if store_signals and noise is None:
        signals["v_meas"] = full["v_sheave"]
    for r in np.flatnonzero(div.diverged):
        k = div.first[r]
        for key, arr in signals.items():
            if arr is not None and key not in ("v_ref", "a_ref", "v_meas"):
                arr[k:, r] = np.nan
        if noise is not None and signals["v_meas"] is not None:
            signals["v_meas"][k:, r] = np.nan
    with np.errstate(all="ignore"):
        metrics = acc.result()
        if ride:
            metrics.update(ride_metrics(t, signals["a_car"], signals["v_car"], cases,
                                        div.diverged))
        for v in metrics.values():
            v[div.diverged] = np.nan
        metrics["diverged"] = div.diverged.astype(float)
    if not store_signals:
        signals = {k: v for k, v in signals.items() if k in ("v_ref", "a_ref")}
    return BatchResult(t, signals, metrics, div.diverged, div.messages, div.times, cases,
                       names, [p[1] for p in per_run], designs, elapsed, backend=name)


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
    >>> from elevator_analysis.controllers import controller
    >>> r = simulate(Case("demo", payload=325.0, h=2e-3, duration=4.0), controller("fosmc"))
    >>> sorted(r.signals)[:4]
    ['a_car', 'a_ref', 'a_sheave', 'car_error']
    """
    return simulate_batch([case], controller, **kwargs)[0]


def compare(cases: Mapping | Sequence[Case] | None = None,
            names: Sequence[str] = ("fosmc-obs", "fosmc", "pismc"), *,
            controllers: Mapping[str, object] | None = None, **kwargs
            ) -> ComparisonResult:
    """Run every case with every controller in **one** time loop.

    Parameters
    ----------
    cases : mapping or sequence of Case, optional
        Default :func:`paper_cases`. The keys of a mapping (else the case names) label the
        results.
    names : sequence of str
        Controllers by name (:func:`elevator_analysis.controllers.controller`).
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
    ['fosmc', 'fosmc-obs', 'pismc']
    """
    if cases is None:
        cases = paper_cases()
    if isinstance(cases, Mapping):
        keys, case_list = list(cases), list(cases.values())
    else:
        case_list = list(cases)
        keys = [c.name for c in case_list]
    if controllers is None:
        from .controllers import controller as make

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

    Errors in m/s, torques in N·m; one row per ``(case, controller)`` of :func:`compare`.
    """
    rows = []
    for (case, name), r in results.items():
        m = r.metrics
        rows.append({"case": case, "controller": name,
                     **{k: m[k] for k in ("mae", "rmse", "car_mae", "car_rmse",
                                          "peak_torque", "torque_variation",
                                          "saturated_fraction")},
                     "diverged": r.diverged})
    return rows


def reductions(results: Mapping[tuple, SimulationResult], ours: str = "fosmc-obs",
               benchmarks: Sequence[str] = ("fosmc", "pismc")) -> list[dict]:
    """Our reductions [%] of MAE and RMSE of ``ours`` against each benchmark, per case.

    Rows ``{"case", "metric", "versus", "ours", "paper"}`` with ``paper`` the paper's value
    (:data:`~elevator_analysis.cases.PAPER_REDUCTIONS`) for the paper's cases 1–4, else None.

    Examples
    --------
    >>> res = compare(paper_cases(h=5e-3, duration=2.0), ride=False)
    >>> rows = reductions(res)
    >>> rows[0]["case"], rows[0]["metric"], rows[0]["versus"], rows[0]["paper"]
    (1, 'mae', 'fosmc', 32.71)
    """
    from .cases import PAPER_REDUCTIONS
    from .metrics import reduction_percent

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
