"""Reference profiles: the paper's S-curves, 7-segment S-curves, ride quality and the CasADi
profile optimisers.

- ``reference``: ``Profile``, ``paper_profile``, ``scurve``, ``min_time``.
- ``ride``: ISO 18738-style ride quality.
- ``optimal`` and ``flexible``: minimum-time, minimum-jerk and rope-aware trips (CasADi, IPOPT).
"""


# the names of the former module of this name, imported on first use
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


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(_EXPORTS)
