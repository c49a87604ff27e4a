"""The development measurement that chooses how parking's learned rewards end an episode (not a benchmark).

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/parking_reward_dev.py`` (about 25 min on an
idle 2-core machine). Written, candidates and rule included, before any candidate was run
on the seeds below.

The problem. On the parking chapter's cells every learned reward (IRL, TSC+Endpoints,
HIRL) has planned success 0: the optimal policy of the reward on the estimated model,
rolled out in the simulator (:func:`hirl.continuous.planned_success`), never parks, while
the true success reward's optimum does. The reward link is broken upstream of any
learner, and it breaks at the episode's ends: with parked and crashed both worth 0 after
entry (``ends="zero"``), a learned per-step reward that is mostly positive makes driving
on (hovering) optimal and a mostly negative one makes crashing optimal, and MaxEnt leaves
that level free (REPRODUCTION.md, section 7).

What MaxEnt can identify. With absorbing ends (an outcome keeps paying its reward forever,
discount 0.9) a constant added to every reward is an exact symmetry of the likelihood, so
the level stops mattering: only differences between rewards are identified, and they are
identified only by choices the demonstrations make. Success is demonstrated (every
demonstration enters it when it can), so its reward relative to driving on is identified.
Failure is never demonstrated: its reward is identified only through the crash
probabilities that the *estimated model* gives the demonstrated actions, which are
artefacts of averaging a cell over positions some of which touch a parked car. A fit that
learns it can make crashing look chosen (an earlier session: learned failure reward +16.1
on demonstration seed 0, and every optimum crashed). So the failure's reward should not be
learned; it needs a value fixed by a principle, and the principle must be shift-covariant
(a fixed constant such as 0 is not: by the symmetry, fixing the failure at a constant
leaves the cells' level relative to it free again, decided only by the L2 penalty).

Candidates (at most 4; fixed before the run; the same for every seed):

1. ``"zero"`` (today's default): parked and crashed both end the episode with value 0.
2. ``"absorbing"``: success and failure absorbing, both rewards learned.
3. ``"worst_failure"``: success absorbing with its reward learned; failure absorbing and
   not learned: it pays, forever, the lowest reward the fit gives any non-terminal state
   (:class:`hirl.irl.MaxEntIRL` ``failure_states``). A crash is worth no more than
   staying for ever in the worst place the car can be, and the pin moves with the fit,
   so the shift symmetry stays exact.

A fourth candidate (failure worth a fixed constant, e.g. 0, with success absorbing) is not
run: it is not shift-covariant (above), so whatever it gave would be the L2 penalty's
doing, not a principle's.

TSC+Endpoints is not a MaxEnt fit; its reward is minus the squared distance to the next
sub-goal. Under "zero" it is that reward with both outcomes worth 0 (crashing at once is
then optimal for a reward negative everywhere). Under "absorbing" and "worst_failure" it
is :func:`hirl.continuous.tsc_endpoints_problem` ``ends="absorbing"``: success pays the
distance 0 of its end point forever, failure the worst distance of any cell forever, which
is already the worst-failure principle (there is nothing learned for the two to differ in),
so its rows for candidates 2 and 3 are the same numbers.

Seeds. DEVELOPMENT demonstration seeds 1-5 only (``demonstrate(5, seed)``); the chapter
reports demonstration seed 0 and learner seeds 100-109, which are never looked at here.
Five seeds, not ten: one seed costs about 5-10 min for the three candidates on a shared
2-core machine (measured on demonstration seed 11, outside every set used here: the HIRL
fit with absorbing ends about 90 s, the IRL fit with the pinned failure about 90 s, its
kink making L-BFGS slower), and ten seeds would not have left the time to finish. Every
candidate runs on a seed before the next seed starts, and the file is rewritten after each
seed; if the session's deadline stops the run early, the rule is applied to the seeds
completed, and the file lists which. Everything else is the chapter's: its cells
(``GRID``), the model ``estimate_model(sim, disc, samples_per_cell=8, seed=0)``, 5
demonstrations, MaxEnt horizon 80, discount 0.9, 100 evaluation episodes of evaluation
seed 2016. Nothing is tuned: each candidate is run once as written.

Rule (fixed before the run): the chosen candidate is the one with the highest mean planned
success over the three learned rewards (IRL, TSC+Endpoints, HIRL) and the dev seeds; a tie
with today's ``"zero"`` keeps ``"zero"``, a tie between the others goes to the earlier in
the list.

Writes ``benchmarks/parking_reward_dev.csv``: one row per candidate and method with the
mean planned success, each seed's planned success, and why the policies that do not park
fail (the mean rates of crashing and of running to the time limit, the mean episode
length), the outcome rewards a learner is paid (means over the seeds), the candidate's
mean over the three methods and whether the rule chose it. Deterministic: a rerun writes
the same file (no timings in it).
"""

from __future__ import annotations

import csv
import os
import time
from pathlib import Path

import numpy as np

GRID = dict(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)  # the chapter's cells
SAMPLES_PER_CELL = 8
N_DEMOS = 5
IRL_HORIZON = 80
DISCOUNT = 0.9
EVAL_EPISODES = 100
EVAL_SEED = 2016
DEV_SEEDS = (1, 2, 3, 4, 5)
CANDIDATES = ("zero", "absorbing", "worst_failure")  # in the docstring's order; the first is today's
METHODS = ("IRL", "TSC+Endpoints", "HIRL")
OUT = Path(__file__).with_suffix(".csv")


def choose(means: dict) -> str:
    """The rule of the docstring: the highest mean, ties to "zero", then to the earlier candidate."""
    best = max(means.values())
    return next(c for c in CANDIDATES if means[c] == best)


def main():
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    from hirl.continuous import planned_success
    from hirl.discretize import estimate_model
    from hirl.domains.parking.env import ParkingSimulator
    from hirl.domains.parking.features import parking_discretizer
    from hirl.parking import run_parking_condition

    sim = ParkingSimulator()
    disc = parking_discretizer(**GRID)
    model = estimate_model(sim, disc, samples_per_cell=SAMPLES_PER_CELL, seed=0)
    # out[cand][method] -> list over seeds of (outcomes dict, success paid, failure paid)
    out = {c: {m: [] for m in METHODS} for c in CANDIDATES}
    for seed in DEV_SEEDS:
        for cand in CANDIDATES:
            t0 = time.perf_counter()
            cond = run_parking_condition(demo_seed=seed, n_demos=N_DEMOS, methods=METHODS, observations=(),
                                         svm_kernels=(), grid=GRID, samples_per_cell=SAMPLES_PER_CELL,
                                         irl_horizon=IRL_HORIZON, discount=DISCOUNT,
                                         eval_episodes=EVAL_EPISODES, eval_seed=EVAL_SEED, model=model,
                                         ends=cand)
            for m in METHODS:
                p = cond.problems[m]
                o = planned_success(p, cond.setup, DISCOUNT, EVAL_EPISODES, EVAL_SEED, outcomes=True)
                out[cand][m].append((o, p.info["success_reward"], p.info["failure_reward"]))
            print(f"seed {seed} {cand:14s} " + "  ".join(
                f"{m} {out[cand][m][-1][0]['success']:.2f}/{out[cand][m][-1][0]['failure']:.2f}"
                f"/{out[cand][m][-1][0]['timeout']:.2f} (paid {out[cand][m][-1][1]:.1f}/{out[cand][m][-1][2]:.1f})"
                for m in METHODS)
                + f"  (success/crash/timeout; fits {cond.fit_seconds}, {time.perf_counter() - t0:.0f} s)",
                flush=True)
        write(out, DEV_SEEDS[: DEV_SEEDS.index(seed) + 1])


def write(out: dict, seeds) -> None:
    """The CSV of the seeds done so far (the rule applied to them)."""
    means = {c: float(np.mean([[o["success"] for o, _, _ in out[c][m]] for m in METHODS])) for c in CANDIDATES}
    chosen = choose(means)
    print(f"seeds {list(seeds)}: means {means}; chosen: {chosen}", flush=True)
    with OUT.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["candidate", "method", "mean_planned_success"] + [f"seed_{s}" for s in seeds]
                   + ["mean_crash", "mean_timeout", "mean_steps", "mean_success_paid", "mean_failure_paid",
                      "candidate_mean", "chosen"])
        for c in CANDIDATES:
            for m in METHODS:
                rows = out[c][m]
                succ = [o["success"] for o, _, _ in rows]
                w.writerow([c, m, float(np.mean(succ))] + succ
                           + [float(np.mean([o[k] for o, _, _ in rows])) for k in ("failure", "timeout", "mean_steps")]
                           + [float(np.mean([r[1] for r in rows])), float(np.mean([r[2] for r in rows])),
                              means[c], c == chosen])


if __name__ == "__main__":
    main()
