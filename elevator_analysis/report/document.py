"""Building blocks of a report: text, figures, tables, and sections that hold them.

A section builder (see :mod:`elevator_analysis.report.sections`) returns a :class:`Section`
made of blocks: :class:`Text` (a small Markdown subset), :class:`FigureBlock` (a matplotlib
figure, written as PNG and SVG) and :class:`Table` (written as HTML/Markdown and CSV). The
writers in :mod:`elevator_analysis.report.render` turn sections into ``index.html``,
``report.md``, ``metrics.json`` and ``tables/*.csv``.

A section may also contribute bullets to the report's opening *Findings* block
(:mod:`elevator_analysis.report.findings`): its builder calls
``section.finding(text)`` with a sentence generated from the section's own results, and the
block links that bullet to the section. Nothing else is needed to add a section's findings.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Text", "FigureBlock", "Table", "Section", "Block", "Finding"]


@dataclass
class Text:
    """Prose in a Markdown subset: paragraphs, ``- `` bullet lists, ``**bold**``,
    ``*italic*``, ```code```, ``### sub-headings`` and links within the page,
    ``[text](#anchor)``.

    Attributes
    ----------
    markdown : str
        The text.
    fold : str
        If given, the page shows only this summary line and the reader unfolds the text
        (``<details>``): for derivations and discussions behind a section's headline
        results.
    """

    markdown: str
    fold: str = ""


@dataclass
class FigureBlock:
    """A figure of the report.

    Attributes
    ----------
    name : str
        File stem, unique within the report (``figures/<name>.png`` and ``.svg``).
    figure : matplotlib.figure.Figure
        The figure; it is closed once written.
    caption : str
        Caption shown under the figure.
    fold : bool
        Fold the figure on the page (``<details>``, its caption the summary line): for the
        figures behind a section's headline results.
    """

    name: str
    figure: Any
    caption: str = ""
    fold: bool = False


@dataclass
class Table:
    """A table of the report, also written to ``tables/<name>.csv``.

    Attributes
    ----------
    name : str
        File stem, unique within the report.
    columns : list of str
        Column headings (units in brackets, e.g. ``"RMSE [m/s]"``).
    rows : list of list
        Cell values; floats are formatted with ``float_format`` on the page and written at
        full precision to the CSV.
    caption : str
        Caption shown above the table.
    float_format : str
        Format for floats on the page.
    fold : bool
        Fold the table on the page even when it is short (a table of more than
        :data:`~elevator_analysis.report.render.FOLD_ROWS` rows always folds): for the
        settings and checks behind a section's headline results.
    """

    name: str
    columns: list[str]
    rows: list[list[Any]]
    caption: str = ""
    float_format: str = "{:.4g}"
    fold: bool = False

    def format_cell(self, value: Any) -> str:
        if isinstance(value, bool):
            return "yes" if value else "no"
        if isinstance(value, float):
            # an undefined value (e.g. the damping of the rigid-body mode) reads "–" on the
            # page; the CSV keeps "nan"
            return "–" if value != value else self.float_format.format(value)
        try:
            import numpy as np

            if isinstance(value, np.floating):
                return self.format_cell(float(value))
        except ImportError:  # pragma: no cover
            pass
        return str(value)

    def to_csv(self) -> str:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows:
            writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
        return buf.getvalue()


Block = Text | FigureBlock | Table


@dataclass(frozen=True)
class Finding:
    """One bullet of the report's Findings block.

    Attributes
    ----------
    text : str
        The sentence(s), in the Markdown subset of :class:`Text`, generated from a computed
        result of the section; every number in it must also appear in that section.
    section : str
        Id (anchor) of the section the bullet comes from and links to.

    Examples
    --------
    >>> Finding("The rope mode is at 4.53 Hz.", "model").to_dict()["section"]
    'model'
    """

    text: str
    section: str

    def to_dict(self) -> dict[str, str]:
        """``{"text", "section"}`` for ``metrics.json``."""
        return {"text": self.text, "section": self.section}


@dataclass
class Section:
    """One section of the report.

    Attributes
    ----------
    id : str
        Anchor and key in ``metrics.json`` (e.g. ``"model"``).
    title : str
        Heading.
    blocks : list
        :class:`Text`, :class:`FigureBlock` and :class:`Table` in reading order.
    metrics : dict
        Numbers of the section, written under ``metrics.json[id]``.
    settings : dict
        The exact settings used (shown in the section and stored in ``metrics.json``).
    findings : list of Finding
        The section's bullets for the report's Findings block (see :meth:`finding`).
    """

    id: str
    title: str
    blocks: list[Block] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    findings: list[Finding] = field(default_factory=list)

    def finding(self, text: str) -> Section:
        """Add a bullet, generated from this section's results, to the Findings block.

        An empty ``text`` (a generator with nothing to say) adds nothing.
        """
        if text:
            self.findings.append(Finding(text, self.id))
        return self

    def text(self, markdown: str, fold: str = "") -> Section:
        self.blocks.append(Text(markdown, fold))
        return self

    def figure(self, name: str, figure, caption: str = "", fold: bool = False) -> Section:
        self.blocks.append(FigureBlock(name, figure, caption, fold))
        return self

    def table(self, name: str, columns, rows, caption: str = "", float_format="{:.4g}",
              fold: bool = False) -> Section:
        self.blocks.append(Table(name, list(columns), [list(r) for r in rows], caption,
                                 float_format, fold))
        return self
