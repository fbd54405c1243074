"""Figures of the fixed-time experiment (:mod:`elevator_analysis.verification.fixed_time`)
and of the speed loop's margins (:mod:`elevator_analysis.verification.margins`).

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot); ``ax=`` draws into
an Axes you give.

Examples
--------
>>> from elevator_analysis.verification.fixed_time import fixed_time_experiment
>>> res = fixed_time_experiment(quick=True)          # doctest: +SKIP
>>> fig = plot_convergence_times(res)                # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from elevator_analysis.plots import (
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    figure_axes,
    legend_outside,
)

__all__ = ["plot_convergence_times", "plot_observer_times", "plot_physical_times",
           "plot_loop_margins"]

_LAW_STYLE = {
    "fosmc-obs": ("tab:red", "o", "FOSMC + Obs (paper law, α0 = 0.8)"),
    "integer-order": ("tab:purple", "s", "same gains, α0 = {a0:g}"),
    "finite-time": ("tab:gray", "^", "finite-time (k2, k3 → 0)"),
    "pismc": ("tab:green", "v", "linear PI surface (PISMC, boundary layer)"),
}


def _times(curve, attr: str, horizon: float):
    y = np.asarray(getattr(curve, attr), dtype=float)
    out = np.isnan(y)
    y = np.where(out, horizon, y)
    return np.maximum(y, 1e-4), out


def _hline(ax, y, label, style):
    if y is not None and np.isfinite(y):
        ax.axhline(y, ls=style, color="black", lw=1.0)
        ax.annotate(label, (0.5, y), xycoords=("axes fraction", "data"), ha="center",
                    va="bottom", fontsize=8)


def plot_convergence_times(result, *, ax=None):
    """Settling (and reaching) time against the initial speed error, ideal loop.

    Parameters
    ----------
    result : FixedTimeResult
        From :func:`elevator_analysis.verification.fixed_time.fixed_time_experiment`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure
        Log–log axes; the bounds ``T1`` and ``T1 + T`` (d = 0) as horizontal lines; points
        that did not settle within the horizon (the grey line: the length of the run) are
        drawn at the horizon with open markers.

    Examples
    --------
    >>> from elevator_analysis.verification.fixed_time import fixed_time_experiment
    >>> fig = plot_convergence_times(fixed_time_experiment(quick=True))   # doctest: +SKIP
    """
    fig, ax = figure_axes(ax, name="the convergence times", figsize=(8.0, 4.8))
    horizon = result.settings.get("horizon", result.settings["duration"])
    for label, curve in result.ideal.items():
        color, marker, text = _LAW_STYLE.get(label, ("tab:blue", "o", label))
        a0 = result.settings.get("law_overrides", {}).get(label, {}).get(
            "surface_order", result.bounds.gains["alpha0"])
        text = text.replace("{a0:g}", f"{a0:g}")
        y, out = _times(curve, "settling_time", horizon)
        ax.plot(curve.initial_errors, y, marker=marker, color=color, label=text + ": |e| ≤ band")
        if out.any():
            ax.plot(curve.initial_errors[out], y[out], ls="none", marker=marker, mfc="white",
                    color=color)
        if label == "fosmc-obs":
            yr, _ = _times(curve, "reaching_time", horizon)
            ax.plot(curve.initial_errors, yr, ls="--", marker=".", color=color,
                    label="FOSMC + Obs: |s| ≤ band (reaching)")
    b = result.bounds
    _hline(ax, b.reaching_time, f"bound T1 = {b.reaching_time:.3g} s (d = 0)", ":")
    _hline(ax, b.total_time, f"bound T1 + T = {b.total_time:.3g} s (d = 0)", "--")
    bd = getattr(result, "design_bounds", None)
    if bd is not None:
        _hline(ax, bd.reaching_time, f"bound T1 = {bd.reaching_time:.3g} s (design d_max = "
               f"{bd.d_max:.3g} m/s²)", "-.")
    ax.axhline(horizon, color="0.6", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("initial speed error e(0) [m/s]")
    ax.set_ylabel("convergence time [s]")
    ax.set_title(f"Ideal loop (nominal model, no saturation, h = {result.settings['h']:g} s, "
                 f"band {result.settings['band']:g} m/s)", fontsize=10)
    legend_outside(fig, ncols=2)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_observer_times(result, *, ax=None):
    """FASMO settling time against the initial estimation error, with ``T_d``.

    Parameters
    ----------
    result : FixedTimeResult
        From :func:`elevator_analysis.verification.fixed_time.fixed_time_experiment`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure
        Log–log axes, one curve per observer, the bound ``T_d`` as a horizontal line.

    Examples
    --------
    >>> from elevator_analysis.verification.fixed_time import fixed_time_experiment
    >>> fig = plot_observer_times(fixed_time_experiment(quick=True))   # doctest: +SKIP
    """
    fig, ax = figure_axes(ax, name="the observer times", figsize=(7.0, 4.2))
    horizon = result.settings.get("observer_duration", min(result.settings["duration"], 1.0))
    styles = {"fasmo": ("tab:red", "o", "FASMO (designed gains)"),
              "linear": ("tab:gray", "^", "linear observer (β2, γ2 → 0)")}
    for label, curve in result.observer.items():
        color, marker, text = styles.get(label, ("tab:blue", "o", label))
        y, _ = _times(curve, "settling_time", horizon)
        ax.plot(curve.initial_errors, y, marker=marker, color=color, label=text)
    _hline(ax, result.bounds.observer_time, f"bound T_d = {result.bounds.observer_time:.3g} s",
           "--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("initial estimation error |D̂(0) − D| [m/s²]")
    ax.set_ylabel("time to |D̂ − D| ≤ band [s]")
    ax.set_title("Observer on the nominal model (constant D)")
    legend_outside(fig, ncols=2)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_physical_times(result, *, ax=None):
    """Settling time in the physical plant (sampled, saturated, rope-elastic).

    Parameters
    ----------
    result : FixedTimeResult
        From :func:`elevator_analysis.verification.fixed_time.fixed_time_experiment`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure
        Log–log axes, one curve per controller; runs that did not settle within the horizon
        (the grey line) are drawn at it with open markers.

    Examples
    --------
    >>> from elevator_analysis.verification.fixed_time import fixed_time_experiment
    >>> fig = plot_physical_times(fixed_time_experiment(quick=True))   # doctest: +SKIP
    """
    fig, ax = figure_axes(ax, name="the physical-plant times", figsize=(7.0, 4.2))
    horizon = result.settings["physical_duration"]
    for label, curve in result.physical.items():
        color = CONTROLLER_COLORS.get(label, "tab:blue")
        y, out = _times(curve, "settling_time", horizon)
        ax.plot(curve.initial_errors, y, marker="o", color=color,
                label=CONTROLLER_LABELS.get(label, label))
        if out.any():
            ax.plot(curve.initial_errors[out], y[out], ls="none", marker="o", mfc="white",
                    color=color)
    ax.axhline(horizon, color="0.6", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("speed step at brake release e(0) [m/s]")
    ax.set_ylabel("time to |e| ≤ band [s]")
    ax.set_title(f"Physical plant (h = 1 ms, |T_e| ≤ limit, ropes), band "
                 f"{result.settings['physical_band']:g} m/s; grey line: horizon")
    legend_outside(fig, ncols=2)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_loop_margins(margins, ax=None):
    """The Nyquist curves of a :class:`~elevator_analysis.verification.margins.LoopMargins`
    grid near −1, with the circle of its worst modulus margin around −1.

    Parameters
    ----------
    margins : LoopMargins
        The margins of one controller (:func:`~elevator_analysis.verification.margins.
        loop_margins`); one curve per elevator of its grid.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes (a new figure otherwise).

    Returns
    -------
    matplotlib.figure.Figure
        One panel: Re L against Im L, the point −1 and the modulus-margin circle; a law
        without margins draws its reason instead.

    Examples
    --------
    >>> from elevator_analysis.verification.margins import loop_margins
    >>> fig = plot_loop_margins(loop_margins("pi", payloads=[0.0], positions=[0.0]))
    >>> fig.axes[0].get_ylabel()
    'Im L'
    """
    import math

    from matplotlib.patches import Circle

    from elevator_analysis.verification.margins import GRID_POINTS, _response

    fig, ax = figure_axes(ax, name="LoopMargins.plot", figsize=(5.5, 5.0))
    ax.set_xlabel("Re L")
    ax.set_ylabel("Im L")
    if not margins.applicable:
        ax.text(0.5, 0.5, margins.reason, ha="center", va="center", wrap=True,
                transform=ax.transAxes, fontsize=8)
        return fig
    for row, L in margins.loops():
        w = np.geomspace(1e-2, math.pi / L.dt, GRID_POINTS // 10)
        Lw = _response(L, w)
        ax.plot(Lw.real, Lw.imag, lw=1.0,
                label=f"{row['payload']:g} kg, {row['position']:g} m")
    mm = margins.modulus_margin
    ax.add_patch(Circle((-1.0, 0.0), mm, fill=False, ls="--", color="tab:red"))
    ax.plot([-1.0], [0.0], "x", color="tab:red", ms=8)
    ax.set_xlim(-1.0 - 2.0 * max(mm, 0.5), 1.0)
    ax.set_ylim(-1.5 - mm, 1.5 + mm)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{CONTROLLER_LABELS.get(margins.name, margins.name)}: modulus margin "
                 f"{mm:.3g} (dashed)", fontsize=9)
    legend_outside(fig, [ax])
    return fig
