"""Writers: sections to an offline HTML page, a Markdown twin, metrics.json and CSV tables.

The HTML page carries its CSS inline and links its figures relatively (``figures/*.png``),
so it works offline with no external CSS, JavaScript or CDN.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

from elevator_analysis.io import atomic_path, atomic_write_text, to_jsonable
from elevator_analysis.report.document import FigureBlock, Section, Table, Text

__all__ = ["write_figure", "FigureWriter", "render_html", "render_markdown", "write_outputs",
           "FOLD_ROWS"]

_CSS = """
body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:70rem;margin:0 auto;
padding:1rem 2rem;line-height:1.5;color:#1d1d1f;background:#fff}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2.5rem}
nav.toc{background:#f5f5f7;padding:.5rem 1.5rem;border-radius:6px}
figure{margin:1.5rem 0;text-align:center}figure img{max-width:100%;height:auto}
figcaption{font-size:.9rem;color:#444}
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem}
th,td{border:1px solid #ccc;padding:.25rem .6rem;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:600;padding:.3rem 0}
details.fold{margin:.5rem 0;padding:.1rem .6rem;border-left:3px solid #ccd}
details.fold>summary{cursor:pointer;font-weight:600}
details.fold>summary .note{font-weight:400;color:#555}
code{background:#f3f3f3;padding:0 .2rem;border-radius:3px}
.settings{font-size:.85rem;color:#333}
"""


def write_figure(fig, out_dir: Path, name: str) -> list[str]:
    """Write ``fig`` as ``figures/<name>.png`` and ``.svg`` atomically; close it.

    Returns the relative paths written.
    """
    import matplotlib.pyplot as plt

    paths = []
    for ext, kw in (("png", {"dpi": 110}), ("svg", {})):
        rel = f"figures/{name}.{ext}"
        with atomic_path(out_dir / rel) as tmp:
            fig.savefig(tmp, format=ext, bbox_inches="tight", **kw)
        paths.append(rel)
    plt.close(fig)
    return paths


def _main_module_is_guarded() -> bool:
    """Whether ``spawn`` workers may re-import the main module without re-running this call.

    A ``spawn`` worker imports the main script again (as ``__mp_main__``); a script that
    calls :func:`~elevator_analysis.report.build_report` at top level, outside an
    ``if __name__ == "__main__":`` block, would run the report again in every worker. The
    main module's own frame on the current stack tells where the script is: if its current
    line is inside such a block (or there is no main script: an interactive session,
    ``python -c``), workers are safe.
    """
    import ast
    import sys

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or not path:
        return True                       # nothing for a worker to re-run
    spec_name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    if spec_name == "__main__" or spec_name.endswith(".__main__"):
        return True                       # ``python -m package``: spawn does not re-run it
    frame = sys._getframe(1)
    while frame is not None and not (frame.f_globals is vars(main)
                                     and frame.f_code.co_name == "<module>"):
        frame = frame.f_back
    if frame is None:
        return True                       # the script's top level has finished
    from elevator_analysis.io import read_input_text

    try:
        tree = ast.parse(read_input_text(path, "script"), path)    # bounded, regular only
    except (OSError, SyntaxError, ValueError):
        return False
    line = frame.f_lineno
    for node in tree.body:
        if isinstance(node, ast.If) and _is_main_guard(node.test) and \
                node.lineno <= line <= (node.end_lineno or node.lineno):
            return True
    return False


def _is_main_guard(test: object) -> bool:
    import ast

    if not (isinstance(test, ast.Compare) and len(test.ops) == 1
            and isinstance(test.ops[0], ast.Eq)):
        return False
    sides = [test.left, test.comparators[0]]
    names = [s for s in sides if isinstance(s, ast.Name) and s.id == "__name__"]
    consts = [s for s in sides if isinstance(s, ast.Constant) and s.value == "__main__"]
    return bool(names and consts)


def _save_pickled(blob: bytes, out_dir: str, name: str) -> list[str]:
    """Worker side of :class:`FigureWriter`: unpickle a figure and write it."""
    import pickle

    import matplotlib

    matplotlib.use("Agg")
    return write_figure(pickle.loads(blob), Path(out_dir), name)


class FigureWriter:
    """Write report figures in worker processes while the next sections are computed.

    Rendering PNG and SVG takes most of a quick report's time, and it is independent of
    the analysis, so figures are pickled and saved by a small process pool as soon as their
    section is built. The workers die with this process
    (:func:`~elevator_analysis.robustness.executors.die_with_parent`). If no pool can be started,
    or if
    the script running this has no ``if __name__ == "__main__":`` guard around the call
    (a ``spawn`` worker would re-run the whole script), figures are written in this process.

    Parameters
    ----------
    out_dir : Path
        Report directory (figures go to ``out_dir/figures``).
    workers : int
        Worker processes; 0 writes serially.
    """

    def __init__(self, out_dir: Path, workers: int = 2):
        self.out_dir = Path(out_dir)
        self.written: dict[str, str] = {}
        """Figure name -> relative PNG path, for every figure submitted."""
        self._futures: list = []
        self._pool = None
        if workers > 0 and _main_module_is_guarded():
            try:
                import multiprocessing as mp
                import os
                from concurrent.futures import ProcessPoolExecutor

                from elevator_analysis.robustness.executors import die_with_parent

                self._pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"),
                                                 initializer=die_with_parent,
                                                 initargs=(os.getpid(),))
            except (OSError, ValueError, ImportError):  # pragma: no cover - restricted hosts
                self._pool = None

    def submit(self, fig, name: str) -> str:
        """Queue ``fig`` for writing (once per name); return the PNG's relative path."""
        import pickle

        import matplotlib.pyplot as plt

        if name in self.written:
            return self.written[name]
        if self._pool is None:
            self.written[name] = write_figure(fig, self.out_dir, name)[0]
        else:
            blob = pickle.dumps(fig)
            plt.close(fig)
            self._futures.append(self._pool.submit(_save_pickled, blob, str(self.out_dir),
                                                   name))
            self.written[name] = f"figures/{name}.png"
        return self.written[name]

    def wait(self) -> None:
        """Wait for every queued figure; re-raise the first failure."""
        try:
            for fut in self._futures:
                fut.result()
        finally:
            self.close()

    def close(self) -> None:
        """Wait for the figures being written, drop the queued ones, stop the workers."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def terminate(self) -> None:
        """Stop at once (an interrupted or failed report): queued and running figures are
        dropped, since the staging folder they would go to is removed anyway."""
        if self._pool is None:
            return
        from elevator_analysis.robustness.executors import end_pool

        pool, self._pool = self._pool, None
        end_pool(pool)      # its semaphores released before an interrupted command ends


def _inline_html(text: str) -> str:
    t = html.escape(text, quote=False)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", t)
    t = re.sub(r"(?<![*\w])\*([^*\s][^*]*)\*(?!\*)", r"<em>\1</em>", t)
    # links within the page only: [text](#anchor)
    t = re.sub(r"\[([^\]]+)\]\((#[A-Za-z0-9_-]+)\)", r'<a href="\2">\1</a>', t)
    return t


def _markdown_to_html(md: str) -> str:
    out, para, items = [], [], []

    def flush():
        if para:
            out.append("<p>" + _inline_html(" ".join(para)) + "</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{_inline_html(i)}</li>" for i in items) + "</ul>")
            items.clear()

    for line in md.strip().splitlines():
        s = line.strip()
        if not s:
            flush()
        elif s.startswith("### "):
            flush()
            out.append(f"<h3>{_inline_html(s[4:])}</h3>")
        elif s.startswith(("- ", "* ")):
            if para:
                flush()
            items.append(s[2:])
        elif items and line.startswith("  "):
            items[-1] += " " + s
        else:
            if items:
                flush()
            para.append(s)
    flush()
    return "\n".join(out)


FOLD_ROWS = 12
"""A table with more rows than this is folded on the page (``<details>``): its summary
line is the caption, the number of rows and the link to its CSV."""

_BLANK = {"", "-", "–", "—"}


def _numeric_columns(t: Table) -> list[bool]:
    """Whether each column holds numbers only (blanks and dashes aside): those are
    right-aligned, text columns left-aligned."""
    import numbers

    def number(v) -> bool:
        return isinstance(v, numbers.Number) and not isinstance(v, bool)

    return [any(number(row[j]) for row in t.rows)
            and all(number(row[j]) or (isinstance(row[j], str) and row[j].strip() in _BLANK)
                    for row in t.rows)
            for j in range(len(t.columns))]


def _fold_summary(t: Table, csv: str) -> str:
    return (f'{_inline_html(t.caption or t.name)} <span class="note">({len(t.rows)} rows; '
            f"{csv})</span>")


def _table_html(t: Table) -> str:
    num = _numeric_columns(t)

    def cls(j: int) -> str:
        return ' class="num"' if num[j] else ""

    head = "".join(f"<th{cls(j)}>{html.escape(c)}</th>" for j, c in enumerate(t.columns))
    body = "".join(
        "<tr>" + "".join(f"<td{cls(j)}>{html.escape(t.format_cell(v))}</td>"
                         for j, v in enumerate(row)) + "</tr>"
        for row in t.rows
    )
    csv = f'<a href="tables/{t.name}.csv">CSV</a>'
    folded = t.fold or len(t.rows) > FOLD_ROWS
    cap = f"<caption>{_inline_html(t.caption)}</caption>" if t.caption and not folded else ""
    table = (f'<table id="table-{t.name}">{cap}<thead><tr>{head}</tr></thead>'
             f"<tbody>{body}</tbody></table>")
    if folded:
        return (f'<details class="fold" id="fold-{t.name}"><summary>{_fold_summary(t, csv)}'
                f"</summary>{table}</details>")
    return table + f'<p class="settings">{csv}</p>'


def _table_md(t: Table) -> str:
    def esc(s: str) -> str:
        return s.replace("|", "\\|")

    num = _numeric_columns(t)
    folded = t.fold or len(t.rows) > FOLD_ROWS
    lines = []
    if folded:
        lines.append("<details><summary>" + _fold_summary(t, f'<a href="tables/{t.name}.csv">'
                                                            "CSV</a>") + "</summary>\n")
    elif t.caption:
        lines.append(f"**{t.caption}**\n")
    lines.append("| " + " | ".join(esc(c) for c in t.columns) + " |")
    lines.append("|" + "".join("---:|" if n else ":---|" for n in num))
    for row in t.rows:
        lines.append("| " + " | ".join(esc(t.format_cell(v)) for v in row) + " |")
    lines.append("\n</details>" if folded else f"\n[CSV](tables/{t.name}.csv)")
    return "\n".join(lines)


def _settings_lines(settings: dict) -> list[str]:
    return [f"`{k}` = {json.dumps(to_jsonable(v))}" for k, v in settings.items()]


def render_html(title: str, sections: list[Section], figure_files: dict[str, str]) -> str:
    """Render the whole report as one offline HTML page with a table of contents."""
    toc = "".join(f'<li><a href="#{s.id}">{html.escape(s.title)}</a></li>' for s in sections)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>",
        # An inline empty icon stops browsers from requesting /favicon.ico.
        '<link rel="icon" href="data:,">',
        "</head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<nav class="toc"><strong>Contents</strong><ol>{toc}</ol></nav>',
    ]
    for s in sections:
        parts.append(f'<section id="{s.id}"><h2>{html.escape(s.title)}</h2>')
        for b in s.blocks:
            if isinstance(b, Text):
                body = _markdown_to_html(b.markdown)
                parts.append(f'<details class="fold"><summary>{_inline_html(b.fold)}</summary>'
                             f"{body}</details>" if b.fold else body)
            elif isinstance(b, Table):
                parts.append(_table_html(b))
            elif isinstance(b, FigureBlock):
                png = figure_files[b.name]
                svg = png[:-4] + ".svg"
                fig_html = (
                    f'<figure id="fig-{b.name}"><img src="{png}" alt="{html.escape(b.caption)}">'
                    f"<figcaption>{_inline_html(b.caption)} "
                    f'(<a href="{svg}">SVG</a>)</figcaption></figure>'
                )
                parts.append(f'<details class="fold"><summary>Figure: {_inline_html(b.caption)}'
                             f'</summary>{fig_html}</details>' if b.fold else fig_html)
        if s.settings:
            items = "".join(f"<li>{_inline_html(x)}</li>" for x in _settings_lines(s.settings))
            parts.append(f'<details class="settings"><summary>Settings used</summary>'
                         f"<ul>{items}</ul></details>")
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts)


def render_markdown(title: str, sections: list[Section], figure_files: dict[str, str]) -> str:
    """Render the report as Markdown (the twin of the HTML page)."""
    lines = [f"# {title}", "", "## Contents", ""]
    lines += [f"{i}. [{s.title}](#{s.id})" for i, s in enumerate(sections, 1)]
    for s in sections:
        lines += ["", f'<a id="{s.id}"></a>', "", f"## {s.title}", ""]
        for b in s.blocks:
            if isinstance(b, Text) and b.fold:
                lines += [f"<details><summary>{_inline_html(b.fold)}</summary>", "",
                          b.markdown.strip(), "", "</details>", ""]
            elif isinstance(b, Text):
                lines += [b.markdown.strip(), ""]
            elif isinstance(b, Table):
                lines += [_table_md(b), ""]
            elif isinstance(b, FigureBlock):
                image = [f"![{b.caption}]({figure_files[b.name]})", "", f"*{b.caption}*", ""]
                lines += ([f"<details><summary>Figure: {_inline_html(b.caption)}</summary>", "",
                           *image, "</details>", ""] if b.fold else image)
        if s.settings:
            lines += ["Settings used:", ""] + [f"- {x}" for x in _settings_lines(s.settings)]
    return "\n".join(lines) + "\n"


def write_outputs(out_dir: Path, title: str, sections: list[Section], meta: dict,
                  writer: FigureWriter | None = None) -> dict:
    """Write figures, tables, ``index.html``, ``report.md`` and ``metrics.json``.

    Figures already handed to ``writer`` (see :class:`FigureWriter`) are not written again;
    the pages are written only once every figure is on disk.

    Returns a dictionary of the paths written.
    """
    out_dir = Path(out_dir)
    writer = writer or FigureWriter(out_dir, workers=0)
    figure_files: dict[str, str] = {}
    tables: list[str] = []
    names: set[str] = set()
    for s in sections:
        for b in s.blocks:
            if isinstance(b, FigureBlock | Table):
                key = ("fig:" if isinstance(b, FigureBlock) else "tab:") + b.name
                if key in names:
                    raise ValueError(f"duplicate report block name {b.name!r} in {s.id}")
                names.add(key)
            if isinstance(b, FigureBlock):
                figure_files[b.name] = writer.submit(b.figure, b.name)
            elif isinstance(b, Table):
                atomic_write_text(out_dir / "tables" / f"{b.name}.csv", b.to_csv())
                tables.append(f"tables/{b.name}.csv")
    writer.wait()
    metrics = {"meta": meta,
               "findings": [f.to_dict() for s in sections for f in s.findings]}
    for s in sections:
        metrics[s.id] = {"title": s.title, "metrics": s.metrics, "settings": s.settings}
    atomic_write_text(out_dir / "metrics.json", json.dumps(to_jsonable(metrics), indent=2))
    atomic_write_text(out_dir / "index.html", render_html(title, sections, figure_files))
    atomic_write_text(out_dir / "report.md", render_markdown(title, sections, figure_files))
    return {
        "html": str(out_dir / "index.html"),
        "markdown": str(out_dir / "report.md"),
        "metrics": str(out_dir / "metrics.json"),
        "figures": sorted(figure_files.values()),
        "tables": tables,
    }
