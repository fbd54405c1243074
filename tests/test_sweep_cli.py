"""Error paths of ``elevator-analysis sweep`` / ``tune``: one line on stderr, exit status 2.

All of these fail before any simulation runs, so they need no simulator.
"""

from __future__ import annotations

import time

import pytest

from elevator_analysis.cli import main


def _one_line_error(capsys, argv, match):
    try:
        code = main(argv)
    except SystemExit as exc:          # argparse type errors exit through the parser
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert match in err, err
    return err


@pytest.mark.parametrize("argv, match", [
    (["sweep", "--runs", "0"], "must be in [1, 1000000]"),
    (["sweep", "--runs", "-5"], "must be in [1, 1000000]"),
    (["sweep", "--runs", "3", "--controller", "lqr"], "unknown controller 'lqr'"),
    (["sweep", "--runs", "3", "--dist", "payload=weird(1,2)"], "payload"),
    (["sweep", "--runs", "3", "--dist", "mass=uniform(1,2)"], "unknown uncertain parameter"),
    (["sweep", "--runs", "3", "--dist", "payload"], "KEY=DIST"),
    (["sweep", "--runs", "3", "--workers", "0"], "must be in [1, 512]"),
    (["tune", "--controller", "lqr"], "unknown controller 'lqr'"),
    (["tune", "--budget", "0"], "must be in [1, 100000]"),
    (["sweep", "--runs", "3", "--spec-max-rmse", "-0.001"],
     "--spec-max-rmse: must be a number in [0, inf] m/s"),
    (["sweep", "--runs", "3", "--spec-max-saturated-fraction", "2"],
     "--spec-max-saturated-fraction: must be a number in [0, 1] -"),
    (["sweep", "--runs", "3", "--spec-max-rollback", "nan"], "--spec-max-rollback"),
])
def test_bad_input_is_one_line(capsys, tmp_path, argv, match):
    _one_line_error(capsys, [*argv, "--out", str(tmp_path / "x.csv")], match)


def test_argparse_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", "--runs", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "must be in [1, 1000000]" in err


def test_unreachable_scheduler_fails_quickly(capsys, tmp_path):
    t0 = time.perf_counter()
    err = _one_line_error(capsys, ["sweep", "--runs", "2", "--scheduler", "tcp://127.0.0.1:1",
                                   "--timeout", "1", "--quiet", "--out",
                                   str(tmp_path / "x.csv")], "cannot reach the Dask scheduler")
    assert "127.0.0.1:1" in err
    # not a timing assert on speed, only that the 1 s timeout was honoured (generous bound
    # for a loaded 2-core CI machine)
    assert time.perf_counter() - t0 < 30


def test_workers_with_remote_scheduler_is_refused(capsys, tmp_path):
    _one_line_error(capsys, ["sweep", "--runs", "2", "--workers", "2", "--scheduler",
                             "tcp://127.0.0.1:1", "--out", str(tmp_path / "x.csv")],
                    "--workers applies")


def test_missing_dask_is_a_one_line_hint(capsys, tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "dask", None)          # import dask -> ImportError
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    _one_line_error(capsys, ["sweep", "--runs", "2", "--scheduler", "local", "--out",
                             str(tmp_path / "x.csv")], "pip install 'elevator-analysis[dask]'")


def test_unreachable_scheduler_leaves_an_existing_results_file_alone(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "victim.csv"
    out.write_text("keep me\n")
    proc = subprocess.run([sys.executable, "-m", "elevator_analysis", "sweep", "--runs", "2",
                           "--scheduler", "tcp://127.0.0.1:1", "--timeout", "1",
                           "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert out.read_text() == "keep me\n"


def test_distribution_outside_the_elevator_fails_before_any_run():
    import pytest

    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep import SweepSpec, check_support

    spec = SweepSpec(uncertainty=Uncertainty().with_overrides({"payload": "uniform(0, 3000)"}))
    with pytest.raises(ValueError, match="payload reaches 3000"):
        check_support(spec)


def test_uncertainty_round_trips_at_full_precision():
    from elevator_analysis.robustness.distributions import Uncertainty

    u = Uncertainty().with_overrides({"payload": "uniform(0, 1600.0001)"})
    assert Uncertainty().with_overrides(u.to_dict()) == u


def test_damaged_csv_row_names_the_file_and_line(tmp_path):
    import pytest

    from elevator_analysis.robustness.executors import read_csv_rows

    p = tmp_path / "s.csv"
    p.write_text("run,rmse\n0,0.1\n1\n2,0.3\n")
    with pytest.raises(ValueError, match=r"line 3 has 1 fields"):
        read_csv_rows(p)


def test_ctrl_c_on_a_real_sweep_keeps_whole_chunks_and_resume_completes(tmp_path):
    import csv
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "s.csv"
    cmd = [sys.executable, "-m", "elevator_analysis", "sweep", "--runs", "600",
           "--chunk-size", "20", "--workers", "2", "--controller", "pismc", "--duration", "2",
           "--h", "0.002", "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if out.exists() and sum(1 for _ in out.open()) > 1:
            break
        time.sleep(0.05)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=120)
    rows = list(csv.DictReader(out.open()))
    if proc.returncode == 130:            # interrupted: whole chunks only, nothing half-written
        assert rows and len(rows) % 20 == 0 and len(rows) < 600
    else:                                 # the machine was fast enough to finish first
        assert proc.returncode == 0 and len(rows) == 600
    subprocess.run(cmd + ["--resume"], check=True, capture_output=True)
    rows = list(csv.DictReader(out.open()))
    assert sorted(int(r["run"]) for r in rows) == list(range(600))


def test_the_summary_reports_the_out_of_spec_rate_by_the_limits_given(capsys, tmp_path):
    import json

    argv = ["sweep", "--runs", "2", "--controller", "pismc-obs", "--h", "0.002",
            "--workers", "1", "--quiet", "--json", "--out", str(tmp_path / "s.csv")]
    assert main([*argv, "--spec-max-rmse", "inf"]) == 0
    loose = json.loads(capsys.readouterr().out)
    assert loose["spec"]["max_rmse"] is None              # JSON has no inf: null, unchecked
    assert main([*argv, "--spec-max-rmse", "0", "--resume"]) == 0      # same rows, judged again
    strict = json.loads(capsys.readouterr().out)
    a, b = loose["controllers"]["pismc-obs"], strict["controllers"]["pismc-obs"]
    assert a["rmse"] == b["rmse"] and a["divergence_rate"] == b["divergence_rate"] == 0.0
    # every run has a positive RMSE: a zero limit puts each out of spec, by its RMSE
    assert b["out_of_spec_rate"] == b["out_of_spec"]["rmse"] == 1.0
    assert a["out_of_spec"]["rmse"] == 0.0
