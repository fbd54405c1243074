"""Information levels: every controller at a level gets the same nominal model and the same
feed-forward torque, written once; the level is chosen in Python, TOML and the CLI, and a
shipped front point runs at the level it was tuned at."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from elevator_analysis.cli import main
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.fronts import load_fronts, shipped_fronts_path
from elevator_analysis.controllers.information import LEVELS, nominal_model
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.simulation.cases import Case
from elevator_analysis.simulation.drive import Drive
from elevator_analysis.simulation.simulator import compare, simulate, simulate_batch

ROOT = Path(__file__).resolve().parents[1]
P = ElevatorParams()
G, R = 9.81, P.sheave_radius


def _torque(m: float) -> float:
    """``T_g`` [N·m] of the nominal elevator with payload ``m`` [kg], written out."""
    return (1000.0 + m - 1800.0) * G * R


@pytest.mark.parametrize("level", LEVELS)
def test_every_law_commands_the_levels_gravity_torque_at_brake_release(level):
    # at the first sample the error is 0 (car at rest, v_ref = 0) and a_ref = 0, so every
    # term of every law's acceleration command is a product with 0: acc is exactly 0 and
    # u = (J_n/R)·0 + T_g,n. The comparison is exact; pytest.approx(rel=1e-12) only allows
    # the hand formula's own rounding in another order of its sum.
    drive = Drive(load_weighing_error=0.05)           # an ideal drive that weighs 80 kg heavy
    cases = [Case(f"m{m:g}", payload=m, h=1e-3, duration=0.01, drive=drive)
             for m in (0.0, 325.0, 1300.0)]
    want = {"paper": [0.0] * 3, "nominal": [_torque(300.0)] * 3,
            "weighing": [_torque(m + 80.0) for m in (0.0, 325.0, 1300.0)]}[level]
    for name in CONTROLLER_NAMES:
        c = controller(name, information=level, design_payload=300.0)
        assert c.information == level
        batch = simulate_batch(cases, c, ride=False)
        first = [float(r.torque[0]) for r in batch]
        assert first == pytest.approx(want, rel=1e-12, abs=1e-12), name


def test_the_nominal_model_is_the_reflected_inertia_and_gravity_of_the_design_payload():
    # J_eq = J + R²(m_car + m_d + m_cwt), rope masses lumped at the start position (a third
    # of each rope's mass to its end, (2/3) of both to the sheave), written out by hand
    mu = 2.1
    p = ElevatorParams(rope_linear_mass=mu)
    m = nominal_model(p, "nominal", 500.0, None, 1)
    L1, L2 = 5.0, 65.0
    J = 25.0 + R * R * (2.0 / 3.0) * mu * (L1 + L2)
    masses = (1000.0 + mu * L2 / 3.0) + 500.0 + (1800.0 + mu * L1 / 3.0)
    J_n = J + R * R * masses
    # 1e-12 relative: the same sums in another order
    assert m.inv_b[0] == pytest.approx(J_n / R, rel=1e-12)
    assert m.b[0] == pytest.approx(R / J_n, rel=1e-12)
    assert m.a[0] == pytest.approx(8.0 / J_n, rel=1e-12)
    assert m.gravity[0] == pytest.approx(float(p.with_payload(500.0).gravity_torque_at(0.0)),
                                         rel=1e-12)
    paper = nominal_model(p, "paper", 500.0, None, 1)
    assert (paper.inv_b[0], paper.gravity[0]) == (1.0 / p.control_gain, 0.0)


@pytest.mark.parametrize("level", ["nominal", "weighing"])
def test_the_observer_runs_on_the_levels_model_and_the_applied_torque_minus_gravity(level):
    # an observer of the same level stepped offline on the logged measurement and applied
    # torque reproduces the simulator's estimate bit for bit: same a, b, fed u − T_g,n
    case = Case("x", payload=650.0, h=2e-3, duration=0.5, drive=Drive(load_weighing_error=-0.1))
    c = controller("fosmc-obs", information=level)
    r = simulate(case, c, ride=False)
    obs = FASMO(c.observer.gains, information=level)
    obs.reset(1, 2e-3, cases=[case])
    d = [obs.step(r.v_meas[0:1], np.zeros(1))[0]]
    for k in range(1, r.t.size):
        d.append(obs.step(r.v_meas[k:k + 1], r.torque[k - 1:k])[0])
    assert np.array_equal(np.array(d), r.d_hat)
    # and d_true is the disturbance on that model: a_sheave − (−a v + b (u − T_g,n))
    model = c.nominal_model([case])
    want = (r.v_sheave * model.a[0] + r.a_sheave) - model.b[0] * (r.torque - model.gravity[0])
    assert np.array_equal(want, r.d_true)


def test_the_information_is_stated_and_bad_levels_are_refused():
    c = controller("pismc", information="nominal", design_payload=640.0)
    assert "information='nominal', design_payload=640 kg" in repr(c)
    r = simulate(Case("x", h=2e-3, duration=0.2), c, ride=False)
    assert r.settings["information"] == {"level": "nominal", "design_payload": 640.0}
    with pytest.raises(ValueError, match=r"information must be one of \['paper', 'nominal', "
                                         r"'weighing'\], got 'full'"):
        controller("pi", information="full")
    with pytest.raises(ValueError, match=r"design_payload must be in \[0, 2000\] kg"):
        controller("pi", information="nominal", design_payload=-1.0)
    with pytest.raises(ValueError, match="observer's information must be the controller's"):
        from elevator_analysis.controllers.speed import FOSMC

        FOSMC(observer=FASMO(information="weighing"), information="paper")
    with pytest.raises(ValueError, match="information applies to the controllers"):
        compare(controllers={"pi": controller("pi")}, information="nominal")


def test_weighing_takes_each_runs_weighed_payload_from_its_case():
    cases = [Case("a", payload=325.0, drive=Drive(load_weighing_error=0.05)),
             Case("b", payload=325.0)]
    model = controller("pi", information="weighing").nominal_model(cases)
    assert model.gravity.tolist() == pytest.approx([_torque(405.0), _torque(325.0)],
                                                   rel=1e-12)   # another order of the sum
    assert controller("pi", information="nominal").nominal_model(cases).gravity.tolist() == \
        [0.0, 0.0]                                     # the design payload, 800 kg: balanced


def test_a_front_point_runs_at_the_level_its_file_states():
    for level in ("paper", "nominal", "weighing"):
        path = shipped_fronts_path(level)
        fronts = load_fronts(path)
        assert fronts["settings"]["information"] == level
        for name, entry in fronts["controllers"].items():
            if entry["front"]:
                assert controller(name, gains=path, point=0).information == level
    name = next(n for n, e in load_fronts(shipped_fronts_path("weighing"))["controllers"].items()
                if e["front"])
    # the gains hold at the file's level only: another level is refused, naming both
    with pytest.raises(ValueError, match=r"information='paper'.*'weighing'"):
        controller(name, gains=shipped_fronts_path("weighing"), point=0, information="paper")


def test_toml_controllers_table_and_its_errors(tmp_path):
    from elevator_analysis.config import load_config, load_controller_settings

    good = tmp_path / "c.toml"
    good.write_text('[cases.a]\npayload = 325.0\n[controllers]\ninformation = "weighing"\n'
                    'design_payload = 600.0\n')
    assert load_controller_settings(good) == {"information": "weighing",
                                              "design_payload": 600.0}
    for body, words in (('information = "full"', r"\[controllers\] information must be one "
                                                 r"of \['paper', 'nominal', 'weighing'\]"),
                        ("design_payload = -3.0", r"\[controllers\] design_payload must be "
                                                  r"in \[0, 2000\] kg"),
                        ("level = 2", r"\[controllers\] unknown key 'level'")):
        bad = tmp_path / "bad.toml"
        bad.write_text(f"[cases.a]\npayload = 325.0\n[controllers]\n{body}\n")
        with pytest.raises(ValueError, match=f"{bad}: " + words):
            load_controller_settings(bad)
    with pytest.raises(ValueError, match="unknown key 'controllers'"):
        load_config(good)                # a report configuration has no [controllers]


def test_cli_information_on_simulate_compare_and_sweep(capsys, tmp_path):
    args = ["simulate", "--case", "1", "--controller", "pi", "--h", "0.005", "--json"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["information"]["level"] == "paper"
    assert main(args + ["--information", "weighing"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["information"] == {"level": "weighing", "design_payload": 800.0}
    cases = tmp_path / "c.toml"
    cases.write_text('[cases.a]\npayload = 325.0\nduration = 1.0\n[controllers]\n'
                     'information = "nominal"\n')
    assert main(["simulate", "--cases", str(cases), "--case", "a", "--controller", "pismc",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["information"]["level"] == "nominal"
    assert main(["compare", "--h", "0.005", "--information", "nominal", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["results"]
    out_csv = tmp_path / "s.csv"
    assert main(["sweep", "--runs", "2", "--controller", "pi", "--duration", "0.2",
                 "--information", "weighing", "--workers", "1", "--quiet",
                 "--out", str(out_csv)]) == 0
    meta = json.loads(Path(str(out_csv) + ".meta.json").read_text())
    assert meta["information"] == {"pi": "weighing"}


@pytest.mark.parametrize("command", [["simulate", "--case", "1", "--controller", "pi"],
                                     ["compare"], ["sweep", "--runs", "2"]])
def test_cli_unknown_level_is_one_line_and_exit_2(command, tmp_path):
    p = subprocess.run([sys.executable, "-m", "elevator_analysis", *command, "--information",
                        "full"], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "full" in lines[0] and "weighing" in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_levels_change_what_the_laws_do_and_paper_is_the_default():
    case = dataclasses.replace(Case("x", payload=1300.0, h=2e-3, duration=1.0))
    for name in CONTROLLER_NAMES:
        torques = {lv: simulate(case, controller(name, information=lv), ride=False).torque
                   for lv in LEVELS}
        assert np.array_equal(simulate(case, controller(name), ride=False).torque,
                              torques["paper"])
        assert not np.array_equal(torques["paper"], torques["nominal"]), name
        assert not np.array_equal(torques["nominal"], torques["weighing"]), name
