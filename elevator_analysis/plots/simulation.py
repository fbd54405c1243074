"""Figures of closed-loop simulations: the equivalents of the paper's Figs. 3–10.

Every function takes :class:`~elevator_analysis.simulation.results.SimulationResult` objects (or
rows of :func:`~elevator_analysis.simulation.simulator.comparison_rows`) and returns a
:class:`matplotlib.figure.Figure` without touching pyplot.

Examples
--------
>>> from elevator_analysis.simulation.simulator import compare, paper_cases
>>> res = compare({1: paper_cases(h=5e-3, duration=2.0)[1]}, ride=False)
>>> fig = plot_case(res, 1)
>>> len(fig.axes)
3
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from elevator_analysis.plots import CONTROLLER_COLORS, CONTROLLER_LABELS, new_figure

__all__ = ["plot_runs", "PANELS", "plot_case", "plot_cases", "plot_error_bars",
           "plot_reductions", "plot_disturbance_estimate", "plot_car_vs_sheave", "envelope"]


def _label(name: str) -> str:
    return CONTROLLER_LABELS.get(name, name)


def _color(name: str):
    return CONTROLLER_COLORS.get(name)


def _of_case(results: Mapping[tuple, object], case) -> dict[str, object]:
    """This case's runs, the observer-based controller last (drawn on top)."""
    runs = {name: r for (c, name), r in results.items() if c == case}
    return dict(sorted(runs.items(), key=lambda kv: kv[0] == "fosmc-obs"))


MAX_POINTS = 2500
"""Signals longer than this are drawn as their min/max envelope over bins (so a chattering
torque keeps its band) — this keeps the PNG/SVG small and fast to write."""


def envelope(t, y, max_points: int = MAX_POINTS):
    """``(t, y)`` reduced to the min/max of ``max_points // 2`` bins (unchanged if short).

    Examples
    --------
    >>> t = np.arange(10000.0); y = np.sin(t)
    >>> te, ye = envelope(t, y, 100)
    >>> te.size, float(ye.max()) == float(y.max())
    (100, True)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if n <= max_points:
        return t, y
    bins = max_points // 2
    m = n // bins
    tt = t[: bins * m].reshape(bins, m)
    yy = y[: bins * m].reshape(bins, m)
    nan = np.isnan(yy)        # a diverged run is NaN from its divergence on: keep the gap
    lo = np.argmin(np.where(nan, np.inf, yy), axis=1)
    hi = np.argmax(np.where(nan, -np.inf, yy), axis=1)
    first = np.minimum(lo, hi)
    second = np.maximum(lo, hi)
    rows = np.arange(bins)
    te = np.column_stack([tt[rows, first], tt[rows, second]]).ravel()
    ye = np.column_stack([yy[rows, first], yy[rows, second]]).ravel()
    return te, ye


def _plot(ax, t, y, **kw):
    ax.plot(*envelope(t, y), **kw)


PANELS = ("speed", "car_speed", "error", "car_error", "torque", "disturbance")
"""Named panels of :func:`plot_runs`; any other signal name of ``result.signals`` (e.g.
``"x_car"``, ``"a_car"``, ``"s"``) is a panel of its own."""

# panel -> (title, quantity, signal drawn per run, reference drawn once per distinct v_ref)
_PANEL_SPEC = {
    "speed": ("speed tracking", "rim speed", "v_sheave", True),
    "car_speed": ("car speed", "car speed", "v_car", True),
    "error": ("tracking errors", "error v_ref − v_sheave", "error", False),
    "car_error": ("car-speed errors", "error v_ref − v_car", "car_error", False),
    "torque": ("drive torques", "torque", "torque", False),
    "disturbance": ("lumped disturbance", "D̂ (dashed: true D)", "d_hat", False),
}
_LEGEND_MAX = 12     # more runs than this: no legend (it would hide the curves)


def _signals(r) -> dict:
    if not getattr(r, "stored", True):
        raise ValueError("the signals of this run were not stored "
                         "(simulate_batch(..., store_signals=False)); nothing to plot")
    return r.signals


def _panel(ax, runs: Mapping[str, object], panel: str, letter: str) -> None:
    """Draw one panel of :func:`plot_runs` on ``ax`` (units from ``result.signals``)."""
    first = _signals(next(iter(runs.values())))
    if panel in _PANEL_SPEC:
        title, quantity, name, reference = _PANEL_SPEC[panel]
    elif panel in first:
        title, quantity, name, reference = panel, panel, panel, False
    else:
        raise ValueError(f"unknown panel {panel!r}; choose from {list(PANELS)} or a signal "
                         f"name: {list(first)}")
    many = len(runs) > _LEGEND_MAX
    lw = 0.5 if many else {"torque": 0.6, "speed": 0.9, "car_speed": 0.9}.get(panel, 0.7)
    for label, r in runs.items():
        sig = _signals(r)
        if panel == "disturbance":
            _plot(ax, r.t, sig["d_true"][0], color="0.3", lw=0.8, ls="--")
        _plot(ax, r.t, sig[name][0], color=_color(label), lw=lw, label=_label(label))
    if reference:
        refs: list = []
        for r in runs.values():
            v = r.v_ref
            if not any(v is w or np.array_equal(v, w, equal_nan=True) for w in refs):
                refs.append(v)
        for i, v in enumerate(refs):
            _plot(ax, first["t"][0], v, color=_color("reference"), lw=1.0, ls="--",
                  label="reference" if i == 0 else None)
    ax.set_ylabel(f"{quantity} [{first[name][1]}]")
    ax.set_title(f"({letter}) {title}")
    if not many:
        ax.legend(loc="upper right", fontsize=8)


def plot_runs(runs: Mapping[str, object] | Mapping[object, Mapping[str, object]],
              panels: Sequence[str] = ("speed", "error", "torque"), *,
              title: str | None = None, grid: bool = False):
    """Signals of several runs overlaid, one panel per row (the case figures' layout).

    Parameters
    ----------
    runs : mapping
        ``{label: SimulationResult}``, drawn in order (the last on top); a label that is a
        controller name gets that controller's colour. With ``grid=True``, a mapping
        ``{column title: {label: SimulationResult}}``: one column of panels per entry.
    panels : sequence of str
        Rows, top to bottom: ``"speed"`` (rim speed and reference), ``"car_speed"`` (car
        speed and reference), ``"error"`` (``v_ref − v_sheave``), ``"car_error"``,
        ``"torque"``, ``"disturbance"`` (estimate D̂, true D dashed), or the name of any
        signal in ``result.signals``. Units come from ``result.signals``.
    title : str, optional
        Figure title.
    grid : bool
        ``runs`` maps column titles to runs.

    Returns
    -------
    matplotlib.figure.Figure
        ``len(panels)`` rows of axes (times the number of columns), time [s] on the bottom
        row; no pyplot state.

    Raises
    ------
    ValueError
        No runs, an unknown panel, or a run whose signals were not stored.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ride=False)
    >>> fig = plot_runs({name: r for (_, name), r in res.items()}, ["speed", "torque"])
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['rim speed [m/s]', 'torque [N·m]']
    """
    columns = dict(runs) if grid else {None: runs}
    if not columns or any(not col for col in columns.values()):
        raise ValueError("no runs to plot")
    panels = list(panels)
    if not panels:
        raise ValueError("panels must name at least one panel")
    ncol = len(columns)
    fig, axes = new_figure(len(panels), ncol,
                           figsize=(8.0 if ncol == 1 else 4.2 * ncol + 0.5,
                                    2.5 * len(panels) + 1.0),
                           sharex="col", squeeze=False)
    for j, (heading, col) in enumerate(columns.items()):
        for i, panel in enumerate(panels):
            _panel(axes[i, j], col, panel, "abcdefghijklmnopqrstuvwxyz"[i % 26])
        axes[-1, j].set_xlabel("time [s]")
        if heading is not None:
            axes[0, j].set_title(f"{heading}\n{axes[0, j].get_title()}")
    if title:
        fig.suptitle(title)
    return fig


def plot_case(results: Mapping[tuple, object], case, *, title: str | None = None,
              panels: Sequence[str] = ("speed", "error", "torque")):
    """(a) speed tracking, (b) tracking errors, (c) torques of one case (paper Figs. 3/5/7/9).

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}`` as returned by
        :func:`~elevator_analysis.simulation.simulator.compare`.
    case
        The case key to plot.
    title : str, optional
        Figure title (default: the case name, payload and profile).
    panels : sequence of str
        Rows of the figure, see :func:`plot_runs`.
    """
    runs = _of_case(results, case)
    if not runs:
        raise ValueError(f"no results for case {case!r}")
    c = next(iter(runs.values())).case
    return plot_runs(runs, panels,
                     title=title or f"case {case}: {c.payload:g} kg, "
                                    f"{getattr(c.profile, 'name', '')}, h = {c.h * 1e3:g} ms")


def plot_cases(results: Mapping[tuple, object], cases: Sequence | None = None,
               panels: Sequence[str] = ("speed", "error", "torque"), *,
               title: str | None = None):
    """The controllers' runs of several cases overlaid, one column of panels per case.

    One case gives exactly :func:`plot_case` (the report's case figure).

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}`` as returned by
        :func:`~elevator_analysis.simulation.simulator.compare`.
    cases : sequence, optional
        Case keys, in column order (default: all, in the order of ``results``).
    panels : sequence of str
        Rows, see :func:`plot_runs`.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        A case key without results.
    """
    keys = list(dict.fromkeys(c for c, _ in results)) if cases is None else list(cases)
    if len(keys) == 1:
        return plot_case(results, keys[0], title=title, panels=panels)
    columns = {}
    for c in keys:
        columns[f"case {c}"] = _of_case(results, c)
        if not columns[f"case {c}"]:
            raise ValueError(f"no results for case {c!r}")
    names = {n for _, n in results}
    return plot_runs(columns, panels, grid=True,
                     title=title or f"{len(keys)} cases × {len(names)} controllers")


def plot_error_bars(rows: Sequence[Mapping], *, car: bool = False):
    """MAE and RMSE per case and controller as grouped bars (paper Figs. 4/6/8/10).

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`~elevator_analysis.simulation.simulator.comparison_rows`.
    car : bool
        Plot the car-speed errors instead of the rim-speed errors.
    """
    cases = list(dict.fromkeys(r["case"] for r in rows))
    names = list(dict.fromkeys(r["controller"] for r in rows))
    lookup = {(r["case"], r["controller"]): r for r in rows}
    fig, axes = new_figure(1, 2, figsize=(9.0, 3.8))
    width = 0.8 / max(1, len(names))
    x = np.arange(len(cases))
    for ax, metric in zip(axes, ("mae", "rmse"), strict=True):
        key = f"car_{metric}" if car else metric
        for i, name in enumerate(names):
            vals = [lookup[(c, name)][key] if (c, name) in lookup else np.nan for c in cases]
            ax.bar(x + (i - (len(names) - 1) / 2) * width, vals, width, color=_color(name),
                   label=_label(name))
        ax.set_xticks(x, [f"case {c}" for c in cases])
        ax.set_yscale("log")
        ax.set_ylabel(f"{'car ' if car else ''}{metric.upper()} [m/s]")
        ax.grid(axis="y", which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(("car" if car else "rim") + "-speed tracking errors (log scale)")
    return fig


def plot_reductions(reduction_rows: Sequence[Mapping]):
    """Our reductions of MAE/RMSE [%] by FOSMC + observer next to the paper's.

    Parameters
    ----------
    reduction_rows : sequence of dict
        Rows of :func:`~elevator_analysis.simulation.simulator.reductions`.
    """
    labels = [f"{r['case']}\n{r['metric'].upper()} vs\n{_label(r['versus'])}"
              for r in reduction_rows]
    ours = [r["ours"] for r in reduction_rows]
    paper = [np.nan if r["paper"] is None else r["paper"] for r in reduction_rows]
    fig, ax = new_figure(1, 1, figsize=(10.0, 4.0))
    x = np.arange(len(labels))
    ax.bar(x - 0.2, ours, 0.4, color="tab:red", label="ours (computed)")
    ax.bar(x + 0.2, paper, 0.4, color="0.6", label="paper (reported)")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("reduction [%]")
    ax.set_ylim(min(0.0, np.nanmin(ours) - 5), 105)
    ax.axhline(0, color="k", lw=0.6)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("reduction of the tracking error by FOSMC + observer")
    return fig


def plot_disturbance_estimate(results: Mapping[tuple, object], name: str = "fosmc-obs"):
    """The observer's estimate D̂ against the true lumped disturbance D, per case.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}``.
    name : str
        Controller whose observer is shown.
    """
    runs = {c: r for (c, n), r in results.items() if n == name}
    fig, axes = new_figure(len(runs), 1, figsize=(8.0, 2.2 * len(runs) + 0.6), sharex=True,
                           squeeze=False)
    for ax, (case, r) in zip(axes[:, 0], runs.items(), strict=True):
        _plot(ax, r.t, r.d_true, color="0.3", lw=0.8, label="true D")
        _plot(ax, r.t, r.d_hat, color=_color(name), lw=0.8, ls="--", label="estimate D̂")
        ax.set_ylabel(f"case {case}\n[m/s²]")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"lumped disturbance D and its FASMO estimate ({_label(name)})")
    return fig


def plot_car_vs_sheave(results: Mapping[tuple, object], case):
    """Car speed against rim speed for each controller of one case (the rope's effect).

    Top: the car-speed error ``v_ref − v_car`` (what passengers feel); bottom: the rope
    speed difference ``v_sheave − v_car``.
    """
    runs = _of_case(results, case)
    fig, axes = new_figure(2, 1, figsize=(8.0, 5.0), sharex=True)
    for name, r in runs.items():
        _plot(axes[0], r.t, r.v_ref - r.v_car, color=_color(name), lw=0.7,
              label=_label(name))
        _plot(axes[1], r.t, r.v_sheave - r.v_car, color=_color(name), lw=0.7,
              label=_label(name))
    axes[0].set_ylabel("v_ref − v_car [m/s]")
    axes[1].set_ylabel("v_sheave − v_car [m/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"case {case}: car speed against sheave speed")
    return fig
