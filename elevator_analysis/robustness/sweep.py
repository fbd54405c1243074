"""Monte Carlo robustness sweeps of the three speed controllers, locally or on Dask.

A sweep draws ``n`` elevators-and-cases from an :class:`~elevator_analysis.robustness.distributions.
Uncertainty` (payload, rope EA, τ_r, J, H, Coulomb friction, external torque, sensor noise)
and runs every requested controller on the **same** ``n`` draws (common random numbers, so the
controllers are compared on identical elevators). Run ``i``'s parameters depend only on
``(seed, i)``; runs are grouped in chunks of ``chunk_size`` and each chunk is **one**
:func:`~elevator_analysis.simulation.simulator.simulate_batch` call with ``B = chunk_size`` loops
whose
plant parameters differ per run. The controllers keep their nominal design model.

Chunks run on any :mod:`concurrent.futures`-style executor (local processes by default, a Dask
cluster with ``scheduler=``); see :mod:`elevator_analysis.robustness.executors` for retries, the
progress bar and the crash-safe CSV. With ``out=`` every finished chunk is appended to a CSV
file (one row per controller and run, with a ``run`` column); ``resume=True`` reads that file,
checks every row against the sweep's settings and computes only the missing
``(controller, run)`` pairs. A side file ``<out>.meta.json`` records the sweep settings, and
resuming with different settings is refused. Every setting is checked (as a
:class:`~elevator_analysis.simulation.cases.Case` would check it) and every path the sweep
writes before the file is touched; a sweep replacing an existing file writes
``<out>.partial`` and swaps it in only when complete; ``<out>.lock`` holds an exclusive lock,
so two sweeps never write the same file.

The module is the run; the settings and the cases of the runs are
:mod:`~elevator_analysis.robustness.sweep_spec`, the results file and its checks
:mod:`~elevator_analysis.robustness.sweep_store`; their public names are importable from
here too.

Divergent runs are kept and marked (``diverged = 1``, ``on_divergence="mark"``). A summary
gives each controller's out-of-spec rate (the share of runs that diverged or passed a limit
of the sweep's :class:`~elevator_analysis.simulation.spec.Spec`), with divergence and each
criterion as its parts (docs: theory/spec). Statistics of the metrics are over the runs
that did not diverge.

Examples
--------
>>> spec = SweepSpec(controllers=("fosmc-obs",), duration=0.5, h=2e-3, chunk_size=4)
>>> res = run_sweep(4, spec, workers=1)
>>> [r["run"] for r in res.rows]
[0, 1, 2, 3]
>>> s = res.summary()["fosmc-obs"]
>>> s["divergence_rate"], 0.0 <= s["out_of_spec_rate"] <= 1.0, s["rmse"]["median"] > 0
(0.0, True, True)
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.robustness.distributions import Uncertainty, sample_runs
from elevator_analysis.robustness.executors import chunk_runs, open_executor, run_chunks
from elevator_analysis.robustness.sweep_spec import (  # noqa: F401 - re-exported
    CONTROLLERS,
    MAX_BATCH_SAMPLES,
    MAX_CHUNK_SIZE,
    MAX_RUNS,
    METRIC_COLUMN_UNITS,
    METRIC_COLUMNS,
    STAT_COLUMNS,
    SweepSpec,
    build_cases,
    check_controllers,
    check_support,
    nominal_case,
    sweep_columns,
)
from elevator_analysis.robustness.sweep_store import (
    SweepStore,
    load_sweep_csv,
    results_lock,
    sort_rows,
)
from elevator_analysis.simulation.spec import Spec, out_of_spec_rate

__all__ = [
    "CONTROLLERS",
    "METRIC_COLUMNS",
    "METRIC_COLUMN_UNITS",
    "SweepSpec",
    "SweepResult",
    "sweep_columns",
    "evaluate_chunk",
    "run_sweep",
    "check_support",
    "summarize",
    "check_controllers",
    "build_cases",
    "nominal_case",
    "load_sweep_csv",
    "MAX_RUNS",
    "MAX_CHUNK_SIZE",
    "MAX_BATCH_SAMPLES",
    "SweepInterrupted",
]


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during a sweep; its message says where the finished chunks are."""


def _result_rows(name: str, samples: Mapping[str, np.ndarray], metrics: Sequence[Mapping],
                 uncertainty: Uncertainty) -> list[dict]:
    rows = []
    for j, m in enumerate(metrics):
        row: dict[str, Any] = {"controller": name, "run": int(samples["run"][j])}
        for c in METRIC_COLUMNS:
            v = m.get(c, math.nan)
            row[c] = int(bool(v)) if c == "diverged" else float(v)
        for p in uncertainty.names():
            row[p] = float(samples[p][j])
        row["noise_seed"] = int(samples["noise_seed"][j])
        rows.append(row)
    return rows


def evaluate_chunk(spec: SweepSpec, controller_name: str, runs: Sequence[int]) -> list[dict]:
    """Simulate one chunk of runs with one controller as a single batch simulation.

    Parameters
    ----------
    spec : SweepSpec
        Sweep settings.
    controller_name : str
        One of :data:`CONTROLLERS`.
    runs : sequence of int
        Run indices of the chunk.

    Returns
    -------
    list of dict
        One row per run, keyed by :func:`sweep_columns`.

    Examples
    --------
    >>> rows = evaluate_chunk(SweepSpec(duration=1.0), "pi", [0, 1])
    >>> [r["run"] for r in rows], rows[0]["controller"]
    ([0, 1], 'pi')
    """
    from elevator_analysis.controllers.factory import designed_controllers
    from elevator_analysis.simulation.simulator import simulate_batch

    samples = sample_runs(np.asarray(runs, dtype=np.int64), spec.seed, spec.uncertainty)
    cases = build_cases(spec, samples)
    # gains designed for the sweep's nominal elevator and trip (the stored defaults for the
    # nominal elevator on the paper's trip)
    ctrl = designed_controllers(spec.params, [controller_name], trip=spec.trip,
                                information=spec.level(controller_name),
                                **dict(spec.gains.get(controller_name, {})))[controller_name]
    batch = simulate_batch(cases, ctrl, on_divergence="mark")
    return _result_rows(controller_name, samples, _batch_metrics(batch), spec.uncertainty)


def _batch_metrics(batch) -> list[dict]:
    """Per-run metric dicts of a ``simulate_batch`` result (its ``(B,)`` metric arrays)."""
    metrics = getattr(batch, "metrics", None)
    if isinstance(metrics, Mapping):
        B = len(batch)
        return [{k: np.asarray(v).reshape(-1)[j] for k, v in metrics.items()} for j in range(B)]
    return [dict(r.metrics) for r in batch]


# ------------------------------------------------------------------ the sweep
@dataclass
class SweepResult:
    """Rows of a sweep (one per controller and run) and their summary.

    Attributes
    ----------
    rows : list of dict
        Sorted by controller (in :data:`CONTROLLERS` order) and run; values are floats/ints.
    spec : SweepSpec
        The settings.
    computed : int
        How many rows this call computed (the rest came from a resumed file).
    path : Path or None
        The CSV file, if any.
    dropped_duplicates : int
        Repeated ``(controller, run)`` rows found in a resumed file and removed from it.

    Examples
    --------
    >>> res = run_sweep(2, SweepSpec(duration=1.0, controllers=("fosmc-obs",)), workers=1)
    >>> len(res.rows), res.summary()["fosmc-obs"]["runs"]
    (2, 2)
    """

    rows: list[dict]
    spec: SweepSpec
    computed: int = 0
    path: Path | None = None
    dropped_duplicates: int = 0
    """Repeated ``(controller, run)`` rows removed from a resumed file."""

    def column(self, name: str, controller: str | None = None) -> np.ndarray:
        """One column as an array, optionally for one controller.

        Parameters
        ----------
        name : str
            A column of :func:`sweep_columns`.
        controller : str, optional
            Only that controller's rows (all rows by default).

        Returns
        -------
        numpy.ndarray
            The values, in row order.
        """
        return np.array([r[name] for r in self.rows
                         if controller is None or r["controller"] == controller])

    def summary(self, limits: Spec | None = None) -> dict:
        """Per-controller statistics and out-of-spec rates, see :func:`summarize`.

        Parameters
        ----------
        limits : Spec, optional
            What counts as in spec (default the sweep's ``spec.limits``).

        Returns
        -------
        dict
            ``{controller: {"runs", "diverged", "divergence_rate", "out_of_spec_rate",
            "out_of_spec", <metric>: {...}}}``.
        """
        return summarize(self.rows, self.spec.limits if limits is None else limits)

    def __repr__(self) -> str:
        per = {name: (s["out_of_spec_rate"], s["divergence_rate"])
               for name, s in self.summary().items()}
        rates = ", ".join(f"{n} {o:.1%} (diverged {d:.1%})" for n, (o, d) in per.items())
        return (f"SweepResult(rows={len(self.rows)}, seed={self.spec.seed}, "
                f"out of spec: {rates or 'none'}, path={self.path!r})")

    def _columns(self) -> list[str]:
        cols = sweep_columns(self.spec.uncertainty)
        extra = [k for k in (self.rows[0] if self.rows else {}) if k not in cols]
        return cols + extra

    def to_csv(self, path: str | Path | None = None) -> str:
        """The rows as CSV, in :func:`sweep_columns` order (the format of the ``out=`` file,
        rows sorted by controller and run). Written atomically to ``path`` when given.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            File to write (atomically); nothing is written without it.

        Returns
        -------
        str
            The CSV text.
        """
        from elevator_analysis._tabular import rows_csv

        return rows_csv(self.rows, self._columns(), path)

    def to_pandas(self):
        """The rows as a :class:`pandas.DataFrame`, one row per controller and run.

        The columns of :meth:`to_csv`; ``attrs["units"]`` gives each column's unit
        (:data:`METRIC_COLUMN_UNITS` and the sampled parameters' units), ``attrs["settings"]``
        the sweep's :meth:`SweepSpec.to_dict`.

        Returns
        -------
        pandas.DataFrame
            One row per controller and run.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).
        """
        from elevator_analysis._tabular import rows_frame
        from elevator_analysis.robustness.distributions import PARAMETER_UNITS

        units = {**PARAMETER_UNITS, **METRIC_COLUMN_UNITS, "controller": "", "run": "",
                 "noise_seed": ""}
        return rows_frame(self.rows, self._columns(), units, {"settings": self.spec.to_dict()})

    def plot(self, kind: str = "box", metrics: str | Sequence[str] | None = None):
        """Distributions of the metrics per controller (the robustness section's figures).

        Parameters
        ----------
        kind : {"box", "ecdf"}
            ``"box"``: box plots (whiskers 5th-95th percentile) of the runs that did not
            diverge, one panel per metric; ``"ecdf"``: the empirical CDF of one metric,
            diverged runs counted as +inf (the curve stops below 1 by the divergence rate).
        metrics : str or sequence of str, optional
            Columns of :data:`METRIC_COLUMNS` (default: ``rmse, car_rmse, peak_torque,
            ride_peak_jerk`` for box plots, ``rmse`` for the ECDF).

        Returns
        -------
        matplotlib.figure.Figure

        Raises
        ------
        ValueError
            An unknown kind or metric.

        Examples
        --------
        >>> spec = SweepSpec(controllers=("pismc",), duration=0.5, h=2e-3, chunk_size=2)
        >>> res = run_sweep(2, spec, workers=1)
        >>> [ax.get_title() for ax in res.plot("box", ["rmse", "peak_torque"]).axes]
        ['rim-speed RMSE [m/s]', 'peak |torque| [N·m]']
        >>> df = res.to_pandas()
        >>> list(df["run"]), df.attrs["units"]["payload"]
        ([0, 1], 'kg')
        """
        from elevator_analysis.plots.robustness import box_plots, ecdf_plot

        if kind not in ("box", "ecdf"):
            raise ValueError(f"kind must be 'box' or 'ecdf', got {kind!r}")
        if isinstance(metrics, str):
            metrics = [metrics]
        bad = [m for m in (metrics or []) if m not in STAT_COLUMNS]
        if bad:
            raise ValueError(f"unknown metric {bad[0]!r}; choose from {list(STAT_COLUMNS)}")
        if kind == "ecdf":
            if metrics is not None and len(metrics) != 1:
                raise ValueError("kind='ecdf' plots one metric; give one name")
            return ecdf_plot(self.rows, metrics[0] if metrics else "rmse")
        return box_plots(self.rows) if metrics is None else box_plots(self.rows, metrics)


def summarize(rows: Sequence[Mapping], limits: Spec | None = None) -> dict:
    """Per-controller statistics and out-of-spec rates of sweep rows.

    Parameters
    ----------
    rows : sequence of mapping
        Sweep rows (``controller``, ``run``, ``diverged`` and metric columns).
    limits : Spec, optional
        What counts as a run in spec (default ``Spec()``; docs: theory/spec).

    Returns
    -------
    dict
        ``{controller: {"runs", "diverged", "divergence_rate", "out_of_spec_rate",
        "out_of_spec", <metric>: {"mean", "median", "p95", "min", "max"}}}``:
        ``diverged`` is the number of diverged runs, ``divergence_rate`` their share,
        ``out_of_spec_rate`` the share of runs out of spec (divergence included) and
        ``out_of_spec`` the share per criterion (:func:`~elevator_analysis.simulation.spec.
        out_of_spec_rate`); metric statistics are over the runs that did not diverge (NaN
        when all diverged).

    Examples
    --------
    >>> rows = [{"controller": "fosmc", "run": i, "rmse": 0.004 * i, "diverged": 0}
    ...         for i in range(3)]
    >>> s = summarize(rows)["fosmc"]
    >>> s["rmse"]["median"], s["out_of_spec_rate"], s["divergence_rate"]
    (0.004, 0.3333333333333333, 0.0)
    """
    limits = Spec() if limits is None else limits
    out: dict[str, dict] = {}
    names = [c for c in CONTROLLERS if any(r["controller"] == c for r in rows)]
    names += sorted({r["controller"] for r in rows} - set(names))
    for name in names:
        sel = [r for r in rows if r["controller"] == name]
        div = np.array([bool(int(r.get("diverged", 0))) for r in sel])
        rates = out_of_spec_rate(sel, limits)
        entry: dict[str, Any] = {"runs": len(sel), "diverged": int(div.sum()),
                                 "divergence_rate": rates["diverged"],
                                 "out_of_spec_rate": rates["out_of_spec"],
                                 "out_of_spec": {k: v for k, v in rates.items()
                                                 if k not in ("runs", "out_of_spec")}}
        for c in STAT_COLUMNS:
            if c not in sel[0]:
                continue
            v = np.array([float(r[c]) for r in sel])[~div]
            v = v[np.isfinite(v)]
            if v.size == 0:
                entry[c] = dict.fromkeys(("mean", "median", "p95", "min", "max"), math.nan)
            else:
                entry[c] = {"mean": float(v.mean()), "median": float(np.median(v)),
                            "p95": float(np.percentile(v, 95)), "min": float(v.min()),
                            "max": float(v.max())}
        out[name] = entry
    return out


def run_sweep(
    runs: int | Sequence[int],
    spec: SweepSpec | None = None,
    *,
    executor=None,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    retries: int = 2,
    progress: bool | None = False,
    run_fn: Callable[[SweepSpec, str, np.ndarray], list[dict]] = evaluate_chunk,
    timeout: float = 5.0,
) -> SweepResult:
    """Run a Monte Carlo sweep.

    Parameters
    ----------
    runs : int or sequence of int
        Number of runs ``n > 0`` (indices ``0 … n-1``) or explicit run indices.
    spec : SweepSpec, optional
        Settings (default :class:`SweepSpec`).
    executor : concurrent.futures.Executor-like, optional
        Use this executor (not shut down here). Otherwise one is opened from ``workers`` /
        ``scheduler`` with :func:`~elevator_analysis.robustness.executors.open_executor`.
    workers : int, optional
        Local processes (default ``os.cpu_count()``; 1 = in this process) or LocalCluster
        workers with ``scheduler="local"``.
    scheduler : str, optional
        Dask scheduler address, or ``"local"`` for a new LocalCluster.
    out : str or Path, optional
        CSV file receiving each finished chunk (and ``<out>.meta.json``).
    resume : bool
        Keep the rows already in ``out`` and compute only the missing ones; repeated
        ``(controller, run)`` rows are removed from the file (counted in
        ``dropped_duplicates``). Without it an existing ``out`` is replaced only when the new
        sweep completes: until then the new rows go to ``<out>.partial``, which a later
        ``resume=True`` continues. ``<out>.lock`` holds an exclusive lock for the whole
        sweep, so a second sweep on the same ``out`` fails at once.
    retries : int
        Retries of a failed chunk.
    progress : bool or None
        Progress bar on stderr (``None``: only on a terminal).
    run_fn : callable
        ``run_fn(spec, controller, runs) -> rows``; :func:`evaluate_chunk` by default
        (replaceable for tests; must be picklable for process and Dask executors).
    timeout : float
        Seconds to wait for a Dask scheduler [s].

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError
        ``n`` outside ``[1, MAX_RUNS]``, bad settings, or ``resume`` with settings different
        from the file's (or a damaged meta file, named).
    TypeError
        ``runs`` or ``spec`` of the wrong type.
    ElevatorAnalysisError
        Unreachable scheduler, missing Dask, a chunk failing after its retries, or ``out``
        locked by another sweep (naming its PID).
    SweepInterrupted
        Ctrl-C (or SIGTERM on the CLI); every finished chunk is in the file.

    Examples
    --------
    >>> res = run_sweep(3, SweepSpec(duration=1.0, controllers=("pismc",)), workers=1)
    >>> res.computed, sorted({r["run"] for r in res.rows})
    (3, [0, 1, 2])
    """
    spec = SweepSpec() if spec is None else spec
    if not isinstance(spec, SweepSpec):
        raise TypeError(f"spec must be a SweepSpec, got {type(spec).__name__}")
    indices = _run_indices(runs)
    if resume and out is None:
        raise ValueError("resume needs an output file (out=/--out) to resume from")
    columns = sweep_columns(spec.uncertainty)
    check_support(spec)
    # numba's laws are compiled (or loaded) here once, so that local workers read the cache
    # instead of compiling
    from elevator_analysis.simulation.loop import warm_up

    warm_up()
    store = None
    with contextlib.ExitStack() as stack:
        if out is not None:
            # every path checked and the lock taken first: a special file, a foreign file,
            # a second sweep on the same file or an unwritable folder fails at once
            store = SweepStore(out, spec, columns)
            store.check_paths()
            try:
                store.out.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise OSError(exc.errno, f"cannot create the folder of {store.out}: "
                              f"{exc.strerror}", str(store.out.parent)) from None
            stack.enter_context(results_lock(store.out))
        if executor is None:
            # open (or connect to) the executor before touching ``out``: an unreachable
            # scheduler must not cost the user an existing results file
            executor = stack.enter_context(open_executor(workers, scheduler,
                                                         timeout=timeout))
        return _run_sweep(indices, spec, executor, store, resume, run_fn, retries, progress)


def _run_sweep(indices, spec, executor, store, resume, run_fn, retries, progress
               ) -> SweepResult:
    if store is not None:
        store.open(resume)
    kept = store.kept if store is not None else []
    done = {(r["controller"], r["run"]) for r in kept}
    wanted = set(indices.tolist())
    kept = [r for r in kept if r["run"] in wanted and r["controller"] in spec.controllers]
    tasks = []
    for name in spec.controllers:
        missing = [i for i in indices.tolist() if (name, i) not in done]
        for chunk in chunk_runs(missing, spec.chunk_size):
            tasks.append((spec, name, chunk))
    new_rows: list[dict] = []

    def on_result(_i: int, rows: list[dict]) -> None:
        if store is not None:
            store.append(rows)
        new_rows.extend(rows)

    sizes = [len(t[2]) for t in tasks]
    if tasks:
        try:
            run_chunks(run_fn, tasks, executor, on_result, retries=retries,
                       progress=progress, sizes=sizes)
        except KeyboardInterrupt as exc:
            if store is None or isinstance(exc, SweepInterrupted):
                raise
            raise SweepInterrupted(store.where()) from None
    path = None
    if store is not None:
        store.finish()
        path = store.out
    rows = sort_rows(kept + [dict(r) for r in new_rows])
    return SweepResult(rows=rows, spec=spec, computed=len(new_rows), path=path,
                       dropped_duplicates=store.dropped if store is not None else 0)


def _run_indices(runs) -> np.ndarray:
    """Run indices from ``runs`` (a count or indices), checked before any allocation."""
    if isinstance(runs, bool | np.bool_) or isinstance(runs, float | str | bytes):
        raise TypeError(f"runs must be a whole number in [1, {MAX_RUNS}] or a sequence of run "
                        f"indices, got {type(runs).__name__} {runs!r}")
    if isinstance(runs, int | np.integer):
        if not 0 < runs <= MAX_RUNS:
            raise ValueError(f"runs must be > 0 and <= {MAX_RUNS} (MAX_RUNS), got {runs}")
        return np.arange(int(runs), dtype=np.int64)
    try:
        items = list(runs)
    except TypeError:
        raise TypeError(f"runs must be a whole number or a sequence of run indices, got "
                        f"{type(runs).__name__}") from None
    if len(items) > MAX_RUNS:
        raise ValueError(f"runs: at most {MAX_RUNS} indices, got {len(items)}")
    if any(isinstance(i, bool | np.bool_) or not isinstance(i, int | np.integer)
           for i in items):
        raise TypeError("runs must be whole-number run indices")
    bad = next((i for i in items if not 0 <= i < MAX_RUNS), None)
    if bad is not None:
        raise ValueError(f"runs: run indices must be in [0, {MAX_RUNS - 1}], got {bad}")
    if not items:
        raise ValueError("runs must be a non-empty list of indices >= 0")
    return np.unique(np.asarray(items, dtype=np.int64))


