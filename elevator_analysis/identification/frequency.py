"""Frequency-domain identification: the empirical response torque → sheave speed of an
excited ride, and the coupled model fitted to it (docs: theory/identification, The
frequency response).

The response is estimated by Welch's averaged cross spectra. With the excitation known
(the torque a commissioning tool superimposed), the estimate uses it as the reference,
``G = S_{r v} / S_{r T}``, which the speed loop's feedback does not bias; without it,
``G = S_{T v} / S_{T T}``. The coherence says at which frequencies the estimate can be
trusted. The coupled model, sampled as the drive samples it (the torque held over each
sample, the speed an encoder's count difference), is fitted to the response by weighted
least squares on the complex logarithm, each frequency weighted by its coherence.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from elevator_analysis._tabular import Tabular
from elevator_analysis.errors import check_range
from elevator_analysis.identification.fit import _inverse, field_bounds, field_scale, speed_model
from elevator_analysis.identification.logs import RideLog
from elevator_analysis.identification.result import Z95
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import zoh_matrices
from elevator_analysis.simulation.drive import Drive, realistic_drive

__all__ = ["identify_frequency", "FrequencyIdentification", "FREQUENCY_FIT",
           "model_response"]

FREQUENCY_FIT = ("sheave_inertia", "rope_axial_stiffness", "rope_retardation_time")
"""The fields fitted to a frequency response by default: the inertia sets the level, the
rope's stiffness and damping the anti-resonance and the resonance."""

MIN_COHERENCE = 0.6
"""Frequencies whose coherence is below this are left out of the fit (the response there
is mostly noise or the loop's own reaction)."""


def model_response(params: ElevatorParams, f, h: float, car_position: float = 0.0,
                   speed: str = "difference") -> np.ndarray:
    """Frequency response torque → measured rim speed of the sampled coupled model [m/s per
    N·m] at frequencies ``f`` [Hz].

    The torque is held over each sample (exact ZOH of the coupled model at the car
    position); the speed is the count difference ``(x_r,k − x_r,k−1)/h`` of an encoder, or
    ``R θ̇`` at the sample (``speed="instantaneous"``).

    Parameters
    ----------
    params : ElevatorParams
        The elevator.
    f : array_like
        Frequencies [Hz], below ``1/(2h)``.
    h : float
        Sample period [s].
    car_position : float
        Car position [m].
    speed : {"difference", "instantaneous"}
        How the speed is measured.

    Returns
    -------
    numpy.ndarray
        Complex response at each frequency.

    Examples
    --------
    >>> g = model_response(ElevatorParams(), [0.5], 1e-3)
    >>> bool(abs(g[0]) > 0)
    True
    """
    Ad, Bd = zoh_matrices(params, h, car_position)
    n = Ad.shape[0]
    R = params.sheave_radius
    z = np.exp(2j * np.pi * np.asarray(f, dtype=float) * h)
    out = np.empty(z.shape, dtype=complex)
    eye = np.eye(n)
    for i, zi in enumerate(z):
        x = np.linalg.solve(zi * eye - Ad, Bd)
        if speed == "difference":
            out[i] = R * x[4] * (1.0 - 1.0 / zi) / h
        else:
            out[i] = R * x[5]
    return out


class FrequencyIdentification(Tabular):
    """An empirical frequency response and the coupled model fitted to it.

    One row of the table is one frequency: ``f`` [Hz], the measured and the fitted
    response's magnitude [m/s per N·m] and phase [deg], and the coherence.

    Parameters
    ----------
    **kw
        The attributes below, as :func:`identify_frequency` computes them.

    Attributes
    ----------
    f : ndarray
        Frequencies [Hz].
    measured, fitted : ndarray
        Complex responses (measured, and of the fitted model) [m/s per N·m].
    coherence : ndarray
        Coherence of the estimate [-].
    used : ndarray of bool
        Frequencies in the fit (in the band, coherence ≥ :data:`MIN_COHERENCE`).
    params : ElevatorParams
        The base elevator with the fitted fields.
    estimates, std_errors : dict
        Each fitted field's estimate and standard error (SI units).
    intervals : dict
        95 % intervals.
    antiresonance_hz, resonance_hz : float
        The fitted model's anti-resonance and resonance [Hz]
        (:func:`~elevator_analysis.resonance_pair`).
    settings : dict
        Welch's segment length, the band, the car position, the wall time.

    Examples
    --------
    >>> import elevator_analysis as ea
    >>> e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=2.0, duration=10.0)
    >>> prof = ea.scurve(distance=6.0, v_max=0.5, a_max=0.5, j_max=1.0)
    >>> run = ea.simulate(ea.Case("x", profile=prof, duration=12.0, excitation=e),
    ...                   ea.controller("pi"))
    >>> fr = identify_frequency(RideLog.from_result(run), excitation=e, drive=ea.Drive())
    >>> 3.0 < fr.antiresonance_hz < fr.resonance_hz < 6.0
    True
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def _table(self):
        cols = {"f": (self.f, "Hz"),
                "measured_magnitude": (np.abs(self.measured), "m/s/(N·m)"),
                "measured_phase": (np.degrees(np.angle(self.measured)), "deg"),
                "fitted_magnitude": (np.abs(self.fitted), "m/s/(N·m)"),
                "fitted_phase": (np.degrees(np.angle(self.fitted)), "deg"),
                "coherence": (self.coherence, ""),
                "used": (self.used.astype(int), "")}
        return cols, {"antiresonance_hz": self.antiresonance_hz,
                      "resonance_hz": self.resonance_hz}

    def __repr__(self) -> str:
        est = "; ".join(f"{n} {v:.4g} ± {Z95 * self.std_errors[n]:.2g}"
                        for n, v in self.estimates.items())
        return (f"FrequencyIdentification({int(self.used.sum())} of {len(self.f)} "
                f"frequencies; {est}; anti-resonance {self.antiresonance_hz:.3g} Hz, "
                f"resonance {self.resonance_hz:.3g} Hz)")

    def plot(self, ax=None):
        """Bode diagram of the measured and the fitted response, the anti-resonance and
        the resonance marked (:func:`elevator_analysis.plots.identification.
        frequency_identification_figure`).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Three Axes (magnitude, phase, coherence); a new figure without.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from elevator_analysis.plots.identification import frequency_identification_figure

        return frequency_identification_figure(self, ax=ax)


def identify_frequency(log: RideLog, base: ElevatorParams | None = None,
                       fit=FREQUENCY_FIT, *, excitation=None, drive: Drive | None = None,
                       band: tuple[float, float] | None = None, segment: float = 4.0,
                       car_position: float | None = None, start_position: float = 0.0
                       ) -> FrequencyIdentification:
    """The frequency response torque → sheave speed of a ride, and the model fitted to it.

    Parameters
    ----------
    log : RideLog
        The ride (an excited stretch at constant speed is best).
    base : ElevatorParams, optional
        The known values and the start of the fit (nominal by default); its payload is the
        ride's.
    fit : sequence of str
        Fields to fit (:data:`FREQUENCY_FIT` by default; any of ``sheave_inertia``,
        ``viscous_friction``, ``rope_axial_stiffness``, ``rope_retardation_time``,
        ``payload``).
    excitation : Excitation, optional
        The excitation superimposed during the ride: the reference of the estimate, and its
        band the band of the fit. Without it, the log's ``excitation`` column is the
        reference if it has one, else the torque (which the loop's feedback biases).
    drive : Drive, optional
        The drive that logged the ride (:func:`~elevator_analysis.realistic_drive` by
        default): how it measures the speed.
    band : tuple of float, optional
        Frequencies [Hz] to fit; the excitation's band by default, else 0.5–50 Hz.
    segment : float
        Welch segment length [s], in [0.5, 60]; the resolution is ``1/segment`` Hz.
    car_position : float, optional
        The car's mean position in the log [m] (its ``x_car`` column's mean by default,
        else ``start_position`` plus the mean of the rim's travel integrated from the
        logged speed).
    start_position : float
        The car's position at the log's start [m], in [0, travel].

    Returns
    -------
    FrequencyIdentification

    Raises
    ------
    ValueError
        A band outside the Nyquist frequency, a log shorter than two segments, no frequency
        of enough coherence, an unknown field.

    Examples
    --------
    >>> import elevator_analysis as ea
    >>> e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=2.0, duration=10.0)
    >>> prof = ea.scurve(distance=6.0, v_max=0.5, a_max=0.5, j_max=1.0)
    >>> run = ea.simulate(ea.Case("x", profile=prof, duration=12.0, excitation=e),
    ...                   ea.controller("pi"))
    >>> fr = identify_frequency(RideLog.from_result(run), excitation=e, drive=ea.Drive())
    >>> abs(fr.estimates["sheave_inertia"] / 25.0 - 1.0) < 0.05
    True
    """
    from scipy.optimize import least_squares
    from scipy.signal import csd, welch

    from elevator_analysis.model.analysis import resonance_pair

    t0 = time.perf_counter()
    base = base or ElevatorParams()
    drive = drive or realistic_drive()
    h = log.h
    segment = check_range("segment", segment, "s", 0.5, 60.0, low_inclusive=True)
    nper = int(round(segment / h))
    if log.n_samples < 2 * nper:
        raise ValueError(f"{log.source}: column 't', row {log.n_samples}: the log lasts "
                         f"{log.n_samples * h:g} s, shorter than two Welch segments of "
                         f"{segment:g} s")
    if band is None:
        band = excitation.band if excitation is not None else (0.5, 50.0)
    lo, hi = (float(b) for b in band)
    nyq = 0.5 / h
    if not (0.0 < lo < hi <= nyq):
        raise ValueError(f"band must satisfy 0 < low < high <= {nyq:g} Hz (the Nyquist "
                         f"frequency of {log.source}'s period {h:g} s), got {band!r}")
    allowed = ("sheave_inertia", "viscous_friction", "rope_axial_stiffness",
               "rope_retardation_time", "payload")
    bad = [f for f in fit if f not in allowed]
    if bad or not fit:
        raise ValueError(f"fit: unknown field(s) {bad}; choose from {allowed}")
    check_range("start_position", start_position, "m", 0.0, base.travel, low_inclusive=True)
    if car_position is None:
        travelled = np.cumsum(np.asarray(log.v_sheave, float)) * h
        car_position = (float(np.mean(log.x_car)) if log.x_car is not None
                        else start_position + float(np.mean(travelled)))
    car_position = check_range("car_position", car_position, "m", 0.0, base.travel,
                               low_inclusive=True)
    T = np.asarray(log.torque, float)
    v = np.asarray(log.v_sheave, float)
    if excitation is not None:
        excitation.check_sampling(h)
        ref = excitation.torque(h, log.n_samples)
        reference = "excitation"
    elif log.excitation is not None:
        ref, reference = np.asarray(log.excitation, float), "the log's excitation column"
    else:
        ref, reference = T, "torque"
    kw = {"fs": 1.0 / h, "nperseg": nper, "detrend": "linear"}
    f, s_rv = csd(ref, v, **kw)
    _, s_rt = csd(ref, T, **kw)
    _, s_rr = welch(ref, **kw)
    _, s_vv = welch(v, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        G = s_rv / s_rt
        coh = np.abs(s_rv) ** 2 / (s_rr * s_vv)
    coh = np.nan_to_num(coh.real)
    inband = (f >= lo) & (f <= hi)
    used = inband & (coh >= MIN_COHERENCE) & np.isfinite(G)
    if used.sum() < len(fit) + 2:
        raise ValueError(f"{log.source}: only {int(used.sum())} frequencies in {lo:g}–{hi:g} "
                         f"Hz have a coherence of at least {MIN_COHERENCE}; excite the ride "
                         "(ea.excitation) or widen the band")
    speed = speed_model(drive)
    scales = np.array([field_scale(n, base) for n in fit])
    lower, upper = np.array([field_bounds(n) for n in fit]).T
    fu, Gu, w = f[used], G[used], np.sqrt(coh[used] / (1.0 - np.minimum(coh[used], 0.999)))

    def params_of(theta):
        return dataclasses.replace(base, **{n: float(x) for n, x in
                                            zip(fit, theta * scales, strict=True)})

    def residual(theta):
        try:
            p = params_of(theta)
        except ValueError:
            return np.full(2 * len(fu), 1e3)
        e = np.log(model_response(p, fu, h, car_position, speed) / Gu)
        e = np.concatenate((e.real, np.angle(np.exp(1j * e.imag)))) * np.tile(w, 2)
        return e

    theta0 = np.clip(np.array([getattr(base, n) for n in fit], float) / scales, lower, upper)
    sol = least_squares(residual, theta0, x_scale=1.0, method="trf", bounds=(lower, upper))
    J = sol.jac
    dof = max(2 * len(fu) - len(fit), 1)
    s2 = float(sol.fun @ sol.fun) / dof
    cov = _inverse(J.T @ J) * s2 * np.outer(scales, scales)
    params = params_of(sol.x)
    est = {n: float(x) for n, x in zip(fit, sol.x * scales, strict=True)}
    se = {n: float(math.sqrt(max(cov[i, i], 0.0))) for i, n in enumerate(fit)}
    try:
        rp = resonance_pair(params, car_position)       # checked in [0, travel] above
        anti, res = rp.antiresonance_hz, rp.resonance_hz
    except ValueError:
        anti = res = float("nan")
    return FrequencyIdentification(
        f=f, measured=G, fitted=model_response(params, f, h, car_position, speed),
        coherence=coh, used=used, params=params, base=base, estimates=est, std_errors=se,
        intervals={n: (est[n] - Z95 * se[n], est[n] + Z95 * se[n]) for n in fit},
        antiresonance_hz=anti, resonance_hz=res, log=log,
        settings={"segment": segment, "band": (lo, hi), "car_position": car_position,
                  "reference": reference,
                  "speed_model": speed, "wall_time": time.perf_counter() - t0})
