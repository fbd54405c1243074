"""Figures of the robustness study: Monte Carlo distributions and the tuning comparison.

Every function takes plain rows (``SweepResult.rows`` or rows read back from a sweep CSV) or
tuning results and returns a :class:`matplotlib.figure.Figure`; none calls ``plt.show()``.

Examples
--------
>>> rows = [{"controller": c, "run": i, "rmse": 0.01 * (i + 1 + k), "diverged": 0}
...         for k, c in enumerate(["fosmc-obs", "fosmc"]) for i in range(5)]
>>> fig = ecdf_plot(rows, "rmse")
>>> type(fig).__name__
'Figure'
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from elevator_analysis._quantities import METRICS
from elevator_analysis.plots import (
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    figure_axes,
    legend_outside,
    new_figure,
)

__all__ = ["METRIC_LABELS", "box_plots", "ecdf_plot", "sensitivity_plot", "tuning_plot",
           "before_after_ecdf"]

METRIC_LABELS = {m.name: f"{m.description} [{m.unit}]" for m in METRICS
                 if m.column is not None and m.source != "flag"}
"""Axis label of every metric a sweep's CSV has (the one list of metrics)."""


def _controllers(rows: Sequence[Mapping]) -> list[str]:
    order = list(CONTROLLER_LABELS)
    names = {r["controller"] for r in rows}
    return sorted(names, key=lambda n: (order.index(n) if n in order else 99, n))


def _tick(name: str) -> str:
    """A controller's label for a tick under a box or bar: two lines before " + "."""
    return CONTROLLER_LABELS.get(name, name).replace(" + ", "\n+ ")


def _values(rows: Sequence[Mapping], name: str, metric: str) -> np.ndarray:
    v = np.array([float(r[metric]) for r in rows
                  if r["controller"] == name and not int(r.get("diverged", 0))])
    return v[np.isfinite(v)]


def box_plots(rows: Sequence[Mapping], metrics: Sequence[str] = ("rmse", "car_rmse",
              "peak_torque", "ride_peak_jerk"), *, log: Sequence[str] = ("rmse", "car_rmse")):
    """Box plots of several metrics, one box per controller (runs that did not diverge).

    The boxes are filled with the controllers' colours; every median is a black line with a
    white edge, so that it shows on any fill. A controller's name is broken before " + "
    under its box, so that neighbours never overlap.

    Parameters
    ----------
    rows : sequence of dict
        Sweep rows (``SweepResult.rows``, or rows of a sweep CSV) with ``controller``,
        ``diverged`` and the metric columns, in the units of :data:`METRIC_LABELS`.
    metrics : sequence of str
        Columns to plot, one panel each, titled by :data:`METRIC_LABELS`.
    log : sequence of str
        Metrics drawn on a logarithmic axis (where every value in the panel is positive).

    Returns
    -------
    matplotlib.figure.Figure
        One panel per metric, one box per controller with runs that did not diverge; each
        box's ``gid`` is its controller's name.

    Examples
    --------
    >>> rows = [{"controller": c, "run": i, "diverged": 0, "rmse": 1e-3 * (i + 1 + k),
    ...          "peak_torque": 3000.0 + 10 * i}
    ...         for k, c in enumerate(["fosmc-obs", "pismc"]) for i in range(5)]
    >>> fig = box_plots(rows, ["rmse", "peak_torque"])
    >>> [ax.get_title() for ax in fig.axes]
    ['rim-speed RMSE [m/s]', 'peak |torque| [N·m]']
    >>> [ax.get_yscale() for ax in fig.axes]
    ['log', 'linear']
    """
    import matplotlib.patheffects as pe

    names = _controllers(rows)
    fig, axes = new_figure(1, len(metrics), figsize=(3.2 * len(metrics), 3.9), squeeze=False)
    median = {"color": "black", "lw": 1.6,
              "path_effects": [pe.Stroke(linewidth=3.2, foreground="white"), pe.Normal()]}
    for ax, metric in zip(axes[0], metrics, strict=True):
        data = [_values(rows, n, metric) for n in names]
        keep = [i for i, d in enumerate(data) if d.size]
        bp = ax.boxplot([data[i] for i in keep], whis=(5, 95), showfliers=True,
                        patch_artist=True, widths=0.6, medianprops=median,
                        flierprops={"markersize": 4})
        for patch, i in zip(bp["boxes"], keep, strict=True):
            patch.set_facecolor(CONTROLLER_COLORS.get(names[i], "tab:gray"))
            patch.set_alpha(0.55)
            patch.set_gid(names[i])
        for line, i in zip(bp["medians"], keep, strict=True):
            line.set_gid(f"{names[i]}:median")
        ax.set_xticks(range(1, len(keep) + 1), [_tick(names[i]) for i in keep], fontsize=8)
        ax.set_title(METRIC_LABELS.get(metric, metric), fontsize=9)
        if metric in log and all(np.all(data[i] > 0) for i in keep):
            ax.set_yscale("log")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("Monte Carlo distributions (whiskers: 5th-95th percentile)", fontsize=10)
    return fig


def _ecdf(ax, rows: Sequence[Mapping], name: str, metric: str, label: str, **kw) -> None:
    sel = [r for r in rows if r["controller"] == name]
    v = np.array([np.inf if int(r.get("diverged", 0)) else float(r[metric]) for r in sel])
    v = np.sort(np.where(np.isfinite(v), v, np.inf))
    p = np.arange(1, v.size + 1) / max(v.size, 1)
    fin = np.isfinite(v)
    ax.step(v[fin], p[fin], where="post", color=CONTROLLER_COLORS.get(name), label=label,
            gid=name, **kw)


def ecdf_plot(rows: Sequence[Mapping], metric: str = "rmse", *, log: bool = True, ax=None,
              limit: float | None = None):
    """Empirical CDF of one metric per controller.

    A diverged run counts as +inf, so a controller's curve stops below 1 by its divergence
    rate; the legend gives each controller's number of runs. With ``limit`` a dashed
    vertical line marks the metric's limit of a run in spec: where a curve crosses it, the rest
    of its runs are out of spec by that criterion (docs: theory/spec).

    Parameters
    ----------
    rows : sequence of dict
        Sweep rows (``SweepResult.rows``, or rows of a sweep CSV) with ``controller``,
        ``diverged`` and the ``metric`` column.
    metric : str
        The column to draw, in the unit its label in :data:`METRIC_LABELS` gives.
    log : bool
        Logarithmic metric axis.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into, its legend inside it; a new figure, with the legend to the right
        of the axes, by default.
    limit : float, optional
        The limit of ``metric`` of a run in spec, in its unit (e.g. ``Spec().max_rmse``), drawn as a
        dashed line (gid ``"limit"``).

    Returns
    -------
    matplotlib.figure.Figure
        One Axes, one step curve per controller (its ``gid`` the controller's name).

    Examples
    --------
    >>> rows = [{"controller": c, "run": i, "rmse": 1e-3 * (i + 1 + k),
    ...          "diverged": int(c == "fosmc" and i == 4)}
    ...         for k, c in enumerate(["fosmc-obs", "fosmc"]) for i in range(5)]
    >>> fig = ecdf_plot(rows, "rmse")
    >>> [line.get_gid() for line in fig.axes[0].lines]
    ['fosmc-obs', 'fosmc']
    >>> float(fig.axes[0].lines[1].get_ydata().max())   # one run of five diverged
    0.8
    >>> [l.get_gid() for l in ecdf_plot(rows, "rmse", limit=5e-3).axes[0].lines][-1]
    'limit'

    Into Axes of your own, the legend inside them:

    >>> from elevator_analysis.plots import new_figure
    >>> fig, ax = new_figure()
    >>> ecdf_plot(rows, "rmse", ax=ax) is fig, ax.get_legend() is not None
    (True, True)
    """
    own = ax is None
    fig, ax = figure_axes(ax, name="the ECDF", figsize=(6.5, 4.0))
    for name in _controllers(rows):
        n = sum(r["controller"] == name for r in rows)
        _ecdf(ax, rows, name, metric, f"{CONTROLLER_LABELS.get(name, name)} (n={n})")
    if limit is not None and math.isfinite(limit) and limit > 0:
        ax.axvline(limit, color="k", ls="--", lw=1.0, gid="limit", label="spec limit")
    ax.set_xlabel(METRIC_LABELS.get(metric, metric))
    ax.set_ylabel("fraction of runs ≤ x")
    if log:
        ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.grid(True, which="both", alpha=0.3)
    _legend(fig, ax, own)
    return fig


def _legend(fig, ax, own: bool) -> None:
    """The legend of a one-panel figure: right of the axes on a figure of its own, inside
    Axes it was given."""
    if own:
        legend_outside(fig, where="right upper")
    else:
        ax.legend(fontsize=8)


def sensitivity_plot(rows: Sequence[Mapping], parameter: str = "payload", metric: str = "rmse",
                     *, unit: str = "kg", ax=None):
    """Scatter of a metric against one sampled parameter, per controller.

    Runs that diverged are left out; the metric axis is logarithmic.

    Parameters
    ----------
    rows : sequence of dict
        Sweep rows (``SweepResult.rows``, or rows of a sweep CSV) with ``controller``,
        ``diverged``, the ``parameter`` and the ``metric`` columns.
    parameter : str
        The sampled parameter's column (e.g. ``"payload"`` [kg]).
    metric : str
        The metric's column, in the unit its label in :data:`METRIC_LABELS` gives.
    unit : str
        The parameter's unit, for the axis label.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into, its legend inside it; a new figure, with the legend to the right
        of the axes, by default.

    Returns
    -------
    matplotlib.figure.Figure
        One Axes, one set of points per controller (its ``gid`` the controller's name).

    Examples
    --------
    >>> rows = [{"controller": "pismc", "run": i, "payload": 250.0 * i,
    ...          "rmse": 1e-3 * (i + 1), "diverged": 0} for i in range(5)]
    >>> fig = sensitivity_plot(rows, "payload", "rmse", unit="kg")
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('payload [kg]', 'rim-speed RMSE [m/s]')
    >>> from elevator_analysis.plots import new_figure
    >>> fig, ax = new_figure()
    >>> sensitivity_plot(rows, ax=ax) is fig, ax.get_legend() is not None
    (True, True)
    """
    own = ax is None
    fig, ax = figure_axes(ax, name="the sensitivity plot", figsize=(6.5, 4.0))
    for name in _controllers(rows):
        sel = [r for r in rows if r["controller"] == name and not int(r.get("diverged", 0))]
        ax.scatter([float(r[parameter]) for r in sel], [float(r[metric]) for r in sel], s=8,
                   alpha=0.6, color=CONTROLLER_COLORS.get(name), gid=name,
                   label=CONTROLLER_LABELS.get(name, name))
    ax.set_xlabel(f"{parameter} [{unit}]")
    ax.set_ylabel(METRIC_LABELS.get(metric, metric))
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    _legend(fig, ax, own)
    return fig


def tuning_plot(results: Mapping[str, object]):
    """Held-out and training RMSE of each controller with default and tuned gains.

    Two panels, the training cases and the held-out cases; per controller a pale bar
    (default gains) next to a solid one (tuned gains), on a logarithmic axis when every
    value is positive.

    Parameters
    ----------
    results : mapping of str to TuningResult
        ``{controller: TuningResult}``, from :func:`elevator_analysis.robustness.tuning.tune`;
        the bars are the ``rmse`` [m/s] of ``train_before``, ``train_after``,
        ``heldout_before`` and ``heldout_after``.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, one pair of bars per controller in the order of ``results``.

    Examples
    --------
    Tuning takes minutes, so these results are made up:

    >>> from elevator_analysis.robustness.tuning import TuningResult
    >>> results = {name: TuningResult(
    ...     name, gains={}, default_gains={}, objective=after, objective_before=before,
    ...     train_before={"rmse": before}, train_after={"rmse": after},
    ...     heldout_before={"rmse": before}, heldout_after={"rmse": 1.2 * after},
    ...     evaluations=40, seconds=1.0)
    ...     for name, before, after in [("fosmc", 4e-3, 2e-3), ("pismc", 5e-3, 3e-3)]}
    >>> fig = tuning_plot(results)
    >>> [ax.get_title() for ax in fig.axes]
    ['training cases', 'held-out cases']
    """
    names = list(results)
    fig, axes = new_figure(1, 2, figsize=(9.0, 3.8), squeeze=False)
    x = np.arange(len(names))
    for ax, (which, title) in zip(axes[0], (("train", "training cases"),
                                            ("heldout", "held-out cases")), strict=True):
        before = [getattr(results[n], f"{which}_before")["rmse"] for n in names]
        after = [getattr(results[n], f"{which}_after")["rmse"] for n in names]
        colors = [CONTROLLER_COLORS.get(n, "tab:gray") for n in names]
        ax.bar(x - 0.2, before, 0.4, color=colors, alpha=0.35, edgecolor="k",
               label="default gains")
        ax.bar(x + 0.2, after, 0.4, color=colors, edgecolor="k", label="tuned gains")
        ax.set_xticks(x, [_tick(n) for n in names], fontsize=8)
        ax.set_ylabel("mean rim-speed RMSE [m/s]")
        ax.set_title(title, fontsize=9)
        if all(v > 0 for v in before + after):
            ax.set_yscale("log")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    legend_outside(fig, axes[0, :1], ncols=2)
    return fig


def before_after_ecdf(default_rows: Sequence[Mapping], tuned_rows: Sequence[Mapping],
                      metrics: Sequence[str] = ("rmse", "torque_variation")):
    """ECDFs per controller with default (dashed) and tuned (solid) gains, one panel per metric.

    Both sets of rows are meant to come from the same Monte Carlo draws, so that the two
    curves of a controller differ only by its gains. A diverged run counts as +inf, as in
    :func:`ecdf_plot`.

    Parameters
    ----------
    default_rows : sequence of dict
        Sweep rows with the default gains (``controller``, ``diverged`` and the metric
        columns).
    tuned_rows : sequence of dict
        Sweep rows with the tuned gains; their controllers are the ones drawn.
    metrics : sequence of str
        Columns to plot, one panel each, on a logarithmic axis in the unit their label in
        :data:`METRIC_LABELS` gives.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per metric, two step curves per controller (both with its name as
        ``gid``).

    Examples
    --------
    >>> default = [{"controller": "fosmc", "run": i, "rmse": 2e-3 * (i + 1),
    ...             "torque_variation": 1e6 * (i + 1), "diverged": 0} for i in range(5)]
    >>> tuned = [dict(r, rmse=r["rmse"] / 2) for r in default]
    >>> fig = before_after_ecdf(default, tuned)
    >>> [ax.get_xlabel() for ax in fig.axes]
    ['rim-speed RMSE [m/s]', 'torque total variation [N·m]']
    >>> [line.get_linestyle() for line in fig.axes[0].lines]
    ['--', '-']
    """
    fig, axes = new_figure(1, len(metrics), figsize=(5.2 * len(metrics), 3.8), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        for name in _controllers(tuned_rows):
            label = CONTROLLER_LABELS.get(name, name)
            _ecdf(ax, default_rows, name, metric, f"{label} default", linestyle="--",
                  alpha=0.7)
            _ecdf(ax, tuned_rows, name, metric, f"{label} tuned")
        ax.set_xscale("log")
        ax.set_xlabel(METRIC_LABELS.get(metric, metric))
        ax.set_ylabel("fraction of runs ≤ x")
        ax.set_ylim(0, 1.02)
        ax.grid(True, which="both", alpha=0.3)
    legend_outside(fig, axes[0, :1], where="right upper", fontsize=7)
    return fig
