"""Make the ideal-drive reference: digests of the 4 x 5 comparison before issue 15.

Run at a commit from before the drive existed (the shipped file was made at 07cd647)::

    PYTHONPATH=$PWD python tests/data/make_ideal_drive_reference.py \
        tests/data/ideal_drive_reference.json

``tests/test_drive.py::test_ideal_drive_is_bit_identical_to_the_results_from_before``
compares the default ``Drive()`` against it. A later change to the kernels that moves the
round-off on purpose must regenerate it at the commit before that change, and say so.
"""
import hashlib
import json
import subprocess
import sys

import numpy as np

from elevator_analysis.simulation.results import LOOP_SIGNALS
from elevator_analysis.simulation.simulator import compare, paper_cases


def digest(a):
    a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    return hashlib.sha256(a.tobytes()).hexdigest()

def main(path: str) -> None:
    out = {"commit": subprocess.check_output(["git", "rev-parse", "HEAD"], text=True).strip(),
           "runs": {}}
    for variant in ("clean", "disturbed"):
        res = compare(paper_cases(variant=variant, duration=6.0))
        for (case, name), r in res.items():
            key = f"{variant}/{case}/{name}"
            out["runs"][key] = {
                "signals": {s: digest(getattr(r, s)) for s in LOOP_SIGNALS},
                "metrics": {k: float(v).hex() for k, v in r.metrics.items()
                            if not k.startswith("ride")},
            }
    with open(path, "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
    print(len(out["runs"]))


if __name__ == "__main__":
    main(sys.argv[1])
