"""Reference profiles: the paper's S-curves, 7-segment S-curves, ride quality and the CasADi
profile optimisers.

- ``reference``: ``Profile``, ``paper_profile``, ``scurve``, ``min_time``.
- ``ride``: ISO 18738-style ride quality.
- ``optimal`` and ``flexible``: minimum-time, minimum-jerk and rope-aware trips (CasADi, IPOPT).
"""


from elevator_analysis._lazy import lazy_exports

# each public name and the submodule it comes from, imported on first use
_EXPORTS = {
    "Profile": "reference",
    "paper_profile": "reference",
    "scurve": "reference",
    "min_time": "reference",
    "scurve_regime": "reference",
    "RideQuality": "reference",
    "ride_quality": "reference",
    "PAPER_PROFILES": "reference",
    "SAMPLE_UNITS": "reference",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
