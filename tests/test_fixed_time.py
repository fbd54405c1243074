"""The fixed-time experiment, and the inputs the fixed-time and bounds commands refuse.

References: the growth exponent is recomputed from the points by an independent fit
(``np.polyfit``); the horizon rule is checked against the bound it must cover; the
integer-order contrast (α0 → 1, the reduction Eq. 55 is proved for) must level off while
the fractional surface (for which no finite settling time exists, docs: theory/fixed_time) must not.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from elevator_analysis.report.fixed_time_claims import convergence_claims
from elevator_analysis.verification.fixed_time import (
    FLAT_EXPONENT,
    fixed_time_experiment,
    growth_exponent,
)

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def quick():
    """The quick experiment (6 points over 1e-3 … 1e2 m/s, h = 2e-4 s)."""
    return fixed_time_experiment(quick=True)


def _cli(capsys, *argv):
    from elevator_analysis.cli import main

    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def _run(*argv, timeout=300):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "elevator_analysis", *argv], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=timeout)


def _one_line_error(err: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and "error" in lines[0]


# ------------------------------------------------------------------- growth exponent
def test_growth_exponent_of_a_power_law_is_its_power():
    e0 = np.logspace(-3, 3, 13)
    # exact power law: the fit recovers the exponent to round-off
    assert growth_exponent(e0, 0.3 * e0 ** 0.37) == pytest.approx(0.37, abs=1e-12)
    # only the top two decades count: a different law below them does not matter
    t = np.where(e0 >= 10, 2.0 * e0 ** 0.1, 5.0 * e0 ** 0.9)
    assert growth_exponent(e0, t) == pytest.approx(0.1, abs=1e-12)
    # a point of the range that did not settle leaves the exponent undecided
    t[-1] = math.nan
    assert math.isnan(growth_exponent(e0, t))


@pytest.mark.slow
def test_json_growth_exponent_recomputed_from_the_points(quick):
    d = json.loads(json.dumps(quick.to_dict(), allow_nan=True))
    pts = d["points"]
    e0 = np.array([p["initial_error"] for p in pts])
    top = e0 >= e0.max() / 100 * (1 - 1e-12)
    for key, col in (("settling_growth_exponent", "settling_time"),
                     ("reaching_growth_exponent", "reaching_time")):
        t = np.array([p[col] for p in pts])[top]
        p_fit = np.polyfit(np.log(e0[top]), np.log(t), 1)[0]
        # two least-squares fits of the same numbers: agreement to round-off
        assert d[key] == pytest.approx(p_fit, abs=1e-9)
    ci = d["contrast"]["integer-order"]
    t = np.array([p["settling_time"] for p in ci])[top]
    p_fit = np.polyfit(np.log(e0[top]), np.log(t), 1)[0]
    assert d["contrast_growth_exponents"]["integer-order"]["settling"] == pytest.approx(
        p_fit, abs=1e-9)


def test_integer_order_levels_off_and_the_fractional_surface_does_not(quick):
    ge = quick.growth_exponents()
    # the integer-order reduction has a fixed-time sliding phase: p near 0 (below the
    # "levels off" threshold, 100^0.15 = 2x over the two decades of the fit)
    assert ge["integer-order"]["settling"] < FLAT_EXPONENT
    # the fractional surface cannot converge in finite time (docs: theory/fixed_time): its
    # time keeps growing
    assert ge["fosmc-obs"]["settling"] > FLAT_EXPONENT
    # and the reaching law (integer order in s) levels off for both
    assert ge["fosmc-obs"]["reaching"] < FLAT_EXPONENT
    text = convergence_claims(quick)
    assert "keeps growing with e(0)" in text and "levels off" in text


def test_claims_follow_the_results_not_the_other_way_round(quick):
    import copy

    # with a made-up flat settling curve the generated sentence must change its verdict
    fake = copy.deepcopy(quick)
    fake.ideal["fosmc-obs"].settling_time = np.full(quick.ideal["fosmc-obs"].settling_time.size,
                                                    0.5)
    assert "its settling time levels off" in convergence_claims(fake)
    resid = {"peak": 2.0, "k4": 0.87, "skip": 0.2, "premise_holds": False}
    assert "does not hold there" in convergence_claims(quick, resid)
    assert "holds there" in convergence_claims(quick, dict(resid, peak=0.5,
                                                           premise_holds=True))


# ------------------------------------------------------------------------ horizon rule
def test_every_point_of_the_default_grid_is_decided(quick):
    d = quick.to_dict()
    assert all(isinstance(p["within_bound"], bool) for p in d["points"])
    # quick settles every point, so the run may stop early; nothing is left null
    assert all(p["settling_time"] == p["settling_time"] for p in d["points"])
    assert d["horizon"] <= d["settings"]["duration"] + 1e-9


@pytest.mark.slow
def test_short_duration_is_extended_to_the_bound():
    # 0.5 s is far shorter than T1 + T (17 s) and than the settling time at 100 m/s
    # (about 1.5 s): the run is extended, the point decided, and the extension recorded
    res = fixed_time_experiment(quick=True, duration=0.5)
    assert res.settings["horizon_extended"]
    assert res.settings["duration"] >= res.bound
    ts = res.ideal["fosmc-obs"].settling_time
    assert np.all(np.isfinite(ts)) and ts.max() > 0.5
    assert res.horizon > 0.5


@pytest.mark.slow
def test_a_point_that_cannot_settle_is_null_after_a_horizon_as_long_as_the_bound():
    # band 1e-5 m/s is below the sampled loop's chattering band at h = 1 ms (~1e-4 m/s):
    # nothing can settle, so the run must last the whole bound and every point is a violation
    res = fixed_time_experiment(quick=True, h=1e-3, band=1e-5, initial_errors=[0.01, 1.0],
                                laws={"fosmc-obs": ("fosmc-obs", {})})
    d = res.to_dict()
    assert d["horizon"] >= d["bound"] - 1e-3 - 1e-9      # one sample of round-off
    assert all(p["settling_time"] is None or p["settling_time"] != p["settling_time"]
               for p in d["points"])
    assert not any(p["within_bound"] for p in d["points"])
    assert d["all_within_bound"] is False


def test_bad_experiment_inputs_raise_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"h = 0.001 s is too coarse for initial errors up "
                                         r"to 1000 m/s"):
        fixed_time_experiment(h=1e-3)
    with pytest.raises(ValueError, match=r"h must be in \(0, 0.001\] s"):
        fixed_time_experiment(quick=True, h=1.0)
    with pytest.raises(ValueError, match="initial_errors has 1000 values; at most 200"):
        fixed_time_experiment(quick=True, initial_errors=np.ones(1000))
    with pytest.raises(ValueError, match=r"band must be in \(0, 1\] m/s"):
        fixed_time_experiment(quick=True, band=-1.0)


# ----------------------------------------------------------------------- JSON contract
@pytest.mark.slow
def test_cli_fixed_time_json_contract(capsys):
    rc, out, _ = _cli(capsys, "fixed-time", "--quick", "--json")
    assert rc == 0
    d = json.loads(out)
    for key in ("bound", "points", "horizon", "settling_growth_exponent",
                "reaching_growth_exponent"):
        assert key in d
    assert d["bound"] > 0 and d["horizon"] > 0
    assert len(d["points"]) >= 6
    for p in d["points"]:
        assert {"initial_error", "settling_time", "reaching_time", "within_bound"} <= set(p)
        assert isinstance(p["within_bound"], bool)
    assert isinstance(d["settling_growth_exponent"], float)


@pytest.fixture(scope="module")
def default():
    """The default experiment (what ``fixed-time`` runs) and the measured observer residual."""
    from elevator_analysis.verification.fixed_time import observer_residual

    return fixed_time_experiment(), observer_residual()


@pytest.mark.slow
def test_default_run_decides_six_decades_up_to_1000(default):
    res, _ = default
    d = res.to_dict()
    e0 = np.array([p["initial_error"] for p in d["points"]])
    assert e0.max() >= 1000 and math.log10(e0.max() / e0.min()) >= 6
    # every point is decided: settled (a number) or, after a horizon >= the bound, a violation
    for p in d["points"]:
        if p["settling_time"] is None or p["settling_time"] != p["settling_time"]:
            assert d["horizon"] >= d["bound"] - 1e-3 and p["within_bound"] is False
    ge = res.growth_exponents()
    assert ge["integer-order"]["settling"] < FLAT_EXPONENT < ge["fosmc-obs"]["settling"]


@pytest.mark.slow
def test_growth_exponent_is_converged_in_h(default):
    # a second run of the top two decades at half the default h: the sampled reaching law is
    # near its stability limit at 1000 m/s (1.5 h k3 sqrt(e0) = 1.9 of 2 at h = 1e-4), so the
    # top point moves by ~20 %, but the exponent must move by less than 0.05 and the verdict
    # (grows: p > FLAT_EXPONENT) must not change
    from elevator_analysis.verification.fixed_time import ideal_convergence

    res, _ = default
    main = res.ideal["fosmc-obs"]
    top = main.initial_errors[main.initial_errors >= main.initial_errors.max() / 100]
    half = ideal_convergence(top, laws={"fosmc-obs": ("fosmc-obs", {})},
                             h=res.settings["h"] / 2, duration=res.bound,
                             band=res.settings["band"], until_settled=True)["fosmc-obs"]
    p_h, p_half = main.growth_exponent(), half.growth_exponent()
    assert abs(p_h - p_half) < 0.05
    assert p_half > FLAT_EXPONENT


def _numbers(text: str):
    import re

    pat = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
    return re.sub(pat, "#", text), [float(x) for x in re.findall(pat, text)]


@pytest.mark.slow
def test_readme_claims_are_the_generated_ones(default):
    # the README paragraph between the markers is convergence_claims() of the default run:
    # the words (verdicts) must match exactly; the numbers, printed to 2-3 digits, within 5 %
    # (the last printed digit; the compiled and the numpy laws differ at round-off)
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- fixed-time-claims:start -->")[1].split(
        "<!-- fixed-time-claims:end -->")[0].strip()
    res, resid = default
    fresh = convergence_claims(res, resid).strip()
    words_readme, nums_readme = _numbers(block)
    words_fresh, nums_fresh = _numbers(fresh)
    assert words_readme == words_fresh
    np.testing.assert_allclose(nums_readme, nums_fresh, rtol=0.05, atol=0.006)


# ------------------------------------------------------------------ plot and pandas
@pytest.mark.slow
def test_plot_returns_a_figure_and_pandas_one_row_per_point(quick):
    from matplotlib.figure import Figure

    fig = quick.plot()
    assert isinstance(fig, Figure)
    text = repr(quick)                           # one short line, no arrays
    assert text.startswith("FixedTimeResult(ideal loop:") and "\n" not in text
    assert "array" not in text and len(text) < 220
    assert f"{int(quick.within_bound().sum())}/{quick.within_bound().size} points" in text
    given = Figure().subplots()                  # ax=: drawn into the Axes given
    assert quick.plot(ax=given) is given.figure and given.get_xscale() == "log"
    assert len(given.get_lines()) == len(fig.axes[0].get_lines())
    pd = pytest.importorskip("pandas")
    df = quick.to_pandas()
    assert isinstance(df, pd.DataFrame)
    n = sum(cv.initial_errors.size for cv in quick.ideal.values())
    assert len(df) == n
    assert {"law", "initial_error_m_s", "settling_time_s", "reaching_time_s",
            "within_bound"} <= set(df.columns)
    assert df.attrs["bound_s"] == quick.bound


def test_to_pandas_without_pandas_says_pip_install(quick, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        quick.to_pandas()


@pytest.mark.parametrize("ext,magic", [("png", b"\x89PNG"), ("svg", b"<?xml")])
@pytest.mark.slow
def test_cli_plot_writes_png_or_svg(capsys, tmp_path, ext, magic):
    path = tmp_path / f"ft.{ext}"
    rc, _, _ = _cli(capsys, "fixed-time", "--quick", "--json", "--plot", str(path))
    assert rc == 0
    assert path.read_bytes()[:len(magic)] == magic


# ------------------------------------------------------- inputs the commands refuse
@pytest.mark.parametrize("argv,needle", [
    (("fixed-time", "--quick", "--h", "1e-4"), "--quick sets"),
    (("fixed-time", "--quick", "--points", "20"), "--quick sets"),
    (("fixed-time", "--quick", "--duration", "20"), "--quick sets"),
    (("fixed-time", "--h", "1", "--duration", "0.5"), "--h"),
    (("fixed-time", "--h", "1e-3"), "too coarse"),
    (("fixed-time", "--points", "1e8"), "--points"),
    (("fixed-time", "--quick", "--plot", "x.pdf"), ".png or .svg"),
    (("bounds", "--theta", "1e308"), "--theta"),
    (("bounds", "--theta", "nan"), "--theta"),
    (("bounds", "--lyapunov-starts", "100000"), "--lyapunov-starts"),
])
@pytest.mark.slow
def test_cli_refuses_with_one_line_exit_2(argv, needle):
    r = _run(*argv)
    assert r.returncode == 2, r.stderr
    _one_line_error(r.stderr)
    assert needle in r.stderr
    assert r.stdout == ""


@pytest.mark.slow
def test_bounds_ctrl_c_stops_the_multistart_keeps_what_finished_and_exits_130():
    # 200 starts x 8 checks would take far over an hour; one SIGINT must end it at the next
    # start with the finished checks printed (JSON) and exit 130
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.Popen([sys.executable, "-m", "elevator_analysis", "bounds", "--json",
                          "--lyapunov-starts", "200"], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # wait for the multistart to begin (its progress line), then a little longer
        t0 = time.monotonic()
        line = ""
        while "Lyapunov check" not in line and time.monotonic() - t0 < 120:
            line = p.stderr.readline()
        time.sleep(5.0)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    d = json.loads(out)
    assert d["interrupted"] is True
    assert len(d["lyapunov_check"]) >= 1
    last = d["lyapunov_check"][-1]
    assert last["n_run"] < last["n_starts"] or len(d["lyapunov_check"]) < 8
    assert "Traceback" not in err
    assert "interrupted" in err.strip().splitlines()[-1]


# ------------------------------------------------------ orders of the fractional law
def test_fractional_operator_refuses_orders_it_is_not_accurate_for():
    from elevator_analysis.fractional.operators import FractionalOperator

    with pytest.raises(ValueError, match=r"order must be in \[-2, 1\] -, got -50"):
        FractionalOperator(-50, 1e-3)
    # the lowest accepted order is accurate to first order: the ramp x = t at t = 1000 h
    # has I^2 t = t^3/6; the GL error constant γ(γ−1)/2 = 3 gives 3 h/t = 3e-3 (+ round-off)
    op = FractionalOperator(-2.0, 1e-3)
    for k in range(1001):
        y = op.step(k * 1e-3)
    assert abs(y / (1.0 / 6.0) - 1.0) < 3.1e-3


@pytest.mark.parametrize("derivative", ["difference", "operator"])
def test_the_integer_order_law_at_alpha0_one_integrates_exactly(derivative):
    # α0 = 1: ρ I^{α0} g(e) is the ordinary integral h Σ g(e_k), and D^{1−α0} = D^0 the
    # identity; the surface the kernel logs must be e + h Σ ρ g(e) of its own error
    import dataclasses

    import elevator_analysis as ea
    from elevator_analysis.verification.convergence import DEFAULT_LAWS

    assert DEFAULT_LAWS["integer-order"][1] == {"surface_order": 1.0}
    case = dataclasses.replace(ea.paper_cases()[1], duration=2.0)
    c = ea.FOSMC(ea.FOSMCGains(surface_order=1.0), derivative=derivative)
    r = ea.simulate(case, c)
    g = c.gains
    e = r.v_ref - r.v_meas
    ge = np.sign(e) * (g.surface_weight * g.high_power_gain * np.abs(e) ** g.high_power_exponent
                       + g.surface_weight * g.low_power_gain * np.abs(e) ** g.low_power_exponent)
    assert r.metrics["saturated_fraction"] == 0.0        # every sample integrates
    # summation order differs (running sum against cumsum): rounding only, ~N ε relative
    np.testing.assert_allclose(r.s, e + case.h * np.cumsum(ge), rtol=1e-9, atol=1e-12)
