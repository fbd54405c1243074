"""Benchmark of the identification from ride logs (``ea.identify``, ``ea.identify_frequency``).

Run ``python benchmarks/bench_identify.py`` (about a minute) for a table, ``--json`` for
machine-readable output. Timings on a shared 2-core machine are noisy.

What is measured
----------------
* Time domain: one 10 s trip at 1 kHz from the realistic drive (hidden elevator 10-30 %
  off the nominal, 1 mm/s noise), 6 fields (inertia, both frictions, rope stiffness and
  retardation time, payload) from the nominal elevator: the first call (the NLP built) and
  a second one (built already). Target <= 30 s. Baseline: one 10 s ``simulate`` of the same
  ride in the same process, and the ratio.
* Frequency domain: a 20 s excited ride at inspection speed (PRBS 0.5-40 Hz): Welch
  response and the fit of three fields. Target <= 5 s.
* The accuracy of both against the hidden truth.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import elevator_analysis as ea  # noqa: E402

TRUTH = ea.ElevatorParams(sheave_inertia=31.0, viscous_friction=6.0, coulomb_friction=52.0,
                          rope_axial_stiffness=3.2e7, rope_retardation_time=2.2e-3)


def bench_time_domain() -> dict:
    case = ea.Case("trip", payload=620.0, params=TRUTH, duration=10.0,
                   drive=ea.realistic_drive(), noise=ea.Noise(1e-3, seed=1))
    ctl = ea.controller("fosmc-obs")
    ea.simulate(case, ctl)
    t0 = time.perf_counter()
    run = ea.simulate(case, ctl)
    sim = time.perf_counter() - t0
    log = ea.RideLog.from_result(run, accelerometer=False)
    out = {"simulate_s": sim}
    for label in ("first", "second"):
        t0 = time.perf_counter()
        idf = ea.identify(log)
        out[f"identify_{label}_s"] = time.perf_counter() - t0
    out["iterations"] = idf.settings["ipopt_iter_count"]
    out["identify_over_simulate"] = out["identify_second_s"] / sim
    errors = {}
    for n in idf.names:
        true = case.payload if n.startswith("payload[") else getattr(TRUTH, n)
        errors[n] = idf.estimates[n] / true - 1.0
    out["relative_errors"] = errors
    out["undetermined"] = list(idf.undetermined)
    out["target_s"] = 30.0
    out["pass"] = out["identify_first_s"] <= 30.0
    return out


def bench_frequency() -> dict:
    prof = ea.scurve(distance=13.0, v_max=0.5, a_max=0.5, j_max=1.0)
    e = ea.excitation("prbs", 150.0, (0.5, 40.0), start=4.0, duration=20.0)
    case = ea.Case("excited", payload=620.0, params=TRUTH, profile=prof, duration=24.0,
                   drive=ea.realistic_drive(), noise=ea.Noise(1e-3, seed=2), excitation=e)
    run = ea.simulate(case, ea.controller("pi"))
    k0 = 4000
    log = ea.RideLog(run.t[k0:], run.torque[k0:], run.v_meas[k0:], None, run.x_car[k0:])
    base = ea.ElevatorParams().with_payload(620.0)
    ref = dataclasses.replace(e, start=0.0)
    ea.identify_frequency(log, base, excitation=ref)       # imports scipy.signal
    t0 = time.perf_counter()
    fr = ea.identify_frequency(log, base, excitation=ref)
    wall = time.perf_counter() - t0
    pair = ea.resonance_pair(case.params, float(np.mean(run.x_car[k0:])))
    return {"identify_frequency_s": wall, "target_s": 5.0, "pass": wall <= 5.0,
            "antiresonance_hz": fr.antiresonance_hz, "true_antiresonance_hz":
            pair.antiresonance_hz, "resonance_hz": fr.resonance_hz,
            "true_resonance_hz": pair.resonance_hz,
            "relative_errors": {n: v / getattr(TRUTH, n) - 1.0
                                for n, v in fr.estimates.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    load0 = Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").exists() \
        else "?"
    res = {"load_start": load0, "time_domain": bench_time_domain(),
           "frequency": bench_frequency()}
    res["load_end"] = Path("/proc/loadavg").read_text().split()[0] \
        if Path("/proc/loadavg").exists() else "?"
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    td, fq = res["time_domain"], res["frequency"]
    print(f"load average {res['load_start']} -> {res['load_end']}")
    print(f"time domain, 10 s at 1 kHz, 6 fields: first {td['identify_first_s']:.2f} s, "
          f"second {td['identify_second_s']:.2f} s ({td['iterations']} iterations; "
          f"{td['identify_over_simulate']:.0f}x one simulate of {td['simulate_s'] * 1e3:.1f} "
          f"ms); target <= 30 s: {'met' if td['pass'] else 'NOT met'}")
    for n, e in td["relative_errors"].items():
        print(f"  {n:<28}{e:+.4%}")
    print(f"frequency domain, 20 s: {fq['identify_frequency_s']:.2f} s; target <= 5 s: "
          f"{'met' if fq['pass'] else 'NOT met'}; anti-resonance {fq['antiresonance_hz']:.3f}"
          f" Hz (true {fq['true_antiresonance_hz']:.3f}), resonance {fq['resonance_hz']:.3f} "
          f"Hz (true {fq['true_resonance_hz']:.3f})")
    for n, e in fq["relative_errors"].items():
        print(f"  {n:<28}{e:+.4%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
