"""Every method the paper compares, each in one place (paper Sec. VI and Appendix C).

A method turns demonstrations (and, for the learned ones, the sub-goals found
by Transition State Clustering) into a :class:`LearningProblem`: the world the
Q-learner acts in, what it observes, the reward it is paid, and the true reward
its greedy policy is scored by. :func:`hirl.experiments.run_method` then runs
Q-learning on it. The methods:

``RL``             the natural reward of the task on the agent's (row, col); no
                   history, no segmentation.
``IRL``            MaxEnt IRL over (row, col) from the demonstrations (no
                   segmentation, no augmentation); Q-learning on that reward.
``TSC+Endpoints``  the augmented state (cell, progress) with the reward
                   ``-||f(s) - mu_j||^2`` to the next learned sub-goal ``j``.
``HIRL``           MaxEnt IRL over the augmented state (cell, progress) with one
                   reward per cell and progress value: the "local reward
                   sequence" R^(1..k), conditioned on v.
``HIRL [f; v]``    the same with the paper's formula ``f^T theta_f + v^T theta_s``,
                   where the cell's reward is shared by all progress values.
``Sliding window`` the natural reward on (cell, previous cells): a hand-built memory.
``K-RL``           one RL problem per learned segment: reward 1 for reaching the
                   segment's sub-goal and no bootstrapping across segments.
``Oracle``         HIRL with the a-priori known segmentation (the true goal cells).
``SVM (linear)``, ``SVM (RBF)``
                   direct policy learning: a multi-class SVM (scikit-learn's
                   ``SVC``) from (row, col) to the demonstrated action; no RL.

Choices that are ours, made before any result was seen and the same for every
method: MaxEnt IRL is the maximum *causal* entropy formulation, discounted with
the learner's own discount (0.9), so that the soft-optimal demonstrator and the
Q-learner weigh the future alike (REPRODUCTION.md, section 7); features are one
indicator per cell; the L2 penalty on theta is 0.1 (a Gaussian prior of
variance 10). The learner's model ends an episode where the demonstrations
ended: for HIRL when the last learned sub-goal is reached, for plain IRL on
entering a cell where a demonstration ended. The learned segmentation adds the
demonstrations' common end point as the last sub-goal: TSC never marks a
transition at the last step, yet the end of the task is where every
demonstration goes.

With the paper's ``[f; v]`` and a finite, undiscounted IRL horizon, the known
segmentation's reward failed even when planned on the model (the cell rewards
are shared by both crossings of the passage, and a 0.9-discounted learner
cannot see a terminal 40 steps away); this is why ``HIRL`` uses the local
reward sequence and the ``[f; v]`` variant is reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .augment import augment_mdp, grid_cell_mdp
from .irl import local_features, progress_features
from .demonstrations import Demonstrations
from .envs.gridworld import GridModel
from .irl import MaxEntIRL, one_hot_states
from .mdp import TabularMDP
from .segmentation import TransitionStateClustering
from .validation import check_choice

__all__ = [
    "METHODS", "LearningProblem", "grid_subgoal_cells", "learned_subgoals",
    "rl_problem", "irl_problem", "tsc_endpoints_problem", "hirl_problem",
    "sliding_window_problem", "k_rl_problem", "oracle_problem", "svm_policy",
]

METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL", "HIRL [f; v]", "Sliding window", "K-RL", "Oracle",
           "SVM (linear)", "SVM (RBF)"]

IRL_DISCOUNT = 0.9
IRL_L2 = 0.1


@dataclass(eq=False)
class LearningProblem:
    """What a Q-learner needs: the world, its view of it, and two rewards.

    mdp : the world MDP (W states) the agent acts in.
    reward : (W, A) the learner's reward.
    true_reward : (W, A) the task's reward, which scores the greedy policy.
    observation : (W,) int, the agent's Q-table row of each world state.
    segment : (W,) int or None; see :func:`hirl.rl.q_learning` (K-RL).
    policy : (L,) int fixed policy for methods that do not learn by RL (SVM).
    info : anything worth reporting (sub-goals, theta, ...).
    """

    method: str
    mdp: TabularMDP
    reward: np.ndarray
    true_reward: np.ndarray
    observation: np.ndarray
    segment: np.ndarray | None = None
    policy: np.ndarray | None = None
    info: dict = field(default_factory=dict)


# --- sub-goals in a grid ------------------------------------------------------------

def _snap(model: GridModel, demos: Demonstrations, point) -> int:
    """The authors' rule: round the mean, then take the most visited demonstration
    cell within distance 1 of it (the rounded cell itself if it is free and visited most)."""
    visits = np.zeros(model.n_cells)
    for s, L in zip(demos.states, demos.lengths):
        np.add.at(visits, model.cell[s[: L + 1]], 1)
    rc = np.rint(np.asarray(point, dtype=float))
    d = np.abs(model.cells - rc).max(axis=1)
    near = np.flatnonzero(d <= 1)
    if near.size == 0:                      # far from every free cell: nearest one
        near = np.array([int(np.argmin(np.linalg.norm(model.cells - rc, axis=1)))])
    best = near[np.argmax(visits[near] - 1e-3 * d[near])]  # ties: the closer cell
    return int(best)


def learned_subgoals(demos: Demonstrations, min_demo_fraction: float = 0.5, random_state=None,
                     **tsc_kwargs) -> tuple[TransitionStateClustering, list[np.ndarray]]:
    """TSC on the demonstrations' features, plus their common end point.

    Returns the fitted estimator and the ordered sub-goal centres in feature
    space (the TSC sub-goals, then the mean final state of the demonstrations).
    The authors used ``min_demo_fraction = 0.5`` in the grid worlds.
    """
    tsc = TransitionStateClustering(min_demo_fraction=min_demo_fraction, random_state=random_state,
                                    **tsc_kwargs).fit(demos.features)
    centres = [g.mean for g in tsc.subgoals_]
    centres.append(np.mean([f[-1] for f in demos.features], axis=0))  # the common end point
    return tsc, centres


def grid_subgoal_cells(model: GridModel, demos: Demonstrations, centres) -> list[int]:
    """Snap the TSC sub-goal centres to cells (the authors' rule) and end with the
    cell where most demonstrations ended; drop a sub-goal equal to the one before."""
    ends = [int(model.cell[s[L]]) for s, L in zip(demos.states, demos.lengths)]
    snapped = [_snap(model, demos, c) for c in centres[:-1]]
    cells = []
    for cell in snapped + [max(sorted(set(ends)), key=ends.count)]:
        if not cells or cells[-1] != cell:
            cells.append(cell)
    return cells


def _cell_regions(model: GridModel, cells) -> np.ndarray:
    """(k, n_cells) bool: sub-goal i is the single cell cells[i]."""
    cells = np.asarray(cells)
    if cells.ndim != 1 or cells.size == 0 or cells.dtype.kind not in "iu":
        raise ValueError(f"sub-goal cells must be a non-empty list of cell indices, got {cells!r}")
    if cells.size > model.n_cells:
        raise ValueError(f"more sub-goals ({cells.size}) than cells ({model.n_cells})")
    if cells.min() < 0 or cells.max() >= model.n_cells:
        raise ValueError(f"sub-goal cell indices must lie in [0, {model.n_cells})")
    R = np.zeros((len(cells), model.n_cells), dtype=bool)
    R[np.arange(len(cells)), cells] = True
    return R


# --- the methods ----------------------------------------------------------------------

def rl_problem(model: GridModel) -> LearningProblem:
    return LearningProblem("RL", model.mdp, model.reward, model.reward, model.cell.copy())


def _world_with_progress(model: GridModel, regions: np.ndarray):
    """The world (cell, true progress) times the learned progress j, and the agent's
    observation (cell, j) indexed ``j * n_cells + cell``."""
    aug = augment_mdp(model.mdp, regions[:, model.cell])
    obs = aug.progress * model.n_cells + model.cell[aug.base_state]
    return aug, obs


def _irl_model(mdp: TabularMDP) -> TabularMDP:
    if IRL_DISCOUNT is None:
        return mdp.with_horizon(mdp.horizon, 1.0)
    return mdp.with_horizon(None, IRL_DISCOUNT)


def _fit_maxent(mdp: TabularMDP, features, states, actions) -> MaxEntIRL:
    return MaxEntIRL(variant="causal", l2=IRL_L2).fit(mdp, features, states, actions)


def _cut_at_terminal(mdp: TabularMDP, states: np.ndarray, actions: np.ndarray):
    """Cut each demonstration at its first entry into a terminal state of ``mdp``.

    A learner's model may end an episode earlier than the world did (a wrong or
    out-of-order segmentation, or an end cell passed early by chance); in that
    model the episode ends there. Returns new arrays and the number cut.
    """
    states, actions = states.copy(), actions.copy()
    n_cut = 0
    for i in range(len(states)):
        valid = states[i] >= 0
        L = int(valid.sum()) - 1
        done = np.flatnonzero(valid & mdp.terminal[np.maximum(states[i], 0)])
        if done.size and done[0] < L:
            states[i, done[0] + 1:] = -1
            actions[i, done[0]:] = -1
            n_cut += 1
    return states, actions, n_cut


def _demo_cells(model: GridModel, demos: Demonstrations) -> np.ndarray:
    return np.where(demos.states >= 0, model.cell[np.maximum(demos.states, 0)], -1)


def irl_problem(model: GridModel, demos: Demonstrations) -> LearningProblem:
    """MaxEnt IRL over cells. The learner's model ends an episode where the
    demonstrations ended (their final cells): the only end it can observe."""
    base = grid_cell_mdp(model)
    cells = _demo_cells(model, demos)
    end = np.zeros(model.n_cells, dtype=bool)
    end[[c[L] for c, L in zip(cells, demos.lengths)]] = True
    # A cell where the demonstrations also start cannot end the episode in a model
    # without history (Two-Rooms ends at its start): it stays non-terminal.
    end[cells[:, 0]] = False
    cmdp = _irl_model(TabularMDP.create(base.P, base.initial, base.horizon, base.discount, end,
                                        n_actions=base.n_actions))
    states, actions, n_cut = _cut_at_terminal(cmdp, cells, demos.actions)
    est = _fit_maxent(cmdp, one_hot_states(model.n_cells), states, actions)
    r = est.reward_[model.cell]
    return LearningProblem("IRL", model.mdp, np.repeat(r[:, None], 4, axis=1), model.reward,
                           model.cell.copy(), info={"theta": est.theta_, "demos_cut_short": n_cut})


def _augmented_irl(name: str, model: GridModel, demos: Demonstrations, cells,
                   features: str = "local") -> LearningProblem:
    regions = _cell_regions(model, cells)
    # The learner's model: cells times learned progress, ending at the last sub-goal.
    caug = augment_mdp(_irl_model(grid_cell_mdp(model)), regions,
                       terminal_on_completion=True)
    aug_states, actions, n_cut = _cut_at_terminal(
        caug.mdp, caug.lift_trajectories(_demo_cells(model, demos)), demos.actions)
    build = {"progress": progress_features, "local": local_features}[features]
    est = _fit_maxent(caug.mdp, build(caug, one_hot_states(model.n_cells)), aug_states, actions)
    world, obs = _world_with_progress(model, regions)
    r = est.reward_[obs]
    return LearningProblem(name, world.mdp, np.repeat(r[:, None], 4, axis=1),
                           model.reward[world.base_state], obs,
                           info={"subgoal_cells": list(cells), "theta": est.theta_,
                                 "demos_cut_short": n_cut})


def hirl_problem(model: GridModel, demos: Demonstrations, cells, features: str = "local") -> LearningProblem:
    """HIRL: MaxEnt IRL over (cell, learned progress).

    ``features="local"`` gives one reward per cell and progress value (the local
    reward sequence); ``"progress"`` the paper's formula ``f^T theta_f + v^T theta_s``.
    """
    check_choice("features", features, ("local", "progress"))
    name = "HIRL" if features == "local" else "HIRL [f; v]"
    return _augmented_irl(name, model, demos, cells, features)


def oracle_problem(model: GridModel, demos: Demonstrations, goals) -> LearningProblem:
    """HIRL with the a-priori known segmentation: the true goal cells."""
    cells = [model.cell_index(g) for g in goals]
    return _augmented_irl("Oracle", model, demos, cells)


def tsc_endpoints_problem(model: GridModel, cells) -> LearningProblem:
    regions = _cell_regions(model, cells)
    world, obs = _world_with_progress(model, regions)
    mu = np.vstack([model.cells[cells].astype(float), np.zeros((1, 2))])  # row k unused
    f = model.cells[model.cell[world.base_state]].astype(float)
    j = world.progress
    r = -np.sum((f - mu[j]) ** 2, axis=1)
    r[j == len(cells)] = 0.0     # every sub-goal reached: nothing left to approach
    return LearningProblem("TSC+Endpoints", world.mdp, np.repeat(r[:, None], 4, axis=1),
                           model.reward[world.base_state], obs, info={"subgoal_cells": list(cells)})


def k_rl_problem(model: GridModel, cells) -> LearningProblem:
    regions = _cell_regions(model, cells)
    world, obs = _world_with_progress(model, regions)
    # Reward 1 for the step that reaches the current segment's sub-goal.
    P = world.mdp.P
    A = world.mdp.n_actions
    rows = np.repeat(np.arange(P.shape[0]), np.diff(P.indptr))
    gain = (world.progress[P.indices] > world.progress[rows // A]).astype(float)
    r = np.bincount(rows, weights=P.data * gain, minlength=P.shape[0]).reshape(-1, A)
    return LearningProblem("K-RL", world.mdp, r, model.reward[world.base_state], obs,
                           segment=world.progress.copy(), info={"subgoal_cells": list(cells)})


def sliding_window_problem(model: GridModel, window: int = 2) -> LearningProblem:
    """The natural reward on the last ``window`` cells (current one included).

    The world is extended with the ``window - 1`` previous cells (reachable
    combinations only); before enough steps, missing cells read as "none".
    """
    if isinstance(window, bool) or int(window) != window or window < 1:
        raise ValueError(f"window must be a positive integer, got {window!r}")
    mdp, A = model.mdp, model.mdp.n_actions
    if window == 1:
        return LearningProblem("Sliding window", mdp, model.reward, model.reward, model.cell.copy())
    none = model.n_cells
    P = mdp.P
    start = [(int(w), (none,) * (window - 1)) for w in np.flatnonzero(mdp.initial)]
    index = {s: i for i, s in enumerate(start)}
    states = list(start)
    rows, cols, vals = [], [], []
    i = 0
    while i < len(states):
        w, hist = states[i]
        new_hist = (int(model.cell[w]),) + hist[:-1]
        for a in range(A):
            lo, hi = P.indptr[w * A + a], P.indptr[w * A + a + 1]
            for k in range(lo, hi):
                key = (int(P.indices[k]), new_hist)
                j = index.get(key)
                if j is None:
                    j = index[key] = len(states)
                    states.append(key)
                rows.append(i * A + a)
                cols.append(j)
                vals.append(P.data[k])
        i += 1
    n = len(states)
    base = np.array([w for w, _ in states])
    Pw = sp.csr_array((vals, (rows, cols)), shape=(n * A, n))
    initial = np.zeros(n)
    initial[[index[s] for s in start]] = mdp.initial[[w for w, _ in start]]
    world = TabularMDP.create(Pw, initial, mdp.horizon, mdp.discount, mdp.terminal[base], n_actions=A)
    # The agent sees (cell, previous cells): index the distinct combinations.
    views = [(int(model.cell[w]),) + h for w, h in states]
    view_index = {}
    obs = np.array([view_index.setdefault(v, len(view_index)) for v in views])
    r = model.reward[base]
    return LearningProblem("Sliding window", world, r, r, obs, info={"window": window})


def svm_policy(model: GridModel, demos: Demonstrations, kernel: str = "linear", C: float = 1.0,
               random_state=None) -> LearningProblem:
    """Direct policy learning: a multi-class SVM from (row, col) to the demonstrated action."""
    from sklearn.svm import SVC

    X = np.vstack([f[:-1] for f in demos.features])
    y = np.concatenate([a[:L] for a, L in zip(demos.actions, demos.lengths)])
    if np.unique(y).size == 1:   # SVC needs two classes; the policy is then that action
        pol = np.full(model.n_cells, y[0])
    else:
        clf = SVC(kernel=kernel, C=C, random_state=random_state).fit(X, y)
        pol = clf.predict(model.cells.astype(float)).astype(np.int64)
    name = "SVM (linear)" if kernel == "linear" else "SVM (RBF)"
    return LearningProblem(name, model.mdp, model.reward, model.reward, model.cell.copy(), policy=pol)
