r"""The runs of the Pareto tuning: the elevators the tuner trains on, the checks of its
robustness constraint, the held-out set it reports on, and the budgets fixed before it runs.

Training (:func:`training_cases`)
    :data:`TRAINING_DRAWS` elevators drawn from :class:`~elevator_analysis.Uncertainty`
    as a Latin hypercube (each quantity's draws one in each of as many equal-probability
    strata; around the nominal elevator: payload, rope EA and retardation time, sheave inertia,
    friction, a step external torque from mid-ride, sensor noise), each on the drive as
    built (:func:`~elevator_analysis.realistic_drive`: encoder, current-loop lag, one
    sample of delay) with a load-weighing error drawn uniformly within
    ±:data:`WEIGHING_ERROR` of the rated load. Draw ``i`` rides the comfort profile for
    even ``i`` and the fast profile for odd ``i``. The draws are seeded
    (:data:`TRAINING_SEED`), so every controller and every candidate meets the same
    elevators and the same noise (common random numbers).
Robustness (:func:`robustness_cases`)
    Each training run again with one more sample of computation delay, and each with its
    rope EA and sheave inertia at one corner of their uncertainty ranges (the supports'
    ends), the four corners taken in turn (draw ``i`` at corner ``i mod 4``), so every
    corner meets two elevators.
Held out (:func:`heldout_cases`)
    The paper's four cases plus a step external torque and a noisier sensor, on the ideal
    or on the realistic drive; none is a training elevator.
Monte Carlo (:func:`monte_carlo_cases`)
    Fresh draws made as the training draws, with another seed: the out-of-spec rate of a
    chosen point.
Budgets (:func:`torque_budgets`)
    :data:`BUDGET_FACTORS` times the mean torque total variation of the ideal feed-forward
    torque of the reference on the training elevators, a number that no tuning result
    enters (docs: theory/laws, equal freedoms).

Examples
--------
>>> cases = training_cases(h=2e-3, duration=1.0)
>>> len(cases), cases[0].drive.delay_samples, abs(cases[0].drive.load_weighing_error) <= 0.05
(8, 1, True)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

__all__ = ["TRAINING_DRAWS", "TRAINING_SEED", "MONTE_CARLO_SEED", "WEIGHING_ERROR",
           "BUDGET_FACTORS", "training_cases", "robustness_cases", "heldout_cases",
           "monte_carlo_cases", "feedforward_torque_variation", "torque_budgets"]

TRAINING_DRAWS = 8
"""Elevators each candidate is run on (parameter draws of the training set)."""

TRAINING_SEED = 3000
"""Seed of the training draws (the same for every controller, candidate and level)."""

MONTE_CARLO_SEED = 5000
"""Seed of the Monte Carlo draws of a chosen point (none is a training draw)."""

WEIGHING_ERROR = 0.05
"""Half-width of the load-weighing error drawn per run [fraction of the rated load]."""

BUDGET_FACTORS = (10.0, 30.0, 100.0)
"""The torque-variation budgets as multiples of the ideal feed-forward's torque variation:
one decade above the effort the reference itself needs, half a decade more, two decades."""

_HELDOUT = (  # payload [kg], profile, noise sd [m/s], external step torque [N·m]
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


def _drawn(n: int, seed: int, h: float, duration: float, params, tag: str, trip=None
           ) -> list:
    """``n`` elevators drawn from the uncertainty around ``params``, on the realistic drive
    with a drawn weighing error; draw ``i`` on the comfort (even) or fast (odd) trip of
    ``trip`` (default the paper's)."""
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip
    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep_spec import SweepSpec, build_cases
    from elevator_analysis.simulation.drive import realistic_drive

    base = params or ElevatorParams()
    trip = trip or Trip()
    unc = Uncertainty.around(base)
    rng = np.random.default_rng(int(seed))
    # a Latin hypercube: each quantity's n draws fall one in each of n equal-probability
    # strata (in a random order), so eight draws already span empty to rated car
    names = [*unc.names(), "load_weighing_error"]
    strata = np.array([rng.permutation(n) for _ in names]).T          # (n, quantities)
    u = np.clip((strata + rng.random(strata.shape)) / n, 2.0 ** -53, 1.0 - 2.0 ** -53)
    samples = {"run": np.arange(n), "noise_seed": rng.integers(0, 2 ** 62, n)}
    for k, name in enumerate(unc.names()):
        samples[name] = getattr(unc, name).ppf(u[:, k])
    w = WEIGHING_ERROR * (2.0 * u[:, -1] - 1.0)        # uniform in ±WEIGHING_ERROR
    out = []
    for i in range(n):
        profile = "comfort" if i % 2 == 0 else "fast"
        one = {k: v[i:i + 1] for k, v in samples.items()}
        spec = SweepSpec(profile=profile, h=h, duration=duration, params=base, trip=trip)
        case = build_cases(spec, one)[0]
        drive = dataclasses.replace(realistic_drive(), load_weighing_error=float(w[i]))
        out.append(dataclasses.replace(
            case, name=f"{tag}{i}-{case.payload:.0f}kg-{profile}", drive=drive))
    return out


def training_cases(h: float = 1e-3, duration: float = 10.0, params=None,
                   draws: int = TRAINING_DRAWS, trip=None) -> list:
    """The training runs (module docstring): ``draws`` elevators on the realistic drive.

    Parameters
    ----------
    h, duration : float
        Sample period and run length [s].
    params : ElevatorParams, optional
        The nominal elevator the draws are centred on.
    draws : int
        Number of elevators, ≥ 1.
    trip : Trip, optional
        The trips the runs ride (default the paper's profiles).

    Returns
    -------
    list of Case
        The same cases for the same arguments (seeded).

    Examples
    --------
    >>> [c.profile.name for c in training_cases(h=2e-3, duration=1.0)][:2]
    ['paper comfort', 'paper fast']
    """
    if int(draws) != draws or draws < 1:
        raise ValueError(f"draws must be a whole number >= 1, got {draws!r}")
    return _drawn(int(draws), TRAINING_SEED, h, duration, params, "train", trip)


def monte_carlo_cases(runs: int, h: float = 1e-3, duration: float = 10.0, params=None,
                      trip=None) -> list:
    """Fresh elevators drawn as the training ones (on the same ``trip``), with
    :data:`MONTE_CARLO_SEED`.

    Examples
    --------
    >>> len(monte_carlo_cases(3, h=2e-3, duration=1.0))
    3
    """
    if int(runs) != runs or runs < 1:
        raise ValueError(f"runs must be a whole number >= 1, got {runs!r}")
    return _drawn(int(runs), MONTE_CARLO_SEED, h, duration, params, "mc", trip)


def robustness_cases(train: Sequence, params=None) -> list:
    """The runs of the robustness constraint for training runs ``train`` (module docstring):
    each with one more sample of delay, then each at a corner of (rope EA, sheave inertia),
    the ends of their ranges in the uncertainty around the nominal elevator ``params``.

    Examples
    --------
    >>> rob = robustness_cases(training_cases(h=2e-3, duration=1.0))
    >>> len(rob), rob[0].drive.delay_samples
    (16, 2)
    """
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.distributions import Uncertainty

    out = []
    for c in train:
        drive = dataclasses.replace(c.drive, delay_samples=c.drive.delay_samples + 1)
        out.append(dataclasses.replace(c, name=c.name + "-delay+1", drive=drive))
    unc = Uncertainty.around(params or ElevatorParams())
    ea_lo, ea_hi = unc.rope_axial_stiffness.support
    j_lo, j_hi = unc.sheave_inertia.support
    corners = ((ea_lo, j_lo), (ea_lo, j_hi), (ea_hi, j_lo), (ea_hi, j_hi))
    for i, c in enumerate(train):
        ea, J = corners[i % 4]
        params = dataclasses.replace(c.params, rope_axial_stiffness=float(ea),
                                     sheave_inertia=float(J))
        out.append(dataclasses.replace(c, name=f"{c.name}-EA{ea:.3g}-J{J:.4g}",
                                       params=params))
    return out


def heldout_cases(h: float = 1e-3, duration: float = 10.0, params=None,
                  drive: str = "ideal", trip=None) -> list:
    """Held-out set: the paper's four cases (0, 325 kg comfort; 325, 1300 kg fast) with
    1 mm/s noise, plus 1000 kg fast with a 300 N·m step external torque from mid-ride
    (disturbance rejection) and 650 kg comfort with a 3 mm/s sensor (noise sensitivity),
    on the ``"ideal"`` drive or the ``"realistic"`` one (its +5 % weighing error), each on
    the comfort or fast trip of ``trip`` (default the paper's profiles).

    Examples
    --------
    >>> [c.drive.delay_samples for c in heldout_cases(2e-3, 1.0, drive="realistic")][:2]
    [1, 1]
    """
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.sweep_spec import nominal_case
    from elevator_analysis.simulation.drive import drive_by_name

    the_drive = drive_by_name(drive)
    base = params or ElevatorParams()
    out = []
    for i, (payload, profile, noise, ext) in enumerate(_HELDOUT):
        case = nominal_case(base, payload, profile, h=h, duration=duration, noise_std=noise,
                            noise_seed=4000 + i, external_torque=ext, trip=trip)
        name = f"heldout-{payload:g}kg-{profile}-noise{noise * 1e3:g}mm" + (
            f"-step{ext:g}Nm" if ext else "") + ("" if drive == "ideal" else f"-{drive}")
        out.append(dataclasses.replace(case, name=name, drive=the_drive))
    return out


def feedforward_torque_variation(case) -> float:
    r"""Torque total variation [N·m] of the ideal feed-forward of a case's reference.

    ``T_ff(t) = (J_eq/R) a_ref + (H/R) v_ref + T_c sgn(v_ref) + T_g(x_ref)`` on the case's
    true elevator (rigid, every mass known), ``Σ |T_ff(t_{k+1}) − T_ff(t_k)|`` over its
    samples: the effort a perfect model would spend on the ride itself.

    Examples
    --------
    >>> from elevator_analysis.simulation.cases import Case
    >>> round(feedforward_torque_variation(Case(duration=10.0)) / 1e3, 1)
    4.1
    """
    from elevator_analysis.controllers.information import nominal_model

    p = case.params
    t = case.times
    a = case.profile.acceleration(t)
    v = case.profile.velocity(t)
    x = case.profile.position(t)
    ideal = dataclasses.replace(case, drive=type(case.drive)())   # exact weighing
    inv_b = float(nominal_model(p, "weighing", p.payload, [ideal], 1).inv_b[0])
    R = p.sheave_radius
    T = (inv_b * a + p.viscous_friction / R * v + p.coulomb_friction * np.sign(v)
         + p.gravity_torque_at(x))
    return float(np.sum(np.abs(np.diff(T))))


def torque_budgets(cases: Sequence, factors: Sequence[float] = BUDGET_FACTORS
                   ) -> list[float]:
    """The torque-variation budgets [N·m]: ``factors`` times the mean
    :func:`feedforward_torque_variation` of ``cases`` (the training runs).

    Examples
    --------
    >>> b = torque_budgets(training_cases(h=2e-3, duration=10.0))
    >>> [round(x / b[0], 6) for x in b]
    [1.0, 3.0, 10.0]
    """
    if not cases:
        raise ValueError("torque_budgets needs at least one case")
    base = float(np.mean([feedforward_torque_variation(c) for c in cases]))
    return [float(f) * base for f in factors]
