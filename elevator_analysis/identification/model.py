"""The coupled plant as CasADi functions of its parameters, for identification.

The state of one ride is ``s = [δ1, δ2, δ̇1, δ̇2, v, x_r]``: the two rope stretches from the
static stretch [m] and their rates [m/s], the rim speed ``v = R θ̇`` [m/s] and the rim's
travel ``x_r = R θ`` [m] (the car is at ``x_r − δ2``). These coordinates keep the rope's
millimetres apart from the hoistway's metres. The law is the toolkit's physical plant
(docs: theory/model, The plant): stiffness ``EA/L`` following the car, Kelvin–Voigt damping,
the rope masses lumped as :meth:`~elevator_analysis.ElevatorParams.lumped_masses` does, the
torque, Coulomb friction and gravity held over each sample as the simulator holds them; one
sample is integrated by classical Runge–Kutta steps (docs: theory/identification, The
model).
"""

from __future__ import annotations

import casadi as ca

from elevator_analysis.model.params import GRAVITY

__all__ = ["PLANT_PARAMETERS", "STATE_SCALE", "parameter_vector", "step_function",
           "N_OUTPUTS"]

PLANT_PARAMETERS = ("counterweight_mass", "car_total_mass", "sheave_inertia",
                    "viscous_friction", "coulomb_friction", "friction_smoothing_speed",
                    "rope_axial_stiffness", "rope_retardation_time", "sheave_radius",
                    "counterweight_rope_length_start", "car_rope_length_start",
                    "rope_linear_mass", "compensation_linear_mass")
"""The entries of the plant's parameter vector, in order (``car_total_mass`` is the car
and its payload)."""

STATE_SCALE = (1e-3, 1e-3, 1e-2, 1e-2, 1.0, 1.0)
"""Typical size of each state [m, m, m/s, m/s, m/s, m]: the NLP's variables are the states
divided by it."""

N_OUTPUTS = 4
"""Outputs of one sample: the rim speed [m/s], the rim's travel [m], the car's acceleration
[m/s²] and the car's position [m], all at the sample's end."""


def parameter_vector(params, car_total_mass=None) -> list:
    """The plant's parameter vector (:data:`PLANT_PARAMETERS`) of an
    :class:`~elevator_analysis.ElevatorParams`; ``car_total_mass`` [kg] may be symbolic."""
    values = []
    for name in PLANT_PARAMETERS:
        if name == "car_total_mass":
            values.append(params.car_total_mass if car_total_mass is None else car_total_mass)
        else:
            values.append(getattr(params, name))
    return values


def _rates(s, torque, load, p):
    """``ṡ`` of the state ``s`` under a held ``torque`` and load torque [N·m]."""
    (m_w, m_car, J, H, _tc, _ws, EA, tau, R, l1s, l2s, mu, muc) = p
    d1, d2, w1, w2, v = s[0], s[1], s[2], s[3], s[4]
    x_car = s[5] - d2
    L1 = l1s + x_car
    L2 = l2s - x_car
    mw = m_w + mu * L1 / 3.0 + muc * L2
    mc = m_car + mu * L2 / 3.0 + muc * L1
    Jl = J + R * R * (2.0 / 3.0) * mu * (L1 + L2)
    F1 = EA / L1 * (d1 + tau * w1)
    F2 = EA / L2 * (d2 + tau * w2)
    a_rim = R / Jl * (torque - H * v / R - R * (F1 + F2) - load)
    return ca.vertcat(w1, w2, a_rim - F1 / mw, a_rim - F2 / mc, a_rim, v), F2 / mc


def step_function(h: float, substeps: int = 1) -> ca.Function:
    """One sample of the plant: ``(s, torque, p) → (s⁺, y⁺)``.

    ``s`` and ``s⁺`` are scaled states (:data:`STATE_SCALE`), ``torque`` the torque applied
    over the sample [N·m], ``p`` the parameter vector (:data:`PLANT_PARAMETERS`); ``y⁺`` the
    :data:`N_OUTPUTS` outputs at the sample's end. The load ``T_c tanh(θ̇/ω_s) + T_g(x_car)``
    is held at its value at the sample's start, as the simulator holds it.

    Parameters
    ----------
    h : float
        Sample period [s].
    substeps : int
        Runge–Kutta steps per sample (1 is accurate to about 1e-6 of the rope mode's
        amplitude at 1 kHz: the stiffer mode's ``ω h`` is about 0.16).

    Returns
    -------
    casadi.Function
    """
    scale = ca.DM(STATE_SCALE)
    ss = ca.SX.sym("s", 6)
    u = ca.SX.sym("torque")
    p = ca.SX.sym("p", len(PLANT_PARAMETERS))
    pl = [p[i] for i in range(len(PLANT_PARAMETERS))]
    m_w, m_car, _J, _H, tc, ws, _EA, _tau, R, l1s, l2s, mu, muc = pl
    s = ss * scale
    x_car = s[5] - s[1]
    dm = mu - muc
    g0 = (m_car - m_w) * GRAVITY * R + dm * GRAVITY * R * (l2s - l1s)
    load = tc * ca.tanh(s[4] / (R * ws)) + g0 - 2.0 * dm * GRAVITY * R * x_car
    dt = h / substeps
    for _ in range(substeps):
        k1, _ = _rates(s, u, load, pl)
        k2, _ = _rates(s + dt / 2 * k1, u, load, pl)
        k3, _ = _rates(s + dt / 2 * k2, u, load, pl)
        k4, _ = _rates(s + dt * k3, u, load, pl)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    _, a_car = _rates(s, u, load, pl)
    y = ca.vertcat(s[4], s[5], a_car, s[5] - s[1])
    return ca.Function("plant_step", [ss, u, p], [s / scale, y], ["s", "torque", "p"],
                       ["s_next", "y"])
