"""Figures of reference profiles: the paper's Fig. 2, optimised profiles, rope-flexible
comparison and the trip-time / comfort trade-off. Every function returns a Figure."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from elevator_analysis.plots import legend_outside, new_figure

__all__ = ["QUANTITIES", "plot_profiles", "plot_flexible_comparison", "plot_pareto"]


QUANTITIES = {"position": "position [m]", "velocity": "velocity [m/s]",
              "acceleration": "acceleration [m/s²]", "jerk": "jerk [m/s³]"}
"""Quantities :func:`plot_profiles` can draw, with their axis labels."""


def plot_profiles(profiles: Sequence, *, h: float = 2e-3, title: str = "",
                  styles: Sequence[dict] | None = None,
                  quantities: Sequence[str] = ("velocity", "acceleration")):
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
    fig, axes = new_figure(len(quantities), 1, figsize=(8.0, 1.5 + 1.7 * len(quantities)),
                           sharex=True, squeeze=False)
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
    legend_outside(fig, axes[:1], ncols=min(len(profiles), 4))
    if title:
        fig.suptitle(title)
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

    Returns
    -------
    matplotlib.figure.Figure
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
