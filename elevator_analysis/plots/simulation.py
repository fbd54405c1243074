"""Figures of closed-loop simulations: the equivalents of the paper's Figs. 3–10.

Every function takes :class:`~elevator_analysis.simulation.results.SimulationResult` objects (or
rows of :func:`~elevator_analysis.simulation.simulator.comparison_rows`) and returns a
:class:`matplotlib.figure.Figure` without touching pyplot.

Examples
--------
>>> from elevator_analysis.simulation.simulator import compare, paper_cases
>>> res = compare({1: paper_cases(h=2e-3, duration=2.0)[1]}, ride=False)
>>> fig = plot_case(res, 1)          # FOSMC and PISMC chatter: errors and torques split
>>> len(fig.axes)
5
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from elevator_analysis.plots import (
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    figure_axes,
    legend_outside,
    new_figure,
)

__all__ = ["plot_runs", "PANELS", "plot_case", "plot_cases", "plot_error_bars",
           "plot_reductions", "plot_disturbance_estimate", "plot_car_vs_sheave", "envelope",
           "band", "switches", "BAND_SAMPLES", "BAND_FRACTION", "SWITCHING_RATIO"]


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

    Each bin keeps its lowest and its highest sample, in time order, so a chattering signal
    keeps its band; NaN samples (a diverged run) are passed over, and a bin of NaN only
    stays a gap.

    Parameters
    ----------
    t : array_like
        Sample times [s], increasing.
    y : array_like
        Sample values (any unit), one per time.
    max_points : int
        Most points returned; a signal of at most this many samples is returned as it is.

    Returns
    -------
    tuple of ndarray
        ``(t, y)``: ``2 * (max_points // 2)`` points, or the input as float arrays. The
        samples after the last whole bin are dropped.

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


PANELS = ("speed", "car_speed", "error", "car_error", "torque", "disturbance", "rope_speed")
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
    "rope_speed": ("rope stretch rate", "v_sheave − v_car", "rope_speed", False),
}
_LEGEND_MAX = 12     # more runs than this in a column: no legend (it would outgrow the figure)

BAND_SAMPLES = 10
"""A run drawn as a band (see :data:`BAND_FRACTION`) shows the min–max of its signal over
bins of at least this many samples (and at most :data:`MAX_POINTS` ``// 2`` bins), with the
bins' mean as a line; :func:`switches` reads its torque over the same bins."""

BAND_FRACTION = 0.02
"""In a panel with several runs, a run whose median min–max band (see :func:`band`) is
wider than this fraction of the panel's range is drawn as that band and its mean line; at
2 % the band is a few pixels thick and would otherwise hide the lines under it."""

SWITCHING_RATIO = 0.5
"""A run *switches* (chatters) when the median min–max band of its torque over those bins
exceeds this fraction of the spread (1st to 99th percentile) of its bin means: the
sample-rate switching is then larger than the torque's actual course. A sign-switching law
with a switching gain of a few thousand N·m gives ratios above 1; a smooth law, a boundary
layer or an observer-based law with a small switching gain gives 0.2 or less."""


def _signals(r) -> dict:
    if not getattr(r, "stored", True):
        raise ValueError("the signals of this run were not stored "
                         "(simulate_batch(..., store_signals=False)); nothing to plot")
    return r.signals


def _series(r, name: str):
    """``(values, unit)`` of signal ``name`` of run ``r`` (``rope_speed`` is derived)."""
    sig = _signals(r)
    if name == "rope_speed":
        return sig["v_sheave"][0] - sig["v_car"][0], sig["v_sheave"][1]
    return sig[name]


def _bins(t, y):
    """The bins of :func:`band`: ``(t, y)`` reshaped to ``(bins, m)`` rows of
    ``m >= BAND_SAMPLES`` samples (the tail shorter than a bin is dropped)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    m = _bin_size(t.size)
    bins = t.size // m
    return t[: bins * m].reshape(bins, m), y[: bins * m].reshape(bins, m)


def _bin_size(n: int) -> int:
    """Samples per band bin for a signal of ``n`` samples."""
    return max(BAND_SAMPLES, -(-n // (MAX_POINTS // 2)))


def band(t, y):
    """Running band of ``y``: per bin of samples (see :data:`BAND_SAMPLES`), its time
    centre, minimum, maximum and mean.

    Parameters
    ----------
    t, y : array_like
        Sample times [s] and values; NaN samples (a diverged run) are left out, a bin of
        NaN only stays NaN.

    Returns
    -------
    tuple of ndarray
        ``(t_mid, low, high, mean)``, one value per bin.

    Examples
    --------
    >>> t = np.arange(100) * 1e-3
    >>> tm, lo, hi, mean = band(t, np.where(np.arange(100) % 2, 1.0, -1.0))
    >>> tm.size, float(lo.min()), float(hi.max()), float(abs(mean).max())
    (10, -1.0, 1.0, 0.0)
    """
    tt, yy = _bins(t, y)
    if not yy.size:
        return (np.asarray(t, float), np.asarray(y, float), np.asarray(y, float),
                np.asarray(y, float))
    ok = np.isfinite(yy)
    count = ok.sum(axis=1)
    empty = count == 0
    low = np.where(ok, yy, np.inf).min(axis=1)
    high = np.where(ok, yy, -np.inf).max(axis=1)
    mean = np.where(ok, yy, 0.0).sum(axis=1) / np.maximum(count, 1)
    for v in (low, high, mean):
        v[empty] = np.nan
    return tt.mean(axis=1), low, high, mean


def switches(r) -> bool:
    """Whether run ``r`` chatters: its torque's sample-rate switching dominates its course.

    See :data:`SWITCHING_RATIO`. Such a run is drawn as a translucent band (and, where it
    shares a panel with smooth runs whose scale it would flatten, on a panel of its own).

    Parameters
    ----------
    r : SimulationResult
        A run with its signals stored.

    Returns
    -------
    bool

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({1: paper_cases(h=2e-3, duration=2.0)[1]}, ride=False)
    >>> {name: switches(r) for (_, name), r in res.items()}["fosmc"]
    True
    """
    _, low, high, mean = band(r.t, _series(r, "torque")[0])
    ok = np.isfinite(mean)
    if ok.sum() < 2:
        return False
    width = float(np.median(high[ok] - low[ok]))
    course = float(np.subtract(*np.percentile(mean[ok], [99, 1])))
    return width > SWITCHING_RATIO * max(course, 1e-12)


def _panel_spec(panel: str, first) -> tuple:
    if panel in _PANEL_SPEC:
        return _PANEL_SPEC[panel]
    if panel in _signals(first):
        return panel, panel, panel, False
    raise ValueError(f"unknown panel {panel!r}; choose from {list(PANELS)} or a signal "
                     f"name: {list(_signals(first))}")


def _draw(ax, runs: Mapping[str, object], panel: str, title: str, colors: Mapping[str, str],
          fontsize: float = 10) -> dict[str, tuple]:
    """Draw ``runs`` on one panel of :func:`plot_runs`; return ``{label: (colour, drawn as
    a band)}``.

    With more than one run, a run whose signal here has a sample-rate band wider than
    :data:`BAND_FRACTION` of the panel's range is drawn as that translucent band with its
    mean as a thin line, underneath the other runs' lines; the reference is dashed on top.
    """
    first = next(iter(runs.values()))
    _, quantity, name, reference = _panel_spec(panel, first)
    many = len(runs) > _LEGEND_MAX
    lw = 0.5 if many else {"torque": 0.7, "speed": 0.9, "car_speed": 0.9}.get(panel, 0.8)
    bands = {label: band(r.t, _series(r, name)[0]) for label, r in runs.items()}
    lows = [np.nanmin(b[1]) for b in bands.values() if np.isfinite(b[1]).any()]
    highs = [np.nanmax(b[2]) for b in bands.values() if np.isfinite(b[2]).any()]
    span = (max(highs) - min(lows)) if lows else 0.0
    drawn = {}
    for label, r in runs.items():
        y = _series(r, name)[0]
        color = colors[label]
        tm, low, high, mean = bands[label]
        ok = np.isfinite(mean)
        width = float(np.median(high[ok] - low[ok])) if ok.any() else 0.0
        if panel == "disturbance":
            _plot(ax, r.t, _series(r, "d_true")[0], color="0.3", lw=0.8, ls="--", zorder=2)
        drawn[label] = (color, len(runs) > 1 and width > BAND_FRACTION * span)
        if drawn[label][1]:
            ax.fill_between(tm, low, high, color=color, alpha=0.3, lw=0, zorder=1,
                            gid=f"{label}:band")
            ax.plot(tm, mean, color=color, lw=0.8, zorder=1.5, gid=f"{label}:mean")
        else:
            _plot(ax, r.t, y, color=color, lw=lw, zorder=2, gid=label, label=_label(label))
    if reference:
        refs: list = []
        for r in runs.values():
            v = r.v_ref
            if not any(v is w or np.array_equal(v, w, equal_nan=True) for w in refs):
                refs.append(v)
        for i, v in enumerate(refs):
            _plot(ax, first.t, v, color=_color("reference"), lw=1.0, ls="--", zorder=3,
                  label="reference" if i == 0 else None)
    ax.set_ylabel(f"{quantity} [{_series(first, name)[1]}]", fontsize=9)
    ax.set_title(title, fontsize=fontsize)
    ax.grid(True, alpha=0.3)
    return drawn


def _legend(fig, drawn: Mapping[str, tuple], panels, width_ms: float) -> None:
    """One legend below the axes: each run once (``drawn``: label -> (colour, drawn as a
    band somewhere)), a shaded swatch with a line for a run drawn as a band."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, texts = [], []
    for k, (color, banded) in drawn.items():
        line = Line2D([], [], color=color, lw=1.0)
        handles.append((Patch(color=color, alpha=0.3, lw=0), line) if banded else line)
        texts.append(_label(k))
    if any(p in _PANEL_SPEC and _PANEL_SPEC[p][3] for p in panels):
        handles.append(Line2D([], [], color=_color("reference"), lw=1.0, ls="--"))
        texts.append("reference")
    from matplotlib.legend_handler import HandlerTuple

    legend_outside(fig, handles=handles, labels=texts, ncols=min(len(texts), 4),
                   handler_map={tuple: HandlerTuple(ndivide=1)},
                   title=(f"shaded: min–max per {width_ms:.3g} ms; line: its mean"
                          if any(b for _, b in drawn.values()) else None),
                   title_fontsize=8)


def _rows(columns, panels, switching) -> list[tuple[str, str]]:
    """The figure's rows: ``(panel, group)``, group ``"all"``, ``"smooth"`` or
    ``"switching"``. A panel without a reference is split in two rows when some column has
    both switching and smooth runs: the chattering band would flatten the smooth traces."""
    mixed = any(len({switching[(j, k)] for k in col}) == 2
                for j, col in enumerate(columns.values()))
    out = []
    for p in panels:
        reference = _PANEL_SPEC.get(p, (None, None, None, False))[3]
        out += ([(p, "smooth"), (p, "switching")] if mixed and not reference else
                [(p, "all")])
    return out


def plot_runs(runs: Mapping[str, object] | Mapping[object, Mapping[str, object]],
              panels: Sequence[str] = ("speed", "error", "torque"), *,
              title: str | None = None, grid: bool = False):
    """Signals of several runs overlaid, one panel per row (the case figures' layout).

    In a panel of several runs, a run whose signal visibly chatters (its min–max band over
    a few samples wider than :data:`BAND_FRACTION` of the panel's range) is drawn as that
    translucent band with its mean as a thin line, under the other runs' lines. When runs
    whose torque chatters (:func:`switches`: a sign-switching law sampled at h) are plotted
    with smooth ones, each panel without a reference (errors, torques, ...) is split into
    two rows, the smooth runs and the switching runs, each on its own scale, so every trace
    is visible at the scale that matters; the speed panels keep all runs together (every
    run follows the reference). The legend sits below the axes.

    Parameters
    ----------
    runs : mapping
        ``{label: SimulationResult}``, drawn in order (the last on top); a label that is a
        controller name gets that controller's colour. With ``grid=True``, a mapping
        ``{column title: {label: SimulationResult}}``: one column of panels per entry.
    panels : sequence of str
        Rows, top to bottom: ``"speed"`` (rim speed and reference), ``"car_speed"`` (car
        speed and reference), ``"error"`` (``v_ref − v_sheave``), ``"car_error"``,
        ``"torque"``, ``"disturbance"`` (estimate D̂, true D dashed), ``"rope_speed"``
        (``v_sheave − v_car``, the rope's stretch rate), or the name of any signal in
        ``result.signals``. Units come from ``result.signals``.
    title : str, optional
        Figure title.
    grid : bool
        ``runs`` maps column titles to runs.

    Returns
    -------
    matplotlib.figure.Figure
        One row of axes per panel (two for a split panel) times the number of columns,
        time [s] on the bottom row; no pyplot state.

    Raises
    ------
    ValueError
        No runs, an unknown panel, or a run whose signals were not stored.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({1: paper_cases(h=2e-3, duration=2.0)[1]}, ride=False)
    >>> fig = plot_runs({name: r for (_, name), r in res.items()}, ["speed", "torque"])
    >>> [ax.get_title() for ax in fig.axes]              # doctest: +NORMALIZE_WHITESPACE
    ['(a) speed tracking', '(b) drive torques',
     '(c) drive torques, switching laws (own scale)']
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['rim speed [m/s]', 'torque [N·m]', 'torque [N·m]']
    """
    columns = dict(runs) if grid else {None: runs}
    if not columns or any(not col for col in columns.values()):
        raise ValueError("no runs to plot")
    panels = list(panels)
    if not panels:
        raise ValueError("panels must name at least one panel")
    for col in columns.values():
        for p in panels:
            _panel_spec(p, next(iter(col.values())))
    switching = {(j, k): switches(r) for j, col in enumerate(columns.values())
                 for k, r in col.items()}
    rows = _rows(columns, panels, switching)
    ncol = len(columns)
    fig, axes = new_figure(len(rows), ncol,
                           figsize=(8.0 if ncol == 1 else 4.2 * ncol + 0.5,
                                    1.9 * len(rows) + 1.5),
                           sharex="col", squeeze=False)
    letters = "abcdefghijklmnopqrstuvwxyz"
    size = 10 if ncol == 1 else 8.5
    drawn: dict[str, tuple] = {}
    for j, (heading, col) in enumerate(columns.items()):
        flags = {k: switching[(j, k)] for k in col}
        # a controller keeps its colour; any other label the i-th colour of the cycle
        colors = {k: _color(k) or f"C{i % 10}" for i, k in enumerate(col)}
        for i, (panel, group) in enumerate(rows):
            ax = axes[i, j]
            sel = {k: r for k, r in col.items()
                   if group == "all" or flags[k] == (group == "switching")}
            name = _panel_spec(panel, next(iter(col.values())))[0]
            if group == "switching":
                name += ", switching laws (own scale)"
            heading_i = f"({letters[i % 26]}) {name}"
            if not sel:
                ax.set_title(heading_i, fontsize=size)
                ax.text(0.5, 0.5, "no run of this kind", ha="center", va="center",
                        transform=ax.transAxes, color="0.4")
                ax.set_yticks([])
                continue
            for k, (color, banded) in _draw(ax, sel, panel, heading_i, colors, size).items():
                was = drawn.get(k, (color, False))
                drawn[k] = (was[0], was[1] or banded)
        axes[-1, j].set_xlabel("time [s]")
        if heading is not None:
            axes[0, j].set_title(f"{heading}\n{axes[0, j].get_title()}", fontsize=size)
    if title:
        fig.suptitle(title)
    if all(len(c) <= _LEGEND_MAX for c in columns.values()):
        t = np.asarray(next(iter(next(iter(columns.values())).values())).t, dtype=float)
        width = _bin_size(t.size) * float(t[1] - t[0]) if t.size > 1 else 0.0
        _legend(fig, drawn, panels, 1e3 * width)
    return fig


def plot_case(results: Mapping[tuple, object], case, *, title: str | None = None,
              panels: Sequence[str] = ("speed", "error", "torque")):
    """(a) speed tracking, (b) tracking errors, (c) torques of one case (paper Figs. 3/5/7/9).

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}`` as returned by
        :func:`~elevator_analysis.simulation.simulator.compare`.
    case : hashable
        The case key to plot (a key of the cases given to ``compare``).
    title : str, optional
        Figure title (default: the case key, payload [kg], profile and sample period [ms]).
    panels : sequence of str
        Rows of the figure, see :func:`plot_runs`.

    Returns
    -------
    matplotlib.figure.Figure
        :func:`plot_runs` of the case's runs, the observer-based FOSMC drawn last (on top).

    Raises
    ------
    ValueError
        No results for ``case``.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({4: paper_cases(h=5e-3, duration=1.0)[4]}, ["fosmc-obs", "pismc"],
    ...               ride=False)
    >>> fig = plot_case(res, 4, panels=["speed", "torque"])
    >>> fig.get_suptitle()
    'case 4: 1300 kg, paper fast, h = 5 ms'
    >>> [ax.get_title() for ax in fig.axes]       # PISMC chatters at 5 ms: its own panel
    ['(a) speed tracking', '(b) drive torques', '(c) drive torques, switching laws (own scale)']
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

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> cases = paper_cases(h=5e-3, duration=1.0)
    >>> res = compare({1: cases[1], 4: cases[4]}, ["fosmc-obs", "pismc"], ride=False)
    >>> fig = plot_cases(res, panels=["speed"])
    >>> fig.get_suptitle(), [ax.get_title().splitlines()[0] for ax in fig.axes]
    ('2 cases × 2 controllers', ['case 1', 'case 4'])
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
        Rows of :func:`~elevator_analysis.simulation.simulator.comparison_rows`: ``case``,
        ``controller`` and the errors ``mae``, ``rmse``, ``car_mae``, ``car_rmse`` [m/s].
    car : bool
        Plot the car-speed errors instead of the rim-speed errors.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, MAE and RMSE on logarithmic axes, one group of bars per case and one bar
        per controller, in the order of ``rows``.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, comparison_rows, paper_cases
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ["fosmc-obs", "pismc"],
    ...               ride=False)
    >>> fig = plot_error_bars(comparison_rows(res), car=True)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['car MAE [m/s]', 'car RMSE [m/s]']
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
    fig.suptitle(("car" if car else "rim") + "-speed tracking errors (log scale)")
    legend_outside(fig, axes[:1], ncols=min(len(names), 5))
    return fig


def plot_reductions(reduction_rows: Sequence[Mapping], *, ax=None):
    """Our reductions of MAE/RMSE [%] by FOSMC + observer next to the paper's.

    One pair of bars per row: ours (computed) and the paper's (reported; none where the
    paper gives no value).

    Parameters
    ----------
    reduction_rows : sequence of dict
        Rows of :func:`~elevator_analysis.simulation.simulator.reductions`: ``case``,
        ``metric``, ``versus`` and the reductions ``ours`` and ``paper`` [%] (``paper`` may
        be None).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into, its legend inside it; a new figure, with the legend to the right
        of the axes, by default.

    Returns
    -------
    matplotlib.figure.Figure
        One Axes, reduction [%] per case, metric and benchmark.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases, reductions
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]},
    ...               ["fosmc-obs", "fosmc", "pismc"], ride=False)
    >>> fig = plot_reductions(reductions(res))
    >>> len(fig.axes[0].get_xticks()), [t.get_text() for t in fig.legends[0].get_texts()]
    (4, ['ours (computed)', 'paper (reported)'])
    >>> from elevator_analysis.plots import new_figure
    >>> fig, ax = new_figure()
    >>> plot_reductions(reductions(res), ax=ax) is fig, ax.get_legend() is not None
    (True, True)
    """
    own = ax is None
    labels = [f"{r['case']}\n{r['metric'].upper()} vs\n{_label(r['versus'])}"
              for r in reduction_rows]
    ours = [r["ours"] for r in reduction_rows]
    paper = [np.nan if r["paper"] is None else r["paper"] for r in reduction_rows]
    fig, ax = figure_axes(ax, name="the reductions", figsize=(10.0, 4.0))
    x = np.arange(len(labels))
    ax.bar(x - 0.2, ours, 0.4, color="tab:red", label="ours (computed)")
    ax.bar(x + 0.2, paper, 0.4, color="0.6", label="paper (reported)")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("reduction [%]")
    ax.set_ylim(min(0.0, np.nanmin(ours) - 5), 105)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_title("reduction of the tracking error by FOSMC + observer")
    if own:
        legend_outside(fig, where="right upper")
    else:
        ax.legend(fontsize=8)
    return fig


def plot_disturbance_estimate(results: Mapping[tuple, object], name: str = "fosmc-obs"):
    """The observer's estimate D̂ against the true lumped disturbance D, per case.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}`` as returned by
        :func:`~elevator_analysis.simulation.simulator.compare`.
    name : str
        Controller whose observer is shown (one with an observer, e.g. ``"fosmc-obs"`` or
        ``"pismc-obs"``).

    Returns
    -------
    matplotlib.figure.Figure
        One panel per case run with ``name``, top to bottom: D (solid) and D̂ (dashed)
        [m/s²] against time [s].

    Raises
    ------
    ValueError
        No run of controller ``name`` in ``results``.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> cases = paper_cases(h=5e-3, duration=1.0)
    >>> res = compare({1: cases[1], 4: cases[4]}, ["fosmc-obs"], ride=False)
    >>> fig = plot_disturbance_estimate(res)
    >>> len(fig.axes), [t.get_text() for t in fig.legends[0].get_texts()]
    (2, ['true D', 'estimate D̂'])
    """
    runs = {c: r for (c, n), r in results.items() if n == name}
    if not runs:
        raise ValueError(f"no runs of controller {name!r}; the results have "
                         f"{sorted({n for _, n in results})}")
    fig, axes = new_figure(len(runs), 1, figsize=(8.0, 1.9 * len(runs) + 1.0), sharex=True,
                           squeeze=False)
    for ax, (case, r) in zip(axes[:, 0], runs.items(), strict=True):
        _plot(ax, r.t, r.d_true, color="0.3", lw=0.8, label="true D")
        _plot(ax, r.t, r.d_hat, color=_color(name), lw=0.8, ls="--", gid=name,
              label="estimate D̂")
        ax.set_ylabel(f"case {case}\n[m/s²]")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"lumped disturbance D and its FASMO estimate ({_label(name)})")
    legend_outside(fig, axes[:1, 0])
    return fig


def plot_car_vs_sheave(results: Mapping[tuple, object], case):
    """Car speed against rim speed for each controller of one case (the rope's effect).

    Top: the car-speed error ``v_ref − v_car`` (what passengers feel); bottom: the rope's
    stretch rate ``v_sheave − v_car``. Drawn by :func:`plot_runs` (panels ``"car_error"``
    and ``"rope_speed"``), so a switching run is a band on a panel of its own.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}`` as returned by
        :func:`~elevator_analysis.simulation.simulator.compare`.
    case : hashable
        The case key to plot (a key of the cases given to ``compare``).

    Returns
    -------
    matplotlib.figure.Figure
        Both panels [m/s] against time [s], each split in two where switching and smooth
        runs meet.

    Raises
    ------
    ValueError
        No results for ``case``.

    Examples
    --------
    >>> from elevator_analysis.simulation.simulator import compare, paper_cases
    >>> res = compare({4: paper_cases(h=5e-3, duration=1.0)[4]}, ["fosmc-obs"], ride=False)
    >>> fig = plot_car_vs_sheave(res, 4)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['error v_ref − v_car [m/s]', 'v_sheave − v_car [m/s]']
    """
    runs = _of_case(results, case)
    if not runs:
        raise ValueError(f"no results for case {case!r}")
    return plot_runs(runs, ("car_error", "rope_speed"),
                     title=f"case {case}: car speed against sheave speed")
