"""Figures of reference profiles: the paper's Fig. 2, optimised profiles, the rope-flexible
optimum and its comparison with the rigid one, ride quality and the trip-time / comfort
trade-off. Every function returns a Figure; ``ax=`` draws into Axes you give (see
:func:`elevator_analysis.plots.figure_axes`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from elevator_analysis.plots import _one_axes_legend, figure_axes, legend_outside, new_figure

__all__ = ["QUANTITIES", "plot_profiles", "plot_flexible_comparison", "plot_pareto",
           "plot_flexible_optimum", "plot_ride_quality"]


QUANTITIES = {"position": "position [m]", "velocity": "velocity [m/s]",
              "acceleration": "acceleration [m/s²]", "jerk": "jerk [m/s³]"}
"""Quantities :func:`plot_profiles` can draw, with their axis labels."""


def plot_profiles(profiles: Sequence, *, h: float = 2e-3, title: str = "",
                  styles: Sequence[dict] | None = None,
                  quantities: Sequence[str] = ("velocity", "acceleration"), ax=None):
    """Velocity (top) and acceleration (bottom) of several profiles (the paper's Fig. 2).

    Parameters
    ----------
    profiles : sequence of Profile
        Plotted over ``[0, t_end]``, labelled by their ``name``.
    h : float
        Sample step [s].
    title : str
        Figure title.
    styles : sequence of dict, optional
        Matplotlib line keywords per profile.
    quantities : sequence of str
        Rows, top to bottom, from :data:`QUANTITIES` (``"position"``, ``"velocity"``,
        ``"acceleration"``, ``"jerk"``).
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        One Axes per quantity, of one figure, to draw into (the title goes on the first);
        a new figure by default.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        An unknown quantity, or no quantity.

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> fig = plot_profiles([paper_profile("comfort"), paper_profile("fast")])
    >>> len(fig.axes)
    2
    """
    quantities = list(quantities)
    bad = [q for q in quantities if q not in QUANTITIES]
    if bad or not quantities:
        raise ValueError(f"unknown quantity {bad[0]!r}; choose from {list(QUANTITIES)}" if bad
                         else "quantities must name at least one of " + str(list(QUANTITIES)))
    own = ax is None
    fig, axes = figure_axes(ax, len(quantities), 1, name="the profile figure",
                            figsize=(8.0, 1.5 + 1.7 * len(quantities)), sharex=True,
                            squeeze=False)
    axes = axes[:, 0]
    styles = list(styles) if styles is not None else [{}] * len(profiles)
    for prof, st in zip(profiles, styles, strict=True):
        t = np.arange(0.0, prof.t_end + h / 2, h)
        color = st.get("color")
        rest = {k: v for k, v in st.items() if k != "color"}
        for i, (ax, q) in enumerate(zip(axes, quantities, strict=True)):
            line, = ax.plot(t, getattr(prof, q)(t), color=color,
                            label=prof.name if i == 0 else None, **rest)
            color = line.get_color()
    for ax, q in zip(axes, quantities, strict=True):
        ax.set_ylabel(QUANTITIES[q])
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    if own:
        legend_outside(fig, axes[:1], ncols=min(len(profiles), 4))
    else:
        axes[0].legend(fontsize=8, loc="upper right")
    if title and own:
        fig.suptitle(title)
    elif title:
        axes[0].set_title(title, fontsize=10)
    return fig


def plot_flexible_comparison(rigid_response: dict, flexible_response: dict, *,
                             a_limit: float, rigid_duration: float, flexible_duration: float,
                             residual_tol: float | None = None):
    """Car acceleration when the rigid and the rope-flexible optimum drive the elastic car.

    Parameters
    ----------
    rigid_response, flexible_response : dict
        Outputs of :func:`elevator_analysis.profiles.flexible.car_response`.
    a_limit : float
        Comfort limit [m/s²], drawn as dashed lines.
    rigid_duration, flexible_duration : float
        Arrival times [s].
    residual_tol : float, optional
        Residual-vibration tolerance [m/s²], shown in the zoom after arrival.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from elevator_analysis.profiles.flexible import car_response
    >>> from elevator_analysis.profiles.reference import scurve
    >>> rigid = scurve(5.0, 2.5, 1.5, 1.0)
    >>> r = car_response(rigid, h=2e-3, dwell=1.0)
    >>> fig = plot_flexible_comparison(r, r, a_limit=1.5, rigid_duration=rigid.duration,
    ...                                flexible_duration=rigid.duration)
    >>> len(fig.axes)
    2
    """
    fig, (ax, az) = new_figure(1, 2, figsize=(10.0, 4.0), width_ratios=[2.0, 1.0])
    for resp, T, label, color in ((rigid_response, rigid_duration, "rigid optimum",
                                   "tab:red"),
                                  (flexible_response, flexible_duration, "flexible optimum",
                                   "tab:blue")):
        ax.plot(resp["t"], resp["car_acceleration"], color=color, lw=1.0, label=label)
        after = resp["t"] >= T
        az.plot(resp["t"][after] - T, resp["car_acceleration"][after], color=color, lw=1.0,
                label=label)
    for sign in (1, -1):
        ax.axhline(sign * a_limit, color="k", ls="--", lw=0.8)
        if residual_tol is not None:
            az.axhline(sign * residual_tol, color="k", ls="--", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("car acceleration ẍ2 [m/s²]")
    ax.set_title("car on its elastic rope")
    az.set_xlabel("time after arrival [s]")
    az.set_ylabel("car acceleration [m/s²]")
    az.set_title("residual vibration")
    for a in (ax, az):
        a.grid(True, alpha=0.3)
    legend_outside(fig, [ax], ncols=2)
    return fig


def plot_pareto(front: np.ndarray, *, paper_points: Sequence[tuple] = (),
                title: str = "Trip time against the comfort limit"):
    """Minimum trip time [s] against the acceleration limit [m/s²].

    Parameters
    ----------
    front : ndarray, shape (n, 2 or 3)
        Rows ``(a_max, T_ipopt[, T_closed_form])``.
    paper_points : sequence of (a_max, T, label)
        Extra points (e.g. the paper's profiles).
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import min_time
    >>> front = [(a, min_time(13.2, 2.5, a, 1.0)) for a in (0.8, 1.2, 1.5)]
    >>> plot_pareto(front).axes[0].get_xlabel()
    'acceleration limit a_max [m/s²]'
    """
    fig, ax = new_figure(figsize=(6.5, 4.0))
    front = np.asarray(front, float)
    ax.plot(front[:, 0], front[:, 1], "o-", label="minimum time (IPOPT)")
    if front.shape[1] > 2:
        ax.plot(front[:, 0], front[:, 2], "k:", lw=1.0, label="closed form")
    for a, T, label in paper_points:
        ax.plot([a], [T], "s", label=label)
    ax.set_xlabel("acceleration limit a_max [m/s²]")
    ax.set_ylabel("minimum trip time [s]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    legend_outside(fig, ncols=2)
    return fig


def plot_flexible_optimum(optimum, *, ax=None):
    """The rope-flexible optimum: the car's acceleration and the sheave's, with the limits.

    Solid: the acceleration felt in the car, ẍ2, at the optimiser's substeps (its model of the
    rope); dashed: the sheave rim's acceleration; black dashed: ± the car's comfort limit;
    dotted: the arrival.

    Parameters
    ----------
    optimum : FlexibleOptimum
        From :func:`elevator_analysis.profiles.flexible.optimal_flexible_profile`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from elevator_analysis.profiles.flexible import optimal_flexible_profile
    >>> opt = optimal_flexible_profile(5.0, n=150, passes=1)
    >>> plot_flexible_optimum(opt).axes[0].get_ylabel()
    'acceleration [m/s²]'
    """
    fig, a = figure_axes(ax, name="the flexible optimum", figsize=(8.0, 4.0))
    t = np.asarray(optimum.t)
    a.plot(t, optimum.profile.acceleration(t), color="tab:gray", ls="--", lw=1.0,
           label="sheave rim s̈")
    a.plot(t, optimum.car_acceleration, color="tab:blue", lw=1.2, label="car ẍ2 (NLP model)")
    limit = optimum.settings.get("a_car_max")
    if limit is not None:
        for sign in (1, -1):
            a.axhline(sign * limit, color="k", ls="--", lw=0.8)
    a.axvline(optimum.duration, color="k", ls=":", lw=0.8)
    a.set_xlabel("time [s]")
    a.set_ylabel("acceleration [m/s²]")
    a.set_title(f"{optimum.profile.name}: {optimum.profile.distance:.4g} m in "
                f"{optimum.duration:.4g} s, residual vibration "
                f"{optimum.residual_vibration:.2g} m/s²", fontsize=10)
    a.grid(True, alpha=0.3)
    _one_axes_legend(fig, a, ax)
    return fig


def plot_ride_quality(quality, *, ax=None):
    """A trip's acceleration, raw and low-passed, with its ride-quality measures.

    Grey: the acceleration measured; blue: low-passed (the signal of ``max |a|``, a95 and the
    vibration); dashed: ± the a95 of the acceleration and deceleration plateaus; dotted: the
    start and end of motion.

    Parameters
    ----------
    quality : RideQuality
        From :func:`elevator_analysis.profiles.ride.ride_quality` (which keeps the trip).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        The measures carry no trip (built by hand, not by ``ride_quality``).

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile, ride_quality
    >>> fig = plot_ride_quality(ride_quality(paper_profile("comfort")))
    >>> [line.get_label() for line in fig.axes[0].get_lines()][:2]
    ['acceleration', 'low-passed']
    """
    signals = quality.signals
    if signals is None:
        raise ValueError("these ride-quality measures carry no trip to draw: use the result "
                         "of ride_quality(...)")
    fig, a = figure_axes(ax, name="the ride quality", figsize=(8.0, 4.0))
    t = signals["t"][0]
    a.plot(t, signals["acceleration"][0], color="0.7", lw=0.8, label="acceleration")
    a.plot(t, signals["acceleration_lowpassed"][0], color="tab:blue", lw=1.2,
           label="low-passed")
    for level, label in ((quality.a95_acceleration, "a95 acceleration"),
                         (-quality.a95_deceleration, "a95 deceleration")):
        if np.isfinite(level):
            a.axhline(level, color="tab:red", ls="--", lw=0.9, label=label)
    for x in (quality.motion_start, quality.motion_end):
        if np.isfinite(x):
            a.axvline(x, color="k", ls=":", lw=0.8)
    a.set_xlabel("time [s]")
    a.set_ylabel(f"acceleration [{signals['acceleration'][1]}]")
    a.set_title(f"max |a| {quality.max_acceleration:.3g} m/s², max |jerk| "
                f"{quality.max_jerk:.3g} m/s³, a95 {quality.a95:.3g} m/s², residual "
                f"{quality.residual_vibration_pp:.2g} m/s² pp", fontsize=10)
    a.grid(True, alpha=0.3)
    _one_axes_legend(fig, a, ax)
    return fig
