"""The TOML configuration: valid files load; every invalid key or value names itself."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from elevator_analysis.config import load_config, parse_config
from elevator_analysis.model.params import ElevatorParams

ROOT = Path(__file__).resolve().parents[1]


def test_empty_config_gives_the_nominal_elevator():
    cfg = parse_config({})
    assert cfg["params"] == ElevatorParams()
    assert cfg["cases"] is None


def test_elevator_table_sets_fields(tmp_path):
    p = tmp_path / "e.toml"
    p.write_text("[elevator]\ncar_mass = 1200\ncounterweight_mass = 2000\n")
    cfg = load_config(p)
    assert cfg["params"].car_mass == 1200.0
    assert cfg["params"].counterweight_mass == 2000.0


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("[elevator]\ncar_mas = 1200\n", "unknown key 'car_mas'"),
        ("[elevator]\nsheave_radius = -1\n", "[elevator] sheave_radius must be in (0, 5] m"),
        ("[elevator]\nsheave_radius = 'big'\n", "sheave_radius must be a number"),
        ("[elevatr]\n", "unknown key 'elevatr'"),
        ("[report]\nquick = 1\n", "quick must be a bool"),
        ("[report]\nsections = ['model', 'nope']\n", "unknown section(s) ['nope']"),
        ("[elevator\n", "invalid TOML"),
    ],
)
def test_invalid_config_names_the_key(tmp_path, text, fragment):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError) as err:
        load_config(p)
    assert fragment in str(err.value)
    assert str(p) in str(err.value)


def test_missing_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_config(tmp_path / "nope.toml")


@pytest.mark.slow
def test_shipped_example_config_is_valid():
    examples = sorted((ROOT / "examples").glob("*.toml"))
    assert examples, "the repo ships an example configuration"
    for path in examples:
        cfg = load_config(path)
        assert isinstance(cfg["params"], ElevatorParams)


def test_cases_table_builds_cases_on_the_configured_elevator():
    cfg = parse_config({
        "elevator": {"car_mass": 1200.0, "counterweight_mass": 2000.0},
        "cases": {"a": {"payload": 100.0, "profile": "comfort"}},
    })
    case = cfg["cases"]["a"]
    assert case.payload == 100.0
    assert case.params.car_mass == 1200.0


def test_bad_case_key_is_named():
    with pytest.raises(ValueError, match=r"cases\.a"):
        parse_config({"cases": {"a": {"h": 0.5}}})


@pytest.mark.parametrize(
    "table, fragment",
    [
        ({"runs": 0}, "runs must be in [1, 1000000]"),
        ({"runs": 10**12}, "runs must be in [1, 1000000]"),         # far past the limit
        ({"runs": 2.5}, "runs must be an integer"),
        ({"h": 0.5}, "h must be in (0, 0.01] s"),
        ({"walkers": 3}, "unknown key 'walkers'"),
    ],
)
def test_bad_robustness_table_names_the_key(table, fragment):
    with pytest.raises(ValueError) as err:
        parse_config({"robustness": table})
    assert fragment in str(err.value) and "[robustness]" in str(err.value)


def test_robustness_table_is_passed_through():
    cfg = parse_config({"robustness": {"runs": 10, "h": 0.002}})
    assert cfg["robustness"] == {"runs": 10, "h": 0.002}


def test_paper_cases_keep_their_share_of_the_rated_load_on_another_elevator():
    from elevator_analysis.simulation.cases import paper_cases

    small = ElevatorParams(car_mass=800.0, rated_load=1000.0, counterweight_mass=1300.0)
    cases = paper_cases(params=small)
    # 325 kg and 1300 kg are 13/64 and 13/16 of the nominal 1600 kg: exact in binary
    assert [cases[k].payload for k in (1, 2, 3, 4)] == [0.0, 203.125, 203.125, 812.5]
    assert [c.name for c in cases.values()] == ["case1", "case2", "case3", "case4"]
    assert [c.payload for c in paper_cases().values()] == [0.0, 325.0, 325.0, 1300.0]


@pytest.mark.slow
def test_designed_controllers_follow_the_configured_elevator():
    from elevator_analysis.controllers.factory import controller, designed_controllers
    from elevator_analysis.controllers.gains import design_gains
    from elevator_analysis.robustness.distributions import Uncertainty

    nominal = designed_controllers(ElevatorParams().with_payload(325.0))
    for name, c in nominal.items():
        assert c.gains == controller(name).gains and c.design == ElevatorParams()
    other = ElevatorParams(sheave_inertia=18.0, sheave_radius=0.24)
    designed = designed_controllers(other)
    gs = design_gains(other)
    for name, c in designed.items():
        assert c.design == other and c.gains == gs[name]["gains"]
    assert Uncertainty.around(ElevatorParams()) == Uncertainty()
    assert Uncertainty.around(other).sheave_inertia.args[0] == 18.0


@pytest.mark.slow
def test_shipped_example_configuration_builds_the_whole_quick_report(tmp_path, capsys):
    from elevator_analysis.cli import main

    code = main(["report", "--config", str(ROOT / "examples" / "my_elevator.toml"), "--quick",
                 "--out", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["meta"]["params"]["sheave_inertia"] == 18.0
    user = metrics["comparison"]["metrics"]["user_cases"]
    assert {r["case"] for r in user} == {"empty-comfort", "half-load", "full-noisy"}


def test_spec_table_sets_the_limits_and_the_rest_keep_their_defaults():
    import elevator_analysis as ea

    cfg = parse_config({"spec": {"max_rmse": 0.01, "max_rollback": 0}})
    assert cfg["spec"] == ea.Spec(max_rmse=0.01, max_rollback=0.0)
    assert parse_config({})["spec"] == ea.Spec()


@pytest.mark.parametrize("table, fragment", [
    ({"max_rmse": -0.005}, "max_rmse must be a number in [0, inf] m/s"),
    ({"max_saturated_fraction": 2}, "max_saturated_fraction must be a number in [0, 1] -"),
    ({"max_jerk": 1.0}, "unknown key 'max_jerk'"),
])
def test_bad_spec_table_names_the_key_unit_and_range(table, fragment):
    with pytest.raises(ValueError) as err:
        parse_config({"spec": table})
    assert fragment in str(err.value) and "[spec]" in str(err.value)
