"""Transition State Clustering: wall-clock time of one fit, and how it grows.

    .venv/bin/python benchmarks/bench_segmentation.py

The data are demonstrations of the 4-D switched linear system of
:mod:`hirl.synthetic` (a vehicle: straight, turn, straight, turn, straight), with the
regime durations scaled so that every demonstration has exactly ``T`` steps. Each cell
is the median of ``REPEATS`` fits with different seeds. The peer is the dominant step
on its own: one scikit-learn ``BayesianGaussianMixture`` (same truncation, priors and
tolerance) fitted to the same windows; the ratio says what the rest of TSC (windows,
labels, the second mixture, pruning) costs on top of it.

Goal (issue 3): 5 demonstrations x 200 steps x 4 dimensions in under a second on the
2-core CI machine. A table is printed; a plot is saved to ``_build/benchmarks/``.
"""

from __future__ import annotations

import statistics
import time
import warnings
from pathlib import Path

import numpy as np

from hirl.book import machine_description
from hirl.segmentation import TransitionStateClustering, stack_windows
from hirl.synthetic import switched_linear_system, vehicle_regimes

REPEATS = 3
GOAL_SECONDS = 1.0
OUT = Path(__file__).resolve().parent.parent / "_build" / "benchmarks"


def demonstrations(n_demos: int, T: int, seed: int):
    base = np.full(5, (T - 1) // 5)
    base[: (T - 1) - base.sum()] += 1  # the five regimes add up to T - 1 steps
    return switched_linear_system(
        n_demos, matrices=vehicle_regimes(durations=base), durations=base, jitter=0, random_state=seed
    ).demonstrations


def time_fit(n_demos: int, T: int) -> tuple[float, float, int]:
    """Median seconds of a TSC fit and of the peer mixture alone; number of windows."""
    tsc_times, peer_times = [], []
    for seed in range(REPEATS):
        demos = demonstrations(n_demos, T, seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = time.perf_counter()
            tsc = TransitionStateClustering(random_state=seed).fit(demos)
            tsc_times.append(time.perf_counter() - t)
            # The peer: the stage-1 mixture alone, refitted with the same settings.
            Z = np.vstack([stack_windows(d, tsc.window) for d in demos])
            Z = (Z - tsc.window_loc_) / tsc.window_scale_
            t = time.perf_counter()
            tsc._fit_mixture(Z, seed, "peer", tsc.prior_weight)
            peer_times.append(time.perf_counter() - t)
    n_windows = n_demos * (T - 1)
    return statistics.median(tsc_times), statistics.median(peer_times), n_windows


def table(title: str, rows) -> None:
    print(f"\n{title}")
    print(f"{'N':>4} {'T':>5} {'windows':>8} {'TSC [s]':>9} {'mixture [s]':>12} {'ratio':>6}")
    for n, T, w, a, b in rows:
        print(f"{n:>4} {T:>5} {w:>8} {a:>9.3f} {b:>12.3f} {a / b:>6.2f}")


def main() -> None:
    print(f"TSC benchmark on {machine_description()}; median of {REPEATS} seeds per cell")
    TransitionStateClustering(random_state=0).fit(demonstrations(2, 50, 0))  # warm imports

    t, peer, w = time_fit(5, 200)
    verdict = "meets" if t < GOAL_SECONDS else "MISSES"
    print(f"\n5 demonstrations x 200 steps x 4 dims: {t:.3f} s "
          f"(stage-1 mixture alone {peer:.3f} s); {verdict} the {GOAL_SECONDS:.0f} s goal")

    by_n = [(n, 200, *time_fit(n, 200)) for n in (2, 5, 10, 20)]
    by_n = [(n, T, w, a, b) for n, T, a, b, w in by_n]
    table("Growth with the number of demonstrations (T = 200)", by_n)
    by_T = [(5, T, *time_fit(5, T)) for T in (50, 100, 200, 400, 800)]
    by_T = [(n, T, w, a, b) for n, T, a, b, w in by_T]
    table("Growth with the length of the demonstrations (N = 5)", by_T)

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # plotting is optional
        return
    OUT.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for rows, label in ((by_n, "vary N (T = 200)"), (by_T, "vary T (N = 5)")):
        w = [r[2] for r in rows]
        ax.loglog(w, [r[3] for r in rows], "o-", label=f"TSC, {label}")
        ax.loglog(w, [r[4] for r in rows], "x--", label=f"mixture alone, {label}")
    ax.axhline(GOAL_SECONDS, color="gray", lw=0.8)
    ax.set_xlabel("windows (N (T - 1))")
    ax.set_ylabel("seconds per fit")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "segmentation_scaling.png", dpi=120)
    print(f"\nplot: {OUT / 'segmentation_scaling.png'}")


if __name__ == "__main__":
    main()
