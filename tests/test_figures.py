"""The book's figure style and the verdict boxes, against written-out definitions."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from hirl import figures as F  # noqa: E402
from hirl import verdicts as V  # noqa: E402


def test_readable_font_size_scales_with_the_width_beyond_the_page():
    assert F.readable_font_size(5.0, min_pt=9, page_width_in=7.5) == 9.0   # narrower: shown unscaled
    assert F.readable_font_size(15.0, min_pt=9, page_width_in=7.5) == 18.0  # shown at half size
    with pytest.raises(ValueError, match="fig_width_in"):
        F.readable_font_size(0.0)


def test_enforce_min_font_raises_small_text_and_leaves_large_text():
    fig, (a, b) = plt.subplots(1, 2, figsize=(15, 3))
    a.set_title("small", fontsize=6)
    b.set_title("large", fontsize=30)
    a.tick_params(labelsize=5)
    from matplotlib.text import Text

    assert F.enforce_min_font(fig, min_pt=9) > 0
    assert all(t.get_fontsize() >= 18.0 for t in fig.findobj(Text))   # 9 pt at half size
    assert a.title.get_fontsize() == 18.0 and b.title.get_fontsize() == 30.0
    assert F.enforce_min_font(fig, min_pt=9) == 0   # nothing left to raise
    assert a.xaxis.get_major_ticks()[0].label1.get_fontsize() == 18.0
    plt.close(fig)


def test_the_figure_hook_enforces_the_size_when_the_figure_is_drawn():
    fig, ax = plt.subplots(figsize=(7.5, 3))
    F.book_figure_hook(fig)
    ax.set_title("set after creation", fontsize=5)
    fig.canvas.draw()
    assert ax.title.get_fontsize() == F.MIN_FONT_PT
    plt.close(fig)


ENTRIES = [
    {"id": "C1", "scope": "FO", "verdict": "not reproduced", "measured": "HIRL 0.1 | IRL 0.2",
     "chapter": "parking", "figure": "fig-parking-curves", "inconclusive_because": []},
    {"id": "C7", "scope": None, "verdict": "inconclusive", "measured": "both 0",
     "chapter": "parking", "figure": None, "inconclusive_because": ["HIRL's best success >= 0.1"]},
    {"id": "C8", "scope": None, "verdict": "reproduced", "measured": "x", "chapter": "acrobot",
     "figure": None},
]


def test_the_verdict_box_lists_this_chapters_claims_with_badge_reason_and_link():
    box = V.verdict_box("parking", ENTRIES)
    assert box.startswith("```{admonition}") and box.endswith("```")
    rows = [l for l in box.splitlines() if l.startswith(("| C", "| {ref}`C"))]
    assert len(rows) == 2   # C8 belongs to another chapter
    assert "{ref}`C1 (FO) <fig-parking-curves>`" in rows[0]
    assert "{bdg-danger}`not reproduced`" in rows[0] and "HIRL 0.1 \\| IRL 0.2" in rows[0]
    assert "{bdg-secondary}`inconclusive`" in rows[1]
    assert "precondition failed: HIRL's best success >= 0.1" in rows[1]
    assert "no verdict" in V.verdict_box("mdp", ENTRIES)
    with pytest.raises(ValueError, match="unknown verdict"):
        V.badge("maybe")


def test_the_scorecard_links_each_claim_to_its_chapters():
    rows = [{"id": "C1", "claim": "a", "verdict": "partly", "entries": ENTRIES[:2]},
            {"id": "C2", "claim": "b", "verdict": "not tested", "entries": []}]
    table = V.scorecard_table(rows).splitlines()
    assert table[2] == "| C1 | {bdg-warning}`partly` | a | {doc}`parking` |"
    assert table[3].startswith("| C2 | {bdg-light}`not tested`")
    assert len(V.scorecard_table(rows, show_untested=False).splitlines()) == 3


def test_draw_region_puts_the_ellipse_on_the_regions_boundary():
    import numpy as np

    cov = np.array([[0.09, 0.04], [0.04, 0.04]])
    mean, z = np.array([1.0, -2.0]), 2.0
    fig, ax = plt.subplots()
    F.draw_region(ax, mean, cov, z, color="C3")
    (patch,) = ax.patches
    # the end point of each Bezier segment lies on the ellipse (its control points do not)
    boundary = np.array([v[-2:] for v, code in patch.get_path().iter_segments(patch.get_patch_transform())
                         if code != matplotlib.path.Path.CLOSEPOLY])
    assert len(boundary) >= 8
    e = boundary - mean
    np.testing.assert_allclose(np.einsum("ni,ij,nj->n", e, np.linalg.inv(cov), e), z**2, rtol=1e-6)
    assert not patch.get_fill()
    plt.close(fig)
