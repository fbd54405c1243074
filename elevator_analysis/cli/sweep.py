"""``elevator-analysis sweep`` and ``elevator-analysis tune``: Monte Carlo and fair tuning.

Examples
--------
Local processes, all five controllers, 300 runs, a CSV row per controller and run::

    elevator-analysis sweep --runs 300 --out reports/sweep.csv --json

On a Dask cluster, resuming an interrupted sweep::

    elevator-analysis sweep --runs 5000 --scheduler tcp://10.0.0.5:8786 --resume

Tune the gains of every controller with the same budget (single objective; the fair
comparison is ``--pareto``)::

    elevator-analysis tune --controller all --budget 60 --out reports/tuned_gains.json

Pareto fronts of (rim-speed RMSE, torque variation) of every controller, NSGA-II, 1000
evaluations each on the drive as built, at each information level, held-out evaluation of
every front point (regenerates the shipped fronts, ``fronts-paper.json`` and its two
siblings)::

    elevator-analysis tune --pareto --information all --out elevator_analysis/data/fronts.json

Your elevator (its spreads, trip and designed gains; its own fronts)::

    elevator-analysis sweep --runs 200 --config my_elevator.toml
    elevator-analysis tune --pareto --config my_elevator.toml --out reports/my_fronts.json
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

from elevator_analysis.cli._common import (
    check_output_path,
    check_plot,
    positive_float,
    print_json,
    progress,
    ranged,
)
from elevator_analysis.cli._config import add_config_argument, configured
from elevator_analysis.cli.simulation import add_drive_argument, add_information_argument
from elevator_analysis.robustness.limits import (
    MAX_BUDGET,
    MAX_CHUNK_SIZE,
    MAX_DURATION,
    MAX_POPULATION,
    MAX_RETRIES,
    MAX_RUNS,
    MAX_SEED,
    MAX_TIMEOUT,
    MAX_WORKERS,
)

__all__ = ["register"]



def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", action="append", dest="controllers", metavar="NAME",
                   help="fosmc-obs, fosmc, pismc, pismc-obs, pi or all (repeatable; default: "
                        "all)")
    p.add_argument("--seed", type=ranged(int, 0, MAX_SEED, low_inclusive=True), default=0,
                   help=f"random seed, 0 ... {MAX_SEED} (default 0)")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep", help="Monte Carlo robustness sweep of the controllers",
        description="Sample uncertain elevators (payload, rope EA, tau_r, J, H, Coulomb "
                    "friction, external torque, sensor noise), simulate every controller on "
                    "the same draws in chunks of batch simulations, locally or on Dask, and "
                    "write one CSV row per controller and run.")
    p.add_argument("--runs", type=ranged(int, 1, MAX_RUNS, low_inclusive=True), required=True,
                   metavar="N", help=f"number of Monte Carlo runs per controller, 1 ... "
                                     f"{MAX_RUNS}")
    _add_common(p)
    p.add_argument("--workers", type=ranged(int, 1, MAX_WORKERS, low_inclusive=True),
                   default=None, metavar="N",
                   help=f"local worker processes, 1 ... {MAX_WORKERS} (default: "
                        "os.cpu_count(); 1 = in-process); with --scheduler local the number "
                        "of Dask workers")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="Dask scheduler address (tcp://host:8786) or 'local' for a new "
                        "LocalCluster (needs the [dask] extra)")
    p.add_argument("--out", default="reports/sweep.csv", metavar="FILE",
                   help="CSV file written chunk by chunk (default: reports/sweep.csv)")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in --out and compute only the missing runs")
    p.add_argument("--chunk-size", type=ranged(int, 1, MAX_CHUNK_SIZE, low_inclusive=True),
                   default=100, metavar="N",
                   help=f"runs per task, one batch simulation each, 1 ... {MAX_CHUNK_SIZE} "
                        "(default 100)")
    p.add_argument("--retries", type=ranged(int, 0, MAX_RETRIES, low_inclusive=True),
                   default=2, help=f"retries of a failed chunk, 0 ... {MAX_RETRIES}")
    p.add_argument("--timeout", type=ranged(float, 0, MAX_TIMEOUT, " s"), default=5.0,
                   metavar="S", help=f"seconds to wait for the Dask scheduler, in (0, "
                                     f"{MAX_TIMEOUT:g}] (default 5)")
    p.add_argument("--dist", action="append", default=[], metavar="KEY=DIST",
                   help="override a distribution, e.g. payload='uniform(0,1600)' "
                        "(uniform, normal, lognormal, fixed; repeatable)")
    p.add_argument("--profile", choices=["comfort", "fast"], default="comfort",
                   help="the trip every run follows (default comfort)")
    add_drive_argument(p, default_is_case=False)
    add_information_argument(p, "paper")
    p.add_argument("--duration", type=ranged(float, 0, MAX_DURATION, " s"), default=None,
                   metavar="S", help=f"simulated time per run [s], in (0, {MAX_DURATION:g}] "
                                     "(default: the trip's run duration, 10 for the paper's)")
    p.add_argument("--h", type=positive_float, default=1e-3, metavar="S",
                   help="sample period [s] (default 0.001)")
    p.add_argument("--gains", metavar="FILE", default=None,
                   help="tuned gains JSON from 'elevator-analysis tune'")
    p.add_argument("--plot", metavar="FILE", default=None,
                   help="write box plots of the metrics per controller to FILE, PNG or SVG "
                        "by its extension")
    add_spec_arguments(p)
    add_config_argument(p, "the spreads centred on that elevator (payload up to its rated "
                           "load), its trip, gains designed for it and its [spec] limits (a "
                           "--spec-max flag overrides one)")
    p.set_defaults(func=run_sweep_cmd)

    t = sub.add_parser(
        "tune", help="tune the controllers' gains with one optimiser and one budget",
        description="Differential evolution over log-gains minimising the mean rim-speed "
                    "RMSE over training cases, with penalties on torque saturation and "
                    "torque total variation; the same budget for every controller. Reports "
                    "held-out cases before and after tuning.")
    _add_common(t)
    t.add_argument("--budget", type=ranged(int, 1, MAX_BUDGET, low_inclusive=True),
                   default=None, metavar="N",
                   help=f"candidate gain sets evaluated per controller, up to {MAX_BUDGET} "
                        "(default 60; 1000 with --pareto)")
    t.add_argument("--pareto", action="store_true",
                   help="Pareto fronts of (mean rim-speed RMSE, mean torque variation) by "
                        "pymoo's NSGA-II, the same seed, budget and search-space rule for "
                        "every controller; every front point evaluated on held-out cases")
    t.add_argument("--information", default=None, metavar="LEVEL",
                   help="with --pareto: the information level every controller is tuned at, "
                        "paper, nominal, weighing or all (one fronts file per level, the "
                        "level joined to --out's name: fronts.json -> fronts-paper.json, "
                        "...); default paper")
    t.add_argument("--population", type=ranged(int, 1, MAX_POPULATION, low_inclusive=True),
                   default=None, metavar="N",
                   help=f"NSGA-II population with --pareto, up to {MAX_POPULATION} (default "
                        "50)")
    t.add_argument("--out", default=None, metavar="FILE",
                   help="tuned gains JSON (default: reports/tuned_gains.json), or with "
                        "--pareto the fronts JSON (default: reports/fronts.json)")
    t.add_argument("--h", type=positive_float, default=1e-3, metavar="S",
                   help="sample period [s] (default 0.001)")
    t.add_argument("--duration", type=ranged(float, 0, MAX_DURATION, " s"), default=None,
                   metavar="S", help=f"simulated time per case [s], in (0, {MAX_DURATION:g}] "
                                     "(default 10; with --pareto the trip's run duration, 10 "
                                     "on the paper's trip)")
    add_spec_arguments(t, "with --pareto: ")
    add_config_argument(t, "tuned (and its fronts computed) for that elevator; with --pareto "
                           "its [spec] limits (a --spec-max flag overrides one)")
    t.set_defaults(func=run_tune_cmd)


_SPEC_FLAGS = {
    "max_rmse": "rim-speed RMSE [m/s]",
    "max_saturated_fraction": "share of samples at the torque limit [-]",
    "max_oscillation": "sustained rim-speed oscillation [m/s]",
    "max_stop_error": "stopping error [m]",
    "max_rollback": "rollback at brake release [m]",
}


def add_spec_arguments(p: argparse.ArgumentParser, prefix: str = "") -> None:
    """The ``--spec-max-...`` flags: the limits of a run in spec (``elevator_analysis.Spec``;
    a limit out of range is a one-line error, exit 2, when the Spec is built)."""
    from elevator_analysis.simulation.spec import Spec

    default = Spec()
    for name, what in _SPEC_FLAGS.items():
        p.add_argument(f"--spec-{name.replace('_', '-')}", dest=f"spec_{name}", type=float,
                       default=None, metavar="X",
                       help=f"{prefix}largest {what} of a run in spec (default "
                            f"{getattr(default, name):g}; inf: not checked)")


def spec_from_args(args: argparse.Namespace, base=None):
    """The :class:`~elevator_analysis.simulation.spec.Spec` of the ``--spec-...`` flags,
    each flag given replacing that limit of ``base`` (the configuration's ``[spec]``; default
    ``Spec()``)."""
    from elevator_analysis.simulation.spec import Spec

    given = {n: getattr(args, f"spec_{n}") for n in _SPEC_FLAGS
             if getattr(args, f"spec_{n}", None) is not None}
    try:
        return dataclasses.replace(base or Spec(), **given)
    except ValueError as exc:
        raise ValueError(f"--spec-{str(exc).split(' ', 1)[0].replace('_', '-')}: "
                         f"{str(exc).split(' ', 1)[1]}") from None


def _parse_dists(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--dist expects KEY=DIST, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def _fmt(x: float) -> str:
    return "nan" if not math.isfinite(x) else f"{x:.4g}"


def run_sweep_cmd(args: argparse.Namespace) -> int:
    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep import SweepSpec, check_controllers, run_sweep

    check_plot(args.plot)               # a bad file fails before the sweep runs
    cfg = configured(args)
    limits = spec_from_args(args, cfg.spec)
    controllers = check_controllers(args.controllers)
    check_output_path(args.out, "--out")
    uncertainty = Uncertainty.around(cfg.params).with_overrides(_parse_dists(args.dist))
    gains = {}
    if args.gains:
        from elevator_analysis.robustness.tuning import load_tuned_gains

        gains = {k: v for k, v in load_tuned_gains(args.gains).items() if k in controllers}
    from elevator_analysis.simulation.drive import drive_by_name

    spec = SweepSpec(controllers=controllers, seed=args.seed, uncertainty=uncertainty,
                     profile=args.profile, h=args.h, params=cfg.params, trip=cfg.trip,
                     duration=cfg.trip.run_duration if args.duration is None
                     else args.duration,
                     chunk_size=args.chunk_size, gains=gains,
                     drive=drive_by_name(args.drive or "ideal"),
                     information=args.information or "paper", limits=limits)
    if args.workers is not None and args.scheduler not in (None, "local"):
        raise ValueError("--workers applies to local processes or --scheduler local; a remote "
                         "Dask cluster has its own workers")
    res = run_sweep(args.runs, spec, workers=args.workers, scheduler=args.scheduler, out=args.out,
                    resume=args.resume, retries=args.retries, timeout=args.timeout,
                    progress=not args.quiet)
    summary = res.summary()
    if res.dropped_duplicates:
        progress(f"--resume: dropped {res.dropped_duplicates} duplicate (controller, run) "
                 f"row(s) from {args.out}")
    if not args.quiet:
        progress(f"{res.computed} rows computed, {len(res.rows) - res.computed} kept; "
                 f"written to {args.out}")
    if args.plot is not None:
        from elevator_analysis.plots import save_figure

        save_figure(res.plot(), args.plot)
        if not args.quiet:
            progress(f"figure written to {args.plot}")
    if args.json:
        print_json({"runs": args.runs, "seed": args.seed, "out": str(args.out),
                    "computed": res.computed, "settings": spec.to_dict(),
                    "spec": dataclasses.asdict(limits), "controllers": summary})
        return 0
    print(f"in spec: not diverged, {limits.describe()}")
    print(f"{'controller':<10} {'runs':>5} {'out spec':>8} {'diverged':>8} {'RMSE med':>9} "
          f"{'RMSE p95':>9} {'MAE med':>9} {'car RMSE':>9} {'peak T':>8} {'sat':>6}")
    for name, s in summary.items():
        print(f"{name:<10} {s['runs']:>5} {s['out_of_spec_rate']:>8.2%} "
              f"{s['divergence_rate']:>8.2%} "
              f"{_fmt(s['rmse']['median']):>9} {_fmt(s['rmse']['p95']):>9} "
              f"{_fmt(s['mae']['median']):>9} {_fmt(s['car_rmse']['median']):>9} "
              f"{_fmt(s['peak_torque']['max']):>8} "
              f"{_fmt(s['saturated_fraction']['mean']):>6}")
    return 0


def pareto_levels(information: str | None) -> list[str]:
    """The levels of ``--information`` (``None``: paper; ``all``: every level)."""
    from elevator_analysis.controllers.information import LEVELS

    if information is None:
        return ["paper"]
    if information == "all":
        return list(LEVELS)
    if information not in LEVELS:
        raise ValueError(f"--information: unknown level {information!r}; valid: "
                         f"{list(LEVELS)} or 'all'")
    return [information]


def level_path(out, level: str, levels: list[str]):
    """``--out`` for one level: as given for one level, ``STEM-LEVEL.SUFFIX`` for several."""
    from pathlib import Path

    out = Path(out)
    return out if len(levels) == 1 else out.with_name(f"{out.stem}-{level}{out.suffix}")


def run_pareto_cmd(args: argparse.Namespace) -> int:
    """``tune --pareto``: fronts of every controller at each level, saved (atomically) and
    summarised."""
    from elevator_analysis.robustness.pareto import (
        DEFAULT_BUDGET,
        POPULATION,
        SEARCH_SPACE,
        save_fronts,
        tune_pareto,
    )

    names = args.controllers or ["all"]
    if "all" in names:
        names = list(SEARCH_SPACE)
    bad = [n for n in names if n not in SEARCH_SPACE]
    if bad:
        raise ValueError(f"--controller: unknown controller {bad[0]!r}; valid: "
                         f"{list(SEARCH_SPACE)} or 'all'")
    levels = pareto_levels(args.information)
    args.out = args.out or "reports/fronts.json"
    paths = {lv: level_path(args.out, lv, levels) for lv in levels}
    for path in paths.values():
        check_output_path(path, "--out")             # before the tuning, not after it
    cfg = configured(args)
    limits = spec_from_args(args, cfg.spec)
    everything = {}
    for level in levels:
        fronts = tune_pareto(names, budget=args.budget or DEFAULT_BUDGET, seed=args.seed,
                             population=args.population or POPULATION, h=args.h,
                             duration=args.duration, information=level, params=cfg.params,
                             trip=cfg.trip, spec=limits,
                             progress=None if args.quiet else progress)
        path = save_fronts(paths[level], fronts)
        everything[level] = fronts
        if not args.quiet:
            progress(f"fronts at information level {level!r} written to {path}")
    if args.json:
        print_json(everything if len(levels) > 1 else everything[levels[0]])
        return 0
    for level, fronts in everything.items():
        for name, entry in fronts["controllers"].items():
            front = entry["front"]
            best = min((p["rmse"] for p in front), default=math.nan)
            least = min((p["torque_variation"] for p in front), default=math.nan)
            print(f"{level:<9} {name:<10} {entry['evaluations']} evaluations, "
                  f"{entry['feasible']} feasible, {len(front)} front points; training RMSE "
                  f"from {_fmt(best)} m/s, torque variation from {_fmt(least)} N·m")
    return 0


def run_tune_cmd(args: argparse.Namespace) -> int:
    from pathlib import Path

    from elevator_analysis.robustness.sweep import check_controllers
    from elevator_analysis.robustness.tuning import save_tuned_gains, tune

    if args.pareto:
        return run_pareto_cmd(args)
    if args.population is not None:
        raise ValueError("--population applies to --pareto only")
    if args.information is not None:
        raise ValueError("--information applies to --pareto only")
    args.budget = 60 if args.budget is None else args.budget
    args.duration = 10.0 if args.duration is None else args.duration
    args.out = args.out or "reports/tuned_gains.json"
    controllers = check_controllers(args.controllers)
    check_output_path(args.out, "--out")             # before the tuning, not after it
    check_output_path(Path(args.out).with_suffix(".tuning.json"), "--out's tuning record")
    params = configured(args).params
    results = {}
    for name in controllers:
        if not args.quiet:
            progress(f"tuning {name} (budget {args.budget}) ...")
        results[name] = tune(name, budget=args.budget, seed=args.seed, h=args.h,
                             duration=args.duration, params=params,
                             progress=not args.quiet)
    path = save_tuned_gains(args.out, results)
    if not args.quiet:
        progress(f"tuned gains written to {path}")
    if args.json:
        print_json({"out": str(path), "controllers": {k: r.to_dict()
                                                        for k, r in results.items()}})
        return 0
    for name, r in results.items():
        b, a = r.heldout_before["rmse"], r.heldout_after["rmse"]
        print(f"{name:<10} train objective {_fmt(r.objective_before)} -> "
              f"{_fmt(r.objective)}; held-out RMSE {_fmt(b)} -> {_fmt(a)} m/s; "
              f"gains {r.gains}", file=sys.stdout)
    return 0
