"""The sampled-data simulator: one time loop for B closed loops of any speed controller.

Sample ``k`` at ``t_k = k h`` (docs: theory/model, The plant):

1. measure the rim speed ``v_k = R θ̇_k`` (plus the case's seeded noise);
2. the controller (with its observer) computes the saturated torque ``u_k``;
3. the drive limits it to the true plant's ``±torque_limit``;
4. the physical plant holds ``u_k`` and ``T_load,k = T_g + T_f(θ̇_k) + T_ext(t_k)`` over
   ``[t_k, t_{k+1}]`` (exact ZOH, :class:`~elevator_analysis.model.plant.SampledPlant`).

The run starts at rest at brake release: ropes at their static stretch (δ = 0). The case's
:class:`~elevator_analysis.simulation.drive.Drive` adds the encoder to step 1 and the computation
delay
and current-loop lag to step 3; a drive with a lag or a delay holds the weighed load's
pre-torque before the first sample (the ideal default drive applies the first command at
once, so nothing is held).

:func:`simulate_batch` runs ``B = len(cases)`` loops at once with parameters that differ from
run to run; :func:`simulate` is ``simulate_batch([case], controller)[0]`` (one code path).
:class:`ControllerGroup` runs several controllers over slices of one batch, and
:func:`compare` uses it to run the paper's 4 cases × 5 controllers in a single time loop.

This module is the simulator's one import; the code lives by role in :mod:`.loop` (the
preparation and run of the time loop), :mod:`.groups` (controller groups and the interface of
a controller written in Python) and :mod:`.comparison` (cases × controllers and their
tables).

Examples
--------
>>> from elevator_analysis.simulation.cases import paper_cases
>>> from elevator_analysis.controllers.factory import controller
>>> res = simulate(paper_cases(h=2e-3)[1], controller("pismc"))
>>> res.metrics["rmse"] < 0.05, res.signals["torque"][1]
(True, 'N·m')
"""

from __future__ import annotations

from elevator_analysis.simulation.cases import Case, Disturbance, Noise, paper_cases
from elevator_analysis.simulation.comparison import compare, comparison_rows, reductions
from elevator_analysis.simulation.groups import Block, ControllerGroup
from elevator_analysis.simulation.loop import (
    ROPE_STRETCH_BOUND,
    START_JERK_WINDOW,
    simulate,
    simulate_batch,
)
from elevator_analysis.simulation.results import (
    BatchResult,
    ComparisonResult,
    SimulationResult,
)

__all__ = [
    "Case", "Disturbance", "Noise", "paper_cases",
    "simulate", "simulate_batch", "compare", "ControllerGroup", "comparison_rows",
    "reductions", "Block",
    "SimulationResult", "BatchResult", "ComparisonResult", "ROPE_STRETCH_BOUND",
    "START_JERK_WINDOW",
]
