"""Fractional calculus: offline Riemann–Liouville operators, the streaming sum-of-exponentials
operator and Oustaloup filters.

- ``operators``: ``integral``, ``derivative``, ``FractionalOperator`` (its step is a compiled
  kernel), ``mittag_leffler`` and the Oustaloup front-ends.
- ``_offline``: the offline quadrature kernels; ``oustaloup``: the filters' accuracy.
"""


from elevator_analysis._lazy import lazy_exports

# each public name and the submodule it comes from, imported on first use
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


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
