"""Cost and accuracy of the fractional operators (``elevator_analysis.fractional.operators``).

Run ``python benchmarks/bench_fractional.py`` (3-6 minutes on 2 busy cores) for a table,
``--json`` for machine-readable output, ``--quick`` for N = 10^4 only.

What is measured
----------------
* Offline ``integral``/``derivative`` (gl, cq2, cq3): accuracy on ``I^0.5 t^2`` on [0, 10]
  at h = 1e-3 (target: max relative error <= 1e-6) and on ``I^0.7 e^-t``,
  ``D^0.3 e^-t`` against Mittag-Leffler; wall time for N = 10^4, 10^5 and B = 1, 1000.
  Offline N = 10^5 x B = 1000 is timed on 50 columns and scaled by 20 (the input alone is
  800 MB); marked ``x``.
* Streaming ``FractionalOperator`` for the controller's pair (alpha0 = 0.7):
  ``I^0.7`` (order -0.7) and ``D^0.3`` (order 0.3), methods soe, full, short (memory 1 s),
  N = 10^4 and 10^5 steps, B = 1 and 1000. Error (on B = 1; batch columns are bit-identical
  to single runs) = max over steps of ``|y - y_full| / (h^-g sum_k |w_k||x_{n-k}|)`` (the
  tolerance's own measure) and of ``|y - y_full| / max|y_full|``. Times marked ``x`` are
  extrapolated: full memory at B = 1000 (O(N^2)) from its measured cost per step and per
  history sample (c N^2 / 2), short memory at B = 1000 from its first 10^4 steps (constant
  cost per step). The full-memory extrapolation is measured at n ~ 2000, where the history
  still fits in cache; it *underestimates*: checked once at N = 10^4, B = 1000, a real run
  took 32 s against 20-23 s extrapolated. The soe speedups are therefore lower bounds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scipy.signal import fftconvolve  # noqa: E402
from scipy.special import gamma as gamma_fn  # noqa: E402

from elevator_analysis.fractional._offline import gl_weights  # noqa: E402
from elevator_analysis.fractional.operators import (  # noqa: E402
    FractionalOperator,
    derivative,
    integral,
    mittag_leffler,
)

H = 1e-3


def _signal(n: int, b: int) -> np.ndarray:
    """Deterministic test signals: sine mixtures with column-dependent phase, plus offset."""
    t = np.arange(n)[:, None] * H
    ph = np.linspace(0.0, 2.0, b)[None, :]
    return 0.5 + np.sin(3.0 * t + ph) + 0.3 * np.cos(17.0 * t + 2 * ph)


def offline_accuracy() -> list[dict]:
    rows = []
    t = np.arange(10_001) * H
    exact = gamma_fn(3) / gamma_fn(3.5) * t**2.5
    tt = np.arange(2001) * H
    ref_i = tt**0.7 * mittag_leffler(-tt, 1.0, 1.7)
    ref_d = tt[100:] ** -0.3 * mittag_leffler(-tt[100:], 1.0, 0.7)
    for m in ("gl", "cq2", "cq3"):
        y = integral(t**2, H, 0.5, m)
        yi = integral(np.exp(-tt), H, 0.7, m)
        yd = derivative(np.exp(-tt), H, 0.3, m)[100:]
        rows.append(
            {
                "method": m,
                "I0.5_t2_max_pointwise_rel": float(np.max(np.abs(y[1:] - exact[1:]) / exact[1:])),
                "I0.5_t2_max_rel_to_max": float(np.max(np.abs(y - exact)) / exact.max()),
                "I0.7_exp_max_rel_to_max": float(np.max(np.abs(yi - ref_i)) / ref_i.max()),
                "D0.3_exp_t>=0.1_max_rel_to_max": float(
                    np.max(np.abs(yd - ref_d)) / np.abs(ref_d).max()
                ),
            }
        )
    return rows


def _best_time(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def offline_cost(sizes) -> list[dict]:
    rows = []
    for n in sizes:
        for b in (1, 1000):
            extrap = n * b > 2e7
            bb = 50 if extrap else b
            x = _signal(n, bb)
            if b == 1:
                x = x[:, 0]
            for m in ("gl", "cq2", "cq3"):
                integral(x[:16], H, 0.7, m)  # warm the weight cache for nothing but imports
                dt = _best_time(lambda m=m, x=x: integral(x, H, 0.7, m), 1 if extrap else 3)
                rows.append(
                    {"method": m, "N": n, "B": b, "seconds": dt * (b / bb), "extrapolated": extrap}
                )
    return rows


def _scale(order: float, x: np.ndarray) -> np.ndarray:
    """``h^-g sum_k |w_k| |x_{n-k}|`` (FFT; a normaliser only, its round-off is harmless)."""
    w = np.abs(gl_weights(order, x.shape[0])) * H ** (-order)
    return fftconvolve(np.abs(x), w, mode="full")[: x.shape[0]]


def _run(op: FractionalOperator, x: np.ndarray, steps: int | None = None) -> tuple:
    """Step ``op`` through ``x`` (scalars fed as Python floats); keep outputs for 1-D ``x``.

    A batch input is used cyclically (its rows repeat) so that no N x 1000 array is needed;
    batch outputs are not kept (only timing matters there).
    """
    steps = x.shape[0] if steps is None else steps
    if x.ndim == 1:
        vals = x.tolist()
        out = [0.0] * steps
        t0 = time.perf_counter()
        for i in range(steps):
            out[i] = op.step(vals[i])
        return np.array(out), time.perf_counter() - t0
    rows = x.shape[0]
    t0 = time.perf_counter()
    for i in range(steps):
        op.step(x[i % rows])
    return None, time.perf_counter() - t0


def _full_cost_per_sample(order: float, x: np.ndarray) -> float:
    """Seconds per (step x history sample) of "full": best of 4 blocks of 50 steps near 2000."""
    op = FractionalOperator(order, H, "full")
    _run(op, x, 1800)
    best = np.inf
    for block in range(4):
        t0 = time.perf_counter()
        for i in range(1800 + 50 * block, 1850 + 50 * block):
            op.step(x[i])
        best = min(best, (time.perf_counter() - t0) / (50 * (1825 + 50 * block)))
    return best


def _timed_run(order: float, method: str, x: np.ndarray, steps: int | None = None) -> tuple:
    """``_run`` on a fresh operator; best of 3 when the run is short (< 20 000 steps)."""
    steps = x.shape[0] if steps is None else steps
    best, out = np.inf, None
    for _ in range(3 if steps < 20_000 else 1):
        out, dt = _run(FractionalOperator(order, H, method, memory=1.0), x, steps)
        best = min(best, dt)
    return out, best


def streaming(sizes) -> list[dict]:
    """Errors on one signal (B = 1) against "full"; times for B = 1 and B = 1000.

    A batch column is bit-identical to the single run of that column (tested), so the
    B = 1000 errors are those of B = 1 and are not recomputed.
    """
    rows = []
    for n in sizes:
        x1 = _signal(n, 1)[:, 0]
        xb = _signal(10_000, 1000)  # used cyclically
        for order in (-0.7, 0.3):
            full_ref, t_full = _timed_run(order, "full", x1)
            scale = _scale(order, x1)
            errs, times = {"full": (0.0, 0.0)}, {}
            n_exp = {}
            for method in ("soe", "short"):
                op = FractionalOperator(order, H, method, memory=1.0)
                y, times[method, 1] = _timed_run(order, method, x1)
                errs[method] = (
                    float(np.max(np.abs(y - full_ref) / scale)),
                    float(np.max(np.abs(y - full_ref)) / np.abs(full_ref).max()),
                )
                n_exp[method] = op.n_exp
                # batch of 1000: soe fully; short (O(memory) per step) on 10^4 steps, scaled
                steps = n if method == "soe" else min(n, 10_000)
                _, dt = _timed_run(order, method, xb, steps)
                times[method, 1000] = (dt * n / steps, steps < n)
            times["full", 1] = (t_full, False)
            times["full", 1000] = (_full_cost_per_sample(order, xb) * n * n / 2, True)
            times["soe", 1] = (times["soe", 1], False)
            times["short", 1] = (times["short", 1], False)
            for b in (1, 1000):
                for method in ("soe", "full", "short"):
                    sec, extrap = times[method, b]
                    row = {
                        "order": order,
                        "N": n,
                        "B": b,
                        "method": method,
                        "seconds": sec,
                        "extrapolated": extrap,
                        "err_rel_abs_sum": errs[method][0],
                        "err_rel_max": errs[method][1],
                        "n_exp": n_exp.get(method, 0),
                    }
                    if method == "soe":
                        row["speedup_vs_full"] = times["full", b][0] / sec
                    rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print JSON instead of tables")
    ap.add_argument("--quick", action="store_true", help="N = 10^4 only")
    args = ap.parse_args(argv)
    sizes = (10_000,) if args.quick else (10_000, 100_000)
    acc = offline_accuracy()
    cost = offline_cost(sizes)
    stream = streaming(sizes)
    if args.json:
        print(json.dumps({"offline_accuracy": acc, "offline_cost": cost, "streaming": stream},
                         indent=1))
        return 0
    print("Offline accuracy (h = 1e-3)")
    keys = list(acc[0])[1:]
    print(f"{'method':7s} " + " ".join(f"{k:>30s}" for k in keys))
    for r in acc:
        print(f"{r['method']:7s} " + " ".join(f"{r[k]:30.2e}" for k in keys))
    print("\nOffline cost, I^0.7 [s]  (x = extrapolated from 50 columns)")
    for r in cost:
        mark = "x" if r["extrapolated"] else " "
        print(f"{r['method']:5s} N={r['N']:>7d} B={r['B']:>5d} {r['seconds']:10.4f}{mark}")
    print("\nStreaming, controller pair alpha0 = 0.7, h = 1 ms  (x = extrapolated)")
    print(
        f"{'order':>6s} {'N':>7s} {'B':>5s} {'method':6s} {'seconds':>10s} {'us/step':>9s} "
        f"{'err/abs-sum':>12s} {'err/max':>10s} {'m':>3s} {'speedup':>8s}"
    )
    for r in stream:
        mark = "x" if r["extrapolated"] else " "
        sp = f"{r['speedup_vs_full']:8.0f}" if "speedup_vs_full" in r else ""
        print(
            f"{r['order']:6.1f} {r['N']:7d} {r['B']:5d} {r['method']:6s} {r['seconds']:10.3f}"
            f"{mark}{r['seconds'] / r['N'] * 1e6:9.1f} {r['err_rel_abs_sum']:12.2e} "
            f"{r['err_rel_max']:10.2e} {r['n_exp']:3d} {sp}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
