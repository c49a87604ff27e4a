"""Independent random streams: the package's one seed derivation, and splitmix64 loops.

Every seed or generator the package derives from another comes from here, and from
one rule: the words of ``numpy.random.SeedSequence([seed, *key])``.

- :func:`episode_seeds` ``(seed, n)``: the first ``n`` 32-bit words of
  ``SeedSequence(seed)``, one environment reset seed per episode;
- :func:`sub_seed` ``(seed, *key)``: the first 32-bit word of
  ``SeedSequence([seed, *key])``, one independent seed per purpose (the
  demonstrations, the model, the evaluation of a replication);
- :func:`seed_streams` ``(seeds, *key)``: the first 64-bit word, one splitmix64
  state per run for the compiled loops (:func:`next_uniform`);
- :func:`keyed_rng` ``(seed, *key)``: a numpy ``Generator`` on
  ``SeedSequence([seed, *key])`` itself, for code that draws with numpy, under
  three names: :func:`demonstration_rng` (a replication's grid demonstrations),
  :func:`exploration_rng` (a demonstrator's random actions in one episode) and
  :func:`named_rng` (a purpose keyed by a name).

What a key means, under which seed:

- under a replication's seed ``s``: :data:`MODEL` (0) the estimated model's samples,
  :data:`DEMONSTRATIONS` (1) its demonstrations (``sub_seed(s, 1)`` for the
  continuous domains, :func:`demonstration_rng` for the grid worlds),
  :data:`EVALUATION` (2) its evaluation episodes, :data:`LEARNING` (3) its
  in-simulator learner's episodes;
- under an episode's reset seed: :data:`EXPLORATION` (1) the demonstrator's
  epsilon-random actions (:func:`exploration_rng`), apart from the environment's
  own draws under the bare seed;
- under a summary's seed: ``crc32(name)`` one domain's bootstrap (:func:`named_rng`).

A key means something only with its seed: the seed is part of the hashed entropy, so
the same key under two seeds gives independent streams. ``sub_seed(seed) ==
episode_seeds(seed, 1)[0]``, and a word never
depends on how many were asked for: the first ``m`` episode seeds are the same for
every ``n >= m``, which makes 5 demonstrations a prefix of 25. Every batched learner
and simulator gives each seed (or car) its own stream, so that a run's numbers
depend only on its own seed and not on what runs beside it, and the same seeds
give the same numbers bit for bit.
"""

from __future__ import annotations

import zlib

import numba as nb
import numpy as np

from .validation import check_int, check_seed, check_seeds

__all__ = ["episode_seeds", "sub_seed", "seed_streams", "keyed_rng", "demonstration_rng", "exploration_rng",
           "named_rng", "MODEL", "DEMONSTRATIONS", "EVALUATION", "LEARNING", "EXPLORATION", "next_uniform",
           "epsilon_greedy"]

#: key of a replication's estimated-model samples (0: ``sub_seed(s, MODEL) == sub_seed(s)``)
MODEL = 0
#: key of a replication's demonstrations
DEMONSTRATIONS = 1
#: key of a replication's evaluation episodes
EVALUATION = 2
#: key of a replication's in-simulator learning episodes
LEARNING = 3
#: key, under an episode's reset seed, of the demonstrator's random actions in that episode
EXPLORATION = 1


def _words(seed: int, key: list, n: int, dtype) -> np.ndarray:
    # SeedSequence(s) and SeedSequence([s]) hash the same entropy, so a bare seed
    # is the empty key; words are drawn by index from the hashed pool, which is
    # what makes the first m words independent of n (the prefix property).
    return np.random.SeedSequence([int(seed), *key] if key else int(seed)).generate_state(n, dtype)


def _check_key(key) -> list[int]:
    return [check_int(f"key[{i}]", k, low=0) for i, k in enumerate(key)]


def episode_seeds(seed: int, n: int) -> list[int]:
    """``n`` environment reset seeds for the episodes of one run: Python ints in [0, 2**32).

    The first ``n`` 32-bit words of ``numpy.random.SeedSequence(seed)``
    (argument order as ``SeedSequence``: the seed first). The first ``m`` do not
    depend on ``n``, so 5 demonstrations are the first 5 of 25; different
    ``seed`` give independent episodes. Python ints, because gymnasium's
    ``reset(seed=...)`` takes only those.
    """
    seed, n = check_seed("seed", seed), check_int("the number of episodes n", n, low=0)
    return [int(w) for w in _words(seed, [], n, np.uint32)]


def sub_seed(seed: int, *key) -> int:
    """An independent seed in [0, 2**32) for the purpose ``key`` of the run ``seed``.

    The first 32-bit word of ``numpy.random.SeedSequence([seed, *key])``: e.g.
    ``sub_seed(s, 1)`` draws replication ``s``'s demonstrations and
    ``sub_seed(s, 2)`` its evaluation episodes, so neither depends on the other.
    ``key`` entries are non-negative integers; with no key this is
    ``episode_seeds(seed, 1)[0]``. ``SeedSequence`` pads its entropy with zeros,
    so trailing zeros of a key are invisible: ``sub_seed(s, 0) == sub_seed(s)``
    (and ``seed_streams([s], 0) == seed_streams([s])``); give a new purpose a
    non-zero key.
    """
    seed = check_seed("seed", seed)
    return int(_words(seed, _check_key(key), 1, np.uint32)[0])


def seed_streams(seeds, *key) -> np.ndarray:
    """One uint64 splitmix64 state per seed: the first 64-bit word of ``SeedSequence([seed, *key])``."""
    seeds = check_seeds("seeds", seeds, allow_empty=True)
    key = _check_key(key)
    return np.array([_words(s, key, 1, np.uint64)[0] for s in seeds], dtype=np.uint64)


def keyed_rng(seed: int, *key) -> np.random.Generator:
    """A numpy ``Generator`` on ``SeedSequence([seed, *key])`` (``default_rng([seed, *key])``).

    The stream whose first words :func:`sub_seed` and :func:`seed_streams` take, for
    code that draws with numpy itself. With no key this is ``default_rng(seed)``.
    """
    seed = check_seed("seed", seed)
    key = _check_key(key)
    return np.random.default_rng(np.random.SeedSequence([seed, *key] if key else seed))


def demonstration_rng(seed: int) -> np.random.Generator:
    """The generator of replication ``seed``'s grid-world demonstrations: key :data:`DEMONSTRATIONS`.

    ``default_rng(SeedSequence([seed, 1]))``, what the grid experiments pass to
    :func:`hirl.domains.gridworld.expert.grid_demonstrations`, so that a chapter that redraws a
    replication's demonstrations gets the experiment's own.
    """
    return keyed_rng(seed, DEMONSTRATIONS)


def exploration_rng(episode_seed: int) -> np.random.Generator:
    """The generator of a demonstrator's random actions in the episode reset with ``episode_seed``.

    ``default_rng([episode_seed, 1])`` (key :data:`EXPLORATION`): apart from the
    environment's own draws, which use the bare reset seed, so exploring changes
    which actions are taken but not the noise of the episode's dynamics.
    """
    return keyed_rng(episode_seed, EXPLORATION)


def named_rng(seed: int, name: str) -> np.random.Generator:
    """A generator keyed by a name: ``default_rng([seed, zlib.crc32(name)])`` (UTF-8).

    For one stream per named item (the summary's bootstrap of each domain, keyed by
    its results prefix), so an item's draws do not depend on which other items exist.
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, got {type(name).__name__}")
    return keyed_rng(seed, zlib.crc32(name.encode()))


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
