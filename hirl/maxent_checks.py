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
- :func:`cliff_walker`: the corridor's demonstrator, mostly walking right.
- :func:`gradient_check`: the likelihood's analytic gradient against central finite
  differences.
- :func:`room_problem`: a room with a known reward (radial features, a step cost) to
  recover from demonstrations.
- :func:`icy_world`, :func:`peer_visitation`: the stochastic grid world of the
  independent implementation ``irl-maxent`` and its expected visitation, in our
  conventions.
"""

from __future__ import annotations

import numpy as np

from .mdp import TabularMDP

__all__ = ["random_mdp", "deterministic_mdp", "enumerate_trajectories", "brute_force_maxent",
           "as_arrays", "causal_by_hand", "cliff_corridor", "cliff_walker", "gradient_check", "ROOM", "room_problem",
           "icy_world", "peer_visitation", "PEER_TERMINAL_REWARD"]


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


def cliff_walker(n_states: int, epsilon: float) -> np.ndarray:
    """The corridor's demonstrator (n_states, 3): "right" but for a uniformly random action
    with probability ``epsilon``, so "left" and "jump" each have ``epsilon / 3``."""
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must lie in [0, 1], got {epsilon!r}")
    return np.tile([epsilon / 3, 1 - 2 * epsilon / 3, epsilon / 3], (n_states, 1))


def gradient_check(mdp, features, states, actions, theta, *, h: float = 1e-6, **kwargs):
    """(central finite differences, analytic gradient) of the mean log-likelihood in ``theta``.

    ``features`` are state-action features (S, A, d), the reward ``features @ theta``;
    ``kwargs`` go to :func:`hirl.irl.log_likelihood` (variant, objective, ends).
    """
    from .irl import log_likelihood

    F = np.asarray(features, dtype=np.float64)

    def f(th):
        return log_likelihood(mdp, F @ th, states, actions, **kwargs)

    _, g_r = log_likelihood(mdp, F @ theta, states, actions, return_grad=True, **kwargs)
    analytic = np.einsum("sad,sa->d", F, g_r)
    fd = np.array([(f(theta + h * e) - f(theta - h * e)) / (2 * h) for e in np.eye(len(theta))])
    return fd, analytic


#: The room of :func:`room_problem` (S start, 0 the goal, # walls).
ROOM = """
#######
#S....#
#.....#
#..#..#
#.....#
#....0#
#######
"""


def room_problem(noise: float, horizon: int = 15):
    """``(mdp, features, theta)``: :data:`ROOM` with action noise ``noise``, the goal its only
    terminal state, five radial features and a constant, and a reward ``features @ theta``
    negative everywhere (a step cost)."""
    from .augment import grid_cell_mdp
    from .domains.gridworld.env import GridWorldEnv
    from .mdp import TabularMDP

    env = GridWorldEnv(ROOM, noise=noise)
    model = env.tabular_model()
    base = grid_cell_mdp(model, horizon=horizon)
    term = np.zeros(base.n_states, dtype=bool)
    term[model.cell_index(env.goals[0])] = True
    mdp = TabularMDP.create(base.P, base.initial, horizon=horizon, terminal=term, n_actions=4)
    centers = np.array([[1, 1], [1, 5], [5, 1], [5, 5], [3, 3]], dtype=float)
    d2 = ((model.cells[:, None].astype(float) - centers[None]) ** 2).sum(-1)
    F = np.hstack([np.exp(-d2 / 4.0), np.ones((model.n_cells, 1))])
    theta = np.array([-0.5, 0.3, 0.2, 0.3, -0.4, -1.0])
    return mdp, F, theta


#: irl-maxent's causal pass lets the agent continue from a terminal state; this reward there
#: makes continuing impossible, our convention that entering it ends the episode.
PEER_TERMINAL_REWARD = -1000.0


def icy_world(size: int = 5, slip: float = 0.2, seed: int = 0):
    """irl-maxent's ``IcyGridWorld`` in our terms: ``(world, P (S, A, S), terminal, p0, r)``,
    the last state terminal, the start the first, a reward uniform in [-3, -2] (``seed``)."""
    import irl_maxent.gridworld as G

    world = G.IcyGridWorld(size, p_slip=slip)
    P = np.transpose(world.p_transition, (0, 2, 1)).copy()  # peer: [from, to, action]
    S = world.n_states
    term = np.zeros(S, dtype=bool)
    term[S - 1] = True
    p0 = np.zeros(S)
    p0[0] = 1.0
    r = np.random.default_rng(seed).uniform(-3.0, -2.0, size=S)
    return world, P, term, p0, r


def peer_visitation(world, p0, r, variant: str, discount: float = 0.9):
    """Expected state visitation computed by ``irl-maxent`` under our conventions.

    ``variant="2008"``: its Algorithm 1 runs 2S backward steps from Z = 1 at the terminal
    state and keeps collecting the terminal's reward; a terminal reward of 0 and
    transitions of total weight 1 (1/A per action) there make Z stay 1, so entering the
    terminal state ends the episode. ``variant="causal"``: its discounted causal pass, with
    :data:`PEER_TERMINAL_REWARD` at the terminal state. Both forward passes are stationary
    and count visits undiscounted until absorption (compare with ``discounted=False`` and,
    for 2008, a horizon long enough that no mass is left).
    """
    import irl_maxent.maxent as M

    S, A = world.n_states, world.n_actions
    term = S - 1
    if variant == "2008":
        P = world.p_transition.copy()
        P[term] = 0.0
        P[term, term, :] = 1.0 / A
        r_peer = np.where(np.arange(S) == term, 0.0, r)
        return M.compute_expected_svf(P, p0, [term], r_peer, eps=1e-14)
    if variant == "causal":
        r_peer = np.where(np.arange(S) == term, PEER_TERMINAL_REWARD, r)
        # irl-maxent 0.1.0 still uses np.float, which NumPy 2 removed: the alias, for this call only
        had = hasattr(np, "float")
        np.float = float
        try:
            return M.compute_expected_causal_svf(world.p_transition, p0, [term], r_peer, discount,
                                                 eps_lap=1e-14, eps_svf=1e-14)
        finally:
            if not had:
                del np.float
    raise ValueError(f"variant must be '2008' or 'causal', got {variant!r}")
