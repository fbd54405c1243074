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
progress
bar and the crash-safe CSV. With ``out=`` every finished chunk is appended to a CSV file (one
row per controller and run, with a ``run`` column); ``resume=True`` reads that file and
computes only the missing ``(controller, run)`` pairs. A side file ``<out>.meta.json`` records
the sweep settings, and resuming with different settings is refused. Every setting is checked
(as a :class:`~elevator_analysis.simulation.cases.Case` would check it) before the file is touched;
a
sweep replacing an existing file writes ``<out>.partial`` and swaps it in only when complete;
``<out>.lock`` holds an exclusive lock, so two sweeps never write the same file.

Divergent runs are kept and marked (``diverged = 1``, ``on_divergence="mark"``); the failure
rate is their fraction. Statistics of the metrics are over the runs that did not diverge.

Examples
--------
>>> spec = SweepSpec(controllers=("fosmc-obs",), duration=0.5, h=2e-3, chunk_size=4)
>>> res = run_sweep(4, spec, workers=1)
>>> [r["run"] for r in res.rows]
[0, 1, 2, 3]
>>> s = res.summary()["fosmc-obs"]
>>> s["failure_rate"], s["rmse"]["median"] > 0
(0.0, True)
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis._quantities import METRICS, metric
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.errors import ElevatorAnalysisError
from elevator_analysis.io import atomic_write_text
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.robustness.distributions import Uncertainty, sample_runs
from elevator_analysis.robustness.executors import (
    CsvAppender,
    chunk_runs,
    open_executor,
    read_csv_rows,
    run_chunks,
)
from elevator_analysis.simulation.drive import Drive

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
    "MAX_RUNS",
    "MAX_CHUNK_SIZE",
    "MAX_BATCH_SAMPLES",
    "SweepInterrupted",
]

MAX_RUNS = 1_000_000
"""Most runs per controller in one sweep: the rows of a sweep are held in memory (about
1 kB each), so a million runs of three controllers is about 3 GB. Checked before anything
is allocated."""

MAX_CHUNK_SIZE = 10_000
"""Most runs per chunk (one batch simulation of ``chunk_size`` loops)."""

MAX_BATCH_SAMPLES = 20_000_000
"""Most ``chunk_size × samples per run`` of one chunk's batch simulation (the default 100
runs of 10 s at 1 ms are 1 000 100), which bounds a worker's memory near 1-2 GB."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM during a sweep; its message says where the finished chunks are."""


CONTROLLERS = CONTROLLER_NAMES
"""Controller names, in report order."""

METRIC_COLUMNS = tuple(m.name for m in sorted((m for m in METRICS if m.column is not None),
                                              key=lambda m: m.column))
"""Per-run result columns: rim-speed RMSE/MAE [m/s], car-speed RMSE/MAE [m/s], peak torque
[N·m], torque total variation [N·m], fraction of samples at the torque limit [-], car
ride quality (peak |a| [m/s²], peak |jerk| [m/s³], A95 of |a| [m/s²]) and ``diverged`` (0/1)."""

METRIC_COLUMN_UNITS = {n: metric(n).unit for n in METRIC_COLUMNS}
"""Unit of every column of :data:`METRIC_COLUMNS` (``diverged`` is 0/1)."""

STAT_COLUMNS = tuple(n for n in METRIC_COLUMNS if metric(n).source != "flag")


def check_controllers(names: str | Sequence[str] | None) -> tuple[str, ...]:
    """Normalise controller names; ``None`` or ``"all"`` means all five.

    Raises
    ------
    ValueError
        An unknown controller, naming it.

    Examples
    --------
    >>> check_controllers("all")
    ('fosmc-obs', 'fosmc', 'pismc', 'pismc-obs', 'pi')
    >>> check_controllers(["pismc"])
    ('pismc',)
    """
    if names is None or names == "all" or (not isinstance(names, str) and "all" in names):
        return CONTROLLERS
    names = (names,) if isinstance(names, str) else tuple(names)
    bad = [n for n in names if n not in CONTROLLERS]
    if bad:
        raise ValueError(f"unknown controller {bad[0]!r}; choose from {list(CONTROLLERS)} "
                         "or 'all'")
    if not names:
        raise ValueError("no controller given")
    return tuple(dict.fromkeys(names))


@dataclass(frozen=True)
class SweepSpec:
    """Everything that defines a sweep's results (except the number of runs).

    Attributes
    ----------
    controllers : tuple of str
        Controllers run on every draw (default all three).
    seed : int
        Sweep seed; run ``i`` samples from ``default_rng([seed, i])``.
    uncertainty : Uncertainty
        Distributions of the uncertain parameters.
    profile : str
        Reference profile, ``"comfort"`` or ``"fast"`` (paper Eq. 68/69).
    duration : float
        Simulated time per run [s] (default 10, the paper's).
    h : float
        Sample period of the speed loop [s] (default 1 ms).
    params : ElevatorParams
        Nominal elevator; sampled values replace its fields in each run's plant.
    gains : dict
        Optional gain overrides per controller, ``{name: {gain: value}}`` (e.g. tuned gains
        from :func:`elevator_analysis.robustness.tuning.load_tuned_gains`).
    chunk_size : int
        Runs per task (one batch simulation each), default 100.
    drive : Drive
        The drive as built of every run (:class:`~elevator_analysis.simulation.drive.Drive`; default
        the ideal drive). Recorded in :meth:`to_dict` only when it is not the ideal one, so
        sweeps written before the drive existed still resume.
    information : str or mapping
        The controllers' information level
        (:mod:`~elevator_analysis.controllers.information`): one for all (default
        ``"paper"``), or ``{controller: level}`` (the others at ``"paper"``).

    Examples
    --------
    >>> SweepSpec(controllers=("fosmc",)).controllers
    ('fosmc',)
    """

    controllers: tuple[str, ...] = CONTROLLERS
    seed: int = 0
    uncertainty: Uncertainty = field(default_factory=Uncertainty)
    profile: str = "comfort"
    duration: float = 10.0
    h: float = 1e-3
    params: ElevatorParams = field(default_factory=ElevatorParams)
    gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    chunk_size: int = 100
    drive: Drive = field(default_factory=Drive)
    information: str | Mapping[str, str] = "paper"

    def __post_init__(self) -> None:
        from elevator_analysis.errors import check_range
        from elevator_analysis.simulation.cases import Case

        object.__setattr__(self, "controllers", check_controllers(self.controllers))
        if (isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer)
                or self.seed < 0):
            raise ValueError(f"seed must be a whole number >= 0, got {self.seed!r}")
        if self.profile not in ("comfort", "fast"):
            raise ValueError(f"profile must be 'comfort' or 'fast', got {self.profile!r}")
        if not isinstance(self.uncertainty, Uncertainty):
            raise TypeError(f"uncertainty must be an Uncertainty, got "
                            f"{type(self.uncertainty).__name__} {self.uncertainty!r:.60}")
        if not isinstance(self.params, ElevatorParams):
            raise TypeError(f"params must be an ElevatorParams, got "
                            f"{type(self.params).__name__}")
        if not isinstance(self.gains, Mapping) or not all(
                isinstance(v, Mapping) for v in self.gains.values()):
            raise TypeError("gains must be a mapping {controller: {gain: value}}, got "
                            f"{self.gains!r:.60}")
        for key in ("duration", "h"):
            if isinstance(getattr(self, key), bool | str):
                raise ValueError(f"{key} must be a number [s], got {getattr(self, key)!r}")
        check_range("duration", self.duration, "s", 0.0, 3600.0)
        check_range("h", self.h, "s", 0.0, 0.1)
        # every run is a Case: the sweep accepts exactly the settings a case accepts (h,
        # duration, their sample count, the profile within the travel), checked here once
        # on the nominal elevator rather than in the first chunk, after the file was touched
        case = Case(name="sweep", payload=0.0, profile=self.profile, h=self.h,
                    duration=self.duration, params=self.params.with_payload(0.0))
        if (isinstance(self.chunk_size, bool) or int(self.chunk_size) != self.chunk_size
                or not 0 < self.chunk_size <= MAX_CHUNK_SIZE):
            raise ValueError(f"chunk_size must be a whole number in [1, {MAX_CHUNK_SIZE}], "
                             f"got {self.chunk_size!r}")
        if self.chunk_size * case.n_samples > MAX_BATCH_SAMPLES:
            raise ValueError(f"chunk_size x samples per run = {self.chunk_size} x "
                             f"{case.n_samples} is more than {MAX_BATCH_SAMPLES} "
                             "(MAX_BATCH_SAMPLES) for one batch simulation; use a smaller "
                             "chunk_size")
        bad = [k for k in self.gains if k not in CONTROLLERS]
        if bad:
            raise ValueError(f"gains given for unknown controller {bad[0]!r}")
        if not isinstance(self.drive, Drive):
            raise ValueError(f"drive must be a Drive, got {self.drive!r}")
        from elevator_analysis.controllers.information import check_level

        if isinstance(self.information, Mapping):
            bad = [k for k in self.information if k not in CONTROLLERS]
            if bad:
                raise ValueError(f"information given for unknown controller {bad[0]!r}")
            for level in self.information.values():
                check_level(level)
        else:
            check_level(self.information)

    def to_dict(self) -> dict:
        """JSON-serialisable settings (the identity checked on ``--resume``).

        Returns
        -------
        dict
            The settings, JSON-serialisable.
        """
        out = {
            "controllers": list(self.controllers), "seed": int(self.seed),
            "uncertainty": self.uncertainty.to_dict(), "profile": self.profile,
            "duration": float(self.duration), "h": float(self.h),
            # the rope masses (issue 15) only when set, so earlier sweeps still resume
            "params": {k: v for k, v in self.params.to_dict().items()
                       if not (k in _ROPE_MASS_FIELDS and v == 0.0)},
            "gains": {k: {g: _jsonable(v) for g, v in d.items()} for k, d in self.gains.items()},
        }
        if self.drive != Drive():
            out["drive"] = self.drive.to_dict()
        out["information"] = {n: self.level(n) for n in self.controllers}
        return out

    def level(self, name: str) -> str:
        """The information level of controller ``name`` in this sweep.

        Parameters
        ----------
        name : str
            A controller name.

        Returns
        -------
        str
            ``"paper"``, ``"nominal"`` or ``"weighing"``.
        """
        if isinstance(self.information, Mapping):
            return self.information.get(name, "paper")
        return self.information


_ROPE_MASS_FIELDS = ("rope_linear_mass", "compensation_linear_mass")


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def sweep_columns(uncertainty: Uncertainty | None = None) -> list[str]:
    """CSV columns: ``controller, run``, the metrics, the sampled parameters, ``noise_seed``."""
    names = (uncertainty or Uncertainty()).names()
    return ["controller", "run", *METRIC_COLUMNS, *names, "noise_seed"]


def nominal_case(params: ElevatorParams, payload: float, profile: str, *, h: float,
                 duration: float, noise_std: float, noise_seed: int,
                 external_torque: float = 0.0):
    """One case built exactly as a sweep run is, with the elevator's own (nominal) values.

    Parameters
    ----------
    params : ElevatorParams
        The elevator; its uncertain parameters keep their values.
    payload : float
        Payload [kg].
    profile : {"comfort", "fast"}
        The paper's profile.
    h, duration : float
        Sample period and run length [s].
    noise_std : float
        Speed-sensor noise [m/s].
    noise_seed : int
        Seed of the noise sequence.
    external_torque : float
        Step external torque from mid-ride [N·m] (0: none).

    Returns
    -------
    Case

    Examples
    --------
    >>> c = nominal_case(ElevatorParams(), 325.0, "comfort", h=2e-3, duration=1.0,
    ...                  noise_std=1e-3, noise_seed=7)
    >>> c.payload, c.noise.std
    (325.0, 0.001)
    """
    spec = SweepSpec(profile=profile, h=h, duration=duration, params=params)
    samples = {"run": np.array([0]), "payload": np.array([payload]),
               **{k: np.array([getattr(params, k)]) for k in (
                   "rope_axial_stiffness", "rope_retardation_time", "sheave_inertia",
                   "viscous_friction", "coulomb_friction")},
               "external_torque": np.array([external_torque]),
               "noise_std": np.array([noise_std]), "noise_seed": np.array([noise_seed])}
    return build_cases(spec, samples)[0]


# ------------------------------------------------------------------ one chunk
def build_cases(spec: SweepSpec, samples: Mapping[str, np.ndarray]) -> list:
    """The simulator cases of the sampled runs (one per run index, same order).

    The plant of run ``i`` is ``spec.params`` with the sampled payload, rope EA, τ_r, J, H
    and Coulomb friction; its case carries a step external torque of the sampled amplitude
    from mid-run (``t = duration / 2``) and white speed noise of the sampled sd, seeded with
    the run's own ``noise_seed``.

    Returns
    -------
    list of Case
    """
    from elevator_analysis.profiles.reference import paper_profile
    from elevator_analysis.simulation.cases import Case, Disturbance, Noise

    profile = paper_profile(spec.profile)
    cases = []
    for j, run in enumerate(samples["run"]):
        params = dataclasses.replace(
            spec.params,
            payload=float(samples["payload"][j]),
            rope_axial_stiffness=float(samples["rope_axial_stiffness"][j]),
            rope_retardation_time=float(samples["rope_retardation_time"][j]),
            sheave_inertia=float(samples["sheave_inertia"][j]),
            viscous_friction=float(samples["viscous_friction"][j]),
            coulomb_friction=float(samples["coulomb_friction"][j]),
        )
        ext = float(samples["external_torque"][j])
        std = float(samples["noise_std"][j])
        cases.append(Case(
            name=f"run{int(run)}", payload=params.payload, profile=profile, h=spec.h,
            duration=spec.duration,
            disturbance=Disturbance("step", ext, start=0.5 * spec.duration) if ext else None,
            noise=Noise(std, seed=int(samples["noise_seed"][j])) if std > 0 else None,
            params=params, drive=spec.drive))
    return cases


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
    # gains designed for the sweep's nominal elevator (the stored defaults for the spec's one)
    ctrl = designed_controllers(spec.params, [controller_name],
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

    def summary(self) -> dict:
        """Per-controller statistics, see :func:`summarize`.

        Returns
        -------
        dict
            ``{controller: {"runs", "diverged", "failure_rate", <metric>: {...}}}``.
        """
        return summarize(self.rows)

    def __repr__(self) -> str:
        per = {name: s["failure_rate"] for name, s in self.summary().items()}
        failed = ", ".join(f"{n} {r:.1%}" for n, r in per.items())
        return (f"SweepResult(rows={len(self.rows)}, seed={self.spec.seed}, "
                f"failure rates: {failed or 'none'}, path={self.path!r})")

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
            diverged runs counted as +inf (the curve stops below 1 by the failure rate).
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


def summarize(rows: Sequence[Mapping]) -> dict:
    """Per-controller statistics of sweep rows.

    Parameters
    ----------
    rows : sequence of mapping
        Sweep rows (``controller``, ``run``, ``diverged`` and metric columns).

    Returns
    -------
    dict
        ``{controller: {"runs", "diverged", "failure_rate", <metric>: {"mean", "median",
        "p95", "min", "max"}}}``; metric statistics are over the runs that did not diverge
        (NaN when all diverged).

    Examples
    --------
    >>> rows = [{"controller": "fosmc", "run": i, "rmse": float(i), "diverged": 0}
    ...         for i in range(3)]
    >>> summarize(rows)["fosmc"]["rmse"]["median"]
    1.0
    """
    out: dict[str, dict] = {}
    names = [c for c in CONTROLLERS if any(r["controller"] == c for r in rows)]
    names += sorted({r["controller"] for r in rows} - set(names))
    for name in names:
        sel = [r for r in rows if r["controller"] == name]
        div = np.array([bool(int(r.get("diverged", 0))) for r in sel])
        entry: dict[str, Any] = {"runs": len(sel), "diverged": int(div.sum()),
                                 "failure_rate": float(div.mean()) if sel else math.nan}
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


def _parse_row(row: Mapping[str, str]) -> dict:
    out: dict[str, Any] = {}
    for k, v in row.items():
        if k == "controller":
            out[k] = v
        elif k in ("run", "noise_seed", "diverged"):
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


def load_sweep_csv(path: str | Path) -> list[dict]:
    """Read the rows of a sweep CSV (numbers parsed, bit-exact floats).

    Parameters
    ----------
    path : str or pathlib.Path
        A CSV file written by :func:`run_sweep` (``out=``) or :meth:`SweepResult.to_csv`.

    Returns
    -------
    list of dict
        One dict per row, keyed by the header.

    Raises
    ------
    ValueError
        A value that is not a number, naming the file, the line and the column.

    Examples
    --------
    >>> import tempfile
    >>> res = run_sweep(2, SweepSpec(duration=1.0, controllers=("pi",)), workers=1)
    >>> path = Path(tempfile.mkdtemp()) / "sweep.csv"
    >>> _ = res.to_csv(path)
    >>> load_sweep_csv(path) == res.rows
    True
    """
    _, rows = read_csv_rows(path)
    out = []
    for line, r in enumerate(rows, start=2):
        try:
            out.append(_parse_row(r))
        except ValueError:
            bad = next(k for k, v in r.items() if not _parses(k, v))
            raise ValueError(f"{path}: line {line}: column {bad!r} holds {r[bad]!r}, not a "
                             "number; the file is damaged (repair or remove it)") from None
    return out


def _parses(key: str, value: str) -> bool:
    try:
        _parse_row({key: value})
    except ValueError:
        return False
    return True


def _sort_rows(rows: list[dict]) -> list[dict]:
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    return sorted(rows, key=lambda r: (order.get(r["controller"], 99), r["controller"],
                                       r["run"]))


def _meta_path(out: Path) -> Path:
    return out.with_name(out.name + ".meta.json")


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
    with contextlib.ExitStack() as stack:
        if out is not None:
            # the lock first: a second sweep on the same file fails at once, and an
            # unwritable folder is found before any computation
            out = Path(out)
            if out.is_dir():
                raise ValueError(f"out: {out} is a directory; give a CSV file name")
            try:
                out.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise OSError(exc.errno, f"cannot create the folder of {out}: "
                              f"{exc.strerror}", str(out.parent)) from None
            stack.enter_context(_results_lock(out))
        if executor is None:
            # open (or connect to) the executor before touching ``out``: an unreachable
            # scheduler must not cost the user an existing results file
            executor = stack.enter_context(open_executor(workers, scheduler,
                                                         timeout=timeout))
        return _run_sweep(indices, spec, executor, out, resume, columns, run_fn, retries,
                          progress, lock=False)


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
    indices = np.unique(np.asarray(items, dtype=np.int64))
    if indices.size == 0 or indices.min() < 0:
        raise ValueError("runs must be a non-empty list of indices >= 0")
    return indices


def check_support(spec: SweepSpec) -> None:
    """Check, before any run, that every distribution's support is a valid elevator.

    Raises
    ------
    ValueError
        Naming the parameter, its support and the elevator's own limit.
    """
    import dataclasses

    for name in spec.uncertainty.names():
        if not hasattr(spec.params, name) and name != "payload":
            continue
        for value in getattr(spec.uncertainty, name).support:
            try:
                if name == "payload":
                    spec.params.with_payload(value)
                else:
                    dataclasses.replace(spec.params, **{name: value})
            except ValueError as exc:
                lo, hi = getattr(spec.uncertainty, name).support
                raise ValueError(f"distribution of {name} reaches {value:g} (support "
                                 f"[{lo:g}, {hi:g}]), outside the elevator: {exc}") from None


def _read_meta(mp: Path) -> dict:
    """The settings recorded in a meta file; a damaged one is a ``ValueError`` naming it."""
    try:
        old = json.loads(mp.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"--resume: {mp} is not valid JSON ({exc}); remove it and drop "
                         "--resume, or use another --out") from None
    if not isinstance(old, dict):
        raise ValueError(f"--resume: {mp} holds a JSON {type(old).__name__}, not the settings "
                         "object a sweep writes; remove it and drop --resume, or use another "
                         "--out")
    return old


def _partial_path(out: Path) -> Path:
    """Where a sweep that replaces an existing ``out`` writes until it completes."""
    return out.with_name(out.name + ".partial")


def _lock_path(out: Path) -> Path:
    return out.with_name(out.name + ".lock")


@contextlib.contextmanager
def _results_lock(out: Path):
    """Hold an exclusive ``flock`` on ``<out>.lock`` for the whole sweep.

    A second sweep on the same file fails at once, naming the file and the PID written into
    the lock by its holder. The lock file is left in place (unlinking it would let a third
    sweep lock a fresh file while the second still holds the old one).
    """
    import fcntl
    import os

    path = _lock_path(out)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot create the lock file of {out}: {exc.strerror}",
                      str(path)) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise ElevatorAnalysisError(
                f"{out} is in use by another sweep (PID {holder}); wait for it to finish or "
                "choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)                 # releases the lock


def _run_sweep(indices, spec, executor, out, resume, columns, run_fn, retries, progress,
               lock=True):
    kept: list[dict] = []
    writer = None
    target = None                    # the file being appended to (``out`` or its partial)
    dropped = 0
    with contextlib.ExitStack() as stack:
        if out is not None:
            out = Path(out)
            if lock:
                stack.enter_context(_results_lock(out))
            meta = json.dumps(spec.to_dict(), indent=1, sort_keys=True)
            partial = _partial_path(out)
            if resume:
                # an interrupted replacement of ``out`` is continued first, else ``out``
                target = (partial if partial.exists() and partial.stat().st_size > 0
                          else out)
            else:
                target = partial if out.exists() and out.stat().st_size > 0 else out
            if resume and target.exists() and target.stat().st_size > 0:
                mp = _meta_path(target)
                if not mp.exists():
                    raise ValueError(f"--resume: {mp} is missing, so the settings of {target} "
                                     "cannot be checked; use another --out or drop --resume")
                old = _read_meta(mp)
                if old != json.loads(meta):
                    raise ValueError(f"--resume: {target} was written with different settings"
                                     f" (see {mp}); use another --out or drop --resume")
                writer = CsvAppender(target, columns)   # checks the header, drops a partial line
                rows = load_sweep_csv(target)
                kept = _unique_rows(rows)
                dropped = len(rows) - len(kept)
                if dropped:
                    # rewrite the file without the repeats (atomically), so that they are
                    # gone for good and not dropped again on every resume
                    _rewrite_csv(target, columns, _sort_rows(kept))
            else:
                target.parent.mkdir(parents=True, exist_ok=True)
                partial.unlink(missing_ok=True)
                _meta_path(partial).unlink(missing_ok=True)
                if target == out:
                    out.unlink(missing_ok=True)
                writer = CsvAppender(target, columns)
            atomic_write_text(_meta_path(target), meta + "\n")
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
            if writer is not None:
                writer.append(rows)
            new_rows.extend(rows)

        sizes = [len(t[2]) for t in tasks]
        if tasks:
            try:
                run_chunks(run_fn, tasks, executor, on_result, retries=retries,
                           progress=progress, sizes=sizes)
            except KeyboardInterrupt as exc:
                if target is None or isinstance(exc, SweepInterrupted):
                    raise
                where = (f"{target} (a --resume continues it; {out} is unchanged until it "
                         "completes)" if target != out else f"{out} (--resume continues it)")
                raise SweepInterrupted(f"{len(new_rows)} new rows kept in {where}") from None
        if target is not None and target != out:
            # the replacement is complete: results first, then their settings (a kill in
            # between leaves new rows with old settings, which --resume refuses)
            import os

            os.replace(target, out)
            os.replace(_meta_path(target), _meta_path(out))
    rows = _sort_rows(kept + [dict(r) for r in new_rows])
    return SweepResult(rows=rows, spec=spec, computed=len(new_rows), path=out,
                       dropped_duplicates=dropped)


def _rewrite_csv(path: Path, columns: Sequence[str], rows: list[dict]) -> None:
    import csv
    import io

    from elevator_analysis.robustness.executors import format_value

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([format_value(r[c]) for c in columns])
    atomic_write_text(path, buf.getvalue())


def _unique_rows(rows: list[dict]) -> list[dict]:
    """One row per (controller, run): a resumed file never counts a run twice."""
    seen: dict[tuple, dict] = {}
    for r in rows:
        seen.setdefault((r["controller"], r["run"]), r)
    return list(seen.values())
