"""The speed controllers and the observer: their gains, the design procedure and the factory.

- ``speed``: ``FOSMC``, ``PISMC``, ``PI``, ``controller(name)``; ``observer``: ``FASMO``.
  These are thin faces: each per-sample law is written once, in ``elevator_analysis._kernels``.
- ``gains``: the one design procedure for every controller, gain files.
"""


from elevator_analysis._lazy import lazy_exports

# the names of the former module of this name, imported on first use
_EXPORTS = {
    "FOSMCGains": "speed",
    "PISMCGains": "speed",
    "PIGains": "speed",
    "SpeedController": "speed",
    "FOSMC": "speed",
    "PISMC": "speed",
    "PI": "speed",
    "controller": "factory",
    "CONTROLLER_NAMES": "speed",
    "ObserverGains": "observer",
    "FASMO": "observer",
    "PAPER_CASE_LIMITS": "gains",
    "DisturbanceBound": "gains",
    "disturbance_bound": "gains",
    "rope_anti_resonance": "gains",
    "design_gains": "gains",
    "default_gains": "gains",
    "gains_table": "gains",
    "gains_from_dict": "gains",
    "gain_set_to_dict": "gains",
    "designed_controllers": "factory",
    "designed_gain_set": "gains",
    "load_gains": "gains",
    "save_gains": "gains",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
