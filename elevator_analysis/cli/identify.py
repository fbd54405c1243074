"""``elevator-analysis identify``: an elevator model from its own ride logs.

Examples
--------
.. code-block:: bash

    elevator-analysis identify ride.csv --out mine.toml           # fit, write a configuration
    elevator-analysis identify up.csv down.csv --config base.toml --fit sheave_inertia,payload
    elevator-analysis identify excited.csv --frequency --plot bode.png
    elevator-analysis report --config mine.toml --out report/     # the identified elevator
"""

from __future__ import annotations

import argparse

from elevator_analysis.cli._common import check_output_path, check_plot, print_json, ranged
from elevator_analysis.cli._config import add_config_argument, configured

__all__ = ["register", "run_identify"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``identify`` command to the top-level sub-parsers."""
    p = sub.add_parser(
        "identify", help="identify the elevator's parameters from logged rides",
        description="Fit ElevatorParams fields (sheave inertia, friction, rope stiffness and "
                    "damping, payload per log) to logged rides: CSV files with columns t [s], "
                    "torque [N·m], v_sheave [m/s] (or counts), optional a_car [m/s²] and "
                    "x_car [m], excitation [N·m]. Prints each estimate with its 95 % "
                    "interval and names the fields the logs cannot determine; --out writes a "
                    "configuration every --config reads.")
    p.add_argument("logs", nargs="+", metavar="LOG.csv", help="ride logs (CSV)")
    add_config_argument(p, "the fit starts from its elevator")
    p.add_argument("--fit", metavar="NAMES", default=None,
                   help="comma-separated fields to fit (default: sheave_inertia, "
                        "viscous_friction, coulomb_friction, rope_axial_stiffness, "
                        "rope_retardation_time, payload; with --frequency sheave_inertia, "
                        "rope_axial_stiffness, rope_retardation_time)")
    p.add_argument("--drive", choices=["ideal", "realistic"], default="realistic",
                   help="the drive that logged the rides (default realistic: a 2^20-count "
                        "encoder, 1 ms current loop, one sample of delay)")
    p.add_argument("--torque", choices=["applied", "commanded"], default="applied",
                   help="what the torque column is (default applied)")
    p.add_argument("--frequency", action="store_true",
                   help="frequency-domain identification of each log (Welch response and "
                        "the coupled model fitted to it)")
    p.add_argument("--band", nargs=2, type=ranged(float, 0.0, 5000.0, " Hz"), default=None,
                   metavar=("LOW", "HIGH"), help="band of the frequency fit [Hz]")
    p.add_argument("--out", metavar="MINE.toml", default=None,
                   help="write the identified elevator as a configuration")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="figure (.png or .svg): measured against re-simulated, or the Bode "
                        "diagram with --frequency (of the first log)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run_identify)


def run_identify(args: argparse.Namespace) -> int:
    """Run ``identify``; returns the exit code (errors are raised as ``ValueError``)."""
    if args.band is not None and not args.frequency:
        raise ValueError("--band is the band of the frequency fit: give it with --frequency")
    if args.frequency and args.out is not None and len(args.logs) > 1:
        raise ValueError(f"--out with --frequency writes one log's elevator, got "
                         f"{len(args.logs)} logs: give one, or fit them together without "
                         "--frequency")
    if args.out is not None:
        check_output_path(args.out, "--out")
    check_plot(args.plot)
    from elevator_analysis.identification.logs import read_log
    from elevator_analysis.simulation.drive import drive_by_name

    base = configured(args).params
    drive = drive_by_name(args.drive)
    counts = drive.encoder_counts_per_rev or None
    logs = [read_log(path, torque_kind=args.torque, counts_per_rev=counts,
                     sheave_radius=base.sheave_radius) for path in args.logs]
    fit = None if args.fit is None else tuple(
        n.strip() for n in args.fit.split(",") if n.strip())
    if args.frequency:
        return _frequency(args, logs, base, drive, fit)
    from elevator_analysis.identification.fit import DEFAULT_FIT, identify

    result = identify(logs, base, DEFAULT_FIT if fit is None else fit, drive=drive)
    if args.out is not None:
        result.to_toml(args.out)
    if args.plot is not None:
        from elevator_analysis.plots import save_figure

        save_figure(result.plot(), args.plot)
    if args.json:
        print_json({"rows": result.rows(), "undetermined": result.undetermined,
                    "correlation": {"names": result.names,
                                    "matrix": result.correlation.tolist()},
                    "noise": result.noise, "settings": result.settings,
                    "params": result.params.to_dict()})
        return 0
    print(f"Identified from {len(logs)} log(s) "
          f"({result.settings['ipopt_iter_count']} IPOPT iterations, "
          f"{result.settings['wall_time']:.1f} s):")
    header = f"{'quantity':<30}{'estimate':>14}{'95 % interval':>30}  unit"
    print(header)
    print("-" * len(header))
    for r in result.rows():
        if r["determined"]:
            ci = f"[{r['ci_low']:.5g}, {r['ci_high']:.5g}]"
            print(f"{r['name']:<30}{r['value']:>14.6g}{ci:>30}  {r['unit']}")
    for name, why in result.undetermined.items():
        print(f"{name:<30}{'undetermined':>14}  {why}; base value kept")
    if args.out is not None:
        print(f"wrote {args.out}")
    return 0


def _frequency(args, logs, base, drive, fit) -> int:
    from elevator_analysis.identification.frequency import FREQUENCY_FIT, identify_frequency

    out = []
    for log in logs:
        res = identify_frequency(log, base, FREQUENCY_FIT if fit is None else fit,
                                 drive=drive,
                                 band=None if args.band is None else tuple(args.band))
        out.append(res)
    if args.plot is not None:
        from elevator_analysis.plots import save_figure

        save_figure(out[0].plot(), args.plot)
    if args.out is not None:
        from elevator_analysis.identification.result import elevator_table
        from elevator_analysis.io import atomic_write_text

        lines = [f"# identified in frequency from {logs[0].name}", ""]
        atomic_write_text(args.out, "\n".join(lines + elevator_table(out[0].params)) + "\n")
    if args.json:
        print_json([{"log": lg.name, "estimates": r.estimates, "std_errors": r.std_errors,
                     "antiresonance_hz": r.antiresonance_hz, "resonance_hz": r.resonance_hz,
                     "settings": r.settings} for lg, r in zip(logs, out, strict=True)])
        return 0
    for lg, r in zip(logs, out, strict=True):
        print(f"{lg.name}: anti-resonance {r.antiresonance_hz:.3f} Hz, resonance "
              f"{r.resonance_hz:.3f} Hz ({int(r.used.sum())} frequencies fitted)")
        for n, v in r.estimates.items():
            lo, hi = r.intervals[n]
            print(f"  {n:<28}{v:>14.6g}  [{lo:.5g}, {hi:.5g}]")
    return 0
