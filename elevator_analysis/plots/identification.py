"""Figures of an identification: measured against re-simulated signals, and the Bode
diagram of a measured frequency response beside the fitted model."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from elevator_analysis._quantities import SIGNALS
from elevator_analysis.plots import figure_axes, legend_outside

__all__ = ["identification_figure", "frequency_identification_figure"]

_UNITS = {s.name: s.unit for s in SIGNALS}
_LABELS = {ch: (label, _UNITS[ch]) for ch, label in
           (("v_sheave", "rim speed"), ("a_car", "car acceleration"), ("x_car", "car position"))}


def identification_figure(result, ax=None) -> Figure:
    """The first log's measured channel beside the identified model's, and the residuals.

    Parameters
    ----------
    result : Identification
        A time-domain identification (:func:`elevator_analysis.identify`).
    ax : sequence of two matplotlib.axes.Axes, optional
        Signals and residuals; a new figure without.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import elevator_analysis as ea
    >>> log = ea.RideLog.from_result(ea.simulate(ea.Case("r", duration=3.0),
    ...                                          ea.controller("pi", information="weighing")))
    >>> idf = ea.identify(log, fit=("sheave_inertia",), drive=ea.Drive())
    >>> len(identification_figure(idf).axes)
    2
    """
    fig, axes = figure_axes(ax, 2, 1, name="Identification.plot", sharex=True,
                            figsize=(8.0, 5.5))
    top, bottom = axes
    log = result.logs[0]
    t = log.t[1:len(result.simulated[0]["v_sheave"]) + 1]
    model = result.simulated[0]["v_sheave"]
    label, unit = _LABELS["v_sheave"]
    top.plot(t, result.residuals[0]["v_sheave"] + model, color="0.6", lw=0.8,
             label=f"measured {label}")
    top.plot(t, model, color="C0", lw=1.0, label="identified model")
    top.set_ylabel(f"{label} [{unit}]")
    for i, (ch, res) in enumerate(result.residuals[0].items()):
        label, unit = _LABELS[ch]
        bottom.plot(t, res, lw=0.6, color=f"C{i}", label=f"{label} [{unit}]")
    bottom.set_ylabel("residual")
    bottom.set_xlabel("time [s]")
    top.set_title(f"Identification of {log.name}: measured and re-simulated")
    legend_outside(fig, axes)
    return fig


def frequency_identification_figure(result, ax=None) -> Figure:
    """Bode diagram of the measured response and the fitted model, with the coherence; the
    fitted model's anti-resonance and resonance marked.

    Parameters
    ----------
    result : FrequencyIdentification
        A frequency-domain identification (:func:`elevator_analysis.identify_frequency`).
    ax : sequence of three matplotlib.axes.Axes, optional
        Magnitude, phase and coherence; a new figure without.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import elevator_analysis as ea
    >>> e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=2.0, duration=10.0)
    >>> prof = ea.scurve(distance=6.0, v_max=0.5, a_max=0.5, j_max=1.0)
    >>> run = ea.simulate(ea.Case("x", profile=prof, duration=12.0, excitation=e),
    ...                   ea.controller("pi"))
    >>> fr = ea.identify_frequency(ea.RideLog.from_result(run), excitation=e,
    ...                            drive=ea.Drive())
    >>> len(frequency_identification_figure(fr).axes)
    3
    """
    fig, axes = figure_axes(ax, 3, 1, name="FrequencyIdentification.plot", sharex=True,
                            figsize=(8.0, 7.0))
    mag, ph, coh = axes
    f, used = result.f, result.used
    lo, hi = result.settings["band"]
    show = (f >= lo) & (f <= hi) & (f > 0)
    mag.loglog(f[show], np.abs(result.measured[show]), ".", ms=3, color="0.5",
               label="measured (Welch)")
    mag.loglog(f[show], np.abs(result.fitted[show]), color="C0", label="fitted model")
    ph.semilogx(f[show], np.degrees(np.unwrap(np.angle(result.measured[show]))), ".", ms=3,
                color="0.5")
    ph.semilogx(f[show], np.degrees(np.unwrap(np.angle(result.fitted[show]))), color="C0")
    coh.semilogx(f[show], result.coherence[show], color="C2", lw=1.0)
    coh.semilogx(f[show & ~used], result.coherence[show & ~used], "x", ms=3, color="C3",
                 label="left out of the fit")
    for value, name, style in ((result.antiresonance_hz, "anti-resonance", "--"),
                               (result.resonance_hz, "resonance", ":")):
        if np.isfinite(value):
            for a in axes:
                a.axvline(value, color="k", ls=style, lw=0.8)
            mag.plot([], [], color="k", ls=style, lw=0.8, label=f"{name} {value:.2f} Hz")
    mag.set_ylabel("|v/T| [m/s per N·m]")
    ph.set_ylabel("phase [deg]")
    coh.set_ylabel("coherence [-]")
    coh.set_ylim(0.0, 1.05)
    coh.set_xlabel("frequency [Hz]")
    mag.set_title("Torque → sheave speed: measured and fitted")
    legend_outside(fig, axes)
    return fig
