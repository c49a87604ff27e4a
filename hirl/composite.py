"""Sub-task MDPs with stopping rules and the composite task MDP (paper Sec. VII).

The paper's future-work model: a *sub-task* is an MDP ``M_i = <S, A, P, R_i, T_i>``
whose horizon is a stopping rule ``T_i : S -> {true, false}``; sub-tasks over the
same states, actions and dynamics form a *universe* ``U``. A *composite task* is
itself an MDP ``C = <S_c, U, P_c, R_c, T_c>`` whose state is the sub-task last
run together with the state it stopped in (``S_c = U x S``), whose actions are
the sub-tasks to run next, and whose transitions ``P_c`` are the distributions
of stopping states of the chosen sub-task's policy.

Here each sub-task is solved as a stochastic shortest-path problem (reward
``R_i``, terminal where its stopping rule holds), its policy is rolled into an
absorbing Markov chain to get, from every start state, the distribution of the
state it stops in and the expected reward collected on the way, and the
composite MDP is solved by value iteration over ``U x S`` (plus a start
state). The global reward ``R_c`` is a function of (previous sub-task, next
sub-task, stopping state), which is enough to express "goal 1 pays only after
goal 0".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mdp import TabularMDP, as_state_action_reward, value_iteration

__all__ = ["SubTask", "SolvedSubTask", "solve_subtask", "CompositeTask", "solve_composite"]


@dataclass(frozen=True, eq=False)
class SubTask:
    """``name``; ``reward`` (S,) or (S, A) collected while running; ``stop`` (S,) bool."""

    name: str
    reward: np.ndarray
    stop: np.ndarray


@dataclass(frozen=True, eq=False)
class SolvedSubTask:
    """A sub-task with its optimal policy and the outcome of running it.

    policy : (S,) greedy actions (of the stationary SSP solution).
    outcome : (S, S) ``outcome[s, s']`` = P(the sub-task stops in s' | started in s);
        rows of states where it stops at once are the identity.
    value : (S,) expected reward collected until it stops.
    steps : (S,) expected number of steps until it stops.
    """

    task: SubTask
    policy: np.ndarray
    outcome: np.ndarray
    value: np.ndarray
    steps: np.ndarray


def solve_subtask(mdp: TabularMDP, task: SubTask, horizon: int = 2000) -> SolvedSubTask:
    """Optimal policy of ``task`` and its outcome distribution (absorbing chain).

    The stochastic shortest-path problem is solved by finite-horizon value
    iteration over ``horizon`` steps (long enough for the values to settle on
    small domains); the stationary greedy policy of the first step is kept.
    The policy must stop with probability 1 from every state, else an error says so.
    """
    S = mdp.n_states
    stop = np.asarray(task.stop, dtype=bool)
    if stop.shape != (S,):
        raise ValueError(f"the stopping rule of {task.name!r} has shape {stop.shape}, expected ({S},)")
    if not stop.any():
        raise ValueError(f"the stopping rule of {task.name!r} never holds")
    r = as_state_action_reward(mdp, task.reward)
    sub = TabularMDP.create(mdp.P, mdp.initial, horizon=horizon, discount=1.0, terminal=stop,
                            n_actions=mdp.n_actions)
    _, Q, pi = value_iteration(sub, r)
    policy = pi[0]
    P = mdp.dense()[np.arange(S), policy]            # (S, S) under the policy
    live = ~stop
    Qm = P[np.ix_(live, live)]
    Rm = P[np.ix_(live, stop)]
    I = np.eye(live.sum())
    try:
        N = np.linalg.solve(I - Qm, np.hstack([Rm, np.ones((live.sum(), 1)),
                                                r[np.flatnonzero(live), policy[live]][:, None]]))
    except np.linalg.LinAlgError:
        raise ValueError(f"the policy of {task.name!r} does not stop from every state") from None
    if np.any(N[:, -2] < 0) or not np.allclose(N[:, :-2].sum(axis=1), 1.0, atol=1e-6):
        raise ValueError(f"the policy of {task.name!r} does not stop with probability 1 from every state")
    outcome = np.zeros((S, S))
    outcome[np.ix_(live, stop)] = N[:, :-2]
    outcome[np.flatnonzero(stop), np.flatnonzero(stop)] = 1.0
    steps = np.zeros(S)
    steps[live] = N[:, -2]
    value = np.zeros(S)
    value[live] = N[:, -1]
    return SolvedSubTask(task, policy, outcome, value, steps)


@dataclass(frozen=True, eq=False)
class CompositeTask:
    """The composite MDP over (last sub-task, state), with a start state.

    State ``0`` is the start (no sub-task run yet, the MDP's initial
    distribution); state ``1 + i * S + s`` means sub-task ``i`` stopped in ``s``.
    ``global_reward(prev, nxt, s_stop)`` gives R_c for running ``nxt`` after
    ``prev`` (-1 at the start) and stopping in ``s_stop``; ``done(prev, nxt)``
    says whether the composite task ends after that sub-task (T_c).
    """

    mdp: TabularMDP
    subtasks: list
    reward: np.ndarray        # (1 + kS, k) expected global + local reward
    transitions: np.ndarray   # (1 + kS, k, 1 + kS + 1), last state = the end


def solve_composite(mdp: TabularMDP, solved: list, global_reward, done, max_subtasks: int = 10,
                    include_local: bool = True):
    """Optimal sequence policy of the composite task by value iteration.

    Returns ``(value_at_start, policy, task)`` where ``policy`` maps composite
    states to the next sub-task, over at most ``max_subtasks`` decisions.
    ``include_local`` adds each sub-task's own expected reward to R_c.
    """
    k, S = len(solved), mdp.n_states
    n = 1 + k * S
    end = n
    T = np.zeros((n, k, n + 1))
    R = np.zeros((n, k))
    starts = [(0, -1, mdp.initial)] + [(1 + i * S + s, i, np.eye(S)[s]) for i in range(k) for s in range(S)]
    for c, prev, dist in starts:
        for u, st in enumerate(solved):
            out = dist @ st.outcome                       # where sub-task u stops
            g = np.array([global_reward(prev, u, s2) for s2 in range(S)])
            R[c, u] = out @ g + (dist @ st.value if include_local else 0.0)
            if done(prev, u):
                T[c, u, end] = 1.0
            else:
                T[c, u, 1 + u * S: 1 + (u + 1) * S] = out
    V = np.zeros(n + 1)
    policy = np.zeros((max_subtasks, n), dtype=np.int64)
    for t in range(max_subtasks - 1, -1, -1):
        Qc = R + T @ V
        policy[t] = Qc.argmax(axis=1)
        V = np.append(Qc.max(axis=1), 0.0)
    task = CompositeTask(mdp, solved, R, T)
    return float(V[0]), policy, task
