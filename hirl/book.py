"""Small helpers the chapters share: where results go, and timing a chapter.

Chapters write every table and figure's numbers as machine-readable files under
``_build/results/`` so that two builds can be diffed. ``make`` sets
``HIRL_RESULTS_DIR``; run by hand, a chapter writes to ``_build/results`` under
the repository root.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

__all__ = ["results_dir", "write_json", "write_csv", "ChapterTimer", "machine_description", "glue"]

_REPO = Path(__file__).resolve().parent.parent


def results_dir() -> Path:
    d = Path(os.environ.get("HIRL_RESULTS_DIR", _REPO / "_build" / "results"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float):
        # 17 significant digits round-trip a double exactly: equal runs give equal files.
        return float(repr(x)) if np.isfinite(x) else None
    return x


def write_json(name: str, data) -> Path:
    """Write ``data`` to ``results_dir()/name`` (sorted keys, so builds diff cleanly)."""
    path = results_dir() / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_plain(data), indent=1, sort_keys=True) + "\n")
    return path


def write_csv(name: str, header: list[str], rows) -> Path:
    """Write a table as CSV; floats with 17 significant digits."""
    import csv

    path = results_dir() / name
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row])
    return path


def machine_description() -> str:
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


class ChapterTimer:
    """Wall-clock time of a chapter's execution, started in its first cell."""

    def __init__(self):
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


def glue(name: str, value, display: bool = False):
    """myst-nb's ``glue`` that first turns numpy scalars into Python numbers.

    myst-nb formats a glued number from its ``text/plain`` repr, and numpy 2 writes
    ``np.float64(0.5)`` there, which the format spec ``{glue:text}`key:.2f``` cannot read.
    """
    from myst_nb import glue as _glue

    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    return _glue(name, value, display=display)
