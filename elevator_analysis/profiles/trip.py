"""The trip an elevator runs: its rated speed, acceleration and jerk limits and the travel.

:class:`Trip` is the part of a configuration that says how the elevator moves (the
``[trip]`` table of a TOML configuration, :mod:`elevator_analysis.config`). Its defaults
are the paper's comfort trip (Eq. 68: 2.5 m/s, 1.2 m/s², 1.0 m/s³ over 13.2075 m) and,
scaled from it by the paper's ratios, its fast trip (Eq. 69: 4 m/s, 1.5 m/s², 1.3 m/s³
over about 18.98 m). The default trip gives the paper's literal profiles; any other trip
gives the continuous minimum-time S-curves of its limits
(:func:`~elevator_analysis.profiles.reference.scurve`), which is what the paper's rounded
formulas approximate (docs: theory/profiles, Your elevator's trip).

Examples
--------
>>> Trip().profile("comfort").name
'paper comfort'
>>> t = Trip(rated_speed=1.6, distance=12.0)
>>> t.fast_speed, round(t.profile("comfort").duration, 3), t.run_duration
(2.56, 10.033, 11.5)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from elevator_analysis.errors import check_range
from elevator_analysis.profiles.reference import LIMIT_RANGES

__all__ = ["Trip", "PAPER_FAST_DISTANCE", "TRIP_NAMES", "TRIP_FIELDS"]

TRIP_NAMES = ("comfort", "fast")
"""The two trips of a :class:`Trip`, the names of the paper's profiles."""

PAPER_FAST_DISTANCE = 18.980864865516665
"""Travel [m] of the paper's fast profile, Eq. (69): the exact integral of its literal
formulas (``paper_profile("fast").distance``)."""

_PAPER_COMFORT = (2.5, 1.2, 1.0, 13.2075)
_PAPER_FAST = (4.0, 1.5, 1.3, PAPER_FAST_DISTANCE)
_COMFORT = ("rated_speed", "acceleration", "jerk", "distance")
_FAST = ("fast_speed", "fast_acceleration", "fast_jerk", "fast_distance")
_PAPER_RUN = 10.0          # s, the paper's runs
_PAPER_DWELL = 1.434       # s at rest after arrival in the paper's runs (10 s - 8.566 s)

# field: (the limit of profiles.reference.LIMIT_RANGES it is, its meaning)
_LIMITS = {
    "rated_speed": ("v_max", "rated speed, the comfort trip's top speed"),
    "acceleration": ("a_max", "acceleration limit of the comfort trip"),
    "jerk": ("j_max", "jerk limit of the comfort trip"),
    "distance": ("distance", "travel of the comfort trip"),
    "comfort_limit": ("a_max", "largest car acceleration of an optimised profile"),
    "fast_speed": ("v_max", "top speed of the fast trip"),
    "fast_acceleration": ("a_max", "acceleration limit of the fast trip"),
    "fast_jerk": ("j_max", "jerk limit of the fast trip"),
    "fast_distance": ("distance", "travel of the fast trip"),
}
# field: (unit, low, high, low inclusive, meaning)
_RANGES = {name: (*LIMIT_RANGES[limit], meaning) for name, (limit, meaning) in _LIMITS.items()}


@dataclass(frozen=True)
class Trip:
    """Rated speed, limits and travel of the elevator's two trips, comfort and fast.

    Parameters
    ----------
    rated_speed : float
        Rated speed [m/s], the comfort trip's top speed, in [1e-3, 50]; default 2.5.
    acceleration : float
        Acceleration limit of the comfort trip [m/s²], in [1e-3, 50]; default 1.2.
    jerk : float
        Jerk limit of the comfort trip [m/s³], in [1e-3, 500]; default 1.0.
    distance : float
        Travel of the comfort trip [m], in (0, 1e4]; default 13.2075 (about four floors).
    comfort_limit : float
        Largest car acceleration [m/s²] an optimised profile may have (the passengers'
        comfort limit), in [1e-3, 50]; default 1.5.
    fast_speed, fast_acceleration, fast_jerk, fast_distance : float, optional
        The fast trip's top speed [m/s], acceleration [m/s²], jerk [m/s³] and travel [m],
        same ranges. Default: the comfort trip's times the paper's ratios, 4/2.5 = 1.6,
        1.5/1.2 = 1.25, 1.3/1.0 = 1.3 and 18.98/13.2075 = 1.437.

    Raises
    ------
    ValueError
        A value out of range, naming the field, its unit and its range.

    Examples
    --------
    >>> Trip().is_paper, Trip(rated_speed=1.6).is_paper
    (True, False)
    >>> Trip(jerk=0.0)
    Traceback (most recent call last):
    ...
    ValueError: jerk must be in [0.001, 500] m/s³, got 0.0
    """

    rated_speed: float = _PAPER_COMFORT[0]
    acceleration: float = _PAPER_COMFORT[1]
    jerk: float = _PAPER_COMFORT[2]
    distance: float = _PAPER_COMFORT[3]
    comfort_limit: float = 1.5
    fast_speed: float | None = None
    fast_acceleration: float | None = None
    fast_jerk: float | None = None
    fast_distance: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:               # a fast-trip value: the comfort one scaled
                i = _FAST.index(f.name)
                comfort = tuple(getattr(self, n) for n in _COMFORT)
                value = _PAPER_FAST[i] if comfort == _PAPER_COMFORT else \
                    comfort[i] * _PAPER_FAST[i] / _PAPER_COMFORT[i]
            unit, low, high, low_inclusive, _ = _RANGES[f.name]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{f.name} must be a number [{unit}], got {value!r}")
            object.__setattr__(self, f.name, check_range(f.name, value, unit, low, high,
                                                         low_inclusive=low_inclusive))

    @property
    def is_paper(self) -> bool:
        """Whether this is the paper's trip (its profiles are the literal Eq. 68/69)."""
        return self == Trip()

    def limits(self, name: str = "comfort") -> dict[str, float]:
        """``{"distance", "v_max", "a_max", "j_max"}`` of one trip.

        Parameters
        ----------
        name : {"comfort", "fast"}
            The trip.

        Returns
        -------
        dict of str to float
            Travel [m], top speed [m/s], acceleration [m/s²] and jerk [m/s³].

        Examples
        --------
        >>> Trip().limits("fast")["v_max"]
        4.0
        """
        if name == "comfort":
            v = (self.distance, self.rated_speed, self.acceleration, self.jerk)
        elif name == "fast":
            v = (self.fast_distance, self.fast_speed, self.fast_acceleration, self.fast_jerk)
        else:
            raise ValueError(f"trip must be one of {list(TRIP_NAMES)}, got {name!r}")
        return dict(zip(("distance", "v_max", "a_max", "j_max"), v, strict=True))

    @property
    def run_duration(self) -> float:
        """Simulated time [s] of a run on either trip: the paper's 10 s, or the longer
        trip's arrival plus the paper's 1.434 s at rest, rounded up to 0.5 s when that is
        longer."""
        if self.is_paper:
            return _PAPER_RUN
        from elevator_analysis.profiles.reference import min_time

        arrival = max(min_time(**self.limits(n)) for n in TRIP_NAMES)
        return max(_PAPER_RUN, math.ceil(2.0 * (arrival + _PAPER_DWELL)) / 2.0)

    def profile(self, name: str = "comfort"):
        """The reference profile of one trip, on ``[0, run_duration]``.

        Parameters
        ----------
        name : {"comfort", "fast"}
            The trip.

        Returns
        -------
        Profile
            The paper's literal profile for the paper's trip (:func:`paper_profile`), else
            the minimum-time S-curve of the trip's limits, named ``"comfort trip"`` or
            ``"fast trip"``.

        Examples
        --------
        >>> round(Trip(rated_speed=1.0).profile("comfort").limits()["max_velocity"], 6)
        1.0
        """
        from elevator_analysis.profiles.reference import paper_profile, scurve

        limits = self.limits(name)                  # checks the name
        if self.is_paper:
            return paper_profile(name)
        return scurve(**limits, t_end=self.run_duration).renamed(f"{name} trip")

    def to_dict(self) -> dict[str, float]:
        """Every field [SI units], the fast trip's as computed.

        Returns
        -------
        dict of str to float
            Field name to value.
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __repr__(self) -> str:
        return (f"Trip({self.rated_speed:g} m/s, {self.acceleration:g} m/s², "
                f"{self.jerk:g} m/s³ over {self.distance:g} m; fast {self.fast_speed:g} m/s "
                f"over {self.fast_distance:.4g} m)")


TRIP_FIELDS = dict(_RANGES)
"""Each field of :class:`Trip`: ``(unit, low, high, low included, meaning)``."""
