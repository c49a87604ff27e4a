"""Independent random streams for compiled loops: one splitmix64 state per run.

Every batched learner and simulator of the package gives each seed (or car)
its own stream, seeded from ``numpy.random.SeedSequence``, so that a run's
numbers depend only on its own seed and not on what runs beside it, and the
same seeds give the same numbers bit for bit.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .validation import check_int, check_seeds

__all__ = ["seed_streams", "next_uniform", "epsilon_greedy"]


def seed_streams(seeds, *key) -> np.ndarray:
    """One uint64 state per seed, from ``SeedSequence([seed, *key])``."""
    seeds = check_seeds("seeds", seeds, allow_empty=True)
    key = [check_int(f"key[{i}]", k, low=0) for i, k in enumerate(key)]
    return np.array([np.random.SeedSequence([int(s), *key] if key else int(s)).generate_state(1, np.uint64)[0]
                     for s in seeds], dtype=np.uint64)


@nb.njit(cache=True, inline="always")
def next_uniform(streams, i):
    """Advance stream ``i`` and return a uniform double in [0, 1) (splitmix64)."""
    streams[i] = streams[i] + np.uint64(0x9E3779B97F4A7C15)
    z = streams[i]
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@nb.njit(cache=True, inline="always")
def epsilon_greedy(Q, i, o, epsilon, streams):
    """Action of run ``i`` in Q-row ``o``: random with probability epsilon, else
    greedy with ties broken uniformly at random (reservoir sampling)."""
    A = Q.shape[2]
    if next_uniform(streams, i) < epsilon:
        a = int(next_uniform(streams, i) * A)
        return a if a < A else A - 1
    best = Q[i, o, 0]
    a = 0
    ties = 1
    for b in range(1, A):
        q = Q[i, o, b]
        if q > best:
            best = q
            a = b
            ties = 1
        elif q == best:
            ties += 1
            if next_uniform(streams, i) * ties < 1.0:
                a = b
    return a
