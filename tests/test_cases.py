"""Cases: validation, the paper's four cases, TOML loading with key-naming errors."""

from __future__ import annotations

import dataclasses
from importlib.resources import files

import numpy as np
import pytest

from elevator_analysis.config import load_cases
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.simulation.cases import (
    Case,
    Disturbance,
    Noise,
    cases_from_mapping,
    paper_cases,
)


def test_paper_cases_match_spec_section_7():
    cases = paper_cases()
    assert list(cases) == [1, 2, 3, 4]
    assert [c.payload for c in cases.values()] == [0.0, 325.0, 325.0, 1300.0]
    assert [c.profile.name for c in cases.values()] == ["paper comfort", "paper comfort",
                                                        "paper fast", "paper fast"]
    for c in cases.values():
        assert c.h == 1e-3 and c.duration == 10.0 and c.n_samples == 10001
        assert c.disturbance is None and c.noise is None
        assert c.params.payload == c.payload


def test_disturbed_variant():
    cases = paper_cases(variant="disturbed")
    assert all(c.noise is not None and c.noise.std > 0 for c in cases.values())
    assert len({c.noise.seed for c in cases.values()}) == 4
    with pytest.raises(ValueError, match="variant"):
        paper_cases(variant="windy")


def test_replace_payload_keeps_params_consistent():
    c = paper_cases()[2]
    d = dataclasses.replace(c, payload=650.0)
    assert d.payload == 650.0 and d.params.payload == 650.0
    assert d.params.car_total_mass == 1650.0
    assert c.params.payload == 325.0                     # the original is untouched


@pytest.mark.parametrize("kw, match", [
    ({"h": 0.0}, r"h must be in \(0, 0.01\] s, got 0.0"),
    ({"h": -1e-3}, r"h must be in \(0, 0.01\] s"),
    ({"h": 0.011}, r"h must be in \(0, 0.01\] s"),
    ({"duration": 0.0}, r"duration must be in \(0, 3600\] s"),
    ({"payload": -1.0}, r"payload must be in \[0, 2000\] kg, got -1.0"),
    ({"payload": 2500.0}, r"payload must be in \[0, 2000\] kg"),
    ({"name": ""}, "name must be a non-empty string"),
    ({"profile": "express"}, "express"),
    ({"profile": 3.0}, "profile must be"),
    ({"noise": 0.01}, "noise must be a Noise"),
    ({"disturbance": "step"}, "disturbance must be a Disturbance"),
    ({"params": {"car_mass": 1}}, "params must be an ElevatorParams"),
])
def test_case_validation_names_field_unit_and_range(kw, match):
    with pytest.raises(ValueError, match=match):
        Case(**kw)


def test_h_at_the_limit_is_allowed():
    assert Case(h=0.01).n_samples == 1001


@pytest.mark.parametrize("kw, match", [
    ({"kind": "gust"}, "disturbance kind must be one of"),
    ({"kind": "pulse", "width": 0.0}, r"disturbance width must be in \(0, inf\) s"),
    ({"kind": "sine", "frequency": 1e4}, r"disturbance frequency must be in \[0, 500\] Hz"),
    ({"kind": "step", "amplitude": float("nan")}, "disturbance amplitude"),
])
def test_disturbance_validation(kw, match):
    with pytest.raises(ValueError, match=match):
        Disturbance(**kw)


def test_disturbance_shapes():
    t = np.array([0.0, 1.0, 1.25, 2.0])
    assert Disturbance("step", 10.0, start=1.0).torque(t).tolist() == [0, 10, 10, 10]
    assert Disturbance("pulse", 10.0, start=1.0, width=0.5).torque(t).tolist() == [0, 10, 10, 0]
    sine = Disturbance("sine", 10.0, start=1.0, frequency=1.0).torque(t)
    assert sine[2] == pytest.approx(10.0) and sine[0] == 0.0
    assert not Disturbance().active and np.all(Disturbance().torque(t) == 0)


def test_noise_validation_and_seed():
    with pytest.raises(ValueError, match=r"noise std must be in \[0, 1\] m/s"):
        Noise(-0.1)
    with pytest.raises(ValueError, match="noise seed"):
        Noise(0.1, seed=-2)
    assert np.array_equal(Noise(0.1, 4).sample(10), Noise(0.1, 4).sample(10))
    assert not np.array_equal(Noise(0.1, 4).sample(10), Noise(0.1, 5).sample(10))


def test_example_toml_loads():
    cases = load_cases(files("elevator_analysis") / "data" / "example_cases.toml")
    assert list(cases) == ["light-comfort", "full-fast", "gusty", "short-hop"]
    assert cases["light-comfort"].payload == 130.0
    assert cases["gusty"].disturbance.kind == "pulse" and cases["gusty"].noise.seed == 7
    assert cases["short-hop"].profile.distance == pytest.approx(3.2)
    assert cases["short-hop"].duration == 8.0


@pytest.mark.parametrize("body, match", [
    ("[cases.a]\nh = 0.05\n", r"\[cases.a\] h must be in \(0, 0.01\] s, got 0.05"),
    ("[cases.a]\npayload = -5\n", r"\[cases.a\] payload must be in \[0, 2000\] kg"),
    ("[cases.a]\npayload = 'heavy'\n", r"\[cases.a\] payload must be a number"),
    ("[cases.a]\nspeed = 2\n", r"\[cases.a\] unknown key 'speed'"),
    ("[cases.a]\nprofile = 'express'\n", r"\[cases.a\] profile: "),
    ("[cases.a]\nprofile = { distance = 3.0 }\n", r"\[cases.a\] profile: profile table needs"),
    ("[cases.a]\npassengers = 2.5\n", r"\[cases.a\] passengers must be a whole number"),
    ("[cases.a]\npayload = 1\npassengers = 2\n", r"\[cases.a\] give payload or passengers"),
    ("[cases.a]\nnoise = { std = 0.1, seeds = 3 }\n", r"\[cases.a\] noise.seeds: unknown key"),
    ("[cases.a]\nnoise = { std = -1.0 }\n", r"\[cases.a\] noise: noise std must be in"),
    ("[cases.a]\ndisturbance = { kind = 'gust' }\n", r"\[cases.a\] disturbance: "),
    ("[cases.a]\ndisturbance = 5\n", r"\[cases.a\] disturbance must be a table"),
    ("[elevator]\nsheave_radius = -1.0\n[cases.a]\n", r"\[elevator\] sheave_radius"),
    ("[elevator]\ncar_mass = 1000.0\n", "no \\[cases\\] table"),
    ("[cases]\n", r"\[cases\] must be a non-empty table"),
    ("[cases.a\n", "invalid TOML"),
])
def test_toml_errors_name_the_key(tmp_path, body, match):
    path = tmp_path / "c.toml"
    path.write_text(body)
    with pytest.raises(ValueError, match=match) as err:
        load_cases(path)
    assert str(path) in str(err.value)


def test_missing_file():
    with pytest.raises(ValueError, match="not found"):
        load_cases("/nonexistent/cases.toml")


def test_elevator_table_applies_to_the_cases(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[elevator]\nsheave_inertia = 30.0\n[cases.x]\npassengers = 3\n")
    c = load_cases(path)["x"]
    assert c.params.sheave_inertia == 30.0 and c.payload == 195.0


def test_cases_from_mapping_defaults():
    cases = cases_from_mapping({"a": {}}, params=ElevatorParams())
    assert cases["a"].payload == 0.0 and cases["a"].profile.name == "paper comfort"


@pytest.mark.parametrize("kw, fragment", [
    ({"payload": True}, "payload must be a number"),
    ({"h": "0.001"}, "h must be a number"),
    ({"profile": {"distance": 61.5, "v_max": 2.5, "a_max": 1.0, "j_max": 1.0},
      "duration": 40.0}, "more than the elevator's travel of 60 m"),
])
def test_case_rejects_wrong_types_and_trips_beyond_the_travel(kw, fragment):
    from elevator_analysis.simulation.cases import Case

    with pytest.raises(ValueError, match=fragment):
        Case(**kw)
