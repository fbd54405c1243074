"""``--config FILE`` on every command that analyses an elevator: the output is about the
configured elevator, and a bad file is the same one-line message everywhere.

The command list comes from the parser itself (``build_parser``): a command added without
an entry in ``RUNS`` (and so without a check that it reads ``--config``) fails
``test_every_command_is_checked_with_a_configured_elevator``.
"""

from __future__ import annotations

import json

import pytest

from elevator_analysis.cli import build_parser, main

# a small elevator: 1000 kg car, 630 kg rated, 1250 kg counterweight, R = 0.20 m, 1.6 m/s
SMALL = """\
[elevator]
car_mass = 1000.0
rated_load = 630.0
counterweight_mass = 1250.0
sheave_radius = 0.20

[trip]
rated_speed = 1.6
"""


def _report_number(out: str) -> float:
    """The car-side rope mode of the empty car in the report's metrics.json."""
    from pathlib import Path

    html = Path(out.strip().splitlines()[-1])
    metrics = json.loads((html.parent / "metrics.json").read_text())
    return metrics["model"]["metrics"]["car_mode_hz_empty_bottom"]


def _mode(out: str) -> float:
    return next(m["frequency_hz"] for m in json.loads(out)["modes"]
                if m["name"] == "car-side rope")


# command line -> (further arguments, with {tmp} for a scratch folder; the number of its
# output that depends on the elevator). The first word is the command; every command
# appears at least once. Cheap settings: the numbers only have to differ between two
# elevators.
RUNS = {
    "modal": (["--json"], _mode),
    "optimize-profile": (["--json"], lambda out: json.loads(out)["duration"]),
    # the rope-flexible trip: the small elevator's empty car and ropes are the nominal's
    # (1000 kg on the same EA), so what moves its optimum is the trip's 1.6 m/s
    "optimize-profile --flexible": (["--intervals", "100", "--json"],
                                    lambda out: json.loads(out)["duration"]),
    "simulate": (["--case", "4", "--controller", "pi", "--h", "0.005", "--json"],
                 lambda out: json.loads(out)["case"]["payload"]),
    "compare": (["--h", "0.005", "--json"],
                lambda out: json.loads(out)["results"][-1]["peak_torque"]),
    "bounds": (["--lyapunov-starts", "0", "--json"],
               lambda out: json.loads(out)["d_max"]),
    "fixed-time": (["--quick", "--json"], lambda out: json.loads(out)["design_d_max"]),
    "sweep": (["--runs", "1", "--workers", "1", "--quiet", "--controller", "pi",
               "--out", "{tmp}/sweep.csv", "--json"],
              lambda out: json.loads(out)["controllers"]["pi"]["peak_torque"]["max"]),
    "tune": (["--controller", "pi", "--budget", "20", "--duration", "2", "--h", "0.005",
              "--quiet", "--out", "{tmp}/gains.json", "--json"],
             lambda out: json.loads(out)["controllers"]["pi"]["objective_before"]),
    "report": (["--quick", "--section", "model", "--out", "{tmp}/report"], _report_number),
    # the base elevator of the fit: the fields not fitted are the configured ones
    "identify": (["{tmp}/ride.csv", "--fit", "sheave_inertia", "--drive", "ideal", "--json"],
                 lambda out: json.loads(out)["params"]["sheave_radius"]),
}
SLOW = {"report", "fixed-time", "optimize-profile --flexible", "identify"}


def _write_ride_log(path, config=None) -> None:
    """A 3 s logged ride (the log identify reads) of the nominal or a configured elevator."""
    import elevator_analysis as ea
    from elevator_analysis.config import load_config

    params = ea.ElevatorParams() if config is None else load_config(config)["params"]
    run = ea.simulate(ea.Case("r", duration=3.0, params=params),
                      ea.controller("pi", information="weighing"))
    ea.RideLog.from_result(run).to_csv(path)


def _commands() -> set[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return set(sub.choices)


def _option_strings(command: str) -> set[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return {s for a in sub.choices[command]._actions for s in a.option_strings}


def test_every_command_is_checked_with_a_configured_elevator():
    assert _commands() == {line.split()[0] for line in RUNS}
    for command in _commands():
        assert "--config" in _option_strings(command), command


def _run(capsys, argv) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("command", [pytest.param(c, marks=pytest.mark.slow) if c in SLOW
                                     else c for c in RUNS])
def test_the_output_is_about_the_configured_elevator(command, tmp_path, capsys):
    cfg = tmp_path / "small.toml"
    cfg.write_text(SMALL)
    args, number = RUNS[command]
    command, *first = command.split()
    args = [a.replace("{tmp}", str(tmp_path / "nominal")) for a in first + args]
    for folder in ("nominal", "small"):
        (tmp_path / folder).mkdir()
        if command == "identify":                        # each run's log of its elevator
            _write_ride_log(tmp_path / folder / "ride.csv", None if folder == "nominal"
                            else cfg)
    code, out, err = _run(capsys, [command, *args])
    assert code == 0, err
    nominal = number(out)
    args = [a.replace(str(tmp_path / "nominal"), str(tmp_path / "small")) for a in args]
    code, out, err = _run(capsys, [command, *args, "--config", str(cfg)])
    assert code == 0, err
    mine = number(out)
    # the two elevators differ in masses, radius and speed by 20-60 %: any number that
    # follows the elevator moves by far more than 1 %
    assert abs(mine - nominal) > 0.01 * abs(nominal), (command, mine, nominal)


@pytest.mark.parametrize("text, fragments", [
    ("[elevator]\nsheave_radious = 0.2\n",
     ["[elevator] unknown key 'sheave_radious'", "did you mean 'sheave_radius'?"]),
    ("[elevatr]\ncar_mass = 900.0\n", ["unknown key 'elevatr'", "did you mean 'elevator'?"]),
    ("[trip]\nrated_sped = 1.6\n", ["[trip] unknown key 'rated_sped'",
                                    "did you mean 'rated_speed'?"]),
    ("[trip]\nrated_speed = 0.0\n", ["[trip] rated_speed must be in [0.001, 50] m/s"]),
    ("[elevator]\nsheave_radius = -1\n", ["[elevator] sheave_radius must be in (0, 5] m"]),
    ("[cases.a]\nprofil = \"fast\"\n", ["[cases.a] unknown key 'profil'",
                                        "did you mean 'profile'?"]),
    ("[cases.a]\nnoise = { std = 0.001, sed = 3 }\n", ["[cases.a] noise.sed: unknown key",
                                                      "did you mean 'seed'?"]),
])
def test_a_bad_configuration_is_one_line_naming_file_table_and_key_on_every_command(
        text, fragments, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    for line, (args, _) in RUNS.items():
        command, *first = line.split()
        args = [a.replace("{tmp}", str(tmp_path)) for a in first + args]
        code, out, err = _run(capsys, [command, *args, "--config", str(cfg)])
        assert code == 2, (command, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("elevator-analysis: error: "), \
            (command, err)
        assert str(cfg) in lines[0] and all(f in lines[0] for f in fragments), (command, err)
        assert not out, command


def test_a_missing_configuration_file_is_one_line_on_every_command(tmp_path, capsys):
    for line, (args, _) in RUNS.items():
        command, *first = line.split()
        args = [a.replace("{tmp}", str(tmp_path)) for a in first + args]
        code, _, err = _run(capsys, [command, *args, "--config", str(tmp_path / "no.toml")])
        assert code == 2 and len(err.strip().splitlines()) == 1, (command, err)
        assert "no.toml" in err and "not found" in err, (command, err)


def test_a_cases_file_and_a_configuration_may_not_both_set_the_elevator(tmp_path, capsys):
    cfg = tmp_path / "small.toml"
    cfg.write_text(SMALL)
    cases = tmp_path / "cases.toml"
    cases.write_text("[elevator]\ncar_mass = 900.0\n[cases.a]\npayload = 100.0\n")
    code, _, err = _run(capsys, ["simulate", "--cases", str(cases), "--case", "a",
                                 "--controller", "pi", "--config", str(cfg)])
    assert code == 2 and "has its own [elevator]" in err and "keep one" in err


def test_a_cases_file_runs_on_the_configured_elevator_and_trip(tmp_path, capsys):
    cfg = tmp_path / "small.toml"
    cfg.write_text(SMALL)
    cases = tmp_path / "cases.toml"
    cases.write_text("[cases.a]\npayload = 100.0\nprofile = \"fast\"\nh = 0.005\n")
    code, out, err = _run(capsys, ["simulate", "--cases", str(cases), "--case", "a",
                                   "--controller", "pi", "--config", str(cfg), "--json"])
    assert code == 0, err
    case = json.loads(out)["case"]
    # the fast trip of a 1.6 m/s comfort trip, and the trip's run duration
    assert case["profile"] == "fast trip" and case["duration"] == 12.5


def test_a_sweep_judges_by_the_configured_spec_and_a_flag_overrides_one_limit(tmp_path,
                                                                             capsys):
    # a rim-speed RMSE limit of 0 m/s: every run is out of spec; the flag lifts it again
    cfg = tmp_path / "strict.toml"
    cfg.write_text("[spec]\nmax_rmse = 0.0\nmax_rollback = 0.5\n")
    base = ["sweep", "--runs", "2", "--workers", "1", "--quiet", "--controller", "pi",
            "--h", "0.005", "--duration", "2", "--config", str(cfg), "--json"]
    code, out, err = _run(capsys, [*base, "--out", str(tmp_path / "a.csv")])
    assert code == 0, err
    summary = json.loads(out)
    assert summary["spec"]["max_rmse"] == 0.0 and summary["spec"]["max_rollback"] == 0.5
    assert summary["controllers"]["pi"]["out_of_spec_rate"] == 1.0
    code, out, err = _run(capsys, [*base, "--out", str(tmp_path / "b.csv"),
                                   "--spec-max-rmse", "inf"])
    assert code == 0, err
    summary = json.loads(out)
    assert summary["spec"]["max_rmse"] is None          # JSON's null: no limit (inf)
    assert summary["spec"]["max_rollback"] == 0.5
