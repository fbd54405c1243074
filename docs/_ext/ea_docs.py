"""Sphinx helpers of the elevator-analysis docs: the gallery's image scraper, the check that
the API reference lists exactly the public names, and the escape of ``|x|`` in docstrings.

``saved_pngs`` is named in ``sphinx_gallery_conf["image_scrapers"]`` by its import path
(a function object in the configuration could not be pickled with the environment).
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent


def _gallery_out() -> Path:
    return Path(os.environ["EA_TOUR_OUT"])


def saved_pngs(block, block_vars, gallery_conf) -> str:
    """sphinx-gallery scraper: the PNG files the code block just saved.

    The toolkit's figures never touch pyplot (``ea.save_figure(result.plot(), path)``), so
    a block's figures are the files it wrote into ``$EA_TOUR_OUT``; each new or rewritten
    one is copied to the gallery's next image path and shown under the block.
    """
    from sphinx_gallery.scrapers import figure_rst

    seen = gallery_conf.setdefault("_ea_seen", {})
    images = []
    for png in sorted(_gallery_out().glob("*.png")):
        stamp = png.stat().st_mtime_ns
        if seen.get(str(png)) == stamp:
            continue
        seen[str(png)] = stamp
        target = Path(next(block_vars["image_path_iterator"]))
        shutil.copyfile(png, target)
        images.append(target)
    return figure_rst(images, gallery_conf["src_dir"])


def reference_names(text: str) -> set[str]:
    """The names listed under the ``.. autosummary::`` directives of ``text``."""
    listed: set[str] = set()
    for block in re.findall(r"\.\. autosummary::\n((?:[ \t]+.*\n|[ \t]*\n)+)", text):
        listed |= {ln.strip() for ln in block.splitlines()
                   if ln.strip() and not ln.strip().startswith(":")}
    return listed


def _check_reference(app) -> None:
    """Warn (an error under ``-W``) for a public name missing from ``reference.rst`` or a
    listed name that is not public."""
    from sphinx.util import logging

    import elevator_analysis

    listed = reference_names((DOCS / "reference.rst").read_text(encoding="utf-8"))
    public = set(elevator_analysis.__all__)
    log = logging.getLogger(__name__)
    for name in sorted(public - listed):
        log.warning(f"public name elevator_analysis.{name} is missing from docs/reference.rst")
    for name in sorted(listed - public):
        log.warning(f"docs/reference.rst lists {name}, not in elevator_analysis.__all__")


_LITERAL = re.compile(r"(``.+?``|`[^`]+`_?)")


def absolute_value_bars(lines: list[str]) -> list[str]:
    """``lines`` of reST with each ``|`` of prose escaped, so that ``|a|`` reads as the
    absolute value it means and not as a substitution (the package's docstrings use none).

    Inline literals and roles, doctest lines (``>>>``, ``...``, their output) and literal
    blocks (after ``::``) are left as they are.

    Examples
    --------
    >>> absolute_value_bars(["peak |a| and ``|x|``", ">>> abs(-1) | 0", "1"])
    ['peak \\|a\\| and ``|x|``', '>>> abs(-1) | 0', '1']
    """
    out, in_code, literal_indent, pending = [], False, None, False
    for line in lines:
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if pending and stripped:
            literal_indent, pending = indent, False
        if literal_indent is not None:
            if stripped and indent < literal_indent:
                literal_indent = None
            else:
                out.append(line)
                continue
        if stripped.startswith((">>>", "... ")) or stripped == "...":
            in_code = True
        elif not stripped:
            in_code = False
        if in_code or "|" not in line:
            out.append(line)
        else:
            parts = _LITERAL.split(line)
            out.append("".join(part if i % 2 else part.replace("|", "\\|")
                               for i, part in enumerate(parts)))
        if stripped.endswith("::") and not in_code:
            pending = True
    return out


def _escape_bars(app, what, name, obj, options, lines) -> None:
    lines[:] = absolute_value_bars(lines)


def _fresh_gallery_out(app) -> None:
    """Empty the folder the gallery's scripts save their figures into."""
    shutil.rmtree(_gallery_out(), ignore_errors=True)
    _gallery_out().mkdir(parents=True, exist_ok=True)


def setup(app):
    app.connect("builder-inited", _check_reference)
    app.connect("builder-inited", _fresh_gallery_out, priority=100)
    # after numpydoc (priority 500) has turned the numpydoc sections into reST
    app.connect("autodoc-process-docstring", _escape_bars, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
