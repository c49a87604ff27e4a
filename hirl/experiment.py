"""One way to run an experiment: ``run_experiment(task, methods, seeds, settings)``.

Every experiment of the book has the same shape. A *task* names the domain and how a
replication is set up (the grid world and its demonstrator's noise, the continuous
domain and its estimated model, the parking condition); *methods* are the rewards (or
policies) compared; *seeds* are the independent replications; *settings*
(:class:`ExperimentSettings`) are what every experiment shares: demonstrations per
replication, the learner, where the work runs and whether each reward is also planned.

:func:`run_experiment` checks all four before any work starts, turns them into
independent jobs (one per replication, or one per parking condition, whose learners
share the condition's estimated model), runs the jobs through
:func:`hirl.runner.map_tasks` (local processes, or a ``dask.distributed`` cluster when
``settings.scheduler`` or ``$HIRL_DASK_SCHEDULER`` names one; the results are the same
bits either way) and pools them into the task's result type.

The tasks:

- :class:`GridTask`: a grid world (Maze, 2D-MP-1, 2D-MP-2), tabular Q-learning on the
  true model; returns :class:`hirl.experiments.ExperimentResult`.
- :class:`ModelTask`: a continuous domain (acrobot, pinball), tabular Q-learning on each
  replication's estimated model, scored in the simulator; returns
  :class:`hirl.experiments.ExperimentResult`.
- :class:`SimulatorTask`: a continuous domain with a learner that steps the simulator
  (:class:`hirl.continuous.SimulatedLearner`); returns
  :class:`hirl.continuous.SimulatedExperiment`.
- :class:`ParkingTask`: full parking replications (:func:`hirl.parking.replicate_parking`);
  returns :class:`hirl.parking.ParkingReplications`.
- :class:`ParkingConditions`: parking conditions (a sweep), each with the given learner
  seeds on one demonstration set and model (:func:`hirl.parking.run_parking_condition`);
  returns the list of :class:`hirl.parking.ParkingCondition`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from . import continuous as HC
from . import experiments as HE
from . import methods as M
from . import parking as PK
from . import registry
from .discretize import estimate_model
from .domains.gridworld.expert import grid_demonstrations
from .domains.gridworld.worlds import make_domain
from .runner import map_tasks
from .streams import DEMONSTRATIONS, EVALUATION, LEARNING, MODEL, demonstration_rng, sub_seed
from .validation import check_int, check_real, check_seeds

__all__ = ["ExperimentSettings", "run_experiment", "GridTask", "ModelTask", "SimulatorTask", "ParkingTask",
           "ParkingConditions", "grid_replication", "model_replication", "simulator_replication"]


# --- one replication of each kind: what a job runs -----------------------------------------
# Each draws everything from its own seed, builds every method through hirl.registry.build
# and learns; the tasks below only choose which of these runs, with what.

def grid_replication(domain: str, methods, seed: int, n_demos: int, settings: HE.QLearningSettings,
                     window: int, demo_epsilon: float, env_kwargs: dict, subgoals: str = "regions",
                     planned: bool = False):
    """One replication of a grid experiment (a :class:`hirl.experiment.GridTask` job):
    its demonstrations, TSC sub-goals, every method's problem and learner. Returns
    (curves, checks, info, demonstration info) for :func:`hirl.experiments.pool_grid_replications`."""
    env = make_domain(domain, **env_kwargs)
    model = env.tabular_model()
    demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon,
                                rng=demonstration_rng(seed), model=model)
    need_tsc = registry.segmented(methods)
    cells = None
    seg = {}
    if need_tsc:
        tsc, centres = M.learned_subgoals(demos, random_state=seed)
        if subgoals == "regions":
            cells = M.grid_subgoal_regions(model, demos, tsc)
        else:   # the authors' rule, an ablation: each centre snapped to one cell
            cells = M.single_cell_regions(model, M.grid_subgoal_cells(model, demos, centres))
        seg = {"goals_in_order": M.goals_in_order(model, cells, env.goals),
               "region_sizes": [int(r.sum()) for r in M.region_cells(cells)],
               "n_tsc_subgoals": len(tsc.subgoals_)}
    inputs = M.GridInputs(model, demos, cells, env.goals, window, seed)
    curves, info = {}, {}
    for m in methods:
        prob = registry.build(m, inputs)
        curves[m], checks = HE.run_method(prob, seed, settings)
        info[m] = {k: v for k, v in prob.info.items() if k != "theta"}
        if "subgoal_regions" in info[m]:
            info[m]["subgoal_rc"] = [model.cells[r].tolist() for r in info[m]["subgoal_regions"]]
        if planned:
            info[m]["planned_success"] = HE.planned_success(prob)
    demo_info = {"lengths": demos.lengths.tolist(), "n_discarded": demos.n_discarded,
                 "paths": [f.astype(int).tolist() for f in demos.features], **seg}
    return curves, checks, info, demo_info


def model_replication(setup: HC.ContinuousSetup, methods, seed: int, n_demos: int, settings: HE.QLearningSettings,
                      eval_episodes: int, plan: bool = False, distance=None):
    """One replication on the estimated model (a :class:`hirl.experiment.ModelTask` job).

    It draws its own demonstrations, estimates its own model, segments, fits every
    reward and runs one Q-learner per method; every ``settings.eval_every`` episodes the
    greedy policy is rolled out for ``eval_episodes`` episodes in the real simulator (the
    same start states and noise generator for every method of the replication). With
    ``plan`` every learned method's ``info`` also holds ``"planned"``, the
    :func:`hirl.continuous.planned_success` of its reward. With ``distance`` (states -> distance to the
    goal) ``RL`` is the paper's squared-distance reward (:func:`hirl.continuous.distance_problem`);
    ``RL (success)`` is always the success reward.
    """
    demos = setup.demonstrate(n_demos, sub_seed(seed, DEMONSTRATIONS))
    model = estimate_model(setup.domain, setup.discretizer, samples_per_cell=setup.samples_per_cell,
                           seed=sub_seed(seed, MODEL))
    states, actions = HC.demo_cells(model, setup.domain, demos)
    # the IRL horizon must hold every demonstration (noisy demonstrations can be long)
    g, H = settings.discount, max(setup.irl_horizon, max(len(d.actions) for d in demos))
    need_tsc = registry.segmented(methods)
    regions = centres = None
    if need_tsc:
        tsc, regions, centres = HC.learned_regions(setup, demos, random_state=seed)
    inputs = HC.RewardInputs(setup, model, states, actions, g, H, regions, centres, distance, demos=demos, seed=seed)
    curves, info, steps = {}, {}, {}
    for m in methods:
        prob = registry.build(m, inputs)
        curves[m], checks, st = HC.run_problem(prob, setup, seed, settings, eval_episodes, sub_seed(seed, EVALUATION))
        info[m] = dict(prob.info)
        if plan and prob.mdp is not None:
            info[m]["planned"] = HC.planned_success(prob, setup, settings.discount, eval_episodes, sub_seed(seed, EVALUATION))
        if st is not None:
            info[m]["mean_model_steps"] = float(st.mean())
            info[m]["model_steps"] = int(st.sum())
    demo_info = {"lengths": [len(d.actions) for d in demos], "success": [bool(d.success) for d in demos],
                 "irl_horizon": int(H)}
    if need_tsc:
        demo_info["n_subgoals"] = len(tsc.subgoals_)
    return curves, checks, info, demo_info


def simulator_replication(setup: HC.ContinuousSetup, domain, learner: HC.SimulatedLearner, methods, seed: int,
                          n_demos: int, distance, svm_kwargs, return_episodes=0):
    """One replication with a learner in the simulator (a :class:`hirl.experiment.SimulatorTask` job).

    It draws its own demonstrations, model, segmentation and rewards (as
    :func:`model_replication`), plans each reward on its model (:func:`hirl.continuous.planned_success`),
    then learns each reward with its own learner in ``domain`` (the compiled simulator).
    Every policy of the replication, planned, learned or cloned, is scored on the same
    simulator episodes. ``distance`` defines the ``RL`` baseline
    (:func:`hirl.continuous.distance_problem`); ``svm_kwargs`` maps a kernel ("linear", "rbf") to keyword
    arguments of :func:`hirl.continuous.svm_problem`. ``return_episodes`` > 0: every learned reward but the
    success reward also gets ``info["returns"]``, :func:`hirl.continuous.reward_returns` on that many episodes.
    """
    demos = setup.demonstrate(n_demos, sub_seed(seed, DEMONSTRATIONS))
    model = estimate_model(setup.domain, setup.discretizer, samples_per_cell=setup.samples_per_cell,
                           seed=sub_seed(seed, MODEL))
    states, actions = HC.demo_cells(model, setup.domain, demos)
    g, H = learner.discount, max(setup.irl_horizon, max(len(d.actions) for d in demos))
    ev_seed = sub_seed(seed, EVALUATION)
    learn_seed = [sub_seed(seed, LEARNING) % (2**62)]
    out = {}
    demo_info = {"lengths": [len(d.actions) for d in demos], "success": [bool(d.success) for d in demos]}
    regions = centres = None
    if registry.segmented(methods):
        tsc, regions, centres = HC.learned_regions(setup, demos, random_state=seed)
        demo_info["n_subgoals"] = len(tsc.subgoals_)
    inputs = HC.RewardInputs(setup, model, states, actions, g, H, regions, centres, distance, demos=demos, seed=seed,
                             svm_kwargs=svm_kwargs)
    for m in methods:
        info = {}
        prob = registry.build(m, inputs)
        if m.startswith("SVM"):   # a cloned policy: scored, not learned
            v = float(HC.rollout_policy(setup.domain, prob.policy, episodes=learner.eval_episodes, seed=ev_seed).mean())
            out[m] = {"curve": None, "steps": None, "final": v, "info": dict(prob.info)}
            continue
        info.update(prob.info)
        info["planned"] = HC.planned_success(prob, setup, g, learner.eval_episodes, ev_seed)
        if m == "RL (success)":  # the success reward pays 1 once: the largest return is 1
            info["q_init"] = 1.0
            res = learner.run(domain, learn_seed, eval_seed=ev_seed, q_init=1.0)
        else:
            R, r_s, r_f, q0, _ = HC.learner_tables(prob, model, g)
            info["q_init"] = q0
            res = learner.run(domain, learn_seed, eval_seed=ev_seed, reward=R, success_reward=r_s,
                              failure_reward=r_f, discretizer=setup.discretizer, advance=prob.advance, q_init=q0)
            if return_episodes:
                info["returns"] = HC.reward_returns(setup, prob, model, learner.features, res.weights[0], g,
                                                    episodes=return_episodes, seed=ev_seed)
        out[m] = {"curve": res.curve[0], "steps": HC.checked_steps(res)[0], "final": float(res.curve[0, -1]),
                  "info": info}
    return out, demo_info




@dataclass(frozen=True)
class ExperimentSettings:
    """What every experiment shares.

    n_demos : demonstrations per replication (a parking condition may set its own).
    learner : the learner's settings, of the task's kind: a
        :class:`hirl.experiments.QLearningSettings` for :class:`GridTask` and
        :class:`ModelTask` (None: the task's default), a
        :class:`hirl.continuous.SimulatedLearner` for :class:`SimulatorTask` (required);
        the parking tasks carry their learner's options in their condition (None here).
    n_jobs : local worker processes (ignored on a cluster, whose workers decide).
    scheduler : a ``dask.distributed`` scheduler address (None: ``$HIRL_DASK_SCHEDULER``
        if set, else local processes); see :func:`hirl.runner.scheduler_address`.
    progress : print a progress bar of the jobs.
    planned : also record each reward's planned success (its optimal policy on the
        model, scored on the true task) in the result's ``info`` (:class:`GridTask`,
        :class:`ModelTask`). :class:`SimulatorTask` and :class:`ParkingTask` always plan
        every reward; :class:`ParkingConditions` never does (a condition keeps its
        problems for :func:`hirl.parking.planned_successes`).
    """

    n_demos: int = 5
    learner: Any = None
    n_jobs: int = 2
    scheduler: str | None = None
    progress: bool = True
    planned: bool = False

    def __post_init__(self):
        object.__setattr__(self, "n_demos", check_int("n_demos", self.n_demos, low=1))
        object.__setattr__(self, "n_jobs", check_int("n_jobs", self.n_jobs, low=1))
        for name in ("progress", "planned"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if self.scheduler is not None and not isinstance(self.scheduler, str):
            raise TypeError(f"scheduler must be an address string or None, got {type(self.scheduler).__name__}")


@dataclass(frozen=True)
class _Jobs:
    fn: Callable
    args: list
    common: dict = field(default_factory=dict)


class _Task:
    """What a task tells :func:`run_experiment`: its name, the methods it knows, how its
    replications become jobs and how the jobs' results are pooled."""

    name: str = ""
    unit: str = "seeds"        # what the progress bar counts
    known_methods: tuple = ()
    default_methods: tuple = ()

    def check(self, methods: list, seeds: np.ndarray, settings: ExperimentSettings) -> None:
        """Refuse settings the task cannot run (before any job starts)."""

    def jobs(self, methods: list, seeds: np.ndarray, settings: ExperimentSettings) -> _Jobs:
        raise NotImplementedError

    def collect(self, results: list, methods: list, seeds: np.ndarray, settings: ExperimentSettings):
        raise NotImplementedError


def _learner(settings: ExperimentSettings, kind, default, task: str):
    if settings.learner is None:
        if default is None:
            raise ValueError(f"{task} needs settings.learner, a {kind.__name__}")
        return default
    if not isinstance(settings.learner, kind):
        raise TypeError(f"{task} needs settings.learner to be a {kind.__name__}, got {type(settings.learner).__name__}")
    return settings.learner


@dataclass(frozen=True)
class GridTask(_Task):
    """A grid world (:func:`hirl.domains.gridworld.worlds.make_domain`) with the
    demonstrator's ``demo_epsilon`` noise; the sliding-window baseline's ``window``;
    ``subgoals="regions"`` hands the methods TSC's sub-goals as regions of cells,
    ``"snapped"`` one cell per sub-goal (the authors' rule, an ablation);
    ``env_kwargs`` are the world's own options."""

    domain: str
    demo_epsilon: float = 0.3
    window: int = 2
    subgoals: str = "regions"
    env_kwargs: Mapping = field(default_factory=dict)

    known_methods = tuple(M.METHODS)
    default_methods = tuple(M.METHODS)

    def __post_init__(self):
        if self.subgoals not in HE.SUBGOAL_MODES:
            raise ValueError(f"subgoals must be one of {HE.SUBGOAL_MODES}, got {self.subgoals!r}")
        check_real("demo_epsilon", self.demo_epsilon, low=0.0, high=1.0)
        object.__setattr__(self, "window", check_int("window", self.window, low=1))
        make_domain(self.domain, **self.env_kwargs)  # an unknown world or option fails here, not in a worker

    @property
    def name(self) -> str:
        return self.domain

    def _settings(self, settings):
        return _learner(settings, HE.QLearningSettings, HE.QLearningSettings(), self.name)

    def check(self, methods, seeds, settings):
        self._settings(settings)

    def jobs(self, methods, seeds, settings):
        q = self._settings(settings)
        return _Jobs(grid_replication, [(self.domain, methods, int(s), settings.n_demos, q, self.window,
                                             self.demo_epsilon, dict(self.env_kwargs), self.subgoals,
                                             settings.planned) for s in seeds])

    def collect(self, results, methods, seeds, settings):
        return HE.pool_grid_replications(self.domain, results, methods, seeds, dict(self.env_kwargs))


class _ContinuousTask(_Task):
    """A task on a continuous domain: named by its :class:`hirl.continuous.ContinuousSetup`."""

    def _check_setup(self):
        if not isinstance(self.setup, HC.ContinuousSetup):
            raise TypeError(f"setup must be a ContinuousSetup, got {type(self.setup).__name__}")

    @property
    def name(self) -> str:
        return self.setup.name


@dataclass(frozen=True)
class ModelTask(_ContinuousTask):
    """A continuous domain (:class:`hirl.continuous.ContinuousSetup`) learned by tabular
    Q-learning on each replication's estimated model; every ``eval_every`` episodes the
    greedy policy is rolled out ``eval_episodes`` times in the simulator. ``distance``
    (states -> distance to the goal) makes ``RL`` the paper's squared-distance reward."""

    setup: Any
    eval_episodes: int = 50
    distance: Callable | None = None

    known_methods = tuple(HC.CONTINUOUS_METHODS)
    default_methods = tuple(HC.CONTINUOUS_METHODS)

    def __post_init__(self):
        self._check_setup()
        object.__setattr__(self, "eval_episodes", check_int("eval_episodes", self.eval_episodes, low=1))

    def _settings(self, settings):
        return _learner(settings, HE.QLearningSettings, HE.QLearningSettings(discount=0.99), self.name)

    def check(self, methods, seeds, settings):
        self._settings(settings)

    def jobs(self, methods, seeds, settings):
        q = self._settings(settings)
        return _Jobs(model_replication, [(self.setup, methods, int(s), settings.n_demos, q, self.eval_episodes,
                                              settings.planned, self.distance) for s in seeds])

    def collect(self, results, methods, seeds, settings):
        return HC.pool_model_replications(self.setup.name, results, methods, seeds)


@dataclass(frozen=True)
class SimulatorTask(_ContinuousTask):
    """A continuous domain whose learner (``settings.learner``, a
    :class:`hirl.continuous.SimulatedLearner`) steps the simulator. ``distance`` defines
    the ``RL`` baseline; ``svm_kwargs`` maps a kernel ("linear", "rbf") to keyword
    arguments of :func:`hirl.continuous.svm_problem`; ``return_episodes`` > 0 also
    scores every learned reward's returns (:func:`hirl.continuous.reward_returns`)."""

    setup: Any
    distance: Callable | None = None
    svm_kwargs: Mapping | None = None
    return_episodes: int = 0

    known_methods = tuple(HC.SIMULATED_METHODS)
    default_methods = tuple(HC.SIMULATED_METHODS)

    def __post_init__(self):
        self._check_setup()
        object.__setattr__(self, "return_episodes", check_int("return_episodes", self.return_episodes, low=0))

    def check(self, methods, seeds, settings):
        _learner(settings, HC.SimulatedLearner, None, self.name)
        if "RL" in methods and self.distance is None:
            raise ValueError("RL is the paper's distance-to-goal reward here: give the task a distance "
                             "(states -> distance)")

    def jobs(self, methods, seeds, settings):
        domain = HC.compiled_domain(self.setup.domain)
        return _Jobs(simulator_replication, [(self.setup, domain, settings.learner, methods, int(s),
                                                  settings.n_demos, self.distance, self.svm_kwargs,
                                                  int(self.return_episodes)) for s in seeds])

    def collect(self, results, methods, seeds, settings):
        return HC.pool_simulator_replications(self.setup.name, settings.learner, results, methods, seeds)


@dataclass(frozen=True)
class ParkingTask(_Task):
    """Full parking replications: each seed draws its own demonstrations, segments, fits
    every reward and learns it (:func:`hirl.parking.replicate_parking`). ``condition``
    holds :func:`hirl.parking.run_parking_condition`'s options (gap, noise, the learner's
    budget and options, grid, ...) but not the seeds, demonstrations or methods, which
    :func:`run_experiment` gives; ``sigmas`` are Fig. 6's pose perturbations."""

    condition: Mapping = field(default_factory=dict)
    sigmas: tuple = ()

    name = "parking"
    known_methods = tuple(PK.PARKING_METHODS)
    default_methods = tuple(PK.DEFAULT_METHODS)

    def __post_init__(self):
        taken = {"demo_seed", "seeds", "n_demos", "methods"} & set(self.condition)
        if taken:
            raise TypeError(f"{sorted(taken)} are given by run_experiment (seeds, settings.n_demos, methods), "
                            "not by the condition")

    def check(self, methods, seeds, settings):
        if settings.learner is not None:
            raise ValueError("a parking replication carries its learner's options in the condition: "
                             "leave settings.learner None")

    def jobs(self, methods, seeds, settings):
        return _Jobs(PK.replicate_parking, [(int(s),) for s in seeds],
                     {**self.condition, "n_demos": settings.n_demos, "methods": tuple(methods),
                      "sigmas": tuple(self.sigmas)})

    def collect(self, results, methods, seeds, settings):
        return PK.ParkingReplications(results)


@dataclass(frozen=True)
class ParkingConditions(_Task):
    """Parking conditions, one job each (:func:`hirl.parking.run_parking_condition`): a
    condition learns with every seed of :func:`run_experiment` from one demonstration
    set and one estimated model. ``conditions`` is a list of dicts of the function's
    options, each over ``common``; a condition may set its own ``n_demos`` (a sweep over
    demonstrations), else ``settings.n_demos`` holds, and its own ``methods``, a subset of
    the run's (a sweep point runs only what its figure shows). ``keep_q`` keeps the final
    Q tables or weights (dropped by default: a sweep's are large and unused)."""

    conditions: tuple
    common: Mapping = field(default_factory=dict)
    keep_q: bool = False

    name = "parking"
    unit = "conditions"
    known_methods = tuple(PK.PARKING_METHODS)
    default_methods = tuple(PK.DEFAULT_METHODS)

    def __post_init__(self):
        conds = list(self.conditions) if not isinstance(self.conditions, Mapping) else None
        if not conds or not all(isinstance(c, Mapping) for c in conds):
            raise ValueError("conditions must be a non-empty list of dicts of run_parking_condition options")
        object.__setattr__(self, "conditions", tuple(dict(c) for c in conds))
        for where, d in [("common", self.common)] + [(f"conditions[{i}]", c) for i, c in enumerate(conds)]:
            taken = {"seeds", "keep_q"} & set(d) | ({"methods"} & set(d) if where == "common" else set())
            if taken:
                raise TypeError(f"{where}: {sorted(taken)} are given by run_experiment (seeds, methods) "
                                "and the task (keep_q), not by a condition")
        if not isinstance(self.keep_q, bool):
            raise TypeError(f"keep_q must be True or False, got {self.keep_q!r}")

    def check(self, methods, seeds, settings):
        if settings.learner is not None:
            raise ValueError("a parking condition carries its learner's options: leave settings.learner None")
        for i, c in enumerate(self.conditions):
            extra = [m for m in c.get("methods", ()) if m not in methods]
            if extra:
                raise ValueError(f"conditions[{i}] runs {extra}, which are not among the run's methods {methods}")

    def jobs(self, methods, seeds, settings):
        base = {"n_demos": settings.n_demos, **self.common, "seeds": [int(s) for s in seeds],
                "methods": tuple(methods), "keep_q": self.keep_q}
        return _Jobs(PK.run_parking_condition, [{**base, **c, "methods": tuple(c.get("methods", methods))}
                                                 for c in self.conditions])

    def collect(self, results, methods, seeds, settings):
        return list(results)


def run_experiment(task: _Task, methods=None, seeds=range(10), settings: ExperimentSettings | None = None):
    """Run ``methods`` (None: the task's defaults) of ``task`` over the replication
    ``seeds`` with ``settings`` (None: :class:`ExperimentSettings`'s defaults).

    Everything is checked before the first job starts. A replication depends only on
    its seed and the task, so the result does not depend on ``n_jobs`` or on where the
    jobs ran. Returns the task's result type (see the module's docstring).
    """
    if not isinstance(task, _Task):
        raise TypeError(f"task must be one of GridTask, ModelTask, SimulatorTask, ParkingTask, ParkingConditions; "
                        f"got {type(task).__name__}")
    settings = ExperimentSettings() if settings is None else settings
    if not isinstance(settings, ExperimentSettings):
        raise TypeError(f"settings must be an ExperimentSettings, got {type(settings).__name__}")
    methods = list(task.default_methods if methods is None else methods)
    if not methods:
        raise ValueError("at least one method is needed")
    unknown = [m for m in methods if m not in task.known_methods]
    if unknown:
        raise ValueError(f"unknown methods {unknown} for {task.name}; choose from {list(task.known_methods)}")
    if len(set(methods)) != len(methods):
        raise ValueError(f"methods must be distinct, got {methods}")
    seeds = check_seeds("seeds", list(seeds) if not isinstance(seeds, np.ndarray) else seeds)
    if len(set(seeds.tolist())) != seeds.size:
        # a repeated seed is the same replication twice: it would narrow the intervals for nothing
        raise ValueError(f"seeds must be distinct, got {seeds.tolist()}")
    task.check(methods, seeds, settings)
    jobs = task.jobs(methods, seeds, settings)
    results = map_tasks(jobs.fn, jobs.args, common=jobs.common, n_jobs=settings.n_jobs,
                        scheduler=settings.scheduler, progress=f"{task.name}: {task.unit}" if settings.progress else None)
    return task.collect(results, methods, seeds, settings)
