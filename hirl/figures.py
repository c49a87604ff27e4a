"""Plotting helpers shared by the chapters (matplotlib), and the book's figure style.

The style: a figure is shown at the width of the text column, about
``PAGE_WIDTH_IN`` inches, so a wider figure is scaled down and its text with it.
``readable_font_size`` is the smallest font, in points, that still reads as
``MIN_FONT_PT`` at page width; ``enforce_min_font`` raises every text of a figure
to it just before the figure is drawn. ``tools/matplotlibrc`` (which
``tools/execute_chapters.py`` points every chapter's kernel at) installs that
as a figure hook, so every chapter's figures get it without a line of their own.
"""

from __future__ import annotations

import numpy as np

from .stats import mean_ci

__all__ = ["plot_mean_ci", "draw_grid_values", "draw_grid_map", "draw_region", "readable_font_size",
           "enforce_min_font", "book_figure_hook", "MIN_FONT_PT", "PAGE_WIDTH_IN"]

#: Smallest font a reader should see at page width [pt].
MIN_FONT_PT = 9.0
#: Width at which a figure is shown without scaling [in] (the theme's text column at 100 dpi).
PAGE_WIDTH_IN = 7.5


def readable_font_size(fig_width_in: float, min_pt: float = MIN_FONT_PT,
                       page_width_in: float = PAGE_WIDTH_IN) -> float:
    """The font size [pt] that shows as ``min_pt`` once a figure this wide is fitted to the page."""
    if not np.isfinite(fig_width_in) or fig_width_in <= 0:
        raise ValueError(f"fig_width_in must be a positive width in inches, got {fig_width_in!r}")
    if min_pt <= 0 or page_width_in <= 0:
        raise ValueError(f"min_pt and page_width_in must be positive, got {min_pt!r}, {page_width_in!r}")
    return float(min_pt * max(1.0, fig_width_in / page_width_in))


def enforce_min_font(fig, min_pt: float = MIN_FONT_PT) -> int:
    """Raise every text of ``fig`` smaller than ``readable_font_size`` to it; returns how many were raised."""
    from matplotlib.text import Text

    size = readable_font_size(fig.get_figwidth(), min_pt)
    raised = 0
    for ax in fig.axes:   # tick labels are made at draw time from the axis' label size
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            ticks = axis.get_major_ticks()
            if ticks and ticks[0].label1.get_fontsize() < size:
                ax.tick_params(axis=name, labelsize=size)
                raised += 1
    for t in fig.findobj(Text):
        if t.get_fontsize() < size:
            t.set_fontsize(size)
            raised += 1
    return raised


def book_figure_hook(fig) -> None:
    """``figure.hooks`` entry: ``enforce_min_font`` runs each time the figure is drawn.

    When it had to raise a font of a figure laid out once by ``tight_layout``
    (no layout engine left on the figure), the layout is redone so that the
    larger labels do not overlap.
    """
    import warnings

    draw = fig.draw

    def draw_readable(renderer):
        if enforce_min_font(fig) and fig.get_layout_engine() is None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")   # "not compatible with tight_layout" for odd axes
                fig.tight_layout()
        return draw(renderer)

    fig.draw = draw_readable


def plot_mean_ci(ax, x, values, label=None, color=None, level=0.95, **kw):
    """Plot the mean over seeds (axis 0 of ``values``) with a shaded t-interval."""
    ci = mean_ci(values, axis=0, level=level)
    (line,) = ax.plot(x, ci.mean, label=label, color=color, **kw)
    ax.fill_between(x, ci.low, ci.high, color=line.get_color(), alpha=0.2, linewidth=0)
    return line


def draw_grid_values(ax, free, cells, values, cmap="viridis", arrows=None, goals=(), start=None,
                     vmin=None, vmax=None, colorbar=True):
    """Draw per-cell values on a grid map.

    ``free`` (rows, cols) bool map; ``cells`` (n, 2) row/col of each value;
    ``values`` (n,); ``arrows`` optional (n,) actions 0..3 (up, down, left, right)
    drawn as arrows; ``goals`` list of (row, col) labelled 0, 1, ...
    """
    img = np.full(free.shape, np.nan)
    img[cells[:, 0], cells[:, 1]] = values
    masked = np.ma.masked_invalid(img)
    im = ax.imshow(masked, cmap=cmap, vmin=vmin, vmax=vmax, origin="upper")
    walls = np.where(free, np.nan, 1.0)
    ax.imshow(np.ma.masked_invalid(walls), cmap="Greys", vmin=0, vmax=1.2, origin="upper")
    if arrows is not None:
        d = np.array([[0, -1], [0, 1], [-1, 0], [1, 0]], dtype=float) * 0.35  # (dx, dy) in image coords
        for (r, c), a in zip(cells, arrows):
            ax.annotate("", xy=(c + d[a, 0], r + d[a, 1]), xytext=(c - d[a, 0], r - d[a, 1]),
                        arrowprops=dict(arrowstyle="->", color="white", lw=0.8))
    for i, (r, c) in enumerate(goals):
        ax.text(c, r, str(i), ha="center", va="center", color="red", fontsize=10, fontweight="bold")
    if start is not None:
        ax.text(start[1], start[0], "S", ha="center", va="center", color="orange", fontweight="bold")
    ax.set_xticks([])
    ax.set_yticks([])
    if colorbar:
        ax.figure.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    return im


def draw_grid_map(ax, env, paths=(), subgoals=(), title=None):
    """The map of a grid domain, with demonstration paths and learned sub-goals.

    ``paths``: sequences of (row, col); ``subgoals``: ordered (row, col) drawn as
    numbered circles. The true goals are the red digits.
    """
    from matplotlib.patches import Circle

    ax.imshow(np.where(env.free, 1.0, 0.25), cmap="Greys_r", vmin=0, vmax=1, origin="upper")
    rng = np.random.default_rng(0)
    for p in paths:
        p = np.asarray(p, dtype=float) + rng.uniform(-0.12, 0.12, size=2)  # separate overlapping paths
        ax.plot(p[:, 1], p[:, 0], lw=1, alpha=0.7)
    for i, (r, c) in enumerate(env.goals):
        ax.text(c, r, str(i), ha="center", va="center", color="red", fontsize=12, fontweight="bold")
    ax.text(env.start[1], env.start[0], "S", ha="center", va="center", color="orange", fontweight="bold")
    for i, (r, c) in enumerate(subgoals):
        ax.add_patch(Circle((c, r), 0.42, fill=False, ec="blue", lw=1.5))
        ax.text(c + 0.32, r - 0.32, str(i + 1), color="blue", fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)


def draw_region(ax, mean, cov, z, **kw) -> None:
    """The region {x : (x - mean)' cov^-1 (x - mean) <= z^2} of the first two coordinates,
    as an unfilled ellipse: semi-axes z sqrt(eigenvalue), along the eigenvectors. A sub-goal
    region of Transition State Clustering, or a true target region; ``kw`` styles the line."""
    from matplotlib.patches import Ellipse

    w, V = np.linalg.eigh(cov[:2, :2])
    ang = np.degrees(np.arctan2(V[1, 1], V[0, 1]))
    ax.add_patch(Ellipse(mean[:2], 2 * z * np.sqrt(w[1]), 2 * z * np.sqrt(w[0]), angle=ang, fill=False, **kw))
