"""Uncertain parameters of a Monte Carlo sweep: named distributions and seeded sampling.

A :class:`Distribution` is one of

- ``uniform(lo, hi)``: uniform on ``[lo, hi]``;
- ``normal(mean, sd)`` or ``normal(mean, sd, lo, hi)``: normal, truncated to ``[lo, hi]``
  (default ``mean ± 3 sd``);
- ``lognormal(median, sigma)``: ``median · exp(sigma · N(0, 1))``, ``sigma`` the log-sd;
- ``fixed(value)``: always ``value``.

:class:`Uncertainty` groups one distribution per uncertain quantity of the elevator and its
case (payload, rope EA, rope retardation time, sheave inertia J, viscous friction H, Coulomb
friction, external torque, sensor noise), each documented with its unit.

Sampling is deterministic **per run index**: run ``i`` of seed ``s`` draws from
``numpy.random.default_rng([s, i])``, and every parameter consumes exactly one uniform draw in
a fixed order that is transformed by the distribution's inverse CDF. Run ``i``'s parameters
therefore do not depend on how runs are split into chunks, on the executor, on the number of
runs, or on whether a sweep was resumed: this is what makes local and Dask results
bit-identical and ``--resume`` exact.

Examples
--------
>>> u = Uncertainty()
>>> s = sample_runs(3, seed=1, uncertainty=u)
>>> s["run"].tolist()
[0, 1, 2]
>>> bool(np.all(s["payload"] == sample_runs([1, 2, 0], seed=1)["payload"][[2, 0, 1]]))
True
>>> parse_distribution("uniform(0, 1600)")
Distribution(kind='uniform', args=(0.0, 1600.0))
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.special import ndtr, ndtri

__all__ = [
    "Distribution",
    "Uncertainty",
    "parse_distribution",
    "sample_runs",
    "PARAMETER_UNITS",
    "uniform",
    "normal",
    "lognormal",
    "fixed",
]

_U_MIN = 2.0**-53   # uniforms are clipped to [_U_MIN, 1 - _U_MIN]: finite inverse CDFs
_KINDS = {"uniform": (2, 2), "normal": (2, 4), "lognormal": (2, 2), "fixed": (1, 1)}


@dataclass(frozen=True)
class Distribution:
    """A one-dimensional distribution sampled through its inverse CDF.

    Parameters
    ----------
    kind : {"uniform", "normal", "lognormal", "fixed"}
        Family.
    args : tuple of float
        ``uniform``: (lo, hi); ``normal``: (mean, sd[, lo, hi]) truncated to [lo, hi]
        (default mean ± 3 sd); ``lognormal``: (median, sigma) with sigma the standard
        deviation of the logarithm; ``fixed``: (value,). Units are those of the parameter.

    Raises
    ------
    ValueError
        Unknown kind, wrong number of arguments or inconsistent arguments.

    Examples
    --------
    >>> d = Distribution("uniform", (2.0, 4.0))
    >>> float(d.ppf(np.array([0.5]))[0])
    3.0
    >>> str(d)
    'uniform(2, 4)'
    """

    kind: str
    args: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"unknown distribution {self.kind!r}; choose from "
                             f"{sorted(_KINDS)}")
        args = tuple(float(a) for a in self.args)
        lo_n, hi_n = _KINDS[self.kind]
        if not lo_n <= len(args) <= hi_n:
            raise ValueError(f"{self.kind} takes {lo_n}-{hi_n} arguments, got {len(args)}")
        if not all(math.isfinite(a) for a in args):
            raise ValueError(f"{self.kind} arguments must be finite, got {args}")
        if self.kind == "uniform" and not args[0] <= args[1]:
            raise ValueError(f"uniform(lo, hi) needs lo <= hi, got {args}")
        if self.kind == "normal":
            if args[1] < 0:
                raise ValueError(f"normal sd must be >= 0, got {args[1]}")
            if len(args) == 2:
                args = (*args, args[0] - 3 * args[1], args[0] + 3 * args[1])
            elif len(args) == 3:
                raise ValueError("normal takes (mean, sd) or (mean, sd, lo, hi)")
            if not args[2] <= args[0] <= args[3]:
                raise ValueError(f"normal truncation [lo, hi] must contain the mean, got {args}")
        if self.kind == "lognormal" and (args[0] <= 0 or args[1] < 0):
            raise ValueError(f"lognormal needs median > 0 and sigma >= 0, got {args}")
        object.__setattr__(self, "args", args)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF: map uniforms ``u`` in (0, 1) to samples (vectorised).

        Parameters
        ----------
        u : numpy.ndarray
            Uniform samples, each in (0, 1).

        Returns
        -------
        numpy.ndarray
            Samples of this distribution, in the parameter's unit, the shape of ``u``.
        """
        u = np.asarray(u, dtype=float)
        a = self.args
        if self.kind == "uniform":
            return a[0] + (a[1] - a[0]) * u
        if self.kind == "fixed":
            return np.full_like(u, a[0])
        if self.kind == "lognormal":
            return a[0] * np.exp(a[1] * ndtri(u))
        mean, sd, lo, hi = a
        if sd == 0:
            return np.full_like(u, mean)
        p_lo, p_hi = ndtr((lo - mean) / sd), ndtr((hi - mean) / sd)
        return np.clip(mean + sd * ndtri(p_lo + u * (p_hi - p_lo)), lo, hi)

    @property
    def support(self) -> tuple[float, float]:
        """Smallest and largest value that :func:`sample_runs` can draw."""
        a = self.args
        if self.kind == "uniform":
            return a[0], a[1]
        if self.kind == "normal":
            return a[2], a[3]
        if self.kind == "lognormal":
            lo, hi = self.ppf(np.array([_U_MIN, 1.0 - _U_MIN]))
            return float(lo), float(hi)
        return a[0], a[0]

    def __str__(self) -> str:
        return f"{self.kind}({', '.join(f'{a:g}' for a in self.args)})"


def uniform(lo: float, hi: float) -> Distribution:
    """Uniform distribution on ``[lo, hi]``."""
    return Distribution("uniform", (lo, hi))


def normal(mean: float, sd: float, lo: float | None = None, hi: float | None = None
           ) -> Distribution:
    """Normal ``N(mean, sd²)`` truncated to ``[lo, hi]`` (default ``mean ± 3 sd``)."""
    if lo is None and hi is None:
        return Distribution("normal", (mean, sd))
    lo = mean - 3 * sd if lo is None else lo
    hi = mean + 3 * sd if hi is None else hi
    return Distribution("normal", (mean, sd, lo, hi))


def lognormal(median: float, sigma: float) -> Distribution:
    """Log-normal with the given median and log-standard-deviation ``sigma``."""
    return Distribution("lognormal", (median, sigma))


def fixed(value: float) -> Distribution:
    """A fixed value (a degenerate distribution)."""
    return Distribution("fixed", (value,))


_SPEC = re.compile(r"^\s*([A-Za-z_]\w*)\s*\((.*)\)\s*$")


def parse_distribution(text: str, key: str | None = None) -> Distribution:
    """Parse ``"uniform(0, 1600)"``-style text (also a bare number, meaning fixed).

    Parameters
    ----------
    text : str
        Distribution text.
    key : str, optional
        Parameter name, used in the error message.

    Returns
    -------
    Distribution
        The parsed distribution.

    Raises
    ------
    ValueError
        Naming the key and the unknown distribution or malformed text.

    Examples
    --------
    >>> parse_distribution("normal(25, 1.25)")
    Distribution(kind='normal', args=(25.0, 1.25, 21.25, 28.75))
    >>> parse_distribution("40")
    Distribution(kind='fixed', args=(40.0,))
    """
    where = f" for {key}" if key else ""
    try:
        return fixed(float(text))
    except ValueError:
        pass
    m = _SPEC.match(str(text))
    if not m:
        raise ValueError(f"cannot parse distribution{where}: {text!r} "
                         "(expected e.g. uniform(lo, hi))")
    kind, body = m.group(1).lower(), m.group(2)
    if kind not in _KINDS:
        raise ValueError(f"unknown distribution {m.group(1)!r}{where}; choose from "
                         f"{sorted(_KINDS)}")
    try:
        args = tuple(float(a) for a in body.split(",")) if body.strip() else ()
    except ValueError:
        raise ValueError(f"distribution arguments{where} must be numbers, got {text!r}"
                         ) from None
    try:
        return Distribution(kind, args)
    except ValueError as exc:
        raise ValueError(f"bad distribution{where}: {exc}") from None


def _param(default: Distribution, unit: str, doc: str, low: float, high: float):
    return field(default=default, metadata={"unit": unit, "doc": doc, "low": low, "high": high})


PARAMETER_UNITS: dict[str, str] = {}


@dataclass(frozen=True)
class Uncertainty:
    """Distributions of the uncertain quantities of a Monte Carlo run.

    Every field is a :class:`Distribution` (or text such as ``"uniform(0, 1600)"``, parsed on
    construction). The plant of each run uses the sampled values; the controllers keep their
    nominal design model (docs: theory/model, The nominal elevator), so parameter errors act
    as disturbance.

    Attributes
    ----------
    payload : Distribution
        Load in the car [kg]; default ``uniform(0, 1600)`` (empty to rated load).
        Valid support [0, 25000]; each run's elevator further checks it against its own
        limit of 125 % of the rated load.
    rope_axial_stiffness : Distribution
        Rope ``EA`` [N]; default ``normal(3.8e7, 3.8e6)`` (± 10 % sd, truncated at ± 3 sd):
        rope modulus and wear scatter.
    rope_retardation_time : Distribution
        Kelvin–Voigt retardation time ``τ_r`` [s]; default ``lognormal(1.7e-3, 0.3)``.
    sheave_inertia : Distribution
        Sheave and rotor inertia ``J`` [kg·m²]; default ``normal(25, 1.25)`` (5 % sd).
    viscous_friction : Distribution
        Viscous friction ``H`` [N·m·s/rad]; default ``uniform(4, 12)``.
    coulomb_friction : Distribution
        Coulomb friction ``T_c`` [N·m]; default ``uniform(20, 80)``.
    external_torque : Distribution
        Amplitude of a step external torque ``T_ext`` on the sheave [N·m], applied from the
        middle of the run; default ``normal(0, 100)`` (truncated at ± 300).
    noise_std : Distribution
        Standard deviation of white speed-sensor noise [m/s]; default ``uniform(0, 2e-3)``.

    Examples
    --------
    >>> u = Uncertainty().with_overrides({"payload": "fixed(325)"})
    >>> str(u.payload)
    'fixed(325)'
    >>> Uncertainty().with_overrides({"payload": "weird(1,2)"})
    Traceback (most recent call last):
    ...
    ValueError: unknown distribution 'weird' for payload; choose from ['fixed', \
'lognormal', 'normal', 'uniform']
    """

    payload: Distribution = _param(uniform(0.0, 1600.0), "kg", "load in the car",
                                   0.0, 25000.0)
    rope_axial_stiffness: Distribution = _param(normal(3.8e7, 3.8e6), "N", "rope EA",
                                                1e5, 1e10)
    rope_retardation_time: Distribution = _param(lognormal(1.7e-3, 0.3), "s",
                                                 "rope retardation time tau_r", 0.0, 1.0)
    sheave_inertia: Distribution = _param(normal(25.0, 1.25), "kg·m²", "sheave inertia J",
                                          1e-3, 1e4)
    viscous_friction: Distribution = _param(uniform(4.0, 12.0), "N·m·s/rad",
                                            "viscous friction H", 0.0, 1e4)
    coulomb_friction: Distribution = _param(uniform(20.0, 80.0), "N·m",
                                            "Coulomb friction T_c", 0.0, 1e4)
    external_torque: Distribution = _param(normal(0.0, 100.0), "N·m",
                                           "step external torque amplitude", -1e5, 1e5)
    noise_std: Distribution = _param(uniform(0.0, 2e-3), "m/s", "speed-sensor noise sd",
                                     0.0, 1.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, Distribution):
                value = parse_distribution(str(value), f.name)
                object.__setattr__(self, f.name, value)
            lo, hi = value.support
            md = f.metadata
            if lo < md["low"] or hi > md["high"]:
                raise ValueError(f"{f.name} distribution {value} must stay within "
                                 f"[{md['low']:g}, {md['high']:g}] {md['unit']}")

    @classmethod
    def names(cls) -> list[str]:
        """Names of the uncertain quantities, in sampling order."""
        return [f.name for f in fields(cls)]

    @classmethod
    def around(cls, params) -> Uncertainty:
        """The default spreads centred on another elevator's nominal values.

        Payload ``uniform(0, Q)``; ``EA`` normal with 10 % sd; ``τ_r`` lognormal with
        σ = 0.3; ``J`` normal with 5 % sd; ``H`` uniform in [0.5 H, 1.5 H]; ``T_c`` uniform in
        [0.5 T_c, 2 T_c]; external torque and sensor noise as the defaults. For the nominal
        elevator this is exactly ``Uncertainty()``.

        Parameters
        ----------
        params : ElevatorParams
            The elevator whose nominal values the spreads are centred on.

        Returns
        -------
        Uncertainty
            The spreads.

        Examples
        --------
        >>> from elevator_analysis.model.params import ElevatorParams
        >>> Uncertainty.around(ElevatorParams()) == Uncertainty()
        True
        """
        ea, tau, J = (params.rope_axial_stiffness, params.rope_retardation_time,
                      params.sheave_inertia)
        H, Tc = params.viscous_friction, params.coulomb_friction
        return cls(payload=uniform(0.0, params.rated_load),
                   rope_axial_stiffness=normal(ea, 0.1 * ea),
                   rope_retardation_time=lognormal(tau, 0.3) if tau > 0 else fixed(0.0),
                   sheave_inertia=normal(J, 0.05 * J),
                   viscous_friction=uniform(0.5 * H, 1.5 * H) if H > 0 else fixed(0.0),
                   coulomb_friction=uniform(0.5 * Tc, 2.0 * Tc) if Tc > 0 else fixed(0.0))

    def with_overrides(self, overrides: Mapping[str, str | Distribution]) -> Uncertainty:
        """Copy with some distributions replaced; unknown keys raise ``ValueError``.

        Parameters
        ----------
        overrides : mapping of str to str or Distribution
            Parameter names to distributions (text as :func:`parse_distribution` reads it).

        Returns
        -------
        Uncertainty
            The copy.
        """
        unknown = [k for k in overrides if k not in self.names()]
        if unknown:
            raise ValueError(f"unknown uncertain parameter(s) {unknown}; choose from "
                             f"{self.names()}")
        parsed = {k: v if isinstance(v, Distribution) else parse_distribution(str(v), k)
                  for k, v in overrides.items()}
        return dataclasses.replace(self, **parsed)

    def describe(self) -> list[dict]:
        """Rows ``{"name", "distribution", "unit", "meaning"}`` for a report table.

        Returns
        -------
        list of dict
            One row per uncertain parameter.
        """
        return [{"name": f.name, "distribution": str(getattr(self, f.name)),
                 "unit": f.metadata["unit"], "meaning": f.metadata["doc"]}
                for f in fields(self)]

    def to_dict(self) -> dict[str, str]:
        """``{name: "kind(args)"}`` at full precision (round-trips exactly through
        :meth:`with_overrides`; ``str()`` of a distribution rounds for display).

        Returns
        -------
        dict of str to str
            Parameter name to distribution text.
        """
        out = {}
        for f in fields(self):
            d = getattr(self, f.name)
            out[f.name] = f"{d.kind}({', '.join(repr(float(a)) for a in d.args)})"
        return out


PARAMETER_UNITS.update({f.name: f.metadata["unit"] for f in fields(Uncertainty)})


def sample_runs(runs: int | Iterable[int], seed: int, uncertainty: Uncertainty | None = None
                ) -> dict[str, np.ndarray]:
    """Sample the uncertain parameters of the given runs.

    Parameters
    ----------
    runs : int or iterable of int
        Number of runs ``n`` (runs ``0 … n-1``) or explicit run indices (≥ 0).
    seed : int
        Sweep seed (≥ 0).
    uncertainty : Uncertainty, optional
        Distributions (default :class:`Uncertainty`).

    Returns
    -------
    dict of str to ndarray
        ``"run"`` (int64), one float array per uncertain parameter (units in
        :data:`PARAMETER_UNITS`), and ``"noise_seed"`` (int64, the seed of run i's sensor
        noise). Run ``i`` always gets the same values for the same seed.

    Raises
    ------
    ValueError
        ``n <= 0``, a negative run index or a negative seed.

    Examples
    --------
    >>> s = sample_runs(2, seed=0)
    >>> sorted(s)[:3]
    ['coulomb_friction', 'external_torque', 'noise_seed']
    """
    if isinstance(runs, int | np.integer):
        if runs <= 0:
            raise ValueError(f"number of runs must be > 0, got {runs}")
        idx = np.arange(int(runs), dtype=np.int64)
    else:
        idx = np.asarray(list(runs), dtype=np.int64)
        if idx.size and idx.min() < 0:
            raise ValueError(f"run indices must be >= 0, got {int(idx.min())}")
    if int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a whole number >= 0, got {seed!r}")
    unc = uncertainty or Uncertainty()
    names = unc.names()
    u = np.empty((idx.size, len(names)))
    noise_seed = np.empty(idx.size, dtype=np.int64)
    for j, run in enumerate(idx):
        rng = np.random.default_rng([int(seed), int(run)])
        u[j] = rng.random(len(names))
        noise_seed[j] = rng.integers(0, 2**62)
    u = np.clip(u, _U_MIN, 1.0 - _U_MIN)   # keep the inverse CDFs finite
    out: dict[str, np.ndarray] = {"run": idx}
    for k, name in enumerate(names):
        out[name] = getattr(unc, name).ppf(u[:, k])
    out["noise_seed"] = noise_seed
    return out
