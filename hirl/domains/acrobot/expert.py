"""The acrobot's demonstrator: an energy-pumping swing-up, and noisy demonstrations by it."""

from __future__ import annotations

import numpy as np

from ...demonstrations import Demonstration
from ...streams import episode_seeds, exploration_rng
from ...validation import check_epsilon, check_int
from .env import MAX_STEPS, NOISE, BatchedAcrobot

__all__ = ["swing_up_action", "demonstrations"]


def swing_up_action(states) -> np.ndarray:
    """Energy-pumping swing-up: torque ``-sign(dtheta1)``, as an action (B,) in {0, 2}.

    The motor's torque acts on link 2 and, with the opposite sign, on the
    passive link 1; pushing link 1 along its own swing feeds energy into it
    every half period until the tip clears the bar. Bang-bang, like the three
    available torques. (Spong's classic pump ``+sign(dtheta2)``, the sign of
    the power ``tau * dtheta2``, also works but failed on 0.3% of 2000 noisy
    episodes; this rule failed on none of 5000 at noise 0, 0.2, 0.5 and 1.)
    """
    s = np.asarray(states, dtype=np.float64)
    return np.where(s[..., 2] > 0.0, 0, 2).astype(np.int64)


def demonstrations(n: int, seed: int = 0, noise: float = NOISE, max_steps: int = MAX_STEPS,
                   policy=swing_up_action, epsilon: float = 0.0) -> list[Demonstration]:
    """``n`` noisy demonstrations by ``policy`` (default :func:`swing_up_action`).

    Episode ``i`` runs :class:`AcrobotEnv` dynamics from the seed
    ``episode_seeds(seed, n)[i]`` (:mod:`hirl.streams`), so the first five of 25 demonstrations are the
    five of ``demonstrations(5, seed)``. States are raw (theta1, theta2,
    dtheta1, dtheta2); ``policy`` maps (B, 4) states to (B,) actions. With
    probability ``epsilon`` the demonstrator's action is replaced by a uniformly
    random one (the authors' demonstrations came from a Q-learning expert with
    epsilon = 0.3 still on); ``actions`` records what was executed. Failed
    episodes are kept, with ``success`` False.
    """
    n = check_int("the number of demonstrations n", n, low=1)
    epsilon = check_epsilon(epsilon)
    seeds = episode_seeds(seed, n)
    env = BatchedAcrobot(n, noise=noise, max_steps=max_steps)
    S = [env.reset(seed=seeds)]
    explore = [exploration_rng(s) for s in seeds]  # apart from the env's own draws
    A = []
    while not env.done.all():
        a = np.asarray(policy(env.states), dtype=np.int64)
        if epsilon > 0:
            for i in np.flatnonzero(~env.done):
                if explore[i].random() < epsilon:
                    a[i] = explore[i].integers(3)
        A.append(np.where(env.done, -1, a))
        S.append(env.step(a)[0])
    S, A = np.stack(S, axis=1), np.stack(A, axis=1)
    return [Demonstration(S[i, : env.t[i] + 1].copy(), A[i, : env.t[i]].copy(), bool(env.success[i]))
            for i in range(n)]
