"""The development measurement that chose parking's declared learner (not a benchmark).

Run: ``.venv/bin/python benchmarks/parking_learner_dev.py`` (about 8 min on an idle
2-core machine). The tile learner of ``book/parking.md`` (8 tilings, epsilon 0.3, rate
0.1, discount 0.9, the authors' 1M steps per seed) trained on the success reward
only, on DEVELOPMENT seeds 0-9 and 10-19, with the exploration options of
:func:`hirl.linear_q.linear_q_learning` (optimistic ``q_init``, Watkins's
``trace_decay``). Writes ``benchmarks/parking_learner_dev.csv`` (one row per setting
and seed block: the final success of each seed), which the parking chapter shows as
the table its declared learner was chosen from. No learned reward and no held-out seed
is looked at. Deterministic: a rerun writes the same file.

The decayed-rate rows were added after the reported learner missed its competence
level (0.785 of the reported seeds parked, against 0.8) because its greedy policy moved
between checks: the declared Q(lambda) 0.9 with the authors' decayed rate (rlpy's
"boyan" mode with their ``N0 = 100``: ``rate_decay`` of
:func:`hirl.linear_q.linear_q_learning`), and with ``N0 = 1000`` (their decay was set
for their episode counts; our 1M steps hold tens of thousands of short, crashing
episodes). The rule, written before these rows were run: the FO setting with the
highest mean final success over both development blocks (20 seeds) is declared, so
the constant rate stays declared unless a decayed rate beats its 0.877.
"""

from __future__ import annotations

import csv
import os
import time
from pathlib import Path

import numpy as np

from hirl.parking import run_parking_condition

GRID = dict(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)  # the chapter's cells
STEPS = 1_000_000
# (label, q_init, trace_decay, rate_decay (None: constant rate), observation, seed blocks)
SETTINGS = [
    ("one-step Q, Q0 = 0", 0.0, 0.0, None, "FO", (0, 10)),
    ("Q(lambda) 0.5, Q0 = 0", 0.0, 0.5, None, "FO", (0, 10)),
    ("Q(lambda) 0.9, Q0 = 0 (authors' lambda)", 0.0, 0.9, None, "FO", (0, 10)),
    ("one-step Q, optimistic Q0 = 0.1", 0.1, 0.0, None, "FO", (0,)),
    ("one-step Q, optimistic Q0 = 0.3", 0.3, 0.0, None, "FO", (0,)),
    ("one-step Q, optimistic Q0 = 1 (largest return)", 1.0, 0.0, None, "FO", (0,)),
    ("Q(lambda) 0.9, optimistic Q0 = 1", 1.0, 0.9, None, "FO", (0,)),
    ("one-step Q, Q0 = 0", 0.0, 0.0, None, "PO", (0,)),
    ("Q(lambda) 0.9, Q0 = 0 (authors' lambda)", 0.0, 0.9, None, "PO", (0,)),
    ("Q(lambda) 0.9, Q0 = 0, decayed rate N0 = 100 (authors')", 0.0, 0.9, 100.0, "FO", (0, 10)),
    ("Q(lambda) 0.9, Q0 = 0, decayed rate N0 = 1000", 0.0, 0.9, 1000.0, "FO", (0, 10)),
]
OUT = Path(__file__).with_suffix(".csv")


def main():
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    rows = []
    for label, q0, lam, n0, obs, blocks in SETTINGS:
        for first in blocks:
            t0 = time.perf_counter()
            c = run_parking_condition(seeds=range(first, first + 10), episodes=100_000, methods=("Success",),
                                      observations=(obs,), svm_kernels=(), grid=GRID, discount=0.9,
                                      epsilon=0.3, learning_rate=0.1, eval_episodes=100, eval_seed=2016,
                                      learner="tiles", n_tilings=8, steps=STEPS, eval_every_steps=50_000,
                                      trace_decay=lam, q_init=q0, rate_decay=n0, keep_q=False)
            final = c.runs[obs, "Success"].curve[:, -1]
            rows.append([label, q0, lam, "" if n0 is None else n0, obs, f"{first}-{first + 9}", float(final.mean())]
                        + [float(x) for x in final])
            print(f"{label:55s} {obs} seeds {first}-{first + 9}: {final.mean():.3f} "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    with OUT.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["setting", "q_init", "trace_decay", "rate_decay", "observation", "seeds", "mean"]
                   + [f"seed_{i}" for i in range(10)])
        w.writerows(rows)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
