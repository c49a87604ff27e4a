"""Tests of hirl.segmentation (Transition State Clustering, paper Sec. IV, App. B).

The accuracy tests run on seeds that were never looked at while the method and its
defaults were developed (development used seeds 0-9); their thresholds (precision and
recall 0.9, tolerance 3 steps, the stated sub-goal distances) were fixed before they
were first run.
"""


import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture

from hirl.segmentation import (
    SubGoal,
    TransitionStateClustering,
    gaussian_conditional,
    least_squares_dynamics,
    match_transitions,
    smooth_labels,
    stack_windows,
    transition_precision_recall,
)
from hirl.segmentation import _merge_overlapping, stack_displacement_windows
from hirl.synthetic import AGENT_TARGETS, VEHICLE_DT, VEHICLE_SPEED, feedback_controllers, switched_linear_system

HELD_OUT_SEEDS = range(1000, 1010)
TOLERANCE = 3  # [steps] a detected transition within 3 steps of a true switch is correct


# -- building blocks ----------------------------------------------------------


def test_stack_windows_oldest_step_first():
    x = np.arange(12.0).reshape(6, 2)
    W = stack_windows(x, 3)
    assert W.shape == (4, 6)
    np.testing.assert_array_equal(W[0], np.r_[x[0], x[1], x[2]])
    np.testing.assert_array_equal(W[-1], np.r_[x[3], x[4], x[5]])
    np.testing.assert_array_equal(stack_windows(x, 1), x)


def test_displacement_windows_are_the_net_move_over_the_window():
    x = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 2.0], [1.0, 2.0], [1.0, 1.0]])
    np.testing.assert_array_equal(stack_displacement_windows(x, 2), [[0, 2], [1, 1], [1, -1]])
    np.testing.assert_array_equal(stack_displacement_windows(x, 1, with_state=True)[:, :2], x[1:])


def test_smooth_labels():
    # a b a -> a a a (the authors' smoothing); a b c -> a a c; ends never transitions.
    assert smooth_labels(np.array([0, 0, 1, 0, 0])).tolist() == [0, 0, 0, 0, 0]
    assert smooth_labels(np.array([0, 0, 1, 2, 2])).tolist() == [0, 0, 0, 2, 2]
    assert smooth_labels(np.array([3, 0, 0, 1, 1, 2])).tolist() == [0, 0, 0, 1, 1, 1]
    assert smooth_labels(np.array([0, 0, 1, 1, 0, 0])).tolist() == [0, 0, 1, 1, 0, 0]
    assert smooth_labels(np.array([4, 5])).tolist() == [4, 4]


def test_match_transitions_is_a_maximum_matching():
    # Brute force: the maximum one-to-one matching within the tolerance, by the
    # Hungarian algorithm on a 0/1 weight matrix.
    rng = np.random.default_rng(0)
    for _ in range(300):
        d = rng.integers(0, 30, size=rng.integers(0, 6))
        s = rng.integers(0, 30, size=rng.integers(0, 6))
        tol = int(rng.integers(0, 4))
        if d.size and s.size:
            ok = (np.abs(d[:, None] - s[None, :]) <= tol).astype(float)
            r, c = linear_sum_assignment(-ok)
            best = int(ok[r, c].sum())
        else:
            best = 0
        assert match_transitions(d, s, tol) == best


def test_precision_recall_counts():
    true = [np.array([10, 20]), np.array([5])]
    p, r = transition_precision_recall([(0, 11), (0, 30), (1, 5), (1, 6)], true, tolerance=2)
    assert (p, r) == (2 / 4, 2 / 3)
    assert transition_precision_recall([], true) == (1.0, 0.0)
    with pytest.raises(ValueError, match="names demonstration 5"):
        transition_precision_recall([(5, 1)], true)


def test_subgoal_contains_known_answer():
    g = SubGoal(mean=np.array([1.0, 2.0]), covariance=np.diag([4.0, 1.0]), time=0.5, z_alpha=2.0)
    # Mahalanobis distance 2 is the boundary: (1 + 2*2 - eps, 2) inside, + eps outside.
    X = np.array([[1.0 + 3.999, 2.0], [1.0 + 4.001, 2.0], [1.0, 2.0 + 1.999], [1.0, 4.5]])
    np.testing.assert_array_equal(g.contains(X), [True, False, True, False])
    assert g.contains(np.array([1.0, 2.0])).shape == ()
    assert bool(g.contains(np.array([1.0, 2.0])))
    np.testing.assert_allclose(g.mahalanobis(X[:1]), [3.999 / 2])
    with pytest.raises(ValueError, match=r"points must have shape \(n, 2\) or \(2,\)"):
        g.contains(np.zeros(3))


# -- Appendix B ---------------------------------------------------------------


def test_gaussian_conditional_expectation_equals_least_squares():
    # Appendix B: for a Gaussian fitted to (x_t, x_{t+1}) by maximum likelihood, the
    # conditional expectation E[x_{t+1} | x_t] = K x_t + c is exactly the
    # least-squares regression of x_{t+1} on (x_t, 1).
    rng = np.random.default_rng(0)
    A = np.array([[0.9, 0.2, 0.0], [-0.1, 0.8, 0.1], [0.0, 0.3, 0.7]])
    b = np.array([0.5, -1.0, 0.2])
    x = np.zeros((501, 3))
    for t in range(500):
        x[t + 1] = A @ x[t] + b + rng.standard_normal(3)
    Z = np.hstack([x[:-1], x[1:]])
    mean, cov = Z.mean(axis=0), np.cov(Z, rowvar=False, bias=True)
    K, c = gaussian_conditional(mean, cov, 3)
    K_ls, c_ls = least_squares_dynamics(x[:-1], x[1:])
    np.testing.assert_allclose(K, K_ls, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(c, c_ls, rtol=1e-10, atol=1e-10)
    # ... and both estimate the true dynamics.
    np.testing.assert_allclose(K, A, atol=0.1)


def test_each_mixture_component_is_a_local_linear_model():
    # Two regimes living in different regions: a GMM on (x_t, x_{t+1}) has one
    # component per regime, and each component's conditional expectation is the
    # responsibility-weighted least-squares fit -- and close to the true A_i.
    rng = np.random.default_rng(1)
    A = [np.array([[0.9, 0.3], [-0.3, 0.9]]), np.array([[0.5, 0.0], [0.0, 0.95]])]
    centres = [np.array([5.0, 5.0]), np.array([-5.0, -5.0])]
    pairs = []
    for i in range(2):
        x = centres[i].copy()
        for _ in range(2000):
            y = centres[i] + A[i] @ (x - centres[i]) + 0.3 * rng.standard_normal(2)
            pairs.append(np.r_[x, y])
            x = y
    Z = np.array(pairs)
    gm = GaussianMixture(2, covariance_type="full", random_state=0).fit(Z)
    resp = gm.predict_proba(Z)
    for k in range(2):
        w = resp[:, k]
        mean = w @ Z / w.sum()
        cov = ((Z - mean) * w[:, None]).T @ (Z - mean) / w.sum()
        K, c = gaussian_conditional(mean, cov, 2)
        K_ls, c_ls = least_squares_dynamics(Z[:, :2], Z[:, 2:], weights=w)
        np.testing.assert_allclose(K, K_ls, atol=1e-8)
        np.testing.assert_allclose(c, c_ls, atol=1e-8)
        i = int(np.argmin([np.linalg.norm(gm.means_[k][:2] - m) for m in centres]))
        np.testing.assert_allclose(K, A[i], atol=0.05)


# -- the estimator: accuracy on held-out seeds --------------------------------


def _fit(data, seed, **kw):
    return TransitionStateClustering(random_state=seed, **kw).fit(data.demonstrations)


@pytest.fixture(scope="module")
def feedback_fits():
    out = []
    for seed in HELD_OUT_SEEDS:
        data = feedback_controllers(5, random_state=seed)
        out.append((data, _fit(data, seed)))
    return out


@pytest.fixture(scope="module")
def switched_fits():
    out = []
    for seed in HELD_OUT_SEEDS:
        data = switched_linear_system(5, random_state=seed)
        out.append((data, _fit(data, seed)))
    return out


def _pooled_precision_recall(fits, attr="transitions_"):
    matched = detected = true = 0
    for data, tsc in fits:
        found = getattr(tsc, attr)
        p, r = transition_precision_recall(found, data.switch_times, TOLERANCE)
        n_true = sum(len(s) for s in data.switch_times)
        matched += r * n_true
        detected += len(found)
        true += n_true
    return matched / max(detected, 1), matched / true


@pytest.mark.parametrize("system", ["feedback_fits", "switched_fits"])
def test_transitions_found_with_precision_and_recall_090(system, request):
    precision, recall = _pooled_precision_recall(request.getfixturevalue(system))
    assert precision >= 0.9 and recall >= 0.9, (precision, recall)


def test_feedback_subgoals_lie_in_the_true_target_regions(feedback_fits):
    # Stated distance: every true transition state lies in its target region rho_i
    # and the region is convex, so a correct sub-goal mean lies inside rho_i
    # (Mahalanobis distance <= z_alpha under the true (mu_i, Sigma_i)).
    recovered = total = 0
    for data, tsc in feedback_fits:
        means = np.array([g.mean for g in tsc.subgoals_]).reshape(-1, data.n_features)
        times = [g.time for g in tsc.subgoals_]
        assert times == sorted(times)
        for i, (mu, S) in enumerate(zip(data.subgoals, data.subgoal_covariances)):
            total += 1
            d = means - mu
            inside = np.einsum("ni,ij,nj->n", d, np.linalg.inv(S), d) <= data.z_alpha**2
            # Recovered: the i-th sub-goal in time order is in the i-th region.
            recovered += bool(len(means) == len(data.subgoals) and inside[i])
    assert recovered / total >= 0.9, recovered / total


def test_switched_subgoals_are_within_the_stated_distance(switched_fits):
    # Stated distance: a transition detected within TOLERANCE steps of the true switch
    # is at most TOLERANCE steps of travel (speed * dt per step) away from the true
    # transition state, so the mean of such transitions is within that distance of the
    # true sub-goal (the mean true transition state).
    radius = TOLERANCE * VEHICLE_SPEED * VEHICLE_DT
    near = reported = 0
    for data, tsc in switched_fits:
        means = np.array([g.mean for g in tsc.subgoals_]).reshape(-1, data.n_features)
        times = [g.time for g in tsc.subgoals_]
        assert times == sorted(times)
        dist = np.linalg.norm(means[:, None, :] - data.subgoals[None, :, :], axis=2)
        near += int(np.sum(dist.min(axis=1) <= radius))
        reported += len(means)
    assert near / max(reported, 1) >= 0.9, near / max(reported, 1)


def test_switched_subgoals_recovered(switched_fits):
    # Recall of the sub-goals themselves: each true sub-goal has a reported sub-goal
    # within the stated distance.
    radius = TOLERANCE * VEHICLE_SPEED * VEHICLE_DT
    hit = total = 0
    for data, tsc in switched_fits:
        means = np.array([g.mean for g in tsc.subgoals_]).reshape(-1, data.n_features)
        for mu in data.subgoals:
            total += 1
            hit += bool(len(means) and np.min(np.linalg.norm(means - mu, axis=1)) <= radius)
    assert hit / total >= 0.9, hit / total


def test_three_controllers_every_intermediate_target_in_95_percent_of_fits():
    # Appendix A: a point driven by three stable feedback controllers in turn, 5 demos.
    # Both intermediate targets (where the controller switches) must be recovered:
    # some sub-goal mean within 0.5 m (half the 1 m between targets), in at least
    # 95% of 40 fits (4 held-out demonstration seeds x 10 random_states). Stage 1 finds
    # every switch here; before stage 2 was fitted over (features, time) with
    # diagonal covariances and restarts, it returned one intermediate sub-goal
    # instead of two in 37 of 40 fits.
    targets = np.array(AGENT_TARGETS[:3])
    ok = total = 0
    for demo_seed in range(1000, 1004):
        data = feedback_controllers(5, targets=targets, random_state=demo_seed)
        for rs in range(10):
            tsc = TransitionStateClustering(random_state=rs).fit(data.demonstrations)
            means = np.array([g.mean for g in tsc.subgoals_]).reshape(-1, 2)
            total += 1
            ok += bool(len(means)) and all(
                np.min(np.linalg.norm(means - mu, axis=1)) <= 0.5 for mu in targets[:2])
    assert ok / total >= 0.95, (ok, total)


def test_overlapping_clusters_are_merged_and_distant_ones_kept():
    # Known answer: five points of one tight group split 4 + 1 by a mixture, and a
    # second group far away. The 4 + 1 regions overlap (the singleton lies within the
    # group's spread), so they are merged; the far group stays apart.
    rng = np.random.default_rng(0)
    a = rng.normal(0.0, 0.1, size=(5, 2))
    b = rng.normal(5.0, 0.1, size=(5, 2))
    Z = np.vstack([a, b])
    labels = np.array([0, 0, 0, 0, 1, 2, 2, 2, 2, 2])
    merged = _merge_overlapping(Z, labels, 2.45)
    assert merged.tolist() == [0] * 5 + [1] * 5
    # two far groups, each split: both merges happen, the groups stay two
    labels = np.array([0, 0, 1, 1, 1, 2, 2, 2, 3, 3])
    assert len(np.unique(_merge_overlapping(Z, labels, 2.45))) == 2


# -- the estimator: behaviour -------------------------------------------------


@pytest.fixture(scope="module")
def small():
    data = feedback_controllers(4, random_state=5)
    return data, TransitionStateClustering(random_state=0).fit(data.demonstrations)


def test_fitted_attributes(small):
    data, tsc = small
    assert tsc.n_features_in_ == 2 and tsc.converged_
    assert [lab.shape[0] for lab in tsc.labels_] == [x.shape[0] for x in data.demonstrations]
    for (i, t), x in zip(tsc.transitions_, tsc.transition_states_):
        np.testing.assert_array_equal(x, data.demonstrations[i][t])
        # first and last steps are never transitions
        assert 0 < t < data.demonstrations[i].shape[0] - 1
    assert tsc.transition_subgoal_.shape == (len(tsc.transitions_),)
    assert set(tsc.subgoal_transitions_) <= set(tsc.transitions_)
    for g in tsc.subgoals_:
        assert g.mean.shape == (2,) and g.covariance.shape == (2, 2)
        assert 0 <= g.time <= 1 and g.n_demonstrations == 4
        np.linalg.cholesky(g.covariance)


def test_deterministic(small):
    data, tsc = small
    again = TransitionStateClustering(random_state=0).fit(data.demonstrations)
    assert again.transitions_ == tsc.transitions_
    for a, b in zip(again.subgoals_, tsc.subgoals_):
        np.testing.assert_array_equal(a.mean, b.mean)
        np.testing.assert_array_equal(a.covariance, b.covariance)


def test_predict_reproduces_training_labels(small):
    data, tsc = small
    for x, lab in zip(data.demonstrations, tsc.labels_):
        np.testing.assert_array_equal(tsc.predict(x), lab)
    x = data.demonstrations[1]
    expected = [t for i, t in tsc.transitions_ if i == 1]
    np.testing.assert_array_equal(tsc.predict_transitions(x), expected)
    idx = tsc.subgoal_index(tsc.transition_states_)
    assert idx.shape == (len(tsc.transitions_),) and idx.min() >= -1


def test_assignment_matches_sklearn_predict_when_all_components_are_kept():
    # Pins the private scikit-learn method used for the mass-cut assignment.
    data = switched_linear_system(3, random_state=2)
    tsc = TransitionStateClustering(mass_threshold=1.0, min_demo_fraction=0.5, random_state=0)
    tsc.fit(data.demonstrations)
    Z = tsc._embed(stack_windows(data.demonstrations[0], 2))
    gm = tsc.segment_mixture_
    np.testing.assert_array_equal(tsc._assign(gm, np.arange(gm.n_components), Z), gm.predict(Z))


def test_kernel_embedding_keeps_subgoals_in_feature_space():
    data = feedback_controllers(3, random_state=4)
    tsc = TransitionStateClustering(kernel="rbf", n_kernel_components=6, random_state=0)
    tsc.fit(data.demonstrations)
    assert tsc.embedding_ is not None and tsc.embedding_.n_components == 6
    assert len(tsc.transitions_) > 0
    for g in tsc.subgoals_:
        assert g.mean.shape == (2,)


def test_single_demonstration_without_pruning():
    data = feedback_controllers(1, random_state=3)
    tsc = TransitionStateClustering(min_demo_fraction=0.0, random_state=0).fit(data.demonstrations)
    assert all(i == 0 for i, _ in tsc.transitions_)


def test_sklearn_estimator_protocol():
    tsc = TransitionStateClustering(window=3, prior_weight=2.0)
    assert tsc.get_params()["window"] == 3
    assert clone(tsc).get_params() == tsc.get_params()
    assert not hasattr(tsc, "transitions_")  # __init__ does no work


def test_nonconvergence_is_reported():
    data = feedback_controllers(2, random_state=0)
    with pytest.warns(ConvergenceWarning) as record:
        TransitionStateClustering(max_iter=1, random_state=0).fit(data.demonstrations)
    messages = [str(w.message) for w in record]
    assert any(m.startswith("the segmentation (Algorithm 1) DP-GMM did not converge") for m in messages)
    with pytest.raises(RuntimeError, match="did not converge in max_iter=1"):
        TransitionStateClustering(max_iter=1, on_nonconvergence="raise", random_state=0).fit(data.demonstrations)


# -- bad input ----------------------------------------------------------------


def _demos():
    rng = np.random.default_rng(0)
    return [rng.standard_normal((20, 3)), rng.standard_normal((25, 3))]


@pytest.mark.parametrize(
    "demos, err, match",
    [
        ([], ValueError, "demonstrations is empty"),
        ([np.zeros((10, 3)), np.zeros((10, 2))], ValueError, "ragged feature dimensions.*p=3.*p=2"),
        ([np.zeros((10, 3)), np.zeros(10)], ValueError, r"demonstration 1 must be 2-D.*\(10,\)"),
        ([np.zeros((10, 3)), np.zeros((2, 5, 3))], ValueError, "demonstration 1 must be 2-D"),
        ([np.zeros((10, 3)), np.zeros((1, 3))], ValueError, "demonstration 1 has 1 steps, shorter than the window of 2"),
        ([np.zeros((10, 3)), np.full((10, 3), np.nan)], ValueError, "demonstration 1 contains NaN or infinite"),
        ([np.full((10, 3), np.inf), np.zeros((10, 3))], ValueError, "demonstration 0 contains NaN or infinite"),
        ([np.zeros((10, 0)), np.zeros((10, 0))], ValueError, "demonstration 0 has no features"),
        ([np.zeros((10, 3)), [["a", "b", "c"]] * 10], ValueError, "demonstration 1 is not a numeric array"),
        (np.zeros((10, 3)), TypeError, "Wrap a single demonstration in a list"),
        ("abc", TypeError, "must be a list of arrays"),
    ],
)
def test_bad_demonstrations(demos, err, match):
    with pytest.raises(err, match=match):
        TransitionStateClustering().fit(demos)


def test_single_demonstration_with_pruning_is_refused():
    with pytest.raises(ValueError, match="single demonstration cannot be pruned with min_demo_fraction=0.9"):
        TransitionStateClustering().fit(_demos()[:1])


@pytest.mark.parametrize(
    "params, match",
    [
        ({"window": 0}, "window must be an integer >= 1"),
        ({"window": 2.0}, "window must be an integer >= 1"),
        ({"window": True}, "window must be an integer >= 1"),
        ({"n_components": 0}, "n_components must be an integer >= 1"),
        ({"max_iter": 0}, "max_iter must be an integer >= 1"),
        ({"kernel": "poly"}, "kernel must be None or 'rbf'"),
        ({"n_kernel_components": 0}, "n_kernel_components must be an integer >= 1"),
        ({"kernel_gamma": -1.0}, "kernel_gamma must be a positive number"),
        ({"weight_concentration_prior": 0.0}, "weight_concentration_prior must be a positive number"),
        ({"prior_weight": np.inf}, "prior_weight must be a positive number"),
        ({"subgoal_prior_weight": -2}, "subgoal_prior_weight must be a positive number"),
        ({"tol": 0}, "tol must be a positive number"),
        ({"mass_threshold": 0.0}, r"mass_threshold must lie in \(0, 1\]"),
        ({"mass_threshold": 1.5}, r"mass_threshold must lie in \(0, 1\]"),
        ({"min_demo_fraction": 1.0}, r"min_demo_fraction must lie in \[0, 1\)"),
        ({"min_demo_fraction": -0.1}, r"min_demo_fraction must lie in \[0, 1\)"),
        ({"alpha": 0.0}, r"alpha must lie in \(0, 1\)"),
        ({"on_nonconvergence": "ignore"}, "on_nonconvergence must be 'warn' or 'raise'"),
        ({"init_params": "spectral"}, "init_params must be one of"),
    ],
)
def test_bad_parameters(params, match):
    with pytest.raises(ValueError, match=match):
        TransitionStateClustering(**params).fit(_demos())


def test_window_longer_than_a_demonstration():
    with pytest.raises(ValueError, match="demonstration 0 has 20 steps, shorter than the window of 21"):
        TransitionStateClustering(window=21).fit(_demos())


def test_predict_errors(small):
    _, tsc = small
    with pytest.raises(ValueError, match="not fitted yet"):
        TransitionStateClustering().predict(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="trajectory has p=3 features, the model was fitted with p=2"):
        tsc.predict(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="trajectory contains NaN"):
        tsc.predict(np.full((5, 2), np.nan))
    with pytest.raises(ValueError, match="trajectory has 1 steps, shorter than the window"):
        tsc.predict(np.zeros((1, 2)))
