"""
Five controllers on one ride, and at equal effort
=================================================

The paper's case 4 (1300 kg on the fast profile) with all five controllers, designed gains
and the paper's sign switching. FOSMC and PISMC without the observer need a switching gain
above the whole disturbance; sampled at h, their torque chatters by thousands of N·m, so
the figure draws them as a min–max band on panels of their own. Then the fair comparison:
every controller tuned to its best by the same rule, as the Pareto fronts shipped with the
package, compared at equal effort.

The runs use the paper's sample period, 1 ms (the designed gains are for it);
``EA_TOUR_OUT`` is the folder for the figures (default: a new temporary one).
"""

# %%
import os
import tempfile
from pathlib import Path

import elevator_analysis as ea
from elevator_analysis.robustness.pareto import effort_budgets

OUT = Path(os.environ.get("EA_TOUR_OUT") or tempfile.mkdtemp(prefix="ea_five_"))
OUT.mkdir(parents=True, exist_ok=True)

# %%
# The paper's setup: sign switching, designed gains
# -------------------------------------------------

case4 = {4: ea.paper_cases(h=1e-3)[4]}
results = ea.compare(case4)                    # five controllers, one batched loop
for row in ea.comparison_rows(results):
    print(f"{row['controller']:>10}: rim RMSE {row['rmse']:.2e} m/s, "
          f"torque variation {row['torque_variation']:.3g} N·m")
ea.save_figure(results.plot(case=4), OUT / "five_case4.png")

# %%
# At equal information and equal effort
# --------------------------------------
# With load weighing (every law knows the weighed payload), each controller's point within
# the smallest torque-variation budget, fixed before tuning, chosen by its training values.

fronts = ea.shipped_fronts(information="weighing")
budget = effort_budgets(fronts)[0]
print(f"budget {budget:.3g} N·m")
for row in ea.equal_effort_table(fronts, [budget]):
    print(f"{row['controller']:>10}: held-out RMSE {row['held_out_rmse']:.3g} m/s, "
          f"car {row['held_out_car_rmse']:.3g} m/s")
ea.save_figure(fronts.plot(), OUT / "five_fronts.png")
