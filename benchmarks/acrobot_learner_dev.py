"""The development measurement that declares acrobot's learner (not a benchmark).

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/acrobot_learner_dev.py`` (about a minute
on an idle 2-core machine). Issue 13's rule, fixed before any run: the acrobot's declared
learner is the authors' Fourier basis (order 3, Watkins Q(lambda) 0.9), or tile coding if
tiles learn the task better from the true reward. This script applies it with the
chapter's own functions and settings (``book/acrobot.md``: the steps budget, the checks,
epsilon, rate, discount, the optimistic start): each candidate (Fourier, tiles, and the
tabular ablation) learns the task's success reward on the DEVELOPMENT replications 0-9;
no learned reward and no held-out replication is looked at. The rule
(:func:`hirl.book.acrobot.declared_learner`): Fourier unless tile coding's mean success
at the end of the budget is higher. Writes ``benchmarks/acrobot_learner_dev.csv`` (the
chapter's development table, plus the declared learner); the chapter recomputes the same
table (the success columns are deterministic; the steps/s column is a measurement).
"""

from __future__ import annotations

import csv
from pathlib import Path

from hirl import continuous as HC
from hirl.book import acrobot as P
from hirl.domains.acrobot.env import acrobot_domain

# the chapter's settings (book/acrobot.md parameters cell)
DEV_SEEDS = list(range(10))
EPISODES = 5_000          # a cap: every run must reach the steps budget first
STEP_BUDGET = 150_000
FIXED_STEPS = 100_000
EVAL_EVERY_STEPS = 10_000
GRID_EVERY = 10_000
EVAL_EPISODES = 50
EPSILON, LEARNING_RATE, DISCOUNT = 0.2, 0.1, 0.99
TILE_BINS, N_TILINGS = (6, 6, 6, 6), 8
FOURIER_ORDER, FOURIER_LAMBDA = 3, 0.9
OUT = Path(__file__).with_suffix(".csv")


def main():
    candidates = P.learner_candidates(TILE_BINS, N_TILINGS, FOURIER_ORDER, FOURIER_LAMBDA, DEV_SEEDS)
    settings = dict(episodes=EPISODES, steps=STEP_BUDGET, eval_every_steps=EVAL_EVERY_STEPS,
                    eval_episodes=EVAL_EPISODES, epsilon=EPSILON, learning_rate=LEARNING_RATE, discount=DISCOUNT)
    domain = acrobot_domain(HC.acrobot_setup().domain)   # the simulator does not depend on the model grid
    grid = P.step_grid(GRID_EVERY, STEP_BUDGET, FIXED_STEPS)
    dev = P.learner_dev_table(candidates, domain, grid, settings, fixed_steps=FIXED_STEPS, step_budget=STEP_BUDGET)
    decl = P.declared_learner(dev, P.fourier_name(FOURIER_ORDER, FOURIER_LAMBDA))
    with OUT.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(dev["cols"] + ["declared"])
        for row in dev["rows"]:
            w.writerow(row + [row[0] == decl["name"]])
    print(dev["frame"].to_string())
    print("declared:", decl["name"], "--", decl["values"]["declared_why"])


if __name__ == "__main__":
    main()
