"""The closed loop's laws, each written once as scalar numba code over one run's state.

Every per-sample law of the toolkit lives in this package, and nowhere else, one module per
law with its record, the setup of its coefficients and its step:

* :mod:`.fractional`: :func:`soe_step`, the streaming sum-of-exponentials Grünwald–Letnikov
  operator (``FractionalOperator`` ``"soe"``);
* :mod:`.observer`: :func:`observer_setup`, :func:`observer_step`, FASMO (docs: theory/laws, FASMO);
* :mod:`.fosmc`, :mod:`.pismc`, :mod:`.pi`: the speed controllers' laws (docs: theory/laws), and
  :mod:`.control`: :func:`control_step`, which runs the observer and the law of a record's
  ``kind`` and turns its command into a torque on the nominal model, in one place for all;
* :mod:`.drive`: :func:`drive_setup`, :func:`measure` and :func:`drive_step`, the drive
  between the controller and the motor (:func:`drive_series`: a logged command applied);
* :mod:`.excitation`: :func:`excitation_step`, the commissioning excitation the drive adds
  to the command (a record nested in the drive's);
* :mod:`.plant`: :func:`plant_step`, the sampled plant (exact ZOH on the interpolated
  stiffness tables);
* :mod:`.loop`: :func:`run_batch`, the time loop, one run per iteration of a
  ``numba.prange`` loop;
* :mod:`.common`: the compilation settings, :func:`records` and :class:`Fields`.

Every file of this package is covered by the compiled-code cache's hash
(:data:`elevator_analysis._jitcache.COMPILED_SOURCES`), so a law may call a law of another
file and a cached caller never keeps a stale callee.

State and parameters of a run are **records** of numpy structured arrays (one element per
run; the dtypes are defined below): one run is one :data:`RUN_DTYPE` record whose nested
records are its controller, observer, plant, drive, running metrics and divergence checks,
so a law reads ``f.k4`` or writes ``p.integral``. The fractional operators' variable-length
rows are per-run rows of a 4-D array. A run's numbers depend on its own records only, so a
batch equals its runs one by one, bit for bit, by construction.

With ``NUMBA_DISABLE_JIT=1`` the same source runs as plain Python (numpy ``recarray``
records have the same attribute access), for debugging and coverage.

One sample of run ``r`` at ``t_k = k h`` (:func:`run_one`):

1. measurement: ``v_k = R θ̇_k``, or the encoder's count difference (+ the run's seeded noise);
2. observer: ``D̂_k`` from ``v_k`` and the torque the drive **applied** over the last sample;
3. controller: the torque command (saturated at the design limit, with anti-windup);
4. drive: the torque applied to the motor (saturation at the true drive's limit, then the
   computation delay and the current-loop lag);
5. plant: hold the torque and the load over ``[t_k, t_{k+1}]``;
6. logs, running metrics and divergence checks.
"""

from __future__ import annotations

from elevator_analysis._kernels.common import (
    Fields,
    fma,
    in_threads,
    jit,
    law,
    max_nan,
    power,
    records,
)
from elevator_analysis._kernels.control import (
    CONTROLLER_DTYPE,
    FOSMC,
    KINDS,
    PI,
    PISMC,
    control_batch,
    control_setup,
    control_step,
)
from elevator_analysis._kernels.drive import (
    DELAY_SLOTS,
    DRIVE_DTYPE,
    drive_series,
    drive_setup,
    drive_step,
    measure,
)
from elevator_analysis._kernels.excitation import (
    EXCITATION_DTYPE,
    excitation_series,
    excitation_setup,
    excitation_step,
)
from elevator_analysis._kernels.fosmc import FOSMC_DTYPE, PHI_FLOOR, fosmc_setup, fosmc_step
from elevator_analysis._kernels.fractional import soe_batch, soe_step
from elevator_analysis._kernels.loop import (
    CAUSES,
    CHECK_DTYPE,
    LOG_A_CAR,
    LOG_A_SHEAVE,
    LOG_D_HAT,
    LOG_D_TRUE,
    LOG_S,
    LOG_TORQUE,
    LOG_V_CAR,
    LOG_V_MEAS,
    LOG_V_SHEAVE,
    LOG_X_CAR,
    LOGGED,
    METRICS_DTYPE,
    RUN_DTYPE,
    finish,
    run_batch,
    run_one,
    run_serial,
    sample_control,
    sample_finish,
    sample_measure,
)
from elevator_analysis._kernels.observer import (
    OBSERVER_DTYPE,
    THETA_FLOOR,
    observer_batch,
    observer_setup,
    observer_step,
)
from elevator_analysis._kernels.pi import PI_DTYPE, pi_setup, pi_step
from elevator_analysis._kernels.pismc import PISMC_DTYPE, pismc_setup, pismc_step
from elevator_analysis._kernels.plant import (
    PLANT_DTYPE,
    Z_A_CAR,
    Z_A_RIM,
    Z_OMEGA,
    Z_THETA,
    Z_V_CAR,
    Z_V_CWT,
    Z_X_CAR,
    Z_X_CWT,
    plant_batch,
    plant_step,
    table_expm,
)

__all__ = [
    "Fields", "fma", "in_threads", "jit", "law", "max_nan", "power", "records",
    "CONTROLLER_DTYPE", "FOSMC", "KINDS", "PI", "PISMC", "control_batch", "control_setup",
    "control_step",
    "DELAY_SLOTS", "DRIVE_DTYPE", "drive_series", "drive_setup", "drive_step", "measure",
    "EXCITATION_DTYPE", "excitation_series", "excitation_setup", "excitation_step",
    "FOSMC_DTYPE", "PHI_FLOOR", "fosmc_setup", "fosmc_step",
    "soe_batch", "soe_step",
    "CAUSES", "CHECK_DTYPE", "LOG_A_CAR", "LOG_A_SHEAVE", "LOG_D_HAT", "LOG_D_TRUE", "LOG_S",
    "LOG_TORQUE", "LOG_V_CAR", "LOG_V_MEAS", "LOG_V_SHEAVE", "LOG_X_CAR", "LOGGED",
    "METRICS_DTYPE", "RUN_DTYPE", "finish", "run_batch", "run_one", "run_serial",
    "sample_control", "sample_finish", "sample_measure",
    "OBSERVER_DTYPE", "THETA_FLOOR", "observer_batch", "observer_setup", "observer_step",
    "PI_DTYPE", "pi_setup", "pi_step",
    "PISMC_DTYPE", "pismc_setup", "pismc_step",
    "PLANT_DTYPE", "Z_A_CAR", "Z_A_RIM", "Z_OMEGA", "Z_THETA", "Z_V_CAR", "Z_V_CWT",
    "Z_X_CAR", "Z_X_CWT", "plant_batch", "plant_step", "table_expm",
]
