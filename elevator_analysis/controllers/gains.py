r"""One documented, fair procedure for the gains of all five controllers.

The paper publishes no gains. :func:`design_gains` computes every default from the nominal
elevator by **one** procedure, the same for the five controllers (FOSMC + FASMO, FOSMC,
PISMC, PISMC + FASMO and the industrial PI; never tuned to the paper's percentages). In
short, the rule: every loop's surface (or PI zero) at the common bandwidth ``ω_c``, every
inner rate (reaching law, observer, PI proportional gain) at ``N ω_c``, every switching gain
``κ`` times the disturbance it faces, and the two observers identical:

1. **Common bandwidth.** ``ω_c = ω_ar / 2``: one octave below the lowest rope
   anti-resonance ``ω_ar`` of the torque → rim-speed transfer of the coupled model
   (python-control zeros of :func:`~elevator_analysis.model.plant.coupled_model`, over the paper's
   payloads and car positions 0–20 m). For the nominal elevator ``f_ar = 2.54 Hz`` (20
   persons, car at the bottom: ``√(k_car/m_car)``), so ``f_c = 1.27 Hz``
   (``ω_c = 7.972 rad/s``). A speed loop well below the anti-resonance does not try to move
   the sheave against the rope mode.
2. **Same error dynamics on the sliding surface.** PISMC (with or without observer):
   ``s = k_p e + k_i ∫e`` gives ``ė = −(k_i/k_p) e``; with ``k_p = 1``, ``k_i = ω_c``. The
   PI: ``u = (J_eq/R)(a_ref + k_p e + k_i ∫e) + T_g`` is ``(J_eq/R) k_p s`` on that same
   surface ``s = e + (k_i/k_p) ∫e``, so ``k_i/k_p = ω_c`` and ``k_p`` is its reaching rate
   (step 4): ``k_p = N ω_c`` [s⁻¹], ``k_i = N ω_c²`` [s⁻²]; it has no switching term.
   FOSMC: ``s = e + ρ I^{α0} g(e)`` linearised with the describing gain
   ``k_eq = g(e_ref)/e_ref`` gives the loop
   ``ρ k_eq s^{−α0}`` whose crossover is ``ω_c`` when ``ρ k_eq = ω_c^{α0}``; the two power
   terms contribute equally at ``e_ref`` (``k1 e_ref^{α1} = k2 e_ref^{α2}``), so ``g(e)/e`` is
   smallest near ``e_ref`` and the FOSMC surface is at least as fast as the PI surface at
   every error level and exactly as fast at ``e_ref = 1 cm/s`` (0.4 % of rated speed).
   ``ρ = 1``; ``α0 = 0.8``, ``α1 = 0.5``, ``α2 = 1.5`` (common FOSMC choices; the paper
   gives none).
3. **Same switching budget.** Every discontinuous gain is ``κ = 1.2`` times the disturbance
   it must dominate (``k4 > d_max``; docs: theory/fixed_time): ``K`` (PISMC) and ``k4``
   (FOSMC) face the whole lumped disturbance, bound ``d_max`` (:func:`disturbance_bound`);
   FOSMC + FASMO's ``k4`` (and PISMC + FASMO's ``K``) faces only the observer's residual
   ``d_res = Ḋ_max / α2`` (the lag of the observer's linear part behind the fastest
   disturbance change) — the observer's whole point
   ("a marginally larger sliding gain than the observation error"). Simulated on the four
   paper cases (coupled plant): the residual ``|D̂ − D|`` after the first 0.2 s has RMS
   0.10–0.13 m/s² and peaks of 0.75–1.0 m/s², briefly above this ``k4 = 0.87`` m/s², so the
   sliding variable leaves its band for a moment there; the loop stays well behaved.
4. **Faster inner dynamics by one separation factor** ``N = 5``: the FOSMC reaching law
   ``k3|s|^{1/2}s`` has the rate ``N ω_c`` at ``|s| = e_ref`` (``k3 = N ω_c / √e_ref``), the
   PISMC reaching term ``λ s`` the same rate (``λ = N ω_c``), as does the PI's ``k_p``; the
   observer's linear gain is ``α2 = N ω_c`` (6.4 Hz). Its high-power term takes over above the
   residual level (``β2 r^{ϕ2} = α2 r`` at ``r = d_res``, ``ϕ2 = 2``), its low-power term a decade
   below (``γ2 r^{φ2} = α2 r`` at ``r = d_res/10``, ``φ2 = 0.5``); ``ϑ = ω_c``, ``Θ̂(0) = 0``. The
   auxiliary ``e_o`` loop takes the same numbers (it never affects ``D̂``). With these gains
   an explicit Euler step of the observer is locally unstable at brake release
   (``h(α2 + 2β2|s|) ≈ 2.4 > 2`` at ``|s| = 21`` m/s²): its first step overshoots by 20 %, and
   it diverges at h = 2 ms, or at 1 ms once ``|s_o(0)| > 35.6`` m/s²; the observer's
   semi-implicit step is monotone in all these cases (tests/test_observer.py). PISMC +
   FASMO takes exactly FOSMC + FASMO's observer gains.

All values are rounded to 4 significant digits. :func:`default_gains` returns the stored
defaults, ``data/default_gains.json`` (a test checks that they equal ``design_gains()``;
``python tests/test_gains.py --write`` regenerates the file after a change of the procedure).

The gain files and the stored defaults are in :mod:`.gain_files` (whose names are
importable from here too).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from elevator_analysis.controllers.gain_classes import (
    FOSMCGains,
    ObserverGains,
    PIGains,
    PISMCGains,
)
from elevator_analysis.controllers.gain_files import (
    default_gains,
    gain_set_to_dict,
    gains_from_dict,
    gains_table,
    load_gains,
    save_gains,
)
from elevator_analysis.model.params import ElevatorParams

__all__ = [
    "PAPER_CASE_LIMITS",
    "case_limits",
    "DisturbanceBound",
    "disturbance_bound",
    "rope_anti_resonance",
    "design_gains",
    "designed_gain_set",
    # the gain files' (elevator_analysis.controllers.gain_files)
    "default_gains",
    "gains_table",
    "gains_from_dict",
    "gain_set_to_dict",
    "load_gains",
    "save_gains",
]

PAPER_CASE_LIMITS = ((0.0, 1.2, 1.0), (325.0, 1.2, 1.0), (325.0, 1.5, 1.3), (1300.0, 1.5, 1.3))
"""The paper's four cases as ``(payload [kg], a_max [m/s²], jerk [m/s³])``
(docs: theory/cases)."""


def case_limits(trip=None) -> tuple[tuple[float, float, float], ...]:
    """The four design cases ``(payload [kg], a_max [m/s²], jerk [m/s³])`` of a trip.

    The paper's four payloads (empty and 325 kg on the comfort trip, 325 and 1300 kg on the
    fast trip) with the acceleration and jerk limits of ``trip``'s comfort and fast trips;
    on the paper's trip (the default) exactly :data:`PAPER_CASE_LIMITS`.

    Parameters
    ----------
    trip : Trip, optional
        The trips (:class:`~elevator_analysis.profiles.trip.Trip`); default the paper's.

    Returns
    -------
    tuple of (float, float, float)

    Examples
    --------
    >>> case_limits() == PAPER_CASE_LIMITS
    True
    >>> from elevator_analysis.profiles.trip import Trip
    >>> case_limits(Trip(acceleration=0.8, jerk=0.8))[0]
    (0.0, 0.8, 0.8)
    """
    from elevator_analysis.profiles.trip import Trip

    trip = Trip() if trip is None else trip
    if not isinstance(trip, Trip):
        raise ValueError(f"trip must be a Trip, got {type(trip).__name__}")
    if trip.is_paper:
        return PAPER_CASE_LIMITS
    lim = {n: trip.limits(n) for n in ("comfort", "fast")}
    return tuple((payload, lim[n]["a_max"], lim[n]["j_max"]) for payload, n in
                 zip((c[0] for c in PAPER_CASE_LIMITS),
                     ("comfort", "comfort", "fast", "fast"), strict=True))

CAR_POSITIONS = tuple(float(x) for x in np.linspace(0.0, 20.0, 11))
"""Car positions [m] scanned (the cases travel at most 19 m from the bottom landing)."""

BANDWIDTH_FRACTION = 0.5     # ω_c = ω_ar / 2
SEPARATION = 5.0             # reaching law and observer N times faster than ω_c
SWITCHING_MARGIN = 1.2       # κ: every switching gain = κ × the disturbance it faces
ERROR_SCALE = 0.01           # e_ref [m/s]
SIGNIFICANT_DIGITS = 4


def _round(x: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    if x == 0.0 or not math.isfinite(x):
        return float(x)
    return float(f"{x:.{digits}g}")


def _within_travel(positions: Sequence[float], params: ElevatorParams) -> np.ndarray:
    """The scanned car positions [m] that lie in this elevator's travel."""
    x = np.asarray(positions, dtype=float)
    x = x[x <= params.travel]
    return x if x.size else np.zeros(1)


# --------------------------------------------------------------------- disturbance
@dataclass(frozen=True)
class DisturbanceBound:
    """Bound on the lumped disturbance of the nominal rim-speed model.

    Attributes
    ----------
    d_max : float
        ``max |D|`` [m/s²] over the cases.
    d_rate_max : float
        ``max |Ḋ|`` [m/s³] over the cases.
    worst_case : int
        1-based index of the case giving ``d_max``.
    per_case : tuple of dict
        ``{"payload", "gravity", "friction", "ropes", "d", "d_rate"}`` per case: the three
        torque terms [N·m] and the case's bounds [m/s², m/s³].
    """

    d_max: float
    d_rate_max: float
    worst_case: int
    per_case: tuple


def disturbance_bound(params: ElevatorParams | None = None,
                      cases: Sequence[tuple[float, float, float]] = PAPER_CASE_LIMITS,
                      positions: Sequence[float] = CAR_POSITIONS) -> DisturbanceBound:
    r"""Physical bound of ``|D| = (R/J)|T_d|`` and ``|Ḋ|`` over jerk-limited trips.

    ``T_d = T_g + T_f + R(F_cwt + F_car)``: gravity imbalance ``|T_g| = |m_car − m_w| g R``,
    Coulomb friction ``T_c`` and the dynamic rope reactions. With the sheave tracking the
    profile, each body ``i`` (counterweight, car) hangs on a rope spring of natural frequency
    ``ω_i = √(k_i/m_i)``; its rope force is ``m_i ẍ_i``. For a jerk-limited profile (peak
    acceleration ``a``, jerk ``j``) an undamped spring-mass driven by an acceleration ramp
    overshoots the quasi-static acceleration by at most ``2j/ω_i`` (the residual oscillation
    of one ramp), and its force rate is at most ``2 m_i j``. Hence per case

    ``|D| ≤ (R/J)(|T_g| + T_c + R Σ_i m_i (a + 2j/ω_i))``,  ``|Ḋ| ≤ (R/J) R Σ_i 2 m_i j``,

    with ``ω_i`` the lowest over ``positions`` (longest rope). Brake release is included: the
    sheave then feels ``T_g`` (+ friction) with the ropes at static stretch. Not included:
    superposed residual oscillations of several jerk transitions (the 2 % rope damping and
    the ≥ 0.88 s between transitions shrink them), external torques, and the rope vibration
    that a chattering controller excites itself. Checked against the simulator's true ``D``
    in the four paper cases (``studies/gain_design.py``): FOSMC + FASMO stays inside the
    nominal bound (max 30.7 m/s² against 31.8); the two chattering ``sgn`` laws reach
    33.8 m/s² (6 % above), which the switching margin ``κ = 1.2`` (38.1 m/s²) still covers.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator (nominal by default); its payload is replaced by each case's.
    cases : sequence of (payload [kg], a_max [m/s²], jerk [m/s³])
        Default: the paper's four cases.
    positions : sequence of float
        Car positions [m] over which the rope stiffness is scanned.

    Returns
    -------
    DisturbanceBound

    Examples
    --------
    >>> b = disturbance_bound()
    >>> round(b.d_max, 1), b.worst_case
    (31.8, 4)
    """
    params = params or ElevatorParams()
    R, J = params.sheave_radius, params.sheave_inertia
    rows, d_all, r_all = [], [], []
    for payload, a_max, jerk in cases:
        # an elevator that may not carry a paper payload is checked at its rated load
        p = params.with_payload(payload if payload <= 1.25 * params.rated_load
                                else params.rated_load)
        k_cwt, k_car = p.rope_stiffness(_within_travel(positions, p))
        w_cwt = math.sqrt(float(np.min(k_cwt)) / p.counterweight_mass)
        w_car = math.sqrt(float(np.min(k_car)) / p.car_total_mass)
        ropes = R * (p.counterweight_mass * (a_max + 2 * jerk / w_cwt)
                     + p.car_total_mass * (a_max + 2 * jerk / w_car))
        torque = abs(p.gravity_torque) + p.coulomb_friction + ropes
        d = R / J * torque
        d_rate = R / J * R * 2.0 * jerk * (p.counterweight_mass + p.car_total_mass)
        rows.append({"payload": payload, "gravity": p.gravity_torque,
                     "friction": p.coulomb_friction, "ropes": ropes, "d": d, "d_rate": d_rate})
        d_all.append(d)
        r_all.append(d_rate)
    worst = int(np.argmax(d_all))
    return DisturbanceBound(float(max(d_all)), float(max(r_all)), worst + 1, tuple(rows))


def rope_anti_resonance(params: ElevatorParams | None = None,
                        payloads: Sequence[float] = (0.0, 325.0, 1300.0),
                        positions: Sequence[float] = CAR_POSITIONS) -> float:
    """Lowest anti-resonance [Hz] of torque → rim speed of the coupled model.

    The smallest nonzero |zero| of ``coupled_model(...)["v_sheave", "T_e"]`` (python-control)
    over ``payloads`` [kg] and car ``positions`` [m], divided by 2π; physically the car (or
    counterweight) bouncing on its rope with the sheave held, ``√(k/m) / 2π``. The default
    scan is the paper's cases: their payloads (a payload above 125 % of the elevator's rated
    load is taken at the rated load) and the positions of their trips that lie within the
    elevator's travel.

    Parameters
    ----------
    params : ElevatorParams, optional
        The elevator (nominal by default).
    payloads : sequence of float
        Payloads scanned [kg].
    positions : sequence of float
        Car positions scanned [m] (those within the travel).

    Returns
    -------
    float
        The lowest anti-resonance ``f_ar = ω_ar / 2π`` [Hz].

    Examples
    --------
    >>> round(rope_anti_resonance(), 2)
    2.54
    """
    from elevator_analysis.model.plant import coupled_model

    params = params or ElevatorParams()
    best = math.inf
    for m in payloads:
        p = params.with_payload(m if m <= 1.25 * params.rated_load else params.rated_load)
        for x in _within_travel(positions, p):
            sys = coupled_model(p, x)
            z = np.abs(sys[0, 0].zeros())
            z = z[z > 1e-6]
            if z.size:
                best = min(best, float(np.min(z)))
    return best / (2 * math.pi)


# --------------------------------------------------------------------- the procedure
def design_gains(params: ElevatorParams | None = None, *, bandwidth_hz: float | None = None,
                 d_max: float | None = None, d_rate_max: float | None = None,
                 separation: float = SEPARATION, margin: float = SWITCHING_MARGIN,
                 error_scale: float = ERROR_SCALE, trip=None) -> dict[str, dict[str, Any]]:
    """Gains of the five controllers by the project's one procedure (module docstring).

    Parameters
    ----------
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    bandwidth_hz : float, optional
        Common closed-loop bandwidth ``f_c`` [Hz]; default half the lowest rope
        anti-resonance (:func:`rope_anti_resonance`).
    d_max, d_rate_max : float, optional
        Disturbance bounds [m/s², m/s³]; default :func:`disturbance_bound` over the cases
        of ``trip`` (:func:`case_limits`).
    separation : float
        ``N`` [-], > 1: reaching-law and observer rates relative to ``ω_c``.
    margin : float
        ``κ`` [-], > 1: switching gain / disturbance faced.
    error_scale : float
        ``e_ref`` [m/s], > 0: error level of the FOSMC describing-gain match.
    trip : Trip, optional
        The trips whose acceleration and jerk limits bound the disturbance (default the
        paper's: the stored defaults).

    Returns
    -------
    dict
        Gain set ``{"fosmc-obs": {"gains", "observer"}, "fosmc": {"gains"},
        "pismc": {"gains"}, "pismc-obs": {"gains", "observer"}, "pi": {"gains"}}``, values
        rounded to 4 significant digits.

    Examples
    --------
    >>> gs = design_gains()
    >>> gs["pismc"]["gains"].integral_gain, gs["fosmc"]["gains"].switching_gain
    (7.972, 38.11)
    >>> gs["pismc"]["gains"].reaching_gain, gs["pi"]["gains"].proportional_gain
    (39.86, 39.86)
    """
    params = params or ElevatorParams()
    for name, v, lo in (("separation", separation, 1.0), ("margin", margin, 1.0),
                        ("error_scale", error_scale, 0.0)):
        if not (math.isfinite(v) and v > lo):
            raise ValueError(f"{name} must be in ({lo:g}, inf), got {v!r}")
    if bandwidth_hz is None:
        w_c = BANDWIDTH_FRACTION * 2 * math.pi * rope_anti_resonance(params)
    else:
        if not (math.isfinite(bandwidth_hz) and bandwidth_hz > 0):
            raise ValueError(f"bandwidth_hz must be in (0, inf) Hz, got {bandwidth_hz!r}")
        w_c = 2 * math.pi * bandwidth_hz
    if d_max is None or d_rate_max is None:
        bound = disturbance_bound(params, case_limits(trip))
        d_max = bound.d_max if d_max is None else d_max
        d_rate_max = bound.d_rate_max if d_rate_max is None else d_rate_max
    for name, v in (("d_max", d_max), ("d_rate_max", d_rate_max)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be in (0, inf) m/s^{2 if name == 'd_max' else 3}, "
                             f"got {v!r}")
    w_c = _round(w_c)
    rd = _round
    a0, a1, a2 = 0.8, 0.5, 1.5
    k_eq = w_c**a0                                   # ρ k_eq = ω_c^α0, ρ = 1
    w_fast = separation * w_c
    # observer residual; never more than the whole disturbance the observer compensates
    d_res = min(d_rate_max / w_fast, d_max)
    fosmc = dict(surface_weight=1.0, surface_order=a0, boundary_layer=0.0,
                 low_power_gain=rd(0.5 * k_eq * error_scale ** (1 - a1)), low_power_exponent=a1,
                 high_power_gain=rd(0.5 * k_eq * error_scale ** (1 - a2)),
                 high_power_exponent=a2, reaching_gain=rd(w_fast / math.sqrt(error_scale)))
    # PISMC: s = e + ω_c ∫e (the same surface rate), reaching λ s at the same N ω_c
    pismc = dict(proportional_gain=1.0, integral_gain=w_c, reaching_gain=rd(w_fast),
                 boundary_layer=0.0)
    phi_hi, phi_lo = 2.0, 0.5
    beta = rd(w_fast / d_res ** (phi_hi - 1))
    gamma = rd(w_fast * (d_res / 10) ** (1 - phi_lo))
    obs = ObserverGains(
        error_high_gain=beta, error_low_gain=gamma, error_linear_gain=rd(w_fast),
        error_high_exponent=phi_hi, error_low_exponent=phi_lo,
        estimate_high_gain=beta, estimate_low_gain=gamma, estimate_linear_gain=rd(w_fast),
        estimate_high_exponent=phi_hi, estimate_low_exponent=phi_lo,
        adaptation_rate=w_c, adaptive_gain_initial=0.0)
    return {
        "fosmc-obs": {"gains": FOSMCGains(**fosmc, switching_gain=rd(margin * d_res)),
                      "observer": obs},
        "fosmc": {"gains": FOSMCGains(**fosmc, switching_gain=rd(margin * d_max))},
        "pismc": {"gains": PISMCGains(**pismc, switching_gain=rd(margin * d_max))},
        "pismc-obs": {"gains": PISMCGains(**pismc, switching_gain=rd(margin * d_res)),
                      "observer": obs},
        "pi": {"gains": PIGains(proportional_gain=rd(w_fast),
                                integral_gain=rd(w_fast * w_c))},
    }


@lru_cache(maxsize=32)
def _designed_gain_set(params: ElevatorParams, trip) -> dict[str, dict[str, Any]]:
    return design_gains(params, trip=trip)


def designed_gain_set(params: ElevatorParams | None = None, trip=None
                      ) -> dict[str, dict[str, Any]]:
    """:func:`design_gains` for ``params`` (payload ignored) and ``trip``, computed once per
    elevator and trip.

    The procedure scans the rope modes over payloads and positions (tens of state-space
    models), so report sections and every sweep chunk share one result; the gains are frozen
    dataclasses, safe to share.

    Parameters
    ----------
    params : ElevatorParams, optional
        Nominal elevator (nominal by default); its payload does not change the gains.
    trip : Trip, optional
        Its trips (the paper's by default).

    Returns
    -------
    dict
        Gain set, as :func:`design_gains` returns it.

    Examples
    --------
    >>> designed_gain_set()["fosmc"]["gains"] == default_gains()["fosmc"]["gains"]
    True
    """
    from elevator_analysis.profiles.trip import Trip

    params = dataclasses.replace(params or ElevatorParams(), payload=0.0)
    trip = Trip() if trip is None else trip
    if params == ElevatorParams() and trip.is_paper:
        return default_gains()
    return _designed_gain_set(params, trip)
