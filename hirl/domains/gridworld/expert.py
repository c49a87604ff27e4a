"""The grid worlds' demonstrator.

:func:`grid_demonstrations` is an expert that
solves the true, sequential task, with noise. The authors trained a Q-learning
expert on the true reward and recorded 5 rollouts with its exploration
(epsilon = 0.3) still on, so their demonstrations are noisy. Ours is the
*optimal* policy of the true task (value iteration on the exact model of (cell,
progress), the limit a trained Q-learner approaches), rolled out with the same
epsilon = 0.3 of random actions on top of the environment's own action noise. A
rollout that does not finish the task within the step limit is discarded and
another one drawn, so that every demonstration solves the task; how many were
discarded is reported.
"""

from __future__ import annotations

import numpy as np

from ...demonstrations import Demonstrations
from ...mdp import sample_trajectories, value_iteration
from ...validation import check_int, check_rng
from .env import GridModel, GridWorldEnv

__all__ = ["grid_demonstrations"]


def grid_demonstrations(env: GridWorldEnv, n: int = 5, epsilon: float = 0.3, rng=None,
                        model: GridModel | None = None, max_tries: int = 100) -> Demonstrations:
    """``n`` successful demonstrations of the grid task by the noisy optimal expert."""
    check_int("max_tries", max_tries, low=1)
    check_rng("rng", rng)
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"the number of demonstrations must be a positive integer, got {n!r}")
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must lie in [0, 1], got {epsilon}")
    model = env.tabular_model() if model is None else model
    mdp = model.mdp
    _, _, pi = value_iteration(mdp, model.reward)                 # (T, W)
    A = mdp.n_actions
    policy = np.full((mdp.horizon, mdp.n_states, A), epsilon / A)
    np.put_along_axis(policy, pi[:, :, None], epsilon / A + 1.0 - epsilon, axis=2)
    rng = np.random.default_rng(rng)
    feats = model.features()
    kept_s, kept_a, kept_l = [], [], []
    discarded = 0
    for _ in range(max_tries):
        s, a, lengths = sample_trajectories(mdp, policy, n, rng=rng)
        done = np.array([mdp.terminal[s[i, lengths[i]]] for i in range(n)])
        for i in np.flatnonzero(done):
            if len(kept_l) < n:
                kept_s.append(s[i]); kept_a.append(a[i]); kept_l.append(lengths[i])
        discarded += int((~done).sum())
        if len(kept_l) == n:
            break
    else:
        raise RuntimeError(f"the expert solved fewer than {n} of {max_tries * n} rollouts")
    states, actions, lengths = np.array(kept_s), np.array(kept_a), np.array(kept_l)
    features = [feats[states[i, : lengths[i] + 1]] for i in range(n)]
    return Demonstrations(states, actions, features, discarded)
