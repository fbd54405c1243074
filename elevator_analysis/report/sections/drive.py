"""Report section "drive": the drive as built (docs: theory/drive).

All five controllers on the paper's four cases with the realistic drive
(:func:`~elevator_analysis.simulation.drive.realistic_drive`) and with each of its effects alone, at
their default gains and at their fair-tuned points from the shipped Pareto fronts, in one
batched time loop (:func:`elevator_analysis.robustness.drive_study.drive_as_built`). Every sentence
that says who wins is generated from the numbers.

Cost: 7 drives × 4 cases × (5 + tuned) controllers, about 220 runs of 10 s at h = 1 ms in
one loop, no signals stored (timed in ``benchmarks/README.md``); quick: h = 2 ms.
"""

from __future__ import annotations

import math

from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.report.document import Section
from elevator_analysis.robustness.drive_study import EFFECTS, drive_as_built, effect_table

__all__ = ["build", "SECTION_ID"]

SECTION_ID = "drive"

_COLUMNS = ["drive", "controller", "rim RMSE [m/s]", "car RMSE [m/s]",
            "torque variation [N·m]", "largest rollback [m]", "stop error [m]",
            "out of spec [share of cases]", "of which diverged"]


def _rows(table):
    return [[r["effect"], r["controller"], r["rmse"], r["car_rmse"], r["torque_variation"],
             r["rollback"], r["stop_error"], r["out_of_spec"], r["diverged"]] for r in table]


def _limits(ctx):
    from elevator_analysis.simulation.spec import Spec

    spec = (ctx.config or {}).get("spec")
    return spec if isinstance(spec, Spec) else Spec()


def build(ctx) -> Section:
    """Build the section (see the module docstring)."""
    h = 2e-3 if ctx.quick else 1e-3
    ctx.progress(f"drive as built at h = {h * 1e3:g} ms ...")
    limits = _limits(ctx)
    out = drive_as_built(h=h, params=ctx.params, progress=ctx.progress, limits=limits)
    sec = Section(SECTION_ID, "The drive as built")
    sec.text(
        "The paper's loop has an ideal drive: the controller sees the true rim speed and its "
        "torque acts at once. A gearless drive as built has a sin/cos encoder whose speed is "
        "a count difference, a current loop that lags, a computation delay, and a "
        "load-weighing device that sets the pre-torque held at brake release "
        "(`ea.Drive`). Here all five controllers run the paper's four cases "
        f"(h = {h * 1e3:g} ms) with each effect of `ea.realistic_drive()` alone and all "
        "together, in one batched time loop. The rim and car RMSE, the torque variation, "
        "the largest rollback after brake release (the car displacement against the travel "
        "direction) and the stop error (the car's distance from the reference's end "
        "position at the end of the run) are computed by the simulator for every run. A run "
        f"is out of spec when it diverges or breaks one of {limits.describe()} (`ea.Spec`).")
    sec.table("drive_effects_settings",
              ["drive", "encoder [counts/rev]", "current-loop τ [s]", "delay [samples]",
               "load-weighing error [× rated load]", "observers preset"],
              [[k, d["encoder_counts_per_rev"] or "ideal", d["torque_time_constant"],
                d["delay_samples"], d["load_weighing_error"],
                "yes" if d["observer_pre_torque"] else "no"]
               for k, d in out["effects"].items()],
              "The drives compared: the ideal drive, each effect of the realistic drive "
              "alone, all together (the realistic drive), and all together with the FASMO "
              "observers started from the weighed load (`observer_pre_torque`; it changes "
              "only the two controllers with an observer).", float_format="{:.4g}",
              fold=True)
    sec.table("drive_effects_default", _COLUMNS, _rows(effect_table(out["rows"], "default")),
              "How each effect moves each metric, default gains: means over the four cases "
              "(rollback: the largest of the four).", float_format="{:.3g}")
    if out["budget"] is not None and out["tuned"]:
        tuned = ", ".join(out["tuned"])
        note = (" *The fronts were tuned for the nominal elevator, not the configured one.*"
                if ctx.params != ElevatorParams() else "")
        sec.text(
            f"**Fair-tuned points.** For each controller with a shipped front ({tuned}), the "
            "point the comparison chooses within the smallest torque-variation budget (fixed "
            "before tuning) that holds a point of every front: the lowest training rim RMSE "
            "within the training torque "
            f"variation, {out['budget']:.4g} N·m (`ea.shipped_fronts()`, level `paper`)."
            + (f" Not tuned: {'; '.join(out['untuned'])}." if out["untuned"] else "") + note)
        sec.table("drive_effects_tuned", _COLUMNS, _rows(effect_table(out["rows"], "tuned")),
                  "The same at the fair-tuned points.", float_format="{:.3g}")
    else:
        sec.text("**Fair-tuned points:** none — "
                 + ("; ".join(out["untuned"]) or "the shipped fronts are absent") + ".")
    rank_rows = []
    for key, by_effect in out["ranking"].items():
        gains, scope = key.split("/")
        label = (("default gains" if gains == "default" else "fair-tuned") + ", "
                 + ("the paper's three" if scope == "paper" else "all"))
        for effect in EFFECTS:
            if effect in by_effect:
                rank_rows.append([label, effect,
                                  *[w or "—" for w in by_effect[effect]["winners"]]])
    n_cases = max((len(r) - 2 for r in rank_rows), default=0)
    sec.table("drive_ranking", ["gains / controllers", "drive",
                                *[f"case {i + 1}" for i in range(n_cases)]], rank_rows,
              "The controller with the lowest rim RMSE in each case.")
    sec.text("\n".join(f"- {s}" for s in out["sentences"] + out["spec_sentences"]))
    # the fairest of the comparisons it makes: every controller, at its fair-tuned point
    # when the fronts have one (the last sentence), else at its default gains; and how many
    # of those runs a drive engineer would accept, at the same gains (one bullet)
    bullet = " ".join(s[-1] for s in (out["sentences"], out["spec_sentences"]) if s)
    if bullet:
        sec.finding(bullet)
    finite = [r for r in out["rows"] if not r["diverged"]]
    sec.metrics = {
        "h": h, "budget": out["budget"], "untuned": out["untuned"],
        "sentences": out["sentences"],
        "diverged_runs": sum(r["diverged"] for r in out["rows"]),
        "out_of_spec_runs": sum(bool(r["out_of_spec"]) for r in out["rows"]),
        "spec": out["spec"], "spec_sentences": out["spec_sentences"],
        "runs": len(out["rows"]),
        "effects_default": effect_table(out["rows"], "default"),
        "effects_tuned": effect_table(out["rows"], "tuned"),
        "max_rollback": max((r["rollback"] for r in finite if math.isfinite(r["rollback"])),
                            default=None),
    }
    return sec
