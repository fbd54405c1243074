"""Report section "identification" (optional, ``--section identification``): an elevator up
to ±30 % off the nominal, logged on one trip with the realistic drive, identified from its
log, and the identified model's modes and comparison beside the true ones
(:func:`elevator_analysis.identification.study.identification_study`; docs:
theory/identification). Every sentence is generated from the numbers.

Cost: one 10 s simulated log, one identification (about 6-10 s), and the paper's cases with
three controllers on both elevators; quick: a 6 s log at h = 2 ms.
"""

from __future__ import annotations

from elevator_analysis.report.document import Section

__all__ = ["build", "SECTION_ID"]

SECTION_ID = "identification"


def build(ctx) -> Section:
    """Build the section (see the module docstring)."""
    from elevator_analysis.identification.study import identification_study

    h, duration = (2e-3, 6.0) if ctx.quick else (1e-3, 10.0)
    ctx.progress("identification of a hidden elevator from its ride log ...")
    out = identification_study(h=h, duration=duration)
    idf = out["identification"]
    sec = Section(SECTION_ID, "Identification from a ride log")
    sec.text(
        "An elevator whose sheave inertia, frictions and rope differ from the nominal by up "
        "to ±30 % is logged on one comfort trip (FOSMC + observer, the realistic drive: "
        "2^20-count encoder, 1 ms current loop, one sample of delay; 1 mm/s speed noise), "
        f"h = {h * 1e3:g} ms, {duration:g} s. `ea.identify` fits it from the nominal "
        "elevator by multiple shooting (IPOPT); the intervals are the curvature's "
        "Newey–West sandwich (docs: theory/identification).")
    sec.table("identification_fields",
              ["quantity", "true", "identified", "95 % low", "95 % high", "error [%]",
               "inside"],
              [[f["field"], f["true"], f["estimate"], f["low"], f["high"],
                f["error_percent"], "yes" if f["inside"] else "no"] for f in out["fields"]],
              "Each identified quantity against the hidden truth.", float_format="{:.5g}")
    sec.table("identification_modes", ["mode", "true [Hz]", "identified [Hz]"],
              [[m["mode"], m["true_hz"], m["identified_hz"]] for m in out["modes"]],
              "Modes of the empty car at the bottom landing.", float_format="{:.4g}")
    sec.table("identification_comparison",
              ["case", "controller", "RMSE true [m/s]", "RMSE identified [m/s]"],
              [[r["case"], r["controller"], r["true_rmse"], r["identified_rmse"]]
               for r in out["comparison"]],
              "The paper's cases on the true and on the identified elevator.",
              float_format="{:.4g}")
    sec.figure("identification_fit", idf.plot(),
               "The logged rim speed and the identified model's, and the residuals.")
    for s in out["sentences"]:
        sec.text(s)
    sec.finding(out["sentences"][0])
    return sec
