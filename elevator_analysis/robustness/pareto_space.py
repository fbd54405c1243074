r"""The search space of the Pareto tuning: one rule for every controller.

Each controller is tuned by **one** rule, so that the comparison tests the paper's ranking
instead of assuming it (docs: theory/laws, equal freedoms).

The search space (:data:`SEARCH_SPACE`, one table for every controller)
-----------------------------------------------------------------------
- **Loop gains.** Every positive loop gain listed for a controller is searched log-uniformly
  within a factor :data:`SEARCH_FACTOR` (30) of its designed value (designed for the tuned
  elevator and trip: the stored defaults for the nominal one; at an information level
  other than ``"paper"`` down to ``g0/(30 r)`` instead, with ``r = J_n/J`` of the level,
  :func:`inertia_ratio`: the designed gains are for the paper's model ``b = R/J``, and the
  same torque loop on a model that knows the inertia ``J_n`` needs gains ``r`` times
  smaller)
  (:func:`elevator_analysis.controllers.gains.design_gains`): ``ln g ∈ [ln(g0/30), ln(30·g0)]``. A
  gain
  whose designed value is 0 (a term the design procedure leaves off) is centred instead on
  the design's fast rate ``N·ω_c`` (:data:`elevator_analysis.controllers.gains.SEPARATION` times the
  design bandwidth), the rate the procedure gives FOSMC's reaching law and the observer.
- **Boundary layer.** Every sliding-mode law's ``boundary_layer`` φ [m/s] is searched by one
  decision variable ``x = log10 φ`` uniform on ``[log10 φ_lo − 1, log10 φ_hi]`` with
  ``(φ_lo, φ_hi) =`` :data:`BOUNDARY_LAYER_RANGE` ``= (1e-5, 0.3)`` m/s; below
  ``log10 φ_lo`` the layer **snaps to 0**, the paper's sign switching. So one decade of the
  variable (about 18 % of its range) is pure ``sgn``, the rest soft layers from 10 µm/s
  (narrower than any sampled chattering band here) to 0.3 m/s (wider than the largest).
- **Observer.** For the observer variants (``"fosmc-obs"``, ``"pismc-obs"``) the gains of
  the observer's estimate update, α2 (``estimate_linear_gain``), β2
  (``estimate_high_gain``), γ2 (``estimate_low_gain``) and the adaptation rate ϑ
  (``adaptation_rate``), are tuned by the same loop-gain rule, the same for both (docs:
  theory/fair, the observer's gains).
- **Fixed.** Exponents, the fractional order α0, the auxiliary loop's gains α1, β1, γ1
  (they shape only the diagnostic ``e_o``, never ``D̂``, so the ride does not depend on
  them) and Θ̂(0) keep their designed values. A gain that only rescales the
  sliding variable is fixed, because it adds no freedom once the others are free: FOSMC's
  ρ (``ρ g = ρ k1 sig + ρ k2 sig``) and PISMC's ``k_p`` (``s`` scaled by ``k_p`` is the
  same law with φ and λ rescaled).

The searched fields are each controller's registry entry
(:data:`~elevator_analysis.controllers.registry.REGISTRY`, ``search``); the registry checks
that they are fields of its gains. The procedure that searches them is
:func:`~elevator_analysis.robustness.pareto_tuner.tune_pareto`.

Examples
--------
>>> [d.name for d in search_space("pismc").dims][:2]
['integral_gain', 'reaching_gain']
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from elevator_analysis.controllers import registry

__all__ = ["SEARCH_SPACE", "SEARCH_FACTOR", "BOUNDARY_LAYER_RANGE", "SearchDim", "SearchSpace",
           "inertia_ratio", "search_space", "search_space_table"]

SEARCH_FACTOR = 30.0
"""Every tuned loop gain is searched in ``[g0 / 30, 30 · g0]`` (log-uniform) around its
designed value ``g0``."""

BOUNDARY_LAYER_RANGE = (1e-5, 0.3)
"""``(φ_lo, φ_hi)`` [m/s] of the soft boundary layers searched; one more decade below φ_lo
snaps to φ = 0 (sign switching)."""

# ----------------------------------------------------------------- the declared table
# kind: "loop" (log-uniform within SEARCH_FACTOR of the designed value) or "layer" (φ rule)
SEARCH_SPACE: Mapping[str, tuple[str, ...]] = registry.by_name("search")
"""Fields searched per controller (the registry's ``search``; names as
:func:`~elevator_analysis.controllers.factory.controller` accepts them). ``boundary_layer``
follows the φ rule, every other field the loop-gain rule (module docstring)."""


@dataclass(frozen=True)
class SearchDim:
    """One decision variable.

    Attributes
    ----------
    name, symbol, unit : str
        Gain field, its paper symbol and unit.
    designed : float
        Designed value (the default of ``controller(name)``).
    kind : {"loop", "layer"}
        Loop-gain rule or boundary-layer rule.
    low, high : float
        Bounds of the decision variable (``ln g`` for "loop", ``log10 φ`` for "layer").
    centre : float
        The value the loop-gain range is centred on (``designed`` unless that is 0).
    """

    name: str
    symbol: str
    unit: str
    designed: float
    kind: str
    low: float
    high: float
    centre: float

    def value(self, x: np.ndarray) -> np.ndarray:
        """Gain value(s) of decision variable value(s) ``x``."""
        x = np.asarray(x, dtype=float)
        if self.kind == "layer":
            return np.where(x < math.log10(BOUNDARY_LAYER_RANGE[0]), 0.0, 10.0 ** x)
        return np.exp(x)

    def encode(self, value: float) -> float:
        """Decision variable of a gain value (φ = 0, or a loop gain designed as 0, maps to
        the bottom of the range)."""
        if value <= 0:
            return self.low
        if self.kind == "layer":
            return float(np.clip(math.log10(value), self.low, self.high))
        return float(np.clip(math.log(value), self.low, self.high))

    def range_text(self) -> str:
        """The search range in words, with units."""
        if self.kind == "layer":
            lo, hi = BOUNDARY_LAYER_RANGE
            return f"0 (sgn) or {lo:g}–{hi:g} {self.unit}, log-uniform"
        return f"{math.exp(self.low):.4g}–{math.exp(self.high):.4g} {self.unit}, log-uniform"


@dataclass(frozen=True)
class SearchSpace:
    """A controller's decision variables (:func:`search_space`).

    Attributes
    ----------
    controller : str
    dims : tuple of SearchDim
    defaults : dict
        Every gain ``controller(name)`` accepts, at its designed value.
    """

    controller: str
    dims: tuple[SearchDim, ...]
    defaults: dict

    def gains(self, x: np.ndarray) -> list[dict[str, float]]:
        """Full gain dicts (defaults with the searched fields set) of rows of ``x``."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        vals = [d.value(x[:, i]) for i, d in enumerate(self.dims)]
        out = []
        for r in range(x.shape[0]):
            g = dict(self.defaults)
            g.update({d.name: float(v[r]) for d, v in zip(self.dims, vals, strict=True)})
            out.append(g)
        return out

    def designed_x(self) -> np.ndarray:
        """Decision vector of the designed gains."""
        return np.array([d.encode(d.designed) for d in self.dims])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector."""
        return (np.array([d.low for d in self.dims]), np.array([d.high for d in self.dims]))


def _accepted_gains(name: str, params=None, trip=None) -> tuple[dict, dict]:
    """Every gain ``controller(name)`` accepts at its value designed for ``params`` and
    ``trip`` (the stored defaults for the nominal elevator on the paper's trip), and their
    metadata."""
    import dataclasses

    from elevator_analysis.controllers.factory import controller, designed_controllers
    from elevator_analysis.controllers.gains import designed_gain_set

    if (params is None and trip is None) or name not in designed_gain_set():
        ctrl = controller(name)
    else:
        ctrl = designed_controllers(params, [name], trip=trip)[name]
    values: dict[str, float] = {}
    meta: dict[str, Mapping] = {}
    blocks = [ctrl.gains]
    obs = getattr(ctrl, "observer", None)
    if obs is not None and getattr(obs, "gains", None) is not None:
        blocks.append(obs.gains)
    for block in blocks:
        for f in dataclasses.fields(block):
            v = getattr(block, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)):
                continue                    # only numeric gains are searched and stored
            values[f.name] = float(v)
            meta[f.name] = f.metadata
    return values, meta


def _fast_rate() -> float:
    """``N·ω_c`` [s⁻¹] of the design procedure (the centre of a gain designed as 0)."""
    from elevator_analysis.controllers.gains import SEPARATION, default_gains

    return SEPARATION * float(default_gains()["pismc"]["gains"].integral_gain)


def inertia_ratio(information: str = "paper", params=None) -> float:
    """``r = J_n / J`` [-]: the nominal inertia of an information level over the sheave's,
    at the design payload (half the rated load; 1 at ``"paper"``).

    The designed gains are acceleration-level gains for the paper's model ``b = R/J``; a law
    at a level with ``J_n`` applies ``J_n/R`` per unit of acceleration, so the same torque
    loop on the same elevator needs gains ``r`` times smaller. The search range of every
    loop gain reaches that far down (module docstring).

    Examples
    --------
    >>> inertia_ratio("paper"), round(inertia_ratio("weighing"), 2)
    (1.0, 10.73)
    """
    from elevator_analysis.controllers.information import (
        check_design_payload,
        check_level,
        nominal_model,
    )
    from elevator_analysis.model.params import ElevatorParams

    if check_level(information) == "paper":
        return 1.0
    p = params or ElevatorParams()
    m_d = check_design_payload(p, None)
    return float(nominal_model(p, "nominal", m_d, None, 1).inv_b[0] * p.control_gain)


def search_space(name: str, information: str = "paper", params=None, trip=None
                 ) -> SearchSpace:
    """The decision variables of controller ``name`` by the one rule (module docstring).

    Parameters
    ----------
    name : str
        A controller name of :data:`SEARCH_SPACE`.
    information : {"paper", "nominal", "weighing"}
        The information level: every loop gain's range reaches down by
        :func:`inertia_ratio` more (the same factor for every controller).
    params : ElevatorParams, optional
        The nominal elevator of that ratio, and the one the designed gains are designed
        for (:func:`~elevator_analysis.controllers.factory.designed_controllers`).
    trip : Trip, optional
        The trips the designed gains are designed for (default the paper's).

    Returns
    -------
    SearchSpace
        Its dimensions (log-scaled bounds around the designed gains).

    Raises
    ------
    ValueError
        ``name`` is not a registered controller.

    Examples
    --------
    >>> sp = search_space("fosmc")
    >>> d = sp.dims[0]; d.name, round(math.exp(d.high) / d.designed, 6)
    ('low_power_gain', 30.0)
    """
    registry.spec(name)
    values, meta = _accepted_gains(name, params, trip)
    down = math.log(inertia_ratio(information, params))
    dims = []
    for field_name in SEARCH_SPACE[name]:
        md = meta[field_name]
        g0 = values[field_name]
        if field_name == "boundary_layer":
            lo, hi = BOUNDARY_LAYER_RANGE
            dims.append(SearchDim(field_name, md.get("symbol", "φ"), md.get("unit", "m/s"),
                                  g0, "layer", math.log10(lo) - 1.0, math.log10(hi), g0))
            continue
        centre = g0 if g0 > 0 else _fast_rate()
        c = math.log(centre)
        dims.append(SearchDim(field_name, md.get("symbol", ""), md.get("unit", ""), g0,
                              "loop", c - math.log(SEARCH_FACTOR) - down,
                              c + math.log(SEARCH_FACTOR), centre))
    return SearchSpace(name, tuple(dims), values)


def search_space_table(names: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Rows ``{"controller", "gain", "symbol", "unit", "designed", "range"}`` of the search
    spaces (for the docs and the report).

    Examples
    --------
    >>> rows = search_space_table(["pismc"])
    >>> rows[0]["gain"], rows[0]["designed"]
    ('integral_gain', 7.972)
    """
    rows = []
    for name in (names or SEARCH_SPACE):
        for d in search_space(name).dims:
            rows.append({"controller": name, "gain": d.name, "symbol": d.symbol,
                         "unit": d.unit, "designed": d.designed, "range": d.range_text()})
    return rows
