"""
The Python API tour, with figures
=================================

The README's "Python API in ten lines", step by step, plus what a result gives back: a short
```repr```, ```.plot()``` (a :class:`matplotlib.figure.Figure`, never shown: saved with
``ea.save_figure``), ``.to_pandas()`` and ``.to_csv()``.

Run it as a script (``python examples/api_tour.py``); its ``# %%`` cells also open as a
notebook (the percent format of Jupytext, VS Code and Spyder). Settings come from the
environment:

- ``EA_TOUR_OUT``: directory for the figures and CSV files (default: a new temporary one);
- ``EA_TOUR_H``: sample period of the simulations [s] (default 0.001, the paper's); the
  test of this script and the documentation's gallery use a coarse 0.005.
"""

# %%
import os
import tempfile
from pathlib import Path

import elevator_analysis as ea

OUT = Path(os.environ.get("EA_TOUR_OUT") or tempfile.mkdtemp(prefix="ea_tour_"))
OUT.mkdir(parents=True, exist_ok=True)
H = float(os.environ.get("EA_TOUR_H", "1e-3"))
print(f"figures and tables go to {OUT} (h = {H * 1e3:g} ms)")

# %%
# The elevator and its modes
# --------------------------
# The nominal elevator with five passengers; the coupled model's modes at the bottom landing.

# %%
params = ea.ElevatorParams().with_passengers(5)            # nominal elevator, 5 x 65 kg
modes = ea.modal_table(params, car_position=0.0)            # coupled model, bottom landing
print([(m.name, round(m.frequency_hz, 2)) for m in modes])

# %%
# One closed-loop run
# -------------------
# The paper's case 2 with FOSMC + observer on the physical plant. The result's ``repr`` names
# the case, the controller and the key metrics; ``.plot()`` draws speed tracking, car speed,
# tracking error and torque; ``panels=`` picks other signals (any of ``result.signals``).

# %%
case = ea.paper_cases(h=H)[2]                               # the paper's case 2
result = ea.simulate(case, ea.controller("fosmc-obs"))
print(result)
print(result.metrics["rmse"], result.metrics["car_rmse"])   # m/s
result.to_csv(OUT / "case2.csv")                            # t, v_ref, v_sheave, v_car, ...
ea.save_figure(result.plot(), OUT / "case2.png")
ea.save_figure(result.plot(["disturbance", "x_car"]), OUT / "case2_disturbance.png")

# %%
# With pandas installed (``pip install 'elevator-analysis[pandas]'``) the signals are a
# DataFrame, one row per sample, with the units in ``attrs``.

# %%
try:
    df = result.to_pandas()
except ModuleNotFoundError as exc:
    print(exc)
else:
    print(df[["t", "v_ref", "v_sheave", "torque"]].describe().loc[["mean", "max"]])
    print(df.attrs["units"]["torque"])

# %%
# The paper's comparison
# ----------------------
# Four cases × five controllers in one batched time loop. ``compare`` returns a dict
# ``{(case, controller): SimulationResult}`` with ``.plot()`` (every case side by side, or one
# with ``case=``) and ``.to_pandas()`` (one row per run).

# %%
results = ea.compare(ea.paper_cases(h=H))
ea.save_figure(results.plot(), OUT / "comparison.png")
ea.save_figure(results.plot(case=4), OUT / "comparison_case4.png")
for row in ea.reductions(results)[:4]:
    print(row)
try:
    table = results.to_pandas()
except ModuleNotFoundError as exc:
    print(exc)
else:
    print(table.pivot(index="case", columns="controller", values="rmse"))

# %%
# A minimum-time trip (CasADi + IPOPT)
# ------------------------------------
# A ``Profile``'s ``repr`` gives its duration, distance and peaks; ``.plot()`` its position,
# velocity, acceleration and jerk.

# %%
trip = ea.optimal_profile(13.2075, v_max=2.5, a_max=1.5, j_max=1.0)   # IPOPT
print(trip)
print(trip.duration)                                                  # s
ea.save_figure(trip.plot(), OUT / "trip.png")

# %%
# Fixed-time bounds
# -----------------

# %%
print(ea.settling_bounds(ea.controller("fosmc-obs"), d_max=0.72))

# %%
print("written:", ", ".join(sorted(p.name for p in OUT.iterdir())))
