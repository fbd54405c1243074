"""Modal core of :mod:`elevator_analysis.model.analysis`: :class:`Mode`, :class:`ModalTable`
and :func:`modal_table`.

Modes are named by their *shape* (which rope stretch carries the strain energy), not by
frequency order. Import the public names from :mod:`elevator_analysis.model.analysis`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from elevator_analysis._tabular import Tabular
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_model, paper_model

__all__ = ["Mode", "ModalTable", "MODE_UNITS", "CAR_ROPE", "COUNTERWEIGHT_ROPE", "RIGID_BODY",
           "FRICTION", "MODELS", "linear_model", "modal_table", "find_mode"]

CAR_ROPE = "car-side rope"
COUNTERWEIGHT_ROPE = "counterweight-side rope"
RIGID_BODY = "rigid body"
FRICTION = "friction"
MODELS = ("coupled", "paper")

# Share of the mode's energy in the rope strain below which a real mode counts as the
# friction mode: the slow mode stretches the ropes only by the inertial forces of its tiny
# acceleration (strain/kinetic ~ m λ² / k ~ 1e-6 here), an overdamped rope mode is O(1).
_STRAIN_SHARE_FRICTION = 0.1
# |λ| below this fraction of the largest |λ| counts as the rigid-body eigenvalue 0.
_RIGID_TOL = 1e-8


@dataclass(frozen=True)
class Mode:
    """One mode of an elevator model.

    Attributes
    ----------
    name : str
        :data:`CAR_ROPE`, :data:`COUNTERWEIGHT_ROPE`, :data:`RIGID_BODY` or :data:`FRICTION`.
    frequency_hz : float
        Undamped natural frequency ``|λ| / 2π`` [Hz] (0 for the rigid-body mode).
    damping_ratio : float
        ``−Re λ / |λ|`` [-] (as :func:`control.damp`); 1 for a stable real mode, NaN for the
        rigid-body mode where it is undefined.
    eigenvalue : complex
        The eigenvalue [1/s] (the one with ``Im λ ≥ 0`` of a complex pair).
    shape : tuple of complex
        Mode shape in rope coordinates ``(x1, x2, Rθ)`` [m]: counterweight, car and sheave-rim
        displacement, scaled so that the largest entry is 1.
    car_rope_share : float
        Share of the rope strain energy in the car-side rope,
        ``k2|δ2|² / (k1|δ1|² + k2|δ2|²)`` [-]; NaN for the rigid-body mode (no stretch).
    strain_share : float
        Share of strain energy in the mode's peak energy, ``V / (V + T)`` [-] (about 0.5 for
        a lightly damped rope mode, near 0 for the rigid-body and friction modes).

    Examples
    --------
    >>> m = modal_table()[0]
    >>> sorted(m.to_dict())[:3]
    ['car_rope_share', 'damped_frequency_hz', 'damping_ratio']
    """

    name: str
    frequency_hz: float
    damping_ratio: float
    eigenvalue: complex
    shape: tuple
    car_rope_share: float = float("nan")
    strain_share: float = float("nan")

    @property
    def damped_frequency_hz(self) -> float:
        """Damped frequency ``|Im λ| / 2π`` [Hz]."""
        return abs(self.eigenvalue.imag) / (2 * np.pi)

    def to_dict(self) -> dict:
        """JSON-friendly dict: name, frequency_hz, damping_ratio, eigenvalue_real/imag, shape
        (real parts of ``(x1, x2, Rθ)``, labelled), shares.

        Returns
        -------
        dict
            JSON-serialisable values, keyed as above.
        """
        x1, x2, rt = (complex(s) for s in self.shape)
        return {
            "name": self.name,
            "frequency_hz": float(self.frequency_hz),
            "damping_ratio": float(self.damping_ratio),
            "damped_frequency_hz": float(self.damped_frequency_hz),
            "eigenvalue_real": float(self.eigenvalue.real),
            "eigenvalue_imag": float(self.eigenvalue.imag),
            "shape": {"x_cwt": x1.real, "x_car": x2.real, "R_theta": rt.real},
            "car_rope_share": float(self.car_rope_share),
            "strain_share": float(self.strain_share),
        }


MODE_UNITS = {"name": "", "frequency_hz": "Hz", "damping_ratio": "-",
              "damped_frequency_hz": "Hz", "eigenvalue_real": "1/s", "eigenvalue_imag": "1/s",
              "shape_x_cwt": "-", "shape_x_car": "-", "shape_R_theta": "-",
              "car_rope_share": "-", "strain_share": "-"}
"""Columns of :meth:`ModalTable.to_pandas` / :meth:`ModalTable.to_csv` and their units (the
shape is the real part of ``(x1, x2, Rθ)`` scaled so that its largest entry is 1)."""


class ModalTable(Tabular, list):
    """The modes of one operating point: a list of :class:`Mode` that knows where it was taken.

    It is a plain ``list`` (index, iterate, :func:`find_mode`) with a one-line ``repr``,
    :meth:`plot`, and ``to_pandas()`` / ``to_csv()`` of one row per mode (columns
    :data:`MODE_UNITS`; ``attrs`` hold ``model``, ``payload`` [kg] and ``car_position`` [m]).

    Parameters
    ----------
    modes : iterable of Mode
        The modes, in the order of :func:`modal_table`.
    model : str
        ``"coupled"`` or ``"paper"``.
    payload : float
        Load in the car [kg].
    car_position : float
        Car position above the bottom landing [m].

    Examples
    --------
    >>> table = modal_table()
    >>> table  # doctest: +NORMALIZE_WHITESPACE
    ModalTable(coupled model, payload 0 kg, car at 0 m: rigid body 0 Hz, friction 0.00594 Hz,
    car-side rope 4.53 Hz, counterweight-side rope 25.7 Hz)
    >>> table[2].name, list(table.to_pandas()["frequency_hz"].round(2))[2]
    ('car-side rope', 4.53)
    """

    def __init__(self, modes=(), *, model: str = "coupled", payload: float = 0.0,
                 car_position: float = 0.0):
        super().__init__(modes)
        self.model = model
        self.payload = float(payload)
        self.car_position = float(car_position)

    def __repr__(self) -> str:
        modes = ", ".join(f"{m.name} {m.frequency_hz:.3g} Hz" for m in self)
        return (f"ModalTable({self.model} model, payload {self.payload:g} kg, car at "
                f"{self.car_position:g} m: {modes})")

    def _table(self) -> tuple[dict, dict]:
        rows = []
        for m in self:
            d = m.to_dict()
            shape = d.pop("shape")
            d.update({"shape_x_cwt": shape["x_cwt"], "shape_x_car": shape["x_car"],
                      "shape_R_theta": shape["R_theta"]})
            rows.append(d)
        return ({c: ([r[c] for r in rows], u) for c, u in MODE_UNITS.items()},
                {"model": self.model, "payload": self.payload, "car_position": self.car_position})

    def plot(self, ax=None):
        """The mode shapes: how far counterweight, car and sheave rim move in each mode.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_mode_shapes` of this table.
        """
        from elevator_analysis.plots.model import plot_mode_shapes

        return plot_mode_shapes(self, ax=ax)


def linear_model(params: ElevatorParams | None = None, car_position: float = 0.0,
                 kind: str = "coupled") -> control.StateSpace:
    """The ``"coupled"`` or ``"paper"`` model at a car position [m] (see :mod:`.plant`).

    Examples
    --------
    >>> linear_model(kind="paper").name
    'paper_model'
    """
    if kind not in MODELS:
        raise ValueError(f"model must be one of {list(MODELS)}, got {kind!r}")
    params = params or ElevatorParams()
    return coupled_model(params, car_position) if kind == "coupled" else \
        paper_model(params, car_position)


def _classify(lam: complex, vec: np.ndarray, params: ElevatorParams, k1: float, k2: float,
              scale: float, car_position: float = 0.0) -> tuple[str, tuple, float, float]:
    """Name a mode from its eigenvector ``vec`` (6 states)."""
    R = params.sheave_radius
    q = np.array([vec[0], vec[2], R * vec[4]])            # x1, x2, Rθ  [m]
    d1, d2 = q[2] - q[0], q[2] - q[1]
    e1, e2 = k1 * abs(d1) ** 2, k2 * abs(d2) ** 2          # 2 × strain energy
    strain = e1 + e2
    m_w, m_car, J = params.lumped_masses(car_position)     # rope masses lumped
    masses = np.array([m_w, m_car, J / R ** 2])
    kinetic = abs(lam) ** 2 * float(np.sum(masses * np.abs(q) ** 2))
    total = strain + kinetic
    strain_share = strain / total if total > 0 else 0.0
    car_share = e2 / strain if strain > 0 else float("nan")
    big = q[np.argmax(np.abs(q))]
    shape = tuple(complex(z) for z in (q / big if big != 0 else q))
    if abs(lam) <= _RIGID_TOL * scale:
        name, car_share = RIGID_BODY, float("nan")   # no stretch: the share is round-off
    elif (abs(lam.imag) == 0.0 and strain_share < _STRAIN_SHARE_FRICTION
          and abs(lam) ** 2 < min(k1 / masses[0], k2 / masses[1])):
        # slow and hardly stretching; a fast real mode of very damped ropes (dashpot-
        # dominated, also low strain share) sits above the rope frequencies instead
        name = FRICTION
    else:
        name = CAR_ROPE if e2 >= e1 else COUNTERWEIGHT_ROPE
    return name, shape, car_share, strain_share


def modal_table(params: ElevatorParams | None = None, car_position: float = 0.0,
                model: str = "coupled") -> ModalTable:
    """Modes of the elevator at one car position, named by their mode shape.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default); the payload is ``params.payload``.
    car_position : float
        Car position above the bottom landing [m], in [0, travel]; sets the rope lengths.
    model : {"coupled", "paper"}
        The physical linearised plant or the paper's model (sheave uncoupled from the ropes,
        so its rope modes are those of a held sheave).

    Returns
    -------
    ModalTable
        A list of :class:`Mode`: one record per real eigenvalue or complex pair, sorted by
        frequency (the rigid-body mode first). The names come from the eigenvectors, not
        from the order: at the top of
        the travel the short car rope makes the car-side mode the higher one.

    Examples
    --------
    >>> modes = modal_table(ElevatorParams(), 0.0, model="coupled")
    >>> [m.name for m in modes]
    ['rigid body', 'friction', 'car-side rope', 'counterweight-side rope']
    """
    if params is None:
        params = ElevatorParams()
    elif not isinstance(params, ElevatorParams):
        raise TypeError(f"params must be an ElevatorParams or None, got "
                        f"{type(params).__name__}")
    sys = linear_model(params, car_position, model)
    with np.errstate(invalid="ignore", divide="ignore"):   # ζ = 0/0 at the rigid-body pole
        wn, zeta, poles = control.damp(sys, doprint=False)
    lam_all, vecs = np.linalg.eig(sys.A)
    k1, k2 = params.rope_stiffness(car_position)
    scale = float(np.max(np.abs(lam_all))) or 1.0
    modes = []
    for w, z, p in zip(wn, zeta, poles, strict=True):
        if p.imag < 0:
            continue                                       # one record per complex pair
        j = int(np.argmin(np.abs(lam_all - p)))
        name, shape, car_share, strain_share = _classify(complex(p), vecs[:, j], params,
                                                         k1, k2, scale, car_position)
        if name == RIGID_BODY:
            w, z = 0.0, float("nan")
        modes.append(Mode(name, float(w) / (2 * np.pi), float(z), complex(p), shape,
                          float(car_share), float(strain_share)))
    # Only the eigenvalue nearest 0 is the rigid-body mode; with H → 0 the friction mode also
    # tends to 0 (a Jordan pair at H = 0) and keeps its own name.
    rigid = [m for m in modes if m.name == RIGID_BODY]
    for extra in sorted(rigid, key=lambda m: abs(m.eigenvalue))[1:]:
        i = modes.index(extra)
        modes[i] = Mode(FRICTION, abs(extra.eigenvalue) / (2 * np.pi), 1.0, extra.eigenvalue,
                        extra.shape, extra.car_rope_share, extra.strain_share)
    modes.sort(key=lambda m: (m.name != RIGID_BODY, m.frequency_hz))
    return ModalTable(modes, model=model, payload=params.payload,
                      car_position=float(car_position))


def find_mode(modes: list[Mode], name: str) -> Mode:
    """The lowest-frequency mode called ``name`` in a :func:`modal_table` result.

    Parameters
    ----------
    modes : list of Mode
        A :func:`modal_table` result.
    name : str
        The mode's name, e.g. ``RIGID_BODY``.

    Returns
    -------
    Mode
        The lowest-frequency mode of that name.

    Raises
    ------
    ValueError
        If no mode has that name.

    Examples
    --------
    >>> find_mode(modal_table(), RIGID_BODY).frequency_hz
    0.0
    """
    for m in modes:
        if m.name == name:
            return m
    raise ValueError(f"no mode named {name!r}; modes are {[m.name for m in modes]}")
