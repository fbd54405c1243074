"""The cases of the Pareto tuning: the training set the tuner sees and the held-out set
it reports on.

Examples
--------
>>> [c.payload for c in training_cases(h=2e-3, duration=1.0)]
[160.0, 800.0, 1440.0, 800.0]
"""

from __future__ import annotations

__all__ = ["training_cases", "heldout_cases"]

_TRAINING = (  # payload [kg], profile, noise sd [m/s], external step torque [N·m]
    (160.0, "comfort", 1e-3, 0.0),
    (800.0, "comfort", 2e-3, 0.0),
    (1440.0, "comfort", 1e-3, 0.0),
    (800.0, "fast", 2e-3, 0.0),
)
_HELDOUT = (
    (0.0, "comfort", 1e-3, 0.0),        # the paper's case 1
    (325.0, "comfort", 1e-3, 0.0),      # case 2
    (325.0, "fast", 1e-3, 0.0),         # case 3
    (1300.0, "fast", 1e-3, 0.0),        # case 4
    # a step external torque of 300 N·m (3 sd of the sweep's distribution) from mid-ride:
    # disturbance rejection, what an observer is for, on a payload the training never saw
    (1000.0, "fast", 1e-3, 300.0),
    # a 3 mm/s sensor, noisier than any training case: what soft layers and high gains do
    # with noise
    (650.0, "comfort", 3e-3, 0.0),
)


def _cases(spec, h: float, duration: float, params, tag: str, seed0: int) -> list:
    import dataclasses

    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.sweep import nominal_case

    base = params or ElevatorParams()
    out = []
    for i, (payload, profile, noise, ext) in enumerate(spec):
        case = nominal_case(base, payload, profile, h=h, duration=duration, noise_std=noise,
                            noise_seed=seed0 + i, external_torque=ext)
        name = f"{tag}-{payload:g}kg-{profile}-noise{noise * 1e3:g}mm" + (
            f"-step{ext:g}Nm" if ext else "")
        out.append(dataclasses.replace(case, name=name))
    return out


def training_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Training set: 160, 800, 1440 kg comfort and 800 kg fast, noise 1 or 2 mm/s.

    All start from rest at brake release (no pre-torque), so the gravity imbalance hits the
    loop at the first sample.
    """
    return _cases(_TRAINING, h, duration, params, "train", 3000)


def heldout_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Held-out set: the paper's four cases (0, 325 kg comfort; 325, 1300 kg fast) with
    1 mm/s noise, plus 1000 kg fast with a 300 N·m step external torque from mid-ride
    (disturbance rejection) and 650 kg comfort with a 3 mm/s sensor (noise sensitivity).
    Their noise sequences differ from the training cases'."""
    return _cases(_HELDOUT, h, duration, params, "heldout", 4000)
