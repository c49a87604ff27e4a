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
from .domains.gridworld.env import GridModel
from .irl import MaxEntIRL, fold_absorbing, one_hot_states
from .mdp import TabularMDP
from .segmentation import TransitionStateClustering
from .validation import check_choice, check_real

__all__ = [
    "METHODS", "LearningProblem", "grid_subgoal_cells", "learned_subgoals", "grid_subgoal_regions",
    "regions_in_demo_order", "goals_in_order", "start_entry_only", "GRID_TSC", "direction_purity",
    "transitions_near", "turning_points", "REGION_RULES", "progress_at_goals", "region_cells",
    "rl_problem", "irl_problem", "tsc_endpoints_problem", "hirl_problem",
    "sliding_window_problem", "k_rl_problem", "oracle_problem", "svm_policy",
    "GridInputs", "single_cell_regions",
]

METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL", "HIRL [f; v]", "Sliding window", "K-RL", "Oracle",
           "SVM (linear)", "SVM (RBF)"]

IRL_DISCOUNT = 0.9
IRL_L2 = 0.1
#: How the augmented IRL (HIRL, its [f; v] variant, the Oracle) treats the end of the
#: learned sequence: "zero" (the end is worth 0) or "absorbing" (the end state's reward
#: is learned and keeps paying, :mod:`hirl.irl`). Compared on development seeds in
#: book/motion_planning.md: "absorbing" makes the Oracle's reward plan the optimum; the
#: rule of choice fixed there (HIRL's planned success over optimum) picks it together
#: with the "turn actions" regions (:data:`REGION_RULES`), by a margin within the noise.
AUGMENTED_ENDS = "absorbing"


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


#: TSC's settings on the grids, chosen on development seeds 0-9 of 2D-MP-1, 2D-MP-2 and
#: Two-Rooms (book/tsc.md): stage 1 on the displacement over the last 2 steps (the
#: direction of travel; with the state beside it, or over 3 steps, fewer seeds had their
#: goals in order), a weaker stage-1 prior (w = 1: with w = 10 most seeds kept one or two
#: components); the authors' 0.5 for the demonstration fraction in grid worlds.
GRID_TSC = dict(segment_on="displacements", window=2, prior_weight=1.0, min_demo_fraction=0.5)


def learned_subgoals(demos: Demonstrations, min_demo_fraction: float | None = None, random_state=None,
                     **tsc_kwargs) -> tuple[TransitionStateClustering, list[np.ndarray]]:
    """TSC on the demonstrations' features, plus their common end point.

    Returns the fitted estimator and the ordered sub-goal centres in feature
    space (the TSC sub-goals, then the mean final state of the demonstrations).
    Settings default to :data:`GRID_TSC` (keyword arguments override them).
    """
    kw = {**GRID_TSC, **tsc_kwargs}
    if min_demo_fraction is not None:
        kw["min_demo_fraction"] = min_demo_fraction
    tsc = TransitionStateClustering(random_state=random_state, **kw).fit(demos.features)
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


def start_entry_only(model: GridModel, regions: np.ndarray) -> np.ndarray:
    """(k,) bool: the regions that contain a start cell count only when entered.

    A task that ends where it starts (Two-Rooms) must not be completed at t = 0, nor by
    standing still: such a region is passed only by stepping into it after the
    previous ones (:func:`hirl.augment.progress_counts`).
    """
    start = np.unique(model.cell[np.flatnonzero(model.mdp.initial > 0)])
    return _split_regions(np.asarray(regions, dtype=bool))[0][:, start].any(axis=1)


def regions_in_demo_order(model: GridModel, demos: Demonstrations, regions, min_fraction: float = 0.5):
    """Keep the regions that most demonstrations pass through in order.

    Algorithm 3 is run on every demonstration's cells; while some region is passed
    (in order, after the ones before it) by no more than ``min_fraction`` of the
    demonstrations, the first such region is dropped and the test redone; the last
    region (the common end point) is never dropped. Consecutive identical regions are
    merged first. Returns the kept (k', n_cells) regions and the indices kept.
    """
    R = np.asarray(regions, dtype=bool)
    keep = [0] + [i for i in range(1, len(R)) if not np.array_equal(R[i], R[i - 1])]
    cells = _demo_cells(model, demos)
    while True:
        sub = R[keep]
        passed = np.zeros(len(keep))
        for j in _demo_progress(model, demos, sub)[1]:
            passed[:j[-1]] += 1
        frac = passed / len(cells)
        bad = [i for i in range(len(keep) - 1) if frac[i] <= min_fraction]
        if not bad and (len(keep) == 1 or frac[-1] > min_fraction):
            return sub, keep
        if not bad:      # only the end fails: the region just before it blocks it
            bad = [len(keep) - 2]
        del keep[bad[0]]


def turning_points(tsc: TransitionStateClustering, demos: Demonstrations) -> list[tuple[int, int]]:
    """Each stage-1 transition ``(i, t)`` moved to the step where demonstration ``i`` turned.

    On displacement windows the label changes once a window holds the new direction of
    travel, which ends one or two steps *after* the cell where the agent turned: at a
    dead-end goal the transition is marked on the cell beside the goal, which the
    demonstrations also cross on the way in. The turning point is the step ``s`` in
    ``[t - window, t]`` where the move into ``x_s`` and the move out of it agree least
    (the smallest dot product ``(x_s - x_{s-1}) . (x_{s+1} - x_s)``, standing still not
    counted; ties: the earliest); ``t`` itself when no step qualifies.
    """
    w = int(getattr(tsc, "window", 1))
    out = []
    for i, t in tsc.transitions_:
        x = np.asarray(demos.features[i], dtype=np.float64)
        best, score = int(t), np.inf
        for s in range(max(1, t - w), min(t, len(x) - 2) + 1):
            d0, d1 = x[s] - x[s - 1], x[s + 1] - x[s]
            if d0.any() and d1.any() and float(d0 @ d1) < score:
                best, score = s, float(d0 @ d1)
        out.append((int(i), best))
    return out


#: How a TSC sub-goal becomes a region (compared on development seeds in
#: book/motion_planning.md, where the rule of choice picked the first, the default):
#: ``"turn actions"`` the (cell, action) pairs of the turning points, the paper's
#: ``f(s, a)``: the cell where a demonstration turned and the action it took there, so
#: that the region is passed by turning there, not by crossing the cell
#: (:func:`hirl.augment.augment_mdp`, ``in_pair``); ``"zalpha+turns"`` the z_alpha
#: cells and the cells where its transitions turned (:func:`turning_points`);
#: ``"zalpha+transitions"`` the z_alpha cells and the cells of
#: its transition states as marked by stage 1; ``"turns"`` / ``"transitions"`` those cells
#: alone; ``"most turns"`` / ``"most transitions"`` the one cell where most of them
#: stand (ties: the closest to the mean).
REGION_RULES = ("turn actions", "zalpha+turns", "zalpha+transitions", "turns", "transitions", "most turns",
                "most transitions")


def grid_subgoal_regions(model: GridModel, demos: Demonstrations, tsc: TransitionStateClustering,
                         min_fraction: float = 0.5, rule: str = REGION_RULES[0],
                         z_alpha: float | None = None) -> np.ndarray:
    """TSC's sub-goals as regions of cells, then the demonstrations' common end cell.

    ``rule`` (:data:`REGION_RULES`) says what makes sub-goal ``i``'s region: by
    default the (cell, action) pairs where the demonstrations turned at its transitions
    (:func:`turning_points`); with ``"zalpha+turns"`` the cells whose (row, col) lies in
    the ``z_alpha`` region of ``tsc.subgoals_[i]`` (``z_alpha`` overrides the
    estimator's radius) and those where the demonstrations turned (so that the goal a
    demonstration turned back at counts, as in :func:`hirl.continuous.subgoal_regions`). The end region
    is the cell where most demonstrations ended. Regions that most demonstrations do
    not pass in order are dropped (:func:`regions_in_demo_order`). Returns (k, n_cells)
    bool; for ``"turn actions"`` (k, n_cells, A + 1) bool, the (cell, action) pairs of
    each region in ``[..., :A]`` and its cells (passed on entering) in ``[..., A]``
    (only the end region has cells).
    """
    check_choice("rule", rule, REGION_RULES)
    if z_alpha is not None:
        check_real("z_alpha", z_alpha, low=0.0)
    F = model.cells.astype(np.float64)
    cells = _demo_cells(model, demos)
    steps = turning_points(tsc, demos) if "turn" in rule else tsc.transitions_
    A = model.mdp.n_actions
    R = []
    for k, g in enumerate(tsc.subgoals_):
        at = np.array([cells[i, t] for (i, t), j in zip(steps, tsc.transition_subgoal_) if j == k], dtype=np.int64)
        if rule == "turn actions":
            # the action taken at the turning step (none at a demonstration's last state)
            acts = np.array([demos.actions[i, t] if t < demos.lengths[i] else -1
                             for (i, t), j in zip(steps, tsc.transition_subgoal_) if j == k], dtype=np.int64)
            r = np.zeros((model.n_cells, A + 1), dtype=bool)
            r[at[acts >= 0], acts[acts >= 0]] = True
            if r.any():
                R.append(r)
            continue
        r = np.zeros(model.n_cells, dtype=bool)
        if rule.startswith("zalpha"):
            r |= g.mahalanobis(F) <= (g.z_alpha if z_alpha is None else z_alpha)
        if rule.startswith("most"):
            if at.size:
                count = np.bincount(at, minlength=model.n_cells)
                top = np.flatnonzero(count == count.max())
                r[top[np.argmin(g.mahalanobis(F[top]))]] = True
        else:
            r[at] = True
        if r.any():
            R.append(r)
    ends = [int(c[L]) for c, L in zip(cells, demos.lengths)]
    end = np.zeros(model.n_cells, dtype=bool)
    end[max(sorted(set(ends)), key=ends.count)] = True
    if rule == "turn actions":
        end = np.column_stack([np.zeros((model.n_cells, A), dtype=bool), end])
    R.append(end)
    return regions_in_demo_order(model, demos, np.array(R), min_fraction)[0]


def goals_in_order(model: GridModel, regions, goals) -> bool:
    """Whether the regions contain every true goal in order: regions
    ``i_0 < i_1 < ...`` with goal ``m`` in region ``i_m`` (a greedy scan finds them)."""
    R = region_cells(regions)
    i = 0
    for g in goals:
        c = model.cell_index(g)
        while i < len(R) and not R[i, c]:
            i += 1
        if i == len(R):
            return False
        i += 1
    return True


def progress_at_goals(model: GridModel, demos: Demonstrations, regions) -> dict:
    """How the demonstrations' learned progress relates to the true goals.

    Each demonstration is relabelled with the progress of ``regions`` (the learner's
    augmented model, :func:`hirl.augment.augment_mdp`). Returns
    ``{"advance_at_goals": ..., "demos_complete": ...}``: the fraction of the visits to
    an intermediate goal (every goal but the last, on the step the world counts it)
    on which the learned progress also advances (with (cell, action) regions, also on the
    step that leaves the goal, where a pair taken at the goal is passed), and the
    fraction of demonstrations whose learned progress reaches the end of the sequence.
    With the true goals as
    regions both are 1. When a region is entered before its goal, the progress value
    that follows holds the way to the goal *and* the way back: a reversal that no
    reward of (cell, progress) can ask for.
    """
    R = _as_regions(model, regions)
    k_true = int(model.progress.max())
    hits = visits = complete = 0
    lifted = _demo_progress(model, demos, R, terminal_on_completion=True)[1]
    # a (cell, action) pair is passed on the step that leaves its cell: an advance on
    # the step out of the goal is then an advance at the goal
    late = int(R.ndim == 3)
    for s, lp, L in zip(demos.states, lifted, demos.lengths):
        wp = model.progress[s[: L + 1]]
        complete += int(lp[-1] == len(R))
        for t in np.flatnonzero(np.diff(wp) > 0) + 1:
            if wp[t] < k_true:
                visits += 1
                hits += int(lp[t] > lp[t - 1] or (late and t < L and lp[t + 1] > lp[t]))
    return {"advance_at_goals": hits / visits if visits else float("nan"),
            "demos_complete": complete / len(lifted)}


def _as_regions(model: GridModel, sub) -> np.ndarray:
    """Sub-goals given as cell indices (one cell each), as (k, n_cells) bool regions of
    cells, or as (k, n_cells, A + 1) bool regions of (cell, action) pairs and cells
    (:func:`grid_subgoal_regions`)."""
    a = np.asarray(sub)
    if a.ndim == 3:
        A = model.mdp.n_actions
        if a.dtype != bool or a.shape[1:] != (model.n_cells, A + 1) or a.shape[0] == 0 \
                or not a.any(axis=(1, 2)).all():
            raise ValueError(f"(cell, action) sub-goal regions must be a (k, {model.n_cells}, {A + 1}) bool "
                             f"array, each region non-empty; got {a.dtype} {a.shape}")
        return a
    if a.ndim == 2:
        if a.dtype != bool or a.shape[1] != model.n_cells or a.shape[0] == 0 or not a.any(axis=1).all():
            raise ValueError(f"sub-goal regions must be a (k, {model.n_cells}) bool array, each region "
                             f"non-empty; got {a.dtype} {a.shape}")
        return a
    return single_cell_regions(model, sub)


def _split_regions(R: np.ndarray):
    """(cells (k, C), pairs (k, C, A) or None) of regions of cells or of (cell, action) pairs."""
    if R.ndim == 3:
        return R[:, :, -1], R[:, :, :-1]
    return R, None


def region_cells(regions) -> np.ndarray:
    """(k, n_cells) bool: the cells a region holds, as a cell or through a (cell, action) pair."""
    R = np.asarray(regions, dtype=bool)
    return R.any(axis=2) if R.ndim == 3 else R


def _augment_cells(model: GridModel, mdp: TabularMDP, R: np.ndarray, terminal_on_completion: bool = False):
    """:func:`hirl.augment.augment_mdp` of a cell MDP (states = cells) with regions of cells or pairs."""
    cells, pairs = _split_regions(R)
    return augment_mdp(mdp, cells, terminal_on_completion=terminal_on_completion,
                       entry_only=start_entry_only(model, R), in_pair=pairs)


def _demo_progress(model: GridModel, demos: Demonstrations, R: np.ndarray, terminal_on_completion: bool = False):
    """The demonstrations as augmented cell states (N, T+1) and their learned progress
    (a list of (L + 1,) arrays), Algorithm 3 with the regions ``R``."""
    aug = _augment_cells(model, grid_cell_mdp(model), R, terminal_on_completion)
    lifted = aug.lift_trajectories(_demo_cells(model, demos), demos.actions)
    return lifted, [aug.progress[lab[: L + 1]] for lab, L in zip(lifted, demos.lengths)]


def _region_info(model: GridModel, R: np.ndarray) -> dict:
    return {"subgoal_regions": [np.flatnonzero(r).tolist() for r in region_cells(R)]}


def direction_purity(tsc: TransitionStateClustering, demos: Demonstrations) -> dict:
    """How stage 1 splits the moves of grid demonstrations: by direction, or by axis.

    Each move ``x_t -> x_{t+1}`` takes the stage-1 label of step ``t + 1`` (the window
    that ends with it). For each axis, the purity is the fraction of that axis's moves
    (left/right, or up/down) that fall in a component whose majority move on that axis
    is their own direction: 1 when the components separate the two directions, about
    0.5 when each component mixes them (a split by the axis of motion). Returns
    ``{"horizontal": ..., "vertical": ..., "n_components": ...}``.
    """
    labs = np.concatenate([lab[1:] for lab in tsc.labels_])
    moves = np.vstack([np.diff(f, axis=0) for f in demos.features])
    out = {"n_components": int(np.unique(labs).size)}
    for name, axis in (("vertical", 0), ("horizontal", 1)):
        on = (moves[:, axis] != 0) & (moves[:, 1 - axis] == 0)
        plus = moves[:, axis] > 0
        good = 0
        for c in np.unique(labs[on]):
            m = on & (labs == c)
            good += max(int(np.sum(m & plus)), int(np.sum(m & ~plus)))
        out[name] = good / max(int(on.sum()), 1)
    return out


def transitions_near(tsc: TransitionStateClustering, demos: Demonstrations, goal, radius: int = 1) -> int:
    """Number of demonstrations with a stage-1 transition within ``radius`` cells
    (Chebyshev distance) of ``goal``."""
    g = np.asarray(goal)
    return len({i for i, t in tsc.transitions_ if np.abs(demos.features[i][t] - g).max() <= radius})


def single_cell_regions(model: GridModel, cells) -> np.ndarray:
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
    cells, pairs = _split_regions(regions)
    aug = augment_mdp(model.mdp, cells[:, model.cell], entry_only=start_entry_only(model, regions),
                      in_pair=None if pairs is None else pairs[:, model.cell])
    obs = aug.progress * model.n_cells + model.cell[aug.base_state]
    return aug, obs


def _irl_model(mdp: TabularMDP) -> TabularMDP:
    if IRL_DISCOUNT is None:
        return mdp.with_horizon(mdp.horizon, 1.0)
    return mdp.with_horizon(None, IRL_DISCOUNT)


def _fit_maxent(mdp: TabularMDP, features, states, actions, ends: str = "zero") -> MaxEntIRL:
    return MaxEntIRL(variant="causal", l2=IRL_L2, ends=ends).fit(mdp, features, states, actions)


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
                   features: str = "local", ends: str | None = None) -> LearningProblem:
    ends = AUGMENTED_ENDS if ends is None else check_choice("ends", ends, ("zero", "absorbing"))
    regions = _as_regions(model, cells)
    # The learner's model: cells times learned progress, ending at the last sub-goal.
    caug = _augment_cells(model, _irl_model(grid_cell_mdp(model)), regions, terminal_on_completion=True)
    aug_states, actions, n_cut = _cut_at_terminal(
        caug.mdp, caug.lift_trajectories(_demo_cells(model, demos), demos.actions), demos.actions)
    build = {"progress": progress_features, "local": local_features}[features]
    est = _fit_maxent(caug.mdp, build(caug, one_hot_states(model.n_cells)), aug_states, actions, ends)
    world, obs = _world_with_progress(model, regions)
    if ends == "absorbing":
        # pay the learner what the model pays: the end's value on the step that enters it,
        # nothing after it (the learned sequence is over; the world may go on)
        folded = fold_absorbing(caug.mdp, est.reward_)
        folded[caug.mdp.terminal] = 0.0
        r = folded[obs]
    else:
        r = np.repeat(est.reward_[obs][:, None], model.mdp.n_actions, axis=1)
    return LearningProblem(name, world.mdp, r,
                           model.reward[world.base_state], obs,
                           info={**_region_info(model, regions), "theta": est.theta_,
                                 "demos_cut_short": n_cut})


def hirl_problem(model: GridModel, demos: Demonstrations, cells, features: str = "local",
                 ends: str | None = None) -> LearningProblem:
    """HIRL: MaxEnt IRL over (cell, learned progress).

    ``features="local"`` gives one reward per cell and progress value (the local
    reward sequence); ``"progress"`` the paper's formula ``f^T theta_f + v^T theta_s``.
    ``ends`` (default :data:`AUGMENTED_ENDS`): how the end of the learned sequence is
    valued, "zero" or "absorbing".
    """
    check_choice("features", features, ("local", "progress"))
    name = "HIRL" if features == "local" else "HIRL [f; v]"
    return _augmented_irl(name, model, demos, cells, features, ends)


def oracle_problem(model: GridModel, demos: Demonstrations, goals, ends: str | None = None) -> LearningProblem:
    """HIRL with the a-priori known segmentation: the true goal cells."""
    cells = [model.cell_index(g) for g in goals]
    return _augmented_irl("Oracle", model, demos, cells, ends=ends)


def tsc_endpoints_problem(model: GridModel, cells) -> LearningProblem:
    regions = _as_regions(model, cells)
    world, obs = _world_with_progress(model, regions)
    # Each region's centre: the mean (row, col) of its cells.
    centre = [model.cells[r].astype(float).mean(axis=0) for r in region_cells(regions)]
    mu = np.vstack(centre + [np.zeros(2)])  # row k unused
    f = model.cells[model.cell[world.base_state]].astype(float)
    j = world.progress
    r = -np.sum((f - mu[j]) ** 2, axis=1)
    r[j == len(cells)] = 0.0     # every sub-goal reached: nothing left to approach
    return LearningProblem("TSC+Endpoints", world.mdp, np.repeat(r[:, None], 4, axis=1),
                           model.reward[world.base_state], obs, info=_region_info(model, regions))


def k_rl_problem(model: GridModel, cells) -> LearningProblem:
    regions = _as_regions(model, cells)
    world, obs = _world_with_progress(model, regions)
    # Reward 1 for the step that reaches the current segment's sub-goal.
    P = world.mdp.P
    A = world.mdp.n_actions
    rows = np.repeat(np.arange(P.shape[0]), np.diff(P.indptr))
    gain = (world.progress[P.indices] > world.progress[rows // A]).astype(float)
    r = np.bincount(rows, weights=P.data * gain, minlength=P.shape[0]).reshape(-1, A)
    return LearningProblem("K-RL", world.mdp, r, model.reward[world.base_state], obs,
                           segment=world.progress.copy(), info=_region_info(model, regions))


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


# --- what a grid method is built from (the registry of the methods is hirl.registry) ------

@dataclass(frozen=True, eq=False)
class GridInputs:
    """What a grid method's learning problem is built from, in one replication.

    model : the task's :class:`GridModel`; demos : its demonstrations; cells : the
    sub-goal regions (:func:`grid_subgoal_regions`, or snapped cells), needed by
    the segmented methods (:func:`hirl.registry.segmented`) only; goals : the task's true goals (the Oracle's
    segmentation); window : the sliding window's; seed : the SVMs' random state.
    """

    model: GridModel
    demos: Demonstrations
    cells: object = None
    goals: tuple = ()
    window: int = 2
    seed: int = 0
