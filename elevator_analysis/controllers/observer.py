r"""Fixed-time adaptive sliding-mode disturbance observer, FASMO (paper Eq. 31–34).

Its law and choices are in the theory notes (docs: theory/laws, FASMO).

The observer runs on the nominal rim-speed model (docs: theory/model, The controlled variable
and the nominal model),

.. math:: \dot v = -\frac{H}{J} v + b\,u + D, \qquad b = R/J,

and uses **measured signals only**: the sampled rim speed ``v_k`` [m/s] and the torque
``u_{k-1}`` [N·m] actually applied (held) over the last sample interval. With
``e_o = η − v`` the continuous-time law is

* ``η̇ = −(H/J) v + b u − β1 sig^{ϕ1}(e_o) − γ1 sig^{φ1}(e_o) − α1 e_o + D̂``        (32)
* ``s_o = ė_o + β1 sig^{ϕ1}(e_o) + γ1 sig^{φ1}(e_o) + α1 e_o``                        (33)
* ``D̂̇ = −β2 sig^{ϕ2}(s_o) − γ2 sig^{φ2}(s_o) − α2 s_o − Θ̂ sgn(s_o)``               (33)
* ``Θ̂̇ = ϑ |s_o|``, ``Θ̂(0) ≥ 0``                                                      (34)

with ``sig^a(x) = sgn(x)|x|^a``, ``ϕ > 1`` and ``0 < φ < 1``.

The adaptive gain (34) only grows. With measurement noise ``|s_o|`` never settles at zero, so
``Θ̂`` keeps rising (measured: to 98 m/s³ in 10 s with 1 mm/s speed noise, against 0.3
without); the law is the paper's, reproduced as written.

How it is sampled
-----------------
Substituting (32) into (33) gives ``s_o = D̂ − (v̇ + (H/J) v − b u) = D̂ − D`` *identically*:
the ``β1, γ1, α1`` terms cancel, so ``e_o`` never influences ``D̂``. The sampled observer keeps
that identity exactly. Over ``[t_{k-1}, t_k]`` the nominal model with the held torque and a
constant disturbance is integrated exactly (zero-order hold), which inverts to the
*measured disturbance*

.. math:: D^m_k = \frac{v_k - e^{-a h} v_{k-1}}{(1 - e^{-a h})/a} - b\,u_{k-1},
          \qquad a = H/J,

the interval mean of ``D`` (exact for a constant ``D`` on the nominal plant, at any ``h``).
This is ``ė_o`` taken from the difference of the measured speed between samples (never the
simulator's true acceleration); then ``s_k = D̂_{k-1} − D^m_k``.

**Semi-implicit update (the stability fix).** With ``s`` the estimation error the estimate
obeys ``ṡ = −F(s) − Ḋ`` where ``F(s) = sgn(s)(β2|s|^{ϕ2} + γ2|s|^{φ2} + α2|s| + Θ̂)``. An
explicit Euler step ``s⁺ = s − hF(s)`` is unstable once
``h F'(s) = h(ϕ2 β2|s|^{ϕ2−1} + α2) > 2`` — exactly what a large ``s`` such as the brake-release
jump of ``D`` to the gravity imbalance produces — and chatters at ``±h(γ2|s|^{φ2} + Θ̂)``
near zero because the low-power and sign terms have infinite gain there. The update used here
freezes the *gain* ``F(s)/s`` at the start of the step and treats ``s⁺`` implicitly:

.. math:: s^+ = \frac{s}{1 + h\,F(s)/s}
          = s \frac{|s|}{|s|(1 + h α_2) + h(β_2|s|^{ϕ_2} + γ_2|s|^{φ_2} + Θ̂)},
          \qquad \hat D_k = \hat D_{k-1} + (s^+ - s).

The factor lies in ``(0, 1]`` for every ``s``, gain and ``h``: the error shrinks monotonically
and never changes sign within a step (no numerical chattering), and for small ``hF/s`` it is
Euler's step to first order. Then ``Θ̂_k = Θ̂_{k-1} + h ϑ |s_k|`` (explicit; it only grows).
``scheme="explicit"`` gives the plain Euler step for comparison. With the default gains at
h = 1 ms the explicit step is locally unstable at the empty-car brake release
(``hF'(s) ≈ 2.4`` at ``|s| = 21`` m/s²): it overshoots by 20 % and then chatters; it diverges at
h = 2 ms, or at 1 ms once ``|s| > 35.6`` m/s² (``|1 − hF(s)/s| > 1``). The semi-implicit step
is monotone in all of these (tests/test_observer.py).

The auxiliary state ``e_o`` (hence ``η = e_o + v``) is propagated only when
``auxiliary=True`` (diagnostics; it costs about a third more), with the same frozen-gain
semi-implicit step ``e_k = (e_{k-1} + h s_k)/(1 + h G_1(e_{k-1}))``,
``G_1(e) = α1 + β1|e|^{ϕ1−1} + γ1|e|^{φ1−1}``, so that (33) holds at every sample with the
difference quotient: ``s_k = (e_k − e_{k-1})/h + G_1(e_{k-1}) e_k``.

Units: ``D``, ``D̂`` and ``s_o`` in m/s², ``Θ̂`` in m/s³, ``e_o`` in m/s.

The update is written once, as ``observer_step`` in :mod:`elevator_analysis._kernels`
(scalar numba code over one run's record); :meth:`FASMO.step` and the simulator's compiled
loop both call it on the records this class keeps.
"""

from __future__ import annotations

import numpy as np

import elevator_analysis._kernels as K
from elevator_analysis.controllers._batch import batch_of, check_period
from elevator_analysis.controllers.gain_classes import ObserverGains
from elevator_analysis.controllers.information import (
    check_design_payload,
    check_level,
    nominal_model,
)
from elevator_analysis.model.params import ElevatorParams

__all__ = ["ObserverGains", "FASMO"]


class FASMO:
    """Fixed-time adaptive sliding-mode disturbance observer, batched over (B,).

    Its law is in the theory notes (docs: theory/laws, FASMO).

    Parameters
    ----------
    gains : ObserverGains, optional
        Observer gains (scalars or (B,) arrays); defaults to :class:`ObserverGains`.
    design : ElevatorParams, optional
        Nominal elevator of the model; never the true plant's values. Nominal by default.
    scheme : {"semi-implicit", "explicit"}
        Discretisation of the estimate update (module docstring). ``"explicit"`` is the plain
        Euler step, offered only for comparison: it is locally unstable where
        ``hF'(s) > 2`` and diverges where ``|1 − hF(s)/s| > 1``.
    auxiliary : bool
        Also propagate the auxiliary error ``e_o`` of Eq. (32) (diagnostics only; it never
        changes ``D̂``).
    information : {"paper", "nominal", "weighing"}
        Its nominal model (:mod:`~elevator_analysis.controllers.information`): ``a = H/J_n``
        [1/s] and ``b = R/J_n`` [m/s² per N·m], fed the applied torque minus ``T_g,n``; the
        controller's. ``"paper"`` (default): ``J_n = J``, ``T_g,n = 0``.
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level; default half the rated load.

    Attributes
    ----------
    d_hat : ndarray (B,)
        Current estimate ``D̂`` [m/s²].
    s : ndarray (B,)
        Sliding variable ``s_o = D̂_{k-1} − D^m_k`` of the last step [m/s²] (the estimation
        error before the update).
    d_meas : ndarray (B,)
        The measured disturbance ``D^m_k`` over the last interval [m/s²] (property).
    adaptive_gain : ndarray (B,)
        ``Θ̂`` [m/s³].
    error : ndarray (B,) or None
        ``e_o`` [m/s] when ``auxiliary``.

    Examples
    --------
    A constant disturbance of 2 m/s² on the nominal plant (held torque 100 N·m, h = 1 ms):

    >>> import numpy as np
    >>> p = ElevatorParams()
    >>> obs = FASMO(design=p)
    >>> obs.reset(1, 1e-3, v0=np.zeros(1))
    >>> a, b, h = p.viscous_friction / p.sheave_inertia, p.control_gain, 1e-3
    >>> v = np.zeros(1)
    >>> for _ in range(200):
    ...     v = np.exp(-a * h) * v + (1 - np.exp(-a * h)) / a * (b * 100.0 + 2.0)
    ...     d_hat = obs.step(v, np.full(1, 100.0))
    >>> round(float(d_hat[0]), 9)
    2.0
    """

    def __init__(self, gains: ObserverGains | None = None, design: ElevatorParams | None = None,
                 *, scheme: str = "semi-implicit", auxiliary: bool = False,
                 information: str = "paper", design_payload: float | None = None):
        if gains is None:
            gains = ObserverGains()
        if not isinstance(gains, ObserverGains):
            raise ValueError(f"gains must be ObserverGains, got {type(gains).__name__}")
        if scheme not in ("semi-implicit", "explicit"):
            raise ValueError(f"scheme must be 'semi-implicit' or 'explicit', got {scheme!r}")
        self.gains = gains
        self.design = design if design is not None else ElevatorParams()
        self.information = check_level(information)
        self.design_payload = check_design_payload(self.design, design_payload)
        self.scheme = scheme
        self.auxiliary = bool(auxiliary)
        self.batch_size = 0
        self.h = float("nan")

    # ------------------------------------------------------------------ the records
    def prepare(self, cases, h: float) -> np.recarray:
        """The per-run records (:data:`._kernels.OBSERVER_DTYPE`) of this observer for a
        batch, at brake release; the observer is not changed.

        The first sample only records its measurement (there is no previous interval). A
        run whose case's drive has ``observer_pre_torque`` starts from the disturbance the
        weighed load's pre-torque balances on its nominal model, ``D̂_0 = −b (T_pre − T_g,n)``.

        Parameters
        ----------
        cases : sequence of Case, or int
            One case per run, or a number of runs of no particular case.
        h : float
            Sample period [s], > 0.

        Returns
        -------
        numpy.recarray
            (B,) fresh records.

        Examples
        --------
        >>> FASMO().prepare(3, 1e-3).shape
        (3,)
        """
        B, cases = batch_of(cases)
        h = check_period(h)
        model = nominal_model(self.design, self.information, self.design_payload, cases, B)
        rec = self._records(B, h, None, model)
        if cases is not None:
            for r, case in enumerate(cases):
                d = case.drive
                if d.observer_pre_torque:
                    rec.d_hat[r] = -model.b[r] * (d.weighed_torque(case.params)
                                                  - model.gravity[r])
        return rec

    def _records(self, B: int, h: float, v0, model=None) -> np.recarray:
        self.gains.check_batch(B)
        if model is None:
            model = nominal_model(self.design, self.information, self.design_payload, None, B)
        rec = K.records(K.OBSERVER_DTYPE, B)
        K.observer_setup(rec, self.gains, h, model.a, model.b,
                         explicit=self.scheme == "explicit", auxiliary=self.auxiliary, v0=v0)
        return rec

    # ------------------------------------------------------------------ by hand
    def reset(self, batch_size: int, h: float, v0=None, *, cases=None) -> None:
        """Start a new batch of ``batch_size`` runs sampled every ``h`` [s] for :meth:`step`.

        Parameters
        ----------
        batch_size : int
            Number of independent runs ``B`` (≥ 1).
        h : float
            Sample period [s], > 0.
        v0 : array_like (B,) or float, optional
            Rim speed [m/s] at the sample before the first :meth:`step`. If ``None`` the
            first step only records its measurement and returns ``D̂ = 0`` (there is no
            previous interval yet).
        cases : sequence of Case, optional
            The runs' cases (their drives may preset the estimate, as :meth:`prepare`
            says); only without ``v0``.
        """
        B = int(batch_size)
        if B < 1 or B != batch_size:
            raise ValueError(f"batch_size must be a whole number >= 1, got {batch_size!r}")
        h = check_period(h)
        if cases is not None:
            if v0 is not None or len(cases) != B:
                raise ValueError("cases (batch_size of them) preset an observer that starts "
                                 "without v0")
            self._rec = self.prepare(cases, h)
        else:
            self._rec = self._records(B, h, v0)
        self._gravity = nominal_model(self.design, self.information, self.design_payload,
                                      cases, B).gravity
        self.batch_size, self.h = B, h

    @property
    def records(self) -> np.recarray:
        """The per-run records (:data:`._kernels.OBSERVER_DTYPE`) that
        :func:`._kernels.observer_step` updates (after :meth:`reset`)."""
        return self._rec

    @property
    def d_hat(self) -> np.ndarray:
        """Current estimate ``D̂`` [m/s²], shape (B,) (a copy: the state is updated in place,
        so a kept value must not change at the next step). Assigning sets the estimate."""
        return np.array(self._rec.d_hat)

    @d_hat.setter
    def d_hat(self, value) -> None:
        self._rec.d_hat = value

    @property
    def s(self) -> np.ndarray:
        """``s_o = D̂_{k-1} − D^m_k`` of the last step [m/s²] (a copy, like :attr:`d_hat`)."""
        return np.array(self._rec.s)

    @property
    def error(self) -> np.ndarray | None:
        """Auxiliary error ``e_o`` [m/s] when ``auxiliary``, else None."""
        return np.array(self._rec.error) if self.auxiliary else None

    @property
    def adaptive_gain(self) -> np.ndarray:
        """Adaptive switching gain ``Θ̂`` [m/s³], shape (B,)."""
        return (self._rec.theta_h - K.THETA_FLOOR) / self.h

    # ------------------------------------------------------------------ one sample
    def step(self, v_meas, u_prev) -> np.ndarray:
        """Update with the newest measured rim speed and the torque held since the last sample.

        Parameters
        ----------
        v_meas : ndarray (B,)
            Measured rim speed ``v_k`` [m/s].
        u_prev : ndarray (B,)
            Torque ``u_{k-1}`` [N·m] applied (after saturation) over ``[t_{k-1}, t_k]``; the
            observer takes ``u_{k-1} − T_g,n`` of its nominal model.

        Returns
        -------
        ndarray (B,)
            The estimate ``D̂_k`` [m/s²] (a new array at every step).
        """
        B = self.batch_size
        v = np.broadcast_to(np.asarray(v_meas, dtype=float), (B,))
        u = np.broadcast_to(np.asarray(u_prev, dtype=float), (B,))
        out = np.empty(B)
        K.observer_batch(self._rec, np.ascontiguousarray(v),
                         np.ascontiguousarray(u - self._gravity), out)
        return out

    @property
    def d_meas(self) -> np.ndarray:
        """Measured disturbance ``D^m_k = D̂_{k-1} − s_k`` over the last interval [m/s²]."""
        o = self._rec
        return o.d_hat - o.corr - o.s

    def __repr__(self) -> str:
        return (f"FASMO(scheme={self.scheme!r}, information={self.information!r}, "
                f"batch_size={self.batch_size}, h={self.h:g})")
