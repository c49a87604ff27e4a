"""Tabular Q-learning from *real* simulator experience, many seeds at once.

:mod:`hirl.rl` learns on a tabular model; on the parking task a model estimated
by :func:`hirl.discretize.estimate_model` aggregates the dynamics within each
cell, and Q-learning on it learns policies that exploit the aggregation errors
(they succeed on the model and fail in the simulator). Here the learner instead
steps the *real* simulator: every seed is one car stream, the continuous state is
exact, and only the agent's *view* of it is tabular: the cell of the state
(:class:`hirl.discretize.UniformDiscretizer` of the domain's coordinates),
optionally projected (partial observation) and augmented with the sub-task
progress of Algorithm 3.

What one learner run needs
--------------------------
- a compiled domain (:class:`CompiledDomain`): a numba step
  ``step(s, a, u, params, out) -> status`` (0 running, 1 success, 2 failure;
  ``u`` in [0, 1) the step's noise draw), a numba ``coordinates(s, params, out)``
  (the point the discretizer sees), the parameter vector, the start-state
  sampler and the horizon. :func:`hirl.domains.parking.env.parking_domain` builds it for
  :class:`hirl.domains.parking.env.ParkingSimulator` from the environment's own kernel,
  so learner and evaluator step bit-identical dynamics.
- ``advance`` (P, C) int: the progress after entering cell ``c`` with progress
  ``j`` (:func:`region_advance`, Algorithm 3 on cells: bit ``j`` turns on when the
  car's cell lies in region ``j`` and bit ``j - 1`` is already on). Progress
  starts at ``advance[0, cell(s_0)]`` and is updated after every step, on the
  continuous state's cell, exactly as :class:`hirl.discretize.RolloutEvaluator`
  updates it, so the policy is evaluated in the state space it was learned in.
- ``observation`` (P, C) int: the Q-table row read in (progress, cell).
- the reward: ``reward`` (P, C), paid for every step taken from (progress, cell)
  (a state reward, e.g. a MaxEnt reward learned over (cell, progress)), plus
  ``success_reward`` on the step that ends in success and ``failure_reward`` on
  one that ends in failure. The natural reward is ``reward = 0``,
  ``success_reward = 1``.

Update: ``Q[o, a] += alpha (r + gamma max_a' Q[o', a'] - Q[o, a])`` with no
bootstrap after success or failure; reaching the episode cap is a time limit,
not a terminal state, so it bootstraps. Epsilon-greedy with greedy ties broken
uniformly at random (as :func:`hirl.rl.q_learning`).

Randomness: seed ``i`` owns a splitmix64 stream (from
``numpy.random.SeedSequence(seed)``) that draws its exploration and its
process noise, and a start-state generator; so a seed's run does not depend on
the seeds beside it and the same seeds give bit-identical results.

Evaluation: every ``eval_every`` episodes the greedy policies of all seeds are
scored together by an ``evaluator`` (default
:class:`hirl.linear_q.LinearRolloutEvaluator` in the same simulator, with common
random numbers across policies and checks).

One learner: :func:`simulated_q_learning` is :func:`hirl.linear_q.linear_q_learning`
with one-hot cell features (the table is a weight block per progress value), so
there is one learner loop for tables, tiles, RBFs and the Fourier basis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .augment import region_advance  # re-exported: Algorithm 3 on cells, defined once there
from .discretize import UniformDiscretizer
from .domains.compiled import CompiledDomain  # the interface a simulator hands to the learners
from .rl import check_learner_settings

__all__ = ["CompiledDomain", "SimulatedQResult", "simulated_q_learning", "region_advance", "track_progress",
           "cell_index"]


def track_progress(cells, advance) -> np.ndarray:
    """(T,) progress along a cell sequence ``cells`` (T,), starting from 0 (as the learner)."""
    adv = np.asarray(advance, dtype=np.int64)
    c = np.asarray(cells, dtype=np.int64)
    out = np.empty(c.size, dtype=np.int64)
    j = 0
    for t, ct in enumerate(c):
        j = adv[j, ct]
        out[t] = j
    return out


@nb.njit(cache=True, inline="always")
def cell_index(x, low, width, bins, periodic, strides):
    """Flat cell of point ``x`` on a :class:`hirl.discretize.UniformDiscretizer`'s arrays
    (numba; edge bins hold what lies beyond them, periodic dimensions wrap)."""
    c = 0
    for j in range(x.shape[0]):
        k = int(np.floor((x[j] - low[j]) / width[j]))
        if periodic[j]:
            k %= bins[j]
        elif k < 0:
            k = 0
        elif k >= bins[j]:
            k = bins[j] - 1
        c += k * strides[j]
    return c


@dataclass
class SimulatedQResult:
    """What :func:`simulated_q_learning` returns.

    Q : (n_seeds, L, A) final Q tables. curve : (n_seeds, n_evals) evaluator scores
    (success rates) of the greedy policies. eval_episodes : (n_evals,) episodes
    completed at each check. steps : (n_seeds, episodes) simulator steps per
    learning episode. outcome : (n_seeds, episodes) 0 time-out, 1 success, 2 failure.
    """

    Q: np.ndarray
    curve: np.ndarray
    eval_episodes: np.ndarray
    steps: np.ndarray
    outcome: np.ndarray

    def greedy(self) -> np.ndarray:
        return self.Q.argmax(axis=2)


def reward_table(reward, P: int, C: int) -> np.ndarray:
    """The (P, C) float reward per (progress, cell): None -> zeros, (C,) -> the same for every progress."""
    if reward is None:
        return np.zeros((P, C))
    R = np.asarray(reward, dtype=np.float64)
    if R.shape == (C,):
        R = np.tile(R, (P, 1))
    if R.shape != (P, C):
        raise ValueError(f"reward must have shape ({C},) or ({P}, {C}), got {np.shape(reward)}")
    if not np.all(np.isfinite(R)):
        raise ValueError("reward must be finite")
    return np.ascontiguousarray(R)


def _int_table(name, x, shape=None):
    a = np.asarray(x)
    if a.dtype.kind not in "iu":
        raise ValueError(f"{name} must be an integer array, got dtype {a.dtype}")
    if shape is not None and a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.int64)


def simulated_q_learning(domain: CompiledDomain, discretizer: UniformDiscretizer, *, seeds, episodes: int,
                         reward=None, success_reward: float = 1.0, failure_reward: float = 0.0,
                         advance=None, observation=None, epsilon: float = 0.3,
                         learning_rate: float = 0.1, discount: float = 0.9, eval_every: int = 100,
                         eval_episodes: int = 100, eval_seed: int = 12345, evaluator=None,
                         q_init: float = 0.0, progress: bool = False) -> SimulatedQResult:
    """Epsilon-greedy tabular Q-learning stepping the real simulator, one car per seed.

    Parameters
    ----------
    domain : :class:`CompiledDomain` (e.g. :func:`hirl.domains.parking.env.parking_domain`).
    discretizer : cells of ``domain``'s coordinates (C cells).
    seeds : ints, one independent learner each.
    episodes : learning episodes per seed.
    reward : None (zeros), (C,) or (P, C): reward per step taken from (progress, cell).
    success_reward, failure_reward : paid on the step that ends the episode so.
    advance : (P, C) int progress update (:func:`region_advance`); None: no progress (P = 1).
    observation : (C,) or (P, C) int Q-table row; default ``j * C + c`` (full observation).
    epsilon, learning_rate, discount : the usual (the authors': 0.3, 0.1, 0.9).
    eval_every : the greedy policies are scored after every this many episodes.
    eval_episodes, eval_seed : of the default evaluator
        (:class:`hirl.linear_q.LinearRolloutEvaluator` on one-hot features: the same
        episodes as :class:`RolloutEvaluator` with this seed on domains with ``noise_streams``).
    evaluator : optional callable ``Q (n, L, A) -> (n,)`` replacing the default.
    q_init : initial Q value.

    This is :func:`hirl.linear_q.linear_q_learning` with one-hot cell features
    (:class:`hirl.linear_q.CellFeatures` with ``lookup = observation[0]``): one learner
    loop. ``observation`` must therefore be a per-progress copy of one cell map.
    """
    if not isinstance(domain, CompiledDomain):
        raise TypeError(f"domain must be a CompiledDomain (see hirl.domains.parking.env.parking_domain), got {type(domain).__name__}")
    if not isinstance(discretizer, UniformDiscretizer):
        raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(discretizer).__name__}")
    if discretizer.n_dims != domain.coord_dim:
        raise ValueError(f"the discretizer has {discretizer.n_dims} dimensions, the domain's coordinates {domain.coord_dim}")
    seeds = np.atleast_1d(np.asarray(seeds))
    if seeds.size == 0 or seeds.dtype.kind not in "iu" or seeds.ndim != 1:
        raise ValueError("seeds must be a non-empty 1-d sequence of integers")
    for name, v in (("episodes", episodes), ("eval_every", eval_every), ("eval_episodes", eval_episodes)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    check_learner_settings(epsilon, learning_rate, discount)
    C, A = discretizer.n_cells, int(domain.n_actions)
    if advance is None:
        adv = np.zeros((1, C), dtype=np.int64)
    else:
        adv = _int_table("advance", advance)
        if adv.ndim != 2 or adv.shape[1] != C:
            raise ValueError(f"advance must have shape (P, {C}), got {adv.shape}")
        if adv.min() < 0 or adv.max() >= adv.shape[0]:
            raise ValueError(f"advance values must lie in [0, {adv.shape[0]})")
    P = adv.shape[0]
    if observation is None:
        obs = np.arange(P)[:, None] * C + np.arange(C)[None, :]
    else:
        obs = _int_table("observation", observation)
        if obs.ndim == 1:
            if obs.shape != (C,):
                raise ValueError(f"a 1-d observation must have shape ({C},), got {obs.shape}")
            obs = np.tile(obs, (P, 1))
        elif obs.shape != (P, C):
            raise ValueError(f"observation must have shape ({P}, {C}), got {obs.shape}")
        if obs.min() < 0:
            raise ValueError("observation rows must be non-negative")
    obs = np.ascontiguousarray(obs, dtype=np.int64)
    # The table is the one-hot case of the linear learner: one weight block per progress value
    # over the rows of one cell map, so the rows must be j * L0 + obs[0, c].
    L0 = int(obs[0].max()) + 1
    if np.any(obs != np.arange(P)[:, None] * L0 + obs[0][None, :]):
        raise ValueError("observation must give each progress value its own copy of one cell map: "
                         "observation[j, c] == j * (observation[0].max() + 1) + observation[0, c]")
    L = P * L0
    from .linear_q import CellFeatures, linear_q_learning  # the one learner loop (imports this module)

    identity = L0 == C and np.array_equal(obs[0], np.arange(C))
    feats = CellFeatures(discretizer, lookup=None if identity else obs[0])
    n = seeds.size
    ev = None
    if evaluator is not None:
        ev = lambda W: evaluator(W.reshape(W.shape[0], L, A))  # noqa: E731  (tables (n, L, A))
    res = linear_q_learning(domain, feats, seeds=seeds, episodes=int(episodes), reward=reward,
                            success_reward=success_reward, failure_reward=failure_reward,
                            discretizer=discretizer, advance=None if advance is None else adv,
                            epsilon=epsilon, learning_rate=learning_rate, discount=discount,
                            eval_every=int(eval_every), eval_episodes=int(eval_episodes),
                            eval_seed=int(eval_seed), evaluator=ev, q_init=q_init, progress=progress)
    return SimulatedQResult(res.weights.reshape(n, L, A), res.curve, res.eval_episodes, res.steps, res.outcome)
