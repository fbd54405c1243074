"""``elevator-analysis bounds`` and ``fixed-time``: the fixed-time bounds and their experiment.

Examples
--------
.. code-block:: bash

    elevator-analysis bounds                      # T1, T, T_d for the designed FOSMC + FASMO
    elevator-analysis bounds --controller fosmc --d-max 30 --json
    elevator-analysis bounds --lyapunov-starts 0  # formulas only, no IPOPT check
    elevator-analysis fixed-time --json           # {"bound": s, "points": [...], ...}
    elevator-analysis fixed-time --quick
    elevator-analysis bounds --config my_elevator.toml --lyapunov-starts 0
"""

from __future__ import annotations

import argparse
import signal
from contextlib import contextmanager
from pathlib import Path

from elevator_analysis.cli._common import (
    MAX_SEED,
    check_plot,
    positive_float,
    print_json,
    progress,
    ranged,
)
from elevator_analysis.cli._config import add_config_argument, configured

__all__ = ["register", "run_bounds", "run_fixed_time", "MAX_LYAPUNOV_STARTS", "THETA_MAX"]

#: Upper limit of ``--lyapunov-starts`` (each start is one IPOPT solve of a few seconds;
#: 8 inequalities × 200 starts is already well over an hour).
MAX_LYAPUNOV_STARTS = 200
#: Upper limit of ``--theta`` [m/s³]: 350× the design's |dD/dt| bound (28.8 m/s³). At the
#: limit every Lyapunov margin is finite; at 1e308 the observer margins are NaN.
THETA_MAX = 1e4
#: Upper limit of ``--points`` of ``fixed-time``.
MAX_POINTS = 200
#: Upper limit of ``--d-max`` [m/s²]: about 300 times FOSMC's design bound (31.8 m/s²)
#: and far beyond what the drive's torque limit could reject (the bounds grow without
#: limit in d_max).
D_MAX_MAX = 1e4


_VERDICT = {True: "holds", False: "VIOLATED", None: "undecided"}


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``bounds`` and ``fixed-time`` to the top-level sub-parsers."""
    p = sub.add_parser(
        "bounds", help="fixed-time bounds T1, T, T_d of FOSMC + FASMO (Eq. 50-62)",
        description="Reaching-time (Eq. 62), sliding-time (Eq. 55) and observer (Eq. 52) "
                    "bounds for the designed gains, re-derived from Lemma 3, and a multistart "
                    "IPOPT check of the Lyapunov inequalities on the CasADi closed loop.")
    p.add_argument("--controller", choices=["fosmc-obs", "fosmc"], default="fosmc-obs",
                   help="gain set (default fosmc-obs)")
    p.add_argument("--d-max", type=ranged(float, 0.0, D_MAX_MAX, " m/s^2",
                                           low_inclusive=True), default=None, metavar="M/S2",
                   help=f"disturbance bound on ds/dt [m/s^2], in [0, {D_MAX_MAX:g}] (default: "
                        "the design's, observer residual for fosmc-obs, max |D| for fosmc)")
    p.add_argument("--splitting", type=positive_float, default=0.5, metavar="RHO",
                   help="splitting constant rho in (0, 1) of Eq. 45-47 (default 0.5)")
    p.add_argument("--theta", type=ranged(float, 0.0, THETA_MAX, " m/s^3"), default=None,
                   metavar="M/S3",
                   help=f"assumed bound of |dD/dt| [m/s^3] for the observer check, in "
                        f"(0, {THETA_MAX:g}] (default: the design's)")
    p.add_argument("--lyapunov-starts", type=ranged(int, 0, MAX_LYAPUNOV_STARTS, "",
                                                     low_inclusive=True),
                   default=6, metavar="N",
                   help=f"IPOPT starting points per check, 0 ... {MAX_LYAPUNOV_STARTS}; 0 "
                        "skips the check (default 6). Ctrl-C stops at the next start, "
                        "prints what finished and exits 130")
    p.add_argument("--seed", type=ranged(int, 0, MAX_SEED, "", low_inclusive=True), default=0,
                   help=f"seed of the starts, 0 ... {MAX_SEED}")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_config_argument(p, "the gains and their disturbance bounds designed for it")
    p.set_defaults(func=run_bounds)

    q = sub.add_parser(
        "fixed-time", help="convergence time against the initial error (fixed-time test)",
        description="Simulate the ideal loop (nominal model, library laws, no saturation) from "
                    "initial speed errors spanning decades and compare the convergence times "
                    "with the bounds; contrast laws, the observer and the physical plant too.")
    q.add_argument("--quick", action="store_true",
                   help="6 points over 1e-3 ... 1e2 m/s, h = 2e-4 s, band 2e-3 m/s; cannot "
                        "be combined with --h, --duration, --band or --points")
    q.add_argument("--h", type=ranged(float, 0.0, 1e-3, " s"), default=None, metavar="S",
                   help="sample period of the ideal loop [s], in (0, 1e-3] and below the "
                        "sampled reaching law's stability limit at the largest e(0) "
                        "(default 1e-4)")
    q.add_argument("--duration", type=ranged(float, 0.0, 3600.0, " s"), default=None,
                   metavar="S",
                   help="longest ideal-loop run [s]; the run stops once every point has "
                        "settled, and lasts at least the bound T1 + T it checks when one has "
                        "not (a shorter value is extended to the bound). Default: the bound")
    q.add_argument("--band", type=ranged(float, 0.0, 1.0, " m/s"), default=None,
                   metavar="M/S",
                   help="convergence band of |e| and |s| [m/s], in (0, 1] (default 5e-4)")
    q.add_argument("--points", type=ranged(int, 1, MAX_POINTS, ""), default=None,
                   metavar="N",
                   help=f"initial errors, log-spaced over 1e-3 ... 1e3 m/s, 2 ... "
                        f"{MAX_POINTS} (default 13)")
    q.add_argument("--plot", type=Path, default=None, metavar="FILE",
                   help="write the settling/reaching-time figure, PNG or SVG by the "
                        "extension")
    q.add_argument("--json", action="store_true", help="print JSON")
    add_config_argument(q, "its nominal model and the gains designed for it")
    q.set_defaults(func=run_fixed_time)


def run_bounds(args: argparse.Namespace) -> int:
    """Run ``bounds``; returns the exit code (errors are raised as ``ValueError``)."""
    from elevator_analysis.controllers.factory import designed_controllers
    from elevator_analysis.verification.bounds import design_disturbance, settling_bounds

    if not 0.0 < args.splitting < 1.0:
        raise ValueError(f"--splitting must be in (0, 1), got {args.splitting:g}")
    params = configured(args).params
    c = designed_controllers(params, [args.controller])[args.controller]
    dd = design_disturbance(args.controller, params,
                            observer_gains=c.observer.gains if c.observer is not None else None)
    d_max = dd["d_max"] if args.d_max is None else args.d_max
    theta = dd["theta"] if args.theta is None else args.theta
    og = c.observer.gains if c.observer is not None else None
    b = settling_bounds(c, d_max, og, splitting=args.splitting)
    out = b.to_dict()
    b_zero = settling_bounds(c, 0.0, og, splitting=args.splitting)
    out["reaching_time_bound_d0"] = b_zero.reaching_time
    out["controller"] = args.controller
    out["theta"] = theta
    interrupted = terminated = False
    if args.lyapunov_starts > 0:
        from elevator_analysis.verification.checks import lyapunov_check

        progress(f"Lyapunov check: {args.lyapunov_starts} IPOPT starts per inequality")
        checks = []
        kinds = ["reaching", "sliding-integer", "sliding"]
        if og is not None:
            kinds.insert(1, "observer")
        from elevator_analysis.controllers.gains import default_gains
        og_any = og if og is not None else default_gains()["fosmc-obs"]["observer"]
        todo = [(kind, constrained) for kind in kinds for constrained in
                ((True, False) if kind in ("reaching", "observer") else (True,))]
        with _stop_on_signals() as hits:
            def stop() -> bool:
                return signal.SIGINT in hits

            for kind, constrained in todo:
                try:
                    r = lyapunov_check(kind, c.gains, og_any, d_max=d_max,
                                       theta_bound=theta, use_observer=og is not None,
                                       constrained=constrained,
                                       n_starts=args.lyapunov_starts, seed=args.seed,
                                       stop=stop)
                except KeyboardInterrupt:
                    interrupted = True
                    break
                checks.append(r.to_dict())
                if r.interrupted or hits:
                    interrupted = True
                    break
        terminated = signal.SIGTERM in hits
        out["lyapunov_check"] = checks
        out["interrupted"] = interrupted
    if args.json:
        print_json(out)
        return _interrupted(out, terminated) if interrupted else 0
    print(f"Fixed-time bounds of {args.controller} (d_max = {d_max:.4g} m/s^2)")
    print(f"  reaching  T1  <= {b.reaching_time:10.4g} s   (Eq. 62 with d_max = {d_max:.4g} "
          f"m/s^2; with d = 0: {b_zero.reaching_time:.4g} s)")
    a0 = b.gains["alpha0"]
    print(f"  sliding   T   <= {b.sliding_time:10.4g} s   (Eq. 55; tight integer-order "
          f"{b.sliding_time_integer:.4g} s)"
          + (f"; proved for alpha0 -> 1 only, not for this alpha0 = {a0:g} "
             "(docs: theory/fixed_time)"
             if a0 < 1 else ""))
    if b.observer_time is not None:
        c_ = b.observer_constants
        print(f"  observer  T_d <= {b.observer_time:10.4g} s   (Eq. 52; L1..L4 = "
              f"{c_['L1']:.3g}, {c_['L2']:.3g}, {c_['L3']:.3g}, {c_['L4']:.3g}; "
              f"rho = {b.splitting:g})")
    print("  gains: " + ", ".join(f"{k}={b.gains[k]:.4g}" for k in
                                  ("k1", "k2", "k3", "k4", "alpha0", "alpha1", "alpha2", "rho")))
    for r in out.get("lyapunov_check", []):
        where = "premise imposed" if r["premise_constrained"] else "whole box"
        print(f"  Lyapunov {r['kind']:<16} {where:<16} max margin {r['worst']:+.3e} smoothed "
              f"({'holds' if r['holds_smoothed'] else 'VIOLATED'}), {r['worst_exact']:+.3e} "
              f"exact ({_VERDICT[r['holds']]}); {r['premise_name']} at worst: "
              f"{'yes' if r['premise_holds'] else 'no'} ({r['premise_value']:.3g} vs "
              f"{r['premise_bound']:.3g})")
    return _interrupted(out, terminated) if interrupted else 0


def _interrupted(out: dict, terminated: bool = False) -> int:
    """One line on stderr for an interrupted multistart; exit status 130 (143 for
    SIGTERM)."""
    checks = out.get("lyapunov_check", [])
    part = sum(1 for r in checks if r.get("interrupted"))
    what = "terminated (SIGTERM)" if terminated else "interrupted"
    progress(f"elevator-analysis: {what}: kept {len(checks) - part} finished Lyapunov "
             f"check(s)" + (f" and {part} partial one(s)" if part else ""))
    return 143 if terminated else 130


@contextmanager
def _stop_on_signals():
    """While inside, the first Ctrl-C only asks to stop (the IPOPT start under way finishes
    and the multistart stops before the next one); a second Ctrl-C interrupts at once
    (``KeyboardInterrupt``). SIGTERM interrupts at once
    (:class:`~elevator_analysis.errors.Terminated`, IPOPT stopped at its next iteration).
    Yields the list of signals received."""
    from elevator_analysis.errors import Terminated

    hits: list[int] = []

    def on_int(signum, frame):
        if signal.SIGINT in hits:
            raise KeyboardInterrupt
        hits.append(signum)
        if signal.SIGTERM not in hits:
            progress("elevator-analysis: Ctrl-C: stopping after this IPOPT start (again to "
                     "abort)")

    def on_term(signum, frame):
        first = signal.SIGTERM not in hits
        hits.append(signum)
        if first:
            raise Terminated

    old = {}
    try:
        for sig, handler in ((signal.SIGINT, on_int), (signal.SIGTERM, on_term)):
            if signal.getsignal(sig) is not signal.SIG_IGN:   # keep nohup's ignore
                old[sig] = signal.signal(sig, handler)
    except ValueError:                       # not the main thread: no handlers
        yield hits
        return
    try:
        yield hits
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def run_fixed_time(args: argparse.Namespace) -> int:
    """Run ``fixed-time``; returns the exit code."""
    import numpy as np

    from elevator_analysis.verification.fixed_time import fixed_time_experiment

    explicit = [f"--{k}" for k in ("h", "duration", "band", "points")
                if getattr(args, k) is not None]
    if args.quick and explicit:
        raise ValueError(f"--quick sets h, duration, band and points itself; drop --quick "
                         f"or {', '.join(explicit)}")
    if args.plot is not None:
        fmt = args.plot.suffix.lower().lstrip(".")
        if fmt not in ("png", "svg"):
            raise ValueError(f"--plot {args.plot}: the file must end in .png or .svg")
        if not args.plot.parent.is_dir():
            raise ValueError(f"--plot {args.plot}: folder {args.plot.parent} does not exist")
        check_plot(args.plot)
    e0 = None if args.points is None else np.logspace(-3, 3, args.points)
    res = fixed_time_experiment(initial_errors=e0, h=args.h, duration=args.duration,
                                band=args.band, quick=args.quick,
                                params=configured(args).params, progress=progress)
    if res.settings["horizon_extended"]:
        progress(f"--duration {args.duration:g} s is shorter than the bound T1 + T = "
                 f"{res.bound:.4g} s it checks: extended to it")
    if args.plot is not None:
        from elevator_analysis.io import atomic_path

        fig = res.plot()
        with atomic_path(args.plot) as tmp:
            fig.savefig(tmp, format=fmt, dpi=120)
    d = res.to_dict()
    if args.json:
        print_json(d)
        return 0
    from elevator_analysis.report.fixed_time_claims import convergence_claims

    print(f"Ideal loop: bound T1 + T = {res.bound:.4g} s with d = 0 (T1 = "
          f"{res.bounds.reaching_time:.4g} s; with the design d_max = "
          f"{res.design_bounds.d_max:.3g} m/s^2, T1 = {res.design_bounds.reaching_time:.4g} s);"
          f" band {res.settings['band']:g} m/s, h = {res.settings['h']:g} s, horizon "
          f"{res.horizon:.4g} s")
    labels = list(res.ideal)
    print(f"{'e(0) [m/s]':>12}" + "".join(f"{lb + ' ts':>18}{'tr':>8}" for lb in labels)
          + f"{'within':>8}")
    wb = res.within_bound()
    for i, e in enumerate(res.ideal[labels[0]].initial_errors):
        cells = "".join(f"{res.ideal[lb].settling_time[i]:>18.4g}"
                        f"{res.ideal[lb].reaching_time[i]:>8.3g}" for lb in labels)
        print(f"{e:>12.3g}{cells}{'yes' if wb[i] else 'NO':>8}")
    print("  (ts: settling time [s] to |e| <= band, tr: reaching time [s] to |s| <= band; "
          "nan: not settled within the horizon; within: ts <= T1 + T)")
    ge = res.growth_exponents()
    print("Growth exponent p of time ~ e0^p over the top two decades: " + "; ".join(
        f"{lb}: settling {g['settling']:.3g}, reaching {g['reaching']:.3g}"
        for lb, g in ge.items()))
    print(f"Observer: bound T_d = {res.bounds.observer_time:.4g} s")
    for lb, cv in res.observer.items():
        print(f"  {lb:<8} " + ", ".join(f"{e:.3g}: {t:.3g} s" for e, t in
                                        zip(cv.initial_errors, cv.settling_time, strict=True)))
    print(f"Physical plant (h = 1 ms, saturated), band {res.settings['physical_band']:g} m/s")
    for lb, cv in res.physical.items():
        print(f"  {lb:<10} " + ", ".join(f"{e:.3g}: {t:.3g} s" for e, t in
                                          zip(cv.initial_errors, cv.settling_time, strict=True)))
    print(convergence_claims(res))
    return 0
