"""Car steps per second: batched parking simulation against the single gymnasium env.

Run: ``.venv/bin/python benchmarks/bench_parking.py [--cars 1000]``. Prints steps/s
of each way of stepping cars and the ratio batched / single (best of a few
repeats, after a warm-up that compiles the numba kernels).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import hirl.envs  # noqa: F401
from hirl.discretize import RolloutEvaluator, estimate_model
from hirl.domains.parking.env import ParkingEnv, ParkingSimulator, ParkingVectorEnv, noise_streams, step_batch
from hirl.domains.parking.features import parking_discretizer


def best_rate(fn, steps, repeats=3):
    fn()  # warm-up (compilation, caches)
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return steps / best


def single_env(env, n_steps, actions):
    def run():
        env.reset(seed=0)
        for a in actions[:n_steps]:
            _, _, term, trunc, _ = env.step(int(a))
            if term or trunc:
                env.reset()
    return run


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cars", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=200, help="batched steps per repeat")
    ap.add_argument("--single-steps", type=int, default=20000)
    args = ap.parse_args()
    n, T = args.cars, args.steps
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 9, size=(T, n))

    rates = {}
    rates["gym.make('hirl/Parking-v0') (wrapped)"] = best_rate(
        single_env(gym.make("hirl/Parking-v0"), args.single_steps, actions.ravel()), args.single_steps)
    rates["ParkingEnv (unwrapped)"] = best_rate(
        single_env(ParkingEnv(), args.single_steps, actions.ravel()), args.single_steps)

    sim = ParkingSimulator()
    S0 = sim.reset_batch(n, 0)

    def batch_generator():
        S, g = S0, np.random.default_rng(1)
        for a in actions:
            S, _, _ = step_batch(S, a, g)

    def batch_streams():
        S, st = S0, noise_streams(np.arange(n))
        for a in actions:
            S, _, _ = step_batch(S, a, st)

    vec = ParkingVectorEnv(n)

    def vector_env():
        vec.reset(seed=0)
        for a in actions:
            vec.step(a)

    rates[f"step_batch, {n} cars, Generator noise"] = best_rate(batch_generator, n * T)
    rates[f"step_batch, {n} cars, per-car streams"] = best_rate(batch_streams, n * T)
    rates[f"ParkingVectorEnv({n}) incl. autoreset"] = best_rate(vector_env, n * T)

    single = rates["gym.make('hirl/Parking-v0') (wrapped)"]
    print(f"{'how':48s} {'car steps/s':>14s} {'x single env':>13s}")
    for k, v in rates.items():
        print(f"{k:48s} {v:14,.0f} {v / single:13.1f}")

    # what the learners pay: model estimation and policy evaluation
    disc = parking_discretizer()
    K = 8
    t = time.perf_counter()
    estimate_model(sim, disc, samples_per_cell=K, seed=0)
    dt_model = time.perf_counter() - t
    t = time.perf_counter()
    estimate_model(sim, disc, samples_per_cell=K, seed=0)
    dt_model = min(dt_model, time.perf_counter() - t)
    ev = RolloutEvaluator(sim, disc, episodes=100, seed=0)
    pol = np.random.default_rng(0).integers(0, 9, (10, disc.n_cells))
    ev.rollout(pol)
    t = time.perf_counter()
    res = ev.rollout(pol)
    dt_eval = time.perf_counter() - t
    print(f"\nestimate_model: {disc.n_cells} cells x 9 actions x {K} samples in {dt_model:.2f} s "
          f"({disc.n_cells * 9 * K / dt_model:,.0f} steps/s)")
    print(f"RolloutEvaluator: 10 policies x 100 episodes ({res.steps.sum():,} car steps) in {dt_eval * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
