"""``elevator-analysis modal``: output shapes, exit codes, one-line errors."""

import json
import subprocess
import sys

import pytest

from elevator_analysis.cli import main


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def _modes_by_name(doc):
    return {m["name"]: m for m in doc["modes"]}


def test_modal_json_shape(capsys):
    code, out, err = _run(["modal", "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert set(doc) >= {"modes"} and isinstance(doc["modes"], list)
    for m in doc["modes"]:
        assert {"name", "frequency_hz", "damping_ratio"} <= set(m)
        assert isinstance(m["frequency_hz"], float)
    assert doc["model"] == "coupled" and doc["payload"] == 0.0 and doc["position"] == 0.0
    assert set(_modes_by_name(doc)) == {"rigid body", "friction", "car-side rope",
                                        "counterweight-side rope"}


def test_modal_options_reach_the_model(capsys):
    _, out, _ = _run(["modal", "--json", "--payload", "1600", "--position", "30",
                      "--model", "paper"], capsys)
    doc = json.loads(out)
    assert (doc["payload"], doc["position"], doc["model"]) == (1600.0, 30.0, "paper")
    car = _modes_by_name(doc)["car-side rope"]
    # paper model: held sheave, sqrt(k2/m_car) with k2 = 3.8e7/35 N/m, m_car = 2600 kg
    assert car["frequency_hz"] == pytest.approx((3.8e7 / 35 / 2600) ** 0.5 / 6.283185307179586,
                                                rel=1e-9)


def test_modal_table_text(capsys):
    code, out, _ = _run(["modal"], capsys)
    assert code == 0
    assert "car-side rope" in out and "f_n [Hz]" in out
    assert "4.529" in out


@pytest.mark.parametrize("argv", [
    ["modal", "--payload", "-1"],
    ["modal", "--payload", "abc"],
    ["modal", "--position", "nan"],
    ["modal", "--model", "exact"],
])
def test_bad_arguments_exit_2_from_argparse(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize(("argv", "words"), [
    (["modal", "--position", "61"], ["car_position", "[0, 60] m"]),
    (["modal", "--payload", "2500"], ["payload", "[0, 2000] kg"]),
])
def test_out_of_range_values_are_one_line_errors(argv, words, capsys):
    code, out, err = _run(argv, capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


@pytest.mark.slow
def test_modal_json_in_a_subprocess_gives_the_car_mode_near_4_5_hz():
    res = subprocess.run([sys.executable, "-m", "elevator_analysis", "modal", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    car = _modes_by_name(json.loads(res.stdout))["car-side rope"]
    # the nominal elevator's car mode is "near 4.5 Hz" (2 significant digits; docs: theory/model,
    # The nominal elevator); the model gives 4.53 Hz
    assert car["frequency_hz"] == pytest.approx(4.5, abs=0.05)


def test_subprocess_bad_position_is_one_line():
    res = subprocess.run([sys.executable, "-m", "elevator_analysis", "modal", "--position",
                          "-3"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
