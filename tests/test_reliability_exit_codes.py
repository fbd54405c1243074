"""Exit codes and messages: bad input is exit status 2 and one line on stderr naming the
argument or the file, never a traceback, before any long computation; a closed pipe ends
quietly; every documented combination of arguments works."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from _reliability import env as _env
from _reliability import one_line_error

from elevator_analysis.cli import main

# Every row: a command line a user might type, that must end with exit status 2, exactly
# one line on stderr and no traceback, before any long computation. ``{name}`` is one of the
# files prepared by ``bad_files``.
BAD_INPUTS = [
    # top level
    ["no-such-command"], ["--no-such-flag"],
    # modal
    ["modal", "--payload", "-1"], ["modal", "--payload", "abc"], ["modal", "--payload", "5000"],
    ["modal", "--payload", "nan"], ["modal", "--position", "-3"],
    ["modal", "--position", "1e6"], ["modal", "--position", "inf"], ["modal", "--model", "foo"],
    # optimize-profile
    ["optimize-profile", "--distance", "0"], ["optimize-profile", "--distance", "-1"],
    ["optimize-profile", "--distance", "abc"], ["optimize-profile", "--distance", "1e5"],
    ["optimize-profile", "--v-max", "0"], ["optimize-profile", "--v-max", "1e3"],
    ["optimize-profile", "--a-max", "1e-300"], ["optimize-profile", "--j-max", "1e300"],
    ["optimize-profile", "--j-max", "inf"], ["optimize-profile", "--h", "1e-8"],
    ["optimize-profile", "--h", "0"], ["optimize-profile", "--residual-tol", "-1"],
    ["optimize-profile", "--intervals", "0"],
    ["optimize-profile", "--csv", "{file}/p.csv"], ["optimize-profile", "--csv", "{dir}"],
    # simulate
    ["simulate", "--controller", "pismc"], ["simulate", "--case", "9", "--controller", "pismc"],
    ["simulate", "--case", "abc", "--controller", "pismc"],
    ["simulate", "--case", "1", "--controller", "foo"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "0.05"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "1e-7"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "-1"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "nan"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "abc"],
    ["simulate", "--case", "1", "--controller", "pismc", "--payload", "-5"],
    ["simulate", "--case", "1", "--controller", "pismc", "--payload", "1e6"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{missing}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{badutf8}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{badtoml}"],
    ["simulate", "--case", "nope", "--controller", "pismc", "--cases", "{goodcases}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{dir}"],
    ["simulate", "--case", "1", "--controller", "pismc", "--csv", "{file}/run.csv"],
    ["simulate", "--case", "1", "--controller", "pismc", "--csv", "{dir}"],
    ["simulate", "--case", "1", "--controller", "pismc", "--information", "psychic"],
    # compare
    ["compare", "--h", "0.5"], ["compare", "--h", "0"], ["compare", "--h", "abc"],
    ["compare", "--h", "1e-9"], ["compare", "--csv-dir", "{file}"],
    ["compare", "--information", "psychic"],
    # bounds and fixed-time
    ["bounds", "--controller", "pismc"], ["bounds", "--d-max", "-1"],
    ["bounds", "--d-max", "abc"], ["bounds", "--splitting", "0"],
    ["bounds", "--theta", "-1"], ["bounds", "--lyapunov-starts", "-1"],
    ["bounds", "--seed", "-1"], ["fixed-time", "--h", "0"], ["fixed-time", "--h", "abc"],
    ["fixed-time", "--duration", "-1"], ["fixed-time", "--band", "0"],
    ["fixed-time", "--points", "0"], ["fixed-time", "--points", "abc"],
    # sweep
    ["sweep"], ["sweep", "--runs", "0"], ["sweep", "--runs", "-1"], ["sweep", "--runs", "abc"],
    ["sweep", "--runs", "1e12"], ["sweep", "--runs", "1000000000000"],
    ["sweep", "--runs", "4", "--controller", "foo"], ["sweep", "--runs", "4", "--seed", "-1"],
    ["sweep", "--runs", "4", "--workers", "0"], ["sweep", "--runs", "4", "--chunk-size", "0"],
    ["sweep", "--runs", "4", "--chunk-size", "100000"],
    ["sweep", "--runs", "4", "--retries", "-1"], ["sweep", "--runs", "4", "--timeout", "0"],
    ["sweep", "--runs", "4", "--dist", "payload"], ["sweep", "--runs", "4", "--dist", "=x"],
    ["sweep", "--runs", "4", "--dist", "payload=uniform(5)"],
    ["sweep", "--runs", "4", "--dist", "payload=weird(1,2)"],
    ["sweep", "--runs", "4", "--dist", "nothere=uniform(0,1)"],
    ["sweep", "--runs", "4", "--dist", "payload=uniform(0,1e6)"],
    ["sweep", "--runs", "4", "--profile", "foo"], ["sweep", "--runs", "4", "--duration", "0"],
    ["sweep", "--runs", "4", "--duration", "5000"], ["sweep", "--runs", "4", "--h", "0.05"],
    ["sweep", "--runs", "4", "--h", "1e-9"],
    ["sweep", "--runs", "4", "--duration", "0.0015", "--h", "0.001"],
    ["sweep", "--runs", "4", "--gains", "{missing}"],
    ["sweep", "--runs", "4", "--gains", "{badjson}"],
    ["sweep", "--runs", "4", "--out", "{nometa}", "--resume"],
    ["sweep", "--runs", "4", "--out", "{dir}"], ["sweep", "--runs", "4", "--out", "{file}/s.csv"],
    ["sweep", "--runs", "4", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
    ["sweep", "--runs", "4", "--information", "psychic"],
    # tune
    ["tune", "--budget", "0"], ["tune", "--budget", "abc"], ["tune", "--controller", "foo"],
    ["tune", "--seed", "-1"], ["tune", "--out", "{dir}"], ["tune", "--out", "{file}/g.json"],
    # report
    ["report", "--section", "foo"], ["report", "--config", "{missing}"],
    ["report", "--config", "{badutf8}"], ["report", "--config", "{badtoml}"],
    ["report", "--config", "{unknownkey}"], ["report", "--config", "{hugeruns}"],
    ["report", "--config", "{badelevator}"], ["report", "--config", "{badsection}"],
    ["report", "--config", "{badh}"], ["report", "--config", "{dir}"],
    ["report", "--out", "{file}"], ["report", "--out", "{repo}"], ["report", "--out", "{file}/R"],
    # identify
    ["identify"], ["identify", "{missing}"], ["identify", "{file}"], ["identify", "{dir}"],
    ["identify", "{nometa}"], ["identify", "{nometa}", "--config", "{badelevator}"],
    ["identify", "{nometa}", "--fit", "foo"], ["identify", "{nometa}", "--out", "{dir}"],
    ["identify", "{nometa}", "--plot", "{file}"], ["identify", "{nometa}", "--drive", "psychic"],
    ["identify", "{nometa}", "--band", "0", "10"],
]

# A flag no command has (the laws always run compiled, so there is no choice of engine):
# argparse's one line naming it.
UNKNOWN_FLAGS = [
    ["simulate", "--case", "1", "--controller", "pismc", "--backend", "numba"],
    ["compare", "--backend", "numba"],
    ["sweep", "--runs", "4", "--backend", "numba"],
    ["report", "--backend", "numba"],
    ["identify", "ride.csv", "--backend", "numba"],
]


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory) -> dict[str, str]:
    d = tmp_path_factory.mktemp("bad_inputs")
    files = {
        "file": "plain.txt", "missing": "missing.toml", "badutf8": "latin1.toml",
        "badtoml": "broken.toml", "goodcases": "cases.toml", "unknownkey": "unknown.toml",
        "hugeruns": "huge.toml", "badelevator": "elevator.toml", "badsection": "section.toml",
        "badh": "h.toml", "badjson": "gains.json", "nometa": "nometa.csv",
    }
    paths = {k: d / v for k, v in files.items()}
    paths["file"].write_text("a plain file")
    paths["badutf8"].write_bytes('[elevator]\ncar_mass = 1200.0 # "caf\xe9"\n'.encode("latin-1"))
    paths["badtoml"].write_text("[elevator\ncar_mass = ")
    paths["goodcases"].write_text('[cases.light]\npayload = 130.0\nprofile = "comfort"\n')
    paths["unknownkey"].write_text("[elevator]\ncar_weight = 1.0\n")
    paths["hugeruns"].write_text("[robustness]\nruns = 1000000000000\n")
    paths["badelevator"].write_text("[elevator]\ncar_mass = -1.0\n")
    paths["badsection"].write_text('[report]\nsections = ["nope"]\n')
    paths["badh"].write_text("[robustness]\nh = 0.5\n")
    paths["badjson"].write_text("{not json")
    paths["nometa"].write_text("controller,run\nfosmc,0\n")
    (d / "foreign").mkdir()
    (d / "foreign" / "thesis.tex").write_text("precious")
    (d / "repo" / ".git").mkdir(parents=True)
    out = {k: str(v) for k, v in paths.items()}
    out["dir"] = str(d / "foreign")
    out["repo"] = str(d / "repo")
    return out


def test_the_table_has_at_least_100_bad_inputs_over_every_command():
    from elevator_analysis.cli import build_parser

    assert len(BAD_INPUTS) >= 100
    commands = set(build_parser()._subparsers._group_actions[0].choices)
    assert commands <= {argv[0] for argv in BAD_INPUTS}


@pytest.mark.parametrize("argv", BAD_INPUTS, ids=lambda a: " ".join(a)[:60])
@pytest.mark.slow
def test_bad_input_is_exit_2_one_line_no_traceback(argv, bad_files, capsys, monkeypatch,
                                                  tmp_path):
    monkeypatch.chdir(tmp_path)                  # default outputs (reports/) go here
    line = one_line_error(capsys, [a.format(**bad_files) for a in argv])
    assert ".building-" not in line
    assert Path(bad_files["dir"], "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize("argv", UNKNOWN_FLAGS, ids=lambda a: " ".join(a)[:60])
def test_an_unknown_flag_is_exit_2_naming_it(argv, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    line = one_line_error(capsys, argv)
    assert "unrecognized arguments: --backend numba" in line, line


def test_a_non_utf8_toml_names_the_file(tmp_path):
    from elevator_analysis.config import load_config

    p = tmp_path / "latin1.toml"
    p.write_bytes("[elevator] # caf\xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin1\.toml: not UTF-8"):
        load_config(p)


@pytest.mark.slow
def test_a_closed_pipe_ends_quietly():
    # ``| head -1``: the reader goes away after one line
    cmd = (f"{sys.executable} -m elevator_analysis modal --json | head -c 10 >/dev/null; "
           "echo status=${PIPESTATUS[0]}")
    res = subprocess.run(["bash", "-c", cmd], env=_env(), capture_output=True, text=True,
                         timeout=120)
    assert res.stderr == "", res.stderr
    assert res.stdout.strip() in ("status=0", "status=141")   # 0 if it all fit in the pipe


def test_a_closed_pipe_with_a_large_output_is_quiet_and_141(tmp_path):
    script = tmp_path / "big.py"
    script.write_text(textwrap.dedent("""
        import sys
        from elevator_analysis.cli import main
        import elevator_analysis.cli.model as m
        real = m.run_modal
        def run(args):
            for _ in range(200000):
                print("x" * 50)
            return 0
        m.run_modal = run
        sys.exit(main(["modal"]))
    """))
    res = subprocess.run(["bash", "-c", f"{sys.executable} {script} | head -1 >/dev/null; "
                                        "echo status=${PIPESTATUS[0]}"],
                         env=_env(), capture_output=True, text=True, timeout=120)
    assert res.stderr == "", res.stderr
    assert res.stdout.strip() == "status=141"


def test_a_server_that_is_not_dask_is_one_line_within_the_timeout(capsys, tmp_path):
    pytest.importorskip("dask.distributed")
    import http.server
    import threading

    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args) -> None:      # the server's log is not the CLI's
            pass

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    argv = ["sweep", "--runs", "4", "--scheduler", f"tcp://127.0.0.1:{srv.server_address[1]}",
            "--timeout", "1", "--out", str(tmp_path / "d.csv"), "--quiet"]
    result: dict = {}
    t = threading.Thread(target=lambda: result.update(code=main(argv)), daemon=True)
    try:
        t.start()
        t.join(60)            # a hang would last minutes; 60 s is far beyond 1 s + start-up
    finally:
        srv.shutdown()
    assert not t.is_alive(), "the connection attempt ignored --timeout"
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert result["code"] == 2 and "Traceback" not in err
    assert len(lines) == 1 and "Dask scheduler" in lines[0], err
    assert not (tmp_path / "d.csv").exists()


# ============================================================ write failures name the file
def _limited_fsize(limit: int):
    def set_limit():
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


@pytest.mark.parametrize("argv, name", [
    (["sweep", "--runs", "40", "--chunk-size", "4", "--controller", "pi", "--duration",
      "0.5", "--h", "0.002", "--workers", "1", "--out", "big.csv", "--quiet"], "big.csv"),
    (["simulate", "--case", "1", "--controller", "pi", "--h", "0.005", "--csv", "run.csv"],
     "run.csv"),
    (["optimize-profile", "--csv", "profile.csv"], "profile.csv"),
], ids=["sweep-out", "simulate-csv", "optimize-profile-csv"])
@pytest.mark.slow
def test_a_file_size_limit_is_one_line_naming_the_file(tmp_path, argv, name):
    """``ulimit -f`` (EFBIG): the write fails, the message names the file; an atomic output
    leaves nothing, a sweep keeps whole chunks only."""
    res = subprocess.run([sys.executable, "-m", "elevator_analysis", *argv], cwd=tmp_path,
                         env=_env(), capture_output=True, text=True, timeout=300,
                         preexec_fn=_limited_fsize(3000))
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert name in lines[-1] and "File too large" in lines[-1], res.stderr
    if argv[0] == "sweep":
        from elevator_analysis.robustness.sweep import load_sweep_csv

        assert len(load_sweep_csv(tmp_path / name)) % 4 == 0
    else:
        assert not (tmp_path / name).exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(f".{name}.")]   # no temp


@pytest.mark.parametrize("where", ["atomic", "sweep-lock"])
def test_a_full_disk_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch, where):
    """ENOSPC wherever the toolkit writes: the message names the file asked for."""
    import os

    if where == "atomic":
        import elevator_analysis.io as io_module

        real = os.fsync

        def no_space(fd):
            real(fd)
            raise OSError(28, "No space left on device")

        monkeypatch.setattr(io_module.os, "fsync", no_space)
        line = one_line_error(capsys, ["optimize-profile", "--csv", str(tmp_path / "p.csv")])
        assert "p.csv" in line and "No space left" in line and ".p.csv." not in line
        assert list(tmp_path.iterdir()) == []
    else:
        import elevator_analysis.robustness.sweep_store as store

        def no_space(fd, data, offset):
            raise OSError(28, "No space left on device")

        monkeypatch.setattr(store.os, "pwrite", no_space)
        line = one_line_error(capsys, ["sweep", "--runs", "4", "--quiet", "--out",
                                       str(tmp_path / "s.csv")])
        assert "s.csv.lock" in line and "No space left" in line
        assert not (tmp_path / "s.csv").exists()


# ============================================================ documented combinations
@pytest.mark.parametrize("name", ["fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"])
def test_tune_works_for_every_controller(tmp_path, capsys, name):
    import json

    out = tmp_path / "g.json"
    code = main(["tune", "--controller", name, "--budget", "20", "--duration", "0.2", "--h",
                 "0.005", "--out", str(out), "--quiet", "--json"])
    res = json.loads(capsys.readouterr().out)
    assert code == 0 and list(res["controllers"]) == [name]
    r = res["controllers"][name]
    # the designed gains are one of the candidates: the best is no worse (up to the
    # round-off of re-running them in another batch, far below 1e-9)
    assert r["evaluations"] == 20 and r["objective"] <= r["objective_before"] * (1 + 1e-9)
    from elevator_analysis.controllers.gains import load_gains

    assert name in load_gains(out)
