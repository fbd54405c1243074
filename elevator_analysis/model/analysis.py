"""Linear analysis of the elevator models: modes, frequency responses, rope resonance.

Everything here works on the two :class:`control.StateSpace` models of
:mod:`elevator_analysis.model.plant` and uses python-control for the standard operations
(:func:`control.damp`, :func:`control.frequency_response`, ``poles()``/``zeros()``).

* :func:`modal_table` - a :class:`ModalTable` (a list) of one :class:`Mode` per eigenvalue or
  complex pair: natural frequency [Hz], damping ratio, eigenvalue, mode shape, and a name
  given by the *mode shape*:

  - ``"rigid body"``: eigenvalue ≈ 0, the whole rope system moving as one (position);
  - ``"friction"``: the slow real mode set by viscous friction, ``λ ≈ −H / J_total``;
  - ``"car-side rope"``: the car-side stretch ``δ2 = Rθ − x2`` holds most of the strain
    energy of the mode;
  - ``"counterweight-side rope"``: the counterweight-side stretch ``δ1 = Rθ − x1`` does.

* :func:`resonance_pair` - the rope anti-resonance/resonance pair of ``T_e → v_sheave`` of the
  coupled model (zeros/poles, :class:`ResonancePair`), and :func:`bandwidth_limit`, the
  speed-loop crossover it allows (:class:`BandwidthLimit`).
* :func:`frequency_comparison` - Bode data of the three transfer paths, paper against coupled
  (:class:`FrequencyComparison`).
* :func:`pole_zero_data` - poles and zeros of a transfer path over payloads
  (:class:`PoleZeroData`).
* :func:`rope_resonance_map` - the rope modes over the travel and payloads
  (:class:`RopeResonanceMap`), which the paper's constant-coefficient model leaves out.

Every result has a one-line ``repr``, ``.plot(ax=None)`` (the figure of
:mod:`elevator_analysis.plots` that the report draws), ``.to_pandas()`` and ``.to_csv()``.
Frequencies are in Hz; the roots of a transfer function (poles, zeros, eigenvalues) are in
1/s. Default scans of payload and car position follow the elevator given: 0 to its rated
load, 0 to its travel.

Examples
--------
>>> from elevator_analysis import ElevatorParams
>>> modes = modal_table(ElevatorParams(), car_position=0.0)
>>> round(find_mode(modes, CAR_ROPE).frequency_hz, 2)
4.53
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import control
import numpy as np
from numpy.typing import ArrayLike

from elevator_analysis._tabular import Tabular
from elevator_analysis.model._modal import (
    CAR_ROPE,
    COUNTERWEIGHT_ROPE,
    FRICTION,
    MODE_UNITS,
    MODELS,
    RIGID_BODY,
    ModalTable,
    Mode,
    find_mode,
    linear_model,
    modal_table,
)
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_model, paper_model

__all__ = [  # the modal core lives in ._modal and is re-exported here
    "Mode",
    "ModalTable",
    "MODE_UNITS",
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
    "PoleZeroData",
    "POLE_ZERO_UNITS",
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
class ResonancePair(Tabular):
    """The rope anti-resonance/resonance pair of ``T_e → v_sheave`` (coupled model).

    ``to_pandas()`` / ``to_csv()`` give one row (``payload``, ``car_position``,
    ``antiresonance_hz``, ``antiresonance_damping``, ``resonance_hz``, ``resonance_damping``;
    ``attrs`` hold ``zeros_hz`` and ``poles_hz``), so pairs at several operating points
    concatenate into one table. :meth:`plot` draws the rim-speed response around the pair.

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
        Payload [kg].
    car_position : float
        Car position above the bottom landing [m].
    params : ElevatorParams, optional
        The elevator (with ``payload``) the pair belongs to; :meth:`plot` needs it.

    Examples
    --------
    >>> resonance_pair()  # doctest: +NORMALIZE_WHITESPACE
    ResonancePair(anti-resonance 3.85 Hz (ζ 2.1 %), resonance 4.53 Hz (ζ 2.4 %); payload 0 kg, car
    at 0 m)
    """

    antiresonance_hz: float
    resonance_hz: float
    antiresonance_damping: float
    resonance_damping: float
    zeros_hz: tuple
    poles_hz: tuple
    payload: float
    car_position: float
    params: ElevatorParams | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        return (f"ResonancePair(anti-resonance {self.antiresonance_hz:.3g} Hz "
                f"(ζ {100 * self.antiresonance_damping:.2g} %), resonance "
                f"{self.resonance_hz:.3g} Hz (ζ {100 * self.resonance_damping:.2g} %); "
                f"payload {self.payload:g} kg, car at {self.car_position:g} m)")

    def to_dict(self) -> dict:
        """Plain dict of the fields (JSON-friendly; without ``params``).

        Returns
        -------
        dict
            Field name to value, tuples as lists.
        """
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()
                if k != "params"}

    def _table(self) -> tuple[dict, dict]:
        units = {"payload": "kg", "car_position": "m", "antiresonance_hz": "Hz",
                 "antiresonance_damping": "-", "resonance_hz": "Hz", "resonance_damping": "-"}
        return ({k: ([getattr(self, k)], u) for k, u in units.items()},
                {"zeros_hz": list(self.zeros_hz), "poles_hz": list(self.poles_hz)})

    def plot(self, ax=None):
        """The rim-speed response ``|T_e → v_sheave|`` around the pair, paper and coupled.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_resonance_pair` of the
            :func:`frequency_comparison` from a third of the anti-resonance to three times
            the resonance.

        Raises
        ------
        ValueError
            The pair was built without its elevator (``params`` is None).
        """
        from elevator_analysis.plots.model import plot_resonance_pair

        if self.params is None:
            raise ValueError("ResonancePair.plot needs the elevator: build the pair with "
                             "resonance_pair(params, car_position)")
        f = np.logspace(np.log10(self.antiresonance_hz / 3), np.log10(3 * self.resonance_hz),
                        400)
        return plot_resonance_pair(frequency_comparison(self.params, self.car_position, f),
                                   ax=ax)


def _span(values, unit: str, noun: str) -> str:
    """``"payload 0 kg"`` or ``"5 payloads 0-1600 kg"`` for a repr."""
    v = [float(x) for x in values]
    if len(v) == 1:
        return f"{noun} {v[0]:g} {unit}"
    return f"{len(v)} {noun}s {min(v):g}-{max(v):g} {unit}" if v else f"no {noun}s"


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
                         params.payload, float(car_position), params)


OUT_INDEX = {"v_sheave": 0, "v_car": 1, "a_car": 2, "F_car_rope": 3, "F_cwt_rope": 4,
             "x_car": 5}


@dataclass(frozen=True)
class BandwidthLimit(Tabular):
    """Speed-loop bandwidth allowed by the rope anti-resonance over an operating envelope.

    ``to_pandas()`` / ``to_csv()`` give one row per scanned (payload, car position):
    ``payload`` [kg], ``car_position`` [m], ``antiresonance_hz`` and ``bandwidth_hz``
    (``antiresonance_hz / factor``) [Hz]. :meth:`plot` draws the anti-resonance over the travel.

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
    payloads, positions : tuple of float
        The scanned payloads [kg] and car positions [m].
    antiresonance_grid_hz : tuple of tuple of float
        The anti-resonance at each scanned point [Hz], ``[payload][position]``.

    Examples
    --------
    >>> bandwidth_limit()  # doctest: +NORMALIZE_WHITESPACE
    BandwidthLimit(max bandwidth 0.796 Hz = anti-resonance 2.39 Hz / 3 at 1600 kg, car at 0 m;
    scanned 2 payloads × 3 positions)
    """

    antiresonance_hz: float
    payload: float
    car_position: float
    factor: float
    max_bandwidth_hz: float
    nominal_antiresonance_hz: float
    payloads: tuple = ()
    positions: tuple = ()
    antiresonance_grid_hz: tuple = ()

    def __repr__(self) -> str:
        return (f"BandwidthLimit(max bandwidth {self.max_bandwidth_hz:.3g} Hz = anti-resonance "
                f"{self.antiresonance_hz:.3g} Hz / {self.factor:g} at {self.payload:g} kg, car "
                f"at {self.car_position:g} m; scanned {len(self.payloads)} payloads × "
                f"{len(self.positions)} positions)")

    def to_dict(self) -> dict:
        """Plain dict of the scalar fields (the worst point and the limit).

        Returns
        -------
        dict
            ``antiresonance_hz``, ``payload``, ``car_position``, ``factor``,
            ``max_bandwidth_hz``, ``nominal_antiresonance_hz``.
        """
        return {k: v for k, v in self.__dict__.items()
                if k not in ("payloads", "positions", "antiresonance_grid_hz")}

    def _table(self) -> tuple[dict, dict]:
        pts = [(m, x, self.antiresonance_grid_hz[i][j]) for i, m in enumerate(self.payloads)
               for j, x in enumerate(self.positions)]
        return ({"payload": ([p[0] for p in pts], "kg"),
                 "car_position": ([p[1] for p in pts], "m"),
                 "antiresonance_hz": ([p[2] for p in pts], "Hz"),
                 "bandwidth_hz": ([p[2] / self.factor for p in pts], "Hz")},
                self.to_dict())

    def plot(self, ax=None):
        """The anti-resonance over the scanned car positions, one line per payload.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_bandwidth_limit` of this limit.
        """
        from elevator_analysis.plots.model import plot_bandwidth_limit

        return plot_bandwidth_limit(self, ax=ax)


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
    worst, grid = None, []
    for m in payloads:
        p = params.with_payload(m)
        grid.append([])
        for x in positions:
            rp = resonance_pair(p, x)
            grid[-1].append(rp.antiresonance_hz)
            if worst is None or rp.antiresonance_hz < worst.antiresonance_hz:
                worst = rp
    nominal = resonance_pair(params, 0.0).antiresonance_hz
    return BandwidthLimit(worst.antiresonance_hz, worst.payload, worst.car_position,
                          float(factor), worst.antiresonance_hz / factor, nominal,
                          tuple(float(m) for m in payloads), tuple(float(x) for x in positions),
                          tuple(tuple(row) for row in grid))


# ------------------------------------------------------------- frequency responses
@dataclass
class FrequencyComparison(Tabular):
    """Bode data of the transfer paths, paper model against coupled model.

    ``to_pandas()`` / ``to_csv()`` give one row per frequency: ``frequency_hz`` and, for
    each path and model, ``<path>_<model>_magnitude`` (in the path's unit) and
    ``<path>_<model>_phase_deg`` [deg]; ``attrs`` hold the operating point and the pair.

    Attributes
    ----------
    frequency_hz : ndarray
        Frequency grid [Hz].
    responses : dict
        ``responses[path][model]`` is a :class:`control.FrequencyResponseData` (path keys of
        :data:`TRANSFER_PATHS`, model ``"paper"``/``"coupled"``; python-control's objects,
        whose own ``omega`` grid is the angular frequency ``2π f``).
    magnitude, phase_deg : dict
        ``[path][model]`` arrays: gain (in the path's unit) and phase [deg] (unwrapped).
    resonance : ResonancePair
        Anti-resonance/resonance of the coupled model.
    payload, car_position : float
        Operating point [kg], [m].
    paths : dict
        ``{path: (label, unit)}`` of the paths, for figures and tables.

    Examples
    --------
    >>> frequency_comparison(frequency_hz=[1.0, 10.0])  # doctest: +NORMALIZE_WHITESPACE
    FrequencyComparison(3 paths, paper vs coupled, 2 frequencies 1-10 Hz; payload 0 kg, car at 0 m;
    anti-resonance 3.85 Hz, resonance 4.53 Hz)
    """

    frequency_hz: np.ndarray
    responses: dict
    magnitude: dict
    phase_deg: dict
    resonance: ResonancePair
    payload: float
    car_position: float
    paths: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        f = self.frequency_hz
        return (f"FrequencyComparison({len(self.magnitude)} paths, paper vs coupled, {f.size} "
                f"frequencies {f.min():.3g}-{f.max():.3g} Hz; payload {self.payload:g} kg, "
                f"car at {self.car_position:g} m; anti-resonance "
                f"{self.resonance.antiresonance_hz:.3g} Hz, resonance "
                f"{self.resonance.resonance_hz:.3g} Hz)")

    def _table(self) -> tuple[dict, dict]:
        cols = {"frequency_hz": (self.frequency_hz, "Hz")}
        for path, by_model in self.magnitude.items():
            unit = self.paths.get(path, ("", ""))[1]
            for model in by_model:
                cols[f"{path}_{model}_magnitude"] = (by_model[model], unit)
                cols[f"{path}_{model}_phase_deg"] = (self.phase_deg[path][model], "deg")
        return ({k: ([float(x) for x in v], u) for k, (v, u) in cols.items()},
                {"payload": self.payload, "car_position": self.car_position,
                 "antiresonance_hz": self.resonance.antiresonance_hz,
                 "resonance_hz": self.resonance.resonance_hz})

    def plot(self, ax=None):
        """Bode plots of the paths, paper model against coupled model (2 × 3 panels).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Six Axes of one figure (e.g. ``fig.subplots(2, 3)``) to draw into; a new figure
            by default.

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_bode_comparison` of these responses.
        """
        from elevator_analysis.plots.model import plot_bode_comparison

        return plot_bode_comparison(self, ax=ax)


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
    >>> list(fc.to_pandas().columns[:3])
    ['frequency_hz', 'Te_to_v_sheave_paper_magnitude', 'Te_to_v_sheave_paper_phase_deg']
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
                               params.payload, float(car_position),
                               {k: (v[2], v[3]) for k, v in TRANSFER_PATHS.items()})


POLE_ZERO_UNITS = {"payload": "kg", "kind": "", "real": "1/s", "imag": "1/s",
                   "frequency_hz": "Hz", "damping_ratio": "-"}
"""Columns of :meth:`PoleZeroData.to_pandas` / ``to_csv`` and their units: one row per root
``s`` (``kind`` ``"pole"`` or ``"zero"``), its natural frequency ``|s| / 2π`` and damping
ratio ``−Re s / |s|`` (NaN at ``s = 0``)."""


@dataclass(frozen=True, eq=False)
class PoleZeroData(Tabular, Sequence):
    """Poles and zeros of one transfer path at several payloads (:func:`pole_zero_data`).

    A sequence of one ``{"payload": kg, "poles": ndarray, "zeros": ndarray}`` dict per
    payload (``data[0]["poles"]``, ``for row in data``); the roots are in 1/s.
    ``to_pandas()`` / ``to_csv()`` give one row per root (:data:`POLE_ZERO_UNITS`);
    :meth:`plot` draws the pole-zero map.

    Attributes
    ----------
    payloads : tuple of float
        Payloads [kg].
    poles, zeros : tuple of ndarray
        Poles and zeros [1/s] (complex) at each payload.
    path : str
        Key of :data:`TRANSFER_PATHS`.
    model : str
        ``"coupled"`` or ``"paper"``.
    car_position : float
        Car position [m].
    label : str
        The path's description, e.g. ``"T_e → rim speed v_sheave"``.

    Examples
    --------
    >>> d = pole_zero_data(payloads=[0.0, 1600.0])
    >>> d  # doctest: +NORMALIZE_WHITESPACE
    PoleZeroData(Te_to_v_sheave, coupled model, 2 payloads 0-1600 kg, car at 0 m; 6 poles, 5 zeros
    each)
    >>> len(d), d[1]["payload"], len(d.to_pandas())
    (2, 1600.0, 22)
    """

    payloads: tuple
    poles: tuple
    zeros: tuple
    path: str = "Te_to_v_sheave"
    model: str = "coupled"
    car_position: float = 0.0
    label: str = ""

    def __len__(self) -> int:
        return len(self.payloads)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(len(self))[i]]
        k = range(len(self))[i]                 # IndexError out of range, as a list
        return {"payload": self.payloads[k], "poles": self.poles[k], "zeros": self.zeros[k]}

    def __repr__(self) -> str:
        counts = (f"; {len(self.poles[0])} poles, {len(self.zeros[0])} zeros each"
                  if self.payloads else "")
        return (f"PoleZeroData({self.path}, {self.model} model, "
                f"{_span(self.payloads, 'kg', 'payload')}, car at {self.car_position:g} m"
                f"{counts})")

    def _table(self) -> tuple[dict, dict]:
        rows = []
        for m, poles, zeros in zip(self.payloads, self.poles, self.zeros, strict=True):
            for kind, roots in (("pole", poles), ("zero", zeros)):
                for r in roots:
                    mag = abs(r)
                    rows.append((m, kind, float(r.real), float(r.imag), mag / (2 * np.pi),
                                 float(-r.real / mag) if mag > 0 else float("nan")))
        cols = {c: ([r[i] for r in rows], u) for i, (c, u) in enumerate(POLE_ZERO_UNITS.items())}
        return cols, {"path": self.path, "model": self.model,
                      "car_position": self.car_position}

    def plot(self, ax=None):
        """The pole-zero map: the whole map and a zoom on the rope modes (two panels).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Two Axes of one figure to draw into; a new figure by default.

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_pole_zero_map` of this data.
        """
        from elevator_analysis.plots.model import plot_pole_zero_map

        return plot_pole_zero_map(self, ax=ax)


def pole_zero_data(params: ElevatorParams | None = None, payloads: ArrayLike | None = None,
                   car_position: float = 0.0, path: str = "Te_to_v_sheave",
                   model: str = "coupled") -> PoleZeroData:
    """Poles and zeros of a transfer path for several payloads.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default).
    payloads : array_like, optional
        Payloads [kg] (default five from 0 to the elevator's rated load).
    car_position : float
        Car position [m].
    path : str
        Key of :data:`TRANSFER_PATHS`.
    model : {"coupled", "paper"}
        Which model.

    Returns
    -------
    PoleZeroData
        A sequence of ``{"payload": kg, "poles": ndarray, "zeros": ndarray}`` [1/s] per
        payload, with ``plot()``, ``to_pandas()`` and ``to_csv()``.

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
    masses, poles, zeros = [], [], []
    for m in np.atleast_1d(np.asarray(payloads, float)):
        sys = linear_model(params.with_payload(float(m)), car_position, model)
        g = sys[OUT_INDEX[out], i_in]
        masses.append(float(m))
        poles.append(np.asarray(g.poles()))
        zeros.append(np.asarray(g.zeros()))
    return PoleZeroData(tuple(masses), tuple(poles), tuple(zeros), path, model,
                        float(car_position), TRANSFER_PATHS[path][2])


# ------------------------------------------------------------- rope-resonance map
@dataclass
class RopeResonanceMap(Tabular):
    """Car-side and counterweight-side rope modes over the travel and payloads.

    Arrays have shape ``(len(payloads), len(positions))``. The ``car_*``/``cwt_*`` arrays
    follow the modes by *shape* (which rope stretch dominates); the ``lower_*``/``upper_*``
    arrays follow them by *frequency order*. The two views differ because the modes swap
    identity (veer) near mid-travel where both ropes have about the same stiffness-to-mass
    ratio: the car-side mode climbs from the bottom to the top while a ~4 Hz mode remains,
    carried by the counterweight rope in the upper half.

    ``to_pandas()`` / ``to_csv()`` give one row per (payload, position), columns
    :attr:`columns` (units in the suffix and in ``attrs["units"]``); :meth:`plot` draws the
    map.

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
    >>> m  # doctest: +NORMALIZE_WHITESPACE
    RopeResonanceMap(coupled model, payload 0 kg × 2 positions 0-60 m; car-side mode 4.53-27.3 Hz,
    lower rope mode 4.27-4.53 Hz)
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

    def __repr__(self) -> str:
        car, low = self.car_frequency_hz, self.lower_frequency_hz
        spans = ""
        if np.isfinite(car).any() and np.isfinite(low).any():
            spans = (f"; car-side mode {np.nanmin(car):.3g}-{np.nanmax(car):.3g} Hz, lower "
                     f"rope mode {np.nanmin(low):.3g}-{np.nanmax(low):.3g} Hz")
        return (f"RopeResonanceMap({self.model} model, {_span(self.payloads, 'kg', 'payload')}"
                f" × {_span(self.positions, 'm', 'position')}{spans})")

    def _table(self) -> tuple[dict, dict]:
        rows = self.rows()
        units = {c: ("kg" if c.endswith("_kg") else "m" if c.endswith("_m") else
                     "Hz" if c.endswith("_hz") else "-") for c in self.columns}
        return ({c: ([r[i] for r in rows], units[c]) for i, c in enumerate(self.columns)},
                {"model": self.model})

    def plot(self, ax=None):
        """The map: frequencies, car-rope share of the lower mode, damping (three panels).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Three Axes of one figure to draw into; a new figure by default.

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_rope_resonance_map` of this map.
        """
        from elevator_analysis.plots.model import plot_rope_resonance_map

        return plot_rope_resonance_map(self, ax=ax)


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
        Car positions [m] in [0, travel] (default 31 points over the elevator's travel).
    payloads : array_like, optional
        Payloads [kg] (default 0, 25, 50, 75 and 100 % of the elevator's rated load).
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
