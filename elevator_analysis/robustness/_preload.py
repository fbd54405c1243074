"""Imported by the ``forkserver`` of a sweep's worker pool before it forks any worker.

The fork server loads the simulator and its compiled single-run loop from numba's disk cache
once (:func:`~elevator_analysis.simulation.loop.warm_up`, one 10 ms run that starts no
threads), so each worker it forks starts with them loaded instead of importing and loading
them itself.
"""

from __future__ import annotations

from elevator_analysis.simulation.loop import warm_up

warm_up()
