"""The paper's methods on continuous domains (acrobot, parking), on a discretized model.

Every method of :mod:`hirl.methods` is rebuilt here for a *batch domain* (the
protocol of :mod:`hirl.discretize`): the learners act on the tabular model
estimated from the simulator (:func:`hirl.discretize.estimate_model`), and every
policy is scored by rollouts in the real simulator
(:class:`hirl.discretize.RolloutEvaluator`), so a learning curve reports what
the policy really achieves. The methods follow the grid-world definitions:

``RL``             the natural reward: the task's success reward on the model,
                   ``R[cell, a] = P(success | cell, a)``. (The paper's "squared
                   distance to the goal" for continuous tasks is not used: the
                   paper's own acrobot and parking tasks pay 1 on success, and
                   their Table 1 Max values are success rates; a shaped distance
                   would be a different baseline from the one the curves score.)
``IRL``            causal MaxEnt IRL over cells (one indicator per world state,
                   L2 0.1), demonstrations mapped to cells; Q-learning on it.
``TSC+Endpoints``  the augmented state (cell, progress) with the reward
                   ``-||f(centre) - mu_j||^2`` to the next sub-goal ``j`` (the last
                   one is the demonstrations' mean final feature vector).
``HIRL``           causal MaxEnt over (cell, learned progress), one reward per cell
                   and progress value (local features); ``HIRL [f; v]`` the
                   paper's ``f^T theta_f + v^T theta_s``.
``Oracle``         HIRL with a known segmentation (a domain-supplied region test).
``SVM (linear)``, ``SVM (RBF)``
                   direct policy learning: scikit-learn ``SVC`` from the
                   demonstrated (features of the state -> action), standardized
                   features, acting on the *continuous* state in the simulator.

Sub-goal regions on cells: ``in_region[i, cell]`` is whether sub-goal ``i``
(a TSC region, tested in feature space) contains the features of the cell's
centre. A region that contains no centre would never advance the progress, so
it is given the one cell whose centre is nearest to its mean (Mahalanobis
distance), the continuous analogue of the grid's snapping. The last region is
the absorbing success state: the demonstrations' common end point is the
task's goal, and TSC never marks a transition at the last step.

Demonstrated transitions of probability 0 under the estimated model (a cell
sampled 16 times need not have produced the demonstrated next cell) make
MaxEnt's likelihood -inf. The IRL model therefore adds the demonstrations' own
transitions to the model's sample counts (they are real transitions of the same
simulator: more data, not a different model). The Q-learners all act on the
plain estimated model, so every method is scored in the same world and the
demonstrations inform only the rewards. Skipping those steps instead would drop
exactly the transitions the model misses, often the demonstration's decisive
ones (the last swing over the bar).

IRL horizon and discount: the IRL model has the learner's discount and a finite
horizon ``irl_horizon`` (longer than every demonstration); an infinite-horizon
discounted fit solves a sparse linear system per soft policy iteration, which on
thousands of aggregated cells costs minutes per fit.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Any, Callable

import numpy as np
import scipy.sparse as sp

from .augment import augment_mdp, by_progress, region_advance  # region_advance re-exported: Algorithm 3 on cells
from .domains.acrobot import env as _ac, expert as _ac_expert, features as _ac_features
from .domains.pinball import env as _pb, expert as _pb_expert, features as _pb_features
from .discretize import EstimatedModel, RolloutEvaluator, UniformDiscretizer, estimate_model
from .experiments import ExperimentResult, QLearningSettings
from .irl import MaxEntIRL, fold_absorbing, local_features, one_hot_states, progress_features
from .mdp import TabularMDP
from .rl import q_learning
from .segmentation import TransitionStateClustering
from .streams import EVALUATION, MODEL, sub_seed
from .validation import check_epsilon, check_real

__all__ = [
    "CONTINUOUS_METHODS", "ContinuousSetup", "ContinuousProblem", "demo_cells",
    "with_demonstrations", "subgoal_regions", "region_advance", "learned_regions",
    "rl_problem", "distance_problem", "irl_problem", "tile_base_features", "tsc_endpoints_problem", "hirl_problem",
    "svm_problem",
    "cell_clone_policy", "rollout_policy", "run_problem", "planned_success", "pool_model_replications", "IRL_L2", "SVM_C_GRID",
    "RewardInputs", "success_problem", "oracle_problem",
    "SIMULATED_METHODS", "SimulatedLearner", "SimulatedExperiment", "pool_simulator_replications",
    "learner_tables", "reward_returns", "on_step_grid", "checked_steps", "compiled_domain",
    "coarsest_planning_grid", "acrobot_setup", "pinball_setup",
]

CONTINUOUS_METHODS = ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL", "HIRL [f; v]", "Oracle",
                      "SVM (linear)", "SVM (RBF)"]
IRL_L2 = 0.1


@dataclass(frozen=True, eq=False)
class ContinuousSetup:
    """A continuous domain and the choices that make it tabular.

    domain : a batch domain (:mod:`hirl.discretize` protocol).
    discretizer : the cells of :func:`estimate_model`.
    demonstrate : ``(n, seed) -> list`` of demonstrations with ``states`` (T+1, D),
        ``actions`` (T,) and ``success`` (a module-level function, for joblib).
    featurize : ``states (n, D) -> (n, p)`` features for TSC, the sub-goal tests,
        TSC+Endpoints and the SVMs.
    samples_per_cell : samples per cell and action of the model.
    known_regions : optional ``centre states (C, D) -> (k, C) bool``: the a-priori
        known sub-goals (the Oracle); the success state is appended as the last.
    tsc_kwargs : keyword arguments of :class:`TransitionStateClustering`.
    irl_horizon : finite horizon of the IRL model [steps] (raised to the longest
        demonstration when that is longer).
    """

    name: str
    domain: Any
    discretizer: UniformDiscretizer
    demonstrate: Callable
    featurize: Callable
    samples_per_cell: int = 16
    known_regions: Callable | None = None
    tsc_kwargs: dict = field(default_factory=dict)
    irl_horizon: int = 200

    def __post_init__(self):
        for name in ("samples_per_cell", "irl_horizon"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        if not isinstance(self.discretizer, UniformDiscretizer):
            raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(self.discretizer).__name__}")
        for name in ("reset_batch", "step_batch", "coordinates", "from_coordinates"):
            if not hasattr(self.domain, name):
                raise TypeError(f"domain lacks {name!r}: it must follow the batch-domain protocol")

    def centre_states(self) -> np.ndarray:
        """(C, D) a state at the centre of every cell."""
        return np.asarray(self.domain.from_coordinates(self.discretizer.centers()))

    def centre_features(self) -> np.ndarray:
        return np.asarray(self.featurize(self.centre_states()), dtype=np.float64)


@dataclass(eq=False)
class ContinuousProblem:
    """What one method hands to the learner and the evaluator.

    mdp : world MDP the Q-learner acts in (the estimated model, possibly augmented).
    reward : (W, A) learner's reward. observation : (W,) Q-table row of each world state.
    eval_observation : None or (k+1, C) Q-table row per (progress, cell) for the rollouts.
    advance : None or (k+1, C) progress after entering a cell (Algorithm 3 on cells).
    policy : for methods without RL, a callable ``states (n, D) -> actions (n,)``.
    """

    method: str
    mdp: TabularMDP | None
    reward: np.ndarray | None
    observation: np.ndarray | None
    eval_observation: np.ndarray | None = None
    advance: np.ndarray | None = None
    policy: Callable | None = None
    info: dict = field(default_factory=dict)


# --- demonstrations on the model ---------------------------------------------------

def _check_demos(demos):
    if len(demos) == 0:
        raise ValueError("at least one demonstration is needed")
    for i, d in enumerate(demos):
        s, a = np.asarray(d.states), np.asarray(d.actions)
        if s.ndim != 2 or a.ndim != 1 or s.shape[0] != a.shape[0] + 1:
            raise ValueError(f"demonstration {i} must have states (T+1, D) and actions (T,), "
                             f"got {s.shape} and {a.shape}")
        if a.size == 0:
            raise ValueError(f"demonstration {i} has no steps")


def demo_cells(model: EstimatedModel, domain, demos) -> tuple[np.ndarray, np.ndarray]:
    """Demonstrations as model states: (N, T+1) and actions (N, T), -1 padded.

    States map to their cells; the last state of a successful demonstration is the
    absorbing success state (the model's end of the episode).
    """
    _check_demos(demos)
    N, T = len(demos), max(len(d.actions) for d in demos)
    st = np.full((N, T + 1), -1, dtype=np.int64)
    ac = np.full((N, T), -1, dtype=np.int64)
    disc = model.discretizer
    for i, d in enumerate(demos):
        c = disc.transform(domain.coordinates(np.asarray(d.states)))
        if d.success:
            c[-1] = model.success_state
        st[i, : c.size] = c
        ac[i, : len(d.actions)] = np.asarray(d.actions, dtype=np.int64)
    return st, ac


def with_demonstrations(model: EstimatedModel, states, actions) -> TabularMDP:
    """The model's MDP with the demonstrated transitions added to its sample counts.

    Row ``(cell, a)`` had ``n`` valid samples (``model.valid_samples``); its counts
    ``n P(.|cell, a)`` get one count per demonstrated ``(cell, a) -> s'`` and are
    renormalised. A cell without valid samples takes the demonstrations' counts alone.
    """
    mdp = model.mdp
    A, W = mdp.n_actions, mdp.n_states
    st, ac = np.asarray(states), np.asarray(actions)
    if st.ndim != 2 or ac.ndim != 2 or st.shape[1] != ac.shape[1] + 1 or st.shape[0] != ac.shape[0]:
        raise ValueError(f"states (N, T+1) and actions (N, T) expected, got {st.shape} and {ac.shape}")
    ok = ac >= 0
    s, a, s2 = st[:, :-1][ok], ac[ok], st[:, 1:][ok]
    if np.any((s < 0) | (s >= W) | (s2 < 0) | (s2 >= W)) or np.any(a >= A):
        raise ValueError("demonstrated states or actions lie outside the model")
    n = np.zeros(W)
    n[: model.n_cells] = model.valid_samples
    n[model.n_cells:] = 1.0
    rows = np.repeat(np.arange(W * A), np.diff(mdp.P.indptr))
    weight = n[rows // A]
    counts = sp.csr_array((mdp.P.data * weight, mdp.P.indices, mdp.P.indptr), shape=mdp.P.shape)
    demo = sp.csr_array((np.ones(s.size), (s * A + a, s2)), shape=mdp.P.shape)
    total = sp.csr_array(counts + demo)
    total.eliminate_zeros()
    sums = np.asarray(total.sum(axis=1)).ravel()
    empty = sums == 0
    if np.any(empty):  # only rows of unreachable cells never demonstrated: keep the model's row
        total = sp.csr_array(total + sp.csr_array(mdp.P * empty[:, None]))
        sums = np.asarray(total.sum(axis=1)).ravel()
    total = sp.csr_array(sp.diags_array(1.0 / sums) @ total)
    return TabularMDP.create(total, mdp.initial, mdp.horizon, mdp.discount, mdp.terminal, n_actions=A)


# --- sub-goal regions on cells -------------------------------------------------------

def subgoal_regions(subgoals, centre_features, subgoal_cells=None) -> np.ndarray:
    """(k, C) bool cell regions of the sub-goals (objects with ``contains`` and ``mahalanobis``).

    Cell ``c`` lies in region ``i`` when sub-goal ``i`` contains the features of the
    cell's centre, or when ``subgoal_cells[i]`` (the cells of the sub-goal's own
    transition states) lists it: the cells where the demonstrations entered a sub-goal
    must count as entering it, or Algorithm 3 on the demonstrations' cells would not
    advance where TSC says they did. A region still empty gets the cell whose centre
    is nearest to its mean (Mahalanobis distance).
    """
    F = np.asarray(centre_features, dtype=np.float64)
    if F.ndim != 2:
        raise ValueError(f"centre features must be (C, p), got shape {F.shape}")
    if subgoal_cells is not None and len(subgoal_cells) != len(subgoals):
        raise ValueError(f"subgoal_cells must list cells for each of the {len(subgoals)} sub-goals")
    R = np.zeros((len(subgoals), F.shape[0]), dtype=bool)
    for i, g in enumerate(subgoals):
        R[i] = np.asarray(g.contains(F), dtype=bool)
        if subgoal_cells is not None:
            c = np.asarray(subgoal_cells[i], dtype=np.int64)
            if c.size and (c.min() < 0 or c.max() >= F.shape[0]):
                raise ValueError(f"subgoal_cells[{i}] holds cells outside [0, {F.shape[0]})")
            R[i, c] = True
        if not R[i].any():
            R[i, int(np.argmin(g.mahalanobis(F)))] = True
    return R


def _with_success(model: EstimatedModel, cell_regions) -> np.ndarray:
    """(k + 1, C + 2) regions on the model's states, the success state appended last."""
    R = np.asarray(cell_regions, dtype=bool)
    if R.ndim != 2 or R.shape[1] != model.n_cells:
        raise ValueError(f"cell regions must have shape (k, {model.n_cells}), got {R.shape}")
    out = np.zeros((R.shape[0] + 1, model.mdp.n_states), dtype=bool)
    out[:-1, : model.n_cells] = R
    out[-1, model.success_state] = True
    return out


def learned_regions(setup: ContinuousSetup, demos, random_state=None):
    """TSC on the demonstrations' features; returns (estimator, (k, C) cell regions, centres).

    ``centres`` lists the sub-goal means in feature space and, last, the mean final
    feature vector of the demonstrations (the common end point).
    """
    X = [np.asarray(setup.featurize(np.asarray(d.states)), dtype=np.float64) for d in demos]
    kw = dict(setup.tsc_kwargs)
    kw.setdefault("random_state", random_state)
    tsc = TransitionStateClustering(**kw).fit(X)
    cells = [[] for _ in tsc.subgoals_]
    for (i, t), j in zip(tsc.transitions_, tsc.transition_subgoal_):
        if j >= 0:
            s = np.asarray(demos[i].states)[int(t)][None]
            cells[j].append(int(setup.discretizer.transform(setup.domain.coordinates(s))[0]))
    R = subgoal_regions(tsc.subgoals_, setup.centre_features(), cells)
    centres = [g.mean for g in tsc.subgoals_] + [np.mean([x[-1] for x in X], axis=0)]
    return tsc, R, centres


# --- the methods ----------------------------------------------------------------------

def rl_problem(model: EstimatedModel) -> ContinuousProblem:
    W = model.mdp.n_states
    return ContinuousProblem("RL", model.mdp, model.reward, np.arange(W))


def _irl_mdp(model, states, actions, discount, horizon):
    return with_demonstrations(model, states, actions).with_horizon(int(horizon), float(discount))


ENDS = ("absorbing", "zero", "worst_failure")
# how each end model is fitted: hirl.irl's ends, and whether the failure's reward is pinned
_FIT_ENDS = {"zero": ("zero", False), "absorbing": ("absorbing", False), "worst_failure": ("absorbing", True)}


def _check_base(model: EstimatedModel, base_features):
    """(W, d) base features of the model's states, the two outcomes' indicators last."""
    W = model.mdp.n_states
    if base_features is None:
        return one_hot_states(W)
    F = sp.csr_array(base_features, dtype=np.float64) if sp.issparse(base_features) else sp.csr_array(
        np.asarray(base_features, dtype=np.float64))
    if F.shape[0] != W or F.shape[1] < 3:
        raise ValueError(f"base_features must have shape ({W}, d) with d >= 3 (the cells' features, "
                         f"then the success and failure indicators: hirl.irl.cell_features), got {F.shape}")
    return F


def tile_base_features(discretizer: UniformDiscretizer, *, n_tilings: int = 8, coarsen: int = 2):
    """Base features that generalise across cells: tile coding of the cells' centres.

    ``n_tilings`` offset copies (:class:`hirl.linear_q.TileFeatures`) of a grid ``coarsen``
    times coarser than ``discretizer`` in every dimension (at least one bin each), so a
    tile spans about ``coarsen`` cells per dimension and the reward of a cell the
    demonstrations never visit comes from its neighbours'. Returns the sparse
    ``(C + 2, d + 2)`` matrix of :func:`hirl.irl.cell_features` (the success and failure
    indicators last), for ``base_features`` of :func:`irl_problem` and :func:`hirl_problem`.
    """
    from .irl import cell_features
    from .linear_q import TileFeatures

    if not isinstance(discretizer, UniformDiscretizer):
        raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(discretizer).__name__}")
    if isinstance(coarsen, bool) or int(coarsen) != coarsen or coarsen < 1:
        raise ValueError(f"coarsen must be a positive integer, got {coarsen!r}")
    bins = np.maximum(1, np.asarray(discretizer.bins) // int(coarsen))
    coarse = UniformDiscretizer(discretizer.low, discretizer.high, bins, periodic=discretizer.periodic)
    return cell_features(discretizer.centers(), TileFeatures(coarse, n_tilings))


def _payoffs(info: dict, r_state: np.ndarray, discount: float, success_states, failure_states):
    """What a learner that pays outcomes on the step that ends the episode must be paid
    to treat them as the model does: ``gamma u`` with ``u = r / (1 - gamma)``."""
    g = float(discount)
    u = r_state / (1.0 - g)
    info["success_reward"] = float(g * u[success_states].mean())
    info["failure_reward"] = float(g * u[failure_states].mean())


def _learner_reward(mdp: TabularMDP, r_state: np.ndarray, discount: float, ends: str) -> np.ndarray:
    r = np.repeat(np.asarray(r_state, dtype=np.float64)[:, None], mdp.n_actions, axis=1)
    return fold_absorbing(mdp, r, float(discount)) if ends == "absorbing" else r


def _fit_tol(tol) -> dict:
    """MaxEntIRL's L-BFGS gtol if one is given (None: the estimator's default, 1e-6)."""
    if tol is None:
        return {}
    return {"tol": check_real("fit tolerance (tol)", tol, low=0.0, low_open=True)}


def irl_problem(model: EstimatedModel, states, actions, discount: float, horizon: int, *,
                ends: str = "zero", base_features=None, tol: float | None = None) -> ContinuousProblem:
    """Causal MaxEnt IRL over the model's states.

    ``base_features`` (W, d): None is one indicator per state (the default); any other
    matrix ends with the success and failure indicators (:func:`hirl.irl.cell_features`).
    ``ends="absorbing"``: success and failure are absorbing outcomes whose rewards the
    fit learns, and the learner's reward is :func:`hirl.irl.fold_absorbing` of it
    (``info`` holds the per-step ``step_reward`` (W,) and the ``success_reward`` and
    ``failure_reward`` a simulator learner pays on the step that ends the episode);
    ``ends="zero"`` (default): both are worth 0. ``ends="worst_failure"``: as
    "absorbing", but the failure's reward is not learned: it pays, forever, the lowest
    reward the fit gives any non-terminal state (:class:`hirl.irl.MaxEntIRL`
    ``failure_states``), since a never-demonstrated crash is identified only by the
    crash chances the estimated model gives the demonstrated actions. The default stays
    "zero" because on parking (demonstration seed 0) "absorbing" planned no better:
    the failure's learned reward came out positive (demonstrated actions that the
    estimated model says may crash make crashing look chosen), and every learned
    reward's optimum crashed. On development demonstration seeds 1-5
    (``benchmarks/parking_reward_dev.py``) the learned failure came out negative on
    every seed, "absorbing" planned best of the three end models and "worst_failure"
    mostly hovered (its success is worth less than driving on among the high-reward
    cells once crashing is no way out).
    """
    if ends not in ENDS:
        raise ValueError(f"ends must be one of {ENDS}, got {ends!r}")
    F = _check_base(model, base_features)
    mdp = _irl_mdp(model, states, actions, discount, horizon)
    fit_ends, pin = _FIT_ENDS[ends]
    est = MaxEntIRL(variant="causal", l2=IRL_L2, ends=fit_ends, failure_states=[model.failure_state] if pin else None,
                    **_fit_tol(tol)).fit(mdp, F, states, actions)
    r_state = np.asarray(est.reward_, dtype=np.float64)
    info = {"n_iter": est.n_iter_, "log_likelihood": est.log_likelihood_, "ends": ends,
            "step_reward": r_state, "success_reward": 0.0, "failure_reward": 0.0}
    if fit_ends == "absorbing":
        _payoffs(info, r_state, discount, [model.success_state], [model.failure_state])
    r = _learner_reward(model.mdp, r_state, discount, fit_ends)
    return ContinuousProblem("IRL", model.mdp, r, np.arange(mdp.n_states), info=info)


def _augmented_world(model: EstimatedModel, regions):
    """The learner's world (cell, progress) and the rollouts' observation and advance."""
    world = augment_mdp(model.mdp, regions, terminal_on_completion=True)
    W, C = model.mdp.n_states, model.n_cells
    k1 = regions.shape[0] + 1
    eval_obs = np.arange(k1)[:, None] * W + np.arange(C)[None, :]
    return world, eval_obs, region_advance(regions[:, :C])


def hirl_problem(model: EstimatedModel, states, actions, cell_regions, discount: float, horizon: int,
                 features: str = "local", name: str | None = None, *, ends: str = "zero",
                 base_features=None, tol: float | None = None) -> ContinuousProblem:
    """MaxEnt IRL over (model state, progress) with the regions ``cell_regions`` (k, C)
    followed by the success state.

    ``features``: "local" (one copy of the cells' features per progress value) or
    "progress" (the paper's ``[f; v]``), built from ``base_features`` (as
    :func:`irl_problem`). The outcomes' features are shared by every progress value
    and carry no progress bit: a crash is a crash, and parking is parking, whatever the
    progress (the simulator's learner pays one success and one failure reward).
    ``ends`` as :func:`irl_problem`.
    """
    if features not in ("local", "progress"):
        raise ValueError(f"features must be 'local' or 'progress', got {features!r}")
    if ends not in ENDS:
        raise ValueError(f"ends must be one of {ENDS}, got {ends!r}")
    regions = _with_success(model, cell_regions)
    Fb = _check_base(model, base_features)
    base = _irl_mdp(model, states, actions, discount, horizon)
    caug = augment_mdp(base, regions, terminal_on_completion=True)
    aug_states = caug.lift_trajectories(states)
    build = local_features if features == "local" else progress_features
    is_cell = (caug.base_state < model.n_cells).astype(np.float64)
    F_cells = sp.diags_array(is_cell) @ sp.csr_array(build(caug, Fb[:, :-2]))
    F = sp.hstack([F_cells, Fb[:, -2:][caug.base_state]], format="csr")
    fit_ends, pin = _FIT_ENDS[ends]
    failures = np.flatnonzero(caug.base_state == model.failure_state) if pin else None
    est = MaxEntIRL(variant="causal", l2=IRL_L2, ends=fit_ends, failure_states=failures, **_fit_tol(tol)).fit(
        caug.mdp, F, aug_states, actions)
    world, eval_obs, adv = _augmented_world(model, regions)
    r_state = np.asarray(est.reward_, dtype=np.float64)   # same layout j * W + s
    info = {"k": int(regions.shape[0]), "n_iter": est.n_iter_, "region_sizes": regions.sum(axis=1).tolist(),
            "ends": ends, "step_reward": r_state, "success_reward": 0.0, "failure_reward": 0.0}
    if fit_ends == "absorbing":
        s = caug.base_state
        _payoffs(info, r_state, discount, np.flatnonzero(s == model.success_state),
                 np.flatnonzero(s == model.failure_state))
    r = _learner_reward(world.mdp, r_state, discount, fit_ends)
    name = name or ("HIRL" if features == "local" else "HIRL [f; v]")
    return ContinuousProblem(name, world.mdp, r, np.arange(world.mdp.n_states), eval_obs, adv, info=info)


def tsc_endpoints_problem(model: EstimatedModel, cell_regions, centres, centre_features, *,
                          ends: str = "zero", discount: float = 0.9) -> ContinuousProblem:
    """Reward ``-||f(centre) - mu_j||^2`` to the next sub-goal on (cell, progress).

    ``ends="absorbing"``: success is an absorbing outcome at its end point
    (distance 0, paid forever) and failure one that pays the worst distance of any cell
    forever, folded into the learner's reward with ``discount``
    (:func:`hirl.irl.fold_absorbing`); ``ends="zero"`` (default): both are worth 0, which
    makes crashing at once optimal for a reward that is negative everywhere.
    ``ends="worst_failure"`` is "absorbing" here: nothing is learned, and the failure
    already pays the worst cell's reward (``info["ends"]`` keeps the name asked for).
    """
    if ends not in ENDS:
        raise ValueError(f"ends must be one of {ENDS}, got {ends!r}")
    fit_ends = _FIT_ENDS[ends][0]
    regions = _with_success(model, cell_regions)
    k = regions.shape[0]
    mu = np.asarray(centres, dtype=np.float64)
    if mu.shape[0] != k:
        raise ValueError(f"{k} regions need {k} centres (the sub-goals and the end point), got {mu.shape[0]}")
    world, eval_obs, adv = _augmented_world(model, regions)
    W, C = model.mdp.n_states, model.n_cells
    F = np.asarray(centre_features, dtype=np.float64)
    s, j = world.base_state, world.progress
    r = np.zeros(world.mdp.n_states)
    cell = (s < C) & (j < k)
    r[cell] = -np.sum((F[s[cell]] - mu[j[cell]]) ** 2, axis=1)
    info = {"k": int(k), "ends": ends, "success_reward": 0.0, "failure_reward": 0.0}
    if fit_ends == "absorbing":
        r[s == model.failure_state] = r[cell].min()
        _payoffs(info, r, discount, np.flatnonzero(s == model.success_state),
                 np.flatnonzero(s == model.failure_state))
    info["step_reward"] = r.copy()
    r = _learner_reward(world.mdp, r, discount, fit_ends)
    return ContinuousProblem("TSC+Endpoints", world.mdp, r, np.arange(world.mdp.n_states), eval_obs, adv,
                             info=info)


# The linear grid stops at 100: libsvm's linear kernel at C = 1000 takes minutes on
# non-separable demonstrations (32 s on 624 acrobot states, against 0.09 s at C = 100);
# the RBF kernel stays fast there.
SVM_C_GRID = {"linear": (0.01, 0.1, 1.0, 10.0, 100.0), "rbf": (0.01, 0.1, 1.0, 10.0, 100.0, 1000.0)}


def svm_problem(demos, featurize, kernel: str = "linear", C="cv", random_state=None, c_grid=None,
                n_folds: int = 5) -> ContinuousProblem:
    """Direct policy learning: ``SVC`` on standardized features of the demonstrated states.

    ``C`` is the SVM's regularization, a positive number or ``"cv"`` (default): chosen
    from the kernel's :data:`SVM_C_GRID` by the accuracy on held-out *demonstrations*
    (``GroupKFold``, at most 5 folds, needs at least 2 demonstrations), ties to the
    smaller C. A fixed ``C = 1`` underfits a closed-loop controller: on 5 noiseless
    parking demonstrations it copies 86% of the actions and never parks, where
    ``C = 100`` copies 99% and always parks, so the baseline would be a straw man.
    The chosen value is in ``info["C"]``. ``c_grid`` replaces the kernel's grid and
    ``n_folds`` the number of folds (the cost of the search is their product).
    """
    from sklearn.model_selection import GridSearchCV, GroupKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    if kernel not in ("linear", "rbf"):
        raise ValueError(f"kernel must be 'linear' or 'rbf', got {kernel!r}")
    _check_demos(demos)
    if isinstance(C, str):
        if C != "cv":
            raise ValueError(f"C must be a positive number or 'cv', got {C!r}")
        if len(demos) < 2:
            raise ValueError("C='cv' holds out whole demonstrations and needs at least 2; pass a number")
    elif isinstance(C, bool) or not np.isfinite(C) or C <= 0:
        raise ValueError(f"C must be a positive number or 'cv', got {C!r}")
    grid = SVM_C_GRID[kernel] if c_grid is None else tuple(float(c) for c in c_grid)
    if not grid or any(not np.isfinite(c) or c <= 0 for c in grid):
        raise ValueError(f"c_grid must be a non-empty sequence of positive numbers, got {c_grid!r}")
    if isinstance(n_folds, bool) or not isinstance(n_folds, (int, np.integer)) or n_folds < 2:
        raise ValueError(f"n_folds must be an integer >= 2, got {n_folds!r}")
    parts = [np.asarray(featurize(np.asarray(d.states)[:-1]), dtype=np.float64) for d in demos]
    X = np.vstack(parts)
    y = np.concatenate([np.asarray(d.actions, dtype=np.int64) for d in demos])
    groups = np.repeat(np.arange(len(parts)), [len(x) for x in parts])
    name = "SVM (linear)" if kernel == "linear" else "SVM (RBF)"
    if np.unique(y).size == 1:  # SVC needs two classes; the policy is then that action
        a0 = int(y[0])
        return ContinuousProblem(name, None, None, None, policy=_ConstantPolicy(a0))
    pipe = make_pipeline(StandardScaler(), SVC(kernel=kernel, random_state=random_state))
    if C == "cv":
        search = GridSearchCV(pipe, {"svc__C": list(grid)},
                              cv=GroupKFold(n_splits=min(int(n_folds), len(parts))),
                              scoring="accuracy", error_score=0.0)
        clf = search.fit(X, y, groups=groups).best_estimator_
    else:
        clf = pipe.set_params(svc__C=float(C)).fit(X, y)
    return ContinuousProblem(name, None, None, None, policy=_SVMPolicy(clf, featurize),
                             info={"C": float(clf.get_params()["svc__C"])})


def cell_clone_policy(demos, domain, discretizer: UniformDiscretizer, n_actions: int, default_action: int = 0,
                      ) -> tuple[np.ndarray, np.ndarray]:
    """A table policy copied from demonstrations: the most frequent demonstrated action per cell.

    The question it answers: can a *stationary policy over these cells* do what the
    demonstrator does? Ties go to the lowest action; cells no demonstration visits
    get ``default_action``. Returns ``(policy (C,) int, visits (C,) int)``, the
    policy in the form :meth:`hirl.discretize.RolloutEvaluator.rollout` takes.
    """
    _check_demos(demos)
    if isinstance(n_actions, bool) or int(n_actions) != n_actions or n_actions < 1:
        raise ValueError(f"n_actions must be a positive integer, got {n_actions!r}")
    if not 0 <= int(default_action) < n_actions:
        raise ValueError(f"default_action must lie in [0, {n_actions}), got {default_action!r}")
    C = discretizer.n_cells
    counts = np.zeros((C, int(n_actions)), dtype=np.int64)
    for i, d in enumerate(demos):
        a = np.asarray(d.actions)
        if a.dtype.kind not in "iu" or a.min() < 0 or a.max() >= n_actions:
            raise ValueError(f"demonstration {i} has actions outside [0, {n_actions})")
        cells = discretizer.transform(domain.coordinates(np.asarray(d.states)[:-1]))
        np.add.at(counts, (cells, a), 1)
    visits = counts.sum(axis=1)
    policy = counts.argmax(axis=1)
    policy[visits == 0] = int(default_action)
    return policy.astype(np.int64), visits


class _ConstantPolicy:
    def __init__(self, a):
        self.a = a

    def __call__(self, states):
        return np.full(len(states), self.a, dtype=np.int64)


class _SVMPolicy:
    def __init__(self, clf, featurize):
        self.clf, self.featurize = clf, featurize

    def __call__(self, states):
        return self.clf.predict(np.asarray(self.featurize(states), dtype=np.float64)).astype(np.int64)


def rollout_policy(domain, policy, *, episodes: int, seed: int, horizon: int | None = None) -> np.ndarray:
    """(episodes,) bool success of a state-feedback ``policy`` in the real simulator.

    Draws start states and noise exactly as :class:`RolloutEvaluator` does with the same
    ``seed`` (same starts; the same per-episode noise streams if the domain has them).
    """
    if isinstance(episodes, bool) or int(episodes) != episodes or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    T = int(domain.max_steps if horizon is None else horizon)
    rng = np.random.default_rng(int(seed))
    S = np.asarray(domain.reset_batch(int(episodes), rng)).copy()
    crn = hasattr(domain, "noise_streams")
    noise = domain.noise_streams(rng.integers(0, 2**63 - 1, size=int(episodes))) if crn else rng
    success = np.zeros(int(episodes), dtype=bool)
    alive = np.arange(int(episodes))
    for _ in range(T):
        if alive.size == 0:
            break
        a = np.asarray(policy(S[alive]), dtype=np.int64)
        if crn:
            st = noise[alive]
            nxt, ok, bad = domain.step_batch(S[alive], a, st)
            noise[alive] = st
        else:
            nxt, ok, bad = domain.step_batch(S[alive], a, noise)
        S[alive] = nxt
        ok = np.asarray(ok, dtype=bool)
        success[alive[ok]] = True
        alive = alive[~(ok | np.asarray(bad, dtype=bool))]
    return success


def run_problem(problem: ContinuousProblem, setup: ContinuousSetup, seed: int, settings: QLearningSettings,
                eval_episodes: int, eval_seed: int):
    """Learning curve (n_checks,) of one method: real-simulator success of the greedy policy."""
    checks = np.arange(settings.eval_every, settings.episodes + 1, settings.eval_every)
    if problem.policy is not None:
        v = rollout_policy(setup.domain, problem.policy, episodes=eval_episodes, seed=eval_seed).mean()
        return np.full(checks.size, v), checks, None
    ev = RolloutEvaluator(setup.domain, setup.discretizer, episodes=eval_episodes, seed=eval_seed,
                          observation=problem.eval_observation, advance=problem.advance)
    res = q_learning(problem.mdp, problem.reward, seeds=[seed], episodes=settings.episodes,
                     observation=problem.observation, epsilon=settings.epsilon,
                     learning_rate=settings.learning_rate, decay_n0=settings.decay_n0,
                     discount=settings.discount, eval_every=settings.eval_every, evaluator=ev)
    return res.curve[0], res.eval_episodes, res.steps[0]


def planned_success(problem: ContinuousProblem, setup: ContinuousSetup, discount: float, eval_episodes: int,
                    eval_seed: int, *, outcomes: bool = False):
    """Real-simulator success of the optimal policy of the problem's reward on its model.

    Value iteration with the learner's discount on the learner's world: what Q-learning
    would find if it converged, so a failure here is the reward's (or the model's), not
    the learner's (REPRODUCTION.md, section 7). With ``outcomes`` returns
    ``{"success", "failure", "timeout", "mean_steps"}`` (rates over the episodes, and the
    mean episode length) instead: whether a policy that does not succeed crashes or hovers.
    """
    from .mdp import value_iteration

    _, Q, _ = value_iteration(problem.mdp.with_horizon(None, float(discount)), problem.reward)
    L = int(problem.observation.max()) + 1
    if L != problem.mdp.n_states or np.any(problem.observation != np.arange(L)):
        raise ValueError("planning needs a fully observed problem (identity observation)")
    ev = RolloutEvaluator(setup.domain, setup.discretizer, episodes=eval_episodes, seed=eval_seed,
                          observation=problem.eval_observation, advance=problem.advance)
    if not outcomes:
        return float(ev(Q[None])[0])
    res = ev.rollout(Q.argmax(axis=1)[None])
    succ, fail = np.asarray(res.success[0], dtype=bool), np.asarray(res.failure[0], dtype=bool)
    return {"success": float(succ.mean()), "failure": float(fail.mean()),
            "timeout": float(np.mean(~succ & ~fail)), "mean_steps": float(np.mean(res.steps[0]))}


def coarsest_planning_grid(make_setup, candidate_bins, dev_seeds, *, discount: float, min_success: float,
                           eval_episodes: int, stop_at_first: bool = False):
    """The model grid of a continuous chapter: the coarsest candidate that plans the task well.

    For each candidate ``bins`` (coarsest first) and development replication ``d``, the
    model of ``make_setup(bins)`` is estimated with the replication's model seed
    (``sub_seed(d, 0)``, as the experiments draw it) and the optimal policy of the
    task's own reward on it is scored in the simulator (:func:`planned_success` on
    ``eval_episodes`` episodes of the replication's evaluation seed). A rule that looks
    only at the true reward. The chosen grid is the first whose mean over ``dev_seeds``
    reaches ``min_success``; if none does, the one with the highest mean.
    ``stop_at_first`` skips the candidates after the first qualifying one (their rows
    are then absent).

    Returns ``(bins, rows, qualified)``: the chosen bins (a tuple), one row
    ``[str(bins), n_cells, mean, worst]`` per candidate evaluated, and whether the
    chosen grid met ``min_success``.
    """
    cands = [tuple(int(b) for b in bins) for bins in candidate_bins]
    seeds = [int(d) for d in dev_seeds]
    if not cands or not seeds:
        raise ValueError("candidate_bins and dev_seeds must be non-empty")
    if not callable(make_setup):
        raise TypeError("make_setup must be a callable bins -> ContinuousSetup")
    if not 0.0 <= float(min_success) <= 1.0:
        raise ValueError(f"min_success must lie in [0, 1], got {min_success!r}")
    rows, chosen = [], None
    for bins in cands:
        s = make_setup(bins)
        plans = [planned_success(rl_problem(estimate_model(s.domain, s.discretizer,
                                                           samples_per_cell=s.samples_per_cell,
                                                           seed=sub_seed(d, MODEL))),
                                 s, discount, int(eval_episodes), sub_seed(d, EVALUATION)) for d in seeds]
        rows.append([str(bins), int(s.discretizer.n_cells), float(np.mean(plans)), float(np.min(plans))])
        if chosen is None and np.mean(plans) >= min_success:
            chosen = bins
            if stop_at_first:
                break
    if chosen is not None:
        return chosen, rows, True
    return cands[int(np.argmax([r[2] for r in rows]))], rows, False


# --- the methods' rewards, one registry ------------------------------------------------

@dataclass(frozen=True, eq=False)
class RewardInputs:
    """What a method's reward is built from, in one replication.

    setup, model : the domain and its estimated model; states, actions : the
    demonstrations as model cells (:func:`demo_cells`); discount, horizon : of MaxEnt
    (and of the absorbing ends); regions (k, C), centres : the learned sub-goal regions
    and their TSC centres (:func:`learned_regions`), needed by the segmented methods
    (:func:`hirl.registry.segmented`) only; distance : states -> distance to the goal, the ``RL`` baseline's
    (:func:`distance_problem`; None: ``RL`` is the success reward); ends : how the
    learned rewards (IRL, TSC+Endpoints, HIRL, Oracle) end an episode (:func:`irl_problem`);
    fit_tol : the MaxEnt fits' L-BFGS gtol (None: ``MaxEntIRL``'s default); demos, seed,
    svm_kwargs : the demonstrations themselves, the SVMs' random state and their keyword
    arguments per kernel ("linear", "rbf" -> :func:`svm_problem` options), for the SVM
    policies only.
    """

    setup: ContinuousSetup
    model: EstimatedModel
    states: Any
    actions: Any
    discount: float
    horizon: int
    regions: Any = None
    centres: Any = None
    distance: Callable | None = None
    ends: str = "zero"
    fit_tol: float | None = None
    demos: Any = None
    seed: int = 0
    svm_kwargs: Any = None


def success_problem(x: RewardInputs, method: str = "RL (success)") -> ContinuousProblem:
    """The task's success reward (1 on success, nothing else) on the model, named ``method``."""
    prob = rl_problem(x.model)
    prob.method = method
    return prob


def oracle_problem(x: RewardInputs) -> ContinuousProblem:
    """HIRL on the domain's known segmentation (``setup.known_regions``) instead of TSC's."""
    if x.setup.known_regions is None:
        raise ValueError(f"{x.setup.name} has no known segmentation for the Oracle")
    return hirl_problem(x.model, x.states, x.actions, x.setup.known_regions(x.setup.centre_states()), x.discount,
                        x.horizon, name="Oracle", ends=x.ends)


def pool_model_replications(name: str, results: list, methods, seeds) -> ExperimentResult:
    """The :func:`hirl.experiment.model_replication` results of ``seeds`` (in order) as one
    :class:`hirl.experiments.ExperimentResult`; ``optimum`` is 1, the largest success rate."""
    checks = results[0][1]
    curves = {m: np.vstack([r[0][m] for r in results]) for m in methods}
    info = {m: [r[2][m] for r in results] for m in methods}
    return ExperimentResult(name, curves, checks, np.asarray(seeds), 1.0, info, [r[3] for r in results])


# --- the methods with an in-simulator learner ---------------------------------------
# The rewards are built as above (on the estimated model: MaxEnt needs a finite MDP),
# but the policy is learned by linear Q-learning stepping the real simulator; the
# model only serves the fits and the planned-success check of every reward.

SIMULATED_METHODS = ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL", "Oracle",
                     "SVM (linear)", "SVM (RBF)"]


@dataclass(frozen=True, eq=False)
class SimulatedLearner:
    """Epsilon-greedy linear Q-learning in the simulator (:func:`hirl.linear_q.linear_q_learning`).

    features : the feature map over the compiled domain's coordinates.
    episodes, eval_every, eval_episodes : learning episodes per replication, the
        greedy policy scored every this many episodes on this many simulator episodes.
    epsilon, learning_rate, discount : the usual.
    trace_decay : lambda of Watkins's Q(lambda) (0: one-step Q-learning).
    name : how the chapter names it.
    steps, eval_every_steps : a budget in simulator steps per replication instead
        (``linear_q_learning(steps=...)``): whole episodes until the steps reach
        ``steps``, the greedy policy scored each time they reach a multiple of
        ``eval_every_steps`` and at the end (:meth:`check_budgets`); ``episodes`` is
        then only a cap (a run that reaches it first is warned about) and
        ``eval_every`` is unused.
    """

    features: Any
    episodes: int
    eval_every: int
    eval_episodes: int
    epsilon: float = 0.2
    learning_rate: float = 0.1
    discount: float = 0.99
    trace_decay: float = 0.0
    name: str = "linear Q-learning"
    steps: int | None = None
    eval_every_steps: int | None = None

    def __post_init__(self):
        for k in ("episodes", "eval_every", "eval_episodes", "steps", "eval_every_steps"):
            v = getattr(self, k)
            if v is None and k in ("steps", "eval_every_steps"):
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{k} must be a positive integer, got {v!r}")
        if (self.steps is None) != (self.eval_every_steps is None):
            raise ValueError("a steps budget needs both steps and eval_every_steps (or neither)")

    def check_budgets(self) -> np.ndarray | None:
        """The step budgets at which a steps-budget run is scored: every multiple of
        ``eval_every_steps`` below ``steps``, then ``steps`` (the schedule of
        :func:`hirl.linear_q.linear_q_learning`); None for an episode budget."""
        if self.steps is None:
            return None
        return np.array(list(range(self.eval_every_steps, self.steps, self.eval_every_steps)) + [self.steps],
                        dtype=np.int64)

    def run(self, domain, seeds, *, eval_seed: int, reward=None, success_reward: float = 1.0,
            failure_reward: float = 0.0, discretizer=None, advance=None, q_init: float = 0.0):
        """Learn with one independent learner per seed; returns the learner's result."""
        from .linear_q import linear_q_learning

        traces = {"trace_decay": float(self.trace_decay)} if self.trace_decay else {}
        if self.steps is not None:
            traces.update(steps=int(self.steps), eval_every_steps=int(self.eval_every_steps))
        return linear_q_learning(domain, self.features, seeds=seeds, episodes=int(self.episodes), reward=reward,
                                 success_reward=success_reward, failure_reward=failure_reward,
                                 discretizer=discretizer, advance=advance, epsilon=self.epsilon,
                                 learning_rate=self.learning_rate, discount=self.discount,
                                 eval_every=int(self.eval_every), eval_episodes=int(self.eval_episodes),
                                 eval_seed=int(eval_seed), q_init=float(q_init), **traces)


def checked_steps(result) -> np.ndarray:
    """(n_seeds, n_checks) simulator steps each learner had taken at each of its checks."""
    if getattr(result, "check_steps", None) is not None:
        # each seed's own count (with a steps budget, seeds check after different episodes;
        # with an episode budget this equals the sum below)
        return np.asarray(result.check_steps)
    cum = np.cumsum(np.asarray(result.steps), axis=1)
    return cum[:, np.asarray(result.eval_episodes) - 1]


def on_step_grid(curves, steps, grid) -> np.ndarray:
    """Curves read at step budgets: (n, len(grid)), the last check taken within each budget.

    ``curves`` and ``steps`` (n, n_checks) are the scores and the cumulative steps at the
    checks; a budget before a run's first check is NaN (nothing was measured yet).
    """
    Y, S = np.asarray(curves, dtype=np.float64), np.asarray(steps)
    g = np.asarray(grid)
    if Y.shape != S.shape or Y.ndim != 2:
        raise ValueError(f"curves and steps must both be (n, n_checks), got {Y.shape} and {S.shape}")
    if g.ndim != 1 or np.any(np.diff(g) <= 0):
        raise ValueError("grid must be an increasing 1-d sequence of step budgets")
    if np.any(np.diff(S, axis=1) < 0):
        raise ValueError("steps must be cumulative (non-decreasing along the checks)")
    out = np.full((Y.shape[0], g.size), np.nan)
    for i in range(Y.shape[0]):
        k = np.searchsorted(S[i], g, side="right") - 1
        ok = k >= 0
        out[i, ok] = Y[i, k[ok]]
    return out


def distance_problem(model: EstimatedModel, setup: ContinuousSetup, distance) -> ContinuousProblem:
    """The paper's RL reward for a continuous task: minus the squared distance to the goal.

    ``distance`` maps states (n, D) to their distance to the goal (>= 0; for the acrobot
    the height the tip lacks to the goal line, for pinball the ball's distance to the
    target's centre). A step from cell ``c`` pays ``-distance(centre_c)^2``; success
    and failure are terminal and pay nothing, so ending the episode stops the cost.
    The planner and the learners see this same reward on the model's cells.
    """
    d = np.asarray(distance(setup.centre_states()), dtype=np.float64)
    W, C = model.mdp.n_states, model.n_cells
    if d.shape != (C,) or not np.all(np.isfinite(d)) or np.any(d < 0):
        raise ValueError(f"distance must map the {C} cell centres to finite distances >= 0")
    r = np.zeros(W)
    r[:C] = -d ** 2
    return ContinuousProblem("RL", model.mdp, np.repeat(r[:, None], model.mdp.n_actions, axis=1), np.arange(W))


def learner_tables(problem: ContinuousProblem, model: EstimatedModel, discount: float):
    """What the in-simulator learner needs from a state-reward problem on the model.

    Returns ``(reward (P, C), success_reward, failure_reward, q_init, V)``: the reward of
    a step from (progress, cell); at the end of an episode the learner's target is that
    reward plus ``discount * V*(outcome state)``, where ``V*`` is the optimal value on the
    model (0 for a terminal outcome), so learner and planner value the outcomes alike;
    ``q_init`` is the optimistic initial value, the largest optimal value on the model
    (at least 0).
    """
    from .mdp import value_iteration

    R = np.asarray(problem.reward, dtype=np.float64)
    if R.ndim != 2 or not np.array_equal(R, np.repeat(R[:, :1], R.shape[1], axis=1)):
        raise ValueError("the in-simulator learner takes state rewards: every action of a state must pay the same")
    W, C = model.mdp.n_states, model.n_cells
    if R.shape[0] % W:
        raise ValueError(f"the reward has {R.shape[0]} states, not a multiple of the model's {W}")
    P = R.shape[0] // W
    V, _, _ = value_iteration(problem.mdp.with_horizon(None, float(discount)), R)
    Vp = by_progress(V, W)
    ends = []
    for s in (model.success_state, model.failure_state):
        v = float(discount) * Vp[:, s]
        if not np.allclose(v, v[0]):
            raise ValueError("the outcome's value differs between progress values; the learner pays one")
        ends.append(float(v[0]))
    return (np.ascontiguousarray(by_progress(R[:, 0], W)[:, :C]), ends[0], ends[1],
            max(0.0, float(V.max())), V)


def reward_returns(setup: ContinuousSetup, problem: ContinuousProblem, model: EstimatedModel, features, weights,
                   discount: float, *, episodes: int, seed: int) -> dict:
    """Does the learner fail to learn a reward, or does the reward pay something else in the simulator?

    Rolls out two greedy policies in the simulator on the same ``episodes`` episodes
    (start states and noise from ``seed``) and sums, along each episode, the
    problem's reward as the in-simulator learner is paid it (:func:`learner_tables`:
    the reward of (progress, cell) per step, the outcome's value on the step that
    ends the episode), discounted by ``discount``:

    - ``learned``: the learner's weights (P, F, A) over ``features``;
    - ``planned``: the optimal policy of the reward on the model (value iteration).

    If the learned policy earns more of the reward than the planned one while it
    succeeds less, the learner did its job: in the real dynamics the reward's optimum
    is not the task (e.g. the model's averaging forbids a behaviour the simulator
    allows). Returns ``{"learned_return", "planned_return", "learned_success",
    "planned_success", "learned_at_start", "planned_at_start"}``: means over the
    episodes, and the fraction of all steps each policy spends in a start cell (a
    cell one of the episodes starts in).
    """
    from .mdp import value_iteration

    R, r_s, r_f, _, _ = learner_tables(problem, model, discount)
    W = np.asarray(weights, dtype=np.float64)
    P, C = R.shape
    if W.shape != (P, features.n_features, setup.domain.n_actions):
        raise ValueError(f"weights must have shape ({P}, {features.n_features}, {setup.domain.n_actions}), "
                         f"got {W.shape}")
    _, Qp, _ = value_iteration(problem.mdp.with_horizon(None, float(discount)), problem.reward)
    obs = np.arange(C)[None, :] if problem.eval_observation is None else np.asarray(problem.eval_observation)
    adv = None if problem.advance is None else np.asarray(problem.advance)
    sim, disc = setup.domain, setup.discretizer
    out = {}
    for name in ("learned", "planned"):
        rng = np.random.default_rng(int(seed))
        S = sim.reset_batch(int(episodes), rng)
        n = S.shape[0]
        cells = disc.transform(sim.coordinates(S))
        starts = np.unique(cells)
        j = np.zeros(n, dtype=np.int64) if adv is None else adv[0, cells]
        ret, succ = np.zeros(n), np.zeros(n, dtype=bool)
        alive, g = np.ones(n, dtype=bool), 1.0
        at_start, steps = 0, 0
        for _ in range(int(sim.max_steps)):
            at_start += int(np.sum(alive & np.isin(cells, starts)))
            steps += int(alive.sum())
            if name == "learned":
                phi = features.transform(sim.coordinates(S))
                q = np.empty((n, W.shape[2]))
                for jj in np.unique(j):  # one product per progress value present
                    q[j == jj] = phi[j == jj] @ W[jj]
                a = q.argmax(axis=1)
            else:
                a = Qp[obs[j, cells]].argmax(axis=1)
            S, s_ok, s_fail = sim.step_batch(S, a.astype(np.int64), rng)
            ret += alive * g * (R[j, cells] + s_ok * r_s + s_fail * r_f)
            succ |= alive & s_ok
            alive &= ~(s_ok | s_fail)
            g *= float(discount)
            if not alive.any():
                break
            cells = disc.transform(sim.coordinates(S))
            if adv is not None:
                j = adv[j, cells]
        out[f"{name}_return"], out[f"{name}_success"] = float(ret.mean()), float(succ.mean())
        out[f"{name}_at_start"] = at_start / steps
    return out


@dataclass
class SimulatedExperiment:
    """What :func:`hirl.experiment.run_experiment` returns for a :class:`hirl.experiment.SimulatorTask`.

    curves[m], steps[m] : (n_seeds, n_checks) success and cumulative learner steps at
    every check (None for the SVMs, which do not learn by RL); final[m] : (n_seeds,)
    the last check's success (an SVM's only score); planned[m] : (n_seeds,) planned
    success of the method's reward; info[m] : per-seed dicts; demos : per-seed dicts.
    """

    name: str
    methods: list
    seeds: np.ndarray
    checks: np.ndarray
    curves: dict
    steps: dict
    final: dict
    planned: dict
    info: dict
    demos: list

    def on_steps(self, method: str, grid) -> np.ndarray:
        """(n_seeds, len(grid)) the method's success within each step budget (:func:`on_step_grid`)."""
        if self.curves.get(method) is None:
            raise ValueError(f"{method} has no learning curve")
        return on_step_grid(self.curves[method], self.steps[method], grid)


def pool_simulator_replications(name: str, learner: SimulatedLearner, results: list, methods,
                                seeds) -> SimulatedExperiment:
    """The :func:`hirl.experiment.simulator_replication` results of ``seeds`` (in order) as one
    :class:`SimulatedExperiment`."""
    learned = [m for m in methods if not m.startswith("SVM")]
    curves = {m: (np.vstack([r[0][m]["curve"] for r in results]) if m in learned else None) for m in methods}
    steps = {m: (np.vstack([r[0][m]["steps"] for r in results]) if m in learned else None) for m in methods}
    final = {m: np.array([r[0][m]["final"] for r in results]) for m in methods}
    planned = {m: np.array([r[0][m]["info"]["planned"] for r in results]) for m in learned}
    info = {m: [r[0][m]["info"] for r in results] for m in methods}
    checks = learner.check_budgets()
    if checks is None:
        checks = np.arange(learner.eval_every, learner.episodes + 1, learner.eval_every)
    return SimulatedExperiment(name, list(methods), np.asarray(seeds), checks, curves, steps, final, planned, info,
                               [r[1] for r in results])


def compiled_domain(simulator):
    """The :class:`hirl.simulated_rl.CompiledDomain` of a batch simulator that has one."""
    if isinstance(simulator, _ac.AcrobotSimulator):
        return _ac.acrobot_domain(simulator)
    from .domains.parking.env import ParkingSimulator
    from .domains.parking.env import parking_domain

    if isinstance(simulator, ParkingSimulator):
        return parking_domain(simulator)
    raise TypeError(f"no compiled domain for {type(simulator).__name__}")


# --- the setups of the acrobot and pinball chapters (their cells and features are the domains') ---

def acrobot_setup(bins=_ac_features.BINS, samples_per_cell: int = 16, noise: float = _ac.NOISE, irl_horizon: int = 200,
                  demo_epsilon: float = 0.3, tsc_kwargs=None):
    """The :class:`hirl.continuous.ContinuousSetup` of the acrobot chapter.

    Demonstrations are :func:`hirl.domains.acrobot.expert.demonstrations` with random-action rate ``demo_epsilon``
    (0.3, the authors' noisy expert, as in the grid chapters).
    """
    return ContinuousSetup("Acrobot", _ac.AcrobotSimulator(noise=noise), _ac_features.acrobot_discretizer(bins),
                           partial(_ac_expert.demonstrations, noise=noise, epsilon=check_epsilon(demo_epsilon)),
                           _ac_features.features,
                           samples_per_cell=samples_per_cell, known_regions=_ac_features.known_regions,
                           tsc_kwargs=dict(tsc_kwargs or {}), irl_horizon=irl_horizon)


def pinball_setup(bins=_pb_features.BINS, samples_per_cell: int = 8, noise: float = _pb.NOISE, irl_horizon: int = 200,
                  demo_epsilon: float = 0.3, max_steps: int = _pb.MAX_STEPS, tsc_kwargs=None,
                  velocity_box: float = _pb_features.VELOCITY_BOX):
    """The :class:`hirl.continuous.ContinuousSetup` of the pinball chapter.

    Demonstrations are :func:`hirl.domains.pinball.expert.demonstrations` (the planner) with random-action rate
    ``demo_epsilon`` (0.3, the authors' noisy expert, as in the other chapters).
    """
    return ContinuousSetup("Pinball", _pb.PinballSimulator(noise=noise, max_steps=max_steps),
                           _pb_features.pinball_discretizer(bins, velocity_box),
                           partial(_pb_expert.demonstrations, noise=noise, max_steps=max_steps,
                                   epsilon=check_epsilon(demo_epsilon)),
                           _pb_features.features, samples_per_cell=samples_per_cell, known_regions=None,
                           tsc_kwargs=dict(tsc_kwargs or {}), irl_horizon=irl_horizon)
