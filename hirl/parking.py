"""Parking experiments: every method on one parking setting (Figs 4-5), and its sweeps.

The domain itself is :mod:`hirl.domains.parking`: the simulation (``env``), the scripted
demonstrator (``expert``, :func:`~hirl.domains.parking.expert.demonstrate`) and the grid
aligned with the parking test (``features``,
:func:`~hirl.domains.parking.features.parking_discretizer`). Here: the rewards, the
learners' feature maps over that grid, and the runs.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .rl import check_learner_settings
from .streams import DEMONSTRATIONS, LEARNING
from .validation import check_int, check_real, check_seed, check_seeds
from .domains.parking.env import GAP, NOISE
from .domains.parking.expert import demonstrate
from .domains.parking.features import goal_centre, parking_discretizer, po_cells

__all__ = ["distance_reward", "distance_problem", "parking_features", "learner_features", "planned_successes",
           "PARKING_METHODS", "DEFAULT_METHODS", "LEARNERS", "ParkingCondition", "run_parking_condition",
           "REPLICATION_KEYS", "replication_seeds", "run_parking_replication",
           "ParkingReplication", "replicate_parking", "ParkingReplications", "pose_robustness",
           "svm_success"]

# --- one experimental condition ---------------------------------------------------------

PARKING_METHODS = ("Success", "RL", "IRL", "TSC+Endpoints", "HIRL")
DEFAULT_METHODS = ("RL", "IRL", "TSC+Endpoints", "HIRL")
SVM_KERNELS = ("linear", "rbf")
LEARNERS = ("tiles", "tabular", "rbf")


def distance_reward(sim, discretizer, discount: float):
    """The paper's RL reward for a continuous task: the squared distance to the goal.

    Returns ``(reward (C,), failure_reward)``: every step from cell ``c`` pays
    ``-||xy(c) - g||^2`` (the cell centre's body-centre position against
    :func:`goal_centre`, [m^2]); parking ends the episode with nothing more (the
    penalty stops, as if the car stayed at the goal); a crash pays
    ``min_c reward / (1 - discount)``, the discounted penalty of staying at the
    worst cell for ever, so crashing is never better than any way of driving on
    (without it, ending the episode early would be the optimum of a negative reward).
    """
    if not 0 < discount < 1:
        raise ValueError(f"discount must lie in (0, 1), got {discount!r}")
    xy = discretizer.centers(np.arange(discretizer.n_cells))[:, :2]
    r = -((xy - goal_centre(sim)[None, :]) ** 2).sum(axis=1)
    return r, float(r.min() / (1.0 - discount))


def distance_problem(model, reward, failure_reward):
    """The squared-distance reward as a :class:`hirl.continuous.ContinuousProblem` on the
    estimated model (for :func:`hirl.continuous.planned_success`): ``R[c, a] = reward[c]
    + failure_reward P(crash | c, a)``.

    Not :func:`hirl.continuous.distance_problem`, which pays a failure nothing (so there a
    mostly negative reward makes ending the episode early optimal) and takes a distance
    function of states: here the crash pays :func:`distance_reward`'s ``failure_reward``,
    and the reward is the learner's own (C,) table, so planner and learner see one reward."""
    from .continuous import ContinuousProblem

    mdp = model.mdp
    C, W, A = model.discretizer.n_cells, mdp.n_states, mdp.n_actions
    p_fail = np.asarray(mdp.P[:, C + 1].toarray()).reshape(W, A)
    R = np.zeros((W, A))
    R[:C] = np.asarray(reward)[:, None] + failure_reward * p_fail[:C]
    return ContinuousProblem("RL", mdp, R, np.arange(W))


@dataclass(eq=False)
class ParkingCondition:
    """What :func:`run_parking_condition` returns for one (gap, noise, demonstrations) setting.

    runs : (observation, method) -> the learner's result (``LinearQResult`` for the
        tiles and RBF learners, ``SimulatedQResult`` for the tabular one), observation
        "FO" (x, y, theta, v) or "PO" (x, y, theta).
    svm : (observation, kernel) -> (n_seeds,) success rates of the direct policy
        learners (one fresh demonstration set per seed).
    rewards : method -> (reward, success_reward, advance, failure_reward) handed to the
        learner (a learned reward's outcomes are paid as its MaxEnt model values them).
    problems : method -> :class:`hirl.continuous.ContinuousProblem` of the reward on the
        estimated model (for :func:`hirl.continuous.planned_success`); empty without a model.
    setup : the :class:`hirl.continuous.ContinuousSetup` (None without a model).
    demos : the demonstrations the rewards were learned from.
    tsc : the fitted :class:`hirl.segmentation.TransitionStateClustering` (None if no
        method needed it). regions : (k, C) bool sub-goal cells, the success set last.
    fit_seconds : method -> wall time of its reward fit.
    features : observation -> the learner's feature map (None for the tabular learner).
    """

    gap: float
    noise: float
    n_demos: int
    runs: dict
    svm: dict
    rewards: dict
    demos: list
    tsc: object
    regions: np.ndarray | None
    checks: np.ndarray
    fit_seconds: dict
    problems: dict
    setup: object
    features: dict
    learner: str


def parking_features(discretizer, *, dims=None, cutoff: float | None = 3.0,
                     xy_spacing: float = 0.2, n_headings: int = 12, n_speeds: int = 3):
    """The book's RBF map for the car, over ``ParkingSimulator.coordinates``.

    x and y centres every ``xy_spacing`` m (rounded to a whole number of
    intervals) over ``discretizer``'s box (a :func:`hirl.domains.parking.features.parking_discretizer`),
    ``n_headings`` periodic heading centres over the discretizer's heading
    period (centred on its bins: one at heading 0), ``n_speeds`` speed centres
    over [-MAX_SPEED, MAX_SPEED]. ``dims=[0, 1, 2]`` for partial observation.
    """
    from .discretize import UniformDiscretizer
    from .domains.parking.env import MAX_SPEED
    from .linear_q import RBFFeatures

    if not isinstance(discretizer, UniformDiscretizer) or discretizer.n_dims != 4:
        raise TypeError("parking_features needs the 4-d parking UniformDiscretizer (x, y, theta, v)")
    if not (np.isfinite(xy_spacing) and xy_spacing > 0):
        raise ValueError(f"xy_spacing must be a positive distance in metres, got {xy_spacing!r}")
    lo, hi = discretizer.low, discretizer.high
    nx = int(round((hi[0] - lo[0]) / xy_spacing)) + 1
    ny = int(round((hi[1] - lo[1]) / xy_spacing)) + 1
    return RBFFeatures([lo[0], lo[1], lo[2], -MAX_SPEED], [hi[0], hi[1], hi[2], MAX_SPEED],
                       np.array([nx, ny, n_headings, n_speeds]), periodic=[False, False, True, False],
                       dims=dims, cutoff=cutoff)


def learner_features(learner: str, disc, observation: str, n_tilings: int = 8):
    """The feature map of ``learner`` ("tiles": ``n_tilings`` tilings of ``disc``; "rbf":
    :func:`parking_features`; "tabular": None) for "FO" or "PO"."""
    from .linear_q import TileFeatures

    dims = None if observation == "FO" else [0, 1, 2]
    if learner == "tiles":
        return TileFeatures(disc, n_tilings, dims=dims)
    if learner == "rbf":
        return parking_features(disc, dims=dims)
    return None


def run_parking_condition(*, gap: float = GAP, noise: float = NOISE, n_demos: int = 5, demo_seed: int = 0,
                          seeds=range(10), episodes: int = 2000, methods=DEFAULT_METHODS,
                          observations=("FO", "PO"), svm_kernels=SVM_KERNELS, svm_demos: int | None = None,
                          grid=None, samples_per_cell: int = 8, irl_horizon: int = 80, discount: float = 0.9,
                          epsilon: float = 0.3, learning_rate: float = 0.1, eval_every: int = 50,
                          eval_episodes: int = 100, eval_seed: int = 2016, model=None,
                          keep_q: bool = True, learner: str = "tabular", n_tilings: int = 8,
                          steps: int | None = None, eval_every_steps: int | None = None,
                          trace_decay: float = 0.0, q_init: float = 0.0,
                          rate_decay: float | None = None, keep_best: int | None = None,
                          ends: str = "zero", fit_tol: float | None = None) -> ParkingCondition:
    """Every method of the parking chapter on one task setting, in the real simulator.

    Methods: "Success" (1 on parking, nothing else: the true reward, the competence
    check), "RL" (the paper's natural reward for continuous tasks, the squared distance
    to the goal, :func:`distance_reward`), "IRL", "TSC+Endpoints", "HIRL". The learned
    rewards come from one demonstration set, ``demonstrate(n_demos, demo_seed, gap=gap,
    noise=noise)``; the Q-learners are independent per seed: ``learner`` "tabular"
    (:func:`hirl.simulated_rl.simulated_q_learning`), "tiles" or "rbf"
    (:func:`hirl.linear_q.linear_q_learning` on :func:`learner_features`). Budget:
    ``episodes`` per seed, or ``steps`` simulator steps per seed (the linear learners;
    ``episodes`` is then the cap). The direct policy learners get ``demonstrate(svm_demos
    or n_demos, 1000 + seed)`` per seed. MaxEnt and the planned-success problems need a
    model of the cells, estimated from this setting's simulator (``samples_per_cell``;
    pass ``model`` to reuse one) — the learners never act on it. ``grid`` are the keyword
    arguments of :func:`parking_discretizer`. The sub-goals are found by TSC on the
    body-centre (x, y, theta) of the demonstrations and hold for every speed, so the PO
    learner is not handed the speed it must not see. ``keep_q=False`` drops the final Q
    tables / weights. ``trace_decay`` (Watkins's lambda), ``q_init`` (initial Q) and
    ``rate_decay`` (Boyan's N0 of a decayed rate, None: constant) and ``keep_best`` (None:
    each check's greedy policy; K: the best greedy policy so far by its discounted return of
    the method's own reward on K selection episodes) are the linear learners'
    (:func:`hirl.linear_q.linear_q_learning`), applied alike to every method. ``ends`` is how the learned
    rewards end an episode (:func:`hirl.continuous.irl_problem`): "zero" (default),
    "absorbing" or "worst_failure"; TSC+Endpoints takes it as
    :func:`hirl.continuous.tsc_endpoints_problem` does. ``fit_tol`` is the MaxEnt fits'
    L-BFGS gtol (None: ``MaxEntIRL``'s default).
    """
    import time

    from . import continuous as HC
    from .registry import build
    from .discretize import estimate_model
    from .domains.parking.env import ParkingSimulator, parking_domain
    from .linear_q import linear_q_learning
    from .augment import by_progress, region_advance
    from .simulated_rl import simulated_q_learning

    # every check before the first demonstration: a bad value once failed after minutes of work
    for name, v in (("episodes", episodes), ("eval_every", eval_every), ("eval_episodes", eval_episodes),
                    ("n_demos", n_demos), ("samples_per_cell", samples_per_cell), ("irl_horizon", irl_horizon)):
        check_int(name, v, low=1)
    if svm_demos is not None:
        check_int("svm_demos", svm_demos, low=1)
    check_seed("demo_seed", demo_seed)
    check_seed("eval_seed", eval_seed)
    check_seeds("seeds", list(seeds))
    check_learner_settings(epsilon, learning_rate, discount)
    if eval_every > episodes:
        raise ValueError(f"eval_every={eval_every} exceeds episodes={episodes}")
    methods = tuple(methods)
    unknown = set(methods) - set(PARKING_METHODS)
    if unknown:
        raise ValueError(f"unknown methods {sorted(unknown)}; choose from {PARKING_METHODS}")
    bad_obs = set(observations) - {"FO", "PO"}
    if bad_obs:
        raise ValueError(f"observations must be 'FO' and/or 'PO', got {sorted(bad_obs)}")
    bad_k = set(svm_kernels) - set(SVM_KERNELS)
    if bad_k:
        raise ValueError(f"svm_kernels must be among {SVM_KERNELS}, got {sorted(bad_k)}")
    if learner not in LEARNERS:
        raise ValueError(f"learner must be one of {LEARNERS}, got {learner!r}")
    if ends not in HC.ENDS:
        raise ValueError(f"ends must be one of {HC.ENDS}, got {ends!r}")
    if steps is not None and learner == "tabular":
        raise ValueError("a steps budget needs a linear learner ('tiles' or 'rbf')")
    trace_decay = check_real("trace_decay", trace_decay, low=0.0, high=1.0)
    q_init = check_real("q_init", q_init)
    if rate_decay is not None:
        rate_decay = check_real("rate_decay", rate_decay, low=0.0, low_open=True)
    if keep_best is not None:
        keep_best = check_int("keep_best (selection episodes per check)", keep_best, low=1)
    if fit_tol is not None:
        fit_tol = check_real("fit_tol", fit_tol, low=0.0, low_open=True)
    if learner == "tabular" and (trace_decay != 0.0 or q_init != 0.0 or rate_decay is not None
                                 or keep_best is not None):
        raise ValueError("trace_decay, q_init, rate_decay and keep_best are options of the linear learners "
                         "('tiles' or 'rbf')")
    seeds = np.atleast_1d(np.asarray(list(seeds) if not isinstance(seeds, np.ndarray) else seeds))
    if seeds.size == 0 or seeds.dtype.kind not in "iu":
        raise ValueError("seeds must be a non-empty sequence of integers")
    sim = ParkingSimulator(gap=gap, noise=noise)     # validates gap and noise
    disc = parking_discretizer(gap, **(grid or {}))
    po_map = po_cells(disc)
    C = disc.n_cells
    learned = [m for m in methods if m not in ("Success", "RL")]
    demos, tsc, regions, fit_seconds = [], None, None, {}
    rewards, problems, setup = {}, {}, None
    need_model = bool(learned) or model is not None
    if need_model and model is None:
        model = estimate_model(sim, disc, samples_per_cell=samples_per_cell, seed=0)
    if need_model:
        feat = lambda S: sim.coordinates(np.asarray(S))[:, :3]  # noqa: E731
        setup = HC.ContinuousSetup("parking", sim, disc, None, feat, irl_horizon=irl_horizon)
    if "Success" in methods:
        rewards["Success"] = (None, 1.0, None, 0.0)
        if need_model:
            problems["Success"] = HC.rl_problem(model)
    if "RL" in methods:
        r_d, f_d = distance_reward(sim, disc, discount)
        rewards["RL"] = (r_d, 0.0, None, f_d)
        if need_model:
            problems["RL"] = distance_problem(model, r_d, f_d)
    if learned:
        demos = demonstrate(n_demos, seed=demo_seed, gap=gap, noise=noise)
        st, ac = HC.demo_cells(model, sim, demos)
        W = model.mdp.n_states
        adv = None
        if "TSC+Endpoints" in methods or "HIRL" in methods:
            tsc, R_full, centres = HC.learned_regions(setup, demos, random_state=demo_seed)
            # the same regions for every speed: membership of the (x, y, theta) sub-cell
            R_po = np.zeros((R_full.shape[0], po_map.max() + 1), dtype=bool)
            for i in range(R_full.shape[0]):
                R_po[i, po_map[R_full[i]]] = True
            regions = R_po[:, po_map]
            adv = region_advance(regions)                 # (k + 1, C)
        inputs = HC.RewardInputs(setup, model, st, ac, discount, irl_horizon,
                                 regions, None if regions is None else centres, None, ends, fit_tol)
        for m in ("IRL", "TSC+Endpoints", "HIRL"):
            if m not in methods:
                continue
            t0 = time.perf_counter()
            p = build(m, inputs)
            if m != "TSC+Endpoints":
                fit_seconds[m] = time.perf_counter() - t0
            r = p.info["step_reward"]
            # what a learner on the cells is paid: per progress value for the augmented rewards
            # (the augmented models count the success state as a last region: its progress
            # value is reached only by parking, which ends the episode, so the learner has none)
            step = r[:C] if m == "IRL" else np.ascontiguousarray(by_progress(r, W)[:adv.shape[0], :C])
            rewards[m] = (step, p.info["success_reward"], None if m == "IRL" else adv, p.info["failure_reward"])
            problems[m] = p
    rewards = {m: rewards[m] for m in methods}
    dom = parking_domain(sim)
    runs, features = {}, {}
    for o in observations:
        base = np.arange(C) if o == "FO" else po_map
        L0 = int(base.max()) + 1
        feats = learner_features(learner, disc, o, n_tilings)
        features[o] = feats
        for m, (r, succ, a, fail) in rewards.items():
            common = dict(seeds=seeds, reward=r, success_reward=succ, failure_reward=fail, advance=a,
                          epsilon=epsilon, learning_rate=learning_rate, discount=discount,
                          eval_episodes=eval_episodes, eval_seed=eval_seed)
            if feats is None:
                P_m = 1 if a is None else a.shape[0]
                obs = np.arange(P_m)[:, None] * L0 + base[None, :]
                runs[o, m] = simulated_q_learning(dom, disc, episodes=episodes, eval_every=eval_every,
                                                  observation=obs if a is not None else obs[0], **common)
                if not keep_q:
                    runs[o, m].Q = None
            else:
                runs[o, m] = linear_q_learning(dom, feats, discretizer=disc, episodes=episodes,
                                               eval_every=eval_every, steps=steps,
                                               eval_every_steps=eval_every_steps, trace_decay=trace_decay,
                                               q_init=q_init, rate_decay=rate_decay, keep_best=keep_best,
                                               **common)
                if not keep_q:
                    runs[o, m].weights = None
    svm = {}
    n_svm = n_demos if svm_demos is None else int(svm_demos)
    for o in observations:
        for kern in svm_kernels:
            svm[o, kern] = np.array([svm_success(kern, o == "FO", n_svm, gap=gap, noise=noise, seed=int(s),
                                                 eval_episodes=eval_episodes, eval_seed=eval_seed)
                                     for s in seeds])
    checks = np.arange(int(eval_every), int(episodes) + 1, int(eval_every)) if steps is None else None
    return ParkingCondition(float(gap), float(noise), int(n_demos), runs, svm, rewards, demos, tsc, regions,
                            checks, fit_seconds, problems, setup, features, learner)


def planned_successes(cond: ParkingCondition, discount: float, eval_episodes: int, eval_seed: int) -> dict:
    """method -> real-simulator success of the optimal policy of its reward on the estimated
    model (:func:`hirl.continuous.planned_success`), for every method of ``cond`` with a problem."""
    from .continuous import planned_success

    return {m: planned_success(p, cond.setup, discount, eval_episodes, eval_seed) for m, p in cond.problems.items()}


#: purposes of a replication seed's derived seeds (:func:`hirl.streams.sub_seed` keys, as
#: :mod:`hirl.continuous` numbers them): its demonstrations (and TSC), its learner
REPLICATION_KEYS = {"demo_seed": DEMONSTRATIONS, "learner_seed": LEARNING}


def replication_seeds(seed: int) -> dict:
    """``{"demo_seed", "learner_seed"}`` of replication ``seed``: ``sub_seed(seed, key)``
    for the keys of :data:`REPLICATION_KEYS`, so a replication's demonstrations and its
    learner are independent of each other and of every other replication's."""
    from .streams import sub_seed

    seed = check_seed("seed", seed)
    return {name: sub_seed(seed, key) for name, key in REPLICATION_KEYS.items()}


def run_parking_replication(seed: int, **condition) -> ParkingCondition:
    """One full replication of the parking experiment: its own demonstrations, TSC
    segmentation, reward fits and ONE learner seed, all drawn from ``seed``.

    :func:`run_parking_condition` with ``demo_seed`` and ``seeds=[learner_seed]`` of
    :func:`replication_seeds` and the other arguments ``condition`` (``demo_seed`` and
    ``seeds`` are not among them: the replication seed sets both). The estimated model
    is not part of a replication: pass ``model`` to share one (else each estimates the
    same model, seed 0, as :func:`run_parking_condition` does).
    """
    derived = ("demo_seed", "seeds")
    given = sorted(set(condition) & set(derived))
    if given:
        raise TypeError(f"run_parking_replication derives {given} from the replication seed: do not pass them")
    s = replication_seeds(seed)
    return run_parking_condition(demo_seed=s["demo_seed"], seeds=[s["learner_seed"]], **condition)


@dataclass(eq=False)
class ParkingReplication:
    """One full replication of the parking chapter, as :func:`replicate_parking` returns it:
    what the chapter reads, without the model, the reward problems or the learners' weights,
    so that it is small enough to send back from a worker process.

    seed, demo_seed, learner_seed : the replication seed and the seeds derived from it
        (:func:`replication_seeds`).
    runs : (observation, method) -> the learner's result for the one learner seed (weights dropped).
    svm : (observation, kernel) -> (1,) success of the direct policy learner trained on this
        replication's demonstrations.
    planned : method -> real-simulator success of its reward's optimal policy on the estimated
        model (:func:`planned_successes`).
    robustness : (kind, method) -> (len(sigmas),) success with the start pose ("init") or the
        parked cars' poses ("obstacle") perturbed (:func:`pose_robustness`); empty without sigmas.
    rewards, demos, tsc, regions, fit_seconds : as in :class:`ParkingCondition`.
    """

    seed: int
    demo_seed: int
    learner_seed: int
    runs: dict
    svm: dict
    planned: dict
    robustness: dict
    sigmas: tuple
    rewards: dict
    demos: list
    tsc: object
    regions: np.ndarray | None
    fit_seconds: dict


def replicate_parking(seed: int, *, sigmas=(), robust_methods=("HIRL", "IRL", "RL"), **condition) -> ParkingReplication:
    """One full replication from ``seed``: :func:`run_parking_replication` (its own
    demonstrations, TSC, reward fits and one learner seed), the planned success of every
    reward with a problem, the direct policy learners trained on the replication's own
    demonstrations, and, for each sigma of ``sigmas``, the FO success of the final policies of
    ``robust_methods`` and of the RBF SVM under perturbed poses (:func:`pose_robustness`).
    ``condition`` are the other arguments of :func:`run_parking_condition`.
    """
    import inspect

    given = sorted(set(condition) & {"demo_seed", "seeds", "keep_q"})
    if given:
        raise TypeError(f"replicate_parking sets {given} itself: do not pass them")
    sigmas = tuple(check_real("sigma", s, low=0.0) for s in sigmas)
    # the condition's settings with run_parking_condition's defaults, read from its signature
    # so the planning and the SVMs use exactly what the learners used
    args = inspect.signature(run_parking_condition).bind(**condition)
    args.apply_defaults()
    a = args.arguments
    robust_methods = tuple(robust_methods) if sigmas else ()
    missing = set(robust_methods) - set(a["methods"])
    if missing or (sigmas and "FO" not in a["observations"]):
        raise ValueError(f"pose robustness needs FO runs of {sorted(robust_methods)}; the condition has "
                         f"methods {list(a['methods'])} and observations {list(a['observations'])}")
    s = replication_seeds(seed)
    kernels = tuple(a["svm_kernels"])
    cond = run_parking_replication(seed, **{**condition, "svm_kernels": (), "keep_q": bool(sigmas)})
    planned = planned_successes(cond, a["discount"], a["eval_episodes"], a["eval_seed"])
    n_svm = a["n_demos"] if a["svm_demos"] is None else int(a["svm_demos"])
    svm = {(o, k): np.array([svm_success(k, o == "FO", n_svm, gap=a["gap"], noise=a["noise"],
                                         seed=s["learner_seed"], demo_seed=s["demo_seed"],
                                         eval_episodes=a["eval_episodes"], eval_seed=a["eval_seed"])])
           for o in a["observations"] for k in kernels}
    rob = {}
    if sigmas:
        rob = {key: v[0] for key, v in pose_robustness(
            cond, sigmas, methods=robust_methods, svm_demos=n_svm, svm_seeds=[s["learner_seed"]],
            svm_demo_seeds=[s["demo_seed"]], eval_episodes=a["eval_episodes"], eval_seed=a["eval_seed"]).items()}
    for r in cond.runs.values():
        if hasattr(r, "weights"):
            r.weights = None
        else:
            r.Q = None
    return ParkingReplication(int(seed), s["demo_seed"], s["learner_seed"], cond.runs, svm, planned, rob, sigmas,
                              cond.rewards, cond.demos, cond.tsc, cond.regions, cond.fit_seconds)


@dataclass(eq=False)
class ParkingReplications:
    """Replications pooled: one curve per replication, as if one learner call ran them all.

    replications : the :class:`ParkingReplication` of every seed, in order. Derived:
    seeds, learner_seeds : (n,) replication and learner seeds. runs : (observation, method) ->
    :meth:`hirl.linear_q.LinearQResult.concatenate` of the replications' runs (one row per
    replication). svm : (observation, kernel) -> (n,). planned : method -> (n,) planned success.
    robustness : (kind, method) -> (n, len(sigmas)). fit_seconds : method -> (n,).
    """

    replications: list

    def __post_init__(self):
        from .linear_q import LinearQResult

        reps = list(self.replications)
        if not reps:
            raise ValueError("ParkingReplications needs at least one replication")
        for name in ("runs", "svm", "planned", "robustness", "fit_seconds"):
            keys = {tuple(getattr(r, name)) for r in reps}
            if len(keys) != 1:
                raise ValueError(f"the replications differ in their {name} keys: {sorted(keys)}")
        if len({r.sigmas for r in reps}) != 1:
            raise ValueError("the replications were perturbed with different sigmas")
        self.seeds = np.array([r.seed for r in reps])
        self.learner_seeds = np.array([r.learner_seed for r in reps])
        self.sigmas = reps[0].sigmas
        self.runs = {k: LinearQResult.concatenate([r.runs[k] for r in reps]) for k in reps[0].runs}
        self.svm = {k: np.concatenate([r.svm[k] for r in reps]) for k in reps[0].svm}
        self.planned = {m: np.array([r.planned[m] for r in reps]) for m in reps[0].planned}
        self.robustness = {k: np.stack([r.robustness[k] for r in reps]) for k in reps[0].robustness}
        self.fit_seconds = {m: np.array([r.fit_seconds[m] for r in reps]) for m in reps[0].fit_seconds}


def pose_robustness(cond: ParkingCondition, sigmas, *, methods=("HIRL", "IRL", "RL"), svm_demos: int,
                    svm_seeds, svm_demo_seeds=None, eval_episodes: int, eval_seed: int) -> dict:
    """Fig. 6: success of the final FO policies of ``methods`` (each seed's weights in ``cond``,
    which must keep them) and of the RBF SVM (:func:`svm_success`, one per seed of
    ``svm_seeds``, trained on ``demonstrate(svm_demos, d)`` for ``d`` of ``svm_demo_seeds``,
    default ``1000 + seed``) when the start pose (``"init"``) or the parked cars' poses
    (``"obstacle"``) are perturbed with each of ``sigmas``: (kind, method) -> (n_seeds,
    len(sigmas)) success."""
    from .domains.parking.env import ParkingSimulator, parking_domain
    from .linear_q import LinearRolloutEvaluator

    svm_seeds = [int(s) for s in svm_seeds]
    svm_demo_seeds = [None] * len(svm_seeds) if svm_demo_seeds is None else [int(d) for d in svm_demo_seeds]
    if len(svm_demo_seeds) != len(svm_seeds):
        raise ValueError(f"svm_demo_seeds has {len(svm_demo_seeds)} seeds for {len(svm_seeds)} svm_seeds")
    feats_fo = cond.features.get("FO")
    if feats_fo is None:
        raise ValueError("pose robustness needs the FO runs of a linear learner")
    disc = cond.setup.discretizer if cond.setup is not None else None
    rob = {}
    for kind in ("init", "obstacle"):
        for m in methods:
            r = cond.runs["FO", m]
            if r.weights is None:
                raise ValueError(f"the FO {m} run kept no weights (run the condition with keep_q=True)")
            a = cond.rewards[m][2]
            if a is not None and disc is None:
                raise ValueError(f"{m}'s progress needs the condition's discretizer")
            vals = []
            for s in sigmas:
                env = ParkingSimulator(init_sigma=s if kind == "init" else 0.0,
                                       obstacle_sigma=s if kind == "obstacle" else 0.0)
                ev = LinearRolloutEvaluator(parking_domain(env), feats_fo, episodes=eval_episodes, seed=eval_seed,
                                            discretizer=disc if a is not None else None, advance=a)
                vals.append(ev(r.weights))
            rob[kind, m] = np.array(vals).T          # (seeds, sigmas)
        rob[kind, "SVM (RBF)"] = np.array(
            [[svm_success("rbf", True, svm_demos, seed=sd, demo_seed=dd, eval_episodes=eval_episodes,
                          eval_seed=eval_seed, init_sigma=s if kind == "init" else 0.0,
                          obstacle_sigma=s if kind == "obstacle" else 0.0)
              for s in sigmas] for sd, dd in zip(svm_seeds, svm_demo_seeds)])
    return rob


def svm_success(kernel: str, observe_velocity: bool, n_demos: int, *, gap: float = GAP, noise: float = NOISE,
                seed: int = 0, demo_seed: int | None = None, eval_episodes: int = 100, eval_seed: int = 2016,
                init_sigma: float = 0.0, obstacle_sigma: float = 0.0) -> float:
    """Success rate of direct policy learning (``SVC``, ``random_state=seed``) from
    ``demonstrate(n_demos, demo_seed)`` (default ``1000 + seed``: a set of its own).

    The policy maps the car's (x, y, theta[, v]) to an action and is rolled out in a
    simulator with the same gap and noise (and, for Fig. 6, perturbed poses).
    """
    from . import continuous as HC
    from .domains.parking.env import ParkingSimulator

    sim = ParkingSimulator(gap=gap, noise=noise, init_sigma=init_sigma, obstacle_sigma=obstacle_sigma)
    demo_seed = 1000 + int(seed) if demo_seed is None else check_seed("demo_seed", demo_seed)
    policy = _svm_policy(kernel, bool(observe_velocity), int(n_demos), float(gap), float(noise), int(seed),
                         int(demo_seed))
    return float(HC.rollout_policy(sim, policy, episodes=eval_episodes, seed=eval_seed).mean())


@functools.lru_cache(maxsize=256)
def _svm_policy(kernel, observe_velocity, n_demos, gap, noise, seed, demo_seed):
    # cached: Fig. 6 scores the same fitted policy under several perturbations
    from . import continuous as HC
    from .domains.parking.env import ParkingSimulator

    sim = ParkingSimulator(gap=gap, noise=noise)
    d = demonstrate(n_demos, seed=demo_seed, gap=gap, noise=noise)
    nd = 4 if observe_velocity else 3
    return HC.svm_problem(d, lambda S: sim.coordinates(np.asarray(S))[:, :nd], kernel=kernel,
                          random_state=seed).policy
