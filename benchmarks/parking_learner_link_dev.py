"""A development measurement of the learned reward -> learner link on parking (not a benchmark).

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/parking_learner_link_dev.py`` (about 15 min
on an idle 2-core machine). It chooses nothing; it is the diagnosis the next parking issue
starts from. Written before it was run.

The question. In the parking chapter's held-out replications the learners of the learned
rewards are all or nothing per replication, and their success does not follow their
reward's planned success (IRL plans 0.88 in one replication and learns 0; HIRL plans 0.69
and learns 0), while the success reward's learner learns in every replication. A change
of the MaxEnt fits' tolerance that moved every reward by less than 1e-3 (relative L2) moved
HIRL's FO Max from 0.040 to 0.117. Is a learned-reward learner's outcome decided by the
replication (its reward), or by the learner's own seed (luck of exploration)? And when it
fails, did it never park while learning (exploration), or did it park and keep a policy
that does not (selection or representation)?

What runs. Development replications 0-7 (never the chapter's held-out 100-109): each its
own 5 demonstrations (``replication_seeds(r)["demo_seed"]``, as the chapter derives them),
TSC, and the IRL, TSC+Endpoints and HIRL rewards, with everything else the chapter's
(its parameters cell: cells, model, learner, budget, ends, fit tolerance). Each reward is
learned in FO by ``N_LEARNERS`` independent learner seeds 1000-1004 (outside the learner's
development seeds 0-19 and the replications' derived seeds), plus the success reward as the
competence reference. Per (replication, reward, learner seed) it records:

- ``planned``: the reward's planned success (its optimum on the model, in the simulator);
- ``kept``: the success of the policy the learner keeps at the end (what Table 1 reads);
- ``best_check``: the best success over the checks;
- ``train_parks`` / ``first_park_step``: how many learning episodes parked, and when the
  first did (no park at all = the learner never found the reward's target while exploring).

Summary rows (``reward == summary``): per reward, the fraction of (replication, seed) runs
that learn (kept >= 0.5), the fraction of replications whose seeds disagree (some learn,
some not), and the share of the variance of ``kept`` that lies between replications.

Writes ``benchmarks/parking_learner_link_dev.csv``; deterministic (no timings in it).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from hirl.book import chapter_parameters

CHAPTER = chapter_parameters("parking")
REPLICATIONS = range(8)          # development replications
LEARNER_SEEDS = range(1000, 1005)
N_LEARNERS = len(LEARNER_SEEDS)
REWARDS = ("IRL", "TSC+Endpoints", "HIRL")
LEARNS = 0.5
OUT = Path(__file__).with_suffix(".csv")


def main():
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    from hirl.discretize import estimate_model
    from hirl.domains.parking.env import ParkingSimulator
    from hirl.domains.parking.features import parking_discretizer
    from hirl.experiment import ExperimentSettings, ParkingConditions, run_experiment
    from hirl.parking import planned_successes, replication_seeds

    c = CHAPTER
    sim = ParkingSimulator()
    model = estimate_model(sim, parking_discretizer(**c["grid"]), samples_per_cell=c["samples_per_cell"],
                           seed=0)
    common = dict(episodes=c["max_episodes"], observations=("FO",), svm_kernels=(), grid=c["grid"],
                  samples_per_cell=c["samples_per_cell"], irl_horizon=c["irl_horizon"], discount=c["discount"],
                  epsilon=c["epsilon"], learning_rate=c["learning_rate"], eval_episodes=c["eval_episodes"],
                  eval_seed=c["eval_seed"], model=model, learner=c["learner"], n_tilings=c["n_tilings"],
                  steps=c["steps"], eval_every_steps=c["eval_every_steps"], trace_decay=c["trace_decay"],
                  q_init=c["q_init"], rate_decay=c["rate_decay"], keep_best=c["keep_best"], ends=c["ends"],
                  fit_tol=c["fit_tol"])
    conditions = [{"demo_seed": replication_seeds(r)["demo_seed"]} for r in REPLICATIONS]
    conds = run_experiment(ParkingConditions(conditions, common), ("Success",) + REWARDS, LEARNER_SEEDS,
                           ExperimentSettings(n_demos=c["n_demos"], n_jobs=2))
    rows = []
    for r, cond in zip(REPLICATIONS, conds):
        planned = planned_successes(cond, c["discount"], c["eval_episodes"], c["eval_seed"])
        for m in ("Success",) + REWARDS:
            run = cond.runs["FO", m]
            parks, first = run.training_successes()
            for i, s in enumerate(LEARNER_SEEDS):
                rows.append([r, m, s, float(planned[m]), float(run.curve[i, -1]), float(run.curve[i].max()),
                             int(parks[i]), int(first[i]) if parks[i] else ""])
        print(f"replication {r}: " + ", ".join(
            f"{m} planned {planned[m]:.2f} kept {np.round(cond.runs['FO', m].curve[:, -1], 2).tolist()}"
            for m in REWARDS), flush=True)
    summary = []
    for m in ("Success",) + REWARDS:
        kept = np.array([[row[4] for row in rows if row[0] == r and row[1] == m] for r in REPLICATIONS])
        learns = kept >= LEARNS
        mixed = np.mean(learns.any(axis=1) & ~learns.all(axis=1))
        total = kept.var()
        between = kept.mean(axis=1).var() / total if total > 0 else float("nan")
        summary.append(["summary", m, "", "", float(kept.mean()), float(learns.mean()), float(mixed), float(between)])
        print(f"{m}: mean kept {kept.mean():.3f}, runs that learn {learns.mean():.2f}, replications with mixed "
              f"seeds {mixed:.2f}, variance between replications {between:.2f}")
    with OUT.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["replication", "reward", "learner_seed", "planned", "kept", "best_check", "train_parks",
                    "first_park_step"])
        w.writerows(rows)
        w.writerow(["summary", "reward", "", "", "mean_kept", "fraction_learns", "fraction_mixed_replications",
                    "variance_share_between_replications"])
        w.writerows(summary)


if __name__ == "__main__":
    main()
