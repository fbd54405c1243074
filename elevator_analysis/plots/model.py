"""Figures of the elevator model: Bode comparison, pole-zero maps, rope-resonance map, mode
shapes, the resonance pair and the bandwidth limit.

Each function draws a result of :mod:`elevator_analysis.model.analysis` (the result's own
``.plot()`` calls it) and returns a :class:`matplotlib.figure.Figure`, drawn without pyplot;
``ax=`` draws into Axes you give (see :func:`elevator_analysis.plots.figure_axes`). This module
reads the results it is given and imports nothing of the model.

Examples
--------
>>> from elevator_analysis.model.analysis import rope_resonance_map
>>> fig = plot_rope_resonance_map(rope_resonance_map(positions=[0, 30, 60], payloads=[0]))
>>> type(fig).__name__
'Figure'
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from elevator_analysis.plots import _one_axes_legend, figure_axes, legend_outside

__all__ = ["plot_bode_comparison", "plot_pole_zero_map", "plot_rope_resonance_map",
           "plot_mode_shapes", "plot_resonance_pair", "plot_bandwidth_limit"]

_MODEL_STYLE = {"paper": {"color": "tab:gray", "ls": "--", "label": "paper model"},
                "coupled": {"color": "tab:blue", "ls": "-", "label": "coupled model"}}
_RIM_PATH = "Te_to_v_sheave"


def _db(magnitude) -> np.ndarray:
    return 20 * np.log10(np.maximum(magnitude, 1e-300))


def _mark_pair(ax, rp) -> None:
    ax.axvline(rp.antiresonance_hz, color="tab:red", lw=0.8, ls=":")
    ax.axvline(rp.resonance_hz, color="tab:orange", lw=0.8, ls=":")


def plot_bode_comparison(data, *, ax=None) -> Figure:
    """Bode plots of the three transfer paths, paper model against coupled model.

    Columns: ``T_e → v_sheave``, ``T_e → v_car``, ``T_load → a_car`` (``T_d`` for the paper
    model); rows: magnitude [dB of the path unit] and phase [deg]. The anti-resonance and
    resonance of the coupled model are marked.

    Parameters
    ----------
    data : FrequencyComparison
        From :func:`~elevator_analysis.model.analysis.frequency_comparison`.
    ax : sequence of matplotlib.axes.Axes, optional
        Six Axes of one figure (2 × 3, row by row) to draw into; a new figure by default.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import frequency_comparison
    >>> len(plot_bode_comparison(frequency_comparison(frequency_hz=[0.1, 1, 10])).axes)
    6
    """
    fig, axes = figure_axes(ax, 2, 3, name="the Bode comparison", figsize=(13.0, 6.0),
                            sharex=True)
    f = data.frequency_hz
    rp = data.resonance
    for col, path in enumerate(data.magnitude):
        label, unit = data.paths.get(path, (path, ""))
        ax_m, ax_p = axes[0, col], axes[1, col]
        for name in ("paper", "coupled"):
            st = _MODEL_STYLE[name]
            ax_m.semilogx(f, _db(data.magnitude[path][name]), color=st["color"], ls=st["ls"],
                          label=st["label"])
            ax_p.semilogx(f, data.phase_deg[path][name], color=st["color"], ls=st["ls"])
        for a in (ax_m, ax_p):
            _mark_pair(a, rp)
            a.grid(True, which="major", alpha=0.3)
            # minor ticks on 4 log decades cost half of the figure's render time
            a.xaxis.set_minor_locator(NullLocator())
        ax_m.set_title(label, fontsize=10)
        ax_m.set_ylabel(f"|G| [dB re 1 {unit}]")
        ax_p.set_ylabel("phase [deg]")
        ax_p.set_xlabel("frequency [Hz]")
    legend_outside(fig, axes[:1, 0], ncols=2)
    axes[0, 0].annotate(f"anti-resonance {rp.antiresonance_hz:.2f} Hz\n"
                        f"resonance {rp.resonance_hz:.2f} Hz",
                        xy=(0.98, 0.97), xycoords="axes fraction", ha="right", va="top",
                        fontsize=8)
    fig.suptitle(f"Paper vs coupled model, payload {data.payload:g} kg, "
                 f"car at {data.car_position:g} m")
    return fig


def plot_resonance_pair(data, *, ax=None) -> Figure:
    """The rim-speed response ``|T_e → v_sheave|`` of both models, with the resonance pair.

    Between the anti-resonance (the notch) and the resonance (the peak) of the coupled model
    the sheave hardly moves the car; the paper model's response is a first-order lag.

    Parameters
    ----------
    data : FrequencyComparison
        Responses whose ``resonance`` is the pair (``ResonancePair.plot`` computes them on a
        grid around the pair).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import frequency_comparison
    >>> fig = plot_resonance_pair(frequency_comparison(frequency_hz=[1.0, 4.0, 10.0]))
    >>> fig.axes[0].get_xlabel()
    'frequency [Hz]'
    """
    fig, a = figure_axes(ax, name="the resonance pair", figsize=(7.0, 4.2))
    rp = data.resonance
    label, unit = data.paths.get(_RIM_PATH, (_RIM_PATH, ""))
    for name in ("paper", "coupled"):
        st = _MODEL_STYLE[name]
        a.semilogx(data.frequency_hz, _db(data.magnitude[_RIM_PATH][name]), color=st["color"],
                   ls=st["ls"], label=st["label"])
    _mark_pair(a, rp)
    a.plot([], [], color="tab:red", lw=0.8, ls=":",
           label=f"anti-resonance {rp.antiresonance_hz:.3g} Hz")
    a.plot([], [], color="tab:orange", lw=0.8, ls=":",
           label=f"resonance {rp.resonance_hz:.3g} Hz")
    a.set_xlabel("frequency [Hz]")
    a.set_ylabel(f"|G| [dB re 1 {unit}]")
    a.set_title(f"{label}: payload {rp.payload:g} kg, car at {rp.car_position:g} m",
                fontsize=10)
    a.grid(True, which="both", alpha=0.3)
    _one_axes_legend(fig, a, ax)
    return fig


def plot_pole_zero_map(data, *, ax=None) -> Figure:
    """Pole-zero map of a transfer path over payloads.

    Poles are crosses, zeros circles, coloured from the lightest to the heaviest payload. The
    left panel shows the whole map, the right one zooms on the rope modes near the imaginary
    axis.

    Parameters
    ----------
    data : PoleZeroData
        From :func:`~elevator_analysis.model.analysis.pole_zero_data` (any sequence of
        ``{"payload", "poles", "zeros"}`` dicts draws too).
    ax : sequence of matplotlib.axes.Axes, optional
        Two Axes of one figure to draw into (whole map, zoom); a new figure by default.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import pole_zero_data
    >>> len(plot_pole_zero_map(pole_zero_data(payloads=[0, 1600])).axes)   # with the colour bar
    3
    """
    fig, (ax_all, ax_zoom) = figure_axes(ax, 1, 2, name="the pole-zero map",
                                         figsize=(11.0, 4.8))
    import matplotlib as mpl

    rows = list(data)
    cmap = mpl.colormaps["viridis"]
    masses = np.array([r["payload"] for r in rows])
    span = max(masses.max() - masses.min(), 1e-12)
    norm = mpl.colors.Normalize(vmin=masses.min(), vmax=masses.min() + span)
    for r in rows:
        c = cmap(norm(r["payload"]))
        for a in (ax_all, ax_zoom):
            a.plot(r["poles"].real, r["poles"].imag, "x", color=c, ms=7)
            a.plot(r["zeros"].real, r["zeros"].imag, "o", mfc="none", color=c, ms=7)
    slow = [p for r in rows for p in np.concatenate([r["poles"], r["zeros"]])
            if 1e-6 < abs(p.imag) and abs(p) < 60.0]
    if slow:
        re = [p.real for p in slow]
        im = [abs(p.imag) for p in slow]
        ax_zoom.set_xlim(1.5 * min(min(re), -0.1), 0.3)
        ax_zoom.set_ylim(0.0, 1.1 * max(im))
    for a in (ax_all, ax_zoom):
        a.axvline(0.0, color="k", lw=0.6)
        a.axhline(0.0, color="k", lw=0.6)
        a.set_xlabel("Re s [1/s]")
        a.set_ylabel("Im s [1/s]")
        a.grid(True, alpha=0.3)
    label = getattr(data, "label", "") or getattr(data, "path", "")
    model = getattr(data, "model", "")
    ax_all.set_title(f"{label} ({model} model): poles ×, zeros ○" if model
                     else "poles ×, zeros ○", fontsize=10)
    ax_zoom.set_title("zoom on the rope modes (upper half-plane)", fontsize=10)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax_zoom, label="payload [kg]")
    return fig


def plot_rope_resonance_map(data, *, ax=None) -> Figure:
    """Rope modes over the travel, one colour per payload.

    Left: natural frequency of the car-side (solid, by mode shape) and counterweight-side
    (dashed) rope modes; the curves jump where the two modes swap identity near mid-travel.
    Middle: car-rope share of the strain energy of the *lower* rope mode, which shows the swap.
    Right: damping ratios.

    Parameters
    ----------
    data : RopeResonanceMap
        From :func:`~elevator_analysis.model.analysis.rope_resonance_map`.
    ax : sequence of matplotlib.axes.Axes, optional
        Three Axes of one figure to draw into; a new figure by default.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import rope_resonance_map
    >>> len(plot_rope_resonance_map(rope_resonance_map(payloads=[0.0])).axes)
    3
    """
    fig, (ax_f, ax_s, ax_z) = figure_axes(ax, 1, 3, name="the rope-resonance map",
                                          figsize=(14.0, 4.5))
    import matplotlib as mpl

    cmap = mpl.colormaps["viridis"]
    n = len(data.payloads)
    x = data.positions
    for i, m in enumerate(data.payloads):
        c = cmap(i / max(n - 1, 1))
        ax_f.plot(x, data.car_frequency_hz[i], color=c, ls="-", marker=".", ms=3,
                  label=f"{m:g} kg")
        ax_f.plot(x, data.cwt_frequency_hz[i], color=c, ls="--", marker=".", ms=3)
        ax_s.plot(x, data.lower_car_share[i], color=c, marker=".", ms=3)
        ax_z.plot(x, 100 * data.car_damping_ratio[i], color=c, ls="-")
        ax_z.plot(x, 100 * data.cwt_damping_ratio[i], color=c, ls="--")
    ax_f.plot([], [], color="k", ls="-", label="car-side rope mode")
    ax_f.plot([], [], color="k", ls="--", label="counterweight-side rope mode")
    ax_f.set_ylabel("natural frequency [Hz]")
    ax_f.set_ylim(bottom=0.0)
    legend_outside(fig, [ax_f], ncols=min(n + 2, 7), title="payload (colour) and mode (line)",
                   title_fontsize=8)
    ax_f.set_title(f"Rope modes over the travel ({data.model} model)", fontsize=10)
    ax_s.set_ylabel("car-rope share of the strain energy [-]")
    ax_s.set_ylim(-0.02, 1.02)
    ax_s.axhline(0.5, color="k", lw=0.6, ls=":")
    ax_s.set_title("which rope carries the lower rope mode", fontsize=10)
    ax_z.set_ylabel("damping ratio [%]")
    ax_z.set_ylim(bottom=0.0)
    ax_z.set_title("damping (Kelvin–Voigt: ζ grows with frequency)", fontsize=10)
    for a in (ax_f, ax_s, ax_z):
        a.set_xlabel("car position above the bottom landing [m]")
        a.grid(True, alpha=0.3)
    return fig


_SHAPE_PARTS = (("shape_x_cwt", "counterweight x1", "tab:gray"),
                ("shape_x_car", "car x2", "tab:blue"),
                ("shape_R_theta", "sheave rim Rθ", "tab:red"))


def plot_mode_shapes(table, *, ax=None) -> Figure:
    """Mode shapes of a modal table: counterweight, car and sheave-rim motion of each mode.

    One group of three bars per mode (the real part of the shape, scaled so that its largest
    entry is 1), labelled with the mode's name and natural frequency.

    Parameters
    ----------
    table : ModalTable
        From :func:`~elevator_analysis.model.analysis.modal_table`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import modal_table
    >>> len(plot_mode_shapes(modal_table()).axes[0].patches)        # 4 modes × 3 bars
    12
    """
    fig, a = figure_axes(ax, name="the mode shapes", figsize=(8.0, 4.2))
    x = np.arange(len(table))
    for k, (key, label, color) in enumerate(_SHAPE_PARTS):
        values = [m.to_dict()["shape"][key.removeprefix("shape_")] for m in table]
        a.bar(x + (k - 1) * 0.27, values, width=0.27, color=color, label=label)
    a.set_xticks(x, [f"{m.name}\n{m.frequency_hz:.3g} Hz" for m in table], fontsize=8)
    a.axhline(0.0, color="k", lw=0.6)
    a.set_ylabel("mode shape (largest entry 1) [-]")
    model = getattr(table, "model", "")
    where = (f", payload {table.payload:g} kg, car at {table.car_position:g} m"
             if hasattr(table, "payload") else "")
    a.set_title(f"Mode shapes ({model} model{where})" if model else "Mode shapes", fontsize=10)
    a.grid(True, axis="y", alpha=0.3)
    _one_axes_legend(fig, a, ax)
    return fig


def plot_bandwidth_limit(limit, *, ax=None) -> Figure:
    """The anti-resonance over the scanned car positions, one line per payload, and the limit.

    Dotted: the lowest anti-resonance (circled where it occurs); dashed: the speed-loop
    bandwidth it allows, anti-resonance / factor.

    Parameters
    ----------
    limit : BandwidthLimit
        From :func:`~elevator_analysis.model.analysis.bandwidth_limit`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (a new figure by default).

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import bandwidth_limit
    >>> fig = plot_bandwidth_limit(bandwidth_limit())
    >>> fig.axes[0].get_ylabel()
    'frequency [Hz]'
    """
    fig, a = figure_axes(ax, name="the bandwidth limit", figsize=(7.0, 4.2))
    import matplotlib as mpl

    cmap = mpl.colormaps["viridis"]
    n = len(limit.payloads)
    for i, m in enumerate(limit.payloads):
        a.plot(limit.positions, limit.antiresonance_grid_hz[i], marker="o",
               color=cmap(i / max(n - 1, 1)), label=f"anti-resonance, {m:g} kg")
    a.axhline(limit.antiresonance_hz, color="tab:red", ls=":", lw=1.0)
    a.plot([limit.car_position], [limit.antiresonance_hz], "o", mfc="none", ms=12,
           color="tab:red", label=f"lowest {limit.antiresonance_hz:.3g} Hz")
    a.axhline(limit.max_bandwidth_hz, color="k", ls="--", lw=1.0,
              label=f"max bandwidth {limit.max_bandwidth_hz:.3g} Hz (÷ {limit.factor:g})")
    a.set_ylim(bottom=0.0)
    a.set_xlabel("car position above the bottom landing [m]")
    a.set_ylabel("frequency [Hz]")
    a.set_title("Speed-loop bandwidth allowed by the rope anti-resonance", fontsize=10)
    a.grid(True, alpha=0.3)
    _one_axes_legend(fig, a, ax)
    return fig
