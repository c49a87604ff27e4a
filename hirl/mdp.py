"""Tabular Markov decision processes (paper Section II-A).

A finite MDP ``M = <S, A, P, R, T>`` is held as a transition model of shape
(S, A, S), an initial distribution ``p0`` and either a finite horizon ``T`` or a
discount. Transitions are stored sparse, as a CSR matrix of shape (S*A, S) whose
row ``s*A + a`` is ``P(. | s, a)``: grid worlds have a handful of successors per
state-action, and the augmented MDPs of HIRL reach 10^5 states, where a dense
(S, A, S) array would not fit in memory.

States may be *terminal*: entering one ends the episode, and no reward is
collected from it on. Planning treats a terminal state as having value 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .validation import check_array, check_int, check_real, check_rng

__all__ = [
    "TabularMDP",
    "value_iteration",
    "policy_evaluation",
    "expected_return",
    "greedy_policy",
    "sample_trajectories",
    "as_state_action_reward",
    "check_transitions",
]

_ATOL = 1e-8


def _check_finite(name: str, x: np.ndarray) -> None:
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains NaN or infinite values")


def check_transitions(P, n_actions: int) -> None:
    """Raise if the CSR rows (S*A, S) are not probability distributions."""
    _check_finite("transitions", P.data)
    if P.data.size and P.data.min() < 0:
        raise ValueError("transitions contain negative probabilities")
    row_sums = np.asarray(P.sum(axis=1)).ravel()
    bad = np.flatnonzero(np.abs(row_sums - 1.0) > 1e-6)
    if bad.size:
        s, a = divmod(int(bad[0]), n_actions)
        raise ValueError(
            f"transitions are not stochastic: rows must sum to 1, but P(.|s={s}, a={a}) sums to "
            f"{row_sums[bad[0]]:.6g} ({bad.size} rows do not)"
        )


def _as_csr(transitions, n_states: int | None = None, n_actions: int | None = None):
    """Return transitions as CSR of shape (S*A, S), with S and A."""
    if sp.issparse(transitions):
        P = sp.csr_array(transitions, dtype=np.float64)
        if n_actions is None:
            raise ValueError(
                "a sparse transition matrix must come with n_actions "
                "(its shape is (S*A, S))"
            )
        n_actions = check_int("n_actions", n_actions, low=1)
        if P.shape[1] == 0:
            raise ValueError("transitions must have at least one state")
        S = P.shape[1]
        if P.shape[0] != S * n_actions:
            raise ValueError(
                f"sparse transitions have shape {P.shape}, expected "
                f"(S*A, S) = ({S * n_actions}, {S}) for S={S}, A={n_actions}"
            )
        return P, S, n_actions
    T = check_array("transitions", transitions, finite=False)  # NaN: named by check_transitions
    if T.ndim != 3 or T.shape[0] != T.shape[2]:
        raise ValueError(
            f"transitions must have shape (S, A, S), got {T.shape}"
        )
    S, A, _ = T.shape
    if S == 0 or A == 0:
        raise ValueError("transitions must have at least one state and one action")
    return sp.csr_array(T.reshape(S * A, S)), S, A


@dataclass(frozen=True, eq=False)
class TabularMDP:
    """A finite MDP without a reward: dynamics, start distribution, horizon.

    Parameters
    ----------
    transitions : array of shape (S, A, S) or sparse matrix of shape (S*A, S)
        ``transitions[s, a, s2] = P(s2 | s, a)``. Every row must be a
        probability distribution.
    initial : array of shape (S,)
        Distribution of the first state.
    horizon : int or None
        Number of decisions in an episode (finite-horizon MDP), or None for an
        infinite-horizon discounted MDP.
    discount : float in (0, 1]
        Discount factor. Must be < 1 when ``horizon`` is None.
    terminal : bool array of shape (S,), optional
        States that end the episode when entered.
    n_actions : int, optional
        Needed only when ``transitions`` is sparse.

    Use :meth:`TabularMDP.create` (which validates) rather than the raw
    constructor.
    """

    P: sp.csr_array  # (S*A, S)
    initial: np.ndarray  # (S,)
    n_states: int
    n_actions: int
    horizon: int | None
    discount: float
    terminal: np.ndarray  # (S,) bool

    @classmethod
    def create(
        cls,
        transitions,
        initial,
        horizon: int | None = None,
        discount: float = 1.0,
        terminal=None,
        n_actions: int | None = None,
    ) -> "TabularMDP":
        P, S, A = _as_csr(transitions, n_actions=n_actions)
        check_transitions(P, A)
        p0 = np.asarray(initial, dtype=np.float64)
        if p0.shape != (S,):
            raise ValueError(f"initial distribution has shape {p0.shape}, expected ({S},)")
        _check_finite("initial distribution", p0)
        if p0.min() < 0 or abs(p0.sum() - 1.0) > 1e-6:
            raise ValueError("initial distribution must be non-negative and sum to 1")
        if horizon is not None:
            horizon = check_int("horizon", horizon, low=1)
        discount = check_real("discount", discount, low=0.0, high=1.0, low_open=True)
        if horizon is None and discount >= 1.0:
            raise ValueError("an infinite-horizon MDP (horizon=None) needs discount < 1")
        if terminal is None:
            term = np.zeros(S, dtype=bool)
        else:
            raw = np.asarray(terminal)
            if raw.dtype.kind not in "biu" or (raw.dtype.kind in "iu" and raw.size and not np.isin(raw, (0, 1)).all()):
                raise ValueError(f"terminal must be a boolean mask of shape ({S},), got {raw.dtype} values")
            term = raw.astype(bool)
            if term.shape != (S,):
                raise ValueError(f"terminal mask has shape {term.shape}, expected ({S},)")
        P.sort_indices()
        return cls(P, p0, S, A, horizon, discount, term)

    # Convenience -------------------------------------------------------
    def dense(self) -> np.ndarray:
        """The transition array of shape (S, A, S) (for small MDPs)."""
        return self.P.toarray().reshape(self.n_states, self.n_actions, self.n_states)

    def expect(self, V: np.ndarray) -> np.ndarray:
        """E[V(s') | s, a] as an (S, A) array (V of shape (S,)), terminal V = 0."""
        V = np.where(self.terminal, 0.0, V)
        return (self.P @ V).reshape(self.n_states, self.n_actions)

    def with_horizon(self, horizon: int | None, discount: float | None = None) -> "TabularMDP":
        return TabularMDP.create(
            self.P, self.initial, horizon,
            self.discount if discount is None else discount,
            self.terminal, n_actions=self.n_actions,
        )


def _check_mdp(mdp) -> None:
    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a TabularMDP (built with TabularMDP.create), got {type(mdp).__name__}")


def as_state_action_reward(mdp: TabularMDP, reward) -> np.ndarray:
    """Broadcast a reward of shape (S,) or (S, A) to (S, A), validated."""
    _check_mdp(mdp)
    r = check_array("reward", reward, finite=False)
    if r.shape == (mdp.n_states,):
        r = np.repeat(r[:, None], mdp.n_actions, axis=1)
    if r.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(
            f"reward has shape {np.shape(reward)}, expected ({mdp.n_states},) "
            f"or ({mdp.n_states}, {mdp.n_actions})"
        )
    _check_finite("reward", r)
    return r


def value_iteration(mdp: TabularMDP, reward, tol: float = 1e-10, max_iter: int = 100_000):
    """Optimal values by (finite-horizon or discounted) value iteration.

    Returns ``(V, Q, policy)``. For a finite horizon T: ``V`` has shape (T+1, S)
    with ``V[T] = 0``, ``Q`` has shape (T, S, A), and ``policy`` (T, S) gives the
    optimal action at each step (non-stationary). For a discounted MDP:
    ``V`` (S,), ``Q`` (S, A), ``policy`` (S,). Ties break to the lowest action.
    """
    _check_mdp(mdp)
    r = as_state_action_reward(mdp, reward)
    tol = check_real("tol", tol, low=0.0, low_open=True)
    max_iter = check_int("max_iter", max_iter, low=1)
    g = mdp.discount
    if mdp.horizon is not None:
        T = mdp.horizon
        V = np.zeros((T + 1, mdp.n_states))
        Q = np.zeros((T, mdp.n_states, mdp.n_actions))
        for t in range(T - 1, -1, -1):
            Q[t] = r + g * mdp.expect(V[t + 1])
            V[t] = Q[t].max(axis=1)
        return V, Q, Q.argmax(axis=2)
    V = np.zeros(mdp.n_states)
    for _ in range(max_iter):
        Q = r + g * mdp.expect(V)
        V_new = Q.max(axis=1)
        if np.max(np.abs(V_new - V)) < tol * (1 - g):
            V = V_new
            break
        V = V_new
    else:
        raise RuntimeError(f"value iteration did not converge in {max_iter} iterations")
    Q = r + g * mdp.expect(V)
    return V, Q, Q.argmax(axis=1)


def _policy_matrix(mdp: TabularMDP, policy) -> np.ndarray:
    """A policy as action probabilities: (S, A) or (T, S, A)."""
    pi = np.asarray(policy)
    S, A = mdp.n_states, mdp.n_actions
    if pi.dtype.kind not in "iuf":
        raise TypeError(f"policy must be an integer (deterministic) or float (stochastic) array, got dtype {pi.dtype}")
    if pi.dtype.kind in "iu":
        if pi.shape[-1] != S or pi.ndim not in (1, 2):
            raise ValueError(f"a deterministic policy must have shape (S,) or (T, S) with S={S}, got {pi.shape}")
        if pi.size and (pi.min() < 0 or pi.max() >= A):
            raise ValueError(f"policy actions must lie in [0, {A})")
        return np.eye(A)[pi]
    pi = pi.astype(np.float64)
    if pi.ndim not in (2, 3) or pi.shape[-2:] != (S, A):
        raise ValueError(f"a stochastic policy must have shape (S, A) or (T, S, A), got {pi.shape}")
    _check_finite("policy", pi)
    if pi.min() < 0 or np.max(np.abs(pi.sum(-1) - 1)) > 1e-6:
        raise ValueError("policy rows must be probability distributions")
    return pi


def policy_evaluation(mdp: TabularMDP, policy, reward, tol: float = 1e-10, max_iter: int = 100_000):
    """Value of a policy: (T+1, S) for a finite horizon, (S,) when discounted.

    ``policy`` is deterministic (integer array (S,) or (T, S)) or stochastic
    ((S, A) or (T, S, A)); a stationary policy is used at every step.
    """
    r = as_state_action_reward(mdp, reward)
    check_real("tol", tol, low=0.0, low_open=True)
    check_int("max_iter", max_iter, low=1)
    pi = _policy_matrix(mdp, policy)
    g = mdp.discount
    if mdp.horizon is not None:
        T = mdp.horizon
        if pi.ndim == 3 and pi.shape[0] != T:
            raise ValueError(f"a non-stationary policy must have {T} steps, got {pi.shape[0]}")
        V = np.zeros((T + 1, mdp.n_states))
        for t in range(T - 1, -1, -1):
            p = pi[t] if pi.ndim == 3 else pi
            V[t] = np.sum(p * (r + g * mdp.expect(V[t + 1])), axis=1)
        return V
    if pi.ndim == 3:
        raise ValueError("a discounted MDP takes a stationary policy")
    # Solve (I - g P_pi) V = r_pi exactly: small S is the common case, and the
    # sparse solve is exact where iteration would only approach the answer.
    S, A = mdp.n_states, mdp.n_actions
    live = (~mdp.terminal).astype(np.float64)
    weights = sp.csr_array(
        (pi.ravel(), (np.repeat(np.arange(S), A), np.arange(S * A))), shape=(S, S * A)
    )
    P_pi = (weights @ mdp.P) @ sp.diags_array(live)
    r_pi = np.sum(pi * r, axis=1)
    return sp.linalg.spsolve(sp.csc_array(sp.eye_array(S) - g * P_pi), r_pi)


def expected_return(mdp: TabularMDP, policy, reward) -> float:
    """Expected (discounted) return of ``policy`` from the initial distribution."""
    V = policy_evaluation(mdp, policy, reward)
    return float(mdp.initial @ (V[0] if V.ndim == 2 else V))


def greedy_policy(Q: np.ndarray) -> np.ndarray:
    """Greedy actions of a Q array (..., S, A), ties to the lowest action."""
    Q = np.asarray(Q, dtype=np.float64)
    if Q.ndim < 1 or Q.shape[-1] == 0:
        raise ValueError(f"Q must have at least one action on its last axis, got shape {Q.shape}")
    if np.isnan(Q).any():
        raise ValueError("Q contains NaN: its greedy action is undefined")
    return Q.argmax(axis=-1)


def sample_trajectories(mdp: TabularMDP, policy, n: int, rng=None, horizon: int | None = None):
    """Roll out ``policy`` for ``n`` episodes, reproducibly.

    Returns ``(states, actions, lengths)``: ``states`` (n, T+1) and ``actions``
    (n, T) integer arrays padded with -1 after an episode ends in a terminal
    state; ``lengths[i]`` is the number of actions taken in episode ``i``.
    ``rng`` is a seed or ``numpy.random.Generator``.
    """
    _check_mdp(mdp)
    n = check_int("n", n, low=1)
    T = horizon if horizon is not None else mdp.horizon
    if T is None:
        raise ValueError("sampling needs a positive horizon (the MDP's or the argument)")
    T = check_int("horizon", T, low=1)
    rng = np.random.default_rng(check_rng("rng", rng))
    pi = _policy_matrix(mdp, policy)
    S, A = mdp.n_states, mdp.n_actions
    P = mdp.P
    states = np.full((n, T + 1), -1, dtype=np.int64)
    actions = np.full((n, T), -1, dtype=np.int64)
    lengths = np.zeros(n, dtype=np.int64)
    s = rng.choice(S, size=n, p=mdp.initial)
    states[:, 0] = s
    alive = np.ones(n, dtype=bool)
    for t in range(T):
        p = pi[t] if pi.ndim == 3 else pi
        idx = np.flatnonzero(alive)
        if idx.size == 0:
            break
        cum = np.cumsum(p[s[idx]], axis=1)
        a = np.minimum((rng.random(idx.size)[:, None] > cum).sum(axis=1), A - 1)
        rows = s[idx] * A + a
        u = rng.random(idx.size)
        nxt = np.empty(idx.size, dtype=np.int64)
        for j, row in enumerate(rows):
            lo, hi = P.indptr[row], P.indptr[row + 1]
            c = np.cumsum(P.data[lo:hi])
            nxt[j] = P.indices[lo + min(np.searchsorted(c, u[j] * c[-1], side="right"), hi - lo - 1)]
        actions[idx, t] = a
        states[idx, t + 1] = nxt
        lengths[idx] += 1
        s[idx] = nxt
        alive[idx] = ~mdp.terminal[nxt]
    return states, actions, lengths
