"""Maximum-Entropy inverse reinforcement learning on tabular MDPs (paper Section V-B).

MaxEnt IRL models a demonstrator whose trajectories are exponentially more likely
the more reward they collect, with a reward linear in features,
``r(s, a) = f(s, a)^T theta``, and fits ``theta`` by maximum likelihood. Two passes
over the MDP give the likelihood and its gradient: a *backward* pass computes soft
values (log partition functions), whose softmax is the demonstrator's policy, and a
*forward* pass rolls that policy through the dynamics to get the expected
state(-action) visitation, whose feature counts are subtracted from the empirical
ones.

Formulations (``variant``)
--------------------------
With deterministic dynamics all three coincide; with stochastic dynamics they do not
(see REPRODUCTION.md, section 6, and the chapter "Maximum Entropy IRL").

``"causal"`` -- maximum *causal* entropy (Ziebart 2010), the principled model for
    stochastic dynamics and the default. Backward:
    ``Q_t(s,a) = r(s,a) + gamma E[V_{t+1}(s') | s,a]``, ``V_t(s) = logsumexp_a Q_t(s,a)``;
    the policy is ``pi_t(a|s) = exp(Q_t - V_t)`` and the forward pass rolls it through
    the true dynamics. Finite horizon (any discount) or infinite-horizon discounted.
``"trajectory"`` -- the distribution over whole trajectories of Ziebart et al. (2008),
    ``P(d | s_0) ~ prod_t P(s_{t+1}|s_t,a_t) exp(sum_t r(s_t,a_t))``, computed
    exactly. Backward: ``Q_t = r + log E[exp V_{t+1}(s')]``; the exact marginal of this
    distribution rolls the policy through *tilted* transitions
    ``P(s'|s,a) exp(V_{t+1}(s')) / E[exp V_{t+1}]``. Finite horizon, discount 1.
``"2008"`` -- Algorithm 1 of Ziebart et al. (2008) as published (and as the package
    ``irl-maxent`` implements it): the backward pass of ``"trajectory"`` and the forward
    pass of ``"causal"`` (untilted dynamics). Under stochastic dynamics this is the
    marginal of neither model, so it has no likelihood to fit: it is offered for
    :func:`expected_state_visitation` only.

Objectives (``objective``, for fitting)
---------------------------------------
``"likelihood"`` -- the mean log-likelihood of the demonstrations. For ``"causal"`` it
    is ``sum_t log pi_t(a_t | s_t)`` (the dynamics' own probabilities do not depend on
    theta); its exact gradient is "empirical minus expected feature counts" where the
    forward pass starts from the demonstrated start states and is re-anchored at every
    step to the demonstrated states (sources ``m_t - gamma P^T emp_{t-1}``, see
    :func:`log_likelihood`). For ``"trajectory"`` it is ``log P(d | s_0)`` up to the
    dynamics' log-probabilities, with gradient empirical minus (tilted) expected counts.
``"feature_matching"`` (``"causal"`` only) -- Ziebart's (2010) dual of maximum causal
    entropy, ``sum_t gamma^t r(s_t,a_t) - V_0(s_0)`` (plus ``gamma^L V_L(s_L)`` for a
    demonstration cut short at step L). With discount 1 it is the causal log-likelihood
    with each realised ``V_{t+1}(s_{t+1})`` replaced by its expectation given
    ``(s_t, a_t)``, so it equals the likelihood when the dynamics are deterministic. It is
    concave and its gradient is exactly the classical empirical minus expected
    (discounted) feature counts from the demonstrated start states.

Episode ends (``ends``)
-----------------------
``"zero"`` -- entering a terminal state ends the episode with soft value 0; the
    reward of terminal states is never used. Then a constant added to the reward of
    every other state changes which ending is attractive: mostly negative rewards make
    an early end (a crash) optimal, mostly positive ones make avoiding it (hovering)
    optimal, although MaxEnt cannot tell them apart when every demonstration has the
    same length (REPRODUCTION.md, section 7).
``"absorbing"`` -- a terminal state is an absorbing outcome that keeps paying its own
    reward ``r(s)`` (the mean over actions for state-action rewards) at every later step,
    so entering it is worth ``u(s) = r(s) / (1 - gamma)``; the fit learns ``r(s)`` of
    the success and failure states like any other state's. Adding a constant ``c`` to
    every state's reward then adds ``c / (1 - gamma)`` to the value of every
    trajectory (of an infinite horizon) and leaves every policy, soft or optimal,
    unchanged. It needs a discount < 1. Every pass uses the *folded* reward
    ``r(s, a) + gamma sum_{s' terminal} P(s'|s, a) u(s')`` (:func:`fold_absorbing`),
    which is also what a learner or a planner must be paid (terminal value 0) to treat
    the ends as the model does. With a finite horizon the states still alive at the
    horizon stop paying while an absorbing state's value counts an unbounded future, so
    the shift is an exact symmetry of the infinite-horizon model only.
    ``failure_states`` (with ``"absorbing"``): terminal states whose reward is not
    learned but pinned, at every evaluation, to the lowest reward of any non-terminal
    state (a failure is worth staying for ever in the worst state). The pin moves with
    the reward, so the shift stays a symmetry; its gradient goes to the worst state (a
    subgradient where states tie for the worst).

Conventions
-----------
Reward is collected at every decision ``t < T`` from a non-terminal state; entering a
terminal state ends the episode with soft value 0 (plus ``u(s)`` under
``ends="absorbing"``). Demonstrations are ``states``
(N, T+1) and ``actions`` (N, T) integer arrays padded with -1 (as returned by
:func:`hirl.mdp.sample_trajectories`), checked on the MDP as one
:class:`hirl.demonstrations.Demonstrations`; a demonstration that ends before the horizon
in a non-terminal state is a *prefix* and is scored as such. Transitions stay sparse
(CSR of shape (S*A, S)); every pass costs O(T * nnz(P)), so 10^5 states are feasible. A
fit's finite-horizon backward pass visits, at each step, only the states that its forward
pass from the demonstrations can reach by then (the same value and gradient, bit for bit).
The finite-horizon passes keep the soft values (T+1, S) in memory (8 (T+1) S bytes).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numba as nb
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import minimize
from sklearn.base import BaseEstimator
from threadpoolctl import threadpool_limits

from .demonstrations import Demonstrations
from .mdp import TabularMDP, as_state_action_reward, check_transitions
from .validation import check_array, check_int, check_real

__all__ = [
    "VARIANTS",
    "ENDS",
    "fold_absorbing",
    "planned_outcomes",
    "logsumexp_rows",
    "SoftValues",
    "soft_values",
    "soft_policy",
    "expected_state_visitation",
    "log_likelihood",
    "MaxEntIRL",
    "maxent_irl",
    "one_hot_states",
    "cell_features",
    "plain_features",
    "progress_features",
    "local_features",
    "per_progress",
]

VARIANTS = ("causal", "trajectory", "2008")
OBJECTIVES = ("likelihood", "feature_matching")
ENDS = ("zero", "absorbing")


# --- numerics -------------------------------------------------------------------


def logsumexp_rows(Q: np.ndarray) -> np.ndarray:
    """``log sum_a exp Q[s, a]`` per row, shifted by the row maximum (stable).

    The same numbers as ``scipy.special.logsumexp(Q, axis=1)`` (the tests check it)
    without its per-call overhead, which dominates the backward pass of small MDPs
    over long horizons; with few actions the reductions run column by column, which
    numpy does much faster than a reduction over a short inner axis.
    """
    S, A = Q.shape
    with np.errstate(divide="ignore"):  # log(0) = -inf for rows of -inf is the answer
        if A > 16:
            m = Q.max(axis=1)
            m = np.where(np.isfinite(m), m, 0.0)
            return np.log(np.exp(Q - m[:, None]).sum(axis=1)) + m
        m = Q[:, 0].copy()
        for a in range(1, A):
            np.maximum(m, Q[:, a], out=m)
        m[~np.isfinite(m)] = 0.0
        acc = np.exp(Q[:, 0] - m)
        for a in range(1, A):
            acc += np.exp(Q[:, a] - m)
        return np.log(acc, out=acc) + m


# --- compiled finite-horizon passes -------------------------------------------
# One sweep over the CSR transitions per step, with no per-step Python overhead:
# small MDPs over long horizons are dominated by it otherwise. mode 0 is "causal"
# (Q = r + g E[V']), modes 1 ("trajectory") and 2 ("2008") use Q = r + log E[exp V'];
# the forward pass tilts the transitions by exp(V') / E[exp V'] in mode 1 only.


@nb.njit(cache=True, inline="always")
def _q_row(indptr, indices, data, Vm, r, g, mode, s, q):
    A = q.shape[0]
    for a in range(A):
        row = s * A + a
        lo, hi = indptr[row], indptr[row + 1]
        if mode == 0:
            acc = 0.0
            for k in range(lo, hi):
                acc += data[k] * Vm[indices[k]]
            q[a] = r[s, a] + g * acc
        else:
            mx = -np.inf
            for k in range(lo, hi):
                v = Vm[indices[k]]
                if v > mx:
                    mx = v
            acc = 0.0
            for k in range(lo, hi):
                acc += data[k] * np.exp(Vm[indices[k]] - mx)
            q[a] = r[s, a] + mx + np.log(acc)


@nb.njit(cache=True, inline="always")
def _lse(q):
    m = q[0]
    for a in range(1, q.shape[0]):
        if q[a] > m:
            m = q[a]
    if not np.isfinite(m):
        return m
    acc = 0.0
    for a in range(q.shape[0]):
        acc += np.exp(q[a] - m)
    return m + np.log(acc)


@nb.njit(cache=True)
def _backward_kernel(indptr, indices, data, alive, r, g, T, mode, V, order, count):
    """Fill V[0..T-1] (V[T] given) on the states ``order[:count[t]]`` of each step t.
    Returns t_s: V_t is the same array for all t <= t_s (-1 if the recursion never
    reaches an exact fixed point).

    ``order``/``count`` are nested state sets N_0 <= N_1 <= ... <= N_T whose successors
    stay inside the next one (:func:`_needed_states`; every state at every step for the
    full pass): V_t(s) for s in N_t reads V_{t+1} on N_{t+1} only, so the entries it
    computes are the full pass's bit for bit, and the others are never read by a pass
    that only looks at N_t (they stay as they were).

    Once V_t equals V_{t+1} bit for bit, every earlier step repeats the same arithmetic on
    the same numbers: the remaining steps are copies, exactly. With a terminal state and
    a long horizon this happens after a few dozen steps (the values converge
    geometrically), which saves most of the work without any approximation. With
    restricted sets the shortcut needs N_t = N_{t+1} as well, so that the equal entries
    are all that the successors of N_t read (and the earlier, smaller sets read no
    other).
    """
    S, A = r.shape
    Vm = np.empty(S)
    q = np.empty(A)
    first = np.full(S, T + 1, dtype=np.int64)  # the step each state enters the sets
    for t in range(T, -1, -1):
        for i in range(count[t]):
            first[order[i]] = t
    for t in range(T - 1, -1, -1):
        # every state, in order: N_t's successors lie in N_{t+1}, but a full sweep reads
        # memory in sequence and costs little beside the states' Q below
        for s in range(S):
            Vm[s] = V[t + 1, s] if alive[s] else 0.0
        same = count[t] == count[t + 1]
        for s in range(S):  # N_t in state order (not the sets' order): memory read in sequence
            if first[s] > t:
                continue
            _q_row(indptr, indices, data, Vm, r, g, mode, s, q)
            v = _lse(q)
            V[t, s] = v
            if v != V[t + 1, s]:
                same = False
        if same:
            for u in range(t):
                for s in range(S):
                    V[u, s] = V[t, s]
            return t
    return -1


@nb.njit(cache=True, inline="always")
def _enter(j, seen, order, n):
    """Append state j to the first n entries of ``order`` unless it is there; the new n."""
    if not seen[j]:
        seen[j] = True
        order[n] = j
        n += 1
    return n


@nb.njit(cache=True)
def _needed_kernel(indptr, indices, alive, A, T, src_indptr, src_indices):
    """Nested sets N_t (t = 0..T) of the states a forward pass from the sources can reach:
    N_0 the sources entering at step 0, N_{t+1} = N_t, its live states' successors and the
    sources entering at t + 1. Returns ``(order, count)``: N_t is ``order[:count[t]]``."""
    S = alive.shape[0]
    seen = np.zeros(S, dtype=np.bool_)
    order = np.empty(S, dtype=np.int64)
    count = np.empty(T + 1, dtype=np.int64)
    n = 0
    done = 0  # order[done:n] are the states whose successors are still to be added
    for t in range(T + 1):
        if t > 0:
            stop = n
            for i in range(done, stop):
                s = order[i]
                if not alive[s]:
                    continue
                for k in range(indptr[s * A], indptr[s * A + A]):  # the rows of s's actions, in a run
                    n = _enter(indices[k], seen, order, n)
            done = stop
        for k in range(src_indptr[t], src_indptr[t + 1]):
            n = _enter(src_indices[k], seen, order, n)
        count[t] = n
    return order, count


@nb.njit(cache=True)
def _demo_log_policy(indptr, indices, data, alive, r, g, mode, V, dt, ds, da, w):
    """sum_i w_i log pi_{t_i}(a_i | s_i) over demonstrated decisions."""
    S, A = r.shape
    q = np.empty(A)
    Vm = np.empty(S)
    total = 0.0
    last_t = -1
    for i in range(dt.shape[0]):  # decisions sorted by step
        t = dt[i]
        if t != last_t:
            for s in range(S):
                Vm[s] = V[t + 1, s] if alive[s] else 0.0
            last_t = t
        _q_row(indptr, indices, data, Vm, r, g, mode, ds[i], q)
        total += w[i] * (q[da[i]] - V[t, ds[i]])
    return total


@nb.njit(cache=True)
def _forward_kernel(indptr, indices, data, alive, r, g, c, T, mode, V, t_s,
                    src_indptr, src_indices, src_data, per_step, D_t):
    S, A = r.shape
    nnz = data.shape[0]
    rho = np.zeros((S, A))
    D_tot = np.zeros(S)
    D = np.zeros(S)
    inflow = np.zeros(S)
    Vm = np.empty(S)
    q = np.empty(A)
    # For t <= t_s the policy (and the tilt) are the same at every step: computed once.
    pi_s = np.empty((S, A))
    tilt_s = np.empty(nnz if mode == 1 else 0)
    have_s = False
    for t in range(T + 1):
        for s in range(S):
            D[s] = inflow[s]
        for k in range(src_indptr[t], src_indptr[t + 1]):
            D[src_indices[k]] += src_data[k]
        for s in range(S):
            D_tot[s] += D[s]
        if per_step:
            for s in range(S):
                D_t[t, s] = D[s]
        if t == T:
            break
        for s in range(S):
            inflow[s] = 0.0
        stationary = t <= t_s
        if stationary and not have_s:
            for s in range(S):
                Vm[s] = V[t + 1, s] if alive[s] else 0.0
            for s in range(S):
                _q_row(indptr, indices, data, Vm, r, g, mode, s, q)
                for a in range(A):
                    pi_s[s, a] = np.exp(q[a] - V[t, s])
                    if mode == 1:
                        row = s * A + a
                        log_e = q[a] - r[s, a]
                        for k in range(indptr[row], indptr[row + 1]):
                            tilt_s[k] = data[k] * np.exp(Vm[indices[k]] - log_e)
            have_s = True
        if not stationary:
            for s in range(S):
                Vm[s] = V[t + 1, s] if alive[s] else 0.0
        for s in range(S):
            if not alive[s] or D[s] == 0.0:
                continue
            if not stationary:
                _q_row(indptr, indices, data, Vm, r, g, mode, s, q)
            vs = V[t, s]
            for a in range(A):
                p = pi_s[s, a] if stationary else np.exp(q[a] - vs)
                x = D[s] * p
                rho[s, a] += x
                row = s * A + a
                if mode == 1:
                    if stationary:
                        for k in range(indptr[row], indptr[row + 1]):
                            inflow[indices[k]] += c * x * tilt_s[k]
                    else:
                        log_e = q[a] - r[s, a]  # log E[exp V(s')]
                        for k in range(indptr[row], indptr[row + 1]):
                            j = indices[k]
                            inflow[j] += c * x * data[k] * np.exp(Vm[j] - log_e)
                else:
                    for k in range(indptr[row], indptr[row + 1]):
                        inflow[indices[k]] += c * x * data[k]
    return rho, D_tot


# --- the MDP, checked once ------------------------------------------------------


def _check_ends(ends, discount: float):
    if ends not in ENDS:
        raise ValueError(f"ends must be one of {ENDS}, got {ends!r}")
    if ends == "absorbing" and not discount < 1.0:
        raise ValueError(
            "ends='absorbing' pays an absorbing state's reward at every later step, which "
            f"needs a discount < 1 (got {discount})"
        )


def _failure_mask(failure_states, terminal: np.ndarray, ends: str) -> np.ndarray:
    """(S,) bool mask of the pinned failure states (all False for None), validated."""
    S = terminal.size
    mask = np.zeros(S, dtype=bool)
    if failure_states is None:
        return mask
    if ends != "absorbing":
        raise ValueError("failure_states pins the reward an absorbing failure keeps paying: it needs "
                         f"ends='absorbing' (got ends={ends!r})")
    idx = np.asarray(failure_states)
    if idx.size == 0:
        raise ValueError("failure_states is empty: pass None to learn every terminal state's reward")
    if idx.dtype == bool:
        if idx.shape != (S,):
            raise ValueError(f"a failure_states mask must have shape ({S},), got {idx.shape}")
        mask = idx.copy()
    else:
        if idx.ndim != 1 or idx.dtype.kind not in "iu":
            raise ValueError(f"failure_states must be state indices (1-d integers) or an ({S},) mask")
        if idx.size and (idx.min() < 0 or idx.max() >= S):
            raise ValueError(f"failure_states must lie in [0, {S}), got {idx.tolist()}")
        mask[idx.astype(np.int64)] = True
    if not mask.any():
        raise ValueError("failure_states is empty: pass None to learn every terminal state's reward")
    if np.any(mask & ~terminal):
        raise ValueError(f"failure_states must be terminal states; {np.flatnonzero(mask & ~terminal).tolist()} "
                         "are not")
    if terminal.all():
        raise ValueError("no non-terminal state is left to take the failure's reward from")
    return mask


class _Problem:
    """The parts of (mdp, variant, ends) that do not change with the reward."""

    def __init__(self, mdp: TabularMDP, variant: str, ends: str = "zero", failure_states=None):
        if not isinstance(mdp, TabularMDP):
            raise TypeError(f"mdp must be a hirl.mdp.TabularMDP, got {type(mdp).__name__}")
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        S, A = mdp.n_states, mdp.n_actions
        P = sp.csr_array(mdp.P, dtype=np.float64, copy=True)
        if P.shape != (S * A, S):
            raise ValueError(f"transitions have shape {P.shape}, expected (S*A, S) = ({S * A}, {S})")
        P.eliminate_zeros()
        # A TabularMDP built by hand (not by create) may hold anything: check the basics.
        check_transitions(P, A)
        T = mdp.horizon
        if T is not None and (isinstance(T, bool) or int(T) != T or T < 1):
            raise ValueError(f"horizon must be a positive integer (or None), got {T!r}")
        g = float(mdp.discount)
        if not (0.0 < g <= 1.0):
            raise ValueError(f"discount must lie in (0, 1], got {g}")
        if T is None and g >= 1.0:
            raise ValueError("an infinite horizon needs a discount < 1")
        if variant in ("trajectory", "2008") and (T is None or g != 1.0):
            raise ValueError(
                f"variant {variant!r} is a distribution over finite trajectories: it needs a "
                f"finite horizon and discount 1 (got horizon={T}, discount={g}); "
                "use variant='causal' for discounted problems"
            )
        _check_ends(ends, g)
        P.sort_indices()
        self.mdp, self.variant, self.ends = mdp, variant, ends
        self.S, self.A, self.T, self.g = S, A, (None if T is None else int(T)), g
        self.P = P
        self.alive = ~np.asarray(mdp.terminal, dtype=bool)
        self.pinned = _failure_mask(failure_states, ~self.alive, ends)
        self.cols = P.indices.astype(np.int64)
        self.row_of_nnz = np.repeat(np.arange(S * A), np.diff(P.indptr))
        self.starts = P.indptr[:-1].astype(np.int64)
        self._V_warm = None  # warm start of discounted soft value iteration
        # what the compiled finite-horizon passes take
        self.mode = {"causal": 0, "trajectory": 1, "2008": 2}[variant]
        self.kernel_args = (P.indptr.astype(np.int64), self.cols, P.data, self.alive)

    def worst_state(self, r: np.ndarray) -> int:
        """The non-terminal state of the lowest reward (mean over actions; ties to the
        lowest index): the one whose reward a pinned failure pays."""
        m = r.mean(axis=1)
        live = np.flatnonzero(self.alive)
        return int(live[np.argmin(m[live])])

    def pinned_reward(self, r: np.ndarray) -> np.ndarray:
        """``r`` with every pinned failure state's rows set to the worst non-terminal state's
        reward (mean over actions): the per-step reward the model pays there."""
        if not self.pinned.any():
            return r
        out = r.copy()
        out[self.pinned] = r[self.worst_state(r)].mean()
        return out

    def fold(self, r: np.ndarray) -> np.ndarray:
        """The reward every pass uses: with absorbing ends, the entry value of each
        terminal state ``u = mean_a r / (1 - gamma)`` is paid, discounted, on the
        decision that may enter it (module docstring); a pinned failure state's ``r``
        is the worst non-terminal state's (:meth:`pinned_reward`)."""
        if self.ends == "zero":
            return r
        term = ~self.alive
        u = np.zeros(self.S)
        u[term] = self.pinned_reward(r)[term].mean(axis=1) / (1.0 - self.g)
        return r + self.g * (self.P @ u).reshape(self.S, self.A)

    def unfold_grad(self, g_eff: np.ndarray, r: np.ndarray | None = None) -> np.ndarray:
        """Gradient w.r.t. r from the gradient w.r.t. the folded reward (chain rule).

        With pinned failure states it needs the (unfolded) reward ``r``: their entry value
        is the worst state's reward, so its gradient goes to that state (a subgradient
        where several states tie for the worst), and none to their own rows.
        """
        if self.ends == "zero":
            return g_eff
        term = ~self.alive
        learned = term & ~self.pinned
        g_r = g_eff.copy()
        entry = np.asarray(self.P.T @ g_eff.ravel()).ravel()  # d/du(s'): sum P(s'|s,a) g_eff
        coef = self.g / ((1.0 - self.g) * self.A)
        g_r[learned] += coef * entry[learned][:, None]
        if self.pinned.any():
            if r is None:
                raise ValueError("the gradient with pinned failure states needs the reward")
            g_r[self.pinned] = 0.0  # their own reward is never used: the worst state's is
            g_r[self.worst_state(r)] += coef * float(entry[self.pinned].sum())
        return g_r

    # one soft Bellman backup: Q from the next step's values
    def q_from(self, r: np.ndarray, V_next: np.ndarray):
        Vm = np.where(self.alive, V_next, 0.0)
        if self.variant == "causal":
            return r + self.g * (self.P @ Vm).reshape(self.S, self.A), None
        logE = self.log_expect_exp(Vm)
        return r + logE.reshape(self.S, self.A), logE

    def log_expect_exp(self, Vm: np.ndarray) -> np.ndarray:
        """log sum_s' P(s'|s,a) exp V(s') for every row, shifted per row for stability."""
        Vi = Vm[self.cols]
        m = np.maximum.reduceat(Vi, self.starts)
        s = np.add.reduceat(self.P.data * np.exp(Vi - m[self.row_of_nnz]), self.starts)
        return m + np.log(s)


@dataclass
class SoftValues:
    """Result of the soft backward pass.

    Attributes
    ----------
    V : (T+1, S) soft values for a finite horizon (``V[T] = 0``), or (S,) when
        discounted. Entries of terminal states are never used (their value is 0).
    variant : the formulation (see the module docstring).
    """

    V: np.ndarray
    variant: str
    reward: np.ndarray
    problem: _Problem = field(repr=False)
    Q: np.ndarray | None = field(default=None, repr=False)  # (S, A), discounted only
    n_iter: int = 0
    stationary_until: int = -1  # V_t is identical for all t <= this step (finite horizon)

    def q(self, t: int | None = None) -> np.ndarray:
        """Q_t (S, A) (t ignored when discounted), recomputed from V_{t+1}."""
        if self.problem.T is None:
            return self.Q
        return self.problem.q_from(self.reward, self.V[t + 1])[0]

    def log_policy(self, t: int | None = None) -> np.ndarray:
        """log pi_t(a | s), (S, A)."""
        V = self.V if self.problem.T is None else self.V[t]
        return self.q(t) - V[:, None]

    def policy(self) -> np.ndarray:
        """Action probabilities: (T, S, A) for a finite horizon, (S, A) when discounted."""
        if self.problem.T is None:
            return np.exp(self.log_policy())
        return np.stack([np.exp(self.log_policy(t)) for t in range(self.problem.T)])


def _soft_policy_iteration(prob: _Problem, r: np.ndarray, tol: float, max_iter: int):
    """Discounted soft values ``V = logsumexp_a (r + gamma P V)`` to ``tol``.

    Soft policy iteration (Newton's method on the soft Bellman equation): evaluate the
    current softmax policy exactly, ``V = sum_a pi (r - log pi + gamma P V)``, by one
    sparse solve, then take the softmax of the new Q. It converges in a handful of
    solves where soft value iteration needs ~log(tol)/log(gamma) sweeps. Starts from the
    previous solution of the same problem (warm start across optimizer steps).
    """
    S, A, g = prob.S, prob.A, prob.g
    V = prob._V_warm.copy() if prob._V_warm is not None else np.zeros(S)
    live = prob.alive.astype(np.float64)
    rows = np.repeat(np.arange(S), A)
    for it in range(1, max_iter + 1):
        Q, _ = prob.q_from(r, V)
        V_lse = logsumexp_rows(Q)
        if np.max(np.abs(V_lse - V)) <= tol * max(1.0, np.max(np.abs(V_lse))):
            return V_lse, it
        logpi = Q - V_lse[:, None]
        pi = np.exp(logpi)
        W = sp.csr_array((pi.ravel(), (rows, np.arange(S * A))), shape=(S, S * A))
        P_pi = (W @ prob.P) @ sp.diags_array(live)
        b = np.sum(pi * (r - logpi), axis=1)
        V_new = spla.spsolve(sp.csc_array(sp.eye_array(S) - g * P_pi), b)
        if not np.all(np.isfinite(V_new)):  # numerical trouble: fall back to a plain sweep
            V_new = V_lse
        V = V_new
    raise RuntimeError(f"soft policy iteration did not converge in {max_iter} iterations")


def _needed_states(prob: _Problem, src) -> tuple[np.ndarray, np.ndarray]:
    """The states a fit's passes need, per step (finite horizon): ``(order, count)`` with
    N_t = ``order[:count[t]]`` the states a forward pass from the sources ``src`` (sparse
    (T+1, S)) can reach by step t (:func:`_needed_kernel`). Computed once per fit: it
    depends only on where the transitions go and where the sources enter.

    The forward pass never has mass outside N_t, and the likelihood and its sources read
    V_t inside N_t only, so a backward pass on these sets gives the full pass's value and
    gradient bit for bit. On parking's models the forward pass reaches about half the
    state-steps (most of the augmented states' progress copies are unreachable early)."""
    src = sp.csr_array(src)
    return _needed_kernel(prob.kernel_args[0], prob.cols, prob.alive, prob.A, prob.T,
                          src.indptr.astype(np.int64), src.indices.astype(np.int64))


def _all_states(prob: _Problem) -> tuple[np.ndarray, np.ndarray]:
    """``(order, count)`` of the full pass: every state at every step."""
    return np.arange(prob.S, dtype=np.int64), np.full(prob.T + 1, prob.S, dtype=np.int64)


def _backward(prob: _Problem, r: np.ndarray, tol: float = 1e-12, max_iter: int = 1000,
              demo_at=None, needed=None) -> tuple[SoftValues, float]:
    """Soft backward pass. With ``demo_at`` (per-step decisions of demonstrations and
    their weights) also returns sum_t w (Q_t(s_t,a_t) - V_t(s_t)), the causal
    log-likelihood. ``needed`` (finite horizon): the :func:`_needed_states` of the
    sources; V is then computed on those states only (the others stay 0), for callers
    that only read it there (:func:`_objective`)."""
    S, A, T = prob.S, prob.A, prob.T
    ll = 0.0
    if T is None:
        V, it = _soft_policy_iteration(prob, r, tol, max_iter)
        Q, _ = prob.q_from(r, V)
        V = logsumexp_rows(Q)
        prob._V_warm = V.copy()
        if demo_at is not None:
            _, s, a, w = demo_at
            ll = float(np.sum(w * (Q[s, a] - V[s])))
        return SoftValues(V, prob.variant, r, prob, Q=Q, n_iter=it), ll
    V = np.zeros((T + 1, S))
    order, count = _all_states(prob) if needed is None else needed
    t_s = _backward_kernel(*prob.kernel_args, r, prob.g, T, prob.mode, V, order, count)
    if demo_at is not None:
        dt, ds, da, w = demo_at
        ll = _demo_log_policy(*prob.kernel_args, r, prob.g, prob.mode, V, dt, ds, da, w)
    return SoftValues(V, prob.variant, r, prob, n_iter=T, stationary_until=int(t_s)), ll


def _forward(sv: SoftValues, sources, discounted: bool = True, per_step: bool = False):
    """Roll the soft policy forward from signed ``sources``.

    ``sources`` is (S,) (mass entering at t = 0) or a sparse (T+1, S) matrix whose row
    ``t`` enters at step t (for a discounted infinite horizon, any (S,) total).
    Returns ``(rho, D, D_t)``: decision visitation (S, A) summed over t < T, state
    visitation (S,) summed over t <= T (terminal states counted once, on entry) and,
    if ``per_step``, the per-step state visitation (T+1, S).
    Flow between steps is multiplied by the discount when ``discounted``.
    """
    prob = sv.problem
    S, A, T = prob.S, prob.A, prob.T
    c = prob.g if discounted else 1.0
    alive = prob.alive
    if T is None:
        src = np.asarray(sources.sum(axis=0)).ravel() if sp.issparse(sources) else np.asarray(sources)
        pi = np.exp(sv.log_policy())
        W = sp.csr_array((pi.ravel(), (np.repeat(np.arange(S), A), np.arange(S * A))), shape=(S, S * A))
        P_pi_T = sp.csr_array((W @ prob.P).T)
        # y = alive * D solves (I - c diag(alive) P_pi^T) y = alive * src
        M = sp.eye_array(S, format="csr") - c * (sp.diags_array(alive.astype(np.float64)) @ P_pi_T)
        with warnings.catch_warnings():
            warnings.simplefilter("error", spla.MatrixRankWarning)
            try:
                y = spla.spsolve(sp.csc_array(M), alive * src)
            except (spla.MatrixRankWarning, RuntimeError) as exc:
                raise ValueError(
                    "the undiscounted visitation diverges: the soft policy does not reach a "
                    "terminal state with probability 1"
                ) from exc
        if not np.all(np.isfinite(y)):
            raise ValueError("the undiscounted visitation diverges (the chain is not absorbing)")
        rho = y[:, None] * pi
        D = src + c * (P_pi_T @ y)
        return rho, D, None
    if sp.issparse(sources):
        src = sp.csr_array(sources)
    else:
        x = np.asarray(sources, dtype=np.float64)
        nz = np.flatnonzero(x)
        src = sp.csr_array((x[nz], (np.zeros(nz.size, dtype=np.int64), nz)), shape=(T + 1, S))
    if src.shape != (T + 1, S):
        raise ValueError(f"sources must have shape ({T + 1}, {S})")
    D_t = np.zeros((T + 1, S) if per_step else (1, S))
    rho, D = _forward_kernel(*prob.kernel_args, sv.reward, prob.g, c, T, prob.mode, sv.V,
                             sv.stationary_until,
                             src.indptr.astype(np.int64), src.indices.astype(np.int64),
                             src.data.astype(np.float64), per_step, D_t)
    return rho, D, (D_t if per_step else None)


# --- public passes --------------------------------------------------------------


def soft_values(mdp: TabularMDP, reward, variant: str = "causal", tol: float = 1e-12,
                max_iter: int = 1000, ends: str = "zero", failure_states=None) -> SoftValues:
    """The soft backward pass for ``reward`` (S,) or (S, A): soft values and policy.

    ``tol`` and ``max_iter`` apply to the discounted (infinite-horizon) case, solved by
    soft policy iteration to a relative change of ``tol``. ``ends``: "zero" or
    "absorbing" (module docstring), ``failure_states`` as :class:`MaxEntIRL`'s; the
    result's ``reward`` is the folded one.
    """
    check_real("tol", tol, low=0.0, low_open=True)
    check_int("max_iter", max_iter, low=1)
    prob = _Problem(mdp, variant, ends, failure_states)
    r = as_state_action_reward(mdp, reward)
    return _backward(prob, prob.fold(r), tol, max_iter)[0]


def soft_policy(mdp: TabularMDP, reward, variant: str = "causal", **kw) -> np.ndarray:
    """MaxEnt policy: (T, S, A) probabilities for a finite horizon, (S, A) when discounted."""
    return soft_values(mdp, reward, variant, **kw).policy()


def expected_state_visitation(mdp: TabularMDP, reward, *, variant: str = "causal", initial=None,
                              state_action: bool = False, per_step: bool = False,
                              discounted: bool = True, tol: float = 1e-12,
                              ends: str = "zero") -> np.ndarray:
    """Expected visitation of the MaxEnt policy of ``reward`` (backward then forward pass).

    Parameters
    ----------
    reward : (S,) or (S, A).
    variant : "causal", "trajectory" or "2008" (module docstring).
    initial : (S,) start distribution (default: the MDP's).
    state_action : return the expected decision counts (S, A),
        ``sum_{t<T} gamma^t P(s_t = s, a_t = a)``, instead of state visitation.
    per_step : return the per-step state distribution (T+1, S) (finite horizon only).
    discounted : weight step t by ``gamma^t`` (the default, which makes feature counts
        the gradient of the discounted objective); False counts every visit once (for an
        infinite horizon this needs the policy to reach a terminal state).

    Returns the state visitation ``sum_{t=0}^{T} gamma^t P(s_t = s)`` (S,), where a
    terminal state is counted once, at the step it is entered (the convention of
    Ziebart et al.'s forward pass and of ``irl-maxent``). ``ends``: "zero" or
    "absorbing" (module docstring).
    """
    prob = _Problem(mdp, variant, ends)
    r = prob.fold(as_state_action_reward(mdp, reward))
    p0 = mdp.initial if initial is None else np.asarray(initial, dtype=np.float64)
    if p0.shape != (prob.S,):
        raise ValueError(f"initial has shape {p0.shape}, expected ({prob.S},)")
    if not np.all(np.isfinite(p0)) or p0.min() < 0:
        raise ValueError("initial must be a non-negative finite distribution")
    if per_step and prob.T is None:
        raise ValueError("per_step needs a finite horizon")
    sv, _ = _backward(prob, r, tol)
    rho, D, D_t = _forward(sv, p0, discounted=discounted, per_step=per_step)
    if per_step:
        return D_t
    return rho if state_action else D


def fold_absorbing(mdp: TabularMDP, reward, discount: float | None = None) -> np.ndarray:
    """(S, A) reward that pays a learner what ``ends="absorbing"`` pays the model.

    ``r(s, a) + gamma sum_{s' terminal} P(s'|s, a) r(s') / (1 - gamma)`` with ``r(s')``
    the terminal state's reward (mean over actions): planned or learned on ``mdp`` with
    terminal value 0, as :func:`hirl.mdp.value_iteration` and :func:`hirl.rl.q_learning`
    do, it has the optimal policy of the absorbing model. ``discount`` defaults to the
    MDP's; it must be < 1.
    """
    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a hirl.mdp.TabularMDP, got {type(mdp).__name__}")
    g = float(mdp.discount if discount is None else discount)
    if not 0.0 < g < 1.0:
        raise ValueError(f"fold_absorbing needs a discount in (0, 1), got {g}")
    r = as_state_action_reward(mdp, reward)
    term = np.asarray(mdp.terminal, dtype=bool)
    u = np.zeros(mdp.n_states)
    u[term] = r[term].mean(axis=1) / (1.0 - g)
    return r + g * (mdp.P @ u).reshape(mdp.n_states, mdp.n_actions)


def planned_outcomes(mdp: TabularMDP, reward, success, *, discount: float, horizon: int,
                     ends: str = "zero") -> dict:
    """How the optimal policy of ``reward`` ends its episodes on ``mdp`` itself.

    The policy is that of discounted value iteration (``discount``, no horizon; ties to
    the lowest action) on ``reward`` (under ``ends="absorbing"`` on
    :func:`fold_absorbing` of it); it is run from the MDP's initial distribution for
    ``horizon`` steps. Returns the probabilities ``{"success", "failure", "neither"}``:
    of entering a terminal state listed in ``success`` (indices or an (S,) mask), of
    entering another terminal state, and of still running at the horizon.
    """
    from .mdp import value_iteration

    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a hirl.mdp.TabularMDP, got {type(mdp).__name__}")
    if ends not in ENDS:
        raise ValueError(f"ends must be one of {ENDS}, got {ends!r}")
    if isinstance(horizon, bool) or int(horizon) != horizon or horizon < 1:
        raise ValueError(f"horizon must be a positive integer, got {horizon!r}")
    g = float(discount)
    if not 0.0 < g < 1.0:
        raise ValueError(f"discount must lie in (0, 1), got {discount!r}")
    S, A = mdp.n_states, mdp.n_actions
    term = np.asarray(mdp.terminal, dtype=bool)
    succ = np.zeros(S, dtype=bool)
    idx = np.asarray(success)
    if idx.dtype == bool:
        if idx.shape != (S,):
            raise ValueError(f"a success mask must have shape ({S},), got {idx.shape}")
        succ = idx.copy()
    else:
        if idx.size and (idx.min() < 0 or idx.max() >= S):
            raise ValueError(f"success states must lie in [0, {S})")
        succ[idx.astype(np.int64)] = True
    if np.any(succ & ~term):
        raise ValueError("every success state must be terminal")
    r = as_state_action_reward(mdp, reward)
    if ends == "absorbing":
        r = fold_absorbing(mdp, r, g)
    _, _, pi = value_iteration(mdp.with_horizon(None, g), r)
    P_pi = sp.csr_array(mdp.P)[np.arange(S) * A + pi]  # (S, S) rows of the chosen actions
    D = np.asarray(mdp.initial, dtype=np.float64) * ~term
    p_succ = float(np.sum(mdp.initial[succ]))
    p_fail = float(np.sum(mdp.initial[term & ~succ]))
    for _ in range(int(horizon)):
        nxt = P_pi.T @ D
        p_succ += float(nxt[succ].sum())
        p_fail += float(nxt[term & ~succ].sum())
        D = nxt * ~term
    return {"success": p_succ, "failure": p_fail, "neither": float(D.sum())}


def _sources(prob: _Problem, demos: Demonstrations, objective: str):
    """Forward-pass sources of the gradient (sparse (T+1, S), or (S,) when discounted)."""
    S, A, T, g = prob.S, prob.A, prob.T, prob.g
    n = demos.n
    rows, cols, vals = [], [], []
    if objective == "likelihood" and prob.variant == "causal":
        # d/dtheta sum_t [Q_t(s_t,a_t) - V_t(s_t)]: V_t(s_t) enters with -1 at step t, and
        # Q_t(s_t,a_t) carries gamma E[V_{t+1}] from the model's successors of (s_t,a_t).
        rows.append(demos.t)
        cols.append(demos.s)
        vals.append(np.full(demos.s.shape, 1.0 / n))
        r = demos.s * A + demos.a
        lo, cnt = prob.P.indptr[r], np.diff(prob.P.indptr)[r]
        rep = np.repeat(np.arange(r.size), cnt)
        k = np.repeat(lo - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt) + np.arange(cnt.sum())
        nxt = prob.P.indices[k]
        keep = prob.alive[nxt]
        rows.append(demos.t[rep][keep] + 1)
        cols.append(nxt[keep])
        vals.append(-g * prob.P.data[k][keep] / n)
    else:
        # -V_0(s_0) and, for a demonstration cut short, + gamma^L V_L(s_L).
        rows.append(np.zeros(n, dtype=np.int64))
        cols.append(demos.states[:, 0])
        vals.append(np.full(n, 1.0 / n))
        inc = ~demos.complete
        L = demos.lengths[inc]
        rows.append(L)
        cols.append(demos.last_states[inc])
        vals.append(-(g ** L) / n)
    rows, cols, vals = (np.concatenate(x) for x in (rows, cols, vals))
    if T is None:
        src = np.zeros(S)
        np.add.at(src, cols, vals)
        return src
    return sp.csr_array((vals, (rows, cols)), shape=(T + 1, S))


def _objective(prob: _Problem, r: np.ndarray, demos: Demonstrations, objective: str,
               tol: float = 1e-10, src=None, needed=None):
    """(mean log-likelihood or dual value, its gradient w.r.t. r (S, A)).

    ``src`` (:func:`_sources`) and ``needed`` (:func:`_needed_states` of ``src``) do not
    depend on the reward: a fit computes them once and passes them in."""
    if prob.variant == "2008":
        raise ValueError(
            "variant '2008' (the published forward pass under stochastic dynamics) is the "
            "gradient of no likelihood and cannot be fitted; fit 'trajectory' (identical under "
            "deterministic dynamics) or 'causal'"
        )
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if objective == "feature_matching" and prob.variant != "causal":
        raise ValueError("objective 'feature_matching' is the dual of maximum causal entropy: use variant='causal'")
    causal_ll = objective == "likelihood" and prob.variant == "causal"
    demo_at = demos.decisions() if causal_ll else None
    r_raw, r = r, prob.fold(r)
    if src is None:
        src = _sources(prob, demos, objective)
    if needed is None and prob.T is not None:
        needed = _needed_states(prob, src)
    sv, ll = _backward(prob, r, tol, demo_at=demo_at, needed=needed)
    if causal_ll:
        emp = demos.counts(prob.S, prob.A)
        value = ll
    else:
        emp = demos.counts(prob.S, prob.A, prob.g)
        V0 = sv.V if prob.T is None else sv.V[0]
        value = float(np.sum(emp * r)) - float(np.mean(V0[demos.states[:, 0]]))
        inc = ~demos.complete
        if inc.any():
            L = demos.lengths[inc]
            VL = sv.V[demos.last_states[inc]] if prob.T is None else sv.V[L, demos.last_states[inc]]
            VL = np.where(prob.alive[demos.last_states[inc]], VL, 0.0)
            value += float(np.sum(prob.g ** L * VL)) / demos.n
    rho, _, _ = _forward(sv, src, discounted=True)
    return value, prob.unfold_grad(emp - rho, r_raw)


def log_likelihood(mdp: TabularMDP, reward, states, actions, *, variant: str = "causal",
                   objective: str = "likelihood", ends: str = "zero", failure_states=None,
                   return_grad: bool = False):
    """Mean per-demonstration log-likelihood of demonstrations under the MaxEnt model.

    ``objective="likelihood"``: for ``"causal"`` the exact ``mean_i sum_t log
    pi_t(a_t|s_t)`` of the soft policy; for ``"trajectory"`` ``mean_i log P(d_i | s_0)``
    minus the dynamics' log-probabilities. ``objective="feature_matching"`` gives the
    causal dual instead (module docstring). With ``return_grad`` also returns the
    gradient with respect to the reward, (S, A): empirical minus expected counts.
    ``ends``: "zero" or "absorbing" (module docstring); ``failure_states`` as
    :class:`MaxEntIRL`'s (the gradient of a pinned state's own reward is then 0).
    """
    prob = _Problem(mdp, variant, ends, failure_states)
    r = as_state_action_reward(mdp, reward)
    demos = Demonstrations(states, actions).check_on(mdp)
    value, grad = _objective(prob, r, demos, objective)
    return (value, grad) if return_grad else value


# --- features -------------------------------------------------------------------


class _Features:
    """State (S, d) or state-action (S*A, d) features, dense or sparse, validated."""

    def __init__(self, features, S: int, A: int):
        if sp.issparse(features):
            F = sp.csr_array(features, dtype=np.float64)
            if not np.all(np.isfinite(F.data)):
                raise ValueError("features contain NaN or infinite values")
        else:
            F = np.asarray(features, dtype=np.float64)
            if F.ndim == 3:
                if F.shape[:2] != (S, A):
                    raise ValueError(
                        f"state-action features have shape {F.shape}, expected ({S}, {A}, d)"
                    )
                F = F.reshape(S * A, -1)
            elif F.ndim == 1:
                F = F[:, None]
            if F.ndim != 2:
                raise ValueError(f"features must be (S, d), (S, A, d) or (S*A, d), got shape {F.shape}")
            if not np.all(np.isfinite(F)):
                raise ValueError("features contain NaN or infinite values")
        if F.shape[0] == S:
            self.kind = "state"
        elif F.shape[0] == S * A:
            self.kind = "state-action"
        else:
            raise ValueError(
                f"features have {F.shape[0]} rows, expected {S} (one per state) or {S * A} "
                "(one per state-action pair)"
            )
        if F.shape[1] == 0:
            raise ValueError("features need at least one column")
        self.F, self.S, self.A = F, S, A
        self.d = F.shape[1]

    def reward(self, theta: np.ndarray) -> np.ndarray:
        r = np.asarray(self.F @ theta).ravel()
        return np.repeat(r[:, None], self.A, axis=1) if self.kind == "state" else r.reshape(self.S, self.A)

    def pull_back(self, g_r: np.ndarray) -> np.ndarray:
        """Gradient w.r.t. theta from a gradient w.r.t. r (S, A)."""
        v = g_r.sum(axis=1) if self.kind == "state" else g_r.ravel()
        return np.asarray(self.F.T @ v).ravel()


def one_hot_states(n_states: int) -> sp.csr_array:
    """One indicator feature per state: a sparse identity (S, S)."""
    n_states = check_int("n_states", n_states, low=1)
    return sp.identity(n_states, format="csr", dtype=np.float64)


def cell_features(centres, feature_map=None, *, n_outcomes: int = 2) -> sp.csr_array:
    """Features of a discretized model's states: its cells, then its absorbing outcomes.

    Rows ``0 .. C-1`` are the cells, with the features ``feature_map`` gives their
    centres ``centres`` (C, D); rows ``C .. C + n_outcomes - 1`` are the outcome states
    (for :class:`hirl.discretize.EstimatedModel`: success, then failure), each with an
    indicator column of its own, the last ``n_outcomes`` columns, and no cell feature.
    ``feature_map`` is None (one indicator per cell: the identity, the tabular ablation),
    a callable ``(n, D) -> (n, d)`` array or sparse matrix, or a feature map of
    :mod:`hirl.rbf_q` (anything with ``active(x)`` and ``n_features``, e.g. tile coding,
    whose active features give a sparse row per cell). Returns a sparse
    ``(C + n_outcomes, d + n_outcomes)`` matrix.
    """
    X = np.asarray(centres, dtype=np.float64)
    if X.ndim != 2 or X.shape[0] == 0:
        raise ValueError(f"centres must be a non-empty (C, D) array, got shape {X.shape}")
    if isinstance(n_outcomes, bool) or int(n_outcomes) != n_outcomes or n_outcomes < 0:
        raise ValueError(f"n_outcomes must be a non-negative integer, got {n_outcomes!r}")
    C = X.shape[0]
    if feature_map is None:
        Fc = sp.identity(C, format="csr", dtype=np.float64)
    elif hasattr(feature_map, "active") and hasattr(feature_map, "n_features"):
        rows, cols, vals = [], [], []
        for i in range(C):
            idx, val = feature_map.active(X[i])
            rows.append(np.full(idx.size, i))
            cols.append(idx)
            vals.append(val)
        Fc = sp.csr_array((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(C, int(feature_map.n_features)))
    elif callable(feature_map):
        out = feature_map(X)
        Fc = sp.csr_array(out, dtype=np.float64) if sp.issparse(out) else sp.csr_array(
            np.asarray(out, dtype=np.float64))
        if Fc.ndim != 2 or Fc.shape[0] != C:
            raise ValueError(f"feature_map returned shape {Fc.shape}, expected ({C}, d)")
    else:
        raise TypeError("feature_map must be None, a callable or a feature map with active() and n_features")
    Fc.sum_duplicates()
    if not np.all(np.isfinite(Fc.data)):
        raise ValueError("feature_map returned NaN or infinite values")
    k = int(n_outcomes)
    top = sp.hstack([Fc, sp.csr_array((C, k))], format="csr")
    bottom = sp.hstack([sp.csr_array((k, Fc.shape[1])), sp.identity(k, format="csr")], format="csr")
    return sp.csr_array(sp.vstack([top, bottom], format="csr"))


def _base(aug, base_features):
    if sp.issparse(base_features):
        F = sp.csr_array(base_features, dtype=np.float64)
    else:
        F = np.asarray(base_features, dtype=np.float64)
        if F.ndim == 1:
            F = F[:, None]
    if F.ndim != 2 or F.shape[0] != aug.n_base:
        raise ValueError(
            f"base features have shape {F.shape}, expected ({aug.n_base}, d): one row per base state"
        )
    return F


def plain_features(aug, base_features):
    """Base state features on the augmented states, blind to progress: (S(k+1), d)."""
    return _base(aug, base_features)[aug.base_state]


def progress_features(aug, base_features):
    """The paper's ``[f; v]``: base features and the k progress bits, (S(k+1), d + k).

    With theta = [theta_f; theta_s] the reward is ``f^T theta_f + v^T theta_s``.
    """
    F = plain_features(aug, base_features)
    v = aug.progress_bits().astype(np.float64)
    return sp.hstack([F, sp.csr_array(v)], format="csr") if sp.issparse(F) else np.hstack([F, v])


def local_features(aug, base_features):
    """One copy of the base features per progress value: (S(k+1), d(k+1)).

    The reward of progress ``j`` is ``f^T theta_j``: a separate local reward for each
    segment, the "local reward sequence" ``R^(1..k)_seq`` conditioned on ``v``.
    """
    F = _base(aug, base_features)
    blocks = [F] * (aug.k + 1)  # augmented index j*S + s: block j is progress j
    if sp.issparse(F):
        return sp.csr_array(sp.block_diag(blocks, format="csr"))
    return np.kron(np.eye(aug.k + 1), F)


def per_progress(aug, values) -> np.ndarray:
    """Values of the augmented states, ``(S(k+1),)``, as one row per progress value: ``(k+1, S)``.

    Row ``j`` holds the base states with progress ``j`` (augmented state ``aug.index(s, j)``);
    for a reward fitted on :func:`local_features` it is segment ``j``'s local reward
    ``f^T theta_j``. The layout stays inside the augmented MDP instead of in a slice.
    """
    v = np.asarray(values)
    n = aug.n_base * (aug.k + 1)
    if v.shape != (n,):
        raise ValueError(f"values must have one entry per augmented state, shape ({n},), got {v.shape}")
    return v[aug.index(np.arange(aug.n_base)[None, :], np.arange(aug.k + 1)[:, None])]


# --- the estimator --------------------------------------------------------------


class MaxEntIRL(BaseEstimator):
    """Maximum-Entropy IRL with a linear reward ``r = features @ theta``, fitted by L-BFGS.

    A scikit-learn estimator: the constructor only stores its parameters (so
    ``sklearn.base.clone``, ``get_params`` and ``set_params`` work), :meth:`fit` checks
    them and the data before any work, and what it learns ends in ``_``. A fit is
    deterministic: the same parameters and data give bit-identical attributes.

    Parameters
    ----------
    variant : "causal" (default) or "trajectory" (module docstring).
    objective : "likelihood" (default) or "feature_matching" (causal only).
    l2 : weight of the penalty ``l2 / 2 * ||theta||^2`` added to the mean negative
        log-likelihood per demonstration.
    tol : L-BFGS-B tolerance on the largest gradient component.
    max_iter : L-BFGS-B iterations.
    theta0 : initial parameters (default zeros).
    ends : "zero" (default: entering a terminal state is worth 0) or "absorbing" (a
        terminal state keeps paying its own learned reward; module docstring). Under
        "absorbing" the features' rows of terminal states matter, and ``reward_`` is the
        per-step reward, to be paid to a learner through :func:`fold_absorbing`.
    failure_states : None (default: every terminal state's reward is learned) or the
        terminal states (indices or an (S,) mask) of a failure that the demonstrations
        never choose, whose reward is not learned (needs ``ends="absorbing"``): each pays,
        at every step after entry, the lowest reward (mean over actions) the fit gives any
        non-terminal state. Such a state's reward is identified by the data only through
        the probabilities of entering it that the model gives the demonstrated actions;
        when those are a model's artefacts, a learned failure reward can make failing look
        chosen. The pin moves with the fit, so a constant added to every reward still
        changes no policy (a fixed value would not: the level of the other rewards
        relative to it would be free again). The features' rows of these states are never
        used (their parameters get no gradient), and ``reward_`` holds the pinned value.

    Attributes (after :meth:`fit`)
    ------------------------------
    theta_ : (d,) parameters.
    reward_ : (S,) for state features or (S, A) for state-action features.
    log_likelihood_ : mean log-likelihood (or dual value) per demonstration at theta_.
    empirical_features_, expected_features_ : (d,) feature counts of the demonstrations
        and of the fitted model (their difference is the gradient).
    n_iter_, n_evals_ : optimizer iterations and objective evaluations.
    result_ : the :class:`scipy.optimize.OptimizeResult`.
    """

    def __init__(self, variant: str = "causal", objective: str = "likelihood", l2: float = 0.0,
                 tol: float = 1e-6, max_iter: int = 500, theta0=None, ends: str = "zero",
                 failure_states=None):
        self.variant = variant
        self.objective = objective
        self.l2 = l2
        self.tol = tol
        self.max_iter = max_iter
        self.theta0 = theta0
        self.ends = ends
        self.failure_states = failure_states

    def _check_params(self) -> float:
        """The parameters that need no data, checked before any work; returns l2 as a float."""
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {self.variant!r}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.ends not in ENDS:
            raise ValueError(f"ends must be one of {ENDS}, got {self.ends!r}")
        l2 = check_real("l2", self.l2, low=0.0)
        check_real("tol", self.tol, low=0.0, low_open=True)
        check_int("max_iter", self.max_iter, low=1)
        return l2

    def fit(self, mdp: TabularMDP, features, states, actions) -> "MaxEntIRL":
        """Fit theta to demonstrations ``states`` (N, T+1), ``actions`` (N, T) (-1 padded)."""
        l2 = self._check_params()
        prob = _Problem(mdp, self.variant, self.ends, self.failure_states)
        feats = _Features(features, prob.S, prob.A)
        demos = Demonstrations(states, actions).check_on(mdp)
        theta0 = np.zeros(feats.d) if self.theta0 is None else np.asarray(self.theta0, dtype=np.float64)
        if theta0.shape != (feats.d,):
            raise ValueError(f"theta0 has shape {theta0.shape}, expected ({feats.d},)")
        check_array("theta0", theta0)  # finite: a NaN start returned a NaN theta, silently
        n_evals = 0
        if self.variant == "2008":
            _objective(prob, feats.reward(theta0), demos, self.objective)  # raises, naming why
        # independent of theta: computed once
        src = _sources(prob, demos, self.objective)
        needed = None if prob.T is None else _needed_states(prob, src)
        last = {}  # the latest evaluation: L-BFGS-B returns its point, so the end needs no new pass

        def fun(theta):
            nonlocal n_evals
            n_evals += 1
            value, g_r = _objective(prob, feats.reward(theta), demos, self.objective, src=src, needed=needed)
            last.update(theta=theta.copy(), value=value, g_r=g_r)
            g = feats.pull_back(g_r)
            f = -value + 0.5 * l2 * float(theta @ theta)
            return f, -g + l2 * theta

        # L-BFGS-B makes many tiny BLAS calls; a multi-threaded BLAS spends far longer
        # waking its threads than computing them (14 ms instead of 0.1 ms per iteration
        # measured on 2 cores), so the fit runs with one BLAS thread.
        with threadpool_limits(limits=1, user_api="blas"):
            res = minimize(fun, theta0, jac=True, method="L-BFGS-B",
                           options={"maxiter": int(self.max_iter), "gtol": float(self.tol),
                                    "ftol": 1e-12})
        self.theta_ = res.x
        if last["theta"].tobytes() == res.x.tobytes():  # the same numbers a new pass would give
            value, g_r = last["value"], last["g_r"]
        else:
            value, g_r = _objective(prob, feats.reward(res.x), demos, self.objective, src=src, needed=needed)
        emp = demos.counts(prob.S, prob.A, 1.0 if (self.objective == "likelihood" and self.variant == "causal")
                           else prob.g)
        r = feats.reward(res.x)
        self.empirical_features_ = feats.pull_back(prob.unfold_grad(emp, r))
        self.expected_features_ = self.empirical_features_ - feats.pull_back(g_r)
        self.log_likelihood_ = value
        r = prob.pinned_reward(r)  # what the model pays in a pinned failure state
        self.reward_ = r[:, 0].copy() if feats.kind == "state" else r
        self.n_iter_ = int(res.nit)
        self.n_evals_ = n_evals
        self.result_ = res
        return self


def maxent_irl(mdp: TabularMDP, features, states, actions, **kwargs) -> MaxEntIRL:
    """Fit :class:`MaxEntIRL` (keyword arguments as its constructor); returns the estimator."""
    return MaxEntIRL(**kwargs).fit(mdp, features, states, actions)
