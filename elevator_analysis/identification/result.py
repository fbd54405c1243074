"""The result of a time-domain identification (:func:`~elevator_analysis.identify`)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from elevator_analysis._tabular import Tabular
from elevator_analysis.io import atomic_write_text, check_output_path
from elevator_analysis.model.params import ElevatorParams

__all__ = ["Identification", "field_unit", "Z95"]

Z95 = 1.959963984540054
"""The 97.5 % quantile of the standard normal: a 95 % interval is ± ``Z95`` standard
errors."""


def elevator_table(params) -> list[str]:
    """The ``[elevator]`` table of a configuration (:mod:`elevator_analysis.config`) holding
    every field of ``params``, one line each, values written so that they read back exactly.

    Examples
    --------
    >>> from elevator_analysis.model.params import ElevatorParams
    >>> elevator_table(ElevatorParams())[0]
    '[elevator]'
    """
    return ["[elevator]"] + [f"{k} = {float(v)!r}" for k, v in params.to_dict().items()]


def field_unit(name: str) -> str:
    """The unit of an ``ElevatorParams`` field (or of ``payload[log]``)."""
    name = "payload" if name.startswith("payload[") else name
    for f in dataclasses.fields(ElevatorParams):
        if f.name == name:
            return f.metadata["unit"]
    raise KeyError(name)


class Identification(Tabular):
    """Fitted ``ElevatorParams`` with their uncertainty, from logged rides.

    One row of the table (:meth:`to_pandas`, :meth:`to_csv`) is one estimated quantity
    (a field, or a log's payload ``payload[name]``), with its estimate, standard error,
    95 % interval and base value; a field the logs cannot determine has a row whose
    ``determined`` is 0, its base value and no interval.

    Parameters
    ----------
    **kw
        The attributes below, as :func:`~elevator_analysis.identify` computes them.

    Attributes
    ----------
    params : ElevatorParams
        The base elevator with the determined fields replaced by their estimates (the
        payload: the first log's).
    base : ElevatorParams
        The elevator the fit started from.
    names : list of str
        The estimated quantities, in the order of :attr:`correlation`.
    estimates, std_errors : dict of str to float
        Estimate and standard error of each (SI units, :func:`field_unit`).
    intervals : dict of str to tuple of float
        95 % interval of each, estimate ± 1.96 standard errors.
    correlation : ndarray
        Correlation matrix of the estimates.
    undetermined : dict of str to str
        Fields the logs cannot determine, with the reason (from the curvature).
    payloads : list of float
        Each log's payload [kg] (the base payload where it was not fitted).
    residuals : list of dict
        Per log, each channel's measured minus re-simulated values.
    simulated : list of dict
        Per log, each channel re-simulated with the estimates.
    noise : dict
        The residuals' RMS per ``(log, channel)``.
    settings : dict
        The fit's settings, the speed measurement model, IPOPT's status and the wall time.

    Examples
    --------
    >>> import elevator_analysis as ea
    >>> case = ea.Case("ride", payload=325.0, duration=4.0)
    >>> log = ea.RideLog.from_result(ea.simulate(case, ea.controller("pi")))
    >>> idf = ea.identify(log, ea.ElevatorParams(payload=325.0), fit=("sheave_inertia",),
    ...                   drive=ea.Drive())
    >>> idf.names, bool(idf.intervals["sheave_inertia"][0] < 25.0 < idf.intervals[
    ...     "sheave_inertia"][1])
    (['sheave_inertia'], True)
    """

    def __init__(self, **kw: Any):
        self.__dict__.update(kw)

    @classmethod
    def _build(cls, *, base, fit, names, globals_, payload, theta, scales, cov, sens, datas,
               sigma, lags, undetermined, stats, drive, speed, settings):
        values = theta * scales
        cov_si = cov * np.outer(scales, scales)
        se = np.sqrt(np.maximum(np.diag(cov_si), 0.0))
        d = np.where(se > 0, se, 1.0)
        corr = cov_si / np.outer(d, d)
        estimates = {n: float(v) for n, v in zip(names, values, strict=True)}
        std_errors = {n: float(s) for n, s in zip(names, se, strict=True)}
        intervals = {n: (float(v - Z95 * s), float(v + Z95 * s))
                     for n, v, s in zip(names, values, se, strict=True)}
        repl = {g: estimates[g] for g in globals_}
        payloads = [estimates[f"payload[{dd.log.name}]"] if payload else base.payload
                    for dd in datas]
        params = dataclasses.replace(base, **repl, payload=min(max(payloads[0], 0.0),
                                                               1.25 * base.rated_load))
        residuals, simulated = [{} for _ in datas], [{} for _ in datas]
        for ell, ch, model, _ in sens:
            simulated[ell][ch] = model
            residuals[ell][ch] = datas[ell].meas[ch][1:datas[ell].n] - model
        return cls(params=params, base=base, fit=tuple(fit), names=list(names),
                   estimates=estimates, std_errors=std_errors, intervals=intervals,
                   correlation=corr, undetermined=dict(undetermined), payloads=payloads,
                   residuals=residuals, simulated=simulated,
                   noise={f"{datas[e].log.name}:{c}": v for (e, c), v in sigma.items()},
                   logs=[dd.log for dd in datas],
                   settings=dict(settings, speed_model=speed, drive=drive.to_dict(),
                                 newey_west_lags={f"{datas[e].log.name}:{c}": v
                                                  for (e, c), v in lags.items()},
                                 **{f"ipopt_{k}": v for k, v in stats.items()}))

    # ------------------------------------------------------------------ views
    def relative_half_width(self, name: str) -> float:
        """The 95 % interval's half-width over the estimate's scale (its base value; the
        rated load for a payload) [-].

        Parameters
        ----------
        name : str
            An estimated quantity (of :attr:`names`).

        Returns
        -------
        float
            The relative half-width [-].
        """
        lo, hi = self.intervals[name]
        if name.startswith("payload["):
            scale = self.base.rated_load
        else:
            scale = abs(getattr(self.base, name)) or 1.0
        return 0.5 * (hi - lo) / scale

    def rows(self) -> list[dict]:
        """One dict per estimated or undetermined quantity (the table's rows).

        Returns
        -------
        list of dict
            Keys ``name, value, std_error, ci_low, ci_high, base, unit, determined``.
        """
        out = []
        for n in self.names:
            key = "payload" if n.startswith("payload[") else n
            out.append({"name": n, "value": self.estimates[n], "std_error": self.std_errors[n],
                        "ci_low": self.intervals[n][0], "ci_high": self.intervals[n][1],
                        "base": float(getattr(self.base, key)), "unit": field_unit(n),
                        "determined": True})
        for n in self.undetermined:
            key = "payload" if n.startswith("payload[") else n
            out.append({"name": n, "value": float(getattr(self.base, key)),
                        "std_error": float("nan"), "ci_low": float("nan"),
                        "ci_high": float("nan"), "base": float(getattr(self.base, key)),
                        "unit": field_unit(n), "determined": False})
        return out

    def _table(self):
        rows = self.rows()
        cols = {}
        for key, unit in (("name", ""), ("value", "SI"), ("std_error", "SI"),
                          ("ci_low", "SI"), ("ci_high", "SI"), ("base", "SI"), ("unit", ""),
                          ("determined", "")):
            cols[key] = ([r[key] for r in rows], unit)
        return cols, {"logs": [lg.name for lg in self.logs]}

    def __repr__(self) -> str:
        parts = [f"{n} {self.estimates[n]:.4g} ± {self.intervals[n][1] - self.estimates[n]:.2g}"
                 f" {field_unit(n)}" for n in self.names]
        und = f"; undetermined: {', '.join(self.undetermined)}" if self.undetermined else ""
        return (f"Identification({len(self.logs)} log(s): {'; '.join(parts)}{und})")

    def to_toml(self, path) -> str:
        """Write the identified elevator as a configuration every ``--config`` reads.

        The ``[elevator]`` table holds every field (the determined ones identified, the
        others the base's); comments give each estimate's 95 % interval and name the
        undetermined fields.

        Parameters
        ----------
        path : str or os.PathLike
            The TOML file (checked, written atomically).

        Returns
        -------
        str
            The text written.
        """
        target = check_output_path(path, "identified configuration")
        lines = ["# The elevator identified by elevator-analysis from "
                 f"{', '.join(lg.name for lg in self.logs)}.",
                 "# estimate [95 % interval] for each identified quantity:"]
        for r in self.rows():
            if r["determined"]:
                lines.append(f"#   {r['name']} = {r['value']:.6g} [{r['ci_low']:.6g}, "
                             f"{r['ci_high']:.6g}] {r['unit']}")
            else:
                lines.append(f"#   {r['name']}: not determined by these logs "
                             f"({self.undetermined[r['name']]}); base value kept")
        text = "\n".join(lines + [""] + elevator_table(self.params)) + "\n"
        atomic_write_text(target, text)
        return text

    def plot(self, ax=None):
        """Measured against re-simulated signals, with the residuals
        (:func:`elevator_analysis.plots.identification.identification_figure`).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Two Axes (signals, residuals); a new figure without.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from elevator_analysis.plots.identification import identification_figure

        return identification_figure(self, ax=ax)
