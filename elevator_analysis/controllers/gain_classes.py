"""The gain dataclasses of the laws and of the observer: fields with units and ranges.

Each field carries its paper symbol, unit and valid range (validated on construction, see
:mod:`._gainbase`); the defaults are the stored designed gains of one controller each
(``FOSMCGains()`` is ``"fosmc"``'s, ``PISMCGains()`` ``"pismc"``'s, ``PIGains()`` ``"pi"``'s
and ``ObserverGains()`` the observer of ``"fosmc-obs"``), written by
:func:`~elevator_analysis.controllers.gains.design_gains` to ``data/default_gains.json``.
This module needs no compiled code, so the controller registry and the command line's
``--help`` import it cheaply.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elevator_analysis.controllers._gainbase import GainsBase, designed_defaults, gain

__all__ = ["FOSMCGains", "PISMCGains", "PIGains", "ObserverGains"]


@dataclass(frozen=True, eq=False)
@designed_defaults("fosmc")
class FOSMCGains(GainsBase):
    """Gains of the fractional-order sliding-mode controller (paper Eq. 53, 57–59).

    Attributes
    ----------
    surface_weight : float
        ``ρ`` [-], > 0: weight of the fractional integral in the surface (the units of
        ``ρ I^{α0} g``, m/s, sit in ``k1`` and ``k2``).
    surface_order : float
        ``α0`` [-], in (0, 1]: order of the Riemann–Liouville integral (scalar only); 1 is
        the integer-order law (the ordinary integral, exactly).
    low_power_gain : float
        ``k1`` [(m/s)^(1−α1)·s^(−α0)], > 0.
    low_power_exponent : float
        ``α1`` [-], in (0, 1).
    high_power_gain : float
        ``k2`` [(m/s)^(1−α2)·s^(−α0)], > 0.
    high_power_exponent : float
        ``α2`` [-], > 1.
    reaching_gain : float
        ``k3`` [(m/s)^(−1/2)·s⁻¹], > 0: gain of ``|s|^{1/2} s`` in the reaching law.
    switching_gain : float
        ``k4`` [m/s²], > 0: gain of ``sgn(s)``; must exceed the disturbance it faces.
    boundary_layer : float
        ``φ`` [m/s], ≥ 0: ``sgn(s)`` → ``sat(s/φ)``; 0 (default) is the paper's ``sgn``.

    Examples
    --------
    >>> FOSMCGains().surface_order
    0.8
    >>> FOSMCGains(high_power_exponent=0.9)
    Traceback (most recent call last):
    ...
    ValueError: high_power_exponent (α2) must be in (1, inf) -, got 0.9
    """

    surface_weight: float = gain("ρ", "-", 0.0, None)
    surface_order: float = gain("α0", "-", 0.0, 1.0, high_inclusive=True)
    low_power_gain: float = gain("k1", "(m/s)^(1-α1)·s^-α0", 0.0, None)
    low_power_exponent: float = gain("α1", "-", 0.0, 1.0)
    high_power_gain: float = gain("k2", "(m/s)^(1-α2)·s^-α0", 0.0, None)
    high_power_exponent: float = gain("α2", "-", 1.0, None)
    reaching_gain: float = gain("k3", "(m/s)^-1/2·s^-1", 0.0, None)
    switching_gain: float = gain("k4", "m/s²", 0.0, None)
    boundary_layer: float = gain("φ", "m/s", 0.0, None, low_inclusive=True)

    def _check_relations(self) -> None:
        if isinstance(self.surface_order, np.ndarray):
            raise ValueError("surface_order (α0) must be a scalar: the fractional operator "
                             "has one order for the whole batch")


@dataclass(frozen=True, eq=False)
@designed_defaults("pismc")
class PISMCGains(GainsBase):
    """Gains of the PI sliding-mode controller (project's form; docs: theory/laws, PISMC).

    Attributes
    ----------
    proportional_gain : float
        ``k_p`` [-], > 0: weight of ``e`` in ``s = k_p e + k_i ∫e dt``.
    integral_gain : float
        ``k_i`` [s⁻¹], > 0. On the surface ``ė = −(k_i/k_p) e``.
    switching_gain : float
        ``K`` [m/s²], > 0: gain of ``sgn(s)``; must exceed ``|D|`` (without observer).
    boundary_layer : float
        ``φ`` [m/s], ≥ 0: ``sgn(s)`` → ``sat(s/φ)``; 0 (default) is pure ``sgn``.
    reaching_gain : float
        ``λ`` [s⁻¹], ≥ 0: gain of the continuous reaching term ``λ s`` (the counterpart of
        FOSMC's ``k3|s|^{1/2}s``); on the nominal model ``ṡ = −k_p(K sat(s/φ) + λ s + D − D̂)``.

    Examples
    --------
    >>> PISMCGains(integral_gain=-1)
    Traceback (most recent call last):
    ...
    ValueError: integral_gain (k_i) must be in (0, inf) s^-1, got -1.0
    """

    proportional_gain: float = gain("k_p", "-", 0.0, None)
    integral_gain: float = gain("k_i", "s^-1", 0.0, None)
    switching_gain: float = gain("K", "m/s²", 0.0, None)
    boundary_layer: float = gain("φ", "m/s", 0.0, None, low_inclusive=True)
    reaching_gain: float = gain("λ", "s^-1", 0.0, None, low_inclusive=True)


@dataclass(frozen=True, eq=False)
@designed_defaults("pi")
class PIGains(GainsBase):
    """Gains of the industrial PI speed controller.

    The law is ``u = (J_eq/R)(a_ref + k_p e + k_i ∫e dt) + T_g(weighed payload)`` on the
    rim-speed error ``e``, with conditional-integration anti-windup.

    Attributes
    ----------
    proportional_gain : float
        ``k_p`` [s⁻¹], > 0: the speed loop's bandwidth on the design model.
    integral_gain : float
        ``k_i`` [s⁻²], ≥ 0.

    Examples
    --------
    >>> PIGains(proportional_gain=10.0).proportional_gain
    10.0
    >>> PIGains(integral_gain=-1)
    Traceback (most recent call last):
    ...
    ValueError: integral_gain (k_i) must be in [0, inf) s^-2, got -1.0
    """

    proportional_gain: float = gain("k_p", "s^-1", 0.0, None)
    integral_gain: float = gain("k_i", "s^-2", 0.0, None, low_inclusive=True)


@dataclass(frozen=True, eq=False)
@designed_defaults("fosmc-obs", "observer")
class ObserverGains(GainsBase):
    """Gains of the FASMO observer (paper Eq. 32–34), each a float or a (B,) array.

    Attributes
    ----------
    error_high_gain : float
        ``β1`` [s⁻¹·(m/s)^(1−ϕ1)], > 0: high-power gain of the auxiliary error loop (32).
    error_low_gain : float
        ``γ1`` [s⁻¹·(m/s)^(1−φ1)], > 0: low-power gain of the auxiliary error loop.
    error_linear_gain : float
        ``α1`` [s⁻¹], > 0: linear gain of the auxiliary error loop.
    error_high_exponent : float
        ``ϕ1`` [-], > 1.
    error_low_exponent : float
        ``φ1`` [-], in (0, 1).
    estimate_high_gain : float
        ``β2`` [s⁻¹·(m/s²)^(1−ϕ2)], > 0: high-power gain of the estimate update (33).
    estimate_low_gain : float
        ``γ2`` [s⁻¹·(m/s²)^(1−φ2)], > 0: low-power gain of the estimate update.
    estimate_linear_gain : float
        ``α2`` [s⁻¹], > 0: linear gain (the observer bandwidth for small errors).
    estimate_high_exponent : float
        ``ϕ2`` [-], > 1.
    estimate_low_exponent : float
        ``φ2`` [-], in (0, 1).
    adaptation_rate : float
        ``ϑ`` [s⁻¹], > 0: rate of the adaptive switching gain, ``Θ̂̇ = ϑ|s_o|`` (34).
    adaptive_gain_initial : float
        ``Θ̂(0)`` [m/s³], ≥ 0.

    The defaults are the project's designed gains for the nominal elevator
    (:func:`elevator_analysis.controllers.gains.design_gains`; the β1, γ1, α1 loop only shapes the
    diagnostic ``e_o``).

    Examples
    --------
    >>> g = ObserverGains()
    >>> g.estimate_high_exponent > 1 > g.estimate_low_exponent
    True
    >>> ObserverGains(estimate_low_exponent=1.2)
    Traceback (most recent call last):
    ...
    ValueError: estimate_low_exponent (φ2) must be in (0, 1) -, got 1.2
    """

    error_high_gain: float = gain("β1", "s^-1·(m/s)^(1-ϕ1)", 0.0, None)
    error_low_gain: float = gain("γ1", "s^-1·(m/s)^(1-φ1)", 0.0, None)
    error_linear_gain: float = gain("α1", "s^-1", 0.0, None)
    error_high_exponent: float = gain("ϕ1", "-", 1.0, None)
    error_low_exponent: float = gain("φ1", "-", 0.0, 1.0)
    estimate_high_gain: float = gain("β2", "s^-1·(m/s²)^(1-ϕ2)", 0.0, None)
    estimate_low_gain: float = gain("γ2", "s^-1·(m/s²)^(1-φ2)", 0.0, None)
    estimate_linear_gain: float = gain("α2", "s^-1", 0.0, None)
    estimate_high_exponent: float = gain("ϕ2", "-", 1.0, None)
    estimate_low_exponent: float = gain("φ2", "-", 0.0, 1.0)
    adaptation_rate: float = gain("ϑ", "s^-1", 0.0, None)
    adaptive_gain_initial: float = gain("Θ̂(0)", "m/s³", 0.0, None, low_inclusive=True)
