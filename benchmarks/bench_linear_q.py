"""Simulator steps per second: the linear learner on each feature map against the tabular one, same run.

    .venv/bin/python benchmarks/bench_linear_q.py [--full]

All learn the full-observation parking task with the natural reward in the real
simulator (10 seeds, the authors' epsilon 0.3, rate 0.1, discount 0.9). The peer is
the tabular learner :func:`hirl.simulated_rl.simulated_q_learning` over the book's
cells, which is :func:`hirl.linear_q.linear_q_learning` on one-hot cell features
(one learner loop). Against it: tile coding (8 tilings over the same grid, the
parking chapter's declared learner), the same with Watkins traces (lambda 0.9), the
book's RBF map (:func:`hirl.parking.parking_features`: x, y every 0.2 m, 12
headings, 3 speeds, cutoff 3 widths) and the Fourier basis of order 3 over
(x, y, theta, v) (heading periodic). Learning is timed with evaluation switched off;
the greedy-policy evaluators are timed apart (10 policies x 100 episodes). Best of 3
after a compiling warm-up. Success rates are not printed: this measures speed only.
Then the acrobot chapter's learners (book/acrobot.md: success reward, epsilon 0.2,
rate 0.1, discount 0.99, optimistic start 1): tabular cells and tile coding (8 tilings)
of the 6x6x6x6 grid, and the authors' Fourier basis of order 3 with Watkins lambda 0.9
(the angles periodic), against the tabular learner of that grid, and the greedy-policy
evaluator on each of those maps (10 policies x 50 episodes of a constant torque, which
never swings up, so every episode runs its 1000 steps: the cost of scoring a failing
run, much of the acrobot chapter) against the evaluator on one-hot cells.
``--full`` also times one complete 10-seed, 1M-step tile run with its evaluations.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hirl.domains.parking.env import ParkingSimulator
from hirl.domains.parking.features import parking_discretizer
from hirl.domains.parking.env import MAX_SPEED
from hirl.domains.parking.env import parking_domain
from hirl.linear_q import FourierFeatures, LinearRolloutEvaluator, TileFeatures, linear_q_learning
from hirl.parking import parking_features
from hirl.simulated_rl import simulated_q_learning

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
    lo, hi = disc.low, disc.high
    fourier = FourierFeatures([lo[0], lo[1], lo[2], -MAX_SPEED], [hi[0], hi[1], hi[2], MAX_SPEED], 3,
                              [False, False, True, False])
    tiles = TileFeatures(disc, 8)  # the parking chapter's tile coding
    seeds = np.arange(args.seeds)
    kw = dict(seeds=seeds, episodes=args.episodes, eval_every=args.episodes, q_init=0.0)
    skip = lambda W: np.zeros(len(W))  # noqa: E731  (evaluation is timed apart)

    rates = {}
    r, dt = best(lambda: simulated_q_learning(dom, disc, evaluator=skip, **kw))
    rates["tabular simulated_q_learning (one-hot cells)"] = r.steps.sum() / dt
    for name, f, lam in ((f"tiles ({tiles.max_active} of {tiles.n_features} active)", tiles, 0.0),
                         ("tiles, Watkins lambda 0.9", tiles, 0.9),
                         (f"RBF ({rbf.max_active} of {rbf.n_features} active)", rbf, 0.0),
                         (f"Fourier order 3 ({fourier.n_features} features)", fourier, 0.0),
                         ("Fourier order 3, Watkins lambda 0.9", fourier, 0.9)):
        r, dt = best(lambda: linear_q_learning(dom, f, evaluator=skip, trace_decay=lam, **kw))
        rates[f"linear_q_learning, {name}"] = r.steps.sum() / dt

    peer = rates["tabular simulated_q_learning (one-hot cells)"]
    print(f"parking FO, natural reward, {args.seeds} seeds x {args.episodes} episodes, {disc.n_cells} cells")
    print(f"{'learner':56s} {'steps/s':>12s} {'x tabular':>10s}")
    for k, v in rates.items():
        print(f"{k:56s} {v:12,.0f} {v / peer:10.2f}")

    # the one rollout engine, greedy policies of 10 random weight sets, 100 episodes each
    rng = np.random.default_rng(0)
    ev_rates = {}
    for name, f in (("one-hot cells", None), ("tiles", tiles), ("RBF", rbf)):
        from hirl.linear_q import CellFeatures
        f = CellFeatures(disc) if f is None else f
        ev = LinearRolloutEvaluator(dom, f, episodes=100, seed=2016)
        W = rng.random((10, 1, f.n_features, 9))
        b, dt_b = best(lambda: ev.rollout(W))
        ev_rates[name] = b.steps.sum() / dt_b
    for k, v in ev_rates.items():
        print(f"{'LinearRolloutEvaluator, ' + k:56s} {v:12,.0f} {v / ev_rates['one-hot cells']:10.2f}")

    acrobot(args.seeds, skip)

    if args.full:
        t = time.perf_counter()
        res = linear_q_learning(dom, tiles, seeds=np.arange(100, 110), steps=1_000_000, episodes=40_000,
                                eval_every_steps=100_000, eval_episodes=100, eval_seed=2016)
        dt = time.perf_counter() - t
        print(f"\nfull tile run, 10 seeds x 1M steps + {res.curve.shape[1]} evaluations: {dt:.1f} s "
              f"({res.steps.sum():,} learning steps)")


def acrobot(n_seeds, skip, episodes=60):
    from hirl.domains.acrobot.env import acrobot_domain
    from hirl.domains.acrobot.features import acrobot_discretizer
    from hirl.domains.acrobot.env import AcrobotSimulator
    from hirl.linear_q import CellFeatures

    dom = acrobot_domain(AcrobotSimulator())
    disc = acrobot_discretizer((6, 6, 6, 6))
    lo, hi = AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high
    fourier = FourierFeatures(lo, hi, 3, [True, True, False, False])
    kw = dict(seeds=np.arange(n_seeds), episodes=episodes, eval_every=episodes, q_init=1.0, epsilon=0.2,
              learning_rate=0.1, discount=0.99, evaluator=skip)
    rates, ev_rates = {}, {}
    maps = (("tabular (one-hot cells)", CellFeatures(disc), 0.0), ("tiles (8 tilings)", TileFeatures(disc, 8), 0.0),
            (f"Fourier order 3, lambda 0.9 ({fourier.n_features} features)", fourier, 0.9))
    for name, f, lam in maps:
        r, dt = best(lambda: linear_q_learning(dom, f, trace_decay=lam, **kw))
        rates[name] = r.steps.sum() / dt
        ev = LinearRolloutEvaluator(dom, f, episodes=50, seed=2016)
        W = np.zeros((10, 1, f.n_features, 3))
        W[..., 0] = f.initial_weights(1.0)   # Q 1 for the first torque, 0 for the others: it never swings up
        b, dt_b = best(lambda: ev.rollout(W))
        assert not b.success.any()
        ev_rates[name] = b.steps.sum() / dt_b
    print(f"\nacrobot, success reward, {n_seeds} seeds x {episodes} episodes (the chapter's learners)")
    print(f"{'learner':56s} {'steps/s':>12s} {'x tabular':>10s}")
    for k, v in rates.items():
        print(f"{k:56s} {v:12,.0f} {v / rates['tabular (one-hot cells)']:10.2f}")
    for k, v in ev_rates.items():
        print(f"{'evaluator, ' + k:56s} {v:12,.0f} {v / ev_rates['tabular (one-hot cells)']:10.2f}")


if __name__ == "__main__":
    main()
