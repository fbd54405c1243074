"""Fractional calculus: offline Riemann–Liouville operators, the streaming sum-of-exponentials
operator and Oustaloup filters.

- ``operators``: ``integral``, ``derivative``, ``FractionalOperator`` (its step is a compiled
  kernel), ``mittag_leffler`` and the Oustaloup front-ends.
- ``_offline``: the offline quadrature kernels; ``oustaloup``: the filters' accuracy.
"""


# the names of the former module of this name, imported on first use
_EXPORTS = {
    "integral": "operators",
    "derivative": "operators",
    "FractionalOperator": "operators",
    "mittag_leffler": "operators",
    "oustaloup": "operators",
    "refined_oustaloup": "operators",
    "oustaloup_accuracy": "operators",
    "oustaloup_state_space": "operators",
    "OFFLINE_METHODS": "operators",
    "STREAMING_METHODS": "operators",
    "OustaloupAccuracy": "oustaloup",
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
