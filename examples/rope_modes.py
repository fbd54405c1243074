"""
The rope modes a speed loop must live with
==========================================

The coupled model of the nominal elevator: its modes named by their shape, the Bode plots
of the paper model against the coupled model, and how the rope modes move as the car
travels and the load changes. The rope anti-resonance is where a loop that measures the
sheave's speed stops seeing the car; the designed controllers keep their bandwidth an
octave below the lowest one.

Settings come from the environment, as in the API tour: ``EA_TOUR_OUT`` is the folder for
the figures (default: a new temporary one).
"""

# %%
import os
import tempfile
from pathlib import Path

import numpy as np

import elevator_analysis as ea
from elevator_analysis.plots.model import plot_bode_comparison, plot_rope_resonance_map

OUT = Path(os.environ.get("EA_TOUR_OUT") or tempfile.mkdtemp(prefix="ea_modes_"))
OUT.mkdir(parents=True, exist_ok=True)

# %%
# Modes of the empty car at the bottom landing
# --------------------------------------------
# Each mode is named by its shape: the share of the rope strain energy in the car's rope
# tells the car-side mode from the counterweight-side one.

empty = ea.ElevatorParams()
for m in ea.modal_table(empty, car_position=0.0):
    print(f"{m.name:>20}: {m.frequency_hz:6.2f} Hz, damping {m.damping_ratio:.3f}")

# %%
# Paper model against coupled model
# ---------------------------------
# The paper's sheave does not feel the ropes: its torque-to-rim-speed response is a
# first-order lag. The coupled model has the anti-resonance and resonance pair.

pair = ea.resonance_pair(empty)
print(f"anti-resonance {pair.antiresonance_hz:.2f} Hz, resonance {pair.resonance_hz:.2f} Hz")
ea.save_figure(plot_bode_comparison(ea.frequency_comparison(empty, 0.0)),
               OUT / "modes_bode.png")

# %%
# Over the travel and the payload
# -------------------------------
# The car rope shortens as the car rises, so its mode climbs; the counterweight rope, now
# the longer one, carries the lower mode from mid-travel on.

rmap = ea.rope_resonance_map(empty, positions=np.linspace(0.0, empty.travel, 13),
                             payloads=[0.0, 800.0, 1600.0])
ea.save_figure(plot_rope_resonance_map(rmap), OUT / "modes_travel.png")
limit = ea.bandwidth_limit(empty, payloads=[0.0, 1600.0], positions=[0.0, 30.0, 60.0])
print(f"lowest anti-resonance {limit.antiresonance_hz:.2f} Hz "
      f"(payload {limit.payload:g} kg, car at {limit.car_position:g} m): keep the speed "
      f"loop below {limit.max_bandwidth_hz:.2f} Hz")
