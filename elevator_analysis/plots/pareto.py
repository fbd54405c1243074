"""Figure of the Pareto fronts of ``tune --pareto`` (:mod:`elevator_analysis.robustness.pareto`).

Examples
--------
>>> fronts = {"controllers": {"fosmc": {"front": [
...     {"rmse": 1e-3, "torque_variation": 1e6, "held_out_rmse": 2e-3,
...      "held_out_torque_variation": 1.1e6}]}}}
>>> type(plot_fronts(fronts)).__name__
'Figure'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from elevator_analysis.plots import (
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    figure_axes,
    legend_outside,
)

__all__ = ["plot_fronts"]


_WHAT = {"rmse": "rim-speed", "car_rmse": "car-speed"}


def plot_fronts(fronts: Mapping, *, budgets: Sequence[float] = (), title: str | None = None,
                metric: str = "rmse", drive: str = "ideal", ax=None):
    """Rim-speed (or car-speed) RMSE of every front against its training torque total
    variation, log-log.

    Each controller's held-out points (markers, at the training torque variation the
    budgets are on, joined in order of effort) and its training front (thin line, the
    objectives the optimiser saw); vertical dotted lines mark the torque-variation
    ``budgets`` of the equal-effort comparison, so a point left of a line is a candidate
    within that budget. A held-out point whose run diverged is left out.

    Parameters
    ----------
    fronts : Fronts or mapping
        The JSON contract of ``tune --pareto`` (``{"controllers": {name: {"front": [...]}}}``),
        e.g. :func:`~elevator_analysis.controllers.fronts.shipped_fronts`; each point has
        ``rmse``/``car_rmse`` [m/s] and ``torque_variation`` [N·m], and their held-out
        values.
    budgets : sequence of float
        Torque-variation budgets [N·m] to mark.
    title : str, optional
        Title of the axes (none by default).
    metric : {"rmse", "car_rmse"}
        Rim-speed or car-speed RMSE.
    drive : {"ideal", "realistic"}
        The drive of the held-out values drawn.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into, its legend inside it; a new figure, with the legend to the right
        of the axes, by default.

    Returns
    -------
    matplotlib.figure.Figure
        One log-log Axes; the lines' ``gid`` is the controller's name (held-out points) or
        ``"<name>:training"``.

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> fig = plot_fronts(shipped_fronts("weighing"), budgets=[2e5])
    >>> [line.get_gid() for line in fig.axes[0].lines][:2]
    ['fosmc-obs:training', 'fosmc-obs']
    >>> fig.axes[0].get_xscale(), fig.axes[0].get_yscale()
    ('log', 'log')

    Into one panel of a figure of your own:

    >>> from elevator_analysis.plots import new_figure
    >>> fig, (left, right) = new_figure(1, 2)
    >>> plot_fronts(shipped_fronts("weighing"), metric="car_rmse", ax=right) is fig
    True
    """
    if metric not in _WHAT or drive not in ("ideal", "realistic"):
        raise ValueError(f"metric must be one of {list(_WHAT)} and drive 'ideal' or "
                         f"'realistic', got {metric!r}, {drive!r}")
    key = f"held_out_{'' if drive == 'ideal' else 'realistic_'}{metric}"
    div = f"held_out_{'' if drive == 'ideal' else 'realistic_'}diverged"
    own = ax is None
    fig, ax = figure_axes(ax, name="the Pareto fronts", figsize=(8.0, 4.4))
    drawn = False
    for name, entry in fronts["controllers"].items():
        color = CONTROLLER_COLORS.get(name)
        label = CONTROLLER_LABELS.get(name, name)
        front = sorted(entry["front"], key=lambda p: p["torque_variation"])
        if not front:
            continue
        drawn = True
        ax.plot([p["torque_variation"] for p in front], [p[metric] for p in front], "-",
                color=color, lw=0.8, alpha=0.5, gid=f"{name}:training")
        held = [p for p in front if p.get(key) is not None and not p.get(div)]
        ax.plot([p["torque_variation"] for p in held], [p[key] for p in held], "o-",
                color=color, ms=3.5, lw=1.2, gid=name, label=label)
    for b in budgets:
        ax.axvline(b, color="0.4", ls=":", lw=0.8)
    if drawn:
        from matplotlib.ticker import NullFormatter

        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())     # a decade's labels overlap
    ax.set_xlabel("mean training torque total variation [N·m]")
    ax.set_ylabel(f"mean {_WHAT[metric]} RMSE [m/s]")
    ax.grid(True, which="both", alpha=0.3)
    legend_title = f"held out, {drive} drive (markers);\ntraining (thin)"
    if drawn and own:
        legend_outside(fig, where="right upper", title=legend_title, title_fontsize=8)
    elif drawn:
        ax.legend(fontsize=8, title=legend_title, title_fontsize=8)
    if title:
        ax.set_title(title)
    return fig
