"""Regenerate the README's fixed-time paragraph (between the ``fixed-time-claims`` markers).

The paragraph is :func:`elevator_analysis.report.fixed_time_claims.convergence_claims` of the
default experiment and the measured observer residual; ``tests/test_fixed_time.py`` checks it.

Usage
-----
.. code-block:: bash

    python studies/update_readme_claims.py            # rewrites README.md in place
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from elevator_analysis.io import atomic_write_text  # noqa: E402
from elevator_analysis.report.fixed_time_claims import convergence_claims  # noqa: E402
from elevator_analysis.verification.fixed_time import (  # noqa: E402
    fixed_time_experiment,
    observer_residual,
)

START, END = "<!-- fixed-time-claims:start -->", "<!-- fixed-time-claims:end -->"


def main() -> int:
    readme = Path(__file__).resolve().parents[1] / "README.md"
    text = readme.read_text()
    if START not in text or END not in text:
        print(f"{readme}: markers {START} ... {END} not found", file=sys.stderr)
        return 2
    claims = convergence_claims(fixed_time_experiment(), observer_residual())
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    atomic_write_text(readme, f"{head}{START}\n{claims}\n{END}{tail}")
    print(claims)
    return 0


if __name__ == "__main__":
    sys.exit(main())
