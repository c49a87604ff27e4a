"""Demonstrations: one episode of a continuous domain, and the grid-world demonstrator.

:class:`Demonstration` is the one type of a demonstrated episode that the
continuous domains' demonstrators return (acrobot's swing-up, pinball's planner,
the scripted parking controller), validated on construction so that the
segmentation, the discretized models and the IRL can trust its shapes.

The grid worlds' demonstrator, :func:`grid_demonstrations`, is an expert that
solves the true, sequential task, with noise. The authors trained a Q-learning
expert on the true reward and recorded 5 rollouts with its exploration
(epsilon = 0.3) still on, so their demonstrations are noisy. Ours is the
*optimal* policy of the true task (value iteration on the exact model of (cell,
progress), the limit a trained Q-learner approaches), rolled out with the same
epsilon = 0.3 of random actions on top of the environment's own action noise. A
rollout that does not finish the task within the step limit is discarded and
another one drawn, so that every demonstration solves the task; how many were
discarded is reported. Its batch, :class:`Demonstrations`, is padded index
arrays of a tabular task, not a list of episodes.

The environments (``hirl/envs``) import this module for :class:`Demonstration`;
it imports only the grid environment, :mod:`hirl.mdp` and the argument checks,
none of the experiment layer, so the environments stay leaves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .envs.gridworld import GridModel, GridWorldEnv
from .mdp import sample_trajectories, value_iteration
from .validation import WrongTypeError, check_array, check_int, check_rng, check_seed

__all__ = ["Demonstration", "Demonstrations", "grid_demonstrations"]


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One demonstrated episode of a continuous domain, checked on construction.

    Attributes
    ----------
    states : (T + 1, d) float64, finite: states s_0 .. s_T as the domain's
        demonstrator records them (raw acrobot states, pinball observations, full
        parking states with the parked cars' poses).
    actions : (T,) int64 action indices a_0 .. a_{T-1} >= 0, as executed by the
        demonstrator (after its own epsilon-exploration, before the environment's
        noise).
    success : whether the episode ended at the goal (acrobot's bar, pinball's
        target, parking's slot).
    crashed : whether it ended in a failure state (parking's collisions; the
        other domains have none, so False).
    seed : the environment reset seed that replays the episode, where the
        demonstrator records it (parking), else None.
    collisions : (T,) bool ``info["collision"]`` of each step, where the domain
        reports collisions (pinball), else None: ``collisions[t]`` is the move
        from ``states[t]`` to ``states[t + 1]``.
    """

    # The extras are typed fields with neutral defaults rather than an ``info``
    # mapping: each is read by name (a replay needs ``seed``, the collision test
    # ``collisions``), so as fields they are checked here (a seed, T flags), appear
    # in this docstring, and a misspelt one is an error instead of a silent new key.
    states: np.ndarray
    actions: np.ndarray
    success: bool
    crashed: bool = False
    seed: int | None = None
    collisions: np.ndarray | None = None

    def __post_init__(self):
        states = check_array("Demonstration states", self.states, ndim=2)
        raw = np.asarray(self.actions)
        # float actions would be a continuous control passed by mistake, not indices
        if raw.dtype.kind not in "iu":
            raise WrongTypeError(f"Demonstration actions must be integer action indices, got dtype {raw.dtype}")
        actions = check_array("Demonstration actions", raw, ndim=1, dtype=np.int64, low=0)
        if len(states) != len(actions) + 1:
            raise ValueError(f"a Demonstration has one more state than actions (s_0 .. s_T, a_0 .. a_(T-1)); "
                             f"got {len(states)} states and {len(actions)} actions")
        for name in ("success", "crashed"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise WrongTypeError(f"Demonstration {name} must be a bool, got {getattr(self, name)!r}")
        if self.success and self.crashed:
            raise ValueError("a Demonstration cannot both succeed and crash")
        seed = None if self.seed is None else check_seed("Demonstration seed", self.seed)
        collisions = self.collisions
        if collisions is not None:
            collisions = np.asarray(collisions)
            if collisions.dtype != bool or collisions.shape != actions.shape:
                raise ValueError(f"Demonstration collisions must be one bool flag per step, shape {actions.shape}; "
                                 f"got dtype {collisions.dtype} and shape {collisions.shape}")
        # frozen: the checked (and, where needed, converted) values replace the inputs
        for name, value in (("states", states), ("actions", actions), ("success", bool(self.success)),
                            ("crashed", bool(self.crashed)), ("seed", seed), ("collisions", collisions)):
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        """The number of steps T."""
        return len(self.actions)

    @property
    def collision_times(self) -> np.ndarray:
        """Indices ``t + 1`` of the first state after each colliding step ``t``."""
        if self.collisions is None:
            raise ValueError("this demonstration has no collision record (its domain reports none)")
        return np.flatnonzero(self.collisions) + 1


@dataclass(frozen=True, eq=False)
class Demonstrations:
    """N demonstrations of a tabular task.

    states : (N, T+1) world-state indices, -1 after the episode ended.
    actions : (N, T) actions, -1 after the end.
    lengths : (N,) number of actions of each demonstration.
    features : list of N arrays (lengths[i] + 1, p): f(s_t) along each demonstration.
    n_discarded : rollouts drawn and discarded because they failed the task.
    """

    states: np.ndarray
    actions: np.ndarray
    lengths: np.ndarray
    features: list
    n_discarded: int

    def __len__(self):
        return len(self.lengths)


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
    return Demonstrations(states, actions, lengths, features, discarded)
