"""The development measurement that chose pinball's learning budget (not a benchmark).

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/pinball_learner_dev.py`` (a few minutes
on an idle 2-core machine). Pinball's declared learner is tabular Q-learning on each
replication's estimated model (``book/pinball.md`` says why no in-simulator learner),
scored in the real (pymunk) simulator. Its competence check, the learner trained on the
task's own success reward, fell short of the chapter's stated level while the optimal
policy of the *same* models, planned by value iteration, reaches the target far more
often: the learner, not the model, was the broken link. This script measures, on
DEVELOPMENT replications 0-9 only and with the success reward only, how the learner's
success depends on its budget of episodes on the model, for the candidate budgets in
``BUDGETS`` (fixed before the run). Rule, fixed before the run: the declared budget is the
smallest candidate whose mean final success reaches the chapter's ``competence_level``;
if none does, the candidate with the highest mean. No learned reward and no held-out
replication is looked at. Writes ``benchmarks/pinball_learner_dev.csv`` (one row per
budget: mean final success, the mean planned success of the same models, and each
replication's final success), which the pinball chapter shows. Deterministic.
"""

from __future__ import annotations

import csv
import os
import time
from pathlib import Path

import numpy as np

from hirl.book import chapter_parameters

# the chapter's settings, read from its parameters cell (book/pinball.md): one source
CHAPTER = chapter_parameters("pinball")
CANDIDATE_BINS = CHAPTER["candidate_bins"]              # the chapter's grid rule, coarsest first
GRID_DEV_SEEDS = CHAPTER["dev_seeds"]
PLANNED_SUCCESS_MIN = CHAPTER["planned_success_min"]
PLAN_EPISODES = CHAPTER["plan_episodes"]
SAMPLES_PER_CELL = CHAPTER["samples_per_cell"]
DISCOUNT = CHAPTER["discount"]
EVAL_EPISODES = CHAPTER["eval_episodes"]
COMPETENCE_LEVEL = CHAPTER["competence_level"]
# this measurement's own
DEV_SEEDS = range(10)
BUDGETS = (600, 2000, 6000, 20000)   # episodes on the model; 600 was the chapter's budget
OUT = Path(__file__).with_suffix(".csv")


def main():
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    from hirl.continuous import coarsest_planning_grid, pinball_setup
    from hirl.experiment import ExperimentSettings, ModelTask, run_experiment
    from hirl.experiments import QLearningSettings

    # the chapter's grid, by the chapter's rule (it looks only at development replication 0)
    bins, _, _ = coarsest_planning_grid(lambda b: pinball_setup(bins=b, samples_per_cell=SAMPLES_PER_CELL),
                                        CANDIDATE_BINS, GRID_DEV_SEEDS, discount=DISCOUNT,
                                        min_success=PLANNED_SUCCESS_MIN, eval_episodes=PLAN_EPISODES,
                                        stop_at_first=True)
    print(f"grid {bins}", flush=True)
    setup = pinball_setup(bins=bins, samples_per_cell=SAMPLES_PER_CELL)
    rows = []
    for episodes in BUDGETS:
        t0 = time.perf_counter()
        # two checks per run, as in the chapter (half way and at the end)
        settings = QLearningSettings(episodes=episodes, eval_every=episodes // 2, discount=DISCOUNT)
        res = run_experiment(ModelTask(setup, eval_episodes=EVAL_EPISODES), ["RL (success)"], DEV_SEEDS,
                             ExperimentSettings(learner=settings, planned=True, progress=False))
        final = res.curves["RL (success)"][:, -1]
        planned = np.array([i["planned"] for i in res.info["RL (success)"]])
        rows.append([episodes, float(final.mean()), float(planned.mean())] + [float(x) for x in final])
        print(f"{episodes:>6} episodes: success {final.mean():.3f}, planned {planned.mean():.3f} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    reached = [r for r in rows if r[1] >= COMPETENCE_LEVEL]
    chosen = reached[0] if reached else max(rows, key=lambda r: (r[1], -r[0]))
    print(f"declared budget: {chosen[0]} episodes")
    with OUT.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["episodes", "mean final success", "mean planned success", "declared"]
                   + [f"replication {s}" for s in DEV_SEEDS])
        for r in rows:
            w.writerow(r[:3] + [r[0] == chosen[0]] + r[3:])


if __name__ == "__main__":
    main()
