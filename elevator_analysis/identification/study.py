"""The identification study: an elevator up to ±30 % off the nominal, logged with the
realistic drive, identified, and its identified model's modes and comparison beside the
true ones (``studies/identification.py``; docs: theory/identification).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from elevator_analysis.identification.fit import DEFAULT_FIT, identify
from elevator_analysis.identification.logs import RideLog
from elevator_analysis.model.params import ElevatorParams

__all__ = ["identification_study", "hidden_elevator", "STUDY_SPREAD"]

STUDY_SPREAD = 0.3
"""The hidden elevator's fitted fields lie within ± this fraction of the nominal."""


def hidden_elevator(seed: int, spread: float = STUDY_SPREAD) -> ElevatorParams:
    """An elevator whose identifiable fields are drawn uniformly within ``± spread`` of the
    nominal (seeded).

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    spread : float
        Largest relative deviation [-], in (0, 0.9].

    Returns
    -------
    ElevatorParams
    """
    rng = np.random.default_rng(seed)
    nominal = ElevatorParams()
    names = [f for f in DEFAULT_FIT if f != "payload"]
    return dataclasses.replace(nominal, **{
        n: getattr(nominal, n) * float(rng.uniform(1 - spread, 1 + spread)) for n in names})


def identification_study(seed: int = 2025, *, payload: float = 650.0, h: float = 1e-3,
                         duration: float = 10.0, controllers=("fosmc-obs", "pismc-obs", "pi"),
                         compare_duration: float = 10.0) -> dict:
    """Identify a hidden elevator from one logged ride and compare its model with the truth.

    The ride is the comfort trip with the realistic drive and 1 mm/s of speed noise, under
    FOSMC + observer; the identification starts from the nominal elevator. Then, on the
    true and on the identified elevator: the modes at the bottom landing and the paper's
    four cases for ``controllers``.

    Parameters
    ----------
    seed : int
        Seed of the hidden elevator and of the noise.
    payload : float
        The logged ride's payload [kg].
    h, duration : float
        Sample period and length of the log [s].
    controllers : sequence of str
        Controllers of the comparison.
    compare_duration : float
        Length of the comparison's runs [s].

    Returns
    -------
    dict
        ``truth``, ``identification`` (the result), ``fields`` (rows: field, true,
        estimate, low, high, inside), ``modes`` (rows: mode, true Hz, identified Hz),
        ``comparison`` (rows: case, controller, true and identified RMSE), and
        ``sentences`` generated from these numbers.
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.model._modal import modal_table
    from elevator_analysis.simulation.cases import Case, Noise, paper_cases
    from elevator_analysis.simulation.comparison import compare
    from elevator_analysis.simulation.drive import realistic_drive
    from elevator_analysis.simulation.simulator import simulate

    truth = hidden_elevator(seed)
    case = Case("logged ride", payload=payload, params=truth, h=h, duration=duration,
                drive=realistic_drive(), noise=Noise(1e-3, seed=seed))
    log = RideLog.from_result(simulate(case, controller("fosmc-obs")), accelerometer=False,
                              name="ride")
    idf = identify(log, drive=realistic_drive())
    fields = []
    for n in idf.names:
        true = payload if n.startswith("payload[") else float(getattr(truth, n))
        lo, hi = idf.intervals[n]
        fields.append({"field": n, "true": true, "estimate": idf.estimates[n], "low": lo,
                       "high": hi, "inside": bool(lo <= true <= hi),
                       "error_percent": 100.0 * (idf.estimates[n] / true - 1.0)})
    ident = dataclasses.replace(idf.params, payload=0.0)
    true_modes = modal_table(truth.with_payload(0.0), 0.0)
    id_modes = modal_table(ident, 0.0)
    modes = [{"mode": a.name, "true_hz": a.frequency_hz, "identified_hz": b.frequency_hz}
             for a, b in zip(true_modes, id_modes, strict=True)
             if np.isfinite(a.frequency_hz) and a.frequency_hz > 0]
    rows = []
    results = {}
    for label, params in (("true", truth), ("identified", ident)):
        cases = paper_cases(h=h, params=params, duration=compare_duration)
        results[label] = compare(cases, tuple(controllers), ride=False)
    for key in results["true"]:
        rows.append({"case": key[0], "controller": key[1],
                     "true_rmse": results["true"][key].metrics["rmse"],
                     "identified_rmse": results["identified"][key].metrics["rmse"]})
    return {"truth": truth, "identification": idf, "fields": fields, "modes": modes,
            "comparison": rows, "sentences": _sentences(fields, modes, rows, idf)}


def _sentences(fields, modes, rows, idf) -> list[str]:
    inside = sum(f["inside"] for f in fields)
    out = [f"{inside} of {len(fields)} identified quantities contain the truth in their "
           f"95 % interval; the largest error is "
           f"{max(fields, key=lambda f: abs(f['error_percent']))['field']} at "
           f"{max(abs(f['error_percent']) for f in fields):.2g} %."]
    if idf.undetermined:
        out.append("Undetermined by the log, kept at the nominal value: "
                   + ", ".join(idf.undetermined) + ".")
    if modes:
        worst = max(modes, key=lambda m: abs(m["identified_hz"] / m["true_hz"] - 1))
        out.append(f"The identified model's modes lie within "
                   f"{100 * abs(worst['identified_hz'] / worst['true_hz'] - 1):.2g} % of the "
                   f"true ones (worst: {worst['mode']}, {worst['identified_hz']:.3f} Hz against "
                   f"{worst['true_hz']:.3f} Hz).")
    same = 0
    by_case: dict = {}
    for r in rows:
        by_case.setdefault(r["case"], []).append(r)
    for rs in by_case.values():
        rank_t = [r["controller"] for r in sorted(rs, key=lambda r: r["true_rmse"])]
        rank_i = [r["controller"] for r in sorted(rs, key=lambda r: r["identified_rmse"])]
        same += rank_t == rank_i
    out.append(f"The controllers rank the same by rim-speed RMSE on the identified and on the "
               f"true elevator in {same} of {len(by_case)} cases.")
    return out
