r"""Fixed-time bounds of FOSMC + FASMO (paper Eq. 41–52, 54–55, 61–62), numbers only.

Every bound is re-derived here from the paper's Lemma 3 (docs: theory/fixed_time):

    If ``V̇ ≤ −a V^p − b V^q + ϖ`` with ``a, b > 0``, ``p > 1``, ``0 < q < 1``, then ``V``
    reaches its residual set within ``T ≤ 1/(a ζ (p−1)) + 1/(b ζ (1−q))``, ``0 < ζ ≤ 1``
    (``ζ = 1`` when ``ϖ = 0``).

The proof behind it: while ``V ≥ 1`` the ``V^p`` term alone brings ``V`` from any value to 1
within ``∫_1^∞ dV/(aV^p) = 1/(a(p−1))``; below 1 the ``V^q`` term brings it to 0 within
``∫_0^1 dV/(bV^q) = 1/(b(1−q))``. When a linear term ``−cV`` is also kept (the observer), the
same split with ``W = V^{1−p}`` resp. ``W = V^{1−q}`` (linear ODEs in ``W``) gives

    ``T ≤ ln(1 + c/a) / (c (p−1)) + ln(1 + c/b) / (c (1−q))``,            (★)

which tends to Lemma 3's value as ``c → 0``.

Reaching the surface (Eq. 61–62)
    With ``V1 = s²/2`` and ``ṡ = −k3 |s|^{1/2} s − k4 sgn(s) + d``, ``|d| ≤ d_max``:
    ``V̇1 = d s − k3 |s|^{5/2} − k4 |s| ≤ −(k4 − d_max)|s| − k3 |s|^{5/2}``; with
    ``|s| = √2 V1^{1/2}`` and ``|s|^{5/2} = 2^{5/4} V1^{5/4}`` this is Lemma 3 with
    ``a = 2^{5/4} k3``, ``p = 5/4``, ``b = √2 (k4 − d_max)``, ``q = 1/2``, so
    ``T1 ≤ 1/(2^{5/4} k3 · 1/4) + 1/(√2 (k4 − d_max) · 1/2) = 2^{3/4}/k3 + √2/(k4 − d_max)``.
    With ``ζ = 1`` this **is** the paper's constant (Eq. 62): no difference. Premises:
    ``k3 > 0`` and ``k4 > d_max ≥ 0``.
On the surface (Eq. 54–55)
    The paper's argument reduces the surface to ``ė = −g(e)`` (``ρ D^{1−α0}`` treated as
    the identity) and uses ``V̇ ≤ −k1 V^{(1+α1)/2} − k2 V^{(1+α2)/2}``, i.e. Lemma 3 with
    ``p − 1 = (α2 − 1)/2`` and ``1 − q = (1 − α1)/2``:
    ``T ≤ 2/(k1 (1−α1)) + 2/(k2 (α2−1))``. For ``V = e²/2`` the coefficients are really
    ``2^{(1+α)/2} k`` ≥ ``k``, so dropping the powers of 2 makes the bound looser but valid;
    integrating ``ė = −g(e)`` directly gives the tighter ``1/(k1(1−α1)) + 1/(k2(α2−1))``
    (:attr:`SettlingBounds.sliding_time_integer`, divided by ``ρ``: with the surface weight
    the reduction is ``ė = −ρ g(e)``; Eq. 55 as printed has no ``ρ``, i.e. ``ρ = 1``, the
    designed value). Neither covers the fractional surface
    ``e = −ρ I^{α0} g(e)`` rigorously (the paper's step through Lemma 2 does not hold for a
    memory operator); the fixed-time experiment measures it. Premises: ``k1, k2 > 0``,
    ``0 < α1 < 1 < α2``, ``0 < α0 < 1``.
Observer (Eq. 37–52)
    ``V = s_o²/2 + Θ̃²/(2ϑ)`` with ``s_o = D̂ − D`` and ``Θ̃ = Θ − Θ̂`` gives (Eq. 40)
    ``V̇ ≤ −β2 |s_o|^{ϕ2+1} − γ2 |s_o|^{φ2+1} − α2 s_o²`` when ``|Ḋ| ≤ Θ``; adding and
    subtracting the ``Θ̃`` terms, Lemma 5 (``p > 1``) and Lemma 4 (``q ≤ 1``) give (Eq. 44)
    ``V̇ ≤ −L4 V^{(ϕ2+1)/2} − L2 V^{(φ2+1)/2} − L3 V + ξ`` with
    ``L1 = min{2^{(ϕ2+1)/2} β2, 1}``, ``L2 = min{2^{(φ2+1)/2} γ2, 1}``, ``L3 = min{2α2, 1}``,
    ``L4 = L1 2^{(1−ϕ2)/2}``. Splitting one of the three terms with ``ρ ∈ (0, 1)`` (Eq.
    45–47) and applying (★) gives the three forms

    - ``T_d1 = 2/(L3(ϕ2−1)) ln(1 + L3/(ρL4)) + 2/(L3(1−φ2)) ln(1 + L3/L2)``
    - ``T_d2 = 2/(L3(ϕ2−1)) ln(1 + L3/L4) + 2/(L3(1−φ2)) ln(1 + L3/(ρL2))``
    - ``T_d3 = 2/(ρL3(ϕ2−1)) ln(1 + ρL3/L4) + 2/(ρL3(1−φ2)) ln(1 + ρL3/L2)``

    and ``T_d = max(T_d1, T_d2, T_d3)`` (Eq. 52). The paper prints the last logarithm of
    ``T_d3`` as ``ln(1 + ρL3/L4)``; (★) gives ``L2`` there (the ``V^q`` coefficient), which
    is what is used here. Premises: ``β2, γ2, α2 > 0``, ``ϕ2 > 1``, ``0 < φ2 < 1``,
    ``0 < ρ < 1``.

All bounds are for the ideal continuous-time loop; a sampled loop converges only to a band
whose width depends on ``h`` (see :mod:`elevator_analysis.verification.fixed_time`).

Examples
--------
>>> b = settling_bounds({"k1": 1, "k2": 1, "k3": 1, "k4": 3, "alpha0": 0.5,
...                      "alpha1": 0.5, "alpha2": 1.5, "rho": 1}, d_max=1.0)
>>> b.sliding_time
8.0
>>> round(b.reaching_time, 4)                   # sqrt(2)/2 + 2**0.75
2.3889
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "SettlingBounds",
    "settling_bounds",
    "reaching_time_bound",
    "sliding_time_bound",
    "observer_time_bound",
    "observer_constants",
    "lemma3_time",
    "CONTROLLER_GAIN_NAMES",
    "CONTROLLER_GAIN_FIELDS",
    "design_disturbance",
    "OBSERVER_GAIN_NAMES",
]

#: FOSMC gain fields used by the bounds (docs: theory/laws, FOSMC).
CONTROLLER_GAIN_NAMES = ("k1", "k2", "k3", "k4", "alpha0", "alpha1", "alpha2", "rho")
#: Field names of :class:`elevator_analysis.controllers.speed.FOSMCGains` for each symbol.
CONTROLLER_GAIN_FIELDS = {"k1": "low_power_gain", "k2": "high_power_gain",
                          "k3": "reaching_gain", "k4": "switching_gain",
                          "alpha0": "surface_order", "alpha1": "low_power_exponent",
                          "alpha2": "high_power_exponent", "rho": "surface_weight"}
#: FASMO gain fields used by the observer bound, with accepted aliases (docs: theory/laws, FASMO).
OBSERVER_GAIN_NAMES = {
    "beta2": ("estimate_high_gain", "beta2"),
    "gamma2": ("estimate_low_gain", "gamma2"),
    "alpha2": ("estimate_linear_gain", "alpha2", "lin2"),
    "phi2": ("estimate_high_exponent", "phi2"),
    "varphi2": ("estimate_low_exponent", "varphi2"),
}


def _as_mapping(obj: Any) -> dict:
    if obj is None:
        return {}
    if isinstance(obj, Mapping):
        return dict(obj)
    if hasattr(obj, "to_dict"):
        return dict(obj.to_dict())
    if dataclasses.is_dataclass(obj):
        return dataclasses.asdict(obj)
    return {k: getattr(obj, k) for k in dir(obj) if not k.startswith("_")}


def _scalar(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"gain {name} must be a scalar number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"gain {name} must be finite, got {v!r}")
    return v


def _positive(name: str, value: float, unit: str) -> float:
    if not value > 0.0:
        raise ValueError(f"premise {name} > 0 fails: {name} = {value:g}{unit}")
    return value


def lemma3_time(a: float, p: float, b: float, q: float, zeta: float = 1.0) -> float:
    """Lemma 3's settling-time bound ``1/(aζ(p−1)) + 1/(bζ(1−q))`` [s].

    Parameters
    ----------
    a : float
        Coefficient of ``V^p`` in ``V̇ ≤ −aV^p − bV^q + ϖ`` [V^{1−p}/s], > 0.
    p : float
        Exponent ``p > 1``.
    b : float
        Coefficient of ``V^q`` [V^{1−q}/s], > 0.
    q : float
        Exponent ``0 < q < 1``.
    zeta : float
        The residual-set factor ``ζ ∈ (0, 1]`` (1 for ``ϖ = 0``).

    Returns
    -------
    float
        The bound [s].

    Examples
    --------
    >>> lemma3_time(1.0, 2.0, 1.0, 0.5)
    3.0
    """
    _positive("a", a, "")
    _positive("b", b, "")
    if not p > 1.0:
        raise ValueError(f"premise p > 1 fails (Lemma 3): p = {p:g}")
    if not 0.0 < q < 1.0:
        raise ValueError(f"premise 0 < q < 1 fails (Lemma 3): q = {q:g}")
    if not 0.0 < zeta <= 1.0:
        raise ValueError(f"premise 0 < zeta <= 1 fails (Lemma 3): zeta = {zeta:g}")
    return 1.0 / (a * zeta * (p - 1.0)) + 1.0 / (b * zeta * (1.0 - q))


def reaching_time_bound(k3: float, k4: float, d_max: float) -> float:
    """Reaching-time bound ``T1 ≤ √2/(k4 − d_max) + 2^{3/4}/k3`` [s] (Eq. 62).

    Parameters
    ----------
    k3 : float
        Power-rate reaching gain [(m/s)^{-1/2}/s], > 0.
    k4 : float
        Switching gain [m/s²], > ``d_max``.
    d_max : float
        Bound of the disturbance acting on ``ṡ`` [m/s²], ≥ 0.

    Returns
    -------
    float
        ``T1`` [s], Lemma 3 with ``a = 2^{5/4}k3, p = 5/4, b = √2(k4 − d_max), q = 1/2``.

    Examples
    --------
    >>> round(reaching_time_bound(1.0, 2.0, 1.0), 6)
    3.096006
    """
    k3 = _positive("k3", k3, " (m/s)^-1/2/s")
    if not d_max >= 0.0:
        raise ValueError(f"premise d_max >= 0 fails: d_max = {d_max:g} m/s²")
    if not k4 > d_max:
        raise ValueError(f"premise k4 > d_max fails: k4 = {k4:g} m/s², d_max = {d_max:g} m/s²")
    return lemma3_time(2.0 ** 1.25 * k3, 1.25, math.sqrt(2.0) * (k4 - d_max), 0.5)


def sliding_time_bound(k1: float, k2: float, alpha1: float, alpha2: float) -> float:
    """Sliding-phase bound ``T ≤ 2/(k1(1−α1)) + 2/(k2(α2−1))`` [s] (Eq. 55).

    Parameters
    ----------
    k1, k2 : float
        Gains of ``g(e) = k1 sig^{α1}(e) + k2 sig^{α2}(e)``, > 0.
    alpha1, alpha2 : float
        Exponents, ``0 < α1 < 1 < α2``.

    Returns
    -------
    float
        ``T`` [s].

    Examples
    --------
    >>> sliding_time_bound(1.0, 1.0, 0.5, 1.5)
    8.0
    """
    _positive("k1", k1, "")
    _positive("k2", k2, "")
    if not 0.0 < alpha1 < 1.0:
        raise ValueError(f"premise 0 < alpha1 < 1 fails: alpha1 = {alpha1:g}")
    if not alpha2 > 1.0:
        raise ValueError(f"premise alpha2 > 1 fails: alpha2 = {alpha2:g}")
    return lemma3_time(k2, (1.0 + alpha2) / 2.0, k1, (1.0 + alpha1) / 2.0)


def observer_constants(beta2: float, gamma2: float, alpha2: float, phi2: float,
                       varphi2: float) -> dict[str, float]:
    """The observer's constants ``L1 … L4`` of Eq. 43–44 (docs: theory/fixed_time).

    Parameters
    ----------
    beta2, gamma2, alpha2 : float
        FASMO gains of the ``D̂`` law (high-power, low-power and linear terms), > 0.
    phi2, varphi2 : float
        Exponents ``ϕ2 > 1`` and ``0 < φ2 < 1``.

    Returns
    -------
    dict
        ``{"L1", "L2", "L3", "L4"}``.

    Examples
    --------
    >>> c = observer_constants(1.0, 1.0, 1.0, 1.5, 0.5)
    >>> c["L1"], c["L3"], round(c["L4"], 6)
    (1.0, 1.0, 0.840896)
    """
    _positive("beta2", beta2, "")
    _positive("gamma2", gamma2, "")
    _positive("alpha2 (observer)", alpha2, " 1/s")
    if not phi2 > 1.0:
        raise ValueError(f"premise phi2 > 1 fails (observer high exponent): phi2 = {phi2:g}")
    if not 0.0 < varphi2 < 1.0:
        raise ValueError(
            f"premise 0 < varphi2 < 1 fails (observer low exponent): varphi2 = {varphi2:g}")
    L1 = min(2.0 ** ((phi2 + 1.0) / 2.0) * beta2, 1.0)
    L2 = min(2.0 ** ((varphi2 + 1.0) / 2.0) * gamma2, 1.0)
    L3 = min(2.0 * alpha2, 1.0)
    L4 = L1 * 2.0 ** ((1.0 - phi2) / 2.0)
    return {"L1": L1, "L2": L2, "L3": L3, "L4": L4}


def _form(a: float, b: float, c: float, phi2: float, varphi2: float) -> float:
    """Bound (★) for ``V̇ ≤ −aV^{(ϕ2+1)/2} − bV^{(φ2+1)/2} − cV``."""
    return (2.0 / (c * (phi2 - 1.0)) * math.log1p(c / a)
            + 2.0 / (c * (1.0 - varphi2)) * math.log1p(c / b))


def observer_time_bound(beta2: float, gamma2: float, alpha2: float, phi2: float,
                        varphi2: float, splitting: float = 0.5) -> dict[str, float]:
    """Observer settling-time bound ``T_d`` [s] (Eq. 50–52) and its parts.

    Parameters
    ----------
    beta2, gamma2, alpha2, phi2, varphi2 : float
        See :func:`observer_constants`.
    splitting : float
        The splitting constant ``ρ ∈ (0, 1)`` of Eq. 45–47 (not the controller's ``ρ``).

    Returns
    -------
    dict
        ``L1 … L4``, ``T_d1``, ``T_d2``, ``T_d3`` and ``T_d = max`` [s].

    Examples
    --------
    >>> round(observer_time_bound(1.0, 1.0, 1.0, 1.5, 0.5)["T_d"], 4)
    7.6422
    """
    if not 0.0 < splitting < 1.0:
        raise ValueError(f"premise 0 < rho < 1 fails (observer splitting constant): "
                         f"rho = {splitting:g}")
    c = observer_constants(beta2, gamma2, alpha2, phi2, varphi2)
    r, L2, L3, L4 = splitting, c["L2"], c["L3"], c["L4"]
    out = dict(c)
    out["T_d1"] = _form(r * L4, L2, L3, phi2, varphi2)
    out["T_d2"] = _form(L4, r * L2, L3, phi2, varphi2)
    out["T_d3"] = _form(L4, L2, r * L3, phi2, varphi2)
    out["T_d"] = max(out["T_d1"], out["T_d2"], out["T_d3"])
    return out


@dataclass(frozen=True)
class SettlingBounds:
    """Fixed-time bounds of the FOSMC + FASMO loop (all times in s).

    Attributes
    ----------
    reaching_time : float
        ``T1`` of Eq. 62, time to reach ``s = 0`` [s].
    sliding_time : float
        ``T`` of Eq. 55, time from ``s = 0`` to ``e = 0`` (integer-order reduction) [s].
    sliding_time_integer : float
        The tight integer-order value ``(1/(k1(1−α1)) + 1/(k2(α2−1)))/ρ`` [s].
    observer_time : float or None
        ``T_d`` of Eq. 52 [s]; None without observer gains.
    observer_forms : dict
        ``T_d1, T_d2, T_d3`` [s].
    observer_constants : dict
        ``L1 … L4`` [-].
    splitting : float
        ``ρ`` of Eq. 45–47.
    d_max : float
        Disturbance bound used for ``T1`` [m/s²].
    gains : dict
        The gains used.

    Examples
    --------
    >>> g = dict(k1=1, k2=1, k3=1, k4=5, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1)
    >>> b = settling_bounds(g, d_max=2.0)
    >>> bool(b.total_time == b.reaching_time + b.sliding_time)
    True
    """

    reaching_time: float
    sliding_time: float
    sliding_time_integer: float
    observer_time: float | None
    observer_forms: dict
    observer_constants: dict
    splitting: float
    d_max: float
    gains: dict

    @property
    def total_time(self) -> float:
        """``T1 + T`` [s]: bound on the time until ``e = 0`` once ``D̂`` has converged (the
        paper's ``T_s``; add ``observer_time`` for the end-to-end bound from brake release).

        ``T`` is the larger of Eq. 55 and the tight integer-order bound of the reduced motion
        ``ė = −ρ g(e)``: Eq. 55 as printed has no ρ, so for ρ < 1/2 it is smaller than the
        reduced motion's own settling time and would not bound it.
        """
        return self.reaching_time + max(self.sliding_time, self.sliding_time_integer)

    def to_dict(self) -> dict:
        """JSON-ready dictionary (CLI keys ``reaching_time_bound`` etc.).

        Returns
        -------
        dict
            Times [s] and constants, JSON-serialisable.
        """
        return {
            "reaching_time_bound": self.reaching_time,
            "sliding_time_bound": self.sliding_time,
            "sliding_time_bound_integer": self.sliding_time_integer,
            "total_time_bound": self.total_time,
            "observer_time_bound": self.observer_time,
            "observer_forms": dict(self.observer_forms),
            "observer_constants": dict(self.observer_constants),
            "splitting": self.splitting,
            "d_max": self.d_max,
            "gains": dict(self.gains),
        }


def _lookup(m: dict, names: tuple) -> Any:
    for n in names:
        if n in m and m[n] is not None:
            return m[n]
    return None


def _observer_from(gains: dict, observer: Any) -> dict | None:
    obs = _as_mapping(observer) if observer is not None else None
    if obs is None:
        nested = gains.get("observer")
        obs = _as_mapping(nested) if nested is not None else None
    if obs is None:
        return None
    out = {}
    for key, aliases in OBSERVER_GAIN_NAMES.items():
        v = _lookup(obs, aliases)
        if v is None:
            raise ValueError(f"observer gains lack {key} (accepted names: {', '.join(aliases)})")
        out[key] = _scalar(key, v)
    return out


def settling_bounds(gains: Any, d_max: float, observer: Any = None, *,
                    splitting: float = 0.5) -> SettlingBounds:
    """All fixed-time bounds for a set of gains.

    Parameters
    ----------
    gains : FOSMCGains, SpeedController or mapping
        :class:`~elevator_analysis.controllers.speed.FOSMCGains` (field names of
        :data:`CONTROLLER_GAIN_FIELDS`), a FOSMC controller (its observer's gains are used
        too), or a mapping with the symbols ``k1, k2, k3, k4, alpha0, alpha1, alpha2, rho``
        (docs: theory/laws, FOSMC), which may carry the observer gains under ``"observer"``.
    d_max : float
        Bound of the disturbance on ``ṡ`` [m/s²]: ``|D − D̂|`` with the observer, ``|D|``
        without.
    observer : FASMO gains object or mapping, optional
        ``beta2, gamma2, alpha2, phi2, varphi2`` (the ``D̂`` law of Eq. 33).
    splitting : float
        ``ρ ∈ (0, 1)`` of Eq. 45–47.

    Returns
    -------
    SettlingBounds

    Raises
    ------
    ValueError
        Naming the failed premise, e.g. ``premise k4 > d_max fails: k4 = 5 m/s², d_max = 8
        m/s²``.

    Examples
    --------
    >>> g = dict(k1=1, k2=1, k3=1, k4=5, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1)
    >>> settling_bounds(g, d_max=8.0)
    Traceback (most recent call last):
    ...
    ValueError: premise k4 > d_max fails: k4 = 5 m/s², d_max = 8 m/s²
    """
    if hasattr(gains, "gains") and hasattr(gains, "step"):      # a SpeedController
        if observer is None and getattr(gains, "observer", None) is not None:
            observer = gains.observer.gains
        gains = gains.gains
    m = _as_mapping(gains)
    for sym, fld in CONTROLLER_GAIN_FIELDS.items():
        if sym not in m and fld in m:
            m[sym] = m[fld]
    missing = [n for n in CONTROLLER_GAIN_NAMES if n not in m]
    if missing:
        need = ", ".join(CONTROLLER_GAIN_NAMES)
        raise ValueError(f"gains lack {', '.join(missing)} (need {need})")
    g = {n: _scalar(n, m[n]) for n in CONTROLLER_GAIN_NAMES}
    d_max = _scalar("d_max", d_max)
    if not 0.0 < g["alpha0"] < 1.0:
        raise ValueError(f"premise 0 < alpha0 < 1 fails: alpha0 = {g['alpha0']:g}")
    _positive("rho", g["rho"], "")
    T1 = reaching_time_bound(g["k3"], g["k4"], d_max)
    T = sliding_time_bound(g["k1"], g["k2"], g["alpha1"], g["alpha2"])
    T_int = (1.0 / (g["k1"] * (1.0 - g["alpha1"]))
             + 1.0 / (g["k2"] * (g["alpha2"] - 1.0))) / g["rho"]
    obs = _observer_from(m, observer)
    if obs is None:
        if not 0.0 < splitting < 1.0:
            raise ValueError(f"premise 0 < rho < 1 fails (observer splitting constant): "
                             f"rho = {splitting:g}")
        Td, forms, consts = None, {}, {}
    else:
        od = observer_time_bound(obs["beta2"], obs["gamma2"], obs["alpha2"], obs["phi2"],
                                 obs["varphi2"], splitting)
        Td = od["T_d"]
        forms = {k: od[k] for k in ("T_d1", "T_d2", "T_d3")}
        consts = {k: od[k] for k in ("L1", "L2", "L3", "L4")}
        g.update({f"observer_{k}": v for k, v in obs.items()})
    return SettlingBounds(T1, T, T_int, Td, forms, consts, float(splitting), d_max, g)


def design_disturbance(name: str = "fosmc-obs", params=None, observer_gains=None
                       ) -> dict[str, float]:
    """The disturbance bounds the designed gains assume (``elevator_analysis.controllers.gains``).

    ``"fosmc"``: ``d_max = max|D|`` over the paper's trips
    (:func:`~elevator_analysis.controllers.gains.
    disturbance_bound`). ``"fosmc-obs"``: the observer's residual ``d_max = Ḋ_max/α2`` (the
    lag of its linear part), the quantity its ``k4`` was sized on. Both give
    ``theta = Ḋ_max``, the observer's premise ``|Ḋ| ≤ Θ``.

    Parameters
    ----------
    name : {"fosmc-obs", "fosmc"}
        The law whose design assumption is returned.
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    observer_gains : ObserverGains, optional
        Default: the designed ones.

    Returns
    -------
    dict
        ``{"d_max" [m/s²], "theta" [m/s³]}``.

    Examples
    --------
    >>> round(design_disturbance("fosmc")["d_max"], 2)
    31.76
    """
    from elevator_analysis.controllers.gains import default_gains, disturbance_bound

    b = disturbance_bound(params)
    if name == "fosmc":
        return {"d_max": b.d_max, "theta": b.d_rate_max}
    if name != "fosmc-obs":
        raise ValueError(f"name must be 'fosmc-obs' or 'fosmc', got {name!r}")
    og = observer_gains or default_gains()["fosmc-obs"]["observer"]
    lin = _as_mapping(og)["estimate_linear_gain"]
    return {"d_max": b.d_rate_max / float(lin), "theta": b.d_rate_max}
