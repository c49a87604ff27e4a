"""The experiment runner: conditions x seeds -> learning curves, Max, AUC, intervals.

One *seed* is one independent replication of the whole pipeline: new
demonstrations, a new segmentation, new IRL fits and a new Q-learning run for
every method, so that the intervals cover the variability of the
demonstrations as well as that of the learner. Seeds are spread over the cores
with joblib; a seed's result depends only on its own number.

Metrics (paper Sec. VI-A): after every ``eval_every`` episodes the greedy policy
is evaluated exactly under the true reward. **Max** is the maximum of that curve
over the learning epoch; **AUC** is the sum of the curve values (the authors'
unnormalised sum, so it grows with the number of evaluations). Both are
computed per seed and reported as means with 95% t-intervals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import methods as M
from .augment import reachable_states
from .book import write_csv, write_json
from .domains.gridworld.expert import grid_demonstrations
from .domains.gridworld.worlds import make_domain
from .rl import check_learner_settings, evaluate_greedy, q_learning
from .runner import map_tasks
from .stats import mean_ci
from .streams import demonstration_rng
from .validation import check_array, check_int, check_real, check_seed

__all__ = ["QLearningSettings", "ExperimentResult", "run_method", "pool_grid_replications",
           "episodes_to_reach", "planned_success", "SUBGOAL_MODES", "subgoal_rows", "planned_rows",
           "PLANNED_HEADER", "record_grid_pipeline", "compare_region_rules", "RULES_HEADER", "RULE_CHOICES", "planned_policy", "planned_path",
           "snapping_rows", "SNAPPING_HEADER"]


@dataclass(frozen=True)
class QLearningSettings:
    """The learner's settings: the authors' epsilon, rate and discount.

    The authors decayed the rate as a0 (N0 + 1) / (N0 + (e + 1)^1.1) with N0 = 100;
    here that decay left Q-learning on the Maze far from converged after 4000
    episodes even on a reward whose optimal policy is right (the rate is 0.005
    by episode 1000), while a constant rate of 0.1 converged within 200. The
    constant rate is the default for every method alike; ``decay_n0=100``
    restores the authors' schedule.
    """

    episodes: int = 2000
    epsilon: float = 0.3
    learning_rate: float = 0.1
    decay_n0: float | None = None
    discount: float = 0.9
    eval_every: int = 10

    def __post_init__(self):
        for name in ("episodes", "eval_every"):
            check_int(name, getattr(self, name), low=1)
        check_learner_settings(self.epsilon, self.learning_rate, self.discount)
        if self.decay_n0 is not None:
            check_real("decay_n0", self.decay_n0, low=0.0)
        if self.eval_every > self.episodes:
            raise ValueError(f"eval_every={self.eval_every} exceeds episodes={self.episodes}")


def run_method(problem: M.LearningProblem, seed: int, settings: QLearningSettings):
    """Learning curve (n_evals,) and evaluation episodes of one method and seed."""
    checks = np.arange(settings.eval_every, settings.episodes + 1, settings.eval_every)
    if problem.policy is not None:
        # No learning: the fixed policy's value at every check.
        L = int(problem.observation.max()) + 1
        Q = np.zeros((1, L, problem.mdp.n_actions))
        Q[0, np.arange(L), problem.policy[:L]] = 1.0
        v = evaluate_greedy(problem.mdp, Q, problem.true_reward, problem.observation)[0]
        return np.full(checks.size, v), checks
    res = q_learning(problem.mdp, problem.reward, seeds=[seed], episodes=settings.episodes,
                     true_reward=problem.true_reward, observation=problem.observation,
                     epsilon=settings.epsilon, learning_rate=settings.learning_rate,
                     decay_n0=settings.decay_n0, discount=settings.discount,
                     eval_every=settings.eval_every, segment=problem.segment)
    return res.curve[0], res.eval_episodes


def episodes_to_reach(curve: np.ndarray, eval_episodes: np.ndarray, level: float) -> float:
    """First evaluation episode at which ``curve >= level`` (inf if never)."""
    curve = check_array("curve", curve, ndim=1, finite=False)
    check_array("eval_episodes", eval_episodes, shape=curve.shape)
    check_real("level", level)
    hit = np.flatnonzero(curve >= level)
    return float(eval_episodes[hit[0]]) if hit.size else np.inf


@dataclass
class ExperimentResult:
    """Curves and metrics of one experiment.

    curves : method -> (n_seeds, n_evals) expected true return of the greedy policy.
    eval_episodes : (n_evals,) episodes completed at each evaluation.
    seeds : (n_seeds,) seeds.
    optimum : the best achievable expected true return (value iteration).
    info : method -> list (one per seed) of what the method reported.
    """

    domain: str
    curves: dict
    eval_episodes: np.ndarray
    seeds: np.ndarray
    optimum: float
    info: dict = field(default_factory=dict)
    demos_info: list = field(default_factory=list)

    @property
    def methods(self) -> list[str]:
        return list(self.curves)

    def max_reward(self, method: str) -> np.ndarray:
        return self.curves[method].max(axis=1)

    def auc(self, method: str) -> np.ndarray:
        return self.curves[method].sum(axis=1)

    def metrics(self) -> dict:
        """method -> {"max": MeanCI, "auc": MeanCI} over seeds."""
        return {m: {"max": mean_ci(self.max_reward(m)), "auc": mean_ci(self.auc(m))}
                for m in self.methods}

    def episodes_to(self, method: str, level: float) -> np.ndarray:
        return np.array([episodes_to_reach(c, self.eval_episodes, level) for c in self.curves[method]])

    def write(self, prefix: str) -> None:
        """``<prefix>_curves.csv`` (mean and CI per method and check),
        ``<prefix>_metrics.csv`` (Max, AUC per method), ``<prefix>_seeds.json``.

        ``<prefix>_seeds.json`` holds the per-seed values: Max and AUC, and under
        ``"curves"`` each method's (n_seeds, n_evals) curve as a list of per-seed
        lists (evaluated at ``"eval_episodes"``), so that rules about convergence
        can be applied later without rerunning the experiment.
        """
        rows = []
        for m in self.methods:
            ci = mean_ci(self.curves[m])
            for e, a, lo, hi in zip(self.eval_episodes, ci.mean, ci.low, ci.high):
                rows.append([m, int(e), a, lo, hi])
        write_csv(f"{prefix}_curves.csv", ["method", "episode", "mean", "ci_low", "ci_high"], rows)
        met = self.metrics()
        write_csv(f"{prefix}_metrics.csv",
                  ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low",
                   "auc_ci_high", "n_seeds"],
                  [[m, v["max"].mean, v["max"].low, v["max"].high, v["auc"].mean, v["auc"].low,
                    v["auc"].high, v["max"].n] for m, v in met.items()])
        write_json(f"{prefix}_seeds.json", {
            "domain": self.domain, "seeds": self.seeds, "optimum": self.optimum,
            "eval_episodes": self.eval_episodes,
            "max": {m: self.max_reward(m) for m in self.methods},
            "auc": {m: self.auc(m) for m in self.methods},
            "curves": {m: np.asarray(self.curves[m], dtype=float) for m in self.methods},
            "info": self.info, "demonstrations": self.demos_info,
        })


def _check_common(n_seeds, n_demos, methods):
    if isinstance(n_seeds, bool) or int(n_seeds) != n_seeds or n_seeds < 1:
        raise ValueError(f"n_seeds must be a positive integer, got {n_seeds!r}")
    if isinstance(n_demos, bool) or int(n_demos) != n_demos or n_demos < 1:
        raise ValueError(f"n_demos must be a positive integer, got {n_demos!r}")
    unknown = [m for m in methods if m not in M.METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; choose from {M.METHODS}")


SUBGOAL_MODES = ("regions", "snapped")


def _rules_demos(domain: str, seed: int, n_demos: int, demo_epsilon: float):
    env = make_domain(domain)
    model = env.tabular_model()
    demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon,
                                rng=demonstration_rng(seed), model=model)
    return env, model, demos


def _rules_regions(domain: str, rules, seed: int, n_demos: int, demo_epsilon: float) -> dict:
    """Phase 1 (no IRL): each rule's regions, whether they hold the goals in order, and
    how the demonstrations' learned progress meets the goals."""
    env, model, demos = _rules_demos(domain, seed, n_demos, demo_epsilon)
    tsc, centres = M.learned_subgoals(demos, random_state=seed)
    out = {}
    for rule in rules:
        if rule == "true goals":
            R = M.single_cell_regions(model, [model.cell_index(g) for g in env.goals])
        elif rule == "snapped":
            R = M.single_cell_regions(model, M.grid_subgoal_cells(model, demos, centres))
        else:
            R = M.grid_subgoal_regions(model, demos, tsc, rule=rule)
        out[rule] = {"regions": R, "ok": bool(M.goals_in_order(model, R, env.goals)),
                     "sizes": [int(r.sum()) for r in M.region_cells(R)[:-1]], **M.progress_at_goals(model, demos, R)}
    return out


def _rules_fits(domain: str, regions: dict, ends_options, seed: int, n_demos: int, demo_epsilon: float) -> dict:
    """Phase 2: HIRL's reward for each rule's regions and each way of valuing the end;
    its planned success and where its planned episode ends."""
    env, model, demos = _rules_demos(domain, seed, n_demos, demo_epsilon)
    out = {}
    for rule, R in regions.items():
        for ends in ends_options:
            prob = M.hirl_problem(model, demos, R, ends=ends)
            # Where does the planned policy's most likely episode stop? At the world's end
            # (every goal collected), or at a learned progress value short of the sequence's
            # end (it stalls), or at the sequence's end with the world's task undone (skips).
            last = planned_path(prob)[-1]
            level = int(prob.observation[last] // model.n_cells)
            done = bool(prob.mdp.terminal[last])
            out[rule, ends] = (planned_success(prob), (not done) and level < len(R),
                               (not done) and level == len(R))
    return out


RULES_HEADER = ["domain", "rule", "ends", "goals_in_order", "advance_at_goals", "demos_complete", "planned",
                "planned_ci_low", "planned_ci_high", "optimum", "median_region_cells", "path_stalls",
                "path_skips", "n_seeds"]


RULE_CHOICES = M.REGION_RULES + ("snapped", "true goals")


def compare_region_rules(domains, rules=RULE_CHOICES, seeds=range(10), n_demos: int = 5,
                         demo_epsilon: float = 0.3, n_jobs: int = 2, ends=("zero",),
                         fit_if_in_order: float = 0.0, always_fit=("true goals",)) -> list[list]:
    """How each way of turning TSC's sub-goals into cells (:data:`hirl.methods.REGION_RULES`,
    ``"snapped"``, the authors' one cell per sub-goal, and ``"true goals"``, the Oracle's
    cells) serves HIRL, per domain and per way of valuing the sequence's end (``ends``,
    :func:`hirl.methods.hirl_problem`).

    One TSC fit per seed, shared by the rules (the same demonstrations and
    ``random_state`` as :func:`hirl.experiment.grid_replication`); per rule: the fraction of seeds
    whose regions contain every goal in order, the two fractions of
    :func:`hirl.methods.progress_at_goals` (means over seeds), the planned success of
    HIRL's reward (:func:`planned_success`, mean and 95% interval), the optimum of the
    task, the median region size (the end cell excluded), and the fractions of seeds
    whose planned policy's most likely episode (:func:`planned_path`) stalls (runs to
    the horizon at a learned progress value short of the sequence's end) or skips
    (completes the learned sequence, the world's task undone). No Q-learning: this is
    the segmentation -> reward link alone. Rows as :data:`RULES_HEADER`.

    The IRL fits are the cost. A rule whose regions hold the goals in order in fewer
    than ``fit_if_in_order`` of the seeds on some domain (a rule no choice by that
    threshold can pick) gets none, unless it is in ``always_fit``: its planned columns
    are NaN.
    """
    from .mdp import value_iteration

    rules, ends, always_fit = list(rules), list(ends), list(always_fit)
    bad = [r for r in rules + always_fit if r not in RULE_CHOICES]
    if bad or not rules:
        raise ValueError(f"unknown region rules {bad}; choose from {RULE_CHOICES}")
    bad = [e for e in ends if e not in ("zero", "absorbing")]
    if bad or not ends:
        raise ValueError(f"unknown ends {bad}; choose from ('zero', 'absorbing')")
    check_real("fit_if_in_order", fit_if_in_order, low=0.0, high=1.0)
    seeds = [check_seed("seed", s) for s in seeds]
    domains = list(domains)
    for d in domains:
        make_domain(d)
    _check_common(len(seeds), n_demos, [])
    jobs = [(d, s) for d in domains for s in seeds]
    phase1 = map_tasks(_rules_regions, [(d, rules, s, n_demos, demo_epsilon) for d, s in jobs], n_jobs=n_jobs)
    in_order = {r: min(np.mean([p[r]["ok"] for (d, _), p in zip(jobs, phase1) if d == dom]) for dom in domains)
                for r in rules}
    fitted = [r for r in rules if r in always_fit or in_order[r] >= fit_if_in_order]
    phase2 = map_tasks(_rules_fits, [(d, {r: p[r]["regions"] for r in fitted}, ends, s, n_demos, demo_epsilon)
                                     for (d, s), p in zip(jobs, phase1)], n_jobs=n_jobs)
    rows = []
    nan = float("nan")
    for a, d in enumerate(domains):
        model = make_domain(d).tabular_model()
        V, _, _ = value_iteration(model.mdp, model.reward)
        sl = slice(a * len(seeds), (a + 1) * len(seeds))
        per, fits = phase1[sl], phase2[sl]
        for rule, e in ((r, e) for r in rules for e in ends):
            sizes = [z for p in per for z in p[rule]["sizes"]]
            seg = [float(np.mean([p[rule][key] for p in per])) for key in ("ok", "advance_at_goals", "demos_complete")]
            if rule in fitted:
                ps = mean_ci(np.array([f[rule, e][0] for f in fits]))
                plan = [float(ps.mean), float(ps.low), float(ps.high)]
                path = [float(np.mean([f[rule, e][i] for f in fits])) for i in (1, 2)]
            else:
                plan, path = [nan] * 3, [nan] * 2
            rows.append([d, rule, e, *seg, *plan, float(model.mdp.initial @ V[0]),
                         float(np.median(sizes)) if sizes else nan, *path, len(seeds)])
    return rows


def planned_policy(problem: M.LearningProblem, discount: float = 0.9) -> np.ndarray:
    """(W,) the action of every world state under the policy optimal for the method's
    reward, planned on the model (value iteration with the learner's discount), one
    action per observation; for a method without a reward, its fixed policy."""
    from .mdp import value_iteration

    mdp = problem.mdp
    if problem.policy is not None:
        return problem.policy[problem.observation]
    _, Q, _ = value_iteration(mdp.with_horizon(None, discount), problem.reward)
    # The agent sees only its observation: states that look alike get one action,
    # the best for the observation on average (exact for observations that are
    # the state, as for every reward here but the RL baseline's cell view).
    Qs = np.asarray(Q[0] if np.ndim(Q) == 3 else Q)
    # Only reachable states speak for their observation (the product with a
    # learned progress holds combinations no episode can produce).
    live = reachable_states(mdp)
    L = int(problem.observation.max()) + 1
    Qo = np.zeros((L, mdp.n_actions))
    np.add.at(Qo, problem.observation[live], Qs[live])
    return np.argmax(Qo, axis=1)[problem.observation]


def planned_success(problem: M.LearningProblem, discount: float = 0.9) -> float:
    """The true return of the policy that is optimal for the method's reward, planned on
    the model (:func:`planned_policy`), scored exactly by the task's true reward
    (``hirl.mdp``). For a method without a reward (a fixed policy) it is that policy's
    true return."""
    from .mdp import expected_return

    mdp = problem.mdp
    pol = np.broadcast_to(planned_policy(problem, discount), (mdp.horizon, mdp.n_states))
    return float(expected_return(mdp, pol, problem.true_reward))


def planned_path(problem: M.LearningProblem, discount: float = 0.9) -> np.ndarray:
    """The most likely episode of the planned policy (:func:`planned_policy`): from the most
    likely start, each step to the most likely successor, until a terminal state or the
    horizon. Returns the world states visited (T,), so that a chapter can show where
    the learned progress advanced and where the policy stayed."""
    mdp = problem.mdp
    pi = planned_policy(problem, discount)
    s = int(np.argmax(mdp.initial))
    path = [s]
    A = mdp.n_actions
    for _ in range(mdp.horizon):
        if mdp.terminal[s]:
            break
        lo, hi = mdp.P.indptr[s * A + pi[s]], mdp.P.indptr[s * A + pi[s] + 1]
        s = int(mdp.P.indices[lo + np.argmax(mdp.P.data[lo:hi])])
        path.append(s)
    return np.array(path, dtype=np.int64)


def pool_grid_replications(domain: str, results: list, methods, seeds, env_kwargs: dict) -> ExperimentResult:
    """The :func:`hirl.experiment.grid_replication` results of ``seeds`` (in order) as one
    :class:`ExperimentResult`; its optimum is the true reward's value iteration."""
    from .mdp import value_iteration

    checks = results[0][1]
    curves = {m: np.vstack([r[0][m] for r in results]) for m in methods}
    info = {m: [r[2][m] for r in results] for m in methods}
    model = make_domain(domain, **env_kwargs).tabular_model()
    V, _, _ = value_iteration(model.mdp, model.reward)
    return ExperimentResult(domain, curves, checks, np.asarray(seeds), float(model.mdp.initial @ V[0]), info,
                            [r[3] for r in results])


# --- the pipeline's links, per seed (the grid chapters' tables) -------------------------

def subgoal_rows(result: ExperimentResult) -> list[list]:
    """Per seed: whether the learned regions contain every true goal in order, how many
    regions were kept (the common end included) and their sizes in cells."""
    return [[int(s), bool(d["goals_in_order"]), len(d["region_sizes"]), d["region_sizes"]]
            for s, d in zip(result.seeds, result.demos_info)]


def planned_rows(result: ExperimentResult, methods) -> list[list]:
    """Per method: mean planned success (:func:`planned_success`) over seeds with its 95%
    interval, beside the mean Max of its learning curves; the true reward's row is the
    optimum of the task (value iteration on the world's own state)."""
    rows = [["true reward (world state)", result.optimum, result.optimum, result.optimum, len(result.seeds),
             float("nan"), float("nan"), float("nan")]]
    for m in methods:
        ps = mean_ci(np.array([i["planned_success"] for i in result.info[m]]))
        mx = mean_ci(result.max_reward(m))
        rows.append([m, float(ps.mean), float(ps.low), float(ps.high), ps.n,
                     float(mx.mean), float(mx.low), float(mx.high)])
    return rows


PLANNED_HEADER = ["reward", "planned", "planned_ci_low", "planned_ci_high", "n_seeds",
                  "max", "max_ci_low", "max_ci_high"]


def record_grid_pipeline(prefix: str, result: ExperimentResult, methods) -> None:
    """One :func:`hirl.summary.record_pipeline` entry for a grid domain.

    ``competence`` is the Oracle's (Q-learning on the IRL reward over the cells and the
    true goals' progress): the learner shown a reward that knows the segmentation.
    ``final_success`` is the true return of each method's greedy policy at the last
    evaluation (goals collected minus step costs).
    """
    from .summary import record_pipeline

    ok = np.array([bool(d["goals_in_order"]) for d in result.demos_info], dtype=float)
    p = mean_ci(ok)   # a t-interval over the per-seed 0/1 outcomes, as for every other cell
    sub = {"mean": float(ok.mean()), "ci": [float(p.low), float(p.high)]}
    planned = {"true reward": float(result.optimum)}
    for m in methods:
        c = mean_ci(np.array([i["planned_success"] for i in result.info[m]]))
        planned[m] = {"mean": float(c.mean), "ci": [float(c.low), float(c.high)]}
    final = {}
    for m in methods:
        c = mean_ci(result.curves[m][:, -1])
        final[m] = {"mean": float(c.mean), "ci": [float(c.low), float(c.high)]}
    comp = dict(final["Oracle"]) if "Oracle" in final else None
    if comp is not None:
        comp["learner"] = ("tabular Q-learning (eps 0.3, rate 0.1, discount 0.9) on the Oracle's IRL "
                           "reward over (cell, true-goal progress)")
    record_pipeline(prefix, result.domain, subgoals=sub, planned_success=planned, competence=comp,
                    final_success=final)


SNAPPING_HEADER = ["domain", "sub-goals", "goals_in_order", "median_region_cells", "planned", "planned_ci_low",
                   "planned_ci_high", "max", "max_ci_low", "max_ci_high", "n_seeds"]


def snapping_rows(regions: ExperimentResult, snapped: ExperimentResult, method: str = "HIRL") -> list[list]:
    """The regions beside the authors' snapping (``subgoals="snapped"``), same seeds: per
    mode, the fraction of seeds whose sub-goals contain every goal in order, the median
    region size (end cell excluded), ``method``'s planned success and its Max (means and
    95% intervals). Both runs need ``planned=True``. Rows as :data:`SNAPPING_HEADER`."""
    if regions.domain != snapped.domain or not np.array_equal(regions.seeds, snapped.seeds):
        raise ValueError("the two runs must share their domain and seeds")
    rows = []
    for name, res in (("regions", regions), ("snapped", snapped)):
        ok = np.mean([bool(d["goals_in_order"]) for d in res.demos_info])
        sizes = [z for d in res.demos_info for z in d["region_sizes"][:-1]]
        ps = mean_ci(np.array([i["planned_success"] for i in res.info[method]]))
        mx = mean_ci(res.max_reward(method))
        rows.append([res.domain, name, float(ok), float(np.median(sizes)) if sizes else float("nan"),
                     float(ps.mean), float(ps.low), float(ps.high), float(mx.mean), float(mx.low),
                     float(mx.high), ps.n])
    return rows
