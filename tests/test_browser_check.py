"""The browser check names each defect a reader would see, on the page that has it.

A two-page book is built with the book's own ``_config.yml`` (so with MathJax
served from the build): the root page is clean, the other carries one of each
defect. Needs Chromium; ``check_book`` installs Debian's package through the
same code path as ``make browser-check`` when it is missing.
"""

from __future__ import annotations

import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
import browser_check as bc  # noqa: E402
import hirl_sphinx  # noqa: E402


def tiny_png(path: Path) -> None:
    """A valid 2x2 grey PNG, written by hand."""
    raw = b"".join(b"\0" + b"\x80" * 6 for _ in range(2))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


GOOD = """# A clean page

Inline math $a^2 + b^2 = c^2$ and a display:

$$
\\sum_{t=0}^{T} \\gamma^t R(s_t, a_t)
$$

![a grey square](square.png)

See [the other page](bad.md).
"""

BAD = r"""# A page with every defect

<p class="tex2jax_ignore">left raw: \(x + y\)</p>

<p>dollars left raw: $\alpha + \beta$</p>

<img src="missing.png" alt="an image that is not there">

<img src="https://cdn.example.com/pixel.png" alt="an image from outside the build">

<div class="cell_output"><pre>np.float64(0.5)</pre></div>

<div class="cell_output"><pre>success rate nan</pre></div>

<div class="cell_output"><pre>Traceback (most recent call last):</pre></div>

<div class="cell_output"><p>| claim | verdict | |---|---| | C1 | partly |</p></div>

<a href="nowhere.html">a page that does not exist</a>
and <a href="index.html#no-such-section">a section that does not exist</a>.
"""


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("book")
    cfg = yaml.safe_load((REPO / "_config.yml").read_text())
    cfg["sphinx"]["local_extensions"] = {"hirl_sphinx": str(REPO / "tools")}
    cfg.pop("bibtex_bibfiles", None)
    (root / "_config.yml").write_text(yaml.safe_dump(cfg))
    (root / "_toc.yml").write_text("format: jb-book\nroot: index\nchapters:\n  - file: bad\n")
    (root / "index.md").write_text(GOOD)
    (root / "bad.md").write_text(BAD)
    tiny_png(root / "square.png")
    jb = Path(sys.executable).parent / "jupyter-book"
    proc = subprocess.run([str(jb), "build", str(root), "--path-output", str(root)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    html = root / "_build" / "html"
    result = bc.check_book(html, screens=root / "screens", max_height=2000)
    return html, root / "screens", result


def test_the_clean_page_passes_with_math_served_from_the_build(built):
    html, screens, result = built
    assert result["index.html"] == []
    assert (html / "_static" / "mathjax" / "tex-chtml.js").exists()
    assert "cdn.jsdelivr" not in (html / "index.html").read_text()
    assert (screens / "index.png").stat().st_size > 1000


@pytest.mark.parametrize("kind, detail", [
    ("raw TeX", r"\(x + y\)"),
    ("raw TeX", r"$\alpha + \beta$"),
    ("image does not load", "missing.png"),
    ("request outside the build", "https://cdn.example.com/pixel.png"),
    ("bad text in an output", "np.float64(0.5)"),
    ("bad text in an output", "nan"),
    ("bad text in an output", "Traceback"),
    ("bad text in an output", "| claim | verdict |"),
    ("broken internal link", "nowhere.html"),
    ("broken internal link", "index.html#no-such-section"),
])
def test_each_defect_is_named_on_its_page(built, kind, detail):
    _, _, result = built
    assert any(msg.startswith(kind) and detail in msg for msg in result["bad.html"]), result["bad.html"]


def test_paper_figure_numbers_are_read_from_captions():
    assert hirl_sphinx.figure_number("Fig. 7 [A]: success rate") == "7A"
    assert hirl_sphinx.figure_number("Fig. 2 of the paper, rebuilt") == "2"
    assert hirl_sphinx.figure_number("Fig. 12 rebuilt: x") == "12"
    assert hirl_sphinx.figure_number("Learned values (see Fig. 3)") is None


def test_code_cells_without_a_display_tag_are_folded():
    nb = {"cells": [
        {"cell_type": "code", "metadata": {}},
        {"cell_type": "code", "metadata": {"tags": ["show-input"]}},
        {"cell_type": "code", "metadata": {"tags": ["parameters"]}},
        {"cell_type": "code", "metadata": {"tags": ["remove-cell"]}},
        {"cell_type": "code", "metadata": {"tags": ["other"]}},
        {"cell_type": "markdown", "metadata": {}},
    ]}
    tags = [c["metadata"].get("tags") for c in hirl_sphinx.fold_code_cells(nb)["cells"]]
    assert tags == [["hide-input"], ["show-input"], ["parameters"], ["remove-cell"],
                    ["other", "hide-input"], None]


def test_build_time_sums_the_recorded_chapters_only():
    timings = {"book/mdp": 30.0, "book/index": 6.0, "book/old": 999.0, "__all__": 1.0}
    assert hirl_sphinx.build_seconds(timings, ["book/mdp", "book/index", "book/new"]) == 36.0
