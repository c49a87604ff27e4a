"""Tests of hirl.linear_q: the linear learner is the tabular one under one-hot features,
the RBF map is the stated formula, and the update is linear semi-gradient Q-learning."""

import numba as nb
import numpy as np
import pytest

from hirl.discretize import RolloutEvaluator, UniformDiscretizer
from hirl.envs.parking import ParkingSimulator
from hirl.parking import parking_discretizer
from hirl.linear_q import (CellFeatures, LinearRolloutEvaluator, RBFFeatures, parking_features,
                        linear_q_learning)
from hirl.simulated_rl import CompiledDomain, parking_domain, region_advance, simulated_q_learning

SIM = ParkingSimulator()
DOM = parking_domain(SIM)
# a coarse grid: few cells, so that cells are revisited and Q tables move within a few episodes
DISC = parking_discretizer(x_width=0.4, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
_, PO_MAP = DISC.project([0, 1, 2])


def _augmented_setup(seed=0):
    rng = np.random.default_rng(seed)
    regions = rng.random((2, DISC.n_cells)) < 0.3
    adv = region_advance(regions)
    reward = rng.normal(0.0, 0.1, size=(adv.shape[0], DISC.n_cells))
    return adv, reward


@pytest.mark.parametrize("observe", ["FO", "PO"])
@pytest.mark.parametrize("case", ["natural", "augmented"])
def test_one_hot_features_reproduce_the_tabular_learner_bit_for_bit(observe, case):
    kw = dict(seeds=[0, 3, 5], episodes=120, eval_every=40, eval_episodes=15, eval_seed=11,
              epsilon=0.3, learning_rate=0.1, discount=0.9)
    dims = None if observe == "FO" else [0, 1, 2]
    feats = CellFeatures(DISC, dims=dims)
    L0 = feats.n_features
    base = np.arange(DISC.n_cells) if observe == "FO" else PO_MAP
    if case == "natural":
        # natural reward; q_init 1 makes every step move the table (with 0 the tables stay
        # at zero until a success and the comparison would be trivial)
        kw.update(q_init=1.0)
        tab = simulated_q_learning(DOM, DISC, observation=base, **kw)
        lin = linear_q_learning(DOM, feats, **kw)
        P = 1
    else:
        adv, reward = _augmented_setup()
        P = adv.shape[0]
        obs = np.arange(P)[:, None] * L0 + base[None, :]
        tab = simulated_q_learning(DOM, DISC, reward=reward, success_reward=2.0, failure_reward=-0.5,
                                   advance=adv, observation=obs, **kw)
        lin = linear_q_learning(DOM, feats, reward=reward, success_reward=2.0, failure_reward=-0.5,
                             discretizer=DISC, advance=adv, **kw)
    n = len(kw["seeds"])
    assert lin.weights.shape == (n, P, L0, 9)
    np.testing.assert_array_equal(lin.weights.reshape(n, P * L0, 9), tab.Q)
    np.testing.assert_array_equal(lin.curve, tab.curve)
    np.testing.assert_array_equal(lin.steps, tab.steps)
    np.testing.assert_array_equal(lin.outcome, tab.outcome)
    np.testing.assert_array_equal(lin.checks, tab.eval_episodes)
    # the comparison is not trivial: the tables moved, and differ between seeds
    assert np.unique(tab.Q).size > 50
    assert not np.array_equal(tab.Q[0], tab.Q[1])
    if case == "augmented":  # a later progress block was learned in
        assert np.any(lin.weights[:, 1:] != 0.0)


@pytest.mark.parametrize("augmented", [False, True])
def test_linear_evaluator_with_one_hot_features_is_the_rollout_evaluator(augmented):
    rng = np.random.default_rng(4)
    sim = ParkingSimulator(init_sigma=0.05, obstacle_sigma=0.02)  # varied start states
    dom = parking_domain(sim)
    feats = CellFeatures(DISC)
    C = DISC.n_cells
    if augmented:
        adv, _ = _augmented_setup(1)
        P = adv.shape[0]
        obs = np.arange(P)[:, None] * C + np.arange(C)[None, :]
        ref = RolloutEvaluator(sim, DISC, episodes=60, seed=9, observation=obs, advance=adv)
        lin = LinearRolloutEvaluator(dom, feats, episodes=60, seed=9, discretizer=DISC, advance=adv)
    else:
        P = 1
        ref = RolloutEvaluator(sim, DISC, episodes=60, seed=9)
        lin = LinearRolloutEvaluator(dom, feats, episodes=60, seed=9)
    # random tables with ties (values on a coarse lattice): ties must go to the lowest action
    Q = np.round(rng.random((4, P * C, 9)) * 3) / 3
    a = ref.rollout(Q.argmax(axis=2))
    b = lin.rollout(Q.reshape(4, P, C, 9))
    np.testing.assert_array_equal(b.steps, a.steps)
    np.testing.assert_array_equal(b.success, a.success)
    np.testing.assert_array_equal(b.failure, a.failure)
    np.testing.assert_array_equal(lin(Q.reshape(4, P, C, 9)), ref(Q))
    assert np.unique(a.steps).size > 20  # varied episodes: a wrong action or noise draw would show


def _brute_rbf(X, low, high, n, periodic):
    """Normalized product of Gaussians written directly from the definition."""
    X = np.atleast_2d(X)
    g_all = []
    for d in range(len(n)):
        if periodic[d]:
            h = (high[d] - low[d]) / n[d]
            c = low[d] + (np.arange(n[d]) + 0.5) * h
            diff = X[:, d:d + 1] - c[None, :]
            P = high[d] - low[d]
            diff = (diff + P / 2) % P - P / 2
        else:
            h = (high[d] - low[d]) / (n[d] - 1)
            c = np.linspace(low[d], high[d], n[d])
            diff = np.clip(X[:, d:d + 1], low[d], high[d]) - c[None, :]
        g_all.append(np.exp(-0.5 * (diff / h) ** 2))
    out = g_all[0]
    for g in g_all[1:]:
        out = (out[:, :, None] * g[:, None, :]).reshape(X.shape[0], -1)
    return out / out.sum(axis=1, keepdims=True)


def test_untruncated_rbf_features_are_the_formula():
    low, high, n, per = [0.0, -1.0, -np.pi], [2.0, 1.0, np.pi], [5, 3, 8], [False, False, True]
    f = RBFFeatures(low, high, n, per, cutoff=None)
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(-0.5, 2.5, 300), rng.uniform(-1.5, 1.5, 300), rng.uniform(-7, 7, 300)])
    np.testing.assert_allclose(f.transform(X), _brute_rbf(X, low, high, n, per), rtol=1e-12, atol=1e-15)
    # with dims the other coordinates are ignored
    g = RBFFeatures(low, high, n, per, dims=[0, 2], cutoff=None)
    np.testing.assert_allclose(g.transform(X), _brute_rbf(X[:, [0, 2]], [0.0, -np.pi], [2.0, np.pi], [5, 8],
                                                          [False, True]), rtol=1e-12, atol=1e-15)


def test_parking_rbf_features_sum_to_one_and_are_symmetric_in_heading():
    f = parking_features(DISC)
    assert f.n_features == int(np.prod(f.n_centres))
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(-1.6, 1.6, 500), rng.uniform(-1, 1, 500), rng.uniform(-7, 7, 500),
                         rng.uniform(-0.3, 0.3, 500)])
    Phi = f.transform(X)
    np.testing.assert_allclose(Phi.sum(axis=1), 1.0, atol=1e-12)
    assert Phi.min() >= 0.0
    # periodic: theta and theta +- 2 pi give the same features
    for k in (-1, 1):
        Y = X.copy()
        Y[:, 2] += 2 * np.pi * k
        np.testing.assert_allclose(f.transform(Y), Phi, atol=1e-12)
    # mirror symmetry about a heading centre: phi_{k0 + i}(c + delta) = phi_{k0 - i}(c - delta)
    h = f.untruncated()
    heads = RBFFeatures([-np.pi], [np.pi], [12], [True], cutoff=3.0)
    for hf in (heads, heads.untruncated()):
        c = hf.centres[0]
        for k0 in (0, 5, 11):
            for delta in (0.1, 0.37, 1.3):
                a = hf.transform([[c[k0] + delta]])[0]
                b = hf.transform([[c[k0] - delta]])[0]
                i = np.arange(12)
                np.testing.assert_allclose(a[(k0 + i) % 12], b[(k0 - i) % 12], atol=1e-12)
    # the parking map's centre 0 of heading is at heading 0 (the parked heading)
    assert np.isclose(h.centres[2][0], 0.0)


def test_truncation_error_within_the_stated_bound():
    for cutoff in (1.5, 2.0, 3.0):
        f = parking_features(DISC, cutoff=cutoff)
        full = f.untruncated()
        rng = np.random.default_rng(2)
        X = np.column_stack([rng.uniform(-1.8, 1.8, 3000), rng.uniform(-1, 1, 3000),
                             rng.uniform(-4, 4, 3000), rng.uniform(-0.3, 0.3, 3000)])
        T, U = f.transform(X), full.transform(X)
        err = np.abs(T - U).sum(axis=1)
        bound = f.truncation_bound()
        assert err.max() <= bound
        assert err.max() > 0.1 * bound  # truncation does something, and the bound is not vacuous
        # the truncated map is the untruncated one restricted to the window and renormalized
        on = T > 0
        ratio = T[on] / U[on]
        rows = np.nonzero(on)[0]
        for r in np.unique(rows)[:50]:
            v = ratio[rows == r]
            np.testing.assert_allclose(v, v[0], rtol=1e-10)
        assert int(on.sum(axis=1).max()) <= f.max_active
    assert parking_features(DISC, cutoff=3.0).truncation_bound() < 0.06


# --- a hand-computable case: a 1-d track, one action ---------------------------------

@nb.njit(cache=True)
def _track_step(s, a, u, p, out):
    out[0] = s[0] + 1.0
    return 1 if out[0] >= 2.0 else 0


@nb.njit(cache=True)
def _track_coords(s, p, out):
    out[0] = s[0]


def _track(max_steps):
    reset = lambda n, rng: np.full((int(n), 1), 0.5)  # noqa: E731
    return CompiledDomain(_track_step, _track_coords, np.zeros(1), 1, max_steps, 1, reset, None)


def test_semi_gradient_update_by_hand():
    """Start at 0.5, step to 1.5, then success at 2.5. RBF centres 0 and 2, width 2."""
    f = RBFFeatures([0.0], [2.0], [2], cutoff=None)
    phi = lambda x: (lambda g: g / g.sum())(np.exp(-0.5 * ((x - np.array([0.0, 2.0])) / 2.0) ** 2))  # noqa: E731
    p0, p1 = phi(0.5), phi(1.5)
    alpha, gamma = 0.1, 0.9
    res = linear_q_learning(_track(10), f, seeds=[0], episodes=2, learning_rate=alpha, discount=gamma,
                         epsilon=0.0, eval_every=2, eval_episodes=1)
    w = np.zeros(2)
    # episode 1: Q(s0) = 0, target gamma * Q(s1) = 0: no change; then success at s1
    w = w + alpha * (1.0 - w @ p1) * p1
    # episode 2: the target is not differentiated (semi-gradient), and Q(s1) is read
    # after the update at s0 (the features overlap)
    w = w + alpha * (gamma * (w @ p1) - w @ p0) * p0
    w = w + alpha * (1.0 - w @ p1) * p1
    np.testing.assert_allclose(res.weights[0, 0, :, 0], w, rtol=1e-14)
    np.testing.assert_array_equal(res.outcome, [[1, 1]])
    np.testing.assert_array_equal(res.steps, [[2, 2]])
    assert res.curve[0, 0] == 1.0  # the only action reaches the end: the evaluator scores success


def test_time_limit_bootstraps_and_q_init_is_the_initial_value():
    f = RBFFeatures([0.0], [2.0], [2], cutoff=None)
    phi0 = f.transform([[0.5]])[0]
    res = linear_q_learning(_track(1), f, seeds=[0], episodes=1, q_init=1.0, learning_rate=0.1, discount=0.9,
                         epsilon=0.0, eval_every=1, eval_episodes=1)
    # one step, cut by the cap: target = 0 + 0.9 * Q(s1) = 0.9 (features sum to 1, so Q = q_init)
    np.testing.assert_allclose(res.weights[0, 0, :, 0], 1.0 + 0.1 * (0.9 - 1.0) * phi0, rtol=1e-14)
    np.testing.assert_array_equal(res.outcome, [[0]])


def test_rbf_learner_deterministic_and_seed_independent_of_batch():
    f = parking_features(DISC)
    kw = dict(episodes=30, eval_every=15, eval_episodes=5, q_init=0.5)
    a = linear_q_learning(DOM, f, seeds=[0, 1, 2], **kw)
    b = linear_q_learning(DOM, f, seeds=[2], **kw)
    c = linear_q_learning(DOM, f, seeds=[0, 1, 2], **kw)
    np.testing.assert_array_equal(a.weights, c.weights)
    np.testing.assert_array_equal(a.weights[2], b.weights[0])
    np.testing.assert_array_equal(a.steps[2], b.steps[0])
    assert not np.array_equal(a.weights[0], a.weights[1])


def test_bad_inputs():
    with pytest.raises(ValueError, match="n_centres must be at least 1"):
        RBFFeatures([0, 0], [1, 1], [3, 0])
    with pytest.raises(ValueError, match="low < high"):
        RBFFeatures([0, 1], [1, 1], [3, 3])
    with pytest.raises(ValueError, match="finite"):
        RBFFeatures([0, -np.inf], [1, 1], [3, 3])
    with pytest.raises(ValueError, match="n_centres must be integers"):
        RBFFeatures([0], [1], [2.5])
    with pytest.raises(ValueError, match="cutoff"):
        RBFFeatures([0], [1], [3], cutoff=0.5)
    with pytest.raises(ValueError, match="dims must be distinct"):
        RBFFeatures([0, 0], [1, 1], [3, 3], dims=[0, 0])
    with pytest.raises(ValueError, match="periodic must have length"):
        RBFFeatures([0, 0], [1, 1], [3, 3], periodic=[True])
    with pytest.raises(ValueError, match="points must have shape"):
        RBFFeatures([0, 0], [1, 1], [3, 3]).transform(np.zeros((2, 3)))
    with pytest.raises(TypeError, match="UniformDiscretizer"):
        CellFeatures(object())
    f = parking_features(DISC)
    kw = dict(seeds=[0], episodes=5)
    with pytest.raises(TypeError, match="CompiledDomain"):
        linear_q_learning(object(), f, **kw)
    with pytest.raises(TypeError, match="features must be"):
        linear_q_learning(DOM, object(), **kw)
    with pytest.raises(ValueError, match="features read 1 coordinates"):
        linear_q_learning(DOM, RBFFeatures([0], [1], [3]), **kw)
    with pytest.raises(ValueError, match="epsilon"):
        linear_q_learning(DOM, f, epsilon=1.5, **kw)
    with pytest.raises(ValueError, match="learning_rate"):
        linear_q_learning(DOM, f, learning_rate=0.0, **kw)
    with pytest.raises(ValueError, match="episodes must be a positive integer"):
        linear_q_learning(DOM, f, seeds=[0], episodes=0)
    with pytest.raises(ValueError, match="seeds must be"):
        linear_q_learning(DOM, f, seeds=[0.5], episodes=5)
    with pytest.raises(ValueError, match="pass the discretizer"):
        linear_q_learning(DOM, f, reward=np.zeros(DISC.n_cells), **kw)
    with pytest.raises(ValueError, match="reward must have shape"):
        linear_q_learning(DOM, f, reward=np.zeros(3), discretizer=DISC, **kw)
    with pytest.raises(ValueError, match="reward must be finite"):
        r = np.zeros(DISC.n_cells)
        r[3] = np.nan
        linear_q_learning(DOM, f, reward=r, discretizer=DISC, **kw)
    with pytest.raises(ValueError, match="success_reward must be finite"):
        linear_q_learning(DOM, f, success_reward=np.inf, **kw)
    with pytest.raises(ValueError, match="advance values"):
        linear_q_learning(DOM, f, advance=np.full((2, DISC.n_cells), 5), discretizer=DISC, **kw)
    with pytest.raises(ValueError, match="advance must have shape"):
        linear_q_learning(DOM, f, advance=np.zeros((2, 3), dtype=int), discretizer=DISC, **kw)
    with pytest.raises(ValueError, match="discretizer has 2 dimensions"):
        linear_q_learning(DOM, f, reward=np.zeros(4), discretizer=UniformDiscretizer([0, 0], [1, 1], [2, 2]), **kw)
    ev = LinearRolloutEvaluator(DOM, f, episodes=3)
    with pytest.raises(ValueError, match="weights must have shape"):
        ev(np.zeros((2, 1, 5, 9)))
    with pytest.raises(ValueError, match="pass the discretizer"):
        LinearRolloutEvaluator(DOM, f, advance=np.zeros((1, DISC.n_cells), dtype=int))


def _tiles_by_hand(disc, n_tilings, x):
    """Tile coding written out: the active feature of each tiling, from the definition."""
    D = disc.n_dims
    tiles = [int(b) + (0 if p else 1) for b, p in zip(disc.bins, disc.periodic)]
    out = []
    for t in range(n_tilings):
        f = 0
        for d in range(D):
            shift = ((t * (2 * d + 1)) % n_tilings) / n_tilings
            k = int(np.floor((x[d] - disc.low[d]) / disc.width[d] + shift))
            k = k % int(disc.bins[d]) if disc.periodic[d] else min(max(k, 0), int(disc.bins[d]))
            f = f * tiles[d] + k
        out.append(t * int(np.prod(tiles)) + f)
    return out


def test_tile_coding_matches_its_definition():
    from hirl.parking import parking_discretizer
    from hirl.linear_q import TileFeatures

    disc = parking_discretizer(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
    tf = TileFeatures(disc, n_tilings=4)
    rng = np.random.default_rng(0)
    pts = rng.uniform(disc.low - 0.2, disc.high + 0.2, size=(200, 4))  # some beyond the box
    Phi = tf.transform(pts)
    assert np.allclose(Phi.sum(axis=1), 1.0) and np.all((Phi > 0).sum(axis=1) == 4)
    for x, row in zip(pts, Phi):
        idx, val = tf.active(x)
        assert sorted(idx.tolist()) == sorted(_tiles_by_hand(disc, 4, x))
        assert np.allclose(val, 0.25) and np.array_equal(np.flatnonzero(row), np.sort(idx))
    # the heading is periodic: a full turn changes nothing
    turned = pts.copy()
    turned[:, 2] += 2 * np.pi
    assert np.array_equal(tf.transform(turned), Phi)
    # finer than one grid: two points in the same cell of tiling 0 differ in another tiling
    a = disc.low + 0.5 * disc.width
    b = a.copy()
    b[0] = a[0] - 0.45 * disc.width[0]    # same base cell, across a shifted boundary
    assert disc.transform(np.vstack([a, b]))[0] == disc.transform(np.vstack([a, b]))[1]
    assert not np.array_equal(tf.active(a)[0], tf.active(b)[0])
    # partial observation drops a coordinate; bad arguments are named
    assert TileFeatures(disc, 2, dims=[0, 1, 2]).n_features < tf.n_features
    with pytest.raises(ValueError, match="n_tilings"):
        TileFeatures(disc, 0)
    with pytest.raises(TypeError, match="UniformDiscretizer"):
        TileFeatures("grid")
