"""Report section "model": parameters, modes, Bode, pole-zero and rope-resonance maps.

Puts its key numbers in ``section.metrics`` and in ``ctx.cache["model"]`` for later sections:
``car_mode_hz_empty_bottom``, ``antiresonance_hz``, ``resonance_hz``,
``max_recommended_bandwidth_hz`` (and the worst-case anti-resonance over payloads and travel).

Examples
--------
>>> from elevator_analysis.report import ReportContext
>>> sec = build(ReportContext(quick=True))
>>> round(sec.metrics["car_mode_hz_empty_bottom"], 2)
4.53
"""

from __future__ import annotations

import numpy as np

from elevator_analysis.model.analysis import (
    CAR_ROPE,
    COUNTERWEIGHT_ROPE,
    bandwidth_limit,
    find_mode,
    frequency_comparison,
    modal_table,
    pole_zero_data,
    rope_resonance_map,
)
from elevator_analysis.model.params import GRAVITY
from elevator_analysis.plots.model import (
    plot_bode_comparison,
    plot_pole_zero_map,
    plot_rope_resonance_map,
)
from elevator_analysis.report.document import Section
from elevator_analysis.report.findings import model_finding

__all__ = ["build"]

# Rule of thumb for a speed loop measured at the sheave: crossover a factor 3 (aggressive)
# to 5 (conservative) below the lowest rope anti-resonance.
BANDWIDTH_FACTOR = 3.0
CONSERVATIVE_FACTOR = 5.0


def _mode_rows(modes, model: str) -> list[list]:
    return [[model, m.name, m.frequency_hz,
             "-" if np.isnan(m.damping_ratio) else m.damping_ratio,
             m.eigenvalue.real, m.eigenvalue.imag,
             "-" if np.isnan(m.car_rope_share) else m.car_rope_share] for m in modes]


def build(ctx) -> Section:
    """Build the "model" section from ``ctx.params`` (cheaper grids when ``ctx.quick``).

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params`` (its payload is ignored: the section runs 0 to rated load),
        ``quick`` and ``cache``.

    Returns
    -------
    Section
    """
    p0 = ctx.params.with_payload(0.0)
    Q = p0.rated_load
    n_pos = 13 if ctx.quick else 31
    n_load = 3 if ctx.quick else 5
    n_freq = 200 if ctx.quick else 600
    payloads = np.linspace(0.0, Q, n_load)
    positions = np.linspace(0.0, p0.travel, n_pos)
    sec = Section("model", "The elevator model: modes, frequency responses, rope resonance")
    sec.settings = {"payloads_kg": payloads.tolist(), "positions_m": positions.tolist(),
                    "frequency_points": n_freq, "bandwidth_factor": BANDWIDTH_FACTOR}

    # --- parameters
    k1, k2 = p0.rope_stiffness(0.0)
    sec.text(
        "The elevator is a 1:1 roped traction drive: counterweight (x1), car (x2) and sheave "
        "(θ) joined by two elastic ropes whose stiffness `k = EA/L` follows the car position. "
        "The *paper model* keeps the sheave row `[0 … 0 −H/J]` (the rope reactions are lumped "
        "into the disturbance `T_d`); the *coupled model* lets the rope forces act on the "
        f"sheave. At the bottom landing the car rope is {p0.car_rope_length_start:g} m long "
        f"(k2 = {k2:.4g} N/m) and the counterweight rope {p0.counterweight_rope_length_start:g}"
        f" m (k1 = {k1:.4g} N/m). The gravity imbalance of the empty car is "
        f"T_g = (m_car − m_w) g R = {p0.gravity_torque:.4g} N·m."
    )
    rows = [[r["name"], r["symbol"], r["value"], r["unit"], r["range"]]
            for r in ctx.params.describe()]
    sec.table("model_parameters", ["parameter", "symbol", "value", "unit", "valid range"],
              rows, caption="Elevator parameters (the nominal elevator's unless configured)")

    # --- modes
    coupled = modal_table(p0, 0.0, "coupled")
    paper = modal_table(p0, 0.0, "paper")
    full = modal_table(p0.with_payload(Q), 0.0, "coupled")
    car0 = find_mode(coupled, CAR_ROPE)
    cwt0 = find_mode(coupled, COUNTERWEIGHT_ROPE)
    car_paper = find_mode(paper, CAR_ROPE)
    car_full = find_mode(full, CAR_ROPE)
    sec.table("model_modes", ["model", "mode", "f_n [Hz]", "ζ [-]", "Re λ [1/s]",
                              "Im λ [rad/s]", "car-rope share [-]"],
              _mode_rows(coupled, "coupled") + _mode_rows(paper, "paper"),
              caption="Modes of the empty car at the bottom landing, named by mode shape "
                      "(car-rope share of the rope strain energy)")
    sec.text(
        f"The car-side rope mode of the empty car at the bottom landing is at "
        f"**{car0.frequency_hz:.2f} Hz** (ζ = {100 * car0.damping_ratio:.1f} %), the "
        f"counterweight-side mode at {cwt0.frequency_hz:.1f} Hz. The paper model, whose "
        f"sheave does not feel the ropes, puts the car-side mode at "
        f"{car_paper.frequency_hz:.2f} Hz, the value for a held sheave √(k2/m_car); the "
        f"coupled model is higher because the sheave and counterweight recoil. With the "
        f"rated load ({Q:g} kg) the car-side mode falls to {car_full.frequency_hz:.2f} Hz. "
        f"The rigid-body eigenvalue is 0 and the slow real mode −H/(J + (m_w + m_car)R²) ="
        f" {find_mode(coupled, 'friction').eigenvalue.real:.4g} 1/s is set by viscous friction."
    )

    # --- frequency responses
    fc = frequency_comparison(p0, 0.0, np.logspace(-2, 2, n_freq))
    rp = fc.resonance
    bw = bandwidth_limit(p0, factor=BANDWIDTH_FACTOR, payloads=[0.0, Q],
                         positions=[0.0, 0.5 * p0.travel, p0.travel])
    sec.figure("model_bode", plot_bode_comparison(fc),
               caption="Bode plots, paper model (dashed) against coupled model (solid), empty "
                       "car at the bottom landing; dotted: anti-resonance and resonance")
    sec.text(
        f"The rim-speed response to the drive torque, `T_e → v_sheave`, is a clean first-order "
        f"lag in the paper model. In the coupled model it has an anti-resonance (zero pair) at "
        f"**{rp.antiresonance_hz:.2f} Hz** followed by the resonance (pole pair) at "
        f"**{rp.resonance_hz:.2f} Hz**. At the anti-resonance the car swings on its rope while "
        f"the sheave stands almost still, so the measured sheave speed hides the car's motion; "
        f"between the pair the phase of the rim speed rises by almost 180°. A speed loop "
        f"closed on the sheave speed must keep its crossover well below the anti-resonance. "
        f"Over payloads 0-{Q:g} kg and "
        f"the whole travel the lowest anti-resonance is {bw.antiresonance_hz:.2f} Hz (payload "
        f"{bw.payload:g} kg, car at {bw.car_position:g} m), so the speed-loop bandwidth should "
        f"stay below **{bw.max_bandwidth_hz:.2f} Hz** (factor {BANDWIDTH_FACTOR:g}; "
        f"{bw.antiresonance_hz / CONSERVATIVE_FACTOR:.2f} Hz with the conservative factor "
        f"{CONSERVATIVE_FACTOR:g}); for the empty car at the bottom alone the limit would be "
        f"{rp.antiresonance_hz / BANDWIDTH_FACTOR:.2f} Hz."
    )

    # --- pole-zero
    pz = pole_zero_data(p0, payloads, 0.0, "Te_to_v_sheave")
    sec.figure("model_pole_zero", plot_pole_zero_map(pz),
               caption=f"Poles (×) and zeros (○) of T_e → v_sheave, coupled model, payload 0 "
                       f"to {Q:g} kg, bottom landing", fold=True)

    # --- rope-resonance map
    rmap = rope_resonance_map(p0, positions, payloads)
    sec.figure("model_rope_resonance", plot_rope_resonance_map(rmap),
               caption="Rope modes over the travel for several payloads (coupled model)")
    span = rmap.car_mode_span_hz()
    low = rmap.lower_mode_span_hz()
    summary = []
    for i, m in enumerate(rmap.payloads):
        summary.append([float(m), rmap.car_frequency_hz[i, 0], rmap.car_frequency_hz[i, -1],
                        span[i, 0], span[i, 1], low[i, 0], low[i, 1]])
    sec.table("model_rope_resonance_summary",
              ["payload [kg]", "car-side at bottom [Hz]", "car-side at top [Hz]",
               "car-side min [Hz]", "car-side max [Hz]", "lower rope mode min [Hz]",
               "lower rope mode max [Hz]"], summary,
              caption="Rope modes over the travel, per payload (coupled model)")
    coarse = rope_resonance_map(p0, np.linspace(0.0, p0.travel, 7), payloads)
    sec.table("model_rope_resonance_map",
              ["payload [kg]", "car position [m]", "car-side f_n [Hz]", "car-side ζ [-]",
               "cwt-side f_n [Hz]", "cwt-side ζ [-]", "lower mode [Hz]", "upper mode [Hz]",
               "lower mode car-rope share [-]"], coarse.rows(),
              caption="Rope-resonance map (coupled model), coarse grid; the figure uses "
                      f"{n_pos} positions")
    # crossing: first position where the lower mode is carried mostly by the counterweight rope
    swap = np.flatnonzero(rmap.lower_car_share[0] < 0.5)
    swap_x = float(rmap.positions[swap[0]]) if swap.size else float("nan")
    sec.text(
        f"As the car travels up its rope shortens and the car-side mode climbs from "
        f"{rmap.car_frequency_hz[0, 0]:.2f} Hz at the bottom to "
        f"{rmap.car_frequency_hz[0, -1]:.1f} Hz at the top (empty car), a factor "
        f"{rmap.car_frequency_hz[0, -1] / rmap.car_frequency_hz[0, 0]:.1f} that the paper's "
        f"constant-coefficient model leaves out. It does not take the low frequency with it: "
        f"from about {swap_x:g} m up the counterweight rope, now the longer one, carries the "
        f"lower mode, which stays between {low[0, 0]:.2f} and {low[0, 1]:.2f} Hz over the "
        f"whole travel for the empty car ({low[-1, 0]:.2f}-{low[-1, 1]:.2f} Hz with "
        f"{rmap.payloads[-1]:g} kg). There is always a lightly damped rope mode near 4 Hz in "
        f"the speed loop's neighbourhood."
    )

    metrics = {
        "car_mode_hz_empty_bottom": car0.frequency_hz,
        "car_mode_damping_empty_bottom": car0.damping_ratio,
        "cwt_mode_hz_empty_bottom": cwt0.frequency_hz,
        "car_mode_hz_paper_empty_bottom": car_paper.frequency_hz,
        "car_mode_hz_rated_bottom": car_full.frequency_hz,
        "antiresonance_hz": rp.antiresonance_hz,
        "resonance_hz": rp.resonance_hz,
        "worst_antiresonance_hz": bw.antiresonance_hz,
        "worst_antiresonance_payload_kg": bw.payload,
        "worst_antiresonance_position_m": bw.car_position,
        "max_recommended_bandwidth_hz": bw.max_bandwidth_hz,
        "conservative_bandwidth_hz": bw.antiresonance_hz / CONSERVATIVE_FACTOR,
        "car_mode_hz_empty_top": float(rmap.car_frequency_hz[0, -1]),
        "lower_rope_mode_span_hz_empty": [float(low[0, 0]), float(low[0, 1])],
        "gravity_torque_empty_nm": p0.gravity_torque,
        "gravity_torque_rated_nm": (Q + p0.car_mass - p0.counterweight_mass) * GRAVITY
        * p0.sheave_radius,
    }
    sec.metrics = {k: (float(v) if isinstance(v, float | np.floating) else v)
                   for k, v in metrics.items()}
    sec.finding(model_finding(car0.frequency_hz, rp.antiresonance_hz, rp.resonance_hz,
                              bw.antiresonance_hz, bw.max_bandwidth_hz))
    ctx.cache["model"] = dict(sec.metrics, modes=coupled, resonance=rp, bandwidth=bw,
                              rope_map=rmap)
    return sec
