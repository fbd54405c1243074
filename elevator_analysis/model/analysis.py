"""Linear analysis of the elevator models: modes, frequency responses, rope resonance.

Everything here works on the two :class:`control.StateSpace` models of
:mod:`elevator_analysis.model.plant` and uses python-control for the standard operations
(:func:`control.damp`, :func:`control.frequency_response`, ``poles()``/``zeros()``).

* :func:`modal_table` - one :class:`Mode` per eigenvalue or complex pair: natural frequency
  [Hz], damping ratio, eigenvalue, mode shape, and a name given by the *mode shape*:

  - ``"rigid body"``: eigenvalue ≈ 0, the whole rope system moving as one (position);
  - ``"friction"``: the slow real mode set by viscous friction, ``λ ≈ −H / J_total``;
  - ``"car-side rope"``: the car-side stretch ``δ2 = Rθ − x2`` holds most of the strain
    energy of the mode;
  - ``"counterweight-side rope"``: the counterweight-side stretch ``δ1 = Rθ − x1`` does.

* :func:`resonance_pair` - the rope anti-resonance/resonance pair of ``T_e → v_sheave`` of the
  coupled model (zeros/poles), and :func:`bandwidth_limit`, the speed-loop crossover it allows.
* :func:`frequency_comparison` - Bode data of the three transfer paths, paper against coupled.
* :func:`pole_zero_data` - poles and zeros of a transfer path over payloads.
* :func:`rope_resonance_map` - the rope modes over the travel and payloads
  (:class:`RopeResonanceMap`), which the paper's constant-coefficient model leaves out.

Examples
--------
>>> from elevator_analysis import ElevatorParams
>>> modes = modal_table(ElevatorParams(), car_position=0.0)
>>> round(find_mode(modes, CAR_ROPE).frequency_hz, 2)
4.53
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from elevator_analysis.io import atomic_write_text
from elevator_analysis.model._modal import (
    CAR_ROPE,
    COUNTERWEIGHT_ROPE,
    FRICTION,
    MODELS,
    RIGID_BODY,
    Mode,
    find_mode,
    linear_model,
    modal_table,
)
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_model, paper_model

__all__ = [  # the modal core lives in ._modal and is re-exported here
    "Mode",
    "CAR_ROPE",
    "COUNTERWEIGHT_ROPE",
    "RIGID_BODY",
    "FRICTION",
    "MODELS",
    "TRANSFER_PATHS",
    "modal_table",
    "find_mode",
    "linear_model",
    "ResonancePair",
    "resonance_pair",
    "BandwidthLimit",
    "bandwidth_limit",
    "FrequencyComparison",
    "frequency_comparison",
    "pole_zero_data",
    "RopeResonanceMap",
    "rope_resonance_map",
]


TRANSFER_PATHS = {
    # name: (input index, output name, label, unit)
    "Te_to_v_sheave": (0, "v_sheave", "T_e → rim speed v_sheave", "(m/s)/(N·m)"),
    "Te_to_v_car": (0, "v_car", "T_e → car speed v_car", "(m/s)/(N·m)"),
    "Tload_to_a_car": (1, "a_car", "T_load → car acceleration a_car", "(m/s²)/(N·m)"),
}
"""Transfer paths of :func:`frequency_comparison` / :func:`pole_zero_data`. For the paper
model the second input is the compound torque ``T_d``, which stands in for ``T_load``."""


# ----------------------------------------------------------------- resonance pair
@dataclass(frozen=True)
class ResonancePair:
    """The rope anti-resonance/resonance pair of ``T_e → v_sheave`` (coupled model).

    Attributes
    ----------
    antiresonance_hz, resonance_hz : float
        Natural frequency of the lowest complex zero pair and of the lowest complex pole
        pair above it [Hz]. The zero pair is the car's mode on a held sheave, ``√(k2/m_car)``.
    antiresonance_damping, resonance_damping : float
        Their damping ratios [-].
    zeros_hz, poles_hz : tuple of float
        Natural frequencies of all complex zero and pole pairs [Hz], ascending.
    payload : float
        Payload [kg]; ``car_position`` [m].
    """

    antiresonance_hz: float
    resonance_hz: float
    antiresonance_damping: float
    resonance_damping: float
    zeros_hz: tuple
    poles_hz: tuple
    payload: float
    car_position: float

    def to_dict(self) -> dict:
        """Plain dict of the fields."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _pairs(roots: np.ndarray) -> list[tuple[float, float]]:
    """(natural frequency [Hz], damping) of the complex roots with Im > 0, ascending."""
    out = [(float(abs(r) / (2 * np.pi)), float(-r.real / abs(r))) for r in np.asarray(roots)
           if r.imag > 1e-9 * max(abs(r), 1.0)]
    return sorted(out)


def resonance_pair(params: ElevatorParams | None = None, car_position: float = 0.0
                   ) -> ResonancePair:
    """Anti-resonance and resonance of the rim-speed response to the drive torque.

    The zeros of ``T_e → v_sheave`` are the modes of the ropes with the sheave held; the poles
    are the free modes. The lowest zero pair (the anti-resonance) and the next pole pair above
    it (the resonance) bound the frequency range in which the sheave hardly moves the car.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    car_position : float
        Car position [m], in [0, travel].

    Returns
    -------
    ResonancePair

    Examples
    --------
    >>> rp = resonance_pair()
    >>> round(rp.antiresonance_hz, 2), round(rp.resonance_hz, 2)
    (3.85, 4.53)
    """
    params = params or ElevatorParams()
    sys = coupled_model(params, car_position)
    g = sys[OUT_INDEX["v_sheave"], 0]
    zs, ps = _pairs(g.zeros()), _pairs(g.poles())
    if not zs or not ps:
        raise ValueError("T_e -> v_sheave has no complex zero/pole pair (ropes overdamped?)")
    za = zs[0]
    above = [p for p in ps if p[0] >= za[0]] or ps
    return ResonancePair(za[0], above[0][0], za[1], above[0][1],
                         tuple(z[0] for z in zs), tuple(p[0] for p in ps),
                         params.payload, float(car_position))


OUT_INDEX = {"v_sheave": 0, "v_car": 1, "a_car": 2, "F_car_rope": 3, "F_cwt_rope": 4,
             "x_car": 5}


@dataclass(frozen=True)
class BandwidthLimit:
    """Speed-loop bandwidth allowed by the rope anti-resonance over an operating envelope.

    Attributes
    ----------
    antiresonance_hz : float
        Lowest anti-resonance over the envelope [Hz].
    payload, car_position : float
        Where it occurs [kg], [m].
    factor : float
        Separation factor of the rule of thumb (crossover ≤ anti-resonance / factor) [-].
    max_bandwidth_hz : float
        ``antiresonance_hz / factor`` [Hz].
    nominal_antiresonance_hz : float
        Anti-resonance of ``params`` as given (its payload, bottom landing) [Hz].
    """

    antiresonance_hz: float
    payload: float
    car_position: float
    factor: float
    max_bandwidth_hz: float
    nominal_antiresonance_hz: float

    def to_dict(self) -> dict:
        """Plain dict of the fields."""
        return dict(self.__dict__)


def bandwidth_limit(params: ElevatorParams | None = None, *, factor: float = 3.0,
                    payloads: ArrayLike | None = None, positions: ArrayLike | None = None
                    ) -> BandwidthLimit:
    """Largest speed-loop crossover the rope anti-resonance allows, over payloads and travel.

    Rule of thumb: keep the crossover of a speed loop measured at the sheave a factor 3-5
    below the anti-resonance; near it the sheave speed says little about the car speed and the
    loop gain collapses.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    factor : float
        Separation factor (> 1) [-]; 3 is the aggressive end, 5 the conservative one.
    payloads : array_like, optional
        Payloads [kg] (default 0 and the rated load; the anti-resonance falls with the mass).
    positions : array_like, optional
        Car positions [m] (default: bottom, middle, top; it is lowest at the bottom where the
        car rope is longest).

    Returns
    -------
    BandwidthLimit

    Examples
    --------
    >>> round(bandwidth_limit(ElevatorParams(), factor=3.0).max_bandwidth_hz, 2)
    0.8
    """
    params = params or ElevatorParams()
    if not factor > 1.0:
        raise ValueError(f"factor must be > 1, got {factor!r}")
    payloads = [0.0, params.rated_load] if payloads is None else list(payloads)
    positions = [0.0, 0.5 * params.travel, params.travel] if positions is None \
        else list(positions)
    worst = None
    for m in payloads:
        p = params.with_payload(m)
        for x in positions:
            rp = resonance_pair(p, x)
            if worst is None or rp.antiresonance_hz < worst.antiresonance_hz:
                worst = rp
    nominal = resonance_pair(params, 0.0).antiresonance_hz
    return BandwidthLimit(worst.antiresonance_hz, worst.payload, worst.car_position,
                          float(factor), worst.antiresonance_hz / factor, nominal)


# ------------------------------------------------------------- frequency responses
@dataclass
class FrequencyComparison:
    """Bode data of the transfer paths, paper model against coupled model.

    Attributes
    ----------
    frequency_hz : ndarray
        Frequency grid [Hz].
    responses : dict
        ``responses[path][model]`` is a :class:`control.FrequencyResponseData` (path keys of
        :data:`TRANSFER_PATHS`, model ``"paper"``/``"coupled"``).
    magnitude, phase_deg : dict
        ``[path][model]`` arrays: gain (in the path's unit) and phase [deg] (unwrapped).
    resonance : ResonancePair
        Anti-resonance/resonance of the coupled model.
    payload, car_position : float
        Operating point [kg], [m].
    """

    frequency_hz: np.ndarray
    responses: dict
    magnitude: dict
    phase_deg: dict
    resonance: ResonancePair
    payload: float
    car_position: float


def frequency_comparison(params: ElevatorParams | None = None, car_position: float = 0.0,
                         frequency_hz: ArrayLike | None = None) -> FrequencyComparison:
    """Frequency responses of :data:`TRANSFER_PATHS` for the paper and coupled models.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    car_position : float
        Car position [m], in [0, travel].
    frequency_hz : array_like, optional
        Frequency grid [Hz] (default 400 log-spaced points from 0.01 Hz to 100 Hz).

    Returns
    -------
    FrequencyComparison

    Examples
    --------
    >>> fc = frequency_comparison(frequency_hz=[1.0, 10.0])
    >>> fc.magnitude["Te_to_v_sheave"]["coupled"].shape
    (2,)
    """
    params = params or ElevatorParams()
    f = np.logspace(-2, 2, 400) if frequency_hz is None else np.asarray(frequency_hz, float)
    omega = 2 * np.pi * f
    systems = {"paper": paper_model(params, car_position),
               "coupled": coupled_model(params, car_position)}
    responses, mag, phase = {}, {}, {}
    for path, (i_in, out, _label, _unit) in TRANSFER_PATHS.items():
        responses[path], mag[path], phase[path] = {}, {}, {}
        for name, sys in systems.items():
            resp = control.frequency_response(sys[OUT_INDEX[out], i_in], omega)
            responses[path][name] = resp
            h = np.asarray(resp.complex).reshape(-1)
            mag[path][name] = np.abs(h)
            phase[path][name] = np.degrees(np.unwrap(np.angle(h)))
    return FrequencyComparison(f, responses, mag, phase, resonance_pair(params, car_position),
                               params.payload, float(car_position))


def pole_zero_data(params: ElevatorParams | None = None, payloads: ArrayLike | None = None,
                   car_position: float = 0.0, path: str = "Te_to_v_sheave",
                   model: str = "coupled") -> list[dict]:
    """Poles and zeros of a transfer path for several payloads.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    payloads : array_like, optional
        Payloads [kg] (default five from 0 to the rated load).
    car_position : float
        Car position [m].
    path : str
        Key of :data:`TRANSFER_PATHS`.
    model : {"coupled", "paper"}
        Which model.

    Returns
    -------
    list of dict
        ``{"payload": kg, "poles": ndarray, "zeros": ndarray}`` [1/s] per payload.

    Examples
    --------
    >>> d = pole_zero_data(payloads=[0.0])
    >>> len(d[0]["poles"])
    6
    """
    params = params or ElevatorParams()
    if path not in TRANSFER_PATHS:
        raise ValueError(f"path must be one of {list(TRANSFER_PATHS)}, got {path!r}")
    payloads = np.linspace(0.0, params.rated_load, 5) if payloads is None else payloads
    i_in, out = TRANSFER_PATHS[path][:2]
    rows = []
    for m in payloads:
        sys = linear_model(params.with_payload(float(m)), car_position, model)
        g = sys[OUT_INDEX[out], i_in]
        rows.append({"payload": float(m), "poles": np.asarray(g.poles()),
                     "zeros": np.asarray(g.zeros())})
    return rows


# ------------------------------------------------------------- rope-resonance map
@dataclass
class RopeResonanceMap:
    """Car-side and counterweight-side rope modes over the travel and payloads.

    Arrays have shape ``(len(payloads), len(positions))``. The ``car_*``/``cwt_*`` arrays
    follow the modes by *shape* (which rope stretch dominates); the ``lower_*``/``upper_*``
    arrays follow them by *frequency order*. The two views differ because the modes swap
    identity (veer) near mid-travel where both ropes have about the same stiffness-to-mass
    ratio: the car-side mode climbs from the bottom to the top while a ~4 Hz mode remains,
    carried by the counterweight rope in the upper half.

    Attributes
    ----------
    positions : ndarray
        Car positions above the bottom landing [m].
    payloads : ndarray
        Payloads [kg].
    car_frequency_hz, car_damping_ratio : ndarray
        Car-side rope mode: natural frequency [Hz], damping ratio [-].
    cwt_frequency_hz, cwt_damping_ratio : ndarray
        Counterweight-side rope mode: natural frequency [Hz], damping ratio [-].
    lower_frequency_hz, upper_frequency_hz : ndarray
        The lower and the upper rope mode [Hz].
    lower_car_share : ndarray
        Car-rope share of the strain energy of the lower rope mode [-] (1 = car rope only).
    model : str
        ``"coupled"`` or ``"paper"``.

    Examples
    --------
    >>> m = rope_resonance_map(positions=[0.0, 60.0], payloads=[0.0])
    >>> m.car_frequency_hz.shape
    (1, 2)
    >>> m.to_csv().splitlines()[0].split(",")[:4]
    ['payload_kg', 'position_m', 'car_frequency_hz', 'car_damping_ratio']
    """

    positions: np.ndarray
    payloads: np.ndarray
    car_frequency_hz: np.ndarray
    car_damping_ratio: np.ndarray
    cwt_frequency_hz: np.ndarray
    cwt_damping_ratio: np.ndarray
    lower_frequency_hz: np.ndarray
    upper_frequency_hz: np.ndarray
    lower_car_share: np.ndarray
    model: str = "coupled"

    columns = ("payload_kg", "position_m", "car_frequency_hz", "car_damping_ratio",
               "cwt_frequency_hz", "cwt_damping_ratio", "lower_frequency_hz",
               "upper_frequency_hz", "lower_car_share")
    """CSV / :meth:`rows` column names (units in the suffix)."""

    def rows(self) -> list[list[float]]:
        """One row per (payload, position), in :attr:`columns` order.

        Returns
        -------
        list of list of float
            P × X rows (payload-major).
        """
        arrays = [self.car_frequency_hz, self.car_damping_ratio, self.cwt_frequency_hz,
                  self.cwt_damping_ratio, self.lower_frequency_hz, self.upper_frequency_hz,
                  self.lower_car_share]
        out = []
        for i, m in enumerate(self.payloads):
            for j, x in enumerate(self.positions):
                out.append([float(m), float(x)] + [float(a[i, j]) for a in arrays])
        return out

    def car_mode_span_hz(self) -> np.ndarray:
        """Per payload: (min, max) car-side frequency over the travel [Hz], shape (P, 2).

        Returns
        -------
        numpy.ndarray
            Shape (P, 2), [Hz].
        """
        return np.stack([np.nanmin(self.car_frequency_hz, axis=1),
                         np.nanmax(self.car_frequency_hz, axis=1)], axis=1)

    def lower_mode_span_hz(self) -> np.ndarray:
        """Per payload: (min, max) of the lower rope mode over the travel [Hz], shape (P, 2).

        Returns
        -------
        numpy.ndarray
            Shape (P, 2), [Hz].
        """
        return np.stack([np.nanmin(self.lower_frequency_hz, axis=1),
                         np.nanmax(self.lower_frequency_hz, axis=1)], axis=1)

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text (header :attr:`columns`); also written atomically to ``path`` if given.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write the CSV to (nothing is written without it).

        Returns
        -------
        str
            The CSV text.
        """
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        w.writerows([[repr(v) for v in r] for r in self.rows()])
        text = buf.getvalue()
        if path is not None:
            atomic_write_text(path, text)
        return text


def rope_resonance_map(params: ElevatorParams | None = None,
                       positions: ArrayLike | None = None, payloads: ArrayLike | None = None,
                       model: str = "coupled") -> RopeResonanceMap:
    """Frequency and damping of both rope modes over the travel, for several payloads.

    Rope stiffness ``k_i = EA / L_i`` follows the car position, so the modes move as the car
    travels: the car-side mode rises towards the top as the car rope shortens, the
    counterweight-side mode falls. The paper's constant-coefficient model has one value.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    positions : array_like, optional
        Car positions [m] in [0, travel] (default 31 points over the travel).
    payloads : array_like, optional
        Payloads [kg] (default 0, 25, 50, 75 and 100 % of the rated load).
    model : {"coupled", "paper"}
        Which model's modes.

    Returns
    -------
    RopeResonanceMap

    Examples
    --------
    >>> m = rope_resonance_map(positions=[0.0], payloads=[0.0])
    >>> round(float(m.car_frequency_hz[0, 0]), 2)
    4.53
    """
    params = params or ElevatorParams()
    x = np.linspace(0.0, params.travel, 31) if positions is None \
        else np.atleast_1d(np.asarray(positions, float))
    m = params.rated_load * np.array([0.0, 0.25, 0.5, 0.75, 1.0]) if payloads is None \
        else np.atleast_1d(np.asarray(payloads, float))
    params.rope_lengths(x)                      # validates the positions [0, travel]
    shape = (m.size, x.size)
    cf, cz, wf, wz, lo, hi, share = (np.full(shape, np.nan) for _ in range(7))
    for i, mi in enumerate(m):
        p = params.with_payload(float(mi))
        for j, xj in enumerate(x):
            ropes = [md for md in modal_table(p, float(xj), model)
                     if md.name in (CAR_ROPE, COUNTERWEIGHT_ROPE)]
            for md in ropes:
                if md.name == CAR_ROPE and np.isnan(cf[i, j]):
                    cf[i, j], cz[i, j] = md.frequency_hz, md.damping_ratio
                elif md.name == COUNTERWEIGHT_ROPE and np.isnan(wf[i, j]):
                    wf[i, j], wz[i, j] = md.frequency_hz, md.damping_ratio
            if ropes:
                lo[i, j], share[i, j] = ropes[0].frequency_hz, ropes[0].car_rope_share
                hi[i, j] = ropes[-1].frequency_hz if len(ropes) > 1 else np.nan
    return RopeResonanceMap(x, m, cf, cz, wf, wz, lo, hi, share, model)
