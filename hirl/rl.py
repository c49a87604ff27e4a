"""Tabular Q-learning, many independent seeds advanced together (paper Sec. III-D).

HIRL is judged by how fast a Q-learning agent learns from a reward: after every
episode (or every ``eval_every`` episodes) the agent's greedy policy is
evaluated *exactly*, on the model, under the task's true reward. This module
does both, for ``n`` seeds at once, in compiled loops (numba).

The agent lives in a *world* MDP whose states ``w`` may carry more than the
agent sees. The agent observes ``observation[w]`` (an index into its own Q
table), receives the *learner's* reward ``reward[w, a]`` and is scored by the
*true* reward ``true_reward[w, a]``. This is what lets one learner serve every
method of the paper: plain RL sees the grid cell of a world that also tracks
the true task progress; HIRL sees (cell, learned progress) and is paid a
learned reward; the sliding window sees (cell, previous cells).

Every seed draws from its own random stream (splitmix64 seeded from
``numpy.random.SeedSequence(seed)``), so the result of seed 3 does not depend
on which other seeds run beside it, and the same seeds give the same numbers
bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .mdp import TabularMDP, as_state_action_reward
from .streams import epsilon_greedy, next_uniform, seed_streams
from .validation import check_array, check_int, check_real, check_seeds

__all__ = ["QLearningResult", "q_learning", "learning_rate_schedule", "evaluate_greedy"]


def learning_rate_schedule(episodes: int, learning_rate: float, decay_n0: float | None) -> np.ndarray:
    """Per-episode learning rates.

    With ``decay_n0`` None the rate is constant. Otherwise it is the authors'
    decay ``a0 * (N0 + 1) / (N0 + (episode + 1) ** 1.1)`` (their N0 was 100).
    """
    episodes = check_int("episodes", episodes, low=0)
    learning_rate = check_real("learning_rate", learning_rate, low=0.0, high=1.0, low_open=True)
    if decay_n0 is not None:
        decay_n0 = check_real("decay_n0", decay_n0, low=0.0)
    e = np.arange(episodes, dtype=np.float64)
    if decay_n0 is None:
        return np.full(episodes, float(learning_rate))
    return learning_rate * (decay_n0 + 1.0) / (decay_n0 + (e + 1.0) ** 1.1)


@dataclass
class QLearningResult:
    """What :func:`q_learning` returns.

    Attributes
    ----------
    Q : (n_seeds, L, A) final Q tables, L the number of observations.
    curve : (n_seeds, n_evals) expected true return of the greedy policy.
    eval_episodes : (n_evals,) number of episodes completed at each evaluation.
    steps : (n_seeds, episodes) environment steps taken in each episode.
    updates : total number of Q updates performed (all seeds).
    """

    Q: np.ndarray
    curve: np.ndarray
    eval_episodes: np.ndarray
    steps: np.ndarray
    updates: int

    def greedy(self) -> np.ndarray:
        """Greedy actions (n_seeds, L), ties to the lowest action."""
        return self.Q.argmax(axis=2)


@nb.njit(cache=True)
def _row_cumsum(data, indptr):
    """Cumulative sums within each CSR row (a Python loop over rows took seconds
    on the 10^5-state models of the continuous domains)."""
    cum = np.empty_like(data)
    for r in range(indptr.shape[0] - 1):
        acc = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            acc += data[k]
            cum[k] = acc
    return cum


@nb.njit(cache=True)
def _sample_row(cum, indptr, indices, row, u):
    lo = indptr[row]
    hi = indptr[row + 1]
    x = u * cum[hi - 1]
    # Rows hold few successors: a linear scan beats bisection here.
    k = lo
    while k < hi - 1 and cum[k] <= x:
        k += 1
    return indices[k]


@nb.njit(cache=True)
def _run_episodes(Q, rng, alphas, e0, e1, epsilon, gamma, horizon,
                  cum, indptr, indices, init_cum, obs, reward, terminal, segment, steps):
    n, _, A = Q.shape
    W = init_cum.shape[0]
    updates = 0
    for e in range(e0, e1):
        alpha = alphas[e]
        for i in range(n):
            # initial state
            u = next_uniform(rng, i) * init_cum[W - 1]
            w = 0
            while w < W - 1 and init_cum[w] <= u:
                w += 1
            t = 0
            while t < horizon:
                o = obs[w]
                a = epsilon_greedy(Q, i, o, epsilon, rng)
                w2 = _sample_row(cum, indptr, indices, w * A + a, next_uniform(rng, i))
                target = reward[w, a]
                if not terminal[w2] and segment[w2] == segment[w]:
                    o2 = obs[w2]
                    m = Q[i, o2, 0]
                    for b in range(1, A):
                        if Q[i, o2, b] > m:
                            m = Q[i, o2, b]
                    target += gamma * m
                Q[i, o, a] += alpha * (target - Q[i, o, a])
                updates += 1
                t += 1
                w = w2
                if terminal[w]:
                    break
            steps[i, e] = t
    return updates


@nb.njit(cache=True)
def _evaluate(policy, data, indptr, indices, initial, true_reward, terminal, horizon, A):
    """Exact finite-horizon expected true return of deterministic policies (n, W)."""
    n, W = policy.shape
    out = np.zeros(n)
    V = np.zeros(W)
    V2 = np.zeros(W)
    for i in range(n):
        for w in range(W):
            V[w] = 0.0
        for _ in range(horizon):
            for w in range(W):
                a = policy[i, w]
                row = w * A + a
                acc = true_reward[w, a]
                for k in range(indptr[row], indptr[row + 1]):
                    w2 = indices[k]
                    if not terminal[w2]:
                        acc += data[k] * V[w2]
                V2[w] = acc
            for w in range(W):
                V[w] = V2[w]
        tot = 0.0
        for w in range(W):
            tot += initial[w] * V[w]
        out[i] = tot
    return out


def evaluate_greedy(mdp: TabularMDP, Q: np.ndarray, true_reward, observation=None,
                    horizon: int | None = None) -> np.ndarray:
    """Expected undiscounted true return of the greedy policies of ``Q`` (n, L, A).

    The greedy policy of each seed is lifted to the world states through
    ``observation`` and evaluated exactly by backward induction over
    ``horizon`` steps (default: the MDP's horizon).
    """
    _check_mdp(mdp)
    # The compiled evaluation indexes Q's last axis by the MDP's actions without
    # bounds checks: a wrong shape here once crashed the interpreter.
    Q = check_array("Q", Q, ndim=3)
    if Q.shape[2] != mdp.n_actions or Q.shape[0] < 1 or Q.shape[1] < 1:
        raise ValueError(f"Q must have shape (n_seeds, n_observations, {mdp.n_actions}) for this "
                         f"{mdp.n_actions}-action MDP, got {Q.shape}")
    obs = _observation(mdp, observation, Q.shape[1])
    T = _horizon(mdp, horizon)
    r = as_state_action_reward(mdp, true_reward)
    pol = Q.argmax(axis=2)[:, obs].astype(np.int64)
    return _evaluate(pol, mdp.P.data, mdp.P.indptr, mdp.P.indices, mdp.initial, r,
                     mdp.terminal, T, mdp.n_actions)


def check_learner_settings(epsilon: float, learning_rate: float, discount: float) -> None:
    """The checks every Q-learner of the package makes on its settings."""
    check_real("epsilon", epsilon, low=0.0, high=1.0)
    check_real("learning_rate", learning_rate, low=0.0, high=1.0, low_open=True)
    check_real("discount", discount, low=0.0, high=1.0)


def _check_mdp(mdp) -> None:
    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a hirl.mdp.TabularMDP, got {type(mdp).__name__}")
    # The compiled loops index P, initial and terminal without bounds checks; an MDP
    # built with the raw constructor instead of TabularMDP.create could disagree.
    S, A = mdp.n_states, mdp.n_actions
    if (mdp.P.shape != (S * A, S) or np.shape(mdp.initial) != (S,) or np.shape(mdp.terminal) != (S,)
            or (mdp.P.nnz and (mdp.P.indices.min() < 0 or mdp.P.indices.max() >= S))
            or np.any(np.diff(mdp.P.indptr) == 0)):
        raise ValueError(f"mdp is inconsistent (P {mdp.P.shape}, initial {np.shape(mdp.initial)}, terminal "
                         f"{np.shape(mdp.terminal)} for S={S}, A={A}, or a state-action without "
                         "successors); build it with TabularMDP.create")


def _observation(mdp, observation, n_obs=None):
    if observation is None:
        obs = np.arange(mdp.n_states, dtype=np.int64)
    else:
        obs = np.asarray(observation)
        if obs.shape != (mdp.n_states,) or obs.dtype.kind not in "iu":
            raise ValueError(f"observation must be an integer array of shape ({mdp.n_states},), "
                             f"got {obs.dtype} of shape {obs.shape}")
        obs = obs.astype(np.int64)
        if obs.min() < 0:
            raise ValueError("observation indices must be non-negative")
    if n_obs is not None and obs.max() >= n_obs:
        raise ValueError(f"observation index {obs.max()} is out of range for {n_obs} observations")
    return obs


def _horizon(mdp, horizon):
    T = mdp.horizon if horizon is None else horizon
    if T is None:
        raise ValueError("episodes need a positive integer horizon: the MDP has none, pass horizon=")
    return check_int("horizon", T, low=1)


def q_learning(
    mdp: TabularMDP,
    reward,
    *,
    seeds,
    episodes: int,
    true_reward=None,
    observation=None,
    epsilon: float = 0.3,
    learning_rate: float = 0.1,
    decay_n0: float | None = None,
    discount: float = 0.9,
    horizon: int | None = None,
    eval_every: int = 1,
    q_init: float = 0.0,
    evaluator=None,
    segment=None,
    progress: bool = False,
) -> QLearningResult:
    """Epsilon-greedy tabular Q-learning for many seeds at once.

    Parameters
    ----------
    mdp : the world MDP the agent acts in (its dynamics, start and terminal states).
    reward : (W,) or (W, A) the learner's reward.
    seeds : sequence of int, one independent run each.
    episodes : number of learning episodes per seed.
    true_reward : (W,) or (W, A) reward the greedy policy is scored by
        (default: ``reward``).
    observation : (W,) int, the agent's Q-table index of each world state
        (default: the identity).
    epsilon, learning_rate, discount : the usual; the authors used 0.3, 0.1, 0.9.
    decay_n0 : None for a constant learning rate, or N0 of the authors' decay
        ``a0 (N0 + 1) / (N0 + (episode + 1)^1.1)`` (they used 100).
    horizon : steps per episode (default: the MDP's horizon); also the horizon
        of the evaluation.
    eval_every : evaluate the greedy policy after every this many episodes.
    q_init : initial Q value.
    evaluator : optional callable ``Q (n, L, A) -> (n,)`` that scores the
        greedy policies instead of the exact evaluation on ``mdp``; continuous
        domains use it to roll the policies out in the real simulator while
        learning on an estimated tabular model.
    segment : optional (W,) int array. A transition between world states of
        different segments is treated as the end of an episode for the update
        (no bootstrapping across it): the agent then solves one independent
        problem per segment, which is the paper's K-RL baseline.
    progress : show a tqdm bar over episodes.
    """
    _check_mdp(mdp)
    seeds = check_seeds("seeds", seeds)
    episodes = check_int("episodes", episodes, low=1)
    eval_every = check_int("eval_every", eval_every, low=1)
    if eval_every > episodes:
        # otherwise the learning curve would be empty, and fail far from here
        raise ValueError(f"eval_every={eval_every} exceeds episodes={episodes}: the learning "
                         "curve would have no point")
    check_learner_settings(epsilon, learning_rate, discount)
    if decay_n0 is not None:
        decay_n0 = check_real("decay_n0", decay_n0, low=0.0)
    q_init = check_real("q_init", q_init)
    if evaluator is not None and not callable(evaluator):
        raise TypeError(f"evaluator must be callable, got {type(evaluator).__name__}")
    T = _horizon(mdp, horizon)
    r = as_state_action_reward(mdp, reward)
    r_true = r if true_reward is None else as_state_action_reward(mdp, true_reward)
    obs = _observation(mdp, observation)
    L, A = int(obs.max()) + 1, mdp.n_actions
    if segment is None:
        seg = np.zeros(mdp.n_states, dtype=np.int64)
    else:
        seg = np.asarray(segment)
        if seg.shape != (mdp.n_states,) or seg.dtype.kind not in "iu":
            raise ValueError(f"segment must be an integer array of shape ({mdp.n_states},)")
        seg = seg.astype(np.int64)

    P = mdp.P
    cum = _row_cumsum(P.data, P.indptr)
    init_cum = np.cumsum(mdp.initial)
    alphas = learning_rate_schedule(episodes, learning_rate, decay_n0)

    n = seeds.size
    Q = np.full((n, L, A), float(q_init))
    rng = seed_streams(seeds)
    steps = np.zeros((n, episodes), dtype=np.int64)
    checks = np.arange(eval_every, episodes + 1, eval_every)
    curve = np.zeros((n, checks.size))
    updates = 0
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=episodes, desc="Q-learning", unit="ep", leave=False)
    e0 = 0
    for j, e1 in enumerate(checks):
        updates += _run_episodes(Q, rng, alphas, e0, int(e1), float(epsilon), float(discount), T,
                                 cum, P.indptr, P.indices, init_cum, obs, r, mdp.terminal, seg, steps)
        if evaluator is None:
            curve[:, j] = _evaluate(Q.argmax(axis=2)[:, obs].astype(np.int64), P.data, P.indptr,
                                    P.indices, mdp.initial, r_true, mdp.terminal, T, A)
        else:
            scores = np.asarray(evaluator(Q.copy()), dtype=np.float64)
            if scores.shape != (n,):
                raise ValueError(f"evaluator must return shape ({n},), got {scores.shape}")
            if not np.all(np.isfinite(scores)):
                raise ValueError(f"evaluator returned NaN or infinite scores after {int(e1)} "
                                 f"episodes: {scores.tolist()}")
            curve[:, j] = scores
        if bar is not None:
            bar.update(int(e1) - e0)
        e0 = int(e1)
    if e0 < episodes:  # episodes not a multiple of eval_every
        updates += _run_episodes(Q, rng, alphas, e0, episodes, float(epsilon), float(discount), T,
                                 cum, P.indptr, P.indices, init_cum, obs, r, mdp.terminal, seg, steps)
        if bar is not None:
            bar.update(episodes - e0)
    if bar is not None:
        bar.close()
    return QLearningResult(Q, curve, checks, steps, int(updates))
