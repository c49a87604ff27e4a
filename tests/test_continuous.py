"""hirl.continuous: the paper's methods on a discretized continuous domain (the acrobot)."""

import numpy as np
import pytest

from hirl import continuous as C
from hirl import registry
from hirl.augment import augment_mdp, encode_progress
from hirl.discretize import RolloutEvaluator, estimate_model
from hirl.continuous import acrobot_setup
from hirl.domains.acrobot.env import AcrobotSimulator, tip_height
from hirl.domains.acrobot.features import features
from hirl.domains.acrobot.expert import swing_up_action
from hirl.experiment import ExperimentSettings, ModelTask, run_experiment
from hirl.experiments import QLearningSettings
from hirl.segmentation import SubGoal
from hirl.streams import sub_seed

BINS = (4, 4, 2, 2)  # 64 cells: small enough for fast tests


@pytest.fixture(scope="module")
def setup():
    return acrobot_setup(bins=BINS, samples_per_cell=8, irl_horizon=200)


@pytest.fixture(scope="module")
def model(setup):
    return estimate_model(setup.domain, setup.discretizer, samples_per_cell=8, seed=0)


@pytest.fixture(scope="module")
def demos(setup):
    return setup.demonstrate(3, 11)


def _subgoal(mean, cov):
    return SubGoal(np.asarray(mean, float), np.asarray(cov, float), 0.5, 2.0)


def test_subgoal_regions_equal_brute_force_containment(setup):
    F = setup.centre_features()
    rng = np.random.default_rng(0)
    goals = []
    for i in range(3):
        A = rng.normal(size=(6, 6))
        goals.append(_subgoal(F[rng.integers(len(F))] + 0.1 * rng.normal(size=6), A @ A.T * 0.3 + np.eye(6) * 0.2))
    R = C.subgoal_regions(goals, F)
    for i, g in enumerate(goals):
        inv = np.linalg.inv(g.covariance)
        for c in range(len(F)):
            d = F[c] - g.mean
            inside = np.sqrt(d @ inv @ d) <= g.z_alpha
            assert R[i, c] == inside or (not any(
                np.sqrt((F[j] - g.mean) @ inv @ (F[j] - g.mean)) <= g.z_alpha for j in range(len(F)))
                and c == int(np.argmin([(F[j] - g.mean) @ inv @ (F[j] - g.mean) for j in range(len(F))])))
    # a far, tiny region contains no centre: it gets exactly the nearest one
    far = _subgoal(F[5] + 0.01, np.eye(6) * 1e-8)
    R = C.subgoal_regions([far], F)
    assert R.sum() == 1 and R[0, 5]
    # the cells of the sub-goal's own transition states are added
    R = C.subgoal_regions([far], F, subgoal_cells=[[7, 9]])
    assert np.flatnonzero(R[0]).tolist() == [5, 7, 9] or np.flatnonzero(R[0]).tolist() == [7, 9]
    with pytest.raises(ValueError, match="subgoal_cells must list cells"):
        C.subgoal_regions([far], F, subgoal_cells=[[1], [2]])
    with pytest.raises(ValueError, match="outside"):
        C.subgoal_regions([far], F, subgoal_cells=[[len(F)]])


def test_region_advance_is_algorithm_3():
    R = np.array([[1, 0, 0, 1], [0, 1, 0, 1]], dtype=bool)
    adv = C.region_advance(R)
    assert adv.shape == (3, 4)
    np.testing.assert_array_equal(adv, [[1, 0, 0, 1], [1, 2, 1, 2], [2, 2, 2, 2]])


class _CellRegion:
    """A region of the continuous state: the states whose cell is in a set."""

    def __init__(self, disc, cells):
        self.disc, self.cells = disc, np.asarray(cells, dtype=bool)

    def contains(self, X):
        return self.cells[self.disc.transform(X)]


def test_augmented_rollout_progress_is_algorithm_3_on_the_continuous_trajectory(setup):
    """The evaluator's (progress, cell) policy == a policy that runs Algorithm 3 on the history."""
    disc, sim = setup.discretizer, setup.domain
    Cn = disc.n_cells
    h = tip_height(setup.centre_states())
    R = np.stack([h > -1.5, h > -0.5, h > 0.5])  # ordered, nested: progress climbs with the swing
    k = R.shape[0]
    W = Cn + 2
    rng = np.random.default_rng(3)
    Q = rng.normal(size=(1, W * (k + 1), 3))
    ev_obs = np.arange(k + 1)[:, None] * W + np.arange(Cn)[None, :]
    ev = RolloutEvaluator(sim, disc, episodes=1, seed=4, observation=ev_obs, advance=C.region_advance(R),
                          horizon=150)
    out = ev.rollout(Q.argmax(axis=2))
    regions = [_CellRegion(disc, r) for r in R]
    # the same episode, the progress recomputed from the whole history at every step
    g = np.random.default_rng(4)
    S = sim.reset_batch(1, g)
    hist = [S[0]]
    progress = []
    for t in range(150):
        j = int(encode_progress(regions, np.array(hist))[-1].sum())
        progress.append(j)
        a = Q[0, j * W + disc.transform(S)[0]].argmax()
        S, ok, _ = sim.step_batch(S, np.array([a]), g)
        hist.append(S[0])
        if ok[0]:
            break
    assert out.steps[0, 0] == t + 1 and out.success[0, 0] == bool(ok[0])
    assert max(progress) >= 1  # the test exercises the progress


def test_tabular_policy_as_state_feedback_matches_the_evaluator(setup):
    disc, sim = setup.discretizer, setup.domain
    rng = np.random.default_rng(0)
    Q = rng.normal(size=(1, disc.n_cells + 2, 3))
    pol = Q[0].argmax(axis=1)
    ev = RolloutEvaluator(sim, disc, episodes=20, seed=9, horizon=300)
    direct = C.rollout_policy(sim, lambda s: pol[disc.transform(s)], episodes=20, seed=9, horizon=300)
    np.testing.assert_array_equal(ev.rollout(Q.argmax(axis=2)).success[0], direct)
    # and the demonstrator swings up in the simulator
    assert C.rollout_policy(sim, swing_up_action, episodes=20, seed=1).all()


def test_demo_cells_and_added_demonstrated_transitions(setup, model, demos):
    st, ac = C.demo_cells(model, setup.domain, demos)
    for i, d in enumerate(demos):
        T = len(d.actions)
        assert st[i, T] == model.success_state and np.all(st[i, T + 1:] == -1) and np.all(ac[i, T:] == -1)
        np.testing.assert_array_equal(st[i, :T], setup.discretizer.transform(d.states[:T]))
    mdp = C.with_demonstrations(model, st, ac)
    P, P0, A = mdp.P, model.mdp.P, 3
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    ok = ac >= 0
    s, a, s2 = st[:, :-1][ok], ac[ok], st[:, 1:][ok]
    assert np.all(P[s * A + a, s2] > 0)  # every demonstrated transition is possible now
    # one row by hand: (8 P0 + demo counts) / (8 + n_demo)
    row = s[0] * A + a[0]
    n_demo = np.zeros(mdp.n_states)
    np.add.at(n_demo, s2[(s * A + a) == row], 1.0)
    expect = (8 * P0[[row], :].toarray().ravel() + n_demo) / (8 + n_demo.sum())
    np.testing.assert_allclose(P[[row], :].toarray().ravel(), expect, atol=1e-12)
    # rows nobody demonstrated are unchanged
    untouched = np.setdiff1d(np.arange(model.n_cells * A), s * A + a)[:50]
    np.testing.assert_allclose(P[untouched].toarray(), P0[untouched].toarray())


def test_hirl_problem_lifts_demonstrations_through_their_own_subgoals(setup, model, demos):
    st, ac = C.demo_cells(model, setup.domain, demos)
    T0 = len(demos[0].actions)
    # regions: three cells demonstration 0 visits, in its order, each entered from elsewhere
    entries = [t for t in range(1, T0) if st[0, t] != st[0, t - 1]]
    picks = [entries[len(entries) // 4], entries[len(entries) // 2], entries[3 * len(entries) // 4]]
    R = np.zeros((3, model.n_cells), dtype=bool)
    for i, t in enumerate(picks):
        R[i, st[0, t]] = True
    # the IRL horizon must hold the longest demonstration (their lengths vary with the noise)
    prob = C.hirl_problem(model, st, ac, R, 0.99, max(200, max(len(d) for d in demos)))
    k = R.shape[0] + 1  # the success state is the last region
    assert prob.info["k"] == k and prob.eval_observation.shape == (k + 1, model.n_cells)
    assert prob.reward.shape == (model.mdp.n_states * (k + 1), 3)
    aug = augment_mdp(model.mdp, C._with_success(model, R))
    lifted = aug.lift_trajectories(st)
    j = aug.progress[lifted[0, : T0 + 1]]
    assert np.all(np.diff(j) >= 0) and j[-1] == k  # demonstration 0 completes the sequence
    assert j[picks[0]] >= 1 and j[picks[0] - 1] == 0 or R[0, st[0, : picks[0]]].any()
    # the learner's world is the plain model times progress: same dynamics in every block
    W = model.mdp.n_states
    np.testing.assert_allclose(prob.mdp.P[:W * 3, :].sum(axis=1), 1.0)


def test_tsc_endpoints_reward_is_minus_squared_distance_to_the_next_subgoal(setup, model):
    F = setup.centre_features()
    R = np.zeros((1, model.n_cells), dtype=bool)
    R[0, 3] = True
    mu = [F[3], F[10]]
    prob = C.tsc_endpoints_problem(model, R, mu, F)
    W = model.mdp.n_states
    r = prob.reward[:, 0]
    assert r[0 * W + 7] == pytest.approx(-np.sum((F[7] - F[3]) ** 2))
    assert r[1 * W + 7] == pytest.approx(-np.sum((F[7] - F[10]) ** 2))
    assert r[2 * W + 7] == 0.0 and r[model.success_state] == 0.0
    with pytest.raises(ValueError, match="need 2 centres"):
        C.tsc_endpoints_problem(model, R, mu[:1], F)


def test_worst_failure_ends_pin_the_crash_to_the_worst_state_and_pay_it_to_the_learner(setup, model, demos):
    """ends="worst_failure": success keeps its learned reward, the failure pays the lowest
    reward of any live state forever, in every progress block, and the learner is paid
    exactly that (the folded reward; on the step that ends an episode, gamma u)."""
    from hirl.irl import fold_absorbing

    st, ac = C.demo_cells(model, setup.domain, demos)
    H, g, W = max(200, max(len(d.actions) for d in demos)), 0.9, model.mdp.n_states
    irl = C.irl_problem(model, st, ac, g, H, ends="worst_failure")
    r = irl.info["step_reward"]
    assert irl.info["ends"] == "worst_failure"
    assert r[model.failure_state] == r[: model.n_cells].min()
    assert r[model.success_state] != r[model.failure_state]
    assert irl.info["failure_reward"] == pytest.approx(g * r[: model.n_cells].min() / (1 - g), rel=1e-12)
    np.testing.assert_allclose(irl.reward, fold_absorbing(model.mdp, r, g), rtol=0, atol=0)
    R = np.zeros((1, model.n_cells), dtype=bool)
    R[0, st[0, len(demos[0].actions) // 2]] = True
    hirl = C.hirl_problem(model, st, ac, R, g, H, ends="worst_failure")
    rh = hirl.info["step_reward"]
    fails = np.arange(rh.size) % W == model.failure_state
    assert np.all(rh[fails] == rh[~hirl.mdp.terminal].min())
    assert hirl.info["failure_reward"] == pytest.approx(g * rh[fails][0] / (1 - g), rel=1e-12)
    # TSC+Endpoints learns nothing: its absorbing failure already pays the worst cell
    F = setup.centre_features()
    mu = [F[3], F[10]]
    a = C.tsc_endpoints_problem(model, R, mu, F, ends="absorbing", discount=g)
    b = C.tsc_endpoints_problem(model, R, mu, F, ends="worst_failure", discount=g)
    np.testing.assert_array_equal(a.reward, b.reward)
    with pytest.raises(ValueError, match="ends must be one of"):
        C.irl_problem(model, st, ac, g, H, ends="worst")


def test_svm_learns_the_demonstrator(setup, demos):
    prob = C.svm_problem(demos, features, "linear", C=1.0, random_state=0)
    S = np.random.default_rng(0).uniform(-2, 2, size=(200, 4))
    assert np.mean(prob.policy(S) == swing_up_action(S)) > 0.9
    with pytest.raises(ValueError, match="kernel must be"):
        C.svm_problem(demos, features, "poly")


def test_runner_is_deterministic_and_scores_success_rates(setup):
    settings = QLearningSettings(episodes=40, eval_every=20, discount=0.99)
    kw = dict(methods=["RL", "IRL", "TSC+Endpoints", "HIRL", "Oracle", "SVM (RBF)"], seeds=range(2),
              settings=ExperimentSettings(n_demos=3, learner=settings, n_jobs=1, progress=False))
    a = run_experiment(ModelTask(setup, eval_episodes=5), **kw)
    b = run_experiment(ModelTask(setup, eval_episodes=5), **kw)
    assert a.eval_episodes.tolist() == [20, 40]
    for m in kw["methods"]:
        assert a.curves[m].shape == (2, 2)
        assert np.all((a.curves[m] >= 0) & (a.curves[m] <= 1))
        np.testing.assert_array_equal(a.curves[m], b.curves[m])
    assert set(a.metrics()) == set(kw["methods"])


def test_bad_inputs(setup, model, demos):
    with pytest.raises(ValueError, match="unknown methods"):
        run_experiment(ModelTask(setup), methods=["RL", "DQN"], settings=ExperimentSettings(progress=False))
    with pytest.raises(ValueError, match="seeds must contain at least one seed"):
        run_experiment(ModelTask(setup), methods=["RL"], seeds=[], settings=ExperimentSettings(progress=False))
    with pytest.raises(TypeError, match="needs settings.learner to be a QLearningSettings"):
        run_experiment(ModelTask(setup), methods=["RL"], settings=ExperimentSettings(learner={"episodes": 5}))
    with pytest.raises(ValueError, match="samples_per_cell must be a positive integer"):
        C.ContinuousSetup("x", AcrobotSimulator(), setup.discretizer, setup.demonstrate, features,
                          samples_per_cell=0)
    with pytest.raises(TypeError, match="batch-domain protocol"):
        C.ContinuousSetup("x", object(), setup.discretizer, setup.demonstrate, features)
    with pytest.raises(ValueError, match="at least one demonstration"):
        C.demo_cells(model, setup.domain, [])
    with pytest.raises(ValueError, match="cell regions must have shape"):
        C.hirl_problem(model, *C.demo_cells(model, setup.domain, demos), np.ones((2, 5), bool), 0.99, 200)
    with pytest.raises(ValueError, match="episodes must be a positive integer"):
        C.rollout_policy(setup.domain, swing_up_action, episodes=0, seed=0)


def test_planned_success_of_the_true_reward_matches_value_iteration_policy(setup, model):
    from hirl.mdp import value_iteration

    prob = C.rl_problem(model)
    v = C.planned_success(prob, setup, 0.99, 20, 3)
    _, Q, _ = value_iteration(model.mdp.with_horizon(None, 0.99), model.reward)
    ev = RolloutEvaluator(setup.domain, setup.discretizer, episodes=20, seed=3)
    assert v == float(ev(Q[None])[0])
    out = C.planned_success(prob, setup, 0.99, 20, 3, outcomes=True)
    assert out["success"] == v and out["success"] + out["failure"] + out["timeout"] == pytest.approx(1.0)
    # the runner records it per method when asked
    res = run_experiment(ModelTask(setup, eval_episodes=5), ["RL", "SVM (linear)"], [0],
                         ExperimentSettings(n_demos=2, learner=QLearningSettings(episodes=20, eval_every=20,
                                                                                  discount=0.99),
                                            n_jobs=1, progress=False, planned=True))
    assert 0.0 <= res.info["RL"][0]["planned"] <= 1.0 and "planned" not in res.info["SVM (linear)"][0]


def test_svm_regularization_is_chosen_on_held_out_demonstrations():
    """C='cv' picks the grid value with the best accuracy on held-out demonstrations."""
    from sklearn.model_selection import GroupKFold, cross_val_score
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    from hirl.domains.parking.env import ParkingSimulator
    from hirl.domains.parking.expert import demonstrate

    sim = ParkingSimulator()
    d = demonstrate(4, seed=3)
    f = lambda S: sim.coordinates(np.asarray(S))
    prob = C.svm_problem(d, f, "rbf", random_state=0)
    X = np.vstack([f(x.states[:-1]) for x in d])
    y = np.concatenate([x.actions for x in d])
    g = np.repeat(np.arange(4), [len(x) for x in d])
    scores = [cross_val_score(make_pipeline(StandardScaler(), SVC(kernel="rbf", C=c, random_state=0)), X, y,
                              groups=g, cv=GroupKFold(n_splits=4)).mean() for c in C.SVM_C_GRID["rbf"]]
    assert prob.info["C"] == C.SVM_C_GRID["rbf"][int(np.argmax(scores))]
    # a noiseless demonstrator is copied exactly enough to park, which C = 1 is not
    d0 = demonstrate(5, seed=0, noise=0.0)
    quiet = ParkingSimulator(noise=0.0)
    cv = C.svm_problem(d0, f, "linear", random_state=0)
    assert cv.info["C"] >= 100
    assert C.rollout_policy(quiet, cv.policy, episodes=5, seed=0).all()
    assert not C.rollout_policy(quiet, C.svm_problem(d0, f, "linear", C=1.0).policy, episodes=5, seed=0).any()
    for bad in (0.0, -1.0, "auto", float("nan")):
        with pytest.raises(ValueError, match="C must be"):
            C.svm_problem(d0, f, "linear", C=bad)
    with pytest.raises(ValueError, match="at least 2"):
        C.svm_problem(d0[:1], f, "linear")


def test_cell_clone_takes_the_majority_action_per_cell(setup):
    from types import SimpleNamespace

    disc, dom = setup.discretizer, setup.domain
    centres = dom.from_coordinates(disc.centers([0, 1, 5]))
    # cell 0 visited with actions 2, 2, 1; cell 1 with 0 and 2 (tie -> 0); cell 5 with 1
    demo = lambda cells, acts: SimpleNamespace(states=np.vstack([centres[cells], centres[:1]]), actions=np.array(acts))
    demos = [demo([0, 0, 1], [2, 2, 0]), demo([0, 1, 2], [1, 2, 1])]
    policy, visits = C.cell_clone_policy(demos, dom, disc, n_actions=3, default_action=1)
    assert policy[0] == 2 and policy[1] == 0 and policy[5] == 1
    assert visits[0] == 3 and visits[1] == 2 and visits[5] == 1 and visits.sum() == 6
    others = np.setdiff1d(np.arange(disc.n_cells), [0, 1, 5])
    assert np.all(policy[others] == 1) and np.all(visits[others] == 0)
    with pytest.raises(ValueError, match="actions outside"):
        C.cell_clone_policy([demo([0], [3])], dom, disc, n_actions=3)
    with pytest.raises(ValueError, match="default_action"):
        C.cell_clone_policy(demos, dom, disc, n_actions=3, default_action=3)


# --- the model grid rule shared by the acrobot and pinball chapters ------------------

def _written_out_plans(bins, seeds, discount, episodes):
    from hirl.discretize import estimate_model

    s = acrobot_setup(bins=bins, samples_per_cell=2)
    return [C.planned_success(C.rl_problem(estimate_model(s.domain, s.discretizer, samples_per_cell=2,
                                                            seed=sub_seed(d, 0))), s, discount, episodes,
                               sub_seed(d, 2)) for d in seeds]


def test_coarsest_planning_grid_follows_its_rule():
    cands, seeds = [(2, 2, 2, 2), (4, 4, 2, 2)], [0, 1]
    make = lambda b: acrobot_setup(bins=b, samples_per_cell=2)  # noqa: E731
    plans = {b: _written_out_plans(b, seeds, 0.99, 5) for b in cands}
    means = [float(np.mean(plans[b])) for b in cands]
    assert means[0] < means[1] < 1.0  # what makes the three cases below distinct
    # the first candidate whose mean reaches the level
    bins, rows, ok = C.coarsest_planning_grid(make, cands, seeds, discount=0.99, min_success=means[1],
                                              eval_episodes=5)
    assert ok and bins == cands[1]
    assert [r[2] for r in rows] == means and [r[3] for r in rows] == [min(plans[b]) for b in cands]
    assert [r[1] for r in rows] == [16, 64] and [r[0] for r in rows] == [str(b) for b in cands]
    # none qualifies: the best mean, flagged
    bins, rows, ok = C.coarsest_planning_grid(make, cands[::-1], seeds, discount=0.99, min_success=1.0,
                                              eval_episodes=5)
    assert not ok and bins == cands[1]
    # every candidate qualifies: the coarsest, and with stop_at_first only its row
    bins, rows, ok = C.coarsest_planning_grid(make, cands, seeds, discount=0.99, min_success=0.0, eval_episodes=5,
                                              stop_at_first=True)
    assert ok and bins == cands[0] and len(rows) == 1 and rows[0][2] == means[0]


def test_coarsest_planning_grid_checks_its_input():
    make = lambda b: acrobot_setup(bins=b, samples_per_cell=2)  # noqa: E731
    with pytest.raises(ValueError, match="non-empty"):
        C.coarsest_planning_grid(make, [], [0], discount=0.9, min_success=0.5, eval_episodes=2)
    with pytest.raises(ValueError, match="min_success"):
        C.coarsest_planning_grid(make, [(2, 2, 2, 2)], [0], discount=0.9, min_success=1.5, eval_episodes=2)
    with pytest.raises(TypeError, match="make_setup"):
        C.coarsest_planning_grid(None, [(2, 2, 2, 2)], [0], discount=0.9, min_success=0.5, eval_episodes=2)


def test_reward_returns_sum_the_learners_pay_along_a_written_out_rollout():
    """Zero weights: the greedy policy ties to action 0; its discounted return of the
    distance reward, rolled out by hand, is what reward_returns reports."""
    from hirl.domains.acrobot.env import goal_distance
    from hirl.linear_q import CellFeatures

    s = acrobot_setup(bins=(4, 4, 2, 2), samples_per_cell=2)
    model = estimate_model(s.domain, s.discretizer, samples_per_cell=2, seed=0)
    prob = C.distance_problem(model, s, goal_distance)
    f = CellFeatures(s.discretizer)
    out = C.reward_returns(s, prob, model, f, np.zeros((1, f.n_features, 3)), 0.9, episodes=3, seed=7)
    rng = np.random.default_rng(7)
    S = s.domain.reset_batch(3, rng)
    cost = goal_distance(s.centre_states()) ** 2
    ret, alive, g = np.zeros(3), np.ones(3, bool), 1.0
    starts, at_start, steps = set(s.discretizer.transform(s.domain.coordinates(S)).tolist()), 0, 0
    for _ in range(s.domain.max_steps):
        c = s.discretizer.transform(s.domain.coordinates(S))
        at_start += sum(1 for i in range(3) if alive[i] and int(c[i]) in starts)
        steps += int(alive.sum())
        S, ok, _ = s.domain.step_batch(S, np.zeros(3, dtype=np.int64), rng)
        ret -= alive * g * cost[c]
        alive &= ~ok
        g *= 0.9
    assert out["learned_return"] == pytest.approx(ret.mean(), rel=1e-12)
    assert out["learned_success"] == 0.0  # a constant torque never swings up
    assert out["learned_at_start"] == at_start / steps
    with pytest.raises(ValueError, match="weights must have shape"):
        C.reward_returns(s, prob, model, f, np.zeros((2, f.n_features, 3)), 0.9, episodes=3, seed=7)


def test_reward_registry_builds_what_the_builders_build(setup, model, demos):
    """Each registered method is its builder with the replication's inputs (same reward, bit
    for bit), RL switches to the distance reward when given one, and a method that needs the
    segmentation refuses to build without it."""
    st, ac = C.demo_cells(model, setup.domain, demos)
    H = max(200, max(len(d) for d in demos))
    F = setup.centre_features()
    R = np.zeros((1, model.n_cells), dtype=bool)
    R[0, 3] = True
    mu = np.stack([F[3], F[10]])
    dist = lambda S: np.abs(tip_height(S) - 1.0)  # noqa: E731
    x = C.RewardInputs(setup, model, st, ac, 0.99, H, R, mu, None)
    direct = {
        "RL": C.rl_problem(model),
        "RL (success)": C.rl_problem(model),
        "IRL": C.irl_problem(model, st, ac, 0.99, H),
        "TSC+Endpoints": C.tsc_endpoints_problem(model, R, mu, F, discount=0.99),
        "HIRL": C.hirl_problem(model, st, ac, R, 0.99, H),
    }
    for m, want in direct.items():
        got = registry.build(m, x)
        np.testing.assert_array_equal(got.reward, want.reward)
        assert got.method == m
    d = registry.build("RL", C.RewardInputs(setup, model, st, ac, 0.99, H, distance=dist))
    np.testing.assert_array_equal(d.reward, C.distance_problem(model, setup, dist).reward)
    assert not np.array_equal(d.reward, direct["RL"].reward)
    with pytest.raises(ValueError, match="needs the learned sub-goals"):
        registry.build("HIRL", C.RewardInputs(setup, model, st, ac, 0.99, H))
    with pytest.raises(ValueError, match="K-RL has no continuous form"):
        registry.build("K-RL", x)
    with pytest.raises(ValueError, match="need the demonstrations themselves"):
        registry.build("SVM (linear)", x)
    # the SVMs are the registry's too: the same policy as svm_problem with the inputs' seed and options
    xs = C.RewardInputs(setup, model, st, ac, 0.99, H, demos=demos, seed=3, svm_kwargs={"rbf": {"C": 10.0}})
    S = np.random.default_rng(1).uniform(-2, 2, size=(50, 4))
    want = C.svm_problem(demos, setup.featurize, "rbf", C=10.0, random_state=3)
    assert np.array_equal(registry.build("SVM (RBF)", xs).policy(S), want.policy(S))
    assert set(C.CONTINUOUS_METHODS) <= set(registry.names("continuous"))
    assert set(C.SIMULATED_METHODS) <= set(registry.names("continuous"))
