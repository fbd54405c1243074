"""Model analysis study: modes, Bode comparison, pole-zero map and rope-resonance map.

A thin caller of :mod:`elevator_analysis.model.analysis`; writes figures (PNG) and CSV tables into
an output directory.

Usage
-----
.. code-block:: bash

    python studies/model_analysis.py                 # into reports/studies/model
    python studies/model_analysis.py /tmp/model      # elsewhere
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from elevator_analysis.io import atomic_path, atomic_write_text  # noqa: E402
from elevator_analysis.model.analysis import (  # noqa: E402
    bandwidth_limit,
    frequency_comparison,
    modal_table,
    pole_zero_data,
    resonance_pair,
    rope_resonance_map,
)
from elevator_analysis.model.params import ElevatorParams  # noqa: E402
from elevator_analysis.plots.model import (  # noqa: E402
    plot_bode_comparison,
    plot_pole_zero_map,
    plot_rope_resonance_map,
)


def _save(fig, path: Path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight")


def _modes_csv(params: ElevatorParams) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["model", "payload_kg", "position_m", "mode", "frequency_hz", "damping_ratio",
                "eigenvalue_real", "eigenvalue_imag", "car_rope_share"])
    for model in ("coupled", "paper"):
        for payload in (0.0, params.rated_load):
            for x in (0.0, 0.5 * params.travel, params.travel):
                for m in modal_table(params.with_payload(payload), x, model):
                    w.writerow([model, payload, x, m.name, repr(m.frequency_hz),
                                repr(m.damping_ratio), repr(m.eigenvalue.real),
                                repr(m.eigenvalue.imag), repr(m.car_rope_share)])
    return buf.getvalue()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="reports/studies/model",
                    help="output directory (default reports/studies/model)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    params = ElevatorParams()

    atomic_write_text(out / "modes.csv", _modes_csv(params))
    for x in (0.0, params.travel):
        _save(plot_bode_comparison(frequency_comparison(params, x)), out / f"bode_x{x:g}.png")
    _save(plot_pole_zero_map(pole_zero_data(params)), out / "pole_zero.png")
    for model in ("coupled", "paper"):
        rmap = rope_resonance_map(params, model=model)
        rmap.to_csv(out / f"rope_resonance_{model}.csv")
        _save(plot_rope_resonance_map(rmap), out / f"rope_resonance_{model}.png")

    rp = resonance_pair(params, 0.0)
    bw = bandwidth_limit(params)
    print(f"anti-resonance {rp.antiresonance_hz:.3f} Hz, resonance {rp.resonance_hz:.3f} Hz "
          f"(empty car, bottom); worst anti-resonance {bw.antiresonance_hz:.3f} Hz at "
          f"{bw.payload:g} kg, {bw.car_position:g} m -> speed-loop bandwidth <= "
          f"{bw.max_bandwidth_hz:.3f} Hz")
    print(f"written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
