"""Written-out definitions of MaxEnt IRL, the oracles its tests and its chapter share.

Everything here is deliberately naive (enumeration, explicit loops, dense arrays) so
that it can be read against the definitions; :mod:`hirl.irl` is checked against it.
Only for MDPs small enough to list every trajectory.

- :func:`random_mdp`, :func:`deterministic_mdp`: small MDPs of the checks.
- :func:`enumerate_trajectories`, :func:`brute_force_maxent`: the distribution
  ``P(d | s0) ~ prod_t P(s_{t+1}|s_t,a_t) exp(R(d))`` by listing every trajectory.
- :func:`causal_by_hand`: the causal soft Bellman recursion with loops.
- :func:`cliff_corridor`: a corridor with an absorbing success at its end and an
  absorbing failure (a cliff) beside every cell, for the offset question of
  REPRODUCTION.md section 7.
"""

from __future__ import annotations

import numpy as np

from .mdp import TabularMDP

__all__ = ["random_mdp", "deterministic_mdp", "enumerate_trajectories", "brute_force_maxent",
           "as_arrays", "causal_by_hand", "cliff_corridor"]


def random_mdp(S=4, A=3, horizon=5, discount=1.0, terminal=(3,), seed=0, sparsity=0.0):
    """A random stochastic MDP starting in states 0 and 1 (0.6, 0.4); returns (mdp, rng)."""
    rng = np.random.default_rng(seed)
    P = rng.random((S, A, S)) ** 2 * (rng.random((S, A, S)) >= sparsity)
    P[:, :, 0] += 1e-2
    P /= P.sum(axis=2, keepdims=True)
    term = np.zeros(S, dtype=bool)
    term[list(terminal)] = True
    p0 = np.zeros(S)
    p0[:2] = [0.6, 0.4]
    return TabularMDP.create(P, p0, horizon=horizon, discount=discount, terminal=term), rng


def deterministic_mdp():
    """4 states, 2 actions, state 3 terminal; several paths of different lengths."""
    P = np.zeros((4, 2, 4))
    for s, a, s2 in [(0, 0, 1), (0, 1, 2), (1, 0, 0), (1, 1, 3), (2, 0, 3), (2, 1, 2), (3, 0, 3), (3, 1, 3)]:
        P[s, a, s2] = 1.0
    term = np.array([False, False, False, True])
    return TabularMDP.create(P, [0.7, 0.3, 0, 0], horizon=5, terminal=term)


def enumerate_trajectories(mdp):
    """Every trajectory (states, actions, prob of p0 and the dynamics) of a small MDP."""
    P = mdp.dense()
    T = mdp.horizon
    out = []

    def rec(states, actions, w):
        s = states[-1]
        if len(actions) == T or mdp.terminal[s]:
            out.append((list(states), list(actions), w))
            return
        for a in range(mdp.n_actions):
            for s2 in np.flatnonzero(P[s, a]):
                rec(states + [s2], actions + [a], w * P[s, a, s2])

    for s0 in np.flatnonzero(mdp.initial):
        rec([s0], [], mdp.initial[s0])
    return out


def brute_force_maxent(mdp, r):
    """Per-step state marginals (T+1, S) of P(d | s0) ~ prod P exp(R(d)), the trajectories,
    and each log P(d | s0) (dynamics included)."""
    trajs = enumerate_trajectories(mdp)
    R = [sum(r[s, a] for s, a in zip(st, ac)) for st, ac, _ in trajs]
    Z = {}
    for (st, ac, w), Rd in zip(trajs, R):
        Z[st[0]] = Z.get(st[0], 0.0) + w / mdp.initial[st[0]] * np.exp(Rd)
    D = np.zeros((mdp.horizon + 1, mdp.n_states))
    logp = []
    for (st, ac, w), Rd in zip(trajs, R):
        p = w * np.exp(Rd) / Z[st[0]]
        for t, s in enumerate(st):
            D[t, s] += p
        logp.append(np.log(w / mdp.initial[st[0]]) + Rd - np.log(Z[st[0]]))
    return D, trajs, np.array(logp)


def as_arrays(trajs, T):
    """Enumerated trajectories as -1 padded states (N, T+1) and actions (N, T)."""
    N = len(trajs)
    st = np.full((N, T + 1), -1, dtype=np.int64)
    ac = np.full((N, T), -1, dtype=np.int64)
    for i, (s, a, _) in enumerate(trajs):
        st[i, : len(s)] = s
        ac[i, : len(a)] = a
    return st, ac


def causal_by_hand(mdp, r):
    """Q_t = r + E[V_{t+1}], V_t = logsumexp_a Q_t with explicit loops (dense, discount 1)."""
    P, T = mdp.dense(), mdp.horizon
    S, A = r.shape
    V = np.zeros((T + 1, S))
    pi = np.zeros((T, S, A))
    for t in range(T - 1, -1, -1):
        for s in range(S):
            q = [r[s, a] + sum(P[s, a, s2] * (0.0 if mdp.terminal[s2] else V[t + 1, s2])
                               for s2 in range(S)) for a in range(A)]
            V[t, s] = np.log(np.sum(np.exp(q)))
            pi[t, s] = np.exp(np.array(q) - V[t, s])
    return V, pi


CLIFF_ACTIONS = ("left", "right", "jump")


def cliff_corridor(n_cells: int = 6, slip: float = 0.1, horizon: int | None = 30,
                   discount: float = 0.9) -> tuple[TabularMDP, int, int]:
    """A corridor of ``n_cells`` cells above a cliff; returns ``(mdp, success, failure)``.

    Actions "left", "right", "jump": "right" from the last cell enters the absorbing
    success state, "jump" from any cell falls into the absorbing failure state, "left"
    from the first cell stays put. With probability ``slip`` the action is replaced by
    a uniformly random one. The episode starts in the first cell. The corridor offers
    both ends the offset question needs: an early end (jump) and never ending
    (walking back and forth).
    """
    for name, v in (("n_cells", n_cells),) + ((("horizon", horizon),) if horizon is not None else ()):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    if not 0.0 <= slip < 1.0:
        raise ValueError(f"slip must lie in [0, 1), got {slip!r}")
    n = int(n_cells)
    S, A = n + 2, 3
    success, failure = n, n + 1
    move = np.zeros((S, A), dtype=np.int64)
    for c in range(n):
        move[c] = [max(c - 1, 0), c + 1 if c + 1 < n else success, failure]
    move[success], move[failure] = success, failure
    P = np.zeros((S, A, S))
    for s in range(S):
        for a in range(A):
            P[s, a, move[s, a]] += 1.0 - slip
            for b in range(A):
                P[s, a, move[s, b]] += slip / A
    term = np.zeros(S, dtype=bool)
    term[[success, failure]] = True
    p0 = np.zeros(S)
    p0[0] = 1.0
    return TabularMDP.create(P, p0, horizon=horizon, discount=discount, terminal=term), success, failure
