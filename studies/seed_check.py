"""Seed check of the shipped fronts: the same tuning with another seed, reduced to the points
each controller has chosen within the budgets, written beside the shipped fronts
(``elevator_analysis/data/seed-check-LEVEL.json``, read by ``ea.shipped_seed_check``).

The report and the README compare the two with ``ea.seed_spread`` and say how far the
chosen points move and which winners change.

Usage
-----
.. code-block:: bash

    nice python studies/seed_check.py                 # tune every level with seed 1
    nice python studies/seed_check.py --from /tmp/seed1/fronts.json   # reduce a finished run

``--from`` takes the ``--out`` name of ``elevator-analysis tune --pareto --information all
--seed 1`` (one file per level); it must match the shipped fronts in everything but the seed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

SEED = 1
"""The seed of the check (the shipped fronts use seed 0)."""

_OWN = ("seed", "seconds", "revision", "command", "versions", "chosen_only")
"""The settings of the check that are its own; it shares every other with the shipped
fronts (the search space, the runs, the spec and the budgets stand for the tuner's code)."""


def main(argv: list[str] | None = None) -> int:
    from elevator_analysis.controllers.fronts import (
        SHIPPED_LEVELS,
        fronts_by_level,
        shipped_fronts,
        shipped_fronts_path,
    )
    from elevator_analysis.robustness.pareto import chosen_points, save_fronts, tune_pareto

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="source", default=None, metavar="FRONTS.json",
                    help="reduce this finished tuning instead of tuning again")
    args = ap.parse_args(argv)
    shipped = {lv: shipped_fronts(lv) for lv in SHIPPED_LEVELS}
    if args.source is None:
        st = shipped[SHIPPED_LEVELS[0]]["settings"]
        other = tune_pareto(budget=st["budget"], seed=SEED, population=st["population"],
                            h=st["h"], duration=st["duration"], information="all",
                            progress=print)
    else:
        other = fronts_by_level(args.source)
    for level, fronts in shipped.items():
        a, b = fronts["settings"], other[level]["settings"]
        differ = [k for k in set(a) | set(b) if k not in _OWN and a.get(k) != b.get(k)]
        if differ or b.get("seed") == a.get("seed"):
            raise SystemExit(f"level {level!r}: the check differs from the shipped fronts in "
                             f"{differ or ['nothing but it has the same seed']}")
        path = Path(shipped_fronts_path(level)).with_name(f"seed-check-{level}.json")
        save_fronts(path, chosen_points(other[level]))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
