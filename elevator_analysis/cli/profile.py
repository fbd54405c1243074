"""``elevator-analysis optimize-profile``: minimum-time reference profiles (IPOPT).

Examples
--------
``elevator-analysis optimize-profile --distance 13.2075 --a-max 1.5 --json``
``elevator-analysis optimize-profile --flexible --csv profile.csv``
``elevator-analysis optimize-profile --flexible --config my_elevator.toml``
"""

from __future__ import annotations

import argparse
import csv
import io

from elevator_analysis.cli._common import check_output_path, positive_float, print_json, ranged
from elevator_analysis.cli._config import add_config_argument, configured

__all__ = ["register", "run", "MAX_INTERVALS", "MAX_RESIDUAL_TOL"]

DEFAULT_DISTANCE = 13.2075
"""Default travel [m] without ``--config``: that of the paper's comfort profile, Eq. (68)."""

MAX_INTERVALS = 5000
"""Most shooting intervals of the flexible problem (``--intervals``): five states and a jerk
per interval, so some 30 000 variables; the default, chosen from the rope frequency and the
trip time, is at least 150."""

MAX_RESIDUAL_TOL = 10.0
"""Largest ``--residual-tol`` [m/s²] (a residual vibration of 1 g is no limit at all)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "optimize-profile",
        help="minimum-time jerk-limited profile (rigid or rope-flexible car), by IPOPT",
        description="Compute the minimum-time rest-to-rest profile under speed, acceleration "
                    "and jerk limits with CasADi/IPOPT and compare it with the closed form. "
                    "With --flexible the car hangs on its elastic rope (nominal elevator) and "
                    "the acceleration felt in the car and its residual vibration are limited. The "
                    "defaults are the comfort trip of --config (the paper's without it).")
    p.add_argument("--distance", type=positive_float, default=None, metavar="M",
                   help=f"travel [m] (default: the trip's distance, {DEFAULT_DISTANCE} for "
                        "the paper's comfort profile)")
    p.add_argument("--v-max", type=positive_float, default=None, metavar="V",
                   help="speed limit [m/s] (default: the trip's rated_speed, 2.5)")
    p.add_argument("--a-max", type=positive_float, default=None, metavar="A",
                   help="acceleration (comfort) limit [m/s^2] (default: the trip's "
                        "comfort_limit, 1.5)")
    p.add_argument("--j-max", type=positive_float, default=None, metavar="J",
                   help="jerk limit [m/s^3] (default: the trip's jerk, 1.0)")
    p.add_argument("--flexible", action="store_true",
                   help="optimise for the car on its elastic rope (limits |car acceleration| "
                        "to --a-max and the residual vibration to --residual-tol)")
    p.add_argument("--residual-tol", type=ranged(float, 0, MAX_RESIDUAL_TOL, " m/s^2"),
                   default=0.01, metavar="A",
                   help=f"largest residual car vibration after arrival [m/s^2], in (0, "
                        f"{MAX_RESIDUAL_TOL:g}] (default 0.01)")
    p.add_argument("--intervals", type=ranged(int, 1, MAX_INTERVALS, low_inclusive=True),
                   default=None, metavar="N",
                   help=f"shooting intervals of the flexible problem, up to {MAX_INTERVALS} "
                        "(default: chosen from the rope frequency and trip time, at least 150)")
    p.add_argument("--h", type=ranged(float, 0, 1.0, " s"), default=1e-3, metavar="S",
                   help="sample step of the CSV [s], in (0, 1] (default 0.001)")
    p.add_argument("--csv", metavar="FILE", default=None,
                   help="write the sampled profile (t, position, velocity, acceleration, jerk"
                        "[, car_acceleration]) to FILE")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    add_config_argument(p, "with --flexible the car hangs on that elevator's ropes")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from elevator_analysis.io import atomic_write_text
    from elevator_analysis.profiles.optimal import optimal_profile
    from elevator_analysis.profiles.reference import MAX_PROFILE_SAMPLES, min_time

    cfg = configured(args)
    trip = cfg.trip
    for key, value in (("distance", trip.distance), ("v_max", trip.rated_speed),
                       ("a_max", trip.comfort_limit), ("j_max", trip.jerk)):
        if getattr(args, key) is None:
            setattr(args, key, value)
    closed = min_time(args.distance, args.v_max, args.a_max, args.j_max)
    # the flexible trip is a little longer than the rigid one: the check is repeated when
    # the profile is sampled; this one refuses before the (longer) solve
    if (closed + (2.0 if args.flexible else 0.0)) / args.h > MAX_PROFILE_SAMPLES:
        raise ValueError(f"--h {args.h:g} s samples the {closed:.4g} s trip "
                         f"{closed / args.h:.3g} times, more than {MAX_PROFILE_SAMPLES}; use "
                         f"--h >= {closed / MAX_PROFILE_SAMPLES:.3g}")
    if args.csv:
        check_output_path(args.csv, "--csv")
    out: dict = {}
    car = None
    if args.flexible:
        from elevator_analysis.profiles.flexible import car_response, optimal_flexible_profile

        res = optimal_flexible_profile(args.distance, args.v_max, args.a_max, args.j_max,
                                       params=cfg.params, residual_tol=args.residual_tol,
                                       n=args.intervals)
        prof = res.profile
        car = car_response(prof, cfg.params, h=args.h)
        out.update(max_car_acceleration=res.max_car_acceleration,
                   residual_vibration=res.residual_vibration,
                   simulated_max_car_acceleration=car["max_car_acceleration"],
                   simulated_residual_vibration=car["residual_vibration"],
                   rigid_duration=res.stats["rigid_duration"],
                   ipopt_status=res.stats["ipopt_status"], solve_time=res.stats["solve_time"],
                   iterations=res.stats["iterations"], intervals=res.settings["n"])
    else:
        prof = optimal_profile(args.distance, args.v_max, args.a_max, args.j_max)
        out.update(ipopt_status=prof.info["ipopt_status"], solve_time=prof.info["solve_time"],
                   iterations=prof.info["iterations"])
    lim = prof.limits()
    result = {"duration": prof.duration, "distance": float(prof.position(prof.duration)),
              "max_velocity": lim["max_velocity"], "max_acceleration": lim["max_acceleration"],
              "max_jerk": lim["max_jerk"], "closed_form_duration": closed,
              "relative_difference": prof.duration / closed - 1.0, **out,
              "limits": {"v_max": args.v_max, "a_max": args.a_max, "j_max": args.j_max}}
    if args.csv:
        t = car["t"] if car is not None else prof.sample(args.h)["t"]
        cols = ["t", "position", "velocity", "acceleration", "jerk"]
        data = [t, prof.position(t), prof.velocity(t), prof.acceleration(t), prof.jerk(t)]
        if car is not None:
            cols.append("car_acceleration")
            data.append(car["car_acceleration"])
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(cols)
        for row in zip(*data, strict=True):
            w.writerow([repr(float(x)) for x in row])
        atomic_write_text(args.csv, buf.getvalue())
        result["csv"] = str(args.csv)
    if args.json:
        print_json(result)
    else:
        for key, value in result.items():
            if key != "limits":
                print(f"{key:32s} {value:.6g}" if isinstance(value, float)
                      else f"{key:32s} {value}")
    return 0
