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
from .book import write_csv, write_json
from .demonstrations import grid_demonstrations
from .envs.gridworlds import make_domain
from .rl import check_learner_settings, evaluate_greedy, q_learning
from .stats import mean_ci
from .validation import check_array, check_int, check_real, check_seed

__all__ = ["QLearningSettings", "ExperimentResult", "run_method", "run_grid_experiment",
           "episodes_to_reach"]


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


def _grid_seed(domain: str, methods, seed: int, n_demos: int, settings: QLearningSettings,
               window: int, demo_epsilon: float, env_kwargs: dict):
    env = make_domain(domain, **env_kwargs)
    model = env.tabular_model()
    demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon,
                                rng=np.random.SeedSequence([seed, 1]), model=model)
    need_tsc = {"TSC+Endpoints", "HIRL", "HIRL [f; v]", "K-RL"} & set(methods)
    cells = None
    if need_tsc:
        _, centres = M.learned_subgoals(demos, random_state=seed)
        cells = M.grid_subgoal_cells(model, demos, centres)
    curves, info = {}, {}
    for m in methods:
        if m == "RL":
            prob = M.rl_problem(model)
        elif m == "IRL":
            prob = M.irl_problem(model, demos)
        elif m == "TSC+Endpoints":
            prob = M.tsc_endpoints_problem(model, cells)
        elif m == "HIRL":
            prob = M.hirl_problem(model, demos, cells)
        elif m == "HIRL [f; v]":
            prob = M.hirl_problem(model, demos, cells, features="progress")
        elif m == "Sliding window":
            prob = M.sliding_window_problem(model, window)
        elif m == "K-RL":
            prob = M.k_rl_problem(model, cells)
        elif m == "Oracle":
            prob = M.oracle_problem(model, demos, env.goals)
        elif m == "SVM (linear)":
            prob = M.svm_policy(model, demos, "linear", random_state=seed)
        elif m == "SVM (RBF)":
            prob = M.svm_policy(model, demos, "rbf", random_state=seed)
        curves[m], checks = run_method(prob, seed, settings)
        info[m] = {k: v for k, v in prob.info.items() if k != "theta"}
        if "subgoal_cells" in info[m]:
            info[m]["subgoal_rc"] = model.cells[info[m]["subgoal_cells"]].tolist()
    demo_info = {"lengths": demos.lengths.tolist(), "n_discarded": demos.n_discarded,
                 "paths": [f.astype(int).tolist() for f in demos.features]}
    return curves, checks, info, demo_info


def run_grid_experiment(domain: str, methods=None, n_seeds: int = 10, n_demos: int = 5,
                        settings: QLearningSettings | None = None, first_seed: int = 0,
                        window: int = 2, demo_epsilon: float = 0.3, n_jobs: int = 2,
                        progress: bool = True, **env_kwargs) -> ExperimentResult:
    """Run ``methods`` (default: all) on a grid domain over ``n_seeds`` seeds."""
    from joblib import Parallel, delayed
    from tqdm import tqdm  # text bars: readable in papermill's log and in a terminal

    from .mdp import value_iteration

    methods = list(M.METHODS if methods is None else methods)
    _check_common(n_seeds, n_demos, methods)
    make_domain(domain, **env_kwargs)  # an unknown domain or setting fails here, not in a worker
    check_seed("first_seed", first_seed)
    check_real("demo_epsilon", demo_epsilon, low=0.0, high=1.0)
    if check_int("n_jobs", n_jobs) == 0:
        raise ValueError("n_jobs must be a positive number of processes (or negative, joblib's 'all but'), got 0")
    settings = QLearningSettings() if settings is None else settings
    seeds = np.arange(first_seed, first_seed + n_seeds)
    jobs = (delayed(_grid_seed)(domain, methods, int(s), n_demos, settings, window, demo_epsilon,
                                env_kwargs) for s in seeds)
    out = Parallel(n_jobs=n_jobs, return_as="generator")(jobs)
    if progress:
        out = tqdm(out, total=n_seeds, desc=f"{domain}: seeds", leave=False)
    results = list(out)
    checks = results[0][1]
    curves = {m: np.vstack([r[0][m] for r in results]) for m in methods}
    info = {m: [r[2][m] for r in results] for m in methods}
    env = make_domain(domain, **env_kwargs)
    model = env.tabular_model()
    V, _, _ = value_iteration(model.mdp, model.reward)
    return ExperimentResult(domain, curves, checks, seeds, float(model.mdp.initial @ V[0]), info,
                            [r[3] for r in results])
