r"""The FOSMC + FASMO closed loop as one CasADi ODE (plant, observer, controller, filters).

Built once (:func:`symbolic_loop` is cached) with every physical quantity, gain and smoothing
width as a CasADi *parameter*, so the same functions serve the cross-check against the numpy
simulator, the Lyapunov checks and the worst-case search (:mod:`.checks`).

State (``n = 9 + n_kernel``)
    ``[x_cwt, v_cwt, x_car, v_car, theta, omega]`` — the coupled rope-elastic plant
    (docs: theory/model, The plant), with ``k_i = EA/L_i(x)`` following the car symbolically,
    Kelvin–Voigt ``c_i = τ_r k_i``,
    ``T_d = R(k1δ1 + c1δ̇1) + R(k2δ2 + c2δ̇2) + T_g + T_c tanh(θ̇/ω_s) + T_ext``;
    ``[eta, d_hat, theta_hat]`` — FASMO (Eq. 31–34) in continuous time;
    ``z_0 … z_{m-1}`` — the controller's fractional integral ``I^{α0} g(e)``.
Fractional operator
    ``I^{α0}`` has the kernel ``t^{α0−1}/Γ(α0) = (sin πα0/π) ∫ e^{(1−α0)x} e^{−e^x t} dx``.
    A trapezoid rule in ``x = ln λ`` (step ``kernel_step``, nodes ``λ_min … λ_max``) turns it
    into a sum of exponentials: ``I^{α0} g ≈ y = Σ_j w_j z_j``, ``ż_j = −λ_j z_j + g``. The
    kernel mass above ``λ_max`` is lumped into the stiffest node and the mass below
    ``λ_min`` into a pure integrator (``λ = 0``), so ``∫_0^t`` of the kernel is kept. The
    weights depend on ``α0`` symbolically. Because ``y`` is strictly proper,
    ``D^{1−α0} g = ẏ = Σ_j w_j (g − λ_j z_j)`` is exact for this ``y``: the symbolic loop
    satisfies ``ṡ = −k3|s|^{1/2}s − k4 sgn(s) + D̂ − D`` identically (no saturation), the
    identity the reaching-phase bound rests on. (Oustaloup filters of ``fractional`` would do
    as well; this realisation is used because its derivative is consistent by construction.)
    Accuracy against the convolution-quadrature ``fractional.integral``: see the tests.
Where the symbolic loop deviates from the sampled one (``simulate``)
    - the observer runs in continuous time with the true ``v̇_s`` (the sampled FASMO
      differentiates the measured speed and sub-steps / semi-implicitly integrates its
      high-power terms);
    - ``I^{α0}`` is the SOE filter above, fed with the continuous ``g(e(t))`` (the sampled
      law uses Grünwald–Letnikov sums of the samples ``g(e_k)``);
    - ``sgn(x)`` → ``tanh(x/ε_sign)`` and ``sig^a(x)`` → ``x (x² + ε_sig²)^{(a−1)/2}``
      wherever they sit inside the ODE or an IPOPT problem; the ZOH controller, evaluated
      only at samples, uses the exact ``sign`` unless told otherwise;
    - saturation is ``min(max(u, −T_max), T_max)``.

Examples
--------
>>> loop = symbolic_loop()
>>> loop.n_states
36
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from elevator_analysis.errors import deferred_interrupts
from elevator_analysis.model.params import GRAVITY, ElevatorParams

__all__ = [
    "LoopSettings",
    "SymbolicLoop",
    "symbolic_loop",
    "PLANT_PARAMETERS",
    "CONTROLLER_GAINS",
    "OBSERVER_GAINS",
    "PARAMETER_NAMES",
    "soe_kernel_nodes",
    "smooth_sign",
    "smooth_sig",
    "parameter_vector",
    "SymbolicRun",
    "simulate_symbolic",
    "OBSERVER_FIELDS",
    "CrossCheck",
    "cross_check",
]

PLANT_PARAMETERS = ("rope_axial_stiffness", "rope_retardation_time", "sheave_inertia",
                    "viscous_friction", "sheave_radius", "car_total_mass", "counterweight_mass",
                    "coulomb_friction", "friction_smoothing_speed", "external_torque",
                    "car_rope_length_start", "counterweight_rope_length_start")
"""Plant parameters of the symbolic loop (``ElevatorParams`` names; ``external_torque`` is a
constant ``T_ext`` [N·m])."""
DESIGN_PARAMETERS = ("design_inertia", "design_viscous_friction", "design_radius",
                     "torque_limit")
CONTROLLER_GAINS = ("k1", "k2", "k3", "k4", "alpha0", "alpha1", "alpha2", "rho")
OBSERVER_GAINS = ("beta1", "gamma1", "lin1", "phi1", "varphi1", "beta2", "gamma2", "lin2",
                  "phi2", "varphi2", "vartheta", "theta0")
"""FASMO gains (docs: theory/laws, FASMO): ``β1, γ1, α1`` (here ``lin1``) with exponents ``ϕ1 > 1``,
``0 < φ1 < 1`` for ``η``; ``β2, γ2, α2`` (``lin2``), ``ϕ2, φ2`` for ``D̂``; adaptation rate
``ϑ`` and ``Θ̂(0)``."""
OTHER = ("use_observer", "eps_sign", "eps_sig")
PARAMETER_NAMES = PLANT_PARAMETERS + DESIGN_PARAMETERS + CONTROLLER_GAINS + OBSERVER_GAINS + OTHER


def smooth_sign(x, eps):
    """``tanh(x/ε)``, the smooth ``sgn`` used inside ODEs and NLPs."""
    return ca.tanh(x / eps)


def smooth_sig(x, a, eps):
    """``x (x² + ε²)^{(a−1)/2}`` ≈ ``sig^a(x) = sgn(x)|x|^a`` (exact for ``ε = 0``, ``x ≠ 0``)."""
    return x * (x * x + eps * eps) ** ((a - 1.0) / 2.0)


@dataclass(frozen=True)
class LoopSettings:
    """Build settings of the symbolic loop (fixed at build time; everything else is a
    parameter).

    Attributes
    ----------
    lambda_min, lambda_max : float
        Range of the SOE decay rates [1/s] (the kernel is resolved for
        ``1/λ_max ≲ t ≲ 1/λ_min``).
    kernel_step : float
        Trapezoid step in ``ln λ`` (error of the rule ≈ ``exp(−π²/step)``).
    """

    lambda_min: float = 1e-4
    lambda_max: float = 1e5
    kernel_step: float = 0.8


def soe_kernel_nodes(settings: LoopSettings) -> np.ndarray:
    """Decay rates ``λ_j`` [1/s] of the SOE kernel (the first, 0, is the lumped integrator)."""
    x = np.arange(math.log(settings.lambda_min), math.log(settings.lambda_max) + 1e-12,
                  settings.kernel_step)
    return np.concatenate([[0.0], np.exp(x)])


def _soe_weights(alpha, lam: np.ndarray, step: float):
    """Symbolic SOE weights ``w_j(α)`` for the nodes ``lam`` (``lam[0] = 0`` lumps the tail
    below ``λ_1``; the last node also carries the mass above it)."""
    c = ca.sin(ca.pi * alpha) / ca.pi
    lam_pos = lam[1:]
    w = [c * step * lam_pos[j] ** (1.0 - alpha) for j in range(lam_pos.size)]
    # trapezoid end corrections: half weights at both ends ...
    w[0] = w[0] / 2
    w[-1] = w[-1] / 2
    # ... mass below λ_1 (∫_{-inf}^{x_1} e^{(1-α)x} dx) as a pure integrator (kernel const)
    w_int = c * lam_pos[0] ** (1.0 - alpha) / (1.0 - alpha)
    # ... mass above λ_last: ∫_0^inf of its kernel part = c λ^{-α}/α, given to the last node
    w[-1] = w[-1] + c * lam_pos[-1] ** (-alpha) / alpha * lam_pos[-1]
    return ca.vertcat(w_int, *w)


@dataclass
class SymbolicLoop:
    """The built loop: symbols, expressions and CasADi functions (see module docstring).

    Attributes
    ----------
    x, P, r, u : casadi.SX
        State, parameter vector (:data:`PARAMETER_NAMES`), reference ``[v_ref, a_ref]``
        [m/s, m/s²] and held torque [N·m].
    expr : dict
        Symbolic expressions: ``s``, ``d_hat``, ``u_unsat``, ``u``, ``D`` (true lumped
        disturbance, rim), ``s_obs`` (``D̂ − D``), ``xdot_zoh`` (held ``u``), ``xdot``
        (continuous law), ``e`` and others.
    functions : dict
        ``control(x, P, r) -> (u, u_unsat, s, d_hat)``, ``closed(x, P, r) -> xdot``, ...
    """

    settings: LoopSettings
    x: ca.SX
    P: ca.SX
    r: ca.SX
    u: ca.SX
    lam: np.ndarray
    expr: dict
    functions: dict = field(default_factory=dict)
    _integrators: dict = field(default_factory=dict)

    @property
    def n_states(self) -> int:
        return int(self.x.shape[0])

    @property
    def state_names(self) -> list[str]:
        return (["x_cwt", "v_cwt", "x_car", "v_car", "theta", "omega", "eta", "d_hat",
                 "theta_hat"] + [f"z{j}" for j in range(self.lam.size)])

    def param(self, name: str) -> ca.SX:
        """The parameter symbol called ``name``."""
        return self.P[PARAMETER_NAMES.index(name)]

    def step_function(self, h: float, *, abstol: float = 1e-10, reltol: float = 1e-8):
        """``step(x, P, r) -> (x_next, u)``: one ZOH sample period with CVODES (cached)."""
        key = (float(h), abstol, reltol)
        if key not in self._integrators:
            tau = ca.SX.sym("tau")
            # reference inside the step (only the filters see it): v_ref + a_ref τ
            rr = ca.vertcat(self.r[0] + self.r[1] * tau, self.r[1])
            ode = ca.substitute(self.expr["xdot_zoh"], self.r, rr)
            F = ca.integrator("loop_zoh", "cvodes",
                              {"x": self.x, "p": ca.vertcat(self.P, self.r, self.u), "t": tau,
                               "ode": ode}, 0.0, float(h),
                              {"abstol": abstol, "reltol": reltol, "max_num_steps": 20000})
            ctrl = self.functions["control"]
            xk, Pk, rk = (ca.MX.sym("x", self.n_states), ca.MX.sym("P", self.P.shape[0]),
                          ca.MX.sym("r", 2))
            uk = ctrl(xk, Pk, rk)[0]
            xn = F(x0=xk, p=ca.vertcat(Pk, rk, uk))["xf"]
            self._integrators[key] = ca.Function("loop_step", [xk, Pk, rk], [xn, uk],
                                                 ["x", "P", "r"], ["x_next", "u"])
        return self._integrators[key]

    def initial_state(self, params_vector: np.ndarray, v0: float = 0.0) -> np.ndarray:
        """Plant at rest (δ = 0) with rim speed ``v0`` [m/s], observer ``η = v0``, ``D̂ = 0``,
        ``Θ̂ = Θ̂(0)``, filters empty."""
        x0 = np.zeros(self.n_states)
        R = params_vector[PARAMETER_NAMES.index("sheave_radius")]
        x0[1] = x0[3] = v0
        x0[5] = v0 / R
        x0[6] = v0
        x0[8] = params_vector[PARAMETER_NAMES.index("theta0")]
        return x0


def _build(settings: LoopSettings) -> SymbolicLoop:
    lam = soe_kernel_nodes(settings)
    m = lam.size
    x = ca.SX.sym("x", 9 + m)
    P = ca.SX.sym("P", len(PARAMETER_NAMES))
    r = ca.SX.sym("r", 2)
    u_hold = ca.SX.sym("u")
    p = {name: P[i] for i, name in enumerate(PARAMETER_NAMES)}
    x_cwt, v_cwt, x_car, v_car, th, om, eta, d_hat, th_hat = (x[i] for i in range(9))
    z = x[9:]
    es, eg = p["eps_sign"], p["eps_sig"]

    # ---- plant (docs: theory/model, The plant)
    R, J, H = p["sheave_radius"], p["sheave_inertia"], p["viscous_friction"]
    L1 = p["counterweight_rope_length_start"] + x_cwt
    L2 = p["car_rope_length_start"] - x_car
    k1, k2 = p["rope_axial_stiffness"] / L1, p["rope_axial_stiffness"] / L2
    c1, c2 = p["rope_retardation_time"] * k1, p["rope_retardation_time"] * k2
    f1 = k1 * (R * th - x_cwt) + c1 * (R * om - v_cwt)
    f2 = k2 * (R * th - x_car) + c2 * (R * om - v_car)
    T_g = (p["car_total_mass"] - p["counterweight_mass"]) * GRAVITY * R
    T_f = p["coulomb_friction"] * ca.tanh(om / p["friction_smoothing_speed"])
    T_d = R * f1 + R * f2 + T_g + T_f + p["external_torque"]

    def plant_rhs(torque):
        om_dot = (-H * om + torque - T_d) / J
        return ca.vertcat(v_cwt, f1 / p["counterweight_mass"], v_car, f2 / p["car_total_mass"],
                          om, om_dot), om_dot

    # ---- nominal model of the laws
    #      (docs: theory/model, The controlled variable and the nominal model)
    Jn, Hn, Rn = p["design_inertia"], p["design_viscous_friction"], p["design_radius"]
    a_n, b_n = Hn / Jn, Rn / Jn
    v_s = R * om

    # ---- controller (docs: theory/laws)
    v_ref, a_ref = r[0], r[1]
    e = v_ref - v_s
    g_exact = p["k1"] * smooth_sig(e, p["alpha1"], eg) + p["k2"] * smooth_sig(e, p["alpha2"], eg)
    w = _soe_weights(p["alpha0"], lam, settings.kernel_step)
    y = ca.dot(w, z)
    ydot = ca.dot(w, g_exact - lam * z)
    s = e + p["rho"] * y
    reach = p["k3"] * ca.sqrt(s * s + eg * eg) ** 0.5 * s + p["k4"] * smooth_sign(s, es)
    d_used = p["use_observer"] * d_hat
    u_unsat = (a_ref + a_n * v_s + p["rho"] * ydot + reach - d_used) / b_n
    u_sat = ca.fmin(ca.fmax(u_unsat, -p["torque_limit"]), p["torque_limit"])

    # ---- observer (docs: theory/laws, FASMO), continuous time, fed the torque actually applied
    def observer_rhs(torque, v_dot):
        e_o = eta - v_s
        corr = (p["beta1"] * smooth_sig(e_o, p["phi1"], eg)
                + p["gamma1"] * smooth_sig(e_o, p["varphi1"], eg) + p["lin1"] * e_o)
        eta_dot = -a_n * v_s + b_n * torque - corr + d_hat
        s_o = eta_dot - v_dot + corr                     # = D̂ − D
        dh_dot = -(p["beta2"] * smooth_sig(s_o, p["phi2"], eg)
                   + p["gamma2"] * smooth_sig(s_o, p["varphi2"], eg) + p["lin2"] * s_o
                   + th_hat * smooth_sign(s_o, es))
        th_dot = p["vartheta"] * ca.sqrt(s_o * s_o + eg * eg)
        return ca.vertcat(eta_dot, dh_dot, th_dot), s_o

    def loop_rhs(torque):
        xp, om_dot = plant_rhs(torque)
        v_dot = R * om_dot
        xo, s_o = observer_rhs(torque, v_dot)
        zdot = g_exact - lam * z
        D_true = v_dot - (-a_n * v_s + b_n * torque)
        return ca.vertcat(xp, xo, zdot), s_o, D_true, v_dot

    xdot_zoh, s_o_zoh, D_zoh, _ = loop_rhs(u_hold)
    xdot_cl, s_o_cl, D_cl, vdot_cl = loop_rhs(u_sat)
    expr = dict(e=e, g=g_exact, y=y, ydot=ydot, s=s, d_hat=d_hat, theta_hat=th_hat,
                u_unsat=u_unsat, u=u_sat, xdot_zoh=xdot_zoh, xdot=xdot_cl, D=D_cl,
                s_obs=s_o_cl, D_zoh=D_zoh, v_sheave=v_s, v_dot=vdot_cl, rope_forces=(f1, f2))
    loop = SymbolicLoop(settings, x, P, r, u_hold, lam, expr)
    loop.functions["control"] = ca.Function("control", [x, P, r], [u_sat, u_unsat, s, d_hat],
                                            ["x", "P", "r"], ["u", "u_unsat", "s", "d_hat"])
    loop.functions["closed"] = ca.Function("closed", [x, P, r], [xdot_cl], ["x", "P", "r"],
                                           ["xdot"])
    loop.functions["disturbance"] = ca.Function("disturbance", [x, P, u_hold], [D_zoh],
                                                ["x", "P", "u"], ["D"])
    loop.functions["fractional"] = ca.Function("fractional", [x, P, r], [y, ydot],
                                               ["x", "P", "r"], ["y", "ydot"])
    return loop


@functools.lru_cache(maxsize=4)
def symbolic_loop(settings: LoopSettings | None = None) -> SymbolicLoop:
    """The symbolic closed loop, built once per :class:`LoopSettings` (cached).

    Examples
    --------
    >>> symbolic_loop() is symbolic_loop()
    True
    """
    return _build(settings or LoopSettings())


# ----------------------------------------------------------------------------- numbers
#: FASMO field names of :class:`elevator_analysis.controllers.observer.ObserverGains` for each
#: symbol.
OBSERVER_FIELDS = {"beta1": "error_high_gain", "gamma1": "error_low_gain",
                   "lin1": "error_linear_gain", "phi1": "error_high_exponent",
                   "varphi1": "error_low_exponent", "beta2": "estimate_high_gain",
                   "gamma2": "estimate_low_gain", "lin2": "estimate_linear_gain",
                   "phi2": "estimate_high_exponent", "varphi2": "estimate_low_exponent",
                   "vartheta": "adaptation_rate", "theta0": "adaptive_gain_initial"}


def _mapping(obj) -> dict:
    if obj is None:
        return {}
    if isinstance(obj, dict):
        return dict(obj)
    return dict(obj.to_dict())


def parameter_vector(params: ElevatorParams, controller_gains, observer_gains=None, *,
                     design: ElevatorParams | None = None, use_observer: bool = True,
                     external_torque: float = 0.0, eps_sign: float = 1e-3,
                     eps_sig: float = 1e-9) -> np.ndarray:
    """Numeric parameter vector ``P`` (order :data:`PARAMETER_NAMES`).

    Parameters
    ----------
    params : ElevatorParams
        The true plant.
    controller_gains : FOSMCGains or mapping
        :class:`~elevator_analysis.controllers.speed.FOSMCGains` or a mapping with its field names
        or the symbols ``k1, k2, k3, k4, alpha0, alpha1, alpha2, rho`` (scalars).
    observer_gains : ObserverGains or mapping, optional
        Field names of :class:`~elevator_analysis.controllers.observer.ObserverGains` (or the
        symbols of
        :data:`OBSERVER_GAINS`); defaults to ``ObserverGains()``.
    design : ElevatorParams, optional
        Nominal model of the laws (``J, H, R, torque_limit``); ``params`` by default.
    use_observer : bool
        Feed ``D̂`` to the controller (``"fosmc-obs"``) or not (``"fosmc"``).
    external_torque : float
        Constant ``T_ext`` [N·m].
    eps_sign, eps_sig : float
        Smoothing widths of ``sgn`` and ``sig^a`` (units of their arguments).

    Returns
    -------
    ndarray
    """
    from elevator_analysis.controllers.observer import ObserverGains
    from elevator_analysis.verification.bounds import CONTROLLER_GAIN_FIELDS

    design = design or params
    cg = _mapping(controller_gains)
    for sym, fld in CONTROLLER_GAIN_FIELDS.items():
        if sym not in cg and fld in cg:
            cg[sym] = cg[fld]
    og = _mapping(observer_gains if observer_gains is not None else ObserverGains())
    values = {name: float(getattr(params, name)) for name in PLANT_PARAMETERS
              if name not in ("car_total_mass", "external_torque")}
    values.update(car_total_mass=params.car_total_mass, external_torque=float(external_torque),
                  design_inertia=design.sheave_inertia,
                  design_viscous_friction=design.viscous_friction,
                  design_radius=design.sheave_radius, torque_limit=design.torque_limit,
                  use_observer=1.0 if use_observer else 0.0, eps_sign=float(eps_sign),
                  eps_sig=float(eps_sig))
    for name in CONTROLLER_GAINS:
        if name not in cg:
            raise ValueError(f"controller gains lack {name}")
        values[name] = float(np.asarray(cg[name]).ravel()[0])
    for sym, fld in OBSERVER_FIELDS.items():
        v = og.get(fld, og.get(sym))
        if v is None:
            raise ValueError(f"observer gains lack {fld} ({sym})")
        values[sym] = float(np.asarray(v).ravel()[0])
    return np.array([values[n] for n in PARAMETER_NAMES])


@dataclass
class SymbolicRun:
    """A run of the symbolic loop on a sample grid (ZOH torque, CVODES in between).

    Attributes
    ----------
    t : ndarray (N,)
        Sample times [s].
    states : ndarray (N, n)
        Loop state at the samples (:attr:`SymbolicLoop.state_names`).
    torque : ndarray (N,)
        Saturated torque held from ``t_k`` [N·m].
    s, d_hat : ndarray (N,)
        Sliding variable [m/s] and observer estimate [m/s²] at the samples.
    v_ref : ndarray (N,)
        Reference speed [m/s].
    settings : dict
    """

    t: np.ndarray
    states: np.ndarray
    torque: np.ndarray
    s: np.ndarray
    d_hat: np.ndarray
    v_ref: np.ndarray
    settings: dict

    @property
    def signals(self) -> dict[str, np.ndarray]:
        """Named signals: ``v_sheave`` [m/s], ``v_car`` [m/s], ``x_car`` [m], ``torque`` …"""
        R = self.settings["sheave_radius"]
        return {"t": self.t, "v_ref": self.v_ref, "v_sheave": R * self.states[:, 5],
                "v_car": self.states[:, 3], "x_car": self.states[:, 2],
                "torque": self.torque, "s": self.s, "d_hat": self.d_hat}


def simulate_symbolic(params: ElevatorParams, profile, controller_gains, observer_gains=None,
                      *, h: float = 1e-3, duration: float = 10.0, v0: float = 0.0,
                      loop: SymbolicLoop | None = None, **pv_kwargs) -> SymbolicRun:
    """Run the symbolic loop on the grid ``t_k = k h`` with ZOH torque (one CasADi call).

    Parameters
    ----------
    params : ElevatorParams
        True plant.
    profile : object with ``velocity(t)`` and ``acceleration(t)``
        Reference [m/s, m/s²] (e.g. :func:`elevator_analysis.profiles.reference.paper_profile`).
    controller_gains : FOSMCGains or mapping
        See :func:`parameter_vector`.
    observer_gains : ObserverGains or mapping, optional
        See :func:`parameter_vector`.
    h, duration : float
        Sample period and horizon [s].
    v0 : float
        Initial rim speed [m/s] (plant moving rigidly).
    loop : SymbolicLoop, optional
        Default :func:`symbolic_loop`.
    **pv_kwargs
        Keyword arguments of :func:`parameter_vector`: ``design``, ``use_observer``,
        ``external_torque``, ``eps_sign``, ``eps_sig``.

    Returns
    -------
    SymbolicRun

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> g = dict(k1=2.0, k2=1.0, k3=5.0, k4=2.0, alpha0=0.5, alpha1=0.5, alpha2=1.5, rho=1.0)
    >>> run = simulate_symbolic(ElevatorParams(), paper_profile("comfort"), g, duration=0.05)
    >>> run.t.shape
    (51,)
    """
    loop = loop or symbolic_loop()
    P = parameter_vector(params, controller_gains, observer_gains, **pv_kwargs)
    n = int(round(duration / h))
    t = np.arange(n + 1) * h
    v_ref = np.asarray(profile.velocity(t), dtype=float)
    a_ref = np.asarray(profile.acceleration(t), dtype=float)
    step = loop.step_function(h)
    sim = step.mapaccum("loop_sim", n)
    x0 = loop.initial_state(P, v0)
    # CVODES would swallow an interrupt raised in the middle: it is raised when the call ends
    with deferred_interrupts():
        X, U = sim(x0, np.tile(P[:, None], (1, n)), np.vstack([v_ref[:n], a_ref[:n]]))
    X = np.hstack([x0[:, None], np.array(X)]).T
    ctrl = loop.functions["control"].map(n + 1)
    u, _, s, dh = (np.array(v).ravel() for v in ctrl(X.T, np.tile(P[:, None], (1, n + 1)),
                                                       np.vstack([v_ref, a_ref])))
    named = dict(zip(PARAMETER_NAMES, P.tolist(), strict=True))
    return SymbolicRun(t, X, u, s, dh, v_ref, {"h": h, "duration": duration,
                                                "sheave_radius": params.sheave_radius,
                                                "parameters": named})


@dataclass
class CrossCheck:
    """Symbolic loop against the numpy simulator on one case.

    Attributes
    ----------
    controller : str
    h, duration : float
        [s].
    errors : dict
        ``signal → {"max", "rms"}`` of the difference (units of the signal); ``torque`` is
        compared after a 50 ms moving average (the sampled switching makes the raw torque
        jump by ``2 k4/b`` from sample to sample in both loops, out of phase).
    tolerance : dict
        ``signal → max allowed`` (see :func:`cross_check`).
    passed : bool
    """

    controller: str
    h: float
    duration: float
    errors: dict
    tolerance: dict
    passed: bool

    def to_dict(self) -> dict:
        return {"controller": self.controller, "h": self.h, "duration": self.duration,
                "errors": self.errors, "tolerance": self.tolerance, "passed": self.passed}


def cross_check(case, name: str = "fosmc-obs", *, eps_sign: float = 1e-4) -> CrossCheck:
    r"""Run ``case`` through :func:`~elevator_analysis.simulation.simulator.simulate` and
    :func:`simulate_symbolic` and compare them state by state.

    Tolerance and why: each sampled sliding-mode loop stays within its chattering band
    ``|s − s_ideal| ≲ k4 h`` of the ideal sliding motion, and the two loops chatter
    independently, so their rim speeds may differ by up to ``2 k4 h``; the rest (SOE vs GL
    fractional operator ≈ 1e-3 relative of ``ρ I^{α0} g``, continuous vs sampled observer,
    ``tanh`` smoothing of width ``eps_sign``) is an order smaller. The tolerance is
    ``2.5 k4 h`` for the rim and car speeds, ``2.5 k4 h · duration`` for the car position
    and, for the 50 ms moving-average torque, ``2.5 k4 h / b`` scaled by the averaging
    (``≈ 0.5 k4/b``: a switching imbalance of a quarter of the samples). Measured
    differences fall with ``h`` at first order (tests), so the two implementations converge
    to the same continuous loop.

    Parameters
    ----------
    case : Case
        A simulator case (no noise: the symbolic loop measures the exact speed).
    name : {"fosmc-obs", "fosmc"}
    eps_sign : float
        Width of the observer's ``tanh`` switching [m/s²].

    Returns
    -------
    CrossCheck

    Examples
    --------
    >>> from elevator_analysis.simulation.cases import paper_cases
    >>> cc = cross_check(paper_cases(h=1e-3, duration=0.5)[1])
    >>> cc.passed, sorted(cc.errors)
    (True, ['torque', 'v_car', 'v_sheave', 'x_car'])
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.simulator import simulate

    if name not in ("fosmc-obs", "fosmc"):
        raise ValueError(f"name must be 'fosmc-obs' or 'fosmc', got {name!r}")
    c = controller(name)
    res = simulate(case, c, ride=False)
    og = c.observer.gains if c.observer is not None else None
    sym = simulate_symbolic(case.params, case.profile, c.gains, og, h=case.h,
                            duration=case.duration, use_observer=og is not None,
                            design=c.design, eps_sign=eps_sign,
                            external_torque=0.0)
    S = sym.signals
    n = min(S["t"].size, res.t.size)
    k4 = float(np.max(c.gains.switching_gain))
    band = 2.5 * k4 * case.h
    win = max(1, int(round(0.05 / case.h)))

    def avg(x):
        return np.convolve(x[:n], np.ones(win) / win, mode="valid")

    errors, tol = {}, {}
    for key in ("v_sheave", "v_car", "x_car", "torque"):
        a, b = np.asarray(getattr(res, key))[:n], S[key][:n]
        if key == "torque":
            a, b = avg(a), avg(b)
        d = a - b
        errors[key] = {"max": float(np.max(np.abs(d))), "rms": float(np.sqrt(np.mean(d * d)))}
    tol["v_sheave"] = tol["v_car"] = band
    tol["x_car"] = band * case.duration
    tol["torque"] = 0.5 * k4 / c.design.control_gain
    passed = all(errors[k]["max"] <= tol[k] for k in tol)
    return CrossCheck(name, case.h, case.duration, errors, tol, bool(passed))
