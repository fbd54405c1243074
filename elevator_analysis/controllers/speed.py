r"""Speed controllers: FOSMC and PISMC (each with or without FASMO) and the PI (docs: theory/laws).

A controller is a description of a law: gains, a design elevator, an information level and
an optional observer. Its :meth:`~SpeedController.prepare` gives the per-run records the
simulator's compiled loop runs (the controller is never changed); ``reset(batch_size, h)``
and ``step(t, v_ref, a_ref, v_meas) -> torque`` on (B,) arrays step the same law by hand,
with ``last = {"s", "d_hat", "torque_unsat"}`` afterwards. Every law works on the
**nominal** rim-speed model of its information level
(:mod:`~elevator_analysis.controllers.information`), built from ``design`` (an
:class:`~elevator_analysis.model.params.ElevatorParams`), never the true plant:

.. math:: \dot v_s = -a\,v_s + b\,(T_e - T_{g,n}) + D, \qquad a = H/J_n,\ b = R/J_n ;

each computes an acceleration-level command ``acc`` and the torque is
``u = (1/b)(acc − D̂) + T_g,n`` for all of them. At the default ``"paper"`` level
``J_n = J`` (sheave and rotor) and ``T_g,n = 0``: the laws as the paper writes them, below.

FOSMC (paper Eq. 53, 57–59)
---------------------------
``e = v_ref − v_s``, ``g(e) = k1 sig^{α1}(e) + k2 sig^{α2}(e)``, ``s = e + ρ I^{α0} g(e)`` and

``u = (1/b)[ v̇_ref + a v_s + ρ D^{1−α0} g(e) + k3 |s|^{1/2} s + k4 sgn(s) − D̂ ]``

so that on the nominal model ``ṡ = −k3|s|^{1/2}s − k4 sgn(s) + (D̂ − D)``. Without an observer
``D̂ = 0`` and ``k4`` must dominate ``|D|``. ``I^{α0}`` is the streaming Grünwald–Letnikov
operator of :mod:`elevator_analysis.fractional.operators` (``FractionalOperator(-α0, h, "soe")``).
``D^{1−α0} g`` is taken as the backward difference of that same output,
``(I_k − I_{k−1})/h``: for GL weights this *is* the GL derivative of order ``1−α0``
(``(1−z)^{1−α0} = (1−z)(1−z)^{−α0}``), so the sampled surface obeys
``s_k − s_{k−1} = e_k − e_{k−1} + h ρ D^{1−α0}g_k`` exactly and one SOE state is saved.
``derivative="operator"`` uses a second ``FractionalOperator(1−α0, h)`` instead (the same
numbers to the SOE tolerance; a test checks it).

PISMC (project's form; docs: theory/laws, PISMC)
-------------------------------
``s = k_p e + k_i ∫e dt`` and ``u = (1/b)[ v̇_ref + a v_s + (k_i/k_p) e + K sgn(s) + λ s − D̂ ]``,
which gives ``ṡ = −k_p(K sgn(s) + λ s + D − D̂)``: ``λ s`` (``reaching_gain``) is the
continuous reaching term, the counterpart of FOSMC's ``k3|s|^{1/2}s``; ``D̂`` is FASMO's
estimate for ``"pismc-obs"`` (zero for ``"pismc"``). The paper does not give its PISMC; this
conventional form is the project's choice (the report says so). ``∫e`` is the backward
rectangle sum ``h Σ e_j``.

PI (the industrial baseline)
----------------------------
``u = (1/b)(v̇_ref + k_p e + k_i ∫e dt) + T_g,n``: a PI on the rim-speed error with the
reference-acceleration feed-forward (:class:`PI`), with the same anti-windup as the others
and no switching term. At the ``"weighing"`` level this is the drive industry's PI,
``(J_eq(m_w)/R)(…) + T_g(m_w)`` with the weighed payload ``m_w``.

Switching function and chattering
---------------------------------
The switch is ``sgn(s)`` — the paper's law — by default (``boundary_layer = 0``). At 1 ms
sampling a large switching gain then chatters: the torque jumps by about ``2 k4/b`` between
samples (that is what ``torque_variation`` measures, and the reason the observer lets
``k4`` be small). ``boundary_layer = φ > 0`` [m/s, the unit of ``s``] replaces ``sgn(s)`` by
``sat(s/φ)``; ``φ ≈ k4 h`` (the width of the sampled sliding band) removes the switching
without changing the law outside the band. It is an option, not the default, so the
comparison is of the paper's laws. Implementation: ``s / max(|s|, φ)`` (exactly ``sgn`` for
``φ = 0``, and 0 at ``s = 0``). Measured on the four paper cases (coupled plant, 1 ms, designed
gains): with ``sgn`` the rim-speed MAE of FOSMC and PISMC is about 0.02 m/s — the sampled
sliding band ``≈ k4 h/2`` — against 5e-4 m/s for FOSMC + FASMO; with ``φ = k4 h`` the torque
variation of all three drops by 100–7000× and their MAEs to about 1e-4 (FOSMC + FASMO) and
4e-4–1.1e-3 m/s (the other two).

Brake release
-------------
At the ``"paper"`` level no controller pre-torques (as in the paper): at the first sample the
sheave feels the gravity imbalance, ``D = −b T_g`` (+21.2 m/s² for the empty car). At the
other levels every law commands ``T_g,n`` at a brake release with zero error. At ``"paper"``
FOSMC without observer and PISMC hold the imbalance because their switching gain exceeds the
bound ``d_max`` of every paper case
(:func:`elevator_analysis.controllers.gains.disturbance_bound`); FOSMC + FASMO relies on the
observer's fixed-time convergence (tens of ms) with its small ``k4``.

Saturation and anti-windup
--------------------------
The torque is clipped to ``±design.torque_limit``. Both integrals use *conditional
integration*: when the previous sample was saturated and the error has the sign that pushes
further into saturation (``(u_unsat − u)·e > 0``), the integrand of this sample is frozen at
zero — ``e`` for PISMC's ``∫e``, ``g(e)`` for FOSMC's ``I^{α0} g(e)`` (the fractional
integral then keeps its fading memory but stops accumulating). The one-sample lag avoids an
algebraic loop through the fractional operator.

A limit of this scheme: it does not undo the integral built up *before* saturation. After a
long overload (a disturbance above the drive's capacity, e.g. −100 m/s² for 1 s against the
nominal 83 m/s² capacity) PISMC's surface ``k_p e + k_i ∫e`` reaches zero with a large
opposite error (−3.7 m/s overshoot, 1 s to recover, measured), while both FOSMC laws
recover within 0.2 s. The paper's cases never saturate.

Every law is written once, as scalar numba code over one run's record, in
:mod:`elevator_analysis._kernels` (``control_step``); ``step()`` here and the simulator's
compiled loop call that same function on the records each controller keeps.

Gains are frozen dataclasses (:class:`FOSMCGains`, :class:`PISMCGains`,
:class:`~elevator_analysis.controllers.observer.ObserverGains`) whose fields may be floats or (B,)
arrays;
their defaults come from :func:`elevator_analysis.controllers.gains.design_gains`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

import elevator_analysis._kernels as K
from elevator_analysis.controllers._batch import batch_of, check_period
from elevator_analysis.controllers._gainbase import GainsBase
from elevator_analysis.controllers.gain_classes import FOSMCGains, PIGains, PISMCGains
from elevator_analysis.controllers.information import (
    NominalModel,
    check_design_payload,
    check_level,
    nominal_model,
)
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.fractional.operators import FractionalOperator
from elevator_analysis.model.params import ElevatorParams

__all__ = ["FOSMCGains", "PISMCGains", "PIGains", "SpeedController", "ControllerRecords", "FOSMC",
           "PISMC", "PI"]

class ControllerRecords(NamedTuple):
    """The per-run records of a speed controller for one batch (:meth:`SpeedController.prepare`).

    Attributes
    ----------
    ctrl : numpy.recarray
        (B,) records of :data:`._kernels.CONTROLLER_DTYPE`: the law, its nominal model and
        its state at brake release.
    obs : numpy.recarray
        (B,) records of :data:`._kernels.OBSERVER_DTYPE` (zeros without an observer).
    ops : numpy.ndarray
        (B, 2, 3, rows): state, decay and weights of the law's fractional operators.
    """

    ctrl: np.recarray
    obs: np.recarray
    ops: np.ndarray


class SpeedController:
    """Common face of the speed controllers.

    A controller is a description of a law: its gains, its nominal model and its observer.
    :meth:`prepare` returns the per-run records the simulator's compiled loop runs, without
    changing the controller, so one controller object can be reused, shared between
    threads, and gives the same result every time. :meth:`reset` and :meth:`step` step the
    same law by hand, outside the simulator (studies and tests): they keep their own state
    in the object.

    Attributes
    ----------
    name : str
        Its name in the controller registry
        (:data:`~elevator_analysis.controllers.registry.CONTROLLER_NAMES`).
    gains : FOSMCGains or PISMCGains or PIGains
        The law's gains.
    design : ElevatorParams
        Nominal model used by the law (``J``, ``H``, ``R``, ``torque_limit``).
    observer : FASMO or None
        Disturbance observer whose estimate the law compensates.
    last : dict of ndarray
        After each :meth:`step`: ``"s"`` sliding variable [m/s], ``"d_hat"`` observer estimate
        [m/s²] (zeros without observer), ``"torque_unsat"`` torque before saturation [N·m].
        New arrays at every step: read or copy them, don't modify them.
    """

    name: str = ""

    def __init__(self, gains: GainsBase, design: ElevatorParams | None,
                 observer: FASMO | None = None, *, information: str | None = None,
                 design_payload: float | None = None):
        self.gains = gains
        if observer is not None and not isinstance(observer, FASMO):
            raise ValueError(f"observer must be a FASMO or None, got {type(observer).__name__}")
        if design is None:
            design = observer.design if observer is not None else ElevatorParams()
        if not isinstance(design, ElevatorParams):
            raise ValueError(f"design must be ElevatorParams, got {type(design).__name__}")
        if observer is not None and observer.design != design:
            raise ValueError("the observer's design must be the controller's design (one "
                             "nominal model); build both with the same ElevatorParams")
        if information is None:
            information = observer.information if observer is not None else "paper"
        if design_payload is None and observer is not None:
            design_payload = observer.design_payload
        self.design = design
        self.information = check_level(information)
        self.design_payload = check_design_payload(design, design_payload)
        if observer is not None and (observer.information, observer.design_payload) != (
                self.information, self.design_payload):
            raise ValueError("the observer's information must be the controller's (one "
                             f"nominal model): the observer has {observer.information!r} at "
                             f"{observer.design_payload:g} kg, the controller "
                             f"{self.information!r} at {self.design_payload:g} kg")
        self.observer = observer
        self.batch_size = 0
        self.h = float("nan")
        self.last: dict[str, np.ndarray] = {}
        self._state: ControllerRecords | None = None

    # ---------------------------------------------------------------- the records
    def prepare(self, cases, h: float) -> ControllerRecords:
        """The per-run records of this controller for a batch, at brake release.

        The controller is not changed. A run's records depend on that run's case only (the
        PI's load-weighing signal is its case's weighed payload; an observer may start from
        its case drive's pre-torque), so a batch equals its runs one by one.

        Parameters
        ----------
        cases : sequence of Case, or int
            One case per run, or a number of runs of no particular case (the design's
            payload is weighed, no drive presets anything).
        h : float
            Sample period [s], > 0.

        Returns
        -------
        ControllerRecords
            ``(ctrl, obs, ops)``, fresh arrays.

        Examples
        --------
        >>> from elevator_analysis.controllers.factory import controller
        >>> rec = controller("fosmc-obs").prepare(2, 1e-3)
        >>> rec.ctrl.shape, rec.ops.shape[:3]
        ((2,), (2, 2, 3))
        """
        B, cases = batch_of(cases)
        h = check_period(h)
        self.gains.check_batch(B)
        rec = K.records(K.CONTROLLER_DTYPE, B)
        K.control_setup(rec, self._kind, self.nominal_model(B if cases is None else cases),
                        torque_limit=self.design.torque_limit, h=h,
                        has_observer=self.observer is not None)
        fields = rec.view(np.ndarray)          # field access without recarray's overhead
        operators = self._law_setup(fields, h)
        # the two operator slots of each run: rows (state, decay, coef) of the longest one
        rows = max([1] + [coef.shape[0] for _, coef, _ in operators])
        ops = np.zeros((B, 2, 3, rows))
        for j, (decay, coef, m) in enumerate(operators):
            ops[:, j, 1, :decay.shape[0]] = decay
            ops[:, j, 2, :coef.shape[0]] = coef
            fields["nexp"][:, j] = m
            fields["nrows"][:, j] = coef.shape[0]
        if self.observer is not None:
            obs = self.observer.prepare(B if cases is None else cases, h)
        else:
            obs = K.records(K.OBSERVER_DTYPE, B)
        return ControllerRecords(rec, obs, ops)

    _kind: int = -1

    def nominal_model(self, cases) -> NominalModel:
        """The law's nominal model of each run at its information level
        (:mod:`~elevator_analysis.controllers.information`).

        Parameters
        ----------
        cases : sequence of Case, or int
            The runs' cases (``"weighing"`` weighs their payloads), or a number of runs.

        Returns
        -------
        NominalModel
            ``(a, b, inv_b, gravity)``, (B,) arrays.

        Examples
        --------
        >>> from elevator_analysis.controllers.factory import controller
        >>> float(controller("pi", information="nominal").nominal_model(1).gravity[0])
        0.0
        """
        B, cases = batch_of(cases)
        return nominal_model(self.design, self.information, self.design_payload, cases, B)

    def _law_setup(self, rec: np.ndarray, h: float) -> list:  # pragma: no cover
        """Fill the law's record of the (B,) controller records ``rec``
        (:mod:`elevator_analysis._kernels`); returns the operators' ``(decay, coef, n_exp)``."""
        raise NotImplementedError

    # ---------------------------------------------------------------- by hand
    def reset(self, batch_size: int, h: float, cases=None) -> None:
        """Start ``batch_size`` loops sampled every ``h`` [s] for :meth:`step` (by hand).

        Parameters
        ----------
        batch_size : int
            Number of runs ``B``, >= 1.
        h : float
            Sample period [s], > 0.
        cases : sequence of Case, optional
            The runs' cases (as :meth:`prepare` takes them), ``batch_size`` of them.
        """
        B = int(batch_size)
        if B < 1 or B != batch_size:
            raise ValueError(f"batch_size must be a whole number >= 1, got {batch_size!r}")
        if cases is not None and len(cases) != B:
            raise ValueError(f"cases must hold batch_size = {B} cases, got {len(cases)}")
        self._state = self.prepare(B if cases is None else cases, h)
        self.batch_size, self.h = B, float(h)
        if self.observer is not None:        # by hand, the law steps its observer's records
            self.observer.reset(B, h, cases=cases)
        self.last = {"s": np.zeros(B), "d_hat": np.zeros(B), "torque_unsat": np.zeros(B)}

    def step(self, t: float, v_ref, a_ref, v_meas) -> np.ndarray:
        """One sample of the law, by hand (after :meth:`reset`).

        Parameters
        ----------
        t : float
            Sample time [s] (unused by the laws; the fractional operators count samples).
        v_ref, a_ref : ndarray (B,) or float
            Reference rim speed [m/s] and acceleration [m/s²] at ``t``.
        v_meas : ndarray (B,)
            Measured rim speed [m/s].

        Returns
        -------
        ndarray (B,)
            Saturated torque ``u_k`` [N·m] to hold over ``[t_k, t_{k+1}]`` (a new array). The
            observer (if any) is fed this controller's own last torque (the simulator feeds
            it the torque the drive applied).
        """
        if self._state is None:
            raise ValueError(f"reset the controller {self.name!r} before stepping it by hand")
        B = self.batch_size

        def batch(x):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (B,)))

        ctrl, obs, ops = self._state
        if self.observer is not None:
            obs = self.observer.records
        u = np.empty(B)
        K.control_batch(ctrl, obs, ops, batch(v_ref), batch(a_ref), batch(v_meas),
                        np.array(K.Fields(ctrl).u), u)
        c = K.Fields(ctrl)
        self.last = {"s": np.array(c.s), "d_hat": np.array(c.d_hat),
                     "torque_unsat": np.array(c.u_unsat)}
        return u

    def to_dict(self) -> dict[str, Any]:
        """``{"name", "gains", "observer"}`` (observer gains or ``None``).

        ``controller(d["name"], gains=d["gains"], observer_gains=d["observer"])`` rebuilds it.

        Returns
        -------
        dict
            ``{"name": str, "gains": dict, "observer": dict or None}``.
        """
        return {"name": self.name, "gains": self.gains.to_dict(),
                "observer": None if self.observer is None else self.observer.gains.to_dict()}

    def __repr__(self) -> str:
        level = (f"information={self.information!r}" if self.information == "paper" else
                 f"information={self.information!r}, design_payload={self.design_payload:g} kg")
        return f"{type(self).__name__}(name={self.name!r}, {level}, gains={self.gains!r})"


class FOSMC(SpeedController):
    """Fractional-order fixed-time sliding-mode speed controller (docs: theory/laws, FOSMC).

    Parameters
    ----------
    gains : FOSMCGains, optional
        Controller gains; defaults to :class:`FOSMCGains` (the designed gains *with* observer
        would be too small a ``k4`` without one: use :func:`controller` for the named sets).
    observer : FASMO or None
        Disturbance observer whose ``D̂`` is compensated; ``None`` is the paper's benchmark 1.
    design : ElevatorParams, optional
        Nominal elevator of the law; by default the observer's design, else nominal. It must
        equal the observer's design.
    derivative : {"difference", "operator"}
        How ``D^{1−α0} g`` is computed (module docstring).
    information : {"paper", "nominal", "weighing"}, optional
        What the law knows of the elevator: its nominal model and feed-forward torque
        (:mod:`~elevator_analysis.controllers.information`). Default the observer's level,
        else ``"paper"``.
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level (and of ``"weighing"`` for a run of no
        particular case); default half the rated load (the observer's, with one).

    Examples
    --------
    >>> import numpy as np
    >>> from elevator_analysis.controllers.factory import controller
    >>> c = controller("fosmc-obs")
    >>> c.reset(2, 1e-3)
    >>> u = c.step(0.0, np.zeros(2), np.zeros(2), np.zeros(2))
    >>> u.shape, sorted(c.last)
    ((2,), ['d_hat', 's', 'torque_unsat'])
    """

    _kind = K.FOSMC

    def __init__(self, gains: FOSMCGains | None = None, observer: FASMO | None = None,
                 design: ElevatorParams | None = None, *, derivative: str = "difference",
                 information: str | None = None, design_payload: float | None = None):
        gains = FOSMCGains() if gains is None else gains
        if not isinstance(gains, FOSMCGains):
            raise ValueError(f"gains must be FOSMCGains, got {type(gains).__name__}")
        if derivative not in ("difference", "operator"):
            raise ValueError(f"derivative must be 'difference' or 'operator', got {derivative!r}")
        super().__init__(gains, design, observer, information=information,
                         design_payload=design_payload)
        self.derivative = derivative
        self.name = "fosmc" if observer is None else "fosmc-obs"

    def _law_setup(self, rec: np.ndarray, h: float) -> list:
        a0 = self.gains.surface_order
        ops = [FractionalOperator(-a0, h, "soe", check_finite=False).kernel_arrays()]
        if self.derivative == "operator":
            ops.append(FractionalOperator(1.0 - a0, h, "soe", check_finite=False)
                       .kernel_arrays())
        K.fosmc_setup(rec["fosmc"], self.gains,
                      operator_derivative=self.derivative == "operator")
        return ops


class PISMC(SpeedController):
    """PI sliding-mode speed controller (project's conventional form; docs: theory/laws, PISMC).

    Parameters
    ----------
    gains : PISMCGains, optional
        Controller gains; defaults to :class:`PISMCGains`.
    design : ElevatorParams, optional
        Nominal elevator of the law (nominal by default; the observer's when it has one).
    observer : FASMO or None
        Disturbance observer whose ``D̂`` is compensated (``−D̂/b``): ``"pismc-obs"``, the
        ablation that separates the observer's contribution from the fractional surface's.
    information : {"paper", "nominal", "weighing"}, optional
        What the law knows of the elevator: its nominal model and feed-forward torque
        (:mod:`~elevator_analysis.controllers.information`). Default the observer's level,
        else ``"paper"``.
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level (and of ``"weighing"`` for a run of no
        particular case); default half the rated load (the observer's, with one).

    Examples
    --------
    >>> import numpy as np
    >>> from elevator_analysis.controllers.factory import controller
    >>> c = controller("pismc")
    >>> c.reset(1, 1e-3)
    >>> float(c.step(0.0, np.ones(1), np.zeros(1), np.zeros(1))[0]) > 0
    True
    >>> controller("pismc-obs").observer is not None
    True
    """

    _kind = K.PISMC

    def __init__(self, gains: PISMCGains | None = None, design: ElevatorParams | None = None,
                 observer: FASMO | None = None, *, information: str | None = None,
                 design_payload: float | None = None):
        gains = PISMCGains() if gains is None else gains
        if not isinstance(gains, PISMCGains):
            raise ValueError(f"gains must be PISMCGains, got {type(gains).__name__}")
        super().__init__(gains, design, observer, information=information,
                         design_payload=design_payload)
        self.name = "pismc" if observer is None else "pismc-obs"

    def _law_setup(self, rec: np.ndarray, h: float) -> list:
        K.pismc_setup(rec["pismc"], self.gains)
        return []


class PI(SpeedController):
    """Industrial PI speed controller: the baseline a real elevator drive ships.

    A PI loop on the rim-speed error ``e = v_ref − v`` with the reference-acceleration
    feed-forward, ``acc = a_ref + k_p e + k_i ∫e dt`` (no friction term), and the same
    conditional-integration anti-windup as the sliding-mode laws. Like every law, its torque
    is ``u = (J_n/R) acc + T_g,n`` on the nominal model of its information level: at
    ``"weighing"`` that is ``(J_eq(m_w)/R)(a_ref + k_p e + k_i ∫e) + T_g(m_w)``, what real
    drives ship, with ``J_eq = J + R²(m_car,empty + m_w + m_cwt)`` the whole inertia
    reflected to the sheave and ``m_w`` each run's weighed payload (the true payload plus
    the case drive's ``load_weighing_error``); at ``"paper"`` (the default, the sliding-mode
    laws' information) ``(J/R) acc`` with no gravity term.

    Parameters
    ----------
    gains : PIGains, optional
        Controller gains; defaults to :class:`PIGains`.
    design : ElevatorParams, optional
        Nominal elevator of the law (nominal by default).
    information : {"paper", "nominal", "weighing"}, optional
        What the law knows of the elevator: its nominal model and feed-forward torque
        (:mod:`~elevator_analysis.controllers.information`). Default the observer's level,
        else ``"paper"``.
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level (and of ``"weighing"`` for a run of no
        particular case); default half the rated load (the observer's, with one).

    Examples
    --------
    >>> import numpy as np
    >>> from elevator_analysis.controllers.factory import controller
    >>> c = controller("pi", information="nominal", design_payload=0.0)
    >>> c.reset(1, 1e-3)
    >>> u = c.step(0.0, np.zeros(1), np.zeros(1), np.zeros(1))   # at rest: the pre-torque
    >>> bool(np.isclose(u[0], c.design.gravity_torque))
    True
    """

    name = "pi"

    _kind = K.PI

    def __init__(self, gains: PIGains | None = None, design: ElevatorParams | None = None, *,
                 information: str | None = None, design_payload: float | None = None):
        gains = PIGains() if gains is None else gains
        if not isinstance(gains, PIGains):
            raise ValueError(f"gains must be PIGains, got {type(gains).__name__}")
        super().__init__(gains, design, None, information=information,
                         design_payload=design_payload)

    def _law_setup(self, rec: np.ndarray, h: float) -> list:
        K.pi_setup(rec["pi"], self.gains)
        return []
