"""`.plot()`, `.to_pandas()`, `.to_csv()` and `repr` of the results a user gets back (runs,
sweeps, profiles and the analysis results), and the CLI's `--plot FILE`."""

from __future__ import annotations

import dataclasses
import io
import re
import sys
import xml.etree.ElementTree as ET

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from elevator_analysis.cli import main
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.plots import CONTROLLER_LABELS
from elevator_analysis.plots.simulation import MAX_POINTS, band, envelope, plot_case, switches
from elevator_analysis.profiles.reference import SAMPLE_UNITS, paper_profile, scurve
from elevator_analysis.robustness.sweep import (
    METRIC_COLUMN_UNITS,
    SweepSpec,
    load_sweep_csv,
    run_sweep,
)
from elevator_analysis.simulation.cases import paper_cases
from elevator_analysis.simulation.results import CSV_COLUMNS, METRIC_UNITS, UNITS, ComparisonResult
from elevator_analysis.simulation.simulator import compare, simulate_batch

pd = pytest.importorskip("pandas")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# coarse and short runs: these tests check plumbing (figures, tables, files), not accuracy
H, DURATION = 5e-3, 1.5


def _read_csv(text_or_path):
    """pandas' reading of a CSV written by the toolkit. Since pandas 3 the default float
    parser is exact; pandas 2 needs ``float_precision="round_trip"`` for that."""
    src = io.StringIO(text_or_path) if isinstance(text_or_path, str) else text_or_path
    kw = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(src, **kw)


@pytest.fixture(scope="module")
def comparison():
    cases = paper_cases(h=H, duration=DURATION)
    return compare({k: cases[k] for k in (1, 4)}, ride=False)


@pytest.fixture(scope="module")
def batch():
    cases = paper_cases(h=H, duration=DURATION)
    return simulate_batch([cases[1], cases[2], cases[3]], controller("pismc"), ride=False)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "sweep.csv"
    spec = SweepSpec(controllers=("fosmc-obs", "pismc"), duration=0.5, h=2e-3, chunk_size=3)
    return run_sweep(3, spec, workers=1, out=out), out


def _ylabels(fig):
    return [ax.get_ylabel() for ax in fig.axes]


# ------------------------------------------------------------------ .plot()
def test_simulation_result_plot_default_panels_and_units(comparison):
    r = comparison[(1, "fosmc-obs")]
    before = plt.get_fignums()
    fig = r.plot()
    assert isinstance(fig, Figure)
    assert plt.get_fignums() == before            # nothing left open in pyplot
    units = {k: u for k, (_, u) in r.signals.items()}
    assert _ylabels(fig) == [f"rim speed [{units['v_sheave']}]", f"car speed [{units['v_car']}]",
                             f"error v_ref − v_sheave [{units['error']}]",
                             f"torque [{units['torque']}]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"
    assert "fosmc-obs" in fig.get_suptitle() and "RMSE" in fig.get_suptitle()
    # the curves are the run's signals (short enough not to be enveloped)
    assert r.t.size <= MAX_POINTS
    rim = fig.axes[0].get_lines()[0]
    np.testing.assert_array_equal(rim.get_xdata(), r.t)
    np.testing.assert_array_equal(rim.get_ydata(), r.v_sheave)
    ref = [ln for ln in fig.axes[1].get_lines() if ln.get_label() == "reference"][0]
    np.testing.assert_array_equal(ref.get_ydata(), r.v_ref)
    np.testing.assert_array_equal(fig.axes[3].get_lines()[0].get_ydata(), r.torque)


def test_simulation_result_plot_chooses_signals(comparison):
    r = comparison[(4, "fosmc-obs")]
    fig = r.plot(["x_car", "disturbance", "car_error"])
    assert _ylabels(fig) == [f"x_car [{UNITS['x_car']}]", "D̂ (dashed: true D) [m/s²]",
                             "error v_ref − v_car [m/s]"]
    lines = fig.axes[1].get_lines()
    np.testing.assert_array_equal(lines[0].get_ydata(), r.d_true)
    np.testing.assert_array_equal(lines[1].get_ydata(), r.d_hat)
    np.testing.assert_array_equal(fig.axes[2].get_lines()[0].get_ydata(), r.v_ref - r.v_car)
    with pytest.raises(ValueError, match="unknown panel 'nope'.*speed"):
        r.plot(["nope"])
    with pytest.raises(ValueError, match="at least one panel"):
        r.plot([])


def test_plot_of_a_run_without_signals_says_so():
    case = paper_cases(h=H, duration=0.5)[1]
    b = simulate_batch([case], controller("fosmc"), ride=False, store_signals=False)
    with pytest.raises(ValueError, match="not stored"):
        b[0].plot()
    with pytest.raises(ValueError, match="not stored"):
        b.plot()


def test_a_diverged_run_plots_and_says_when():
    """A run marked diverged is NaN from its divergence on; its figure still draws (the
    signals are long enough to be reduced to their envelope) and its title says when."""
    from elevator_analysis.controllers.observer import FASMO, ObserverGains
    from elevator_analysis.controllers.speed import FOSMC
    from elevator_analysis.simulation.simulator import ControllerGroup

    case = dataclasses.replace(paper_cases()[1], h=2e-3, duration=6.0)
    assert case.n_samples > MAX_POINTS
    unstable = FOSMC(controller("fosmc-obs").gains,    # explicit Euler + absurd β2: D̂ blows up
                     observer=FASMO(ObserverGains(estimate_high_gain=1e6), scheme="explicit"))
    group = ControllerGroup([(controller("pismc"), 1), (unstable, 1)])
    b = simulate_batch([case, case], group, on_divergence="mark", ride=False)
    r = b[1]
    assert r.diverged and np.isnan(r.v_sheave[-1])
    fig = r.plot()
    assert f"diverged at {r.divergence_time:g} s" in fig.get_suptitle()
    y = fig.axes[0].get_lines()[0].get_ydata()
    assert y.size <= MAX_POINTS and np.isnan(y[-1]) and np.isfinite(y[0])
    assert f"diverged at t = {r.divergence_time:g} s" in repr(r)
    # speed, error, torque; the error and torque panels split when one run chatters
    assert len(b.plot().axes) == (3 if switches(b[0]) == switches(b[1]) else 5)


def test_batch_plot_overlays_every_run(batch):
    fig = batch.plot()
    assert _ylabels(fig) == ["rim speed [m/s]", "error v_ref − v_sheave [m/s]", "torque [N·m]"]
    # one band per chattering run on the error panel, named by run, case and controller,
    # with the run's own bin means as its line
    labels = [f"run {i}: {batch.cases[i].name}, pismc" for i in range(len(batch))]
    assert all(switches(batch[i]) for i in range(len(batch)))
    bands = fig.axes[1].collections
    assert [c.get_gid() for c in bands] == [f"{k}:band" for k in labels]
    means = [ln for ln in fig.axes[1].get_lines() if ln.get_gid().endswith(":mean")]
    for i, ln in enumerate(means):
        np.testing.assert_array_equal(ln.get_ydata(), band(batch[i].t, batch[i].error)[3])
    assert [t.get_text() for t in fig.legends[0].get_texts()] == labels + ["reference"]
    # one dashed reference curve per distinct reference signal among the runs
    refs = {tuple(np.round(batch[i].v_ref, 12)) for i in range(len(batch))}
    drawn = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "--"]
    assert len(drawn) == len(refs)
    sub = batch.plot(["torque"], runs=[2])
    assert len(sub.axes[0].get_lines()) == 1


def test_comparison_result_is_a_dict(comparison):
    assert isinstance(comparison, ComparisonResult) and isinstance(comparison, dict)
    plain = dict(comparison)
    assert comparison == plain and list(comparison) == list(plain)
    assert comparison.cases == [1, 4]


def test_comparison_plot_one_case_is_the_report_figure(comparison):
    fig = comparison.plot(case=4)
    ref = plot_case(comparison, 4)              # what the report draws
    # the sign-switching FOSMC and PISMC chatter: errors and torques split in two rows
    assert _ylabels(fig) == _ylabels(ref) == ["rim speed [m/s]", "error v_ref − v_sheave [m/s]",
                                              "error v_ref − v_sheave [m/s]", "torque [N·m]",
                                              "torque [N·m]"]
    assert [ax.get_title() for ax in fig.axes] == [ax.get_title() for ax in ref.axes]
    for a, b in zip(fig.axes, ref.axes, strict=True):
        assert [ln.get_gid() for ln in a.get_lines()] == [ln.get_gid() for ln in b.get_lines()]
    drawn = {str(a.get_gid()).split(":")[0] for ax in fig.axes
             for a in (*ax.get_lines(), *ax.collections)}
    assert drawn >= set(CONTROLLER_NAMES)
    assert sorted(t.get_text() for t in fig.legends[0].get_texts()) == sorted(
        [CONTROLLER_LABELS[n] for n in CONTROLLER_NAMES] + ["reference"])
    order = [ln.get_gid().split(":")[0] for ln in fig.axes[0].get_lines() if ln.get_gid()]
    assert order[-1] == "fosmc-obs"             # the observer-based controller on top


def test_comparison_plot_all_cases_side_by_side(comparison):
    fig = comparison.plot(panels=("speed", "torque"))
    assert len(fig.axes) == 3 * 2               # speed, torque split in two, x 2 cases
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("case 1") and titles[1].startswith("case 4")
    assert all(ax.get_xlabel() == "time [s]" for ax in fig.axes[-2:])
    with pytest.raises(ValueError, match="no results for case 7"):
        comparison.plot(case=7)


def test_sweep_plot_distributions(sweep):
    res, _ = sweep
    fig = res.plot()
    assert isinstance(fig, Figure)
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["rim-speed RMSE [m/s]", "car-speed RMSE [m/s]", "peak |torque| [N·m]",
                      "car peak |jerk| [m/s³]"]
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["FOSMC\n+ Obs", "PISMC"]
    ecdf = res.plot("ecdf", "car_rmse")
    assert ecdf.axes[0].get_xlabel() == "car-speed RMSE [m/s]"
    steps = ecdf.axes[0].get_lines()
    assert len(steps) == 2
    # the ECDF's abscissae are the controller's sorted values
    np.testing.assert_array_equal(steps[0].get_xdata(),
                                  np.sort(res.column("car_rmse", "fosmc-obs")))
    with pytest.raises(ValueError, match="kind must be"):
        res.plot("violin")
    with pytest.raises(ValueError, match="unknown metric 'speed'"):
        res.plot("box", ["speed"])


def test_profile_plot_four_quantities():
    p = paper_profile("comfort")
    fig = p.plot(h=0.01)
    assert _ylabels(fig) == ["position [m]", "velocity [m/s]", "acceleration [m/s²]",
                             "jerk [m/s³]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"
    t = np.arange(0.0, p.t_end + 0.005, 0.01)
    for ax, q in zip(fig.axes, ("position", "velocity", "acceleration", "jerk"), strict=True):
        line = ax.get_lines()[0]
        np.testing.assert_array_equal(line.get_ydata(), getattr(p, q)(t))
    assert p.name in fig.get_suptitle()
    with pytest.raises(ValueError, match="unknown quantity 'speed'"):
        p.plot(["speed"])


def test_envelope_keeps_the_gap_of_a_diverged_tail():
    t = np.arange(10_000.0)
    y = np.sin(t)
    y[6000:] = np.nan                           # a diverged run is NaN from then on
    te, ye = envelope(t, y, 100)
    assert te.size == 100
    assert np.all(np.isnan(ye[te >= 6000 + 100]))        # whole bins past the divergence
    assert np.nanmax(ye) == np.nanmax(y) and np.nanmin(ye) == np.nanmin(y)


# --------------------------------------------------------------- to_pandas()
def test_simulation_result_to_pandas_round_trips_to_csv(comparison):
    r = comparison[(1, "pismc")]
    df = r.to_pandas()
    assert list(df.columns) == CSV_COLUMNS and len(df) == r.t.size
    # bit-exact: to_csv writes repr() of every float
    pd.testing.assert_frame_equal(df, _read_csv(r.to_csv()), check_exact=True)
    assert df.attrs["units"] == {c: UNITS[c] for c in CSV_COLUMNS}
    assert df.attrs["metrics"]["rmse"] == r.metrics["rmse"]
    assert df.attrs["controller"] == "pismc"
    np.testing.assert_array_equal(df["error"].to_numpy(), r.v_ref - r.v_sheave)


def test_batch_to_pandas_one_row_per_run(batch, tmp_path):
    df = batch.to_pandas()
    assert len(df) == len(batch)
    path = tmp_path / "batch.csv"
    text = batch.to_csv(path)
    assert path.read_text() == text
    pd.testing.assert_frame_equal(df, _read_csv(path), check_exact=True)
    assert list(df["case"]) == [c.name for c in batch.cases]
    np.testing.assert_array_equal(df["rmse"].to_numpy(), batch.metrics["rmse"])
    assert list(df["diverged"]) == [0, 0, 0]
    assert df.attrs["units"]["peak_torque"] == "N·m" and df.attrs["units"]["case"] == ""


def test_comparison_to_pandas(comparison):
    df = comparison.to_pandas()
    pd.testing.assert_frame_equal(df, _read_csv(comparison.to_csv()), check_exact=True)
    assert list(zip(df["case"], df["controller"], strict=True)) == list(comparison)
    for (case, name), r in comparison.items():
        row = df[(df["case"] == case) & (df["controller"] == name)].iloc[0]
        assert row["mae"] == r.metrics["mae"] and row["car_rmse"] == r.metrics["car_rmse"]
    assert {k: df.attrs["units"][k] for k in ("mae", "peak_torque")} == {
        k: METRIC_UNITS[k] for k in ("mae", "peak_torque")}


def test_sweep_to_pandas_matches_its_csv_file(sweep):
    res, out = sweep
    df = res.to_pandas()
    pd.testing.assert_frame_equal(df, _read_csv(res.to_csv()), check_exact=True)
    # and the file the sweep itself wrote chunk by chunk (same rows, maybe another order)
    disk = _read_csv(out)
    disk["order"] = disk["controller"].map({"fosmc-obs": 0, "pismc": 1})
    disk = disk.sort_values(["order", "run"]).drop(columns="order").reset_index(drop=True)
    pd.testing.assert_frame_equal(df, disk, check_exact=True)
    # repr: exact floats, and a NaN (the oscillation of a run too short for its window)
    # equal to itself
    assert repr(load_sweep_csv(out)) == repr(res.rows)
    assert df.attrs["units"]["rmse"] == METRIC_COLUMN_UNITS["rmse"] == "m/s"
    assert df.attrs["units"]["payload"] == "kg"
    assert df.attrs["settings"]["seed"] == res.spec.seed


def test_profile_to_pandas():
    p = scurve(13.2075, 2.5, 1.2, 1.0)
    df = p.to_pandas(h=0.01)
    pd.testing.assert_frame_equal(df, _read_csv(p.to_csv(h=0.01)), check_exact=True)
    assert list(df.columns) == list(SAMPLE_UNITS) and df.attrs["units"] == SAMPLE_UNITS
    s = p.sample(0.01)
    for k in SAMPLE_UNITS:
        np.testing.assert_array_equal(df[k].to_numpy(), s[k])
    assert df.attrs["distance"] == p.distance


def test_to_pandas_without_pandas_says_what_to_install(monkeypatch, comparison, batch, sweep):
    monkeypatch.setitem(sys.modules, "pandas", None)     # `import pandas` now fails
    r = comparison[(1, "fosmc")]
    calls = [r.to_pandas, batch.to_pandas, comparison.to_pandas, sweep[0].to_pandas,
             paper_profile("fast").to_pandas]
    for call in calls:
        with pytest.raises(ModuleNotFoundError, match=r"pip install 'elevator-analysis\[pandas\]'"):
            call()
    # the CSV export does not need pandas
    assert r.to_csv().startswith(",".join(CSV_COLUMNS))


# ----------------------------------------------------------------------- repr
def test_simulation_result_repr(comparison):
    r = comparison[(4, "fosmc-obs")]
    text = repr(r)
    m = r.metrics
    assert text.startswith(f"SimulationResult(case={r.case.name!r}, controller='fosmc-obs'")
    for piece in (f"{DURATION:g} s at h = {H * 1e3:g} ms", f"rmse={m['rmse']:.4g} m/s",
                  f"car_rmse={m['car_rmse']:.4g} m/s", f"peak_torque={m['peak_torque']:.5g} N·m"):
        assert piece in text
    assert "\n" not in text
    broken = dataclasses.replace(r, diverged=True, divergence_time=0.75)
    assert "diverged at t = 0.75 s" in repr(broken) and "rmse=" not in repr(broken)


def test_profile_repr():
    p = paper_profile("comfort")
    text = repr(p)
    lim = p.limits()
    assert text.startswith("Profile('paper comfort', duration=8.566 s, t_end=10 s")
    assert f"distance={p.distance:.6g} m" in text and "13.2075" in text
    assert f"v={lim['max_velocity']:.4g} m/s" in text and "a=1.2 m/s²" in text
    assert f"{p.n_segments} segments" in text and "array" not in text


def test_sweep_repr_is_short(sweep):
    res, out = sweep
    text = repr(res)
    rates = {n: (s["out_of_spec_rate"], s["divergence_rate"])
             for n, s in res.summary().items()}
    assert text.startswith(f"SweepResult(rows={len(res.rows)}, seed={res.spec.seed}")
    (o1, d1), (o2, d2) = rates["fosmc-obs"], rates["pismc"]
    assert (f"fosmc-obs {o1:.1%} (diverged {d1:.1%}), pismc {o2:.1%} (diverged {d2:.1%})"
            in text)
    assert "\n" not in text and "'rmse'" not in text      # no rows dumped


# ---------------------------------------------------------------------- CLI
def _is_svg(path) -> bool:
    root = ET.parse(path).getroot()
    return root.tag == "{http://www.w3.org/2000/svg}svg"


def test_simulate_plot_writes_png_and_svg(tmp_path, capsys):
    png, svg = tmp_path / "run.png", tmp_path / "sub" / "run.svg"
    for path in (png, svg):
        code = main(["simulate", "--case", "1", "--controller", "fosmc-obs", "--h", "0.005",
                     "--plot", str(path)])
        assert code == 0
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert _is_svg(svg)
    assert "figure written to" in capsys.readouterr().err
    leftovers = [p.name for p in tmp_path.rglob(".*")]
    assert leftovers == []                        # atomic writes leave no temporary file


def test_compare_plot(tmp_path):
    path = tmp_path / "cmp.svg"
    assert main(["compare", "--h", "0.005", "--plot", str(path)]) == 0
    assert _is_svg(path)
    text = path.read_text()
    for c in (1, 2, 3, 4):                       # one column per paper case
        assert f"case {c}" in text


def test_sweep_plot(tmp_path):
    path = tmp_path / "sweep.png"
    code = main(["sweep", "--runs", "2", "--controller", "fosmc", "--workers", "1",
                 "--duration", "0.5", "--h", "0.002", "--quiet", "--out",
                 str(tmp_path / "s.csv"), "--plot", str(path)])
    assert code == 0
    assert path.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize("argv", [
    ["simulate", "--case", "1", "--controller", "pismc"],
    ["compare"],
    ["sweep", "--runs", "2", "--quiet"],
])
def test_bad_plot_extension_is_one_line_before_any_work(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(argv + ["--plot", str(tmp_path / "fig.pdf")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "must end in .png or .svg" in err and "'.pdf'" in err
    assert list(tmp_path.iterdir()) == []         # nothing simulated, nothing written


# ------------------------------------------------------------ the example
@pytest.mark.slow
def test_api_tour_example_runs(tmp_path):
    """examples/api_tour.py (percent-format cells) runs end to end and saves its figures."""
    import os
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    script = root / "examples" / "api_tour.py"
    assert "# %%" in script.read_text()
    env = dict(os.environ, EA_TOUR_OUT=str(tmp_path), EA_TOUR_H="0.005",   # coarse: plumbing
               MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "SimulationResult(case='case2', controller='fosmc-obs', 10 s at h = 5 ms" in proc.stdout
    assert "Profile('minimum time (IPOPT)'" in proc.stdout
    for name in ("case2.png", "case2_disturbance.png", "comparison.png",
                 "comparison_case4.png", "trip.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG_MAGIC, name
    assert (tmp_path / "case2.csv").read_text().startswith(",".join(CSV_COLUMNS))


def test_fronts_draw_themselves_and_round_trip_their_csv():
    """The fair comparison's fronts: ``.plot()`` is the report's log-log figure
    with unit labels; ``.to_pandas()`` equals pandas' reading of ``.to_csv()``."""
    from matplotlib.figure import Figure

    from elevator_analysis.controllers.fronts import FRONT_METRICS, Fronts, shipped_fronts

    fronts = shipped_fronts()
    assert isinstance(fronts, Fronts) and isinstance(fronts, dict)
    fig = fronts.plot()
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert (ax.get_xscale(), ax.get_yscale()) == ("log", "log")
    assert "[N·m]" in ax.get_xlabel() and "[m/s]" in ax.get_ylabel()
    df = fronts.to_pandas()
    n = sum(len(c["front"]) for c in fronts["controllers"].values())
    assert len(df) == n and list(df.columns) == ["controller", "point", *FRONT_METRICS]
    back = _read_csv(fronts.to_csv())
    pd.testing.assert_frame_equal(df.reset_index(drop=True), back, check_dtype=False)
    assert df.attrs["units"]["torque_variation"] == "N·m"


# ------------------------------------------------- the analysis results as results
def _analysis_results():
    """One of each analysis result, small (these tests check the API, not the numbers)."""
    import elevator_analysis as ea
    from elevator_analysis.profiles.flexible import optimal_flexible_profile

    p = ea.ElevatorParams()
    return {
        "ModalTable": ea.modal_table(p, 10.0),
        "ResonancePair": ea.resonance_pair(p, 10.0),
        "BandwidthLimit": ea.bandwidth_limit(p, payloads=[0.0, 800.0], positions=[0.0, 30.0]),
        "FrequencyComparison": ea.frequency_comparison(p, 0.0, np.logspace(-1, 1.3, 40)),
        "PoleZeroData": ea.pole_zero_data(p, [0.0, 1600.0]),
        "RopeResonanceMap": ea.rope_resonance_map(p, [0.0, 30.0, 60.0], [0.0, 1600.0]),
        "FlexibleOptimum": optimal_flexible_profile(5.0, n=150, passes=1),
        "RideQuality": ea.ride_quality(paper_profile("comfort"), h=2e-3),
    }


#: name → the number of panels of its figure (Axes given to .plot(ax=...)).
PANELS_OF = {"ModalTable": 1, "ResonancePair": 1, "BandwidthLimit": 1,
             "FrequencyComparison": 6, "PoleZeroData": 2, "RopeResonanceMap": 3,
             "FlexibleOptimum": 1, "RideQuality": 1}


@pytest.fixture(scope="module")
def analysis_results():
    return _analysis_results()


@pytest.mark.parametrize("name", list(PANELS_OF))
def test_analysis_result_repr_is_one_short_line(analysis_results, name):
    obj = analysis_results[name]
    text = repr(obj)
    assert type(obj).__name__ == name and text.startswith(f"{name}(")
    # one line, no arrays or long number dumps: a summary, not the data
    assert "\n" not in text and "array" not in text and len(text) < 220, text
    assert not re.search(r"\d\.\d{6,}", text), text     # numbers are rounded


@pytest.mark.parametrize("name", list(PANELS_OF))
def test_analysis_result_plot_returns_its_figure_and_leaves_pyplot_alone(analysis_results, name):
    obj = analysis_results[name]
    before = plt.get_fignums()
    fig = obj.plot()
    assert isinstance(fig, Figure) and plt.get_fignums() == before
    assert len([a for a in fig.axes if a.get_label() != "<colorbar>"]) == PANELS_OF[name]
    assert all(a.has_data() for a in fig.axes[:PANELS_OF[name]])


@pytest.mark.parametrize("name", list(PANELS_OF))
def test_analysis_result_plot_draws_into_given_axes(analysis_results, name):
    obj = analysis_results[name]
    n = PANELS_OF[name]
    fig = Figure()
    axes = fig.subplots(1, n) if n > 1 else fig.subplots()
    assert obj.plot(ax=axes) is fig
    drawn = [axes] if n == 1 else list(np.ravel(axes))
    assert all(a.has_data() for a in drawn)
    # the wrong number of Axes is refused with a message saying how many it needs
    wrong = Figure().subplots(1, n + 1)
    with pytest.raises(ValueError, match=f"draws {n} panel"):
        obj.plot(ax=wrong)


def test_multi_panel_figure_refuses_one_axes_clearly(analysis_results):
    fig = Figure()
    with pytest.raises(ValueError, match=r"draws 6 panels \(2 × 3\).*fig.subplots\(2, 3\)"):
        analysis_results["FrequencyComparison"].plot(ax=fig.subplots())
    with pytest.raises(ValueError, match="one figure"):
        analysis_results["PoleZeroData"].plot(ax=[Figure().subplots(), Figure().subplots()])


@pytest.mark.parametrize("name", list(PANELS_OF))
def test_analysis_result_to_pandas_round_trips_to_csv(analysis_results, name, tmp_path):
    obj = analysis_results[name]
    df = obj.to_pandas()
    path = tmp_path / f"{name}.csv"
    text = obj.to_csv(path)
    assert path.read_text() == text and text.splitlines()[0] == ",".join(df.columns)
    # bit-exact: floats are written at full precision
    pd.testing.assert_frame_equal(df, _read_csv(path), check_exact=True)
    assert set(df.attrs["units"]) == set(df.columns) and len(df) > 0


def test_analysis_tables_hold_the_results_values(analysis_results):
    r = analysis_results
    modes = r["ModalTable"].to_pandas()
    assert list(modes["name"]) == [m.name for m in r["ModalTable"]]
    assert list(modes["frequency_hz"]) == [m.frequency_hz for m in r["ModalTable"]]
    assert modes.attrs["units"]["frequency_hz"] == "Hz" and modes.attrs["car_position"] == 10.0
    pair = r["ResonancePair"].to_pandas()
    assert pair["antiresonance_hz"].iloc[0] == r["ResonancePair"].antiresonance_hz
    bw = r["BandwidthLimit"]
    df = bw.to_pandas()
    assert len(df) == 4 and df["antiresonance_hz"].min() == bw.antiresonance_hz
    assert np.array_equal(df["bandwidth_hz"], df["antiresonance_hz"] / bw.factor)
    fc = r["FrequencyComparison"]
    df = fc.to_pandas()
    np.testing.assert_array_equal(df["frequency_hz"], fc.frequency_hz)
    np.testing.assert_array_equal(df["Te_to_v_car_coupled_magnitude"],
                                  fc.magnitude["Te_to_v_car"]["coupled"])
    assert df.attrs["units"]["Te_to_v_car_coupled_magnitude"] == "(m/s)/(N·m)"
    assert df.attrs["units"]["Tload_to_a_car_paper_phase_deg"] == "deg"
    pz = r["PoleZeroData"]
    df = pz.to_pandas()
    assert len(df) == sum(len(row["poles"]) + len(row["zeros"]) for row in pz)
    poles = df[(df["kind"] == "pole") & (df["payload"] == 1600.0)]
    np.testing.assert_array_equal(poles["real"] + 1j * poles["imag"], pz[1]["poles"])
    np.testing.assert_allclose(poles["frequency_hz"], np.abs(pz[1]["poles"]) / (2 * np.pi),
                               rtol=1e-15)          # one division: round-off only
    rmap = r["RopeResonanceMap"]
    df = rmap.to_pandas()
    assert list(df.columns) == list(rmap.columns) and df.values.tolist() == rmap.rows()
    opt = r["FlexibleOptimum"]
    df = opt.to_pandas()
    np.testing.assert_array_equal(df["car_acceleration"], opt.car_acceleration)
    np.testing.assert_array_equal(df["sheave_velocity"], opt.profile.velocity(opt.t))
    assert df.attrs["duration"] == opt.duration and df.attrs["settings"]["n"] == 150
    rq = r["RideQuality"]
    df = rq.to_pandas()
    assert df.iloc[0].to_dict() == rq.to_dict() and df.attrs["units"] == rq.units()


def test_pole_zero_data_is_a_list_of_dicts(analysis_results):
    pz = analysis_results["PoleZeroData"]
    assert len(pz) == 2 and [row["payload"] for row in pz] == [0.0, 1600.0]
    assert pz[-1]["payload"] == 1600.0 and [r["payload"] for r in pz[:1]] == [0.0]
    assert set(pz[0]) == {"payload", "poles", "zeros"}
    with pytest.raises(IndexError):
        pz[2]


def test_modal_table_is_a_list_of_modes(analysis_results):
    from elevator_analysis.model.analysis import CAR_ROPE, Mode, find_mode

    table = analysis_results["ModalTable"]
    assert isinstance(table, list) and all(isinstance(m, Mode) for m in table)
    assert find_mode(table, CAR_ROPE) in table and table == list(table)


def test_resonance_pair_plot_needs_its_elevator(analysis_results):
    rp = dataclasses.replace(analysis_results["ResonancePair"], params=None)
    assert rp == analysis_results["ResonancePair"]          # params is not compared
    with pytest.raises(ValueError, match="needs the elevator"):
        rp.plot()
    assert "params" not in rp.to_dict()


def test_ride_quality_by_hand_has_no_trip_to_draw(analysis_results):
    from elevator_analysis.profiles.ride import RideQuality

    rq = RideQuality(**analysis_results["RideQuality"].to_dict())
    np.testing.assert_equal(rq.to_dict(), analysis_results["RideQuality"].to_dict())
    assert rq.signals is None
    with pytest.raises(ValueError, match="no trip to draw"):
        rq.plot()


def test_analysis_to_pandas_without_pandas_says_what_to_install(monkeypatch, analysis_results):
    monkeypatch.setitem(sys.modules, "pandas", None)
    for obj in analysis_results.values():
        with pytest.raises(ModuleNotFoundError, match=r"elevator-analysis\[pandas\]"):
            obj.to_pandas()
        assert obj.to_csv()                                   # CSV needs no pandas


def test_profile_plot_draws_into_given_axes():
    p = paper_profile("comfort")
    fig = Figure()
    axes = fig.subplots(2, 1)
    assert p.plot(["velocity", "jerk"], h=0.01, ax=axes) is fig
    assert [a.get_ylabel() for a in axes] == ["velocity [m/s]", "jerk [m/s³]"]
    assert p.name in axes[0].get_title()         # the title goes on the first Axes given
    with pytest.raises(ValueError, match=r"draws 2 panels"):
        p.plot(["velocity", "jerk"], ax=fig.subplots())


def test_result_figures_are_the_public_plots_functions(analysis_results):
    """``.plot()`` and ``ea.plots.<function>`` draw the same figure (one figure code)."""
    import elevator_analysis as ea

    r = analysis_results
    pairs = [(r["RopeResonanceMap"], ea.plots.plot_rope_resonance_map),
             (r["FrequencyComparison"], ea.plots.plot_bode_comparison),
             (r["PoleZeroData"], ea.plots.plot_pole_zero_map),
             (r["ModalTable"], ea.plots.plot_mode_shapes),
             (r["BandwidthLimit"], ea.plots.plot_bandwidth_limit),
             (r["FlexibleOptimum"], ea.plots.plot_flexible_optimum),
             (r["RideQuality"], ea.plots.plot_ride_quality)]
    for obj, function in pairs:
        a, b = obj.plot(), function(obj)
        assert [x.get_title() for x in a.axes] == [x.get_title() for x in b.axes]
        for x, y in zip(a.axes, b.axes, strict=True):
            for la, lb in zip(x.get_lines(), y.get_lines(), strict=True):
                np.testing.assert_array_equal(la.get_ydata(), lb.get_ydata())


def test_plots_package_lists_every_figure_function():
    """``ea.plots.__all__`` re-exports every domain module's ``__all__`` (and only those,
    plus its helpers); each name resolves lazily to the function of its module."""
    import importlib

    import elevator_analysis as ea
    import elevator_analysis.plots as plots

    assert ea.plots is plots
    listed = set(plots.__all__) - set(plots._HELPERS)
    for module in sorted(set(plots._EXPORTS.values())):
        mod = importlib.import_module(f"elevator_analysis.plots.{module}")
        for name in mod.__all__:
            assert name in listed, f"plots.{module}.{name} is not in elevator_analysis.plots"
            assert getattr(plots, name) is getattr(mod, name)
    assert listed == set(plots._EXPORTS)
    assert "plots" in ea.__all__ and "plots" in dir(ea)


def test_ride_quality_of_a_profile_is_that_of_its_samples():
    from elevator_analysis.profiles.reference import ride_quality

    p = scurve(13.2075, 2.5, 1.2, 1.0, t_end=10.0)
    s = p.sample(2e-3)
    ref = ride_quality(s["t"], s["acceleration"], s["velocity"], arrival_time=p.duration)
    # the same compiled measures (assert_equal: a NaN measure equals NaN)
    np.testing.assert_equal(ride_quality(p, h=2e-3).to_dict(), ref.to_dict())
    np.testing.assert_equal(ride_quality(p).to_dict(), ride_quality(
        *(p.sample(1e-3)[k] for k in ("t", "acceleration", "velocity")),
        arrival_time=p.duration).to_dict())                   # 1 ms by default
    with pytest.raises(ValueError, match="takes no a or v"):
        ride_quality(p, s["acceleration"])
    with pytest.raises(ValueError, match="does not apply to arrays"):
        ride_quality(s["t"], s["acceleration"], h=1e-3)
    with pytest.raises(ValueError, match="needs the acceleration"):
        ride_quality(s["t"])


def test_ride_quality_of_a_run_is_its_ride_metrics():
    """``ride_quality(result)`` measures the car as the simulator's ``ride_*`` metrics do."""
    from elevator_analysis.profiles.reference import ride_quality
    from elevator_analysis.simulation.simulator import simulate

    case = dataclasses.replace(paper_cases(h=2e-3)[2], duration=10.0)
    r = simulate(case, controller("fosmc-obs"))
    rq = ride_quality(r)
    # same compiled code on the same samples and arrival: equal bit for bit
    assert rq.max_acceleration == r.metrics["ride_max_accel"]
    assert rq.a95 == r.metrics["ride_a95"]
    assert rq.residual_vibration_pp == r.metrics["ride_residual_pp"]
    np.testing.assert_equal(rq.to_dict(), ride_quality(
        r.t, r.a_car, r.v_car, arrival_time=case.profile.duration).to_dict())
    np.testing.assert_array_equal(rq.signals["acceleration"][0], r.a_car)
    with pytest.raises(ValueError, match="does not apply to a simulation result"):
        ride_quality(r, h=1e-3)
    bare = simulate_batch([case], controller("pismc"), ride=False, store_signals=False)[0]
    with pytest.raises(ValueError, match="not stored"):
        ride_quality(bare)
