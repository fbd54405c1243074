"""``elevator-analysis simulate`` and ``compare``: closed-loop runs of the speed controllers.

Examples
--------
.. code-block:: bash

    elevator-analysis simulate --case 3 --controller fosmc-obs            # metrics table
    elevator-analysis simulate --case 4 --controller pismc --h 0.002 --json
    elevator-analysis simulate --case 2 --controller fosmc --payload 650 --csv run.csv
    elevator-analysis simulate --cases my_cases.toml --case gusty --controller fosmc-obs
    elevator-analysis compare --json        # {"results": [...], "reductions": [...]}
    elevator-analysis simulate --case 1 --controller fosmc-obs --plot run.png
    elevator-analysis compare --plot compare.svg
    elevator-analysis simulate --case 4 --controller pi --drive realistic   # encoder, lag...
    elevator-analysis compare --drive realistic
    elevator-analysis compare --config my_elevator.toml      # the cases scaled to your car
"""

from __future__ import annotations

import argparse
import dataclasses
import math

from elevator_analysis.cli._common import check_output_path, check_plot, print_json, progress
from elevator_analysis.cli._config import add_config_argument, configured
from elevator_analysis.controllers.information import LEVELS
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.simulation.drive import DRIVE_NAMES

__all__ = ["register", "run_simulate", "run_compare"]

CONTROLLERS = CONTROLLER_NAMES


def _number(text: str) -> float:
    """argparse type: any finite number (range checks happen in Case, with units)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def add_drive_argument(p: argparse.ArgumentParser, default_is_case: bool = True) -> None:
    """Add ``--drive ideal|realistic``
    (:func:`elevator_analysis.simulation.drive.drive_by_name`)."""
    keep = " (default: the case's own, ideal unless its TOML sets [cases.NAME.drive])" \
        if default_is_case else " (default: ideal)"
    p.add_argument("--drive", choices=DRIVE_NAMES, default=None,
                   help="the drive as built: ideal (the paper's) or realistic (2^20-count "
                        "encoder, 1 ms current-loop lag, one sample of delay, 5 %% load-"
                        "weighing error)" + keep)


def add_information_argument(p: argparse.ArgumentParser, default: str) -> None:
    """Add ``--information paper|nominal|weighing``
    (:mod:`elevator_analysis.controllers.information`)."""
    p.add_argument("--information", choices=LEVELS, default=None,
                   help="what every law knows of the elevator: paper (the sheave alone, no "
                        "gravity feed-forward), nominal (the design elevator at half the "
                        "rated load) or weighing (with the drive's weighed payload); "
                        f"default: {default}")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` and ``compare`` commands."""
    p = sub.add_parser(
        "simulate", help="simulate one case with one controller (metrics, CSV, JSON)",
        description="Simulate one closed loop on the physical rope-elastic plant (exact ZOH, "
                    "h = 1 ms by default) and print its metrics: rim- and car-speed MAE/RMSE "
                    "[m/s], peak torque [N·m], torque variation, ride quality.")
    p.add_argument("--case", required=True, metavar="N",
                   help="paper case 1-4 (docs: theory/cases), or a case name of --cases")
    p.add_argument("--controller", required=True, choices=CONTROLLERS,
                   help="fosmc-obs (FOSMC + FASMO), fosmc, pismc, pismc-obs (PISMC + FASMO) "
                        "or pi (industrial PI)")
    p.add_argument("--cases", metavar="FILE", default=None,
                   help="TOML file of user-defined cases ([cases.NAME] tables)")
    p.add_argument("--h", type=_number, default=None, metavar="S",
                   help="sample period [s], in (0, 0.01] (default: the case's, 0.001)")
    p.add_argument("--payload", type=_number, default=None, metavar="KG",
                   help="load in the car [kg] (default: the case's)")
    p.add_argument("--csv", metavar="FILE", default=None,
                   help="write the signals (t, v_ref, v_sheave, v_car, a_car, torque, d_hat, "
                        "d_true, s, ...) to FILE")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="write the figure of the run (speed, car speed, error, torque) to "
                        "FILE, PNG or SVG by its extension")
    add_drive_argument(p)
    add_information_argument(p, "the --cases file's [controllers] information, else paper")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    add_config_argument(p, "the paper cases scaled to it and the --cases run on it, with "
                           "gains designed for it")
    p.set_defaults(func=run_simulate)

    c = sub.add_parser(
        "compare", help="the paper's 4 cases x 5 controllers in one run",
        description="Run the paper's four cases with FOSMC + observer, FOSMC, PISMC, PISMC + "
                    "observer and the PI (one batched time loop) and print MAE/RMSE [m/s] and "
                    "our reductions (against the paper's FOSMC and PISMC) next to the "
                    "paper's.")
    add_drive_argument(c, default_is_case=False)
    add_information_argument(c, "paper")
    c.add_argument("--h", type=_number, default=None, metavar="S",
                   help="sample period [s], in (0, 0.01] (default 0.001)")
    c.add_argument("--json", action="store_true",
                   help='print {"results": [...], "reductions": [...]} as JSON')
    c.add_argument("--csv-dir", metavar="DIR", default=None,
                   help="write one signals CSV per case and controller into DIR")
    c.add_argument("--plot", metavar="FILE", default=None,
                   help="write the figure of every case (speed, error, torque of the three "
                        "controllers) to FILE, PNG or SVG by its extension")
    add_config_argument(c, "the paper cases scaled to it, with gains designed for it")
    c.set_defaults(func=run_compare)


def _select_case(args, cfg):
    from elevator_analysis.config import load_cases
    from elevator_analysis.simulation.cases import paper_cases

    if args.cases:
        cases = load_cases(args.cases, config=cfg.config)
        if args.case not in cases:
            raise ValueError(f"unknown case {args.case!r}; {args.cases} defines: "
                             f"{', '.join(cases)}")
        case = cases[args.case]
    else:
        table = paper_cases(params=cfg.params, trip=cfg.trip)
        try:
            number = int(args.case)
        except ValueError:
            number = None
        if number not in table:
            raise ValueError(f"unknown case {args.case!r}; the paper cases are 1, 2, 3, 4 "
                             f"(or give --cases FILE)")
        case = table[number]
    changes = {}
    if args.h is not None:
        changes["h"] = args.h
    if args.payload is not None:
        changes["payload"] = args.payload
    if getattr(args, "drive", None) is not None:
        from elevator_analysis.simulation.drive import drive_by_name

        changes["drive"] = drive_by_name(args.drive)
    return dataclasses.replace(case, **changes) if changes else case


def _write_plot(result, path) -> None:
    if path is not None:
        from elevator_analysis.plots import save_figure

        save_figure(result.plot(), path)
        progress(f"figure written to {path}")


def _csv_name(case: int, name: str) -> str:
    """The signals file of one case and controller in ``compare --csv-dir``."""
    return f"case{case}_{name}.csv"


def run_simulate(args: argparse.Namespace) -> int:
    """Run ``simulate``; returns the exit code (errors are raised as ``ValueError``)."""
    from elevator_analysis.controllers.factory import controller, designed_controllers
    from elevator_analysis.simulation.simulator import simulate

    cfg = configured(args)
    check_plot(args.plot)
    if args.csv:
        check_output_path(args.csv, "--csv")       # before the run, not after it
    case = _select_case(args, cfg)
    settings = {}
    if args.cases:
        from elevator_analysis.config import load_controller_settings

        settings = load_controller_settings(args.cases, config=cfg.config)
    if args.information is not None:
        settings["information"] = args.information
    if cfg.config is None:
        ctrl = controller(args.controller, **settings)
    else:                                           # gains designed for the configured car
        ctrl = designed_controllers(cfg.params, [args.controller], trip=cfg.trip,
                                    **settings)[args.controller]
    progress(f"simulating {case.name} ({case.payload:g} kg, {case.profile.name}, "
             f"h = {case.h * 1e3:g} ms, {case.duration:g} s) with {args.controller} ...")
    res = simulate(case, ctrl)
    if args.csv:
        res.to_csv(args.csv)
        progress(f"signals written to {args.csv}")
    _write_plot(res, args.plot)
    if args.json:
        print_json({"case": case.to_dict(), "controller": res.controller, "gains": res.gains,
                    "information": res.information, "metrics": res.metrics,
                    "backend": "numba"})          # a key of the JSON contract
        return 0
    from elevator_analysis.simulation.results import METRIC_UNITS

    print(f"{case.name}, {res.controller} (information {ctrl.information})")
    for key, value in res.metrics.items():
        print(f"  {key:22s} {value:12.6g} {METRIC_UNITS.get(key, '')}")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    """Run ``compare``; returns the exit code."""
    from pathlib import Path

    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import compare, comparison_rows, reductions

    cfg = configured(args)
    check_plot(args.plot)
    if args.csv_dir:
        check_output_path(args.csv_dir, "--csv-dir", folder=True)
        for case in (1, 2, 3, 4):                  # every file it will write, before the run
            for name in CONTROLLERS:
                check_output_path(Path(args.csv_dir) / _csv_name(case, name), "--csv-dir file")
    cases = paper_cases(params=cfg.params, trip=cfg.trip,
                        **({} if args.h is None else {"h": args.h}))
    if args.drive is not None:
        from elevator_analysis.simulation.drive import drive_by_name

        drive = drive_by_name(args.drive)
        cases = {k: dataclasses.replace(c, drive=drive) for k, c in cases.items()}
    progress(f"simulating 4 cases x {len(CONTROLLERS)} controllers at "
             f"h = {cases[1].h * 1e3:g} ms, {args.drive or 'ideal'} drive ...")
    if cfg.config is None:
        res = compare(cases, information=args.information)
    else:                                           # gains designed for the configured car
        from elevator_analysis.controllers.factory import designed_controllers

        info = {} if args.information is None else {"information": args.information}
        res = compare(cases, controllers=designed_controllers(cfg.params, **info))
    rows = comparison_rows(res)
    red = reductions(res)
    if args.csv_dir:
        for (case, name), r in res.items():
            r.to_csv(Path(args.csv_dir) / _csv_name(case, name))
        progress(f"signals written to {args.csv_dir}")
    _write_plot(res, args.plot)
    if args.json:
        print_json({"results": rows, "reductions": red})
        return 0
    print(f"{'case':>4} {'controller':>10} {'MAE [m/s]':>11} {'RMSE [m/s]':>11} "
          f"{'car MAE':>10} {'car RMSE':>10} {'peak T [N·m]':>12}")
    for r in rows:
        print(f"{r['case']:>4} {r['controller']:>10} {r['mae']:11.4g} {r['rmse']:11.4g} "
              f"{r['car_mae']:10.4g} {r['car_rmse']:10.4g} {r['peak_torque']:12.5g}")
    print("\nreduction of FOSMC + observer [%]   ours   paper")
    for r in red:
        paper = "" if r["paper"] is None else f"{r['paper']:6.2f}"
        print(f"  case {r['case']} {r['metric']:>4} vs {r['versus']:<6}       "
              f"{r['ours']:6.2f}  {paper}")
    return 0
