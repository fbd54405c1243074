"""Modal, frequency and rope-resonance analysis against analytic limits."""

import math
import re

import numpy as np
import pytest
from matplotlib.figure import Figure

from elevator_analysis.model.analysis import (
    CAR_ROPE,
    COUNTERWEIGHT_ROPE,
    FRICTION,
    RIGID_BODY,
    Mode,
    bandwidth_limit,
    find_mode,
    frequency_comparison,
    modal_table,
    pole_zero_data,
    resonance_pair,
    rope_resonance_map,
)
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.model.plant import coupled_model

TWO_PI = 2 * math.pi


def _hz(k, m):
    return math.sqrt(k / m) / TWO_PI


# ------------------------------------------------------------------- modal table
def test_modal_table_names_and_order():
    modes = modal_table(ElevatorParams(), 0.0)
    assert [m.name for m in modes] == [RIGID_BODY, FRICTION, CAR_ROPE, COUNTERWEIGHT_ROPE]
    assert all(isinstance(m, Mode) for m in modes)
    d = modes[2].to_dict()
    for key in ("name", "frequency_hz", "damping_ratio", "eigenvalue_real", "eigenvalue_imag"):
        assert key in d


def test_empty_car_at_the_bottom_rings_near_4_5_hz_with_about_2_percent_damping():
    car = find_mode(modal_table(ElevatorParams(), 0.0), CAR_ROPE)
    # the nominal elevator's car mode is given as "near 4.5 Hz", to 2 significant digits
    # (docs: theory/model, The nominal elevator)
    assert car.frequency_hz == pytest.approx(4.5, abs=0.05)
    # the nominal elevator's tau_r is chosen for "about 2 % damping on the car-side mode"
    assert 0.015 < car.damping_ratio < 0.03


def test_rigid_body_mode_at_zero():
    for payload, x in [(0.0, 0.0), (1600.0, 60.0), (700.0, 33.0)]:
        p = ElevatorParams().with_payload(payload)
        rb = find_mode(modal_table(p, x), RIGID_BODY)
        assert rb.frequency_hz == 0.0 and math.isnan(rb.damping_ratio)
        # |lambda| is round-off of an exact zero: eigen-solver noise ~1e-13 of max |lambda|
        assert abs(rb.eigenvalue) < 1e-8
        # shape (x1, x2, R theta) = (1, 1, 1): the ropes move as one, no stretch
        np.testing.assert_allclose(np.abs(rb.shape), 1.0, atol=1e-6)


def test_friction_mode_is_viscous_friction_over_total_inertia():
    for payload in (0.0, 1600.0):
        p = ElevatorParams().with_payload(payload)
        fr = find_mode(modal_table(p, 0.0), FRICTION)
        j_total = p.sheave_inertia + (p.counterweight_mass + p.car_total_mass) * p.sheave_radius**2
        # rigid-limit value; the rope compliance shifts it by O((lambda/omega_rope)^2) ~ 1e-6
        assert fr.eigenvalue.real == pytest.approx(-p.viscous_friction / j_total, rel=1e-4)
        fp = find_mode(modal_table(p, 0.0, model="paper"), FRICTION)
        # paper model: the sheave row alone gives exactly -H/J (one division)
        assert fp.eigenvalue.real == pytest.approx(-p.viscous_friction / p.sheave_inertia,
                                                   rel=1e-12)


@pytest.mark.parametrize("x", [0.0, 60.0])
def test_held_sheave_limit_single_mass_on_one_rope(x):
    """J/R^2 -> infinity holds the sheave: each mass hangs on its own rope, w = sqrt(k/m)."""
    p = ElevatorParams(sheave_radius=0.01, sheave_inertia=1e4, payload=300.0)  # J/R^2 = 1e8 kg
    k1, k2 = p.rope_stiffness(x)
    modes = modal_table(p, x)
    # relative shift ~ m/(2 J/R^2) ~ 1e-5 from the finite sheave inertia
    assert find_mode(modes, CAR_ROPE).frequency_hz == pytest.approx(_hz(k2, 1300.0), rel=1e-4)
    assert find_mode(modes, COUNTERWEIGHT_ROPE).frequency_hz == pytest.approx(
        _hz(k1, p.counterweight_mass), rel=1e-4)
    # named by shape, not order: at the top the short car rope gives the higher mode
    car, cwt = find_mode(modes, CAR_ROPE), find_mode(modes, COUNTERWEIGHT_ROPE)
    assert (car.frequency_hz > cwt.frequency_hz) == (x == 60.0)


def test_stiff_counterweight_rope_limit_is_two_mass_reduced_mass():
    """k1 -> infinity locks counterweight and sheave: the car oscillates against the reduced
    mass, w^2 = k2 (1/m_car + 1/(m_w + J/R^2)). Undamped ropes keep the formula exact."""
    p = ElevatorParams(counterweight_rope_length_start=1e-4, rope_retardation_time=0.0)
    k1, k2 = p.rope_stiffness(0.0)
    m_other = p.counterweight_mass + p.sheave_inertia / p.sheave_radius**2
    w = math.sqrt(k2 * (1 / p.car_total_mass + 1 / m_other))
    car = find_mode(modal_table(p, 0.0), CAR_ROPE)
    # finite k1 shifts the mode by O(k2/k1) ~ 1e-6
    assert car.frequency_hz == pytest.approx(w / TWO_PI, rel=1e-4)
    assert car.damping_ratio == pytest.approx(0.0, abs=1e-3)   # only H remains, ζ ~ 1e-5


def test_paper_model_rope_modes_are_held_sheave_oscillators():
    p = ElevatorParams().with_payload(400.0)
    for x in (0.0, 30.0, 60.0):
        k1, k2 = p.rope_stiffness(x)
        c1, c2 = p.rope_damping(x)
        modes = modal_table(p, x, model="paper")
        car = find_mode(modes, CAR_ROPE)
        # m s^2 + c s + k has |s| = sqrt(k/m), zeta = c / (2 sqrt(k m)); solver round-off only
        assert car.frequency_hz == pytest.approx(_hz(k2, 1400.0), rel=1e-10)
        assert car.damping_ratio == pytest.approx(c2 / (2 * math.sqrt(k2 * 1400.0)), rel=1e-8)
        cwt = find_mode(modes, COUNTERWEIGHT_ROPE)
        assert cwt.frequency_hz == pytest.approx(_hz(k1, p.counterweight_mass), rel=1e-10)


def test_modal_table_bad_inputs():
    with pytest.raises(ValueError, match="model must be one of"):
        modal_table(ElevatorParams(), 0.0, model="exact")
    with pytest.raises(ValueError, match="car_position"):
        modal_table(ElevatorParams(), 61.0)
    with pytest.raises(ValueError, match="no mode named"):
        find_mode(modal_table(), "sheave")


# ------------------------------------------------------------- resonance pair
@pytest.mark.parametrize(("payload", "x"), [(0.0, 0.0), (1600.0, 0.0), (0.0, 60.0)])
def test_antiresonance_is_the_held_sheave_mode(payload, x):
    p = ElevatorParams().with_payload(payload)
    k1, k2 = p.rope_stiffness(x)
    rp = resonance_pair(p, x)
    held = sorted([_hz(k1, p.counterweight_mass), _hz(k2, p.car_total_mass)])
    # zeros of T_e -> v_sheave are the rope modes with theta = 0: exact in exact arithmetic,
    # transmission-zero computation is good to ~1e-10 here
    np.testing.assert_allclose(rp.zeros_hz, held, rtol=1e-7)
    assert rp.antiresonance_hz == pytest.approx(held[0], rel=1e-7)
    # the resonance is the free mode just above, i.e. one of the modal-table rope modes
    ropes = [m.frequency_hz for m in modal_table(p, x) if m.name in (CAR_ROPE, COUNTERWEIGHT_ROPE)]
    assert rp.resonance_hz == pytest.approx(min(ropes), rel=1e-9)
    assert rp.antiresonance_hz < rp.resonance_hz          # interlacing of a collocated pair


def test_bandwidth_limit_is_worst_antiresonance_over_factor():
    p = ElevatorParams()
    bw = bandwidth_limit(p, factor=4.0)
    # lowest held-sheave mode over {0, Q} x {bottom, middle, top}: the loaded car on the
    # 65 m rope, sqrt(k2/m) with m = 2600 kg
    k2 = p.rope_axial_stiffness / p.car_rope_length_start
    assert bw.antiresonance_hz == pytest.approx(_hz(k2, 2600.0), rel=1e-7)
    assert (bw.payload, bw.car_position) == (1600.0, 0.0)
    assert bw.max_bandwidth_hz == pytest.approx(bw.antiresonance_hz / 4.0, rel=1e-15)
    with pytest.raises(ValueError, match="factor"):
        bandwidth_limit(p, factor=0.5)


# --------------------------------------------------------- frequency responses
def test_paper_rim_speed_response_is_first_order_lag():
    p = ElevatorParams()
    f = np.array([0.01, 0.3, 3.0, 30.0])
    fc = frequency_comparison(p, 0.0, f)
    s = 1j * TWO_PI * f
    expected = p.sheave_radius / (p.sheave_inertia * s + p.viscous_friction)
    # evaluating a 6-state model vs the 1st-order formula: round-off only
    np.testing.assert_allclose(fc.magnitude["Te_to_v_sheave"]["paper"], np.abs(expected),
                               rtol=1e-8)
    # at low frequency the coupled model is the rigid elevator R / (J_total s + H)
    j_total = p.sheave_inertia + (p.counterweight_mass + p.car_mass) * p.sheave_radius**2
    rigid = p.sheave_radius / (j_total * s[0] + p.viscous_friction)
    # at 0.01 Hz the rope modes (>= 3.8 Hz) add (f/f_rope)^2 ~ 1e-5 relative
    assert fc.magnitude["Te_to_v_sheave"]["coupled"][0] == pytest.approx(abs(rigid), rel=1e-3)
    assert set(fc.responses) == {"Te_to_v_sheave", "Te_to_v_car", "Tload_to_a_car"}


def test_pole_zero_data_over_payloads():
    p = ElevatorParams()
    rows = pole_zero_data(p, [0.0, 800.0, 1600.0])
    assert [r["payload"] for r in rows] == [0.0, 800.0, 1600.0]
    for r in rows:
        ref = np.sort_complex(coupled_model(p.with_payload(r["payload"])).poles())
        np.testing.assert_allclose(np.sort_complex(r["poles"]), ref, atol=1e-9)
    # heavier car, lower car-side anti-resonance (zeros at sqrt(k2/m_car))
    low = [min(abs(z) for z in r["zeros"] if z.imag > 1e-6) for r in rows]
    assert low[0] > low[1] > low[2]


# --------------------------------------------------------- rope-resonance map
def test_rope_resonance_map_consistent_with_modal_table():
    p = ElevatorParams()
    m = rope_resonance_map(p, positions=[0.0, 20.0, 60.0], payloads=[0.0, 1600.0])
    assert m.car_frequency_hz.shape == (2, 3)
    for i, mass in enumerate(m.payloads):
        for j, x in enumerate(m.positions):
            modes = modal_table(p.with_payload(mass), x)
            assert m.car_frequency_hz[i, j] == find_mode(modes, CAR_ROPE).frequency_hz
            assert m.cwt_damping_ratio[i, j] == find_mode(modes, COUNTERWEIGHT_ROPE).damping_ratio
    # the car rope shortens going up: the car-side mode rises
    assert np.all(np.diff(m.car_frequency_hz, axis=1) > 0)
    # lower rope mode is the minimum of the two
    np.testing.assert_array_equal(m.lower_frequency_hz,
                                  np.minimum(m.car_frequency_hz, m.cwt_frequency_hz))
    text = m.to_csv()
    lines = text.strip().splitlines()
    assert lines[0].split(",") == list(m.columns) and len(lines) == 1 + 6
    assert len(m.rows()) == 6


def test_paper_map_follows_rope_length_analytically():
    p = ElevatorParams()
    x = np.linspace(0.0, p.travel, 7)
    m = rope_resonance_map(p, positions=x, payloads=[0.0], model="paper")
    k1, k2 = p.rope_stiffness(x)
    # held-sheave oscillators, closed form; eigen-solver round-off only
    np.testing.assert_allclose(m.car_frequency_hz[0], np.sqrt(k2 / p.car_mass) / TWO_PI,
                               rtol=1e-10)
    np.testing.assert_allclose(m.cwt_frequency_hz[0],
                               np.sqrt(k1 / p.counterweight_mass) / TWO_PI, rtol=1e-10)


def test_rope_resonance_map_csv_file(tmp_path):
    m = rope_resonance_map(positions=[0.0, 60.0], payloads=[0.0])
    path = tmp_path / "map.csv"
    text = m.to_csv(path)
    assert path.read_text() == text
    with pytest.raises(ValueError, match="car_position"):
        rope_resonance_map(positions=[-1.0])


# ------------------------------------------------------------------- plots / report
def test_plots_return_figures():
    from elevator_analysis.plots.model import (
        plot_bode_comparison,
        plot_pole_zero_map,
        plot_rope_resonance_map,
    )

    figs = [plot_bode_comparison(frequency_comparison(frequency_hz=np.logspace(-1, 1, 20))),
            plot_pole_zero_map(pole_zero_data(payloads=[0.0, 1600.0])),
            plot_rope_resonance_map(rope_resonance_map(positions=[0.0, 60.0], payloads=[0.0]))]
    assert all(isinstance(f, Figure) for f in figs)


def test_report_section_metrics_and_cache(quick_sections, quick_context):
    from elevator_analysis.report.document import FigureBlock, Table

    ctx = quick_context
    sec = quick_sections["model"]
    assert sec.id == "model"
    for key in ("car_mode_hz_empty_bottom", "antiresonance_hz", "resonance_hz",
                "max_recommended_bandwidth_hz"):
        assert key in sec.metrics and key in ctx.cache["model"]
    assert sec.metrics["car_mode_hz_empty_bottom"] == pytest.approx(4.53, abs=0.01)
    assert sec.metrics["antiresonance_hz"] < sec.metrics["resonance_hz"]
    names = [b.name for b in sec.blocks if isinstance(b, FigureBlock | Table)]
    assert names and all(n.startswith("model_") for n in names)
    assert len(set(names)) == len(names)


def test_overdamped_ropes_keep_one_friction_and_one_rigid_body_mode():
    # tau_r = 0.1 s gives zeta = tau_r w / 2 > 1 on both ropes: all modes real
    p = ElevatorParams(rope_retardation_time=0.1)
    names = [m.name for m in modal_table(p, 0.0)]
    assert names.count(RIGID_BODY) == 1 and names.count(FRICTION) == 1
    assert len(names) == 6                       # six real eigenvalues, one record each
    with pytest.raises(ValueError, match="no complex zero/pole pair"):
        resonance_pair(p)


# ------------------------------------------------------- your elevator, in Hz
def _small_elevator() -> ElevatorParams:
    """A non-nominal elevator: 1000 kg car, 630 kg rated, 1250 kg counterweight, R = 0.20 m;
    26 m of car rope and 4 m of counterweight rope at the bottom landing, so the car travels
    22 m (the car rope at the top is as long as the counterweight rope at the bottom)."""
    return ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                          sheave_radius=0.20, car_rope_length_start=26.0,
                          counterweight_rope_length_start=4.0, travel=26.0 - 4.0)


def test_default_scans_follow_the_rated_load_and_the_travel():
    p = _small_elevator()
    rmap = rope_resonance_map(p)
    np.testing.assert_array_equal(rmap.payloads, [0.0, 157.5, 315.0, 472.5, 630.0])
    np.testing.assert_array_equal(rmap.positions, np.linspace(0.0, 22.0, 31))
    # the top of the scan is the top landing of this elevator: its car rope is 4 m there
    top = find_mode(modal_table(p.with_payload(630.0), 22.0), CAR_ROPE)
    assert rmap.car_frequency_hz[-1, -1] == top.frequency_hz
    assert [row["payload"] for row in pole_zero_data(p)] == [0.0, 157.5, 315.0, 472.5, 630.0]
    bw = bandwidth_limit(p)
    assert (bw.payloads, bw.positions) == ((0.0, 630.0), (0.0, 11.0, 22.0))
    # the nominal elevator's scan (1600 kg, 60 m) is not even valid for this one
    with pytest.raises(ValueError, match="car_position"):
        rope_resonance_map(p, positions=[60.0])
    with pytest.raises(ValueError, match="payload"):
        pole_zero_data(p, payloads=[1600.0])


def test_bandwidth_scan_is_the_resonance_pair_at_each_point():
    p = _small_elevator()
    bw = bandwidth_limit(p)
    for i, m in enumerate(bw.payloads):
        for j, x in enumerate(bw.positions):
            assert bw.antiresonance_grid_hz[i][j] == \
                resonance_pair(p.with_payload(m), x).antiresonance_hz
    assert bw.antiresonance_hz == min(min(row) for row in bw.antiresonance_grid_hz)


def test_rope_anti_resonance_is_in_hz():
    """The design rule's anti-resonance [Hz] equals the analysis's on the same scan (two
    computations: the smallest |zero| over 2π, and the lowest complex zero pair), and the
    held-sheave formula √(k/m) / 2π."""
    from elevator_analysis.controllers.gains import rope_anti_resonance

    for p in (ElevatorParams(), _small_elevator()):
        payloads, positions = [0.0, 0.5 * p.rated_load], [0.0, 0.5 * p.travel]
        f_ar = rope_anti_resonance(p, payloads, positions)
        bw = bandwidth_limit(p, payloads=payloads, positions=positions)
        # both are the same zeros of one model: eigen-solver round-off only
        assert f_ar == pytest.approx(bw.antiresonance_hz, rel=1e-9)
        k2 = p.rope_stiffness(0.0)[1]
        held = _hz(k2, p.with_payload(0.5 * p.rated_load).car_total_mass)
        # lowest: the heavier car on the longest rope; 1e-7 as in the held-sheave test above
        assert f_ar == pytest.approx(held, rel=1e-7)


#: Names whose rad/s unit is in the name: the suffix ``_rad_s``, or ω (``w``, ``wb``, ``wh``,
#: ``w_low``, ``omega``): Oustaloup's band edges are angular frequencies by definition.
_SAYS_RAD_S = re.compile(r"(_rad_s$|^omega|^w[a-z]?$|^w_)")
#: Quantities in rad/s that are not frequencies: sheave speeds.
_ANGULAR_SPEEDS = {"friction_smoothing_speed": "the sheave speed of the friction smoothing"}


def _public_entries():
    """``(where, name, text)`` of every documented parameter, return value and attribute of
    the public API (``elevator_analysis.__all__``, the methods of its classes, and
    ``elevator_analysis.plots``), and of every public property (its docstring)."""
    import inspect

    from numpydoc.docscrape import NumpyDocString

    import elevator_analysis as ea

    objects = {}
    for module, names in ((ea, ea.__all__), (ea.plots, ea.plots.__all__)):
        for n in names:
            obj = getattr(module, n)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                objects[f"{module.__name__}.{n}"] = obj
                for attr, value in vars(obj).items() if inspect.isclass(obj) else ():
                    if attr.startswith("_"):
                        continue
                    if isinstance(value, (classmethod, staticmethod)):
                        value = value.__func__
                    if inspect.isfunction(value) or isinstance(value, property):
                        objects[f"{module.__name__}.{n}.{attr}"] = value
    out = []
    for where, obj in objects.items():
        doc = inspect.getdoc(obj) or ""
        own = where.rsplit(".", 1)[1]
        if isinstance(obj, property):
            out.append((where, (own,), doc.split("\n\n")[0]))
            continue
        parsed = NumpyDocString(doc)
        for section in ("Parameters", "Returns", "Attributes"):
            for entry in parsed[section]:
                # an unnamed return value is named by its function; "a, b : float" names two
                names = tuple(n.strip().lstrip("*") for n in entry.name.split(",")
                              if n.strip()) or (own,)
                out.append((where, names, " ".join(entry.desc)))
    return out


def test_public_frequencies_are_in_hz_or_say_rad_s():
    entries = _public_entries()
    assert len(entries) > 500                            # guard: the walk found the API
    assert any(names == ("rope_anti_resonance",) for _, names, _ in entries)
    # an entry documenting several names ("gamma, wb, wh : float") passes when one says so
    wrong = [f"{where}: {', '.join(names)}" for where, names, text in entries
             if re.search(r"rad/s|rad·s⁻¹", text)
             and not any(_SAYS_RAD_S.search(n) or n in _ANGULAR_SPEEDS for n in names)]
    assert not wrong, "documented in rad/s without saying so in the name:\n" + "\n".join(wrong)
    # and a name that says Hz documents Hz
    hz = [f"{where}: {', '.join(names)}" for where, names, text in entries
          if all(n.endswith("_hz") for n in names) and text and "Hz" not in text]
    assert not hz, "named _hz but not documented in Hz:\n" + "\n".join(hz)


def test_the_frequency_check_can_fail():
    """The rule above flags a function documented in rad/s under a plain name."""
    text = "The lowest anti-resonance [rad/s]."
    assert re.search(r"rad/s", text) and not _SAYS_RAD_S.search("rope_anti_resonance")
    assert _SAYS_RAD_S.search("anti_resonance_rad_s") and _SAYS_RAD_S.search("wb")
