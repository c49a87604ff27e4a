"""Fingerprints of the tile-coding learner's results: a speed change must leave every bit.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/hash_tile_learner.py [--check benchmarks/tile_learner_hashes.txt]

Prints one SHA-256 per case over every array of the full :class:`hirl.linear_q.LinearQResult`
(weights, curve, eval_episodes, steps, outcome, check_steps, check_episodes, selection,
kept_check: dtype, shape and bytes) or of the evaluator's outputs. Why a script and not only
the unit tests: these are the parking and acrobot chapters' own settings at a scale the tests
cannot afford (hundreds of thousands of steps, the kept-best selection at every check), where
a change in summation order or a skipped product would show up in some weight. ``--check``
compares with a file written by an earlier run (``> file``) and exits non-zero on any
difference. The cases:

- ``parking_FO_lambda0.9_keep20``: the parking chapter's declared learner (8 tilings of the
  book's cells, Watkins lambda 0.9, keep_best) at 3 seeds x 200,000 steps, checked every
  50,000, the success reward only;
- ``parking_FO_lambda0.9_keep20_advance``: the same with 2 progress blocks (an ``advance``
  table of one random region) and a random reward over (progress, cell), so that every step
  moves weights in both blocks and the selection scores a reward over cells;
- ``parking_PO_lambda0_keep20_advance``: one-step Q-learning (lambda 0) on the PO tiles
  (heading and position only), the same reward and progress;
- ``acrobot_tiles``: the acrobot benchmark's tile learner (8 tilings of the 6x6x6x6 grid,
  success reward, epsilon 0.2, optimistic start 1, 3 seeds x 60 episodes) with its default
  evaluator at every 20 episodes;
- ``evaluator_parking_tiles`` / ``evaluator_acrobot_tiles``: :class:`LinearRolloutEvaluator`
  rollouts and returns of random tile weights.
"""

from __future__ import annotations

import argparse
import hashlib
import sys

import numpy as np

from hirl.augment import region_advance
from hirl.domains.parking.env import ParkingSimulator, parking_domain
from hirl.linear_q import LinearRolloutEvaluator, TileFeatures, linear_q_learning
from hirl.domains.parking.features import parking_discretizer

GRID = dict(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)  # book/parking.md
FIELDS = ("weights", "curve", "eval_episodes", "steps", "outcome", "check_steps", "check_episodes", "selection",
          "kept_check")


def digest(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        if a is None:
            h.update(b"None")
            continue
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def result_digest(res) -> str:
    return digest(getattr(res, f) for f in FIELDS)


def cases():
    dom = parking_domain(ParkingSimulator())
    disc = parking_discretizer(**GRID)
    rng = np.random.default_rng(13)
    adv = region_advance(rng.random((1, disc.n_cells)) < 0.2)
    reward = rng.normal(0.0, 0.05, size=(adv.shape[0], disc.n_cells))
    kw = dict(seeds=[0, 1, 2], steps=200_000, episodes=20_000, eval_every_steps=50_000, eval_episodes=30,
              eval_seed=2016, keep_best=20)
    fo = TileFeatures(disc, 8)
    po = TileFeatures(disc, 8, dims=[0, 1, 2])
    yield "parking_FO_lambda0.9_keep20", lambda: result_digest(
        linear_q_learning(dom, fo, trace_decay=0.9, **kw))
    yield "parking_FO_lambda0.9_keep20_advance", lambda: result_digest(
        linear_q_learning(dom, fo, trace_decay=0.9, discretizer=disc, advance=adv, reward=reward, **kw))
    yield "parking_PO_lambda0_keep20_advance", lambda: result_digest(
        linear_q_learning(dom, po, trace_decay=0.0, discretizer=disc, advance=adv, reward=reward, **kw))

    def evaluator_parking():
        ev = LinearRolloutEvaluator(dom, fo, episodes=40, seed=7, discretizer=disc, advance=adv)
        W = np.random.default_rng(3).random((4, adv.shape[0], fo.n_features, dom.n_actions))
        r = ev.rollout(W)
        return digest([r.success, r.failure, r.steps, ev.returns(W, reward, success_reward=1.0, discount=0.9)])
    yield "evaluator_parking_tiles", evaluator_parking

    from hirl.domains.acrobot.env import AcrobotSimulator, acrobot_domain
    from hirl.domains.acrobot.features import acrobot_discretizer

    adom = acrobot_domain(AcrobotSimulator())
    at = TileFeatures(acrobot_discretizer((6, 6, 6, 6)), 8)
    yield "acrobot_tiles", lambda: result_digest(
        linear_q_learning(adom, at, seeds=[0, 1, 2], episodes=60, eval_every=20, eval_episodes=10, eval_seed=2016,
                          q_init=1.0, epsilon=0.2, learning_rate=0.1, discount=0.99))

    def evaluator_acrobot():
        ev = LinearRolloutEvaluator(adom, at, episodes=10, seed=5)
        W = np.random.default_rng(4).random((3, 1, at.n_features, adom.n_actions))
        r = ev.rollout(W)
        return digest([r.success, r.failure, r.steps])
    yield "evaluator_acrobot_tiles", evaluator_acrobot


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--check", help="a file of earlier output: exit 1 unless every hash is the same")
    args = ap.parse_args()
    got = {}
    for name, fn in cases():
        got[name] = fn()
        print(f"{name} {got[name]}", flush=True)
    if args.check:
        want = dict(line.split() for line in open(args.check) if line.strip())
        bad = [k for k in want if got.get(k) != want[k]] + [k for k in got if k not in want]
        if bad:
            print(f"DIFFERENT: {bad}", file=sys.stderr)
            sys.exit(1)
        print("all hashes equal", file=sys.stderr)


if __name__ == "__main__":
    main()
