"""Stability margins of the speed loop, by python-control, over the elevators a drive meets.

:func:`loop_margins` breaks the sampled speed loop at the torque command and computes, for
every payload and car position of a grid, the gain margin, the phase margin and the
modulus margin (the least distance of the Nyquist curve from −1) of the loop transfer
``L(z)`` with :func:`control.stability_margins`; the result keeps the worst of each and where
it occurs (docs: theory/laws, stability margins).

What the loop contains, in the toolkit's own numbers:

* **the plant**: the coupled model (:func:`~elevator_analysis.model.plant.coupled_model`:
  sheave, both ropes with their stiffness at the car position, car and counterweight with
  the lumped rope masses, viscous friction) from the motor torque to the rim speed,
  discretised exactly for a torque held over each sample (zero-order hold at ``h``). The
  gravity and Coulomb torques are load inputs, outside the loop;
* **the drive** (:class:`~elevator_analysis.simulation.drive.Drive`): the computation delay
  ``z^−d``; the current-loop lag as the simulator applies it (its exact discretisation and
  its mean over the sample); the encoder's speed estimate ``R (θ_k − θ_{k−1})/h`` and its
  optional low-pass, without the count quantisation;
* **the controller**: the linear part of the law with the coefficients its
  ``prepare`` gives the simulator (its information level's nominal model ``J_n/R``,
  ``H/J_n``): the PI ``(J_n/R)(k_p + k_i h z/(z − 1))``; PISMC inside its boundary layer
  ``|s| < φ``, where ``K s/max(|s|, φ) = (K/φ) s``, with the friction compensation
  ``H/J_n · v`` (the integral is the kernel's ``I_k = I_{k−1} + h e_k``).

Left out: the torque limit and the anti-windup (a margin is a small-signal property), the
encoder quantisation and the measurement noise. A law that is not linear at ``e = 0`` has no
loop transfer: FOSMC (fractional powers ``|s|^γ``), PISMC with ``φ = 0`` (a sign function) and
every law with the FASMO observer (its fractional-power injection). For those the result
says so (``applicable`` False, ``reason``) and its margins are NaN.

Examples
--------
>>> m = loop_margins("pi", payloads=[800.0], positions=[0.0])
>>> m.applicable, m.gain_margin > 1.0, 0.0 < m.modulus_margin < 1.0
(True, True, True)
>>> loop_margins("fosmc").reason.startswith("FOSMC is not linear at e = 0")
True
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from elevator_analysis._tabular import Tabular
from elevator_analysis.controllers.factory import controller as make_controller
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_model
from elevator_analysis.simulation.cases import MAX_SAMPLE_PERIOD, Case
from elevator_analysis.simulation.drive import Drive

__all__ = ["LoopMargins", "loop_margins", "loop_transfer", "LINEAR_PHI_FLOOR", "GRID_POINTS"]

LINEAR_PHI_FLOOR = 1e-12
"""Smallest boundary layer φ [m/s] at which PISMC counts as linear inside its layer; below,
its switching term is a sign function at the sampled loop's resolution."""

_INCLUDED = (
    "coupled plant (ropes at the car position, car, counterweight, lumped rope masses, "
    "viscous friction) from motor torque to rim speed, ZOH at h",
    "drive: computation delay, current-loop lag (exact, its mean over the sample), encoder "
    "count-difference speed estimate and low-pass (quantisation left out)",
    "controller: the law's linear part with its information level's nominal model",
    "left out: torque limit, anti-windup, quantisation, noise",
)


def _statement(name: str, ctrl) -> str | None:
    """Why the law of ``ctrl`` has no loop transfer at e = 0, or None if it has one."""
    from elevator_analysis.controllers.speed import FOSMC, PI, PISMC

    if getattr(ctrl, "observer", None) is not None:
        return (f"{name} is not linear at e = 0: the FASMO observer's injection has "
                "fractional powers of its error, so the loop has no transfer function and "
                "no margins")
    if isinstance(ctrl, FOSMC):
        return ("FOSMC is not linear at e = 0: its reaching law has fractional powers "
                "|s|^γ and its sliding variable fractional operators of the error, so the "
                "loop has no transfer function and no margins")
    if isinstance(ctrl, PISMC):
        phi = float(np.min(np.atleast_1d(ctrl.gains.boundary_layer)))
        if not phi > LINEAR_PHI_FLOOR:
            return ("PISMC with boundary layer φ = 0 is not linear at e = 0: its switching "
                    "term K sign(s) is a relay, so the loop has no transfer function and no "
                    "margins (give φ > 0: inside the layer the law is linear)")
        return None
    if isinstance(ctrl, PI):
        return None
    return (f"{name!r} is not a law whose linear part the toolkit knows (the PI, and PISMC "
            "with φ > 0)")


def _controller_tf(rec, h: float):
    """The law's loop transfer from the measured speed to the torque, ``u = −K(z) y``."""
    import control

    c = rec.ctrl[0]
    # I_k = I_{k-1} + h e_k: h z/(z − 1)
    integ = control.tf([h, 0.0], [1.0, -1.0], dt=h)
    if int(c["kind"]) == 2:                           # the PI
        kp, ki = float(c["pi"]["k_p"]), float(c["pi"]["k_i"])
        return float(c["inv_b"]) * (kp + ki * integ)
    p = c["pismc"]
    g = float(p["switching"]) / float(p["phi"]) + float(p["lam"])
    kp, ki = float(p["k_p"]), float(p["k_i"])
    # acc = a v + (k_i/k_p) e + g (k_p e + k_i I); e = r − y: the y-to-u gain
    return float(c["inv_b"]) * ((float(p["k_i_over_k_p"]) + g * kp) + g * ki * integ
                                - float(c["a"]))


def _drive_tf(drive: Drive, h: float):
    """Command to applied torque: the delay and the current-loop lag as the simulator has
    them (the lag's mean over the sample, ``ū = m y + (1 − m) u``)."""
    import control

    out = control.tf([1.0], [1.0], dt=h)
    if drive.delay_samples:
        out = out * control.tf([1.0], [1.0] + [0.0] * drive.delay_samples, dt=h)
    if drive.torque_time_constant > 0.0:
        a = drive.lag_factor(h)
        m = drive.torque_time_constant * (1.0 - a) / h
        # m (1 − a)/(z − a) + (1 − m) = ((1 − m) z + m − a)/(z − a)
        out = out * control.tf([1.0 - m, m - a], [1.0, -a], dt=h)
    return out


def _reduced(params: ElevatorParams, position: float):
    """The coupled model from the motor torque, without its rigid position mode.

    The ropes act on position differences only, so the common shift of car, counterweight
    and rim is a pole at 0 that no speed sees. In the coordinates ``[Rθ − x_cwt, v_cwt,
    Rθ − x_car, v_car, ω, Rθ]`` its column is zero; dropping ``Rθ`` leaves the rest exactly
    (the encoder's count difference is rebuilt from ``ṗ = R ω`` in :func:`_plant_ss`).
    Returns ``A (5, 5)``, ``B (5, 1)``, the rim-speed row ``C (1, 5)`` and ``R ω``'s row.
    """
    sys = coupled_model(params, position)
    lab = list(sys.state_labels)
    R = params.sheave_radius
    T = np.zeros((6, 6))
    i_th, i_xw, i_xc = lab.index("theta"), lab.index("x_cwt"), lab.index("x_car")
    T[0, i_th], T[0, i_xw] = R, -1.0
    T[1, lab.index("v_cwt")] = 1.0
    T[2, i_th], T[2, i_xc] = R, -1.0
    T[3, lab.index("v_car")] = 1.0
    T[4, lab.index("omega")] = 1.0
    T[5, i_th] = R
    Ti = np.linalg.inv(T)
    A = T @ np.asarray(sys.A) @ Ti
    B = T @ np.asarray(sys.B)[:, :1]
    C = np.asarray(sys.C)[:1] @ Ti
    # Rθ enters nothing: its column of A and of the rim speed are zero up to rounding
    assert np.allclose(A[:, 5], 0.0, atol=1e-9 * np.abs(A).max()), A[:, 5]
    rw = np.zeros((1, 5))
    rw[0, 4] = R
    return A[:5, :5], B[:5], C[:, :5], rw


def _plant_ss(params: ElevatorParams, position: float, drive: Drive, h: float):
    """Motor torque to the measured speed, discrete: the reduced coupled plant ZOH at
    ``h``, then the encoder's speed estimate (the rim speed itself with the ideal one)."""
    import control
    from scipy.linalg import expm

    A, B, C, rw = _reduced(params, position)
    n = A.shape[0]
    if not drive.encoder_counts_per_rev:
        return control.c2d(control.ss(A, B, C, 0.0), h, "zoh")
    # the augmented ZOH: x_{k+1} = Φ x + Γ u, Δp = (Rθ)_{k+1} − (Rθ)_k = Φ_p x + Γ_p u;
    # v_m,k = Δp_k / h is a state w_k = (Φ_p x_{k−1} + Γ_p u_{k−1})/h
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n + 1:] = A, B
    M[n, :n] = rw[0]
    E = expm(M * h)
    Phi, Gam = E[:n, :n], E[:n, n + 1:]
    Phi_p, Gam_p = E[n, :n], E[n, n + 1:]
    Ad = np.zeros((n + 1, n + 1))
    Ad[:n, :n], Ad[n, :n] = Phi, Phi_p / h
    Bd = np.vstack([Gam, Gam_p[None, :] / h])
    Cd = np.zeros((1, n + 1))
    Cd[0, n] = 1.0
    est = control.ss(Ad, Bd, Cd, 0.0, dt=h)
    if drive.speed_estimator == "filtered":
        af = math.exp(-h / drive.speed_filter_time_constant)
        est = control.series(est, control.ss(control.tf([1.0 - af, 0.0], [1.0, -af], dt=h)))
    return est


def loop_transfer(name: str, gains=None, *, params: ElevatorParams | None = None,
                  information: str = "paper", payload: float = 0.0, position: float = 0.0,
                  h: float = 1e-3, drive: Drive | None = None, design_payload=None):
    """The loop transfer ``L(z)`` of one elevator (payload, car position), broken at the
    torque command (module docstring for what it contains).

    Parameters
    ----------
    name : {"pi", "pismc"}
        The controller (PISMC with boundary layer φ > 0).
    gains : mapping or gains object, optional
        Its gains (the designed defaults for the missing ones).
    params : ElevatorParams, optional
        The elevator (nominal by default); ``payload`` replaces its payload.
    information : {"paper", "nominal", "weighing"}
        The controller's information level.
    payload : float
        Payload [kg], in [0, 1.25 × rated load].
    position : float
        Car position above the bottom landing [m], in [0, travel].
    h : float
        Sample period [s], in (0, 0.01].
    drive : Drive, optional
        The drive as built (default the ideal drive).
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level.

    Returns
    -------
    control.TransferFunction
        ``L(z)``, discrete with ``dt = h``; the closed loop is ``L/(1 + L)``.

    Raises
    ------
    ValueError
        A law not linear at ``e = 0`` (the message says why), or a bad value.

    Examples
    --------
    >>> L = loop_transfer("pi", payload=800.0)
    >>> L.dt, L.ninputs
    (0.001, 1)
    """
    params = params or ElevatorParams()
    drive = Drive() if drive is None else drive
    if not isinstance(drive, Drive):
        raise ValueError(f"drive must be a Drive, got {drive!r:.60}")
    ctrl = _make(name, gains, information, design_payload)
    why = _statement(name, ctrl)
    if why:
        raise ValueError(why)
    return _loop(ctrl, params, float(payload), float(position), h, drive)


def _make(name, gains, information, design_payload):
    kw: dict[str, Any] = {"information": information, "design_payload": design_payload}
    if isinstance(gains, Mapping):
        return make_controller(name, **kw, **dict(gains))
    return make_controller(name, gains=gains, **kw)


def _loop(ctrl, params, payload, position, h, drive):
    from elevator_analysis.errors import check_range

    check_range("h", h, "s", 0.0, MAX_SAMPLE_PERIOD)
    p = params.with_payload(payload)
    check_range("position", position, "m", 0.0, p.travel, low_inclusive=True)
    case = Case(name="margins", payload=payload, h=h, duration=2 * h, params=p, drive=drive)
    rec = ctrl.prepare([case], h)
    import control

    ctl = control.ss(_controller_tf(rec, h) * _drive_tf(drive, h))
    return control.series(ctl, _plant_ss(p, position, drive, h))


GRID_POINTS = 20_000
"""Frequencies of the dense grid of :func:`_margins` (log-spaced from 1e-3 rad/s to the
Nyquist frequency π/h, which is included): about 0.08 % apart, against a rope mode's
resonance width ``2ζω`` of about 1 % of its frequency; every crossing and the modulus
minimum are then refined on the exact response."""


def _response(L, w):
    """``L(e^{jωh}) = C (zI − A)^{-1} B + D`` at the frequencies ``w`` [rad/s], one batched
    linear solve (python-control evaluates one frequency at a time; a modal form would
    fail on the delay's repeated pole at 0)."""
    A, B = np.asarray(L.A), np.asarray(L.B)
    C, D = np.asarray(L.C), np.asarray(L.D)
    z = np.exp(1j * np.asarray(w, dtype=float) * L.dt)
    M = z[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    x = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (z.size, *B.shape)))
    return D[0, 0] + (C[0] @ x[..., 0].T)


def _bisect(f, lo: float, hi: float, n: int = 60) -> float:
    """A root of ``f`` in ``[lo, hi]`` (``f(lo)``, ``f(hi)`` of opposite signs)."""
    flo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _margins(L) -> dict[str, float]:
    """The margins of ``L`` from its frequency response (docs: theory/laws, stability margins), and
    whether the closed loop ``L/(1 + L)`` is stable (its eigenvalues inside the unit
    circle, python-control's ``feedback``).

    * gain margin: over the phase crossovers (``Im L = 0``, ``Re L < 0``, the Nyquist
      frequency included), the factor ``1/|L|`` nearest to 1 (the gain change nearest to
      instability, up or down);
    * phase margin: over the gain crossovers (``|L| = 1``), the least ``180° − |arg L|``;
    * modulus margin: ``min |1 + L|`` over all frequencies.

    (python-control's ``stability_margins`` is not used for the numbers: its polynomial
    route loses digits on a ninth-order sampled loop with poles near 1, and its FRD route
    misses the modulus minimum there; the tests compare both on loops where they agree.)
    """
    import control

    h = L.dt
    wn = math.pi / h
    w = np.unique(np.r_[np.geomspace(1e-3, wn, GRID_POINTS), wn])
    Lw = _response(L, w)

    def at(x):
        return _response(L, [x])[0]

    gms, wpcs = [], []
    im = Lw.imag
    for i in np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0):
        x = _bisect(lambda v: at(v).imag, w[i], w[i + 1])
        if at(x).real < 0:
            gms.append(1.0 / abs(at(x)))
            wpcs.append(x)
    if Lw[-1].real < 0:                               # L(−1) is real: a phase crossover
        gms.append(1.0 / abs(Lw[-1]))
        wpcs.append(wn)
    mag = np.abs(Lw) - 1.0
    pms, wgcs = [], []
    for i in np.flatnonzero(np.sign(mag[:-1]) * np.sign(mag[1:]) < 0):
        x = _bisect(lambda v: abs(at(v)) - 1.0, w[i], w[i + 1])
        pms.append(180.0 - abs(math.degrees(np.angle(at(x)))))
        wgcs.append(x)
    d = np.abs(1.0 + Lw)
    k = int(np.argmin(d))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0                  # golden section on [lo, hi]
    for _ in range(60):
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        if abs(1.0 + at(a)) < abs(1.0 + at(b)):
            hi = b
        else:
            lo = a
    wms = 0.5 * (lo + hi)
    dm = abs(1.0 + at(wms))
    sm = min(dm, float(d[k]))
    wms = wms if dm <= d[k] else w[k]
    if gms:
        j = int(np.argmin([abs(math.log(v)) if v > 0 else math.inf for v in gms]))
        gm, wpc = gms[j], wpcs[j]
    else:
        gm, wpc = math.inf, math.nan
    if pms:
        j = int(np.argmin(pms))
        pm, wgc = pms[j], wgcs[j]
    else:
        pm, wgc = math.inf, math.nan
    poles = np.linalg.eigvals(np.asarray(control.feedback(L, 1).A))
    two_pi = 2.0 * math.pi
    return {"gain_margin": float(gm), "phase_margin": float(pm), "modulus_margin": float(sm),
            "phase_crossover": float(wpc) / two_pi, "gain_crossover": float(wgc) / two_pi,
            "modulus_frequency": float(wms) / two_pi,
            "stable": bool(np.all(np.abs(poles) < 1.0))}


_COLUMNS = {
    "payload": "kg", "position": "m", "gain_margin": "-", "phase_margin": "deg",
    "modulus_margin": "-", "phase_crossover": "Hz", "gain_crossover": "Hz",
    "modulus_frequency": "Hz", "stable": "-",
}


@dataclass(frozen=True, eq=False)
class LoopMargins(Tabular):
    """The margins of one controller's speed loop over a grid of elevators
    (:func:`loop_margins`).

    One row of :meth:`to_pandas` per (payload, car position): ``gain_margin`` [-] (a factor;
    inf without a phase crossover), ``phase_margin`` [deg], ``modulus_margin`` [-]
    (``min |1 + L|``), the frequencies [Hz] where they occur and whether the closed loop is
    ``stable``. The properties give the worst of each over the grid; :attr:`worst` says
    where.

    Attributes
    ----------
    name : str
        The controller.
    information : str
        Its information level.
    applicable : bool
        Whether the law is linear at ``e = 0`` (else ``reason`` says why, and every margin
        is NaN).
    reason : str
        Why not (empty when applicable).
    rows : list of dict
        The grid's margins (empty when not applicable).
    settings : dict
        ``h`` [s], the drive, the grid, the gains, and what the loop includes.

    Examples
    --------
    >>> m = loop_margins("pi", payloads=[0.0], positions=[0.0, 60.0])
    >>> list(m.to_pandas()["position"]), m.stable
    ([0.0, 60.0], True)
    """

    name: str
    information: str
    applicable: bool
    reason: str = ""
    rows: list = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    def _worst(self, key: str) -> dict | None:
        vals = [r for r in self.rows if not math.isnan(r[key])]
        return min(vals, key=lambda r: r[key]) if vals else None

    def _value(self, key: str) -> float:
        w = self._worst(key)
        return math.nan if w is None else w[key]

    @property
    def gain_margin(self) -> float:
        """The smallest gain margin over the grid [-] (NaN when not applicable)."""
        return self._value("gain_margin")

    @property
    def phase_margin(self) -> float:
        """The smallest phase margin over the grid [deg]."""
        return self._value("phase_margin")

    @property
    def modulus_margin(self) -> float:
        """The smallest modulus margin ``min |1 + L|`` over the grid [-]."""
        return self._value("modulus_margin")

    @property
    def stable(self) -> bool:
        """Whether the closed loop is stable at every point of the grid."""
        return self.applicable and all(r["stable"] for r in self.rows)

    @property
    def worst(self) -> dict[str, dict]:
        """``{margin: {"value", "payload", "position", "frequency"}}`` of the worst of each.

        Examples
        --------
        >>> m = loop_margins("pi", payloads=[0.0, 1600.0], positions=[0.0])
        >>> sorted(m.worst["modulus_margin"])
        ['frequency', 'payload', 'position', 'value']
        """
        freq = {"gain_margin": "phase_crossover", "phase_margin": "gain_crossover",
                "modulus_margin": "modulus_frequency"}
        out = {}
        for key, f in freq.items():
            w = self._worst(key)
            if w is not None:
                out[key] = {"value": w[key], "payload": w["payload"],
                            "position": w["position"], "frequency": w[f]}
        return out

    def to_dict(self) -> dict:
        """The worst margins and where they occur, JSON-ready (what a fronts file stores).

        Returns
        -------
        dict
            ``applicable``, ``reason``, ``gain_margin`` [-], ``phase_margin`` [deg],
            ``modulus_margin`` [-], ``stable``, ``worst`` (:attr:`worst`) and the grid's
            ``settings`` (``h``, ``drive``, ``payloads``, ``positions``; the gains are the
            caller's).
        """
        s = self.settings
        return {"controller": self.name, "information": self.information,
                "applicable": self.applicable, "reason": self.reason,
                "gain_margin": self.gain_margin, "phase_margin": self.phase_margin,
                "modulus_margin": self.modulus_margin, "stable": self.stable,
                "worst": self.worst,
                "settings": {k: s[k] for k in ("h", "drive", "payloads", "positions")}}

    def __repr__(self) -> str:
        if not self.applicable:
            return f"LoopMargins({self.name!r}, {self.information}: {self.reason})"
        w = self.worst

        def where(k):
            return (f" at {w[k]['payload']:g} kg, {w[k]['position']:g} m, "
                    f"{w[k]['frequency']:.3g} Hz") if k in w else ""

        gm = self.gain_margin
        gm_db = 20.0 * math.log10(gm) if gm > 0 and math.isfinite(gm) else math.inf
        return (f"LoopMargins({self.name!r}, {self.information}, {len(self.rows)} elevators: "
                f"GM {gm:.3g} ({gm_db:.3g} dB){where('gain_margin')}; "
                f"PM {self.phase_margin:.3g}°{where('phase_margin')}; "
                f"MM {self.modulus_margin:.3g}{where('modulus_margin')}"
                + ("" if self.stable else "; closed loop UNSTABLE") + ")")

    def _table(self):
        cols = {k: ([r[k] for r in self.rows], u) for k, u in _COLUMNS.items()}
        return cols, {"settings": self.settings, "controller": self.name,
                      "information": self.information, "reason": self.reason}

    def plot(self, ax=None):
        """The Nyquist curves of the grid's loops near −1, with the worst modulus margin's
        circle.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into this axes (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure

        Examples
        --------
        >>> fig = loop_margins("pi", payloads=[800.0], positions=[0.0]).plot()
        >>> fig.axes[0].get_xlabel()
        'Re L'
        """
        from elevator_analysis.plots.bounds import plot_loop_margins

        return plot_loop_margins(self, ax=ax)

    def loops(self):
        """``[(row, L(z))]``: the loop transfer of each elevator of the grid (what the margins
        were computed from).

        Returns
        -------
        list of (dict, control.TransferFunction)
        """
        s = self.settings
        ctrl = _make(self.name, s["gains"], self.information, s.get("design_payload"))
        params = ElevatorParams(**s["params"])
        drive = Drive(**s["drive"])
        return [(r, _loop(ctrl, params, r["payload"], r["position"], s["h"], drive))
                for r in self.rows]


def loop_margins(name: str, gains=None, *, params: ElevatorParams | None = None,
                 information: str = "paper", payloads: Sequence[float] | None = None,
                 positions: Sequence[float] | None = None, h: float = 1e-3,
                 drive: Drive | None = None, design_payload: float | None = None
                 ) -> LoopMargins:
    """Gain, phase and modulus margins of a controller's speed loop, by python-control, over
    payload × car position (module docstring for what the loop contains).

    Parameters
    ----------
    name : str
        The controller: ``"pi"`` or ``"pismc"`` (φ > 0) have margins; any other law, or
        PISMC with φ = 0, gives a result that says why it has none.
    gains : mapping or gains object, optional
        The controller's gains (designed defaults for the missing ones), e.g. a front
        point's ``gains``.
    params : ElevatorParams, optional
        The elevator (nominal by default).
    information : {"paper", "nominal", "weighing"}
        The controller's information level.
    payloads : sequence of float, optional
        Payloads [kg] (default 0, half the rated load, the rated load).
    positions : sequence of float, optional
        Car positions [m] (default the bottom landing, 0, and the top, the travel).
    h : float
        Sample period [s], in (0, 0.01].
    drive : Drive, optional
        The drive as built (default the ideal drive, the paper's loop).
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level.

    Returns
    -------
    LoopMargins

    Raises
    ------
    ValueError
        An unknown controller or level, or a value out of range (named, with unit and
        range).

    Examples
    --------
    >>> m = loop_margins("pismc", {"boundary_layer": 0.02}, payloads=[0.0],
    ...                  positions=[0.0])
    >>> m.applicable, len(m.rows)
    (True, 1)
    >>> loop_margins("pismc", {"boundary_layer": 0.0}).applicable
    False
    """
    params = params or ElevatorParams()
    drive = Drive() if drive is None else drive
    if not isinstance(drive, Drive):
        raise ValueError(f"drive must be a Drive, got {drive!r:.60}")
    payloads = ([0.0, 0.5 * params.rated_load, params.rated_load] if payloads is None
                else [float(p) for p in payloads])
    positions = [0.0, params.travel] if positions is None else [float(x) for x in positions]
    if not payloads or not positions:
        raise ValueError("payloads and positions must each hold at least one value")
    ctrl = _make(name, gains, information, design_payload)
    g = ctrl.gains
    gain_values = {f.name: _plain(getattr(g, f.name)) for f in dataclasses.fields(g)}
    settings = {"h": float(h), "drive": drive.to_dict(), "payloads": payloads,
                "positions": positions, "gains": gain_values,
                "design_payload": design_payload, "params": params.to_dict(),
                "included": list(_INCLUDED)}
    why = _statement(name, ctrl)
    if why:
        return LoopMargins(name, information, False, why, [], settings)
    rows = []
    for p in payloads:
        for x in positions:
            rows.append({"payload": p, "position": x,
                         **_margins(_loop(ctrl, params, p, x, float(h), drive))})
    return LoopMargins(name, information, True, "", rows, settings)


def _plain(v):
    a = np.asarray(v)
    return a.item() if a.ndim == 0 else a.tolist()
