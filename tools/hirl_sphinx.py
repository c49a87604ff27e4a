"""The book's own Sphinx extension: how the rendered pages look to a reader.

Loaded by ``_config.yml`` (``sphinx.local_extensions``). It

- serves MathJax 3 from the build (``_static/mathjax``, copied from the pinned
  PyPI package ``sphinx-mathjax-offline``), so formulas render with no network;
- folds plumbing code: every code cell without a tag gets ``hide-input`` (a
  "show code" toggle stays on the page); a ``show-input`` tag keeps a
  reader-facing cell open, and cells tagged ``parameters`` stay open, since they
  say how to rerun the chapter;
- numbers figures so that the numbers mean something: a figure whose caption
  starts with the paper's number ("Fig. 7 [A]: ...", "Fig. 2 of the paper ...")
  is referred to by that number ("Fig. 7A") and its caption shows no second
  number; the book's own figures are numbered by chapter ("Fig. 9.2");
- provides the role ``{build-minutes}`total``` for the front page: the sum of
  the execution times that ``tools/execute_chapters.py`` recorded for the
  chapters of this build, read when the HTML is rendered, that is after every
  chapter (the front page included) has run;
- adds ``_static/hirl.css`` (code lines wrap instead of being cut off; verdict
  colours).
"""

from __future__ import annotations

import json
import os
import re
from importlib import metadata
from pathlib import Path

from docutils import nodes

HERE = Path(__file__).resolve().parent
#: Caption openings that name the paper's figure: "Fig. 7 [A]: ...", "Fig. 2 of the paper".
PAPER_FIG = re.compile(r"^\s*Fig\.\s*(\d+)(?:\s*\[([A-Za-z])\])?")
#: Tags that already decide how a cell is shown.
SHOWN_TAGS = {"show-input", "parameters", "injected-parameters"}


def mathjax_dir() -> Path:
    """MathJax 3's files inside the installed ``sphinx-mathjax-offline``."""
    dist = metadata.distribution("sphinx-mathjax-offline")
    path = Path(dist.locate_file("sphinx-mathjax-offline/static/mathjax"))
    if not (path / "tex-chtml.js").exists():
        raise FileNotFoundError(f"MathJax's tex-chtml.js is not under {path}; reinstall sphinx-mathjax-offline")
    return path


def fold_code_cells(nb: dict) -> dict:
    """Add ``hide-input`` to every code cell that carries no tag deciding its display."""
    for cell in nb.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if SHOWN_TAGS & set(tags) or any(t.startswith(("hide-", "remove-")) for t in tags):
            continue
        tags.append("hide-input")
    return nb


def _source_read(app, docname, source):
    path = app.env.doc2path(docname)
    if str(path).endswith(".ipynb"):
        nb = json.loads(source[0])
        source[0] = json.dumps(fold_code_cells(nb))


def results_dir(app) -> Path:
    env = os.environ.get("HIRL_RESULTS_DIR")
    return Path(env) if env else Path(app.srcdir).parent / "results"


def build_seconds(timings: dict, chapters) -> float:
    """Sum of the recorded execution times of ``chapters`` (missing ones count 0)."""
    return float(sum(timings.get(c, 0.0) for c in chapters))


def _build_minutes_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    env = inliner.document.settings.env
    path = results_dir(env.app) / "timings.json"
    timings = json.loads(path.read_text()) if path.exists() else {}
    chapters = [d for d in env.found_docs if (Path(env.srcdir) / (d + ".ipynb")).exists()]
    return [nodes.Text(f"{build_seconds(timings, chapters) / 60:.1f}")], []


def toc_order(env) -> list[str]:
    """Documents in reading order (depth first through the toctrees), root first."""
    out, seen = [], set()

    def walk(doc):
        if doc in seen:
            return
        seen.add(doc)
        out.append(doc)
        for child in env.toctree_includes.get(doc, []):
            walk(child)

    walk(env.config.root_doc)
    return out


def figure_number(caption: str) -> str | None:
    """The paper's figure number a caption opens with ("7A" for "Fig. 7 [A]: ..."), else None."""
    m = PAPER_FIG.match(caption)
    return None if m is None else m.group(1) + (m.group(2) or "").upper()


def _renumber_figures(app, env):
    order = toc_order(env)
    for chapter, doc in enumerate(order):
        figs = env.toc_fignumbers.get(doc, {}).get("figure")
        if not figs:
            continue
        doctree = env.get_doctree(doc)
        captions = {}
        for fig in doctree.findall(nodes.figure):
            cap = next(iter(fig.findall(nodes.caption)), None)
            for i in fig["ids"]:
                captions[i] = cap.astext() if cap is not None else ""
        own = 0
        for fig_id in figs:   # in the order Sphinx met them
            paper = figure_number(captions.get(fig_id, ""))
            if paper:
                figs[fig_id] = (paper,)
            else:
                own += 1
                figs[fig_id] = (f"{chapter}.{own}",)
    return []


def _mark_paper_figures(app, doctree):
    # The caption already opens with the paper's number: do not print a second one.
    for fig in doctree.findall(nodes.figure):
        cap = next(iter(fig.findall(nodes.caption)), None)
        if cap is not None and figure_number(cap.astext()):
            fig["classes"].append("paper-figure")


def _copy_mathjax(app, exc):
    if exc is not None or app.builder.format != "html":
        return
    from sphinx.util.fileutil import copy_asset

    copy_asset(str(mathjax_dir()), os.path.join(app.outdir, "_static", "mathjax"))


def _config_inited(app, config):
    config.mathjax_path = "mathjax/tex-chtml.js"
    config.html_static_path = list(config.html_static_path) + [str(HERE / "static")]
    config.numfig = True
    config.numfig_format = {**(config.numfig_format or {}), "figure": "Fig. %s"}


def setup(app):
    app.connect("config-inited", _config_inited)
    app.connect("source-read", _source_read)
    app.connect("env-get-updated", _renumber_figures, priority=900)
    app.connect("doctree-read", _mark_paper_figures)
    app.connect("build-finished", _copy_mathjax)
    app.add_role("build-minutes", _build_minutes_role)
    app.add_css_file("hirl.css")
    return {"parallel_read_safe": True, "parallel_write_safe": True}
