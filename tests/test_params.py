"""ElevatorParams: defaults, derived quantities and every validation message."""

import dataclasses
import math

import pytest

from elevator_analysis.model.params import GRAVITY, PASSENGER_MASS, ElevatorParams
from elevator_analysis.model.plant import coupled_model, paper_model

# ---------------------------------------------------------------- defaults / derived


def test_defaults_are_the_spec_nominal_elevator():
    p = ElevatorParams()
    assert (p.car_mass, p.rated_load, p.counterweight_mass) == (1000.0, 1600.0, 1800.0)
    assert (p.sheave_radius, p.sheave_inertia) == (0.26, 25.0)
    assert (p.viscous_friction, p.coulomb_friction) == (8.0, 40.0)
    assert p.rope_axial_stiffness == 3.8e7 and p.rope_retardation_time == 1.7e-3
    assert (p.car_rope_length_start, p.counterweight_rope_length_start) == (65.0, 5.0)
    assert p.torque_limit == 8000.0
    assert p.balance_ratio == pytest.approx(0.5)   # exact arithmetic, float rounding only


def test_rope_lengths_and_stiffness_follow_the_car():
    p = ElevatorParams()
    for x in (0.0, 17.0, 60.0):
        L1, L2 = p.rope_lengths(x)
        assert L1 == 5.0 + x and L2 == 65.0 - x
        k1, k2 = p.rope_stiffness(x)
        c1, c2 = p.rope_damping(x)
        # k = EA/L and c = tau_r k: one division / multiplication, float rounding only
        assert k1 == pytest.approx(3.8e7 / L1, rel=1e-15)
        assert k2 == pytest.approx(3.8e7 / L2, rel=1e-15)
        assert (c1, c2) == pytest.approx((1.7e-3 * k1, 1.7e-3 * k2), rel=1e-15)


def test_gravity_torque_and_variants():
    p = ElevatorParams()
    assert p.gravity_torque == pytest.approx((1000 - 1800) * GRAVITY * 0.26, rel=1e-15)
    q = p.with_passengers(5)
    assert q.payload == 5 * PASSENGER_MASS and q.car_total_mass == 1325.0
    assert p.with_payload(1600).gravity_torque == pytest.approx(800 * GRAVITY * 0.26)
    assert p.control_gain == pytest.approx(0.26 / 25.0, rel=1e-15)
    assert ElevatorParams(**p.to_dict()) == p


def test_describe_rows_carry_units_and_ranges():
    rows = ElevatorParams().describe()
    assert [r["name"] for r in rows] == [f.name for f in dataclasses.fields(ElevatorParams)]
    for r in rows:
        assert r["unit"] and r["range"][0] in "([" and r["range"][-1] in ")]"


def test_params_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ElevatorParams().car_mass = 5.0


# ------------------------------------------------------------------ validation
# (field, bad value, substrings the message must contain: name, unit, range)
BAD = [
    ("car_mass", 0.0, ["car_mass", "kg", "(0, 20000]"]),
    ("car_mass", -5.0, ["car_mass", "kg", "(0, 20000]"]),
    ("car_mass", math.nan, ["car_mass", "kg", "(0, 20000]"]),
    ("rated_load", 0.0, ["rated_load", "kg", "(0, 20000]"]),
    ("payload", -1.0, ["payload", "kg", "[0, inf)"]),
    ("payload", 2000.5, ["payload", "kg", "[0, 2000]"]),          # 1.25 x rated load
    ("sheave_radius", 0.0, ["sheave_radius", " m", "(0, 5]"]),
    ("sheave_radius", -1.0, ["sheave_radius", " m", "(0, 5]"]),
    ("sheave_inertia", 0.0, ["sheave_inertia", "kg·m²", "(0, 10000]"]),
    ("sheave_inertia", -3.0, ["sheave_inertia", "kg·m²", "(0, 10000]"]),
    ("viscous_friction", -0.1, ["viscous_friction", "N·m·s/rad", "[0, 10000]"]),
    ("coulomb_friction", -1.0, ["coulomb_friction", "N·m", "[0, 10000]"]),
    ("friction_smoothing_speed", 0.0, ["friction_smoothing_speed", "rad/s", "(0, 10]"]),
    ("rope_axial_stiffness", 0.0, ["rope_axial_stiffness", "N", "(0, 1e+10]"]),
    ("rope_axial_stiffness", -3.8e7, ["rope_axial_stiffness", "N", "(0, 1e+10]"]),
    ("rope_retardation_time", -1e-3, ["rope_retardation_time", " s", "[0, 1]"]),
    ("car_rope_length_start", 0.0, ["car_rope_length_start", " m", "(0, 1000]"]),
    ("counterweight_rope_length_start", -5.0,
     ["counterweight_rope_length_start", " m", "(0, 1000]"]),
    ("travel", 0.0, ["travel", " m", "(0, inf)"]),
    ("travel", 65.0, ["travel", " m", "(0, 65)"]),                # car rope must keep a length
    ("torque_limit", 0.0, ["torque_limit", "N·m", "(0, 1e+06]"]),
    ("torque_limit", -8000.0, ["torque_limit", "N·m", "(0, 1e+06]"]),
    # balance band: m_c + 0.2 Q .. m_c + 0.8 Q = 1320 .. 2280 kg
    ("counterweight_mass", 1000.0, ["counterweight_mass", "kg", "[1320, 2280]"]),
    ("counterweight_mass", 2500.0, ["counterweight_mass", "kg", "[1320, 2280]"]),
]


@pytest.mark.parametrize(("name", "value", "parts"), BAD,
                         ids=[f"{n}={v}" for n, v, _ in BAD])
def test_bad_field_message_names_field_unit_and_range(name, value, parts):
    with pytest.raises(ValueError) as err:
        ElevatorParams(**{name: value})
    msg = str(err.value)
    for part in parts:
        assert part in msg, (part, msg)


def test_non_number_is_rejected_with_the_field_name():
    with pytest.raises(ValueError, match="sheave_radius must be a number"):
        ElevatorParams(sheave_radius="big")


@pytest.mark.parametrize("x", [-0.1, 60.01, math.inf, math.nan])
def test_position_outside_the_travel(x):
    p = ElevatorParams()
    for call in (p.rope_lengths, p.rope_stiffness, p.rope_damping,
                 lambda v: coupled_model(p, v), lambda v: paper_model(p, v)):
        with pytest.raises(ValueError, match=r"car_position must be in \[0, 60\] m"):
            call(x)


def test_position_array_outside_the_travel():
    with pytest.raises(ValueError, match="car_position"):
        ElevatorParams().rope_stiffness([0.0, 10.0, 70.0])


@pytest.mark.parametrize("n", [-1, 2.5, float("nan"), float("inf"), "two"])
def test_with_passengers_bad_n(n):
    with pytest.raises(ValueError, match=r"n \(passengers\) must be a whole number >= 0"):
        ElevatorParams().with_passengers(n)


def test_with_passengers_overload_and_bad_mass():
    # 31 x 65 kg = 2015 kg > 1.25 x 1600 kg
    with pytest.raises(ValueError, match=r"payload must be in \[0, 2000\] kg"):
        ElevatorParams().with_passengers(31)
    with pytest.raises(ValueError, match=r"kg_each must be in \(0, 500\] kg"):
        ElevatorParams().with_passengers(3, kg_each=0.0)


def test_with_payload_validates():
    with pytest.raises(ValueError, match="payload"):
        ElevatorParams().with_payload(-10)


def test_counterweight_position_must_leave_a_rope():
    with pytest.raises(ValueError, match=r"counterweight_position must be in \(-5, inf\) m"):
        ElevatorParams().rope_lengths(0.0, counterweight_position=-100.0)
