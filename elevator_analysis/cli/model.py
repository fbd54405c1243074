"""``elevator-analysis modal``: the modes of the elevator model at one operating point.

Examples
--------
.. code-block:: bash

    elevator-analysis modal                       # empty car, bottom landing, coupled model
    elevator-analysis modal --payload 1600 --position 30 --model paper
    elevator-analysis modal --json                # {"modes": [{"name": ..., ...}, ...]}
    elevator-analysis modal --config my_elevator.toml   # your elevator's modes
"""

from __future__ import annotations

import argparse
import math

from elevator_analysis.cli._common import nonnegative_float, print_json
from elevator_analysis.cli._config import add_config_argument, configured

__all__ = ["register", "run_modal"]



def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``modal`` command to the top-level sub-parsers."""
    p = sub.add_parser(
        "modal", help="modes of the elevator model (frequency, damping, name)",
        description="Natural frequencies [Hz], damping ratios and names of the modes of the "
                    "linearised elevator at one payload and car position. Modes are named "
                    "by their shape (which rope stretch dominates), not by frequency order.")
    p.add_argument("--payload", type=nonnegative_float, default=0.0, metavar="KG",
                   help="load in the car [kg], 0 to 1.25 x rated load (default 0)")
    p.add_argument("--position", type=nonnegative_float, default=0.0, metavar="M",
                   help="car position above the bottom landing [m], 0 to the travel "
                        "(default 0)")
    p.add_argument("--model", choices=["coupled", "paper"], default="coupled",
                   help="coupled physical plant (default) or the paper's model")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_config_argument(p)
    p.set_defaults(func=run_modal)


def run_modal(args: argparse.Namespace) -> int:
    """Run ``modal``; returns the exit code (errors are raised as ``ValueError``)."""
    from elevator_analysis.model.analysis import modal_table

    params = configured(args).params.with_payload(args.payload)
    modes = modal_table(params, args.position, model=args.model)
    if args.json:
        print_json({"payload": params.payload, "position": float(args.position),
                    "model": args.model, "modes": [m.to_dict() for m in modes]})
        return 0
    print(f"Modes of the {args.model} model: payload {params.payload:g} kg, "
          f"car at {args.position:g} m")
    header = f"{'mode':<26}{'f_n [Hz]':>10}{'zeta [-]':>10}{'eigenvalue [1/s]':>26}"
    print(header)
    print("-" * len(header))
    for m in modes:
        z = "-" if math.isnan(m.damping_ratio) else f"{m.damping_ratio:.4f}"
        lam = f"{m.eigenvalue.real:.4g} {m.eigenvalue.imag:+.4g}j"
        print(f"{m.name:<26}{m.frequency_hz:>10.3f}{z:>10}{lam:>26}")
    return 0
