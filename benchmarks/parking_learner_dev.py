"""The development measurement that chose parking's declared learner (not a benchmark).

Run: ``.venv/bin/python benchmarks/parking_learner_dev.py`` (about 3 min on an idle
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

The kept-best rows were added next, for the same miss (the decayed rates had lost), and
written here before they were run. Candidates: the declared learner (Q(lambda) 0.9, Q0 =
0, constant rate) with its final greedy policy, as today (its rows above), and the same
learner keeping the best greedy policy seen so far (``keep_best`` of
:func:`hirl.linear_q.linear_q_learning`): at every check each seed's greedy policy is
also rolled out on K selection episodes (their own start states and noise, not the
evaluation's ``eval_seed`` episodes) and scored by the discounted return of the reward it
learns from (here the success reward; a learned reward's learner is scored by its own
reward, never by true success), and the best-scoring check's weights are kept; the
reported success at a check is the kept policy's. K = 20 and K = 100 selection episodes.
The rule: the FO setting with the highest mean final success over development seeds 0-19
(the mean of its two blocks) is declared; a tie keeps today's final policy. Learning is
unchanged by the option (the same updates, bit for bit), so the extra cost is K greedy
episodes (at most 200 steps each) per seed and check: with 21 checks, K = 100 adds 2,100
rollouts per seed, as many as the 100 evaluation episodes do. No learned reward and no
held-out seed is looked at.

``--reuse`` keeps the rows already in the CSV and runs only the settings missing from
it (how the kept-best rows were first added). A full run afterwards rewrote the whole
file byte for byte, old rows included (the default ``keep_best=None`` changes nothing).

Result: the kept-best learner parks 0.929 (K = 20) and 0.9335 (K = 100) over the 20
development seeds, against 0.877 for the final policy, so K = 100 is declared
(``book/parking.md`` reads this file and refuses a setting that is not its best row).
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
# (label, q_init, trace_decay, rate_decay (None: constant rate), observation, seed blocks[, keep_best])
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
    ("Q(lambda) 0.9, Q0 = 0, kept best of 20 selection episodes", 0.0, 0.9, None, "FO", (0, 10), 20),
    ("Q(lambda) 0.9, Q0 = 0, kept best of 100 selection episodes", 0.0, 0.9, None, "FO", (0, 10), 100),
]
HEADER = (["setting", "q_init", "trace_decay", "rate_decay", "keep_best", "observation", "seeds", "mean"]
          + [f"seed_{i}" for i in range(10)])
OUT = Path(__file__).with_suffix(".csv")


def main(reuse: bool = False):
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    old = {}
    if reuse and OUT.exists():
        with OUT.open(newline="") as f:
            r = csv.reader(f)
            head = next(r)
            for row in r:
                d = dict(zip(head, row))
                old[d["setting"], d["observation"], d["seeds"]] = [d.get(h, "") for h in HEADER]
    rows = []
    for label, q0, lam, n0, obs, blocks, *kb in SETTINGS:
        keep = kb[0] if kb else None
        for first in blocks:
            key = (label, obs, f"{first}-{first + 9}")
            if key in old:
                rows.append(old[key])
                continue
            t0 = time.perf_counter()
            c = run_parking_condition(seeds=range(first, first + 10), episodes=100_000, methods=("Success",),
                                      observations=(obs,), svm_kernels=(), grid=GRID, discount=0.9,
                                      epsilon=0.3, learning_rate=0.1, eval_episodes=100, eval_seed=2016,
                                      learner="tiles", n_tilings=8, steps=STEPS, eval_every_steps=50_000,
                                      trace_decay=lam, q_init=q0, rate_decay=n0, keep_best=keep, keep_q=False)
            final = c.runs[obs, "Success"].curve[:, -1]
            rows.append([label, q0, lam, "" if n0 is None else n0, "" if keep is None else keep, obs,
                         f"{first}-{first + 9}", float(final.mean())] + [float(x) for x in final])
            print(f"{label:55s} {obs} seeds {first}-{first + 9}: {final.mean():.3f} "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    with OUT.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(HEADER)
        w.writerows(rows)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    import sys

    main(reuse="--reuse" in sys.argv[1:])
