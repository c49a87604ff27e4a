"""hirl.experiment.ParkingTask (hirl.parking.replicate_parking): every seed a full replication (issue 13): its own
demonstrations, segmentation, reward fits, learner, planned success, SVMs and perturbed evaluations."""

import numpy as np
import pytest

from hirl.experiment import ExperimentSettings, ParkingTask, run_experiment
from hirl.parking import (REPLICATION_KEYS, ParkingReplications, planned_successes, pose_robustness,
                          replicate_parking, replication_seeds, run_parking_condition, run_parking_replication,
                          svm_success)

# a coarse grid and a tiny learner budget: the fits take seconds, not minutes
TINY = dict(methods=("IRL", "HIRL"), observations=("FO",), svm_kernels=(), learner="tiles", steps=200,
            episodes=20, eval_every=10, eval_every_steps=100, eval_episodes=3, samples_per_cell=1, irl_horizon=80, discount=0.9,
            ends="absorbing", grid=dict(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=1, y_top=-0.4))


def _word(seed, key):
    # the first 32-bit word of SeedSequence([seed, key]), written out without hirl.streams
    return int(np.random.SeedSequence([seed, key]).generate_state(1, np.uint32)[0])


def test_replication_seeds_are_the_streams_words_of_their_purposes():
    assert REPLICATION_KEYS == {"demo_seed": 1, "learner_seed": 3}
    for s in (0, 7, 2**40):
        assert replication_seeds(s) == {"demo_seed": _word(s, 1), "learner_seed": _word(s, 3)}
    a, b = replication_seeds(1), replication_seeds(2)
    assert len({a["demo_seed"], a["learner_seed"], b["demo_seed"], b["learner_seed"]}) == 4


def _same_condition(x, y):
    assert [d.states.tobytes() for d in x.demos] == [d.states.tobytes() for d in y.demos]
    assert np.array_equal(x.regions, y.regions)
    assert x.rewards.keys() == y.rewards.keys()
    for m in x.rewards:
        rx, ry = x.rewards[m], y.rewards[m]
        assert np.asarray(rx[0]).tobytes() == np.asarray(ry[0]).tobytes(), m
        assert (rx[1], rx[3]) == (ry[1], ry[3]), m
        assert (rx[2] is None and ry[2] is None) or np.array_equal(rx[2], ry[2]), m
    assert x.runs.keys() == y.runs.keys()
    for k in x.runs:
        assert x.runs[k].curve.tobytes() == y.runs[k].curve.tobytes(), k
        assert x.runs[k].weights.tobytes() == y.runs[k].weights.tobytes(), k


def test_a_replication_is_the_condition_of_its_derived_seeds_bit_for_bit():
    """run_parking_replication is run_parking_condition with the replication's demonstration
    seed and its single learner seed."""
    for seed in (5, 6):
        s = replication_seeds(seed)
        rep = run_parking_replication(seed, keep_q=True, **TINY)
        direct = run_parking_condition(demo_seed=s["demo_seed"], seeds=[s["learner_seed"]], keep_q=True, **TINY)
        _same_condition(rep, direct)
        assert rep.runs["FO", "HIRL"].curve.shape[0] == 1  # one learner seed per replication


# what the chapter runs per replication, on the tiny budget: RL too, both SVMs, two sigmas
FULL = {**TINY, "methods": ("Success", "RL", "IRL", "HIRL"), "svm_kernels": ("linear", "rbf")}
SIGMAS = (0.0, 0.1)


def run_parking_replications(seeds, *, n_jobs=1, sigmas=(), methods=FULL["methods"], **condition):
    """The chapter's route: run_experiment on a ParkingTask."""
    return run_experiment(ParkingTask(condition, sigmas=sigmas), methods, seeds,
                          ExperimentSettings(n_jobs=n_jobs, progress=False))


def test_replicate_parking_is_its_condition_planned_svms_and_robustness_on_its_own_demonstrations():
    """Everything a replication returns is computed from its own condition: the runs, the planned
    success of every reward, the SVMs trained on the replication's demonstrations (not on a
    set of their own), and the perturbed evaluations of its final policies."""
    seed = 5
    s = replication_seeds(seed)
    rep = replicate_parking(seed, sigmas=SIGMAS, **FULL)
    direct = run_parking_condition(demo_seed=s["demo_seed"], seeds=[s["learner_seed"]], keep_q=True,
                                   **{**FULL, "svm_kernels": ()})
    assert (rep.seed, rep.demo_seed, rep.learner_seed) == (seed, s["demo_seed"], s["learner_seed"])
    for k in direct.runs:
        assert rep.runs[k].curve.tobytes() == direct.runs[k].curve.tobytes(), k
        assert rep.runs[k].weights is None                       # dropped before it is sent back
    assert rep.planned == planned_successes(direct, 0.9, 3, 2016)   # TINY's discount and the defaults
    assert set(rep.planned) == {"Success", "RL", "IRL", "HIRL"}
    for o in ("FO",):
        for k in ("linear", "rbf"):
            own = svm_success(k, o == "FO", 5, seed=s["learner_seed"], demo_seed=s["demo_seed"],
                              eval_episodes=3, eval_seed=2016)
            assert rep.svm[o, k].tolist() == [own]
    rob = pose_robustness(direct, SIGMAS, svm_demos=5, svm_seeds=[s["learner_seed"]],
                          svm_demo_seeds=[s["demo_seed"]], eval_episodes=3, eval_seed=2016)
    assert rep.robustness.keys() == rob.keys() == {(kind, m) for kind in ("init", "obstacle")
                                                   for m in ("HIRL", "IRL", "RL", "SVM (RBF)")}
    for key in rob:
        assert rep.robustness[key].tolist() == rob[key][0].tolist(), key
    # sigma 0 is the unperturbed task: the policies' evaluation at the end of the budget
    for m in ("HIRL", "IRL", "RL"):
        assert rep.robustness["init", m][0] == direct.runs["FO", m].curve[0, -1]
    with pytest.raises(TypeError, match="keep_q"):
        replicate_parking(seed, keep_q=True, **FULL)
    with pytest.raises(ValueError, match="robustness needs FO runs"):
        replicate_parking(seed, sigmas=SIGMAS, **{**FULL, "methods": ("IRL", "HIRL")})


def test_replications_pool_into_one_run_per_method_wherever_they_ran():
    """Two replications in two processes, pooled: row i of every pooled array is replication i,
    computed in this process, bit for bit."""
    pooled = run_parking_replications([5, 6], n_jobs=2, sigmas=SIGMAS, **FULL)
    reps = [replicate_parking(s, sigmas=SIGMAS, **FULL) for s in (5, 6)]
    assert pooled.seeds.tolist() == [5, 6]
    assert pooled.learner_seeds.tolist() == [replication_seeds(s)["learner_seed"] for s in (5, 6)]
    for k, run in pooled.runs.items():
        assert run.curve.shape[0] == 2
        for i, rep in enumerate(reps):
            assert run.curve[i].tobytes() == rep.runs[k].curve[0].tobytes(), k
    for k, v in pooled.svm.items():
        assert v.tolist() == [reps[0].svm[k][0], reps[1].svm[k][0]]
    for m, v in pooled.planned.items():
        assert v.tolist() == [reps[0].planned[m], reps[1].planned[m]]
    for k, v in pooled.robustness.items():
        assert v.shape == (2, len(SIGMAS)) and v.tolist() == [reps[0].robustness[k].tolist(),
                                                              reps[1].robustness[k].tolist()]
    # different replications: different demonstrations, so different rewards
    assert reps[0].rewards["IRL"][0].tobytes() != reps[1].rewards["IRL"][0].tobytes()
    with pytest.raises(ValueError, match="differ in their runs"):
        ParkingReplications([reps[0], replicate_parking(7, sigmas=SIGMAS, **{**FULL, "methods": ("RL", "IRL", "HIRL")})])


def test_replication_inputs_are_checked_before_any_work():
    with pytest.raises(ValueError, match="seeds must contain at least one seed"):
        run_parking_replications([])
    with pytest.raises(ValueError, match="non-negative"):
        run_parking_replications([3, -1])
    with pytest.raises(ValueError, match="distinct"):
        run_parking_replications([3, 3])
    with pytest.raises(TypeError, match="demo_seed"):
        run_parking_replications([3], demo_seed=0)
    with pytest.raises(TypeError, match="seeds"):
        run_parking_replication(3, seeds=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        replication_seeds(-2)
    with pytest.raises(ValueError, match="n_jobs"):
        run_parking_replications([3], n_jobs=0)


def test_fit_tol_is_the_maxent_gtol_of_every_learned_reward():
    """fit_tol reaches MaxEntIRL as its L-BFGS gtol: a loose one stops the fits earlier (fewer
    iterations) with a different reward, None is the default fit bit for bit, and a
    non-positive one is refused before any work."""
    base = run_parking_condition(demo_seed=3, seeds=[1], **TINY)
    same = run_parking_condition(demo_seed=3, seeds=[1], fit_tol=None, **TINY)
    loose = run_parking_condition(demo_seed=3, seeds=[1], fit_tol=1e-1, **TINY)
    for m in ("IRL", "HIRL"):
        assert base.problems[m].info["n_iter"] == same.problems[m].info["n_iter"]
        assert np.asarray(base.rewards[m][0]).tobytes() == np.asarray(same.rewards[m][0]).tobytes()
        assert loose.problems[m].info["n_iter"] < base.problems[m].info["n_iter"], m
        assert np.asarray(loose.rewards[m][0]).tobytes() != np.asarray(base.rewards[m][0]).tobytes(), m
    with pytest.raises(ValueError, match="fit_tol"):
        run_parking_condition(demo_seed=3, seeds=[1], fit_tol=0.0, **TINY)
