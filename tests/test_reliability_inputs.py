"""Inputs: every file the toolkit reads is read only if it is a regular file, up to a stated
size, nested to a stated depth, with integers and floats in range; every numeric setting has
a stated range. A refusal is one line naming the file (and the key)."""

from __future__ import annotations

import json
import threading
import time

import pytest
from _reliability import make_special, one_line_error

from elevator_analysis.io import MAX_INPUT_BYTES, MAX_NESTING, read_json, read_toml

# Each reader of the command line, as ``(argv, file suffix)``; ``{f}`` is the file.
READERS = {
    "--cases": (["simulate", "--case", "a", "--controller", "pi", "--cases", "{f}"], ".toml"),
    "--config": (["report", "--quick", "--config", "{f}"], ".toml"),
    "--gains (JSON)": (["sweep", "--runs", "4", "--quiet", "--gains", "{f}"], ".json"),
    "--gains (TOML)": (["sweep", "--runs", "4", "--quiet", "--gains", "{f}"], ".toml"),
}

# Each attack: how the file is made, and what the one line must say.
_DEEP = {".toml": "a = " + "[" * 5000 + "]" * 5000 + "\n",
         ".json": "[" * 100_000 + "]" * 100_000}
_HUGE_INT = {".toml": "[elevator]\ncar_mass = " + "9" * 400 + "\n",
             ".json": '{"pismc": {"gains": {"integral_gain": ' + "9" * 400 + "}}}"}
_INF = {".toml": "[elevator]\ncar_mass = inf\n",
        ".json": '{"pismc": {"gains": {"integral_gain": Infinity}}}'}
_NAN = {".toml": "[elevator]\ncar_mass = nan\n",
        ".json": '{"pismc": {"gains": {"integral_gain": NaN}}}'}
_OVERFLOW = {".toml": "[elevator]\ncar_mass = 1e400\n",
             ".json": '{"pismc": {"gains": {"integral_gain": 1e400}}}'}


def _write(text_by_suffix):
    def make(path):
        path.write_text(text_by_suffix[path.suffix])
        return path
    return make


def _special(kind):
    return lambda path: make_special(path, kind)


def _sparse(path):
    with open(path, "wb") as fh:
        fh.truncate(MAX_INPUT_BYTES + 1)         # sparse: no disk used
    return path


def _folder(path):
    path.mkdir()
    return path


def _latin1(path):
    path.write_bytes(b'x = "caf\xe9"\n')
    return path


ATTACKS = {
    "a FIFO": (_special("fifo"), "is a FIFO, not a regular file"),
    "a link to /dev/zero": (_special("devzero"), "is a character device"),
    "a socket": (_special("socket"), "is a socket"),
    "a folder": (_folder, "is a directory"),
    "a file over 64 MiB": (_sparse, "the limit"),
    "nesting 5000 deep": (_write(_DEEP), "nested"),
    "an integer of 400 digits": (_write(_HUGE_INT), "400 digits"),
    "inf": (_write(_INF), None),
    "nan": (_write(_NAN), None),
    "1e400": (_write(_OVERFLOW), None),
    "bytes that are not UTF-8": (_latin1, "not UTF-8 text"),
}


@pytest.mark.parametrize("attack", ATTACKS, ids=lambda k: k.replace(" ", "-"))
@pytest.mark.parametrize("reader", READERS,
                         ids=lambda k: k.replace(" (", "-").replace(")", ""))
def test_every_input_file_is_read_within_bounds(tmp_path, capsys, monkeypatch, reader,
                                                attack):
    monkeypatch.chdir(tmp_path)
    argv, suffix = READERS[reader]
    make, reason = ATTACKS[attack]
    path = make(tmp_path / f"input{suffix}")
    done: dict = {}
    # a reader that opened the FIFO would block for ever: run it in a thread, bounded
    t = threading.Thread(target=lambda: done.update(
        line=one_line_error(capsys, [a.format(f=path) for a in argv])), daemon=True)
    t0 = time.monotonic()
    t.start()
    t.join(120)
    assert not t.is_alive(), f"{reader} blocked on {attack}"
    assert time.monotonic() - t0 < 120
    assert "line" in done, "the command did not end with one error line"
    line = done["line"]
    assert path.name in line, line
    if reason is None:                       # inf, nan, 1e400: named as a non-finite value
        assert "finite" in line or "not a number JSON allows" in line, line
    else:
        assert reason in line, line


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    from elevator_analysis.io import read_input_bytes

    fifo = make_special(tmp_path / "cases.toml", "fifo")
    t0 = time.monotonic()
    with pytest.raises(ValueError, match="is a FIFO"):
        read_input_bytes(fifo, "cases")
    assert time.monotonic() - t0 < 5         # not opened for a blocking read (loose)


def test_a_file_that_grows_past_the_limit_while_read_is_refused(tmp_path, monkeypatch):
    import elevator_analysis.io as io_module

    p = tmp_path / "g.json"
    p.write_text("[" + "1," * 600 + "1]")
    monkeypatch.setattr(io_module, "MAX_INPUT_BYTES", 1000)
    with pytest.raises(ValueError, match="larger than 1000 bytes"):
        io_module.read_input_bytes(p, "gains", max_bytes=1000)


@pytest.mark.parametrize("text, fragment", [
    ("[" * (MAX_NESTING + 1) + "]" * (MAX_NESTING + 1), "nested more than 64"),
    ('{"a": -' + "9" * 20 + "}", "a is an integer of 20 digits"),
    ('{"a": [1, 2, 1e999]}', "a[2] = inf is not a finite number"),
    ('{"a": -Infinity}', "-Infinity is not a number JSON allows"),
])
def test_json_limits_name_the_file_and_the_key(tmp_path, text, fragment):
    p = tmp_path / "x.json"
    p.write_text(text)
    with pytest.raises(ValueError, match=r"x\.json") as err:
        read_json(p)
    assert fragment in str(err.value)


def test_the_limits_allow_what_the_toolkit_writes(tmp_path):
    from elevator_analysis.controllers.fronts import shipped_fronts_path

    read_json(shipped_fronts_path())
    p = tmp_path / "ok.json"
    p.write_text(json.dumps({"a": [[[[1, 2.5, -(2**63 - 1)]]]]}))
    assert read_json(p) == {"a": [[[[1, 2.5, -(2**63 - 1)]]]]}
    t = tmp_path / "ok.toml"
    t.write_text("[robustness]\nseed = 9223372036854775807\n")
    assert read_toml(t)["robustness"]["seed"] == 2**63 - 1


# ============================================================ every setting has a range
@pytest.mark.parametrize("key, value, fragment", [
    ("duration", "inf", "is not a finite number"),
    ("duration", "1e9", "duration must be in (0, 3600] s"),
    ("duration", "0.0", "duration must be in (0, 3600] s"),
    ("tuning_budget", str(2**63 - 1), "tuning_budget must be in [0, 100000]"),
    ("tuning_budget", "-1", "tuning_budget must be in [0, 100000]"),
    ("seed", "-1", "seed must be in [0, 9223372036854775807]"),
    ("seed", str(2**64), "is an integer of 20 digits"),
    ("chunk_size", "0", "chunk_size must be in [1, 10000]"),
    ("tuned_runs", str(10**7), "tuned_runs must be in [0, 1000000]"),
    ("h", "nan", "is not a finite number"),
])
def test_every_robustness_setting_has_a_stated_range(tmp_path, key, value, fragment):
    from elevator_analysis.config import load_config

    p = tmp_path / "c.toml"
    p.write_text(f"[robustness]\n{key} = {value}\n")
    with pytest.raises(ValueError, match=r"c\.toml") as err:
        load_config(p)
    assert fragment in str(err.value), err.value


@pytest.mark.parametrize("argv, fragment", [
    (["sweep", "--runs", "4", "--timeout", "1e308"], "--timeout: must be in (0, 3600] s"),
    (["sweep", "--runs", "4", "--workers", "100000"], "--workers: must be in [1, 512]"),
    (["sweep", "--runs", "4", "--retries", str(10**18)], "--retries: must be in [0, 100]"),
    (["sweep", "--runs", "4", "--seed", str(2**64)], "--seed: must be in [0, 9223372036854"),
    (["sweep", "--runs", "4", "--duration", "inf"], "--duration: must be in (0, 3600] s"),
    (["tune", "--budget", str(2**63 - 1)], "--budget: must be in [1, 100000]"),
    (["tune", "--pareto", "--population", "10000000"], "--population: must be in [1, 1"),
    (["optimize-profile", "--flexible", "--intervals", "1000000000"],
     "--intervals: must be in [1, 5000]"),
    (["optimize-profile", "--residual-tol", "1e300"], "--residual-tol: must be in (0, 10]"),
    (["optimize-profile", "--h", "1e300"], "--h: must be in (0, 1] s"),
    (["bounds", "--d-max", "1e308"], "--d-max: must be in [0, 10000]"),
    (["bounds", "--seed", str(2**70)], "--seed: must be in [0, 9223372036854775807]"),
])
def test_every_numeric_argument_has_a_stated_range(capsys, argv, fragment):
    line = one_line_error(capsys, argv)
    assert fragment in line, line


def test_the_library_refuses_an_absurd_tuning_budget():
    from elevator_analysis.robustness.tuning import tune

    with pytest.raises(ValueError, match=r"budget must be a multiple of 10 .* in \[20, 100000\]"):
        tune("pi", budget=2**63 - 1)
