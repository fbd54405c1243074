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

from collections.abc import Mapping, Sequence

import numpy as np

from elevator_analysis._quantities import METRICS
from elevator_analysis.plots import CONTROLLER_COLORS, CONTROLLER_LABELS, new_figure

__all__ = ["METRIC_LABELS", "box_plots", "ecdf_plot", "sensitivity_plot", "tuning_plot",
           "before_after_ecdf"]

METRIC_LABELS = {m.name: f"{m.description} [{m.unit}]" for m in METRICS
                 if m.column is not None and m.source != "flag"}
"""Axis label of every metric a sweep's CSV has (the one list of metrics)."""


def _controllers(rows: Sequence[Mapping]) -> list[str]:
    order = list(CONTROLLER_LABELS)
    names = {r["controller"] for r in rows}
    return sorted(names, key=lambda n: (order.index(n) if n in order else 99, n))


def _values(rows: Sequence[Mapping], name: str, metric: str) -> np.ndarray:
    v = np.array([float(r[metric]) for r in rows
                  if r["controller"] == name and not int(r.get("diverged", 0))])
    return v[np.isfinite(v)]


def box_plots(rows: Sequence[Mapping], metrics: Sequence[str] = ("rmse", "car_rmse",
              "peak_torque", "ride_peak_jerk"), *, log: Sequence[str] = ("rmse", "car_rmse")):
    """Box plots of several metrics, one box per controller (runs that did not diverge).

    Parameters
    ----------
    rows : sequence of dict
        Sweep rows with ``controller``, ``diverged`` and the metric columns.
    metrics : sequence of str
        Columns to plot, one panel each.
    log : sequence of str
        Metrics drawn on a logarithmic axis.
    """
    names = _controllers(rows)
    fig, axes = new_figure(1, len(metrics), figsize=(3.2 * len(metrics), 3.6), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        data = [_values(rows, n, metric) for n in names]
        keep = [i for i, d in enumerate(data) if d.size]
        bp = ax.boxplot([data[i] for i in keep], whis=(5, 95), showfliers=True,
                        patch_artist=True, widths=0.6)
        for patch, i in zip(bp["boxes"], keep, strict=True):
            patch.set_facecolor(CONTROLLER_COLORS.get(names[i], "tab:gray"))
            patch.set_alpha(0.55)
        ax.set_xticks(range(1, len(keep) + 1),
                      [CONTROLLER_LABELS.get(names[i], names[i]) for i in keep], fontsize=8)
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
    ax.step(v[fin], p[fin], where="post", color=CONTROLLER_COLORS.get(name), label=label, **kw)


def ecdf_plot(rows: Sequence[Mapping], metric: str = "rmse", *, log: bool = True):
    """Empirical CDF of one metric per controller; diverged runs count as +inf (the curve
    then stops below 1, by the failure rate)."""
    fig, ax = new_figure(figsize=(6.5, 4.0))
    for name in _controllers(rows):
        n = sum(r["controller"] == name for r in rows)
        _ecdf(ax, rows, name, metric, f"{CONTROLLER_LABELS.get(name, name)} (n={n})")
    ax.set_xlabel(METRIC_LABELS.get(metric, metric))
    ax.set_ylabel("fraction of runs ≤ x")
    if log:
        ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def sensitivity_plot(rows: Sequence[Mapping], parameter: str = "payload", metric: str = "rmse",
                     *, unit: str = "kg"):
    """Scatter of a metric against one sampled parameter, per controller."""
    fig, ax = new_figure(figsize=(6.5, 4.0))
    for name in _controllers(rows):
        sel = [r for r in rows if r["controller"] == name and not int(r.get("diverged", 0))]
        ax.scatter([float(r[parameter]) for r in sel], [float(r[metric]) for r in sel], s=8,
                   alpha=0.6, color=CONTROLLER_COLORS.get(name),
                   label=CONTROLLER_LABELS.get(name, name))
    ax.set_xlabel(f"{parameter} [{unit}]")
    ax.set_ylabel(METRIC_LABELS.get(metric, metric))
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def tuning_plot(results: Mapping[str, object]):
    """Held-out and training RMSE of each controller with default and tuned gains.

    Parameters
    ----------
    results : mapping of str to TuningResult
        From :func:`elevator_analysis.robustness.tuning.tune`.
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
        ax.set_xticks(x, [CONTROLLER_LABELS.get(n, n) for n in names], fontsize=8)
        ax.set_ylabel("mean rim-speed RMSE [m/s]")
        ax.set_title(title, fontsize=9)
        if all(v > 0 for v in before + after):
            ax.set_yscale("log")
        ax.grid(True, axis="y", which="both", alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def before_after_ecdf(default_rows: Sequence[Mapping], tuned_rows: Sequence[Mapping],
                      metrics: Sequence[str] = ("rmse", "torque_variation")):
    """ECDFs per controller with default (dashed) and tuned (solid) gains, one panel per
    metric, on the same Monte Carlo draws."""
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
    axes[0][0].legend(fontsize=7, loc="lower right")
    return fig
