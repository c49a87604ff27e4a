"""Simulator steps per second: the linear (RBF) learner against the tabular one, same run.

    .venv/bin/python benchmarks/bench_linear_q.py [--full]

Both learn the full-observation parking task with the natural reward in the real
simulator (10 seeds, the authors' epsilon 0.3, rate 0.1, discount 0.9): the tabular
learner :func:`hirl.simulated_rl.simulated_q_learning` over the book's cells, and
:func:`hirl.linear_q.linear_q_learning` with the book's RBF map
(:func:`hirl.linear_q.parking_features`: x, y every 0.2 m, 12 headings, 3 speeds,
cutoff 3 widths: 588 of 2304 features active per state), and with the one-hot cell
features (the generic kernel's overhead on the tabular algorithm). Learning is
timed with evaluation switched off; the greedy-policy evaluators are timed apart
(RolloutEvaluator on Q tables, LinearRolloutEvaluator on RBF weights, 10 policies
x 100 episodes). Best of 3 after a compiling warm-up. Success rates are not
printed: this measures speed only. ``--full`` also times one complete 10-seed,
2000-episode RBF run with its 40 evaluations (the chapter's budget case), on
seeds other than the chapter's.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hirl.discretize import RolloutEvaluator
from hirl.envs.parking import ParkingSimulator
from hirl.parking import parking_discretizer
from hirl.linear_q import CellFeatures, LinearRolloutEvaluator, TileFeatures, parking_features, linear_q_learning
from hirl.simulated_rl import parking_domain, simulated_q_learning

GRID = dict(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)  # book/parking.md


def best(fn, repeats=3):
    fn()  # warm-up: compilation
    out, dt = None, np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        dt = min(dt, time.perf_counter() - t)
    return out, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--full", action="store_true", help="also time a full 10-seed, 2000-episode RBF run")
    args = ap.parse_args()
    sim = ParkingSimulator()
    dom = parking_domain(sim)
    disc = parking_discretizer(**GRID)
    rbf = parking_features(disc)
    cell = CellFeatures(disc)
    tiles = TileFeatures(disc, 8)  # the parking chapter's tile coding
    seeds = np.arange(args.seeds)
    kw = dict(seeds=seeds, episodes=args.episodes, eval_every=args.episodes, q_init=0.0)
    skip = lambda W: np.zeros(len(W))  # noqa: E731  (evaluation is timed apart)

    rates = {}
    r, dt = best(lambda: simulated_q_learning(dom, disc, evaluator=skip, **kw))
    rates["tabular simulated_q_learning"] = r.steps.sum() / dt
    r, dt = best(lambda: linear_q_learning(dom, cell, evaluator=skip, **kw))
    rates["linear_q_learning, one-hot cells"] = r.steps.sum() / dt
    res_rbf, dt = best(lambda: linear_q_learning(dom, rbf, evaluator=skip, **kw))
    rates[f"linear_q_learning, RBF ({rbf.max_active} of {rbf.n_features} active)"] = res_rbf.steps.sum() / dt
    r, dt = best(lambda: linear_q_learning(dom, tiles, evaluator=skip, **kw))
    rates[f"linear_q_learning, tiles ({tiles.max_active} of {tiles.n_features} active)"] = r.steps.sum() / dt

    peer = rates["tabular simulated_q_learning"]
    print(f"parking FO, natural reward, {args.seeds} seeds x {args.episodes} episodes, {disc.n_cells} cells")
    print(f"{'learner':48s} {'steps/s':>12s} {'x tabular':>10s}")
    for k, v in rates.items():
        print(f"{k:48s} {v:12,.0f} {v / peer:10.2f}")

    # evaluators: random tables / weights, 10 policies x 100 episodes
    rng = np.random.default_rng(0)
    Q = rng.random((10, disc.n_cells, 9))
    ev_tab = RolloutEvaluator(sim, disc, episodes=100, seed=2016)
    ev_lin = LinearRolloutEvaluator(dom, rbf, episodes=100, seed=2016)
    W = rng.random((10, 1, rbf.n_features, 9))
    a, dt_a = best(lambda: ev_tab.rollout(Q.argmax(axis=2)))
    b, dt_b = best(lambda: ev_lin.rollout(W))
    ra, rb = a.steps.sum() / dt_a, b.steps.sum() / dt_b
    print(f"{'RolloutEvaluator (tabular, numpy batched)':48s} {ra:12,.0f} {1.0:10.2f}")
    print(f"{'LinearRolloutEvaluator (RBF, numba)':48s} {rb:12,.0f} {rb / ra:10.2f}")

    if args.full:
        t = time.perf_counter()
        res = linear_q_learning(dom, rbf, seeds=np.arange(100, 110), episodes=2000, eval_every=50,
                             eval_episodes=100, eval_seed=2016)
        dt = time.perf_counter() - t
        print(f"\nfull RBF run, 10 seeds x 2000 episodes + {res.checks.size} evaluations: {dt:.1f} s "
              f"({res.steps.sum():,} learning steps)")


if __name__ == "__main__":
    main()
