"""Physical parameters of a rope-elastic traction elevator.

:class:`ElevatorParams` holds the nominal elevator (docs: theory/model, The nominal elevator):
a 1600 kg, 2.5 m/s gearless traction elevator with 1:1 roping. It is frozen and validated on
construction; derived variants come from methods (:meth:`ElevatorParams.with_payload`,
:meth:`ElevatorParams.with_passengers`) or :func:`dataclasses.replace`.

Rope stiffness and damping are *derived*, never stored: at car position ``x`` [m] above the
bottom landing the car-side rope is ``L2 = L2_start - x`` long and the counterweight-side rope
``L1 = L1_start + x``; stiffness is ``k_i = EA / L_i`` and Kelvin–Voigt damping is
``c_i = tau_r k_i``.

Paper symbols (Sun et al., Actuators 2024, 13, 438): the paper writes rope stiffness as
``c_i`` and damping as ``d_i``; this toolkit writes ``k_i`` (stiffness, N/m) and ``c_i``
(damping, N·s/m) in its documentation and self-explaining names in its code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

import numpy as np

from elevator_analysis.errors import check_range

__all__ = ["ElevatorParams", "GRAVITY", "PASSENGER_MASS"]

GRAVITY = 9.81
"""Standard gravity g [m/s²] used throughout (docs: theory/model, The plant)."""

PASSENGER_MASS = 65.0
"""Mass of one passenger [kg] used by the paper's cases."""


def _field(default: float, unit: str, low, high, doc: str, *, low_inclusive=False,
           high_inclusive=True):
    return dataclasses.field(
        default=default,
        metadata={
            "unit": unit,
            "low": low,
            "high": high,
            "low_inclusive": low_inclusive,
            "high_inclusive": high_inclusive,
            "doc": doc,
        },
    )


@dataclass(frozen=True)
class ElevatorParams:
    """Parameters of a 1:1 roped traction elevator (defaults: the nominal elevator).

    Its values are listed in the theory notes (docs: theory/model, The nominal elevator).

    Attributes
    ----------
    car_mass : float
        Empty car and sling mass ``m_c`` [kg], in (0, 20000].
    rated_load : float
        Rated load ``Q`` [kg], in (0, 20000].
    counterweight_mass : float
        Counterweight mass ``m_w`` [kg]. Valid when the balance ratio
        ``(m_w - m_c) / Q`` lies in [0.2, 0.8] (a sane counterweight balances the car plus
        20–80 % of the rated load; the nominal value 0.5 gives 1800 kg).
    payload : float
        Load in the car [kg], in [0, 1.25 Q] (125 % is the overload test of EN 81-20).
    sheave_radius : float
        Traction sheave radius ``R`` [m], in (0, 5].
    sheave_inertia : float
        Sheave and rotor moment of inertia ``J`` [kg·m²], in (0, 1e4].
    viscous_friction : float
        Viscous friction coefficient ``H`` [N·m·s/rad], in [0, 1e4].
    coulomb_friction : float
        Coulomb friction torque ``T_c`` [N·m], in [0, 1e4].
    friction_smoothing_speed : float
        Sheave speed [rad/s] over which Coulomb friction is smoothed near zero,
        ``T_f = T_c tanh(θ̇ / ω_s)``, in (0, 10].
    rope_axial_stiffness : float
        Axial stiffness of all ropes together ``EA`` [N], in (0, 1e10].
    rope_retardation_time : float
        Kelvin–Voigt retardation time ``τ_r`` [s], damping ``c_i = τ_r k_i``, in [0, 1].
    car_rope_length_start : float
        Car-side rope length ``L2_start`` with the car at the bottom landing [m], in (0, 1000].
    counterweight_rope_length_start : float
        Counterweight-side rope length ``L1_start`` with the car at the bottom landing [m],
        in (0, 1000].
    travel : float
        Travel height of the car [m], in (0, L2_start) so that the car rope keeps a length.
    torque_limit : float
        Drive torque limit ``|T_e| ≤ T_max`` [N·m], in (0, 1e6].
    rope_linear_mass : float
        Mass per metre of **all hoist ropes together** [kg/m] (e.g. 6 ropes × 0.35 kg/m =
        2.1 kg/m), in [0, 100]; 0 (the paper's massless ropes) by default.
    compensation_linear_mass : float
        Mass per metre of the compensation chain or ropes [kg/m], in [0, 100]; 0 (none) by
        default. It hangs from the car bottom to the pit and up to the counterweight.

    Notes
    -----
    **Rope mass (1:1 roping).** With the car ``x`` above the bottom landing the car-side hoist
    rope hangs ``L2 = L2_start − x``, the counterweight side ``L1 = L1_start + x``. The
    compensation chain's car-side leg is as long as the counterweight-side hoist rope and its
    counterweight leg as the car-side rope (``L1`` and ``L2``; the pit loop and equal offsets
    of both legs cancel in the torque). Weights on the car side resist hoisting, so the
    gravity torque on the sheave is
    ``T_g(x) = R g [(m_car + μ L2 + μ_c L1) − (m_w + μ L1 + μ_c L2)]
    = (m_car − m_w) g R + (μ − μ_c) g R (L2_start − L1_start − 2x)``
    (:meth:`gravity_torque_at`): affine in ``x``, and independent of ``x`` when the chain
    compensates fully (``μ_c = μ``). For the dynamics (:meth:`lumped_masses`) each hoist-rope
    span puts one third of its mass at its moving end (car or counterweight, Rayleigh's
    share for a uniform spring) and two thirds at the sheave rim; each chain leg moves with
    the mass it hangs from.

    Examples
    --------
    >>> p = ElevatorParams()
    >>> p.car_total_mass
    1000.0
    >>> round(p.with_passengers(5).car_total_mass, 1)
    1325.0
    >>> k_cwt, k_car = p.rope_stiffness(0.0)
    >>> round(k_car)
    584615
    """

    car_mass: float = _field(1000.0, "kg", 0.0, 20000.0, "empty car and sling m_c")
    rated_load: float = _field(1600.0, "kg", 0.0, 20000.0, "rated load Q")
    counterweight_mass: float = _field(1800.0, "kg", 0.0, 40000.0, "counterweight m_w")
    payload: float = _field(0.0, "kg", 0.0, None, "load in the car", low_inclusive=True)
    sheave_radius: float = _field(0.26, "m", 0.0, 5.0, "sheave radius R")
    sheave_inertia: float = _field(25.0, "kg·m²", 0.0, 1e4, "sheave and rotor inertia J")
    viscous_friction: float = _field(8.0, "N·m·s/rad", 0.0, 1e4, "viscous friction H",
                                     low_inclusive=True)
    coulomb_friction: float = _field(40.0, "N·m", 0.0, 1e4, "Coulomb friction T_c",
                                     low_inclusive=True)
    friction_smoothing_speed: float = _field(0.05, "rad/s", 0.0, 10.0,
                                             "Coulomb smoothing speed")
    rope_axial_stiffness: float = _field(3.8e7, "N", 0.0, 1e10, "rope axial stiffness EA")
    rope_retardation_time: float = _field(1.7e-3, "s", 0.0, 1.0, "rope retardation time tau_r",
                                          low_inclusive=True)
    car_rope_length_start: float = _field(65.0, "m", 0.0, 1000.0, "car rope length L2_start")
    counterweight_rope_length_start: float = _field(5.0, "m", 0.0, 1000.0,
                                                    "counterweight rope length L1_start")
    travel: float = _field(60.0, "m", 0.0, None, "travel height")
    torque_limit: float = _field(8000.0, "N·m", 0.0, 1e6, "drive torque limit T_max")
    rope_linear_mass: float = _field(0.0, "kg/m", 0.0, 100.0, "hoist ropes' mass per metre mu",
                                     low_inclusive=True)
    compensation_linear_mass: float = _field(0.0, "kg/m", 0.0, 100.0,
                                             "compensation chain's mass per metre mu_c",
                                             low_inclusive=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            md = f.metadata
            value = check_range(f.name, getattr(self, f.name), md["unit"], md["low"],
                                md["high"], low_inclusive=md["low_inclusive"],
                                high_inclusive=md["high_inclusive"])
            object.__setattr__(self, f.name, value)
        check_range("payload", self.payload, "kg", 0.0, 1.25 * self.rated_load,
                    low_inclusive=True)
        check_range("travel", self.travel, "m", 0.0, self.car_rope_length_start,
                    high_inclusive=False)
        lo = self.car_mass + 0.2 * self.rated_load
        hi = self.car_mass + 0.8 * self.rated_load
        check_range("counterweight_mass", self.counterweight_mass,
                    "kg (balance ratio 0.2-0.8 of the rated load)", lo, hi,
                    low_inclusive=True)

    # ----------------------------------------------------------------- variants
    def with_payload(self, kg: float) -> ElevatorParams:
        """Return a copy with ``payload = kg`` [kg] (validated).

        Parameters
        ----------
        kg : float
            The payload [kg], in [0, 1.25 × rated_load].

        Returns
        -------
        ElevatorParams
            The copy.

        Examples
        --------
        >>> ElevatorParams().with_payload(325).payload
        325.0
        """
        return dataclasses.replace(self, payload=kg)

    def with_passengers(self, n: int, kg_each: float = PASSENGER_MASS) -> ElevatorParams:
        """Return a copy carrying ``n`` passengers of ``kg_each`` [kg] each.

        Parameters
        ----------
        n : int
            Number of passengers, >= 0.
        kg_each : float
            Mass of one passenger [kg] (``PASSENGER_MASS``, 65 kg, by default).

        Returns
        -------
        ElevatorParams
            The copy (validated: the payload must stay within 1.25 × the rated load).

        Examples
        --------
        >>> ElevatorParams().with_passengers(20).payload
        1300.0
        """
        try:
            whole = float(n) == int(n)
        except (TypeError, ValueError, OverflowError):
            whole = False
        if not whole or n < 0:
            raise ValueError(f"n (passengers) must be a whole number >= 0, got {n!r}")
        check_range("kg_each", kg_each, "kg", 0.0, 500.0)
        return self.with_payload(int(n) * float(kg_each))

    # -------------------------------------------------------------- derived
    @property
    def car_total_mass(self) -> float:
        """Car mass including payload, ``m_car = m_c + payload`` [kg]."""
        return self.car_mass + self.payload

    @property
    def balance_ratio(self) -> float:
        """Counterweight balance ratio ``(m_w - m_c)/Q`` [-]."""
        return (self.counterweight_mass - self.car_mass) / self.rated_load

    @property
    def gravity_torque(self) -> float:
        """Gravity imbalance torque on the sheave ``T_g = (m_car - m_w) g R`` [N·m].

        Positive when the loaded car is heavier than the counterweight (it resists hoisting).
        """
        return (self.car_total_mass - self.counterweight_mass) * GRAVITY * self.sheave_radius

    def gravity_torque_at(self, car_position):
        """Gravity torque on the sheave with the rope masses, at a car position [N·m].

        ``T_g(x) = (m_car − m_w) g R + (μ − μ_c) g R (L2_start − L1_start − 2x)`` (see the
        class Notes for the derivation); equal to :attr:`gravity_torque` for massless ropes.

        Parameters
        ----------
        car_position : float or array
            Car position ``x`` above the bottom landing [m] (not range-checked, so that a
            slightly overshooting car still has a torque).

        Returns
        -------
        float or ndarray
            ``T_g(x)`` [N·m], of the shape of ``car_position``.

        Examples
        --------
        >>> p = ElevatorParams(rope_linear_mass=2.1)
        >>> round(float(p.gravity_torque_at(30.0) - p.gravity_torque), 6)   # L1 = L2
        0.0
        """
        x = np.asarray(car_position, dtype=float)
        g0, g1 = self.gravity_torque_coefficients
        out = g0 + g1 * x
        return float(out) if out.ndim == 0 else out

    @property
    def gravity_torque_coefficients(self) -> tuple[float, float]:
        """``(T_g0, T_g1)`` [N·m, N·m/m] of ``T_g(x) = T_g0 + T_g1 x``
        (:meth:`gravity_torque_at`)."""
        dm = self.rope_linear_mass - self.compensation_linear_mass
        gR = GRAVITY * self.sheave_radius
        span = self.car_rope_length_start - self.counterweight_rope_length_start
        return self.gravity_torque + dm * gR * span, -2.0 * dm * gR

    def lumped_masses(self, car_position=0.0):
        """The masses the dynamics use at a car position, with the rope masses lumped.

        ``m_car' = m_car + μ L2/3 + μ_c L1``, ``m_w' = m_w + μ L1/3 + μ_c L2`` and
        ``J' = J + R² (2/3) μ (L1 + L2)`` (class Notes); the parameters themselves for
        massless ropes.

        Parameters
        ----------
        car_position : float or array
            Car position above the bottom landing [m].

        Returns
        -------
        tuple
            ``(m_w', m_car', J')`` [kg, kg, kg·m²], floats or arrays of the shape of
            ``car_position``.

        Examples
        --------
        >>> ElevatorParams().lumped_masses(0.0)
        (1800.0, 1000.0, 25.0)
        """
        x = np.asarray(car_position, dtype=float)
        mu, mc = self.rope_linear_mass, self.compensation_linear_mass
        if mu == 0.0 and mc == 0.0:
            shape = np.shape(x)
            if not shape:
                return self.counterweight_mass, self.car_total_mass, self.sheave_inertia
            return (np.full(shape, self.counterweight_mass), np.full(shape, self.car_total_mass),
                    np.full(shape, self.sheave_inertia))
        L1 = self.counterweight_rope_length_start + x
        L2 = self.car_rope_length_start - x
        R = self.sheave_radius
        out = (self.counterweight_mass + mu * L1 / 3.0 + mc * L2,
               self.car_total_mass + mu * L2 / 3.0 + mc * L1,
               self.sheave_inertia + R * R * (2.0 / 3.0) * mu * (L1 + L2))
        if not np.shape(x):
            return tuple(float(v) for v in out)
        return out

    @property
    def control_gain(self) -> float:
        """Input gain of the rim-speed model ``b = R / J`` [m/s² per N·m].

        The model is in the theory notes (docs: theory/model, The controlled variable and
        the nominal model).
        """
        return self.sheave_radius / self.sheave_inertia

    def _check_position(self, car_position):
        x = np.asarray(car_position, dtype=float)
        if not np.all(np.isfinite(x)) or np.any(x < 0.0) or np.any(x > self.travel):
            raise ValueError(
                f"car_position must be in [0, {self.travel:g}] m (the travel), got {car_position!r}"
            )
        return x

    def rope_lengths(self, car_position=0.0, counterweight_position=None):
        """Rope lengths ``(L1, L2)`` [m] with the car ``car_position`` [m] above the bottom.

        Parameters
        ----------
        car_position : float or array
            Car displacement ``x2`` above the bottom landing [m], in [0, travel].
        counterweight_position : float or array, optional
            Counterweight displacement ``x1`` (downward) [m]; defaults to ``car_position``
            (inextensible ropes, 1:1 roping).

        Returns
        -------
        (ndarray or float, ndarray or float)
            Counterweight-side length ``L1 = L1_start + x1`` and car-side ``L2 = L2_start - x2``.
        """
        x2 = self._check_position(car_position)
        if counterweight_position is None:
            x1 = x2
        else:
            x1 = np.asarray(counterweight_position, dtype=float)
            lo = -self.counterweight_rope_length_start
            if not np.all(np.isfinite(x1)) or np.any(x1 <= lo):
                raise ValueError(
                    f"counterweight_position must be in ({lo:g}, inf) m (the counterweight "
                    f"rope keeps a length), got {counterweight_position!r}"
                )
        L1 = self.counterweight_rope_length_start + x1
        L2 = self.car_rope_length_start - x2
        if np.ndim(L1) == 0 and np.ndim(L2) == 0:
            return float(L1), float(L2)
        return L1, L2

    def rope_stiffness(self, car_position=0.0, counterweight_position=None):
        """Rope stiffnesses ``(k1, k2) = (EA/L1, EA/L2)`` [N/m] at a car position [m].

        ``k1`` is the counterweight side (paper ``c1``), ``k2`` the car side (paper ``c2``).

        Parameters
        ----------
        car_position : float or array_like
            Car position above the bottom landing [m], in [0, travel].
        counterweight_position : float or array_like, optional
            Counterweight position [m]; by default the rigid-rope position that goes with
            ``car_position`` (as :meth:`rope_lengths`).

        Returns
        -------
        tuple
            ``(k1, k2)`` [N/m], floats or arrays as the positions are.
        """
        L1, L2 = self.rope_lengths(car_position, counterweight_position)
        return self.rope_axial_stiffness / L1, self.rope_axial_stiffness / L2

    def rope_damping(self, car_position=0.0, counterweight_position=None):
        """Rope damping ``(c1, c2) = τ_r (k1, k2)`` [N·s/m] at a car position [m].

        Paper symbols ``d1``, ``d2`` (Kelvin–Voigt damping).

        Parameters
        ----------
        car_position : float or array_like
            Car position above the bottom landing [m], in [0, travel].
        counterweight_position : float or array_like, optional
            Counterweight position [m]; by default the rigid-rope position that goes with
            ``car_position`` (as :meth:`rope_lengths`).

        Returns
        -------
        tuple
            ``(c1, c2)`` [N·s/m], floats or arrays as the positions are.
        """
        k1, k2 = self.rope_stiffness(car_position, counterweight_position)
        return self.rope_retardation_time * k1, self.rope_retardation_time * k2

    def describe(self) -> list[dict]:
        """Rows ``{"name", "symbol", "value", "unit", "range"}`` for a parameter table.

        Returns
        -------
        list of dict
            One row per field, in field order.
        """
        rows = []
        for f in fields(self):
            md = f.metadata
            lo = "-inf" if md["low"] is None else f"{md['low']:g}"
            hi = "inf" if md["high"] is None else f"{md['high']:g}"
            if f.name == "payload":
                hi = f"{1.25 * self.rated_load:g}"
            if f.name == "travel":
                hi = f"{self.car_rope_length_start:g}"
            rows.append({
                "name": f.name,
                "symbol": md["doc"],
                "value": getattr(self, f.name),
                "unit": md["unit"],
                "range": f"{'[' if md['low_inclusive'] else '('}{lo}, {hi}]",
            })
        return rows

    def to_dict(self) -> dict:
        """Plain ``{field: value}`` dictionary (JSON-serialisable).

        Returns
        -------
        dict
            Field name to value, in field order.
        """
        return dataclasses.asdict(self)
