"""Make the ideal-drive reference: digests of the 4 x 5 comparison before the drive existed.

Run at a commit from before the drive existed (the shipped references were made at
07cd647), on the kind of machine the reference is for::

    PYTHONPATH=$PWD python tests/data/make_ideal_drive_reference.py \
        tests/data/ideal_drive_reference.json

It adds this machine's reference to the file (or replaces the one of the same kind): the
digests depend on the CPU's numerical kernels (``tests/data/machine.py``).
``tests/test_drive.py::test_ideal_drive_is_bit_identical_to_the_results_from_before``
compares the default ``Drive()`` against them. A later change to the kernels that moves the
round-off on purpose must regenerate them at the commit before that change, and say so.
At a commit whose modules have other names, edit the two imports below to match.
"""
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from machine import fingerprint  # noqa: E402

from elevator_analysis.simulation.results import LOOP_SIGNALS  # noqa: E402
from elevator_analysis.simulation.simulator import compare, paper_cases  # noqa: E402


def digest(a):
    a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    return hashlib.sha256(a.tobytes()).hexdigest()


def runs() -> dict:
    out = {}
    for variant in ("clean", "disturbed"):
        res = compare(paper_cases(variant=variant, duration=6.0))
        for (case, name), r in res.items():
            out[f"{variant}/{case}/{name}"] = {
                "signals": {s: digest(getattr(r, s)) for s in LOOP_SIGNALS},
                "metrics": {k: float(v).hex() for k, v in r.metrics.items()
                            if not k.startswith("ride")},
            }
    return out


def main(path: str) -> None:
    commit = subprocess.check_output(["git", "rev-parse", "HEAD"], text=True).strip()
    here = fingerprint()
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        data = {"commit": commit, "references": []}
    if data["commit"] != commit:
        raise SystemExit(f"{path} was made at {data['commit']}, this is {commit}")
    data["references"] = [r for r in data["references"] if r["machine"] != here]
    data["references"].append({"machine": here, "runs": runs()})
    Path(path).write_text(json.dumps(data, indent=1, sort_keys=True))
    print(len(data["references"]), "references")


if __name__ == "__main__":
    main(sys.argv[1])
