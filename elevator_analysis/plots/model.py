"""Figures of the elevator model: Bode comparison, pole-zero maps, rope-resonance map.

Each function takes the data computed by :mod:`elevator_analysis.model.analysis` (or computes it
from an :class:`~elevator_analysis.model.params.ElevatorParams`) and returns a
:class:`matplotlib.figure.Figure`, drawn without pyplot.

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
from numpy.typing import ArrayLike

from elevator_analysis.model.analysis import (
    TRANSFER_PATHS,
    FrequencyComparison,
    RopeResonanceMap,
    frequency_comparison,
    pole_zero_data,
)
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.plots import legend_outside, new_figure

__all__ = ["plot_bode_comparison", "plot_pole_zero_map", "plot_rope_resonance_map"]

_MODEL_STYLE = {"paper": {"color": "tab:gray", "ls": "--", "label": "paper model"},
                "coupled": {"color": "tab:blue", "ls": "-", "label": "coupled model"}}


def plot_bode_comparison(data: FrequencyComparison | ElevatorParams | None = None,
                         car_position: float = 0.0) -> Figure:
    """Bode plots of the three transfer paths, paper model against coupled model.

    Columns: ``T_e → v_sheave``, ``T_e → v_car``, ``T_load → a_car`` (``T_d`` for the paper
    model); rows: magnitude [dB of the path unit] and phase [deg]. The anti-resonance and
    resonance of the coupled model are marked.

    Parameters
    ----------
    data : FrequencyComparison or ElevatorParams, optional
        Precomputed responses, or the elevator to compute them for (nominal by default).
    car_position : float
        Car position [m] when ``data`` is not precomputed.

    Returns
    -------
    Figure

    Examples
    --------
    >>> fig = plot_bode_comparison()
    >>> len(fig.axes)
    6
    """
    if not isinstance(data, FrequencyComparison):
        data = frequency_comparison(data, car_position)
    fig, axes = new_figure(2, 3, figsize=(13.0, 6.0), sharex=True)
    f = data.frequency_hz
    rp = data.resonance
    for col, (path, (_i, _o, label, unit)) in enumerate(TRANSFER_PATHS.items()):
        ax_m, ax_p = axes[0, col], axes[1, col]
        for name in ("paper", "coupled"):
            st = _MODEL_STYLE[name]
            ax_m.semilogx(f, 20 * np.log10(np.maximum(data.magnitude[path][name], 1e-300)),
                          color=st["color"], ls=st["ls"], label=st["label"])
            ax_p.semilogx(f, data.phase_deg[path][name], color=st["color"], ls=st["ls"])
        for ax in (ax_m, ax_p):
            ax.axvline(rp.antiresonance_hz, color="tab:red", lw=0.8, ls=":")
            ax.axvline(rp.resonance_hz, color="tab:orange", lw=0.8, ls=":")
            ax.grid(True, which="major", alpha=0.3)
            # minor ticks on 4 log decades cost half of the figure's render time
            ax.xaxis.set_minor_locator(NullLocator())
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


def plot_pole_zero_map(params: ElevatorParams | None = None, payloads: ArrayLike | None = None,
                       car_position: float = 0.0, path: str = "Te_to_v_sheave",
                       rows: list[dict] | None = None) -> Figure:
    """Pole-zero map of a transfer path of the coupled model over payloads.

    Poles are crosses, zeros circles, coloured from the empty car to the rated load. The left
    panel shows the whole map, the right one zooms on the rope modes near the imaginary axis.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    payloads : array_like, optional
        Payloads [kg] (default five from 0 to the rated load).
    car_position : float
        Car position [m].
    path : str
        Key of :data:`~elevator_analysis.model.analysis.TRANSFER_PATHS`.
    rows : list of dict, optional
        Precomputed :func:`~elevator_analysis.model.analysis.pole_zero_data`.

    Returns
    -------
    Figure

    Examples
    --------
    >>> fig = plot_pole_zero_map(payloads=[0, 1600])
    >>> len(fig.axes)
    3
    """
    params = params or ElevatorParams()
    if rows is None:
        rows = pole_zero_data(params, payloads, car_position, path)
    fig, (ax_all, ax_zoom) = new_figure(1, 2, figsize=(11.0, 4.8))
    import matplotlib as mpl

    cmap = mpl.colormaps["viridis"]
    masses = np.array([r["payload"] for r in rows])
    span = max(masses.max() - masses.min(), 1e-12)
    norm = mpl.colors.Normalize(vmin=masses.min(), vmax=masses.min() + span)
    for r in rows:
        c = cmap(norm(r["payload"]))
        for ax in (ax_all, ax_zoom):
            ax.plot(r["poles"].real, r["poles"].imag, "x", color=c, ms=7)
            ax.plot(r["zeros"].real, r["zeros"].imag, "o", mfc="none", color=c, ms=7)
    slow = [p for r in rows for p in np.concatenate([r["poles"], r["zeros"]])
            if 1e-6 < abs(p.imag) and abs(p) < 60.0]
    if slow:
        re = [p.real for p in slow]
        im = [abs(p.imag) for p in slow]
        ax_zoom.set_xlim(1.5 * min(min(re), -0.1), 0.3)
        ax_zoom.set_ylim(0.0, 1.1 * max(im))
    for ax in (ax_all, ax_zoom):
        ax.axvline(0.0, color="k", lw=0.6)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("Re s [1/s]")
        ax.set_ylabel("Im s [rad/s]")
        ax.grid(True, alpha=0.3)
    ax_all.set_title(f"{TRANSFER_PATHS[path][2]}: poles ×, zeros ○", fontsize=10)
    ax_zoom.set_title("zoom on the rope modes (upper half-plane)", fontsize=10)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax_zoom, label="payload [kg]")
    return fig


def plot_rope_resonance_map(data: RopeResonanceMap) -> Figure:
    """Rope modes over the travel, one colour per payload.

    Left: natural frequency of the car-side (solid, by mode shape) and counterweight-side
    (dashed) rope modes; the curves jump where the two modes swap identity near mid-travel.
    Middle: car-rope share of the strain energy of the *lower* rope mode, which shows the swap.
    Right: damping ratios.

    Parameters
    ----------
    data : RopeResonanceMap
        From :func:`~elevator_analysis.model.analysis.rope_resonance_map`.

    Returns
    -------
    Figure

    Examples
    --------
    >>> from elevator_analysis.model.analysis import rope_resonance_map
    >>> len(plot_rope_resonance_map(rope_resonance_map(payloads=[0.0])).axes)
    3
    """
    fig, (ax_f, ax_s, ax_z) = new_figure(1, 3, figsize=(14.0, 4.5))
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
    for ax in (ax_f, ax_s, ax_z):
        ax.set_xlabel("car position above the bottom landing [m]")
        ax.grid(True, alpha=0.3)
    return fig
