"""The speed controllers and the observer: their gains, the design procedure and the factory.

- ``registry``: the one list of controllers (``ControllerSpec``, ``CONTROLLER_NAMES``).
- ``gain_classes``: the gains dataclasses of the laws and of the observer.
- ``speed``: ``FOSMC``, ``PISMC``, ``PI``; ``observer``: ``FASMO``; ``factory``:
  ``controller(name)``. These are thin faces: each per-sample law is written once, in
  ``elevator_analysis._kernels``.
- ``gains``: the one design procedure for every controller; ``gain_files``: gain sets
  as files and tables, the stored defaults.
"""


from elevator_analysis._lazy import lazy_exports

# the package's public names, each imported from its module on first use
_EXPORTS = {
    "FOSMCGains": "gain_classes",
    "PISMCGains": "gain_classes",
    "PIGains": "gain_classes",
    "SpeedController": "speed",
    "FOSMC": "speed",
    "PISMC": "speed",
    "PI": "speed",
    "controller": "factory",
    "CONTROLLER_NAMES": "registry",
    "ControllerSpec": "registry",
    "ObserverGains": "gain_classes",
    "FASMO": "observer",
    "PAPER_CASE_LIMITS": "gains",
    "DisturbanceBound": "gains",
    "disturbance_bound": "gains",
    "rope_anti_resonance": "gains",
    "design_gains": "gains",
    "default_gains": "gain_files",
    "gains_table": "gain_files",
    "gains_from_dict": "gain_files",
    "gain_set_to_dict": "gain_files",
    "designed_controllers": "factory",
    "designed_gain_set": "gains",
    "load_gains": "gain_files",
    "save_gains": "gain_files",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
