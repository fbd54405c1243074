"""Results of the sampled-data simulator: :class:`SimulationResult` and :class:`BatchResult`.

A :class:`BatchResult` holds the ``(N, B)`` signal arrays of one batched time loop and the
``(B,)`` metrics; indexing it gives the :class:`SimulationResult` of one run (column views,
no copy). See :func:`elevator_analysis.simulation.simulator.simulate_batch`.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from elevator_analysis._quantities import METRICS, SIGNALS, Signal
from elevator_analysis.io import atomic_write_text, to_jsonable

__all__ = ["SimulationResult", "BatchResult", "ComparisonResult", "UNITS", "CSV_COLUMNS",
           "METRIC_UNITS", "SIGNALS", "Signal", "LOOP_SIGNALS", "METRICS"]

UNITS = {sig.name: sig.unit for sig in SIGNALS}
"""Unit of every signal of a result (``s`` is in the unit of the controller's surface; for
the FOSMC and PISMC surfaces of this toolkit that is m/s)."""

CSV_COLUMNS = [sig.name for sig in SIGNALS]
"""Columns of :meth:`SimulationResult.to_csv`, in order."""

_SIGNALS = tuple(sig.name for sig in SIGNALS if sig.source in ("reference", "loop"))
LOOP_SIGNALS = tuple(sig.name for sig in SIGNALS if sig.source == "loop")
"""The signals the time loop logs."""

METRIC_UNITS = {m.name: m.unit for m in METRICS}
"""Unit of every key of ``result.metrics``."""




@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One closed-loop run: signals with units, settings, metrics.

    Attributes
    ----------
    case : Case
        The case simulated (its ``params`` is the true plant).
    controller : str
        Controller name (``"fosmc-obs"``, ``"fosmc"``, ``"pismc"`` or a user's).
    gains : dict
        The controller's gains (this run's values where gains vary across a batch).
    design : ElevatorParams
        The nominal model the controller was designed on.
    t, v_ref, a_ref, v_sheave, v_meas, v_car, x_car, a_car, a_sheave, torque, d_hat, d_true, s
        Signals at the sample instants, see :data:`UNITS`. ``v_meas`` is the (noisy) speed the
        controller saw; ``a_car``/``a_sheave`` are the true accelerations of the car and the
        rim right after the torque of that sample is applied; ``d_true`` is the true lumped
        disturbance ``a_sheave − (−(H/J) v_sheave + (R/J) torque)`` with the *nominal*
        ``H, J, R``; ``d_hat`` the observer's estimate (zeros without one).
    metrics : dict
        See :data:`METRIC_UNITS` (``mae``, ``rmse`` of ``v_ref − v_sheave``; ``car_*`` of
        ``v_ref − v_car``; torque peak, variation and saturation; ride quality ``ride_*``;
        ``rollback``, the largest car displacement against the travel direction after brake
        release [m]; ``stop_error``, ``|x_car − x_ref,end|`` at the last sample once the
        reference has stopped (NaN while it moves) [m]; ``start_jerk``, the peak car jerk
        ``|Δa_car|/h`` over ``t ≤ 0.5`` s [m/s³]).
    diverged : bool
        True when the run diverged and was marked (``on_divergence="mark"``); its signals
        are NaN from ``divergence_time`` on and its metrics NaN.
    divergence : str or None
        The divergence message.
    divergence_time : float or None
        When divergence was detected [s].
    information : dict or None
        The controller's information level, ``{"level", "design_payload"}``
        (:mod:`~elevator_analysis.controllers.information`; None for a controller written in
        Python).

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import simulate   # doctest: +SKIP
    >>> res = simulate(paper_cases()[1], controller("fosmc-obs"))   # doctest: +SKIP
    >>> res.metrics["rmse"], res.signals["torque"][1]   # doctest: +SKIP
    (0.0012, 'N·m')
    """

    case: Any
    controller: str
    gains: dict
    design: Any
    t: np.ndarray
    # one field per "reference" and "loop" signal of SIGNALS, in its order (a test checks it);
    # None when not stored
    v_ref: np.ndarray | None
    a_ref: np.ndarray | None
    v_sheave: np.ndarray | None
    v_meas: np.ndarray | None
    v_car: np.ndarray | None
    x_car: np.ndarray | None
    a_car: np.ndarray | None
    a_sheave: np.ndarray | None
    torque: np.ndarray | None
    d_hat: np.ndarray | None
    d_true: np.ndarray | None
    s: np.ndarray | None
    metrics: dict = field(default_factory=dict)
    diverged: bool = False
    divergence: str | None = None
    divergence_time: float | None = None
    information: dict | None = None

    @property
    def params(self):
        """The true plant's :class:`~elevator_analysis.model.params.ElevatorParams`."""
        return self.case.params

    @property
    def error(self) -> np.ndarray:
        """Rim-speed tracking error ``v_ref − v_sheave`` [m/s]."""
        return self.v_ref - self.v_sheave

    @property
    def car_error(self) -> np.ndarray:
        """Car-speed tracking error ``v_ref − v_car`` [m/s]."""
        return self.v_ref - self.v_car

    @property
    def stored(self) -> bool:
        """Whether the signals were kept (``simulate_batch(..., store_signals=True)``)."""
        return self.v_sheave is not None

    @property
    def signals(self) -> dict[str, tuple[np.ndarray, str]]:
        """``{name: (array, unit)}`` for every column of :data:`CSV_COLUMNS` that was kept."""
        out = {}
        for name in CSV_COLUMNS:
            try:
                value = getattr(self, name)
            except TypeError:          # error / car_error of signals not kept
                continue
            if value is not None:
                out[name] = (value, UNITS[name])
        return out

    @property
    def settings(self) -> dict:
        """Case, controller, gains, information level and divergence flags (JSON-friendly)."""
        return {"case": self.case.to_dict(), "controller": self.controller,
                "gains": self.gains, "information": self.information, "diverged": self.diverged,
                "divergence": self.divergence}

    def to_dict(self) -> dict:
        """Metrics, their units and the settings (no signals), JSON-friendly.

        Returns
        -------
        dict
            JSON-serialisable.
        """
        return to_jsonable({"case": self.case.name, "controller": self.controller,
                          "metrics": dict(self.metrics),
                          "metric_units": {k: METRIC_UNITS.get(k, "") for k in self.metrics},
                          "settings": self.settings, "params": self.params.to_dict()})

    def to_json(self, path=None, indent: int = 2) -> str:
        """:meth:`to_dict` as JSON text; written atomically to ``path`` when given.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.
        indent : int
            Indentation of the JSON text.

        Returns
        -------
        str
            The JSON text.
        """
        text = json.dumps(self.to_dict(), indent=indent) + "\n"
        if path is not None:
            atomic_write_text(path, text)
        return text

    def to_csv(self, path=None) -> str:
        """Signals as CSV, one row per sample.

        The header row is exactly :data:`CSV_COLUMNS` (``t, v_ref, a_ref, v_sheave, …``);
        units are in :data:`UNITS`. Values at full precision (``repr``). Written atomically
        to ``path`` when given; the text is returned either way.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.

        Returns
        -------
        str
            The CSV text.

        Raises
        ------
        ValueError
            If the run was simulated with ``store_signals=False``.
        """
        if not self.stored:
            raise ValueError("the signals of this run were not stored "
                             "(simulate_batch(..., store_signals=False)); nothing to export")
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        cols = np.column_stack([np.asarray(getattr(self, c), dtype=float) for c in CSV_COLUMNS])
        for row in cols.tolist():
            w.writerow([repr(v) for v in row])
        text = buf.getvalue()
        if path is not None:
            atomic_write_text(path, text)
        return text

    def to_pandas(self):
        """The signals as a :class:`pandas.DataFrame`, one row per sample.

        Columns are those of :meth:`to_csv` (``t, v_ref, a_ref, v_sheave, …``, float64), so
        ``pandas.read_csv`` of that text gives the same frame. ``attrs`` holds ``units``
        (``{column: unit}``), ``case``, ``controller``, ``metrics``, ``metric_units`` and
        ``settings``.

        Returns
        -------
        pandas.DataFrame
            One row per sample.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).
        ValueError
            If the run was simulated with ``store_signals=False``.

        Examples
        --------
        >>> from elevator_analysis.simulation.cases import paper_cases
        >>> from elevator_analysis.controllers.factory import controller
        >>> from elevator_analysis.simulation.simulator import simulate
        >>> res = simulate(paper_cases(h=5e-3, duration=1.0)[1], controller("pismc"))
        >>> df = res.to_pandas()
        >>> df.attrs["units"]["torque"], len(df) == res.t.size
        ('N·m', True)
        """
        from elevator_analysis._tabular import require_pandas, signals_frame

        require_pandas()
        if not self.stored:
            raise ValueError("the signals of this run were not stored "
                             "(simulate_batch(..., store_signals=False)); nothing to export")
        d = self.to_dict()
        return signals_frame(self.signals, {k: d[k] for k in ("case", "controller", "metrics",
                                                              "metric_units", "settings")})

    def plot(self, panels: Sequence[str] = ("speed", "car_speed", "error", "torque"), *,
             title: str | None = None):
        """Speed tracking, car speed, tracking error and torque of this run, one panel each.

        Parameters
        ----------
        panels : sequence of str
            Rows of the figure: ``"speed"``, ``"car_speed"``, ``"error"``, ``"car_error"``,
            ``"torque"``, ``"disturbance"`` or any signal name of :attr:`signals` (see
            :func:`elevator_analysis.plots.simulation.plot_runs`).
        title : str, optional
            Figure title (default: case, controller and RMSE).

        Returns
        -------
        matplotlib.figure.Figure
            Not shown and not registered with pyplot; save it with ``fig.savefig`` or
            :func:`elevator_analysis.plots.save_figure`.

        Examples
        --------
        >>> from elevator_analysis.simulation.cases import paper_cases
        >>> from elevator_analysis.controllers.factory import controller
        >>> from elevator_analysis.simulation.simulator import simulate
        >>> res = simulate(paper_cases(h=5e-3, duration=1.0)[1], controller("pismc"))
        >>> fig = res.plot(["speed", "torque"])
        >>> [ax.get_ylabel() for ax in fig.axes]
        ['rim speed [m/s]', 'torque [N·m]']
        """
        from elevator_analysis.plots.simulation import plot_runs

        if title is None:
            title = (f"{self.case.name}: {self.controller}, rim-speed RMSE "
                     f"{self.metrics.get('rmse', float('nan')):.3g} m/s"
                     + (f" (diverged at {self.divergence_time:g} s)" if self.diverged else ""))
        return plot_runs({self.controller: self}, panels, title=title)

    def __repr__(self) -> str:
        m = self.metrics
        nan = float("nan")
        case = self.case
        run = f"{case.duration:g} s at h = {case.h * 1e3:g} ms"
        state = (f"diverged at t = {self.divergence_time:g} s" if self.diverged
                 else f"rmse={m.get('rmse', nan):.4g} m/s, mae={m.get('mae', nan):.4g} m/s, "
                      f"car_rmse={m.get('car_rmse', nan):.4g} m/s, "
                      f"peak_torque={m.get('peak_torque', nan):.5g} N·m")
        return (f"SimulationResult(case={case.name!r}, controller={self.controller!r}, {run}, "
                f"{state})")


class BatchResult(Sequence):
    """The runs of one batched time loop; a sequence of :class:`SimulationResult`.

    Built by :func:`~elevator_analysis.simulation.simulator.simulate_batch`. Each parameter
    is kept as the attribute of the same name (``times`` as ``divergence_times``).

    Parameters
    ----------
    t : ndarray (N,)
        Sample instants [s].
    signals : dict of ndarray (N, B)
        ``v_ref, a_ref, v_sheave, v_meas, v_car, x_car, a_car, a_sheave, torque, d_hat,
        d_true, s`` (units in :data:`UNITS`).
    metrics : dict of ndarray (B,)
        One array per metric key.
    diverged : ndarray of bool (B,)
        Runs marked as diverged.
    messages : list of str or None
        Each run's divergence message (None for a run that did not diverge).
    times : list of float or None
        When each run diverged [s] (None for a run that did not).
    cases, controllers, gains, designs : list
        Each run's :class:`Case`, controller name, gains dict and nominal
        :class:`ElevatorParams`, of length B.
    elapsed : float
        Wall time of the time loop [s].
    information : list of dict or None, optional
        Each run's controller's information level (:attr:`SimulationResult.information`).

    Examples
    --------
    >>> from elevator_analysis.simulation.cases import paper_cases
    >>> from elevator_analysis.controllers.factory import controller
    >>> from elevator_analysis.simulation.simulator import simulate_batch
    >>> cases = paper_cases(h=5e-3, duration=1.0)
    >>> batch = simulate_batch([cases[1], cases[2]], controller("pismc"))
    >>> len(batch), batch.failures, batch[1].case.name
    (2, [], 'case2')
    """

    def __init__(self, t, signals, metrics, diverged, messages, times, cases, controllers,
                 gains, designs, elapsed=float("nan"), information=None):
        self.t = t
        self.signals = signals
        self.metrics = metrics
        self.diverged = diverged
        self.messages = messages
        self.divergence_times = times
        self.cases = list(cases)
        self.controllers = list(controllers)
        self.gains = list(gains)
        self.designs = list(designs)
        self.information = list(information) if information is not None else [None] * len(
            self.cases)
        self.elapsed = elapsed

    def __len__(self) -> int:
        return len(self.cases)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"run index {i} out of range for a batch of {n}")
        i %= n
        sig = {k: None for k in _SIGNALS}
        sig.update({k: v[:, i] for k, v in self.signals.items() if v is not None})
        return SimulationResult(
            case=self.cases[i], controller=self.controllers[i], gains=self.gains[i],
            design=self.designs[i], t=self.t, **sig,
            metrics={k: float(v[i]) for k, v in self.metrics.items()},
            diverged=bool(self.diverged[i]), divergence=self.messages[i],
            divergence_time=self.divergence_times[i], information=self.information[i])

    @property
    def failures(self) -> list[int]:
        """Indices of the runs marked as diverged."""
        return [int(i) for i in np.flatnonzero(self.diverged)]

    def metrics_table(self) -> list[dict]:
        """One row per run: ``{"index", "case", "controller", <metrics>, "diverged"}``.

        Returns
        -------
        list of dict
            One dict per run.
        """
        rows = []
        for i in range(len(self)):
            row = {"index": i, "case": self.cases[i].name, "controller": self.controllers[i]}
            row.update({k: float(v[i]) for k, v in self.metrics.items()})
            row["diverged"] = bool(self.diverged[i])
            rows.append(row)
        return rows

    def _table(self) -> tuple[list[dict], list[str], dict]:
        rows = self.metrics_table()
        keys = [k for k in self.metrics if k != "diverged"]   # the run's flag comes last
        columns = ["index", "case", "controller", *keys, "diverged"]
        units = {k: METRIC_UNITS.get(k, "") for k in keys} | {"diverged": "-"}
        return rows, columns, units

    def to_csv(self, path=None) -> str:
        """The per-run metrics as CSV, one row per run (:meth:`metrics_table`).

        Columns ``index, case, controller, <metric keys>, diverged`` (``diverged`` as
        ``1``/``0``; units in :data:`METRIC_UNITS`). Written atomically to ``path`` when
        given; the text is returned either way.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.

        Returns
        -------
        str
            The CSV text.
        """
        from elevator_analysis._tabular import rows_csv

        rows, columns, _ = self._table()
        return rows_csv(rows, columns, path)

    def to_pandas(self):
        """The per-run metrics as a :class:`pandas.DataFrame`, one row per run.

        The same columns as :meth:`to_csv`; ``attrs["units"]`` gives each column's unit.
        The signals of run ``i`` are ``batch[i].to_pandas()``.

        Returns
        -------
        pandas.DataFrame
            One row per run.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).

        Examples
        --------
        >>> from elevator_analysis.simulation.cases import paper_cases
        >>> from elevator_analysis.controllers.factory import controller
        >>> from elevator_analysis.simulation.simulator import simulate_batch
        >>> cases = paper_cases(h=5e-3, duration=1.0)
        >>> batch = simulate_batch([cases[1], cases[3]], controller("fosmc"))
        >>> df = batch.to_pandas()
        >>> list(df["case"]), df.attrs["units"]["rmse"]
        (['case1', 'case3'], 'm/s')
        >>> [len(ax.get_lines()) for ax in batch.plot(["error", "torque"]).axes]
        [2, 2]
        """
        from elevator_analysis._tabular import rows_frame

        rows, columns, units = self._table()
        return rows_frame(rows, columns, units)

    def _labels(self, runs: Sequence[int]) -> list[str]:
        names = [self.controllers[i] for i in runs]
        cases = {self.cases[i].name for i in runs}
        if len(set(names)) == len(names):      # one run per controller: colour by name
            return names if len(cases) == 1 else [f"{n} ({self.cases[i].name})"
                                                  for n, i in zip(names, runs, strict=True)]
        return [f"run {i}: {self.cases[i].name}, {self.controllers[i]}" for i in runs]

    def plot(self, panels: Sequence[str] = ("speed", "error", "torque"), *,
             runs: Sequence[int] | None = None, title: str | None = None):
        """The signals of the runs overlaid, one panel per row (as the case figures).

        Parameters
        ----------
        panels : sequence of str
            See :meth:`SimulationResult.plot`.
        runs : sequence of int, optional
            Indices of the runs to draw (default: all; more than 12 are drawn without a
            legend).
        title : str, optional
            Figure title.

        Returns
        -------
        matplotlib.figure.Figure

        Raises
        ------
        ValueError
            The signals were not stored (``store_signals=False``), or a bad panel.
        """
        from elevator_analysis.plots.simulation import plot_runs

        idx = list(range(len(self))) if runs is None else [int(i) for i in runs]
        results = [self[i] for i in idx]
        labels = self._labels([i % len(self) for i in idx])
        if title is None:
            title = f"{len(idx)} of {len(self)} runs, {int(np.sum(self.diverged))} diverged"
        return plot_runs(dict(zip(labels, results, strict=True)), panels, title=title)

    def __repr__(self) -> str:
        return (f"BatchResult(runs={len(self)}, samples={self.t.size}, "
                f"diverged={int(np.sum(self.diverged))}, elapsed={self.elapsed:.3g} s)")


class ComparisonResult(dict):
    """What :func:`~elevator_analysis.simulation.simulator.compare` returns: a plain ``dict``
    ``{(case_key, controller): SimulationResult}`` (everything a dict does works as
    before), plus :meth:`plot`, :meth:`to_pandas` and :meth:`to_csv`.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ride=False)
    >>> isinstance(res, dict), sorted(name for _, name in res)
    (True, ['fosmc', 'fosmc-obs', 'pi', 'pismc', 'pismc-obs'])
    >>> len(res.plot().axes)   # speed; error and torque of the smooth and the chattering laws
    5
    """

    @property
    def cases(self) -> list:
        """The case keys, in order."""
        return list(dict.fromkeys(case for case, _ in self))

    def _table(self) -> tuple[list[dict], list[str], dict]:
        keys = [k for k in (next(iter(self.values())).metrics if self else {})
                if k != "diverged"]                      # the run's flag comes last
        rows = [{"case": case, "controller": name, **{k: r.metrics[k] for k in keys},
                 "diverged": r.diverged} for (case, name), r in self.items()]
        units = {k: METRIC_UNITS.get(k, "") for k in keys} | {"diverged": "-"}
        return rows, ["case", "controller", *keys, "diverged"], units

    def to_csv(self, path=None) -> str:
        """Metrics as CSV, one row per ``(case, controller)``: ``case, controller, <metric
        keys>, diverged`` (1/0). Written atomically to ``path`` when given.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.

        Returns
        -------
        str
            The CSV text.
        """
        from elevator_analysis._tabular import rows_csv

        rows, columns, _ = self._table()
        return rows_csv(rows, columns, path)

    def to_pandas(self):
        """Metrics as a :class:`pandas.DataFrame`, one row per ``(case, controller)``.

        The columns of :meth:`to_csv`; ``attrs["units"]`` gives each column's unit.

        Returns
        -------
        pandas.DataFrame
            One row per ``(case, controller)``.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).
        """
        from elevator_analysis._tabular import rows_frame

        rows, columns, units = self._table()
        return rows_frame(rows, columns, units)

    def plot(self, case=None, panels: Sequence[str] = ("speed", "error", "torque"), *,
             title: str | None = None):
        """The controllers' runs overlaid: one case (the report's case figure), or every
        case side by side, one column each.

        Parameters
        ----------
        case : optional
            A case key; default all cases (a single case gives the report's case figure).
        panels : sequence of str
            Rows, see :meth:`SimulationResult.plot`.
        title : str, optional
            Figure title.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from elevator_analysis.plots.simulation import plot_cases

        return plot_cases(self, None if case is None else [case], panels, title=title)
