"""Tests of hirl.linear_q: the linear learner is the tabular one under one-hot features,
the RBF map is the stated formula, and the update is linear semi-gradient Q-learning."""

import numba as nb
import numpy as np
import pytest

from hirl.discretize import RolloutEvaluator, UniformDiscretizer
from hirl.domains.parking.env import ParkingSimulator, parking_domain
from hirl.linear_q import CellFeatures, LinearQResult, LinearRolloutEvaluator, RBFFeatures, linear_q_learning
from hirl.domains.parking.features import parking_discretizer
from hirl.parking import parking_features
from hirl.simulated_rl import CompiledDomain, region_advance, simulated_q_learning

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


def test_boyan_rate_decay_by_hand():
    """The same two episodes as above with the authors' decayed rate: episode e moves by
    alpha (N0 + 1) / (N0 + e^1.1); a small N0 makes the second episode's rate visibly smaller."""
    f = RBFFeatures([0.0], [2.0], [2], cutoff=None)
    phi = lambda x: (lambda g: g / g.sum())(np.exp(-0.5 * ((x - np.array([0.0, 2.0])) / 2.0) ** 2))  # noqa: E731
    p0, p1 = phi(0.5), phi(1.5)
    alpha, gamma, n0 = 0.1, 0.9, 2.0
    a1, a2 = alpha * (n0 + 1) / (n0 + 1.0), alpha * (n0 + 1) / (n0 + 2.0 ** 1.1)
    res = linear_q_learning(_track(10), f, seeds=[0], episodes=2, learning_rate=alpha, discount=gamma,
                            epsilon=0.0, eval_every=2, eval_episodes=1, rate_decay=n0)
    w = np.zeros(2)
    w = w + a1 * (1.0 - w @ p1) * p1
    w = w + a2 * (gamma * (w @ p1) - w @ p0) * p0
    w = w + a2 * (1.0 - w @ p1) * p1
    np.testing.assert_allclose(res.weights[0, 0, :, 0], w, rtol=1e-14)
    const = linear_q_learning(_track(10), f, seeds=[0], episodes=2, learning_rate=alpha, discount=gamma,
                              epsilon=0.0, eval_every=2, eval_episodes=1)
    assert not np.allclose(const.weights, res.weights)  # the decay is not a no-op
    for bad in (0.0, -1.0, np.nan, True, "100"):
        with pytest.raises(ValueError, match="rate_decay"):
            linear_q_learning(_track(10), f, seeds=[0], episodes=2, rate_decay=bad)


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
    from hirl.domains.parking.features import parking_discretizer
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


# --- the Fourier basis against its definition ------------------------------------------

def _fourier_by_hand(X, low, high, order, periodic):
    """The set of functions of FourierFeatures, written out: cos(pi c . u) over bounded dims;
    with periodic dims cos and sin of pi c_b . u_b + 2 pi k . u_p, k in {-n..n}, deduplicated."""
    import itertools

    X = np.atleast_2d(X)
    low, high, per = np.asarray(low, float), np.asarray(high, float), np.asarray(periodic, bool)
    U = (X - low) / (high - low)
    U = np.where(per, U - np.floor(U), np.clip(U, 0.0, 1.0))
    cols = {}
    rng_ = [range(-order, order + 1) if p else range(order + 1) for p in per]
    for c in itertools.product(*rng_):
        c = np.array(c)
        arg = np.pi * (U[:, ~per] @ c[~per]) + 2 * np.pi * (U[:, per] @ c[per])
        kp = c[per]
        if kp.size == 0 or not np.any(kp):
            cols[(tuple(c), "cos")] = np.cos(arg)
        elif np.any(c[~per]) or kp[np.flatnonzero(kp)[0]] > 0:
            cols[(tuple(c), "cos")] = np.cos(arg)
            cols[(tuple(c), "sin")] = np.sin(arg)
    return cols


@pytest.mark.parametrize("periodic", [[False, False, False], [False, True, False], [True, True, False]])
def test_fourier_features_are_the_written_out_basis(periodic):
    from hirl.linear_q import FourierFeatures

    low, high, order = [0.0, -np.pi, -2.0], [3.0, np.pi, 2.0], 2
    f = FourierFeatures(low, high, order, periodic)
    rng = np.random.default_rng(5)
    X = np.column_stack([rng.uniform(-0.5, 3.5, 400), rng.uniform(-9, 9, 400), rng.uniform(-2.5, 2.5, 400)])
    Phi = f.transform(X)
    ref = _fourier_by_hand(X, low, high, order, periodic)
    assert f.n_features == len(ref) == f.max_active
    for k in range(f.n_features):
        key = (tuple(int(v) for v in f.coefficients[k]), "sin" if f.phase[k] != 0 else "cos")
        np.testing.assert_allclose(Phi[:, k] / f.scale[k], ref[key], atol=1e-12)
    if not any(periodic):
        assert f.n_features == (order + 1) ** 3
    # scale: sqrt(s_i / sum s) with s_i = 1 / ||c_i|| (periodic k counts as frequency 2k)
    freq = np.where(np.asarray(periodic)[None, :], 2 * f.coefficients, f.coefficients)
    nrm = np.linalg.norm(freq, axis=1)
    s = np.where(nrm > 0, 1 / np.where(nrm > 0, nrm, 1), 1.0)
    np.testing.assert_allclose(f.scale, np.sqrt(s / s.sum()))
    assert np.all((Phi ** 2).sum(axis=1) <= 1 + 1e-12)
    # no two features are the same function: full column rank on random points
    assert np.linalg.matrix_rank(Phi) == f.n_features
    # periodic dims are periodic and continuous across the wrap
    for d in np.flatnonzero(periodic):
        Y = X.copy()
        Y[:, d] = low[d]
        Z = X.copy()
        Z[:, d] = high[d] - 1e-9
        np.testing.assert_allclose(f.transform(Y), f.transform(Z), atol=1e-7)
    # q_init sets Q everywhere
    np.testing.assert_allclose(Phi @ f.initial_weights(0.37), 0.37, atol=1e-12)


@pytest.mark.parametrize("order", [0, 1, 3])
def test_fourier_features_of_the_acrobot_learner_are_the_written_out_basis(order):
    # the kernel builds cos/sin of c . w from products over a grid of c; checked here on
    # the acrobot chapter's map (two periodic angles, two bounded velocities), points
    # beyond the box included (wrapped and clamped)
    from hirl.domains.acrobot.env import AcrobotSimulator
    from hirl.linear_q import FourierFeatures

    lo, hi = AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high
    per = [True, True, False, False]
    f = FourierFeatures(lo, hi, order, per)
    rng = np.random.default_rng(order)
    X = rng.uniform(np.asarray(lo) * 1.3, np.asarray(hi) * 1.3, (300, 4))
    Phi = f.transform(X)
    ref = _fourier_by_hand(X, lo, hi, order, per)
    assert f.n_features == len(ref)
    for k in range(f.n_features):
        key = (tuple(int(v) for v in f.coefficients[k]), "sin" if f.phase[k] != 0 else "cos")
        np.testing.assert_allclose(Phi[:, k] / f.scale[k], ref[key], rtol=0, atol=1e-12)
    # one point at a time through active(): the same values as the batch
    i, v = f.active(X[7])
    np.testing.assert_array_equal(i, np.arange(f.n_features))
    np.testing.assert_array_equal(v, Phi[7])


# --- a continuous-state chain: the learner reaches the value-iteration optimum ------------
# Position x in [0, N); action 1 moves +1, action 0 moves -1, each flipped with probability
# FLIP. Beyond the right end: success (pays 1); beyond the left end: failure (pays LEFT, a
# nearer but smaller prize). The start is uniform in [0, N): the fractional part of x never
# changes, so the cell floor(x) is a sufficient state and value iteration on the cells gives
# the optimum Q*(x) = Q*(floor(x)).
N_CH, FLIP_CH, LEFT_CH = 6, 0.1, 0.6


@nb.njit(cache=True)
def _chain_step(s, a, u, p, out):
    d = 1.0 if a == 1 else -1.0
    if u < p[0]:
        d = -d
    out[0] = s[0] + d
    if out[0] >= p[1]:
        return 1
    if out[0] < 0.0:
        return 2
    return 0


def _chain_domain(max_steps=60, start=None):
    if start is None:
        reset = lambda n, rng: rng.uniform(0.0, N_CH, size=(int(n), 1))  # noqa: E731
    else:
        reset = lambda n, rng: np.full((int(n), 1), float(start))  # noqa: E731
    return CompiledDomain(_chain_step, _track_coords, np.array([FLIP_CH, N_CH], dtype=np.float64), 2,
                          max_steps, 1, reset, None)


def _chain_vi(gamma):
    Q = np.zeros((N_CH, 2))
    for _ in range(3000):
        V = Q.max(axis=1)
        new = np.zeros_like(Q)
        for c in range(N_CH):
            for a in range(2):
                d = 1 if a == 1 else -1
                for st, pr in ((d, 1 - FLIP_CH), (-d, FLIP_CH)):
                    c2 = c + st
                    new[c, a] += pr * (1.0 if c2 >= N_CH else LEFT_CH if c2 < 0 else gamma * V[c2])
        Q = new
    return Q


@pytest.mark.parametrize("kind", ["cells", "tiles"])
def test_learner_reaches_the_value_iteration_optimum_on_a_continuous_chain(kind):
    from hirl.linear_q import TileFeatures

    gamma = 0.9
    disc = UniformDiscretizer([0.0], [float(N_CH)], [N_CH])
    feats = CellFeatures(disc) if kind == "cells" else TileFeatures(disc, 8)
    # a step moves Q(s, a) by alpha delta |phi|^2: 1 for a cell, 1/8 for 8 tilings; the same
    # effective rate for both
    lr = 0.02 if kind == "cells" else 0.02 * 8
    res = linear_q_learning(_chain_domain(), feats, seeds=range(6), episodes=4000, epsilon=1.0,
                            learning_rate=lr, discount=gamma, success_reward=1.0, failure_reward=LEFT_CH,
                            eval_every=4000, eval_episodes=5)
    q_star = _chain_vi(gamma)
    pol = q_star.argmax(axis=1)
    assert 0 < pol.sum() < N_CH  # the optimum goes left near the left end and right elsewhere
    xs = np.arange(N_CH) + 0.5  # cell centres
    Phi = feats.transform(xs[:, None])
    Q = np.einsum("cf,sfa->sca", Phi, res.weights[:, 0]).mean(axis=0)
    np.testing.assert_allclose(Q, q_star, atol=0.04)
    np.testing.assert_array_equal(Q.argmax(axis=1), pol)
    # a wrong discount is far from these values: the test can tell
    assert np.abs(_chain_vi(0.7) - q_star).max() > 0.1


# --- eligibility traces -------------------------------------------------------------------

def test_traces_by_hand_on_the_track():
    """Watkins Q(lambda) on 0.5 -> 1.5 -> success (one action: every step is greedy)."""
    f = RBFFeatures([0.0], [2.0], [2], cutoff=None)
    p0, p1 = f.transform([[0.5]])[0], f.transform([[1.5]])[0]
    alpha, gamma, lam = 0.1, 0.9, 0.7
    res = linear_q_learning(_track(10), f, seeds=[0], episodes=2, learning_rate=alpha, discount=gamma,
                            epsilon=0.0, eval_every=2, eval_episodes=1, trace_decay=lam, trace_tol=0.0)
    w = np.zeros(2)
    for _ in range(2):
        z = p0.copy()
        w = w + alpha * (gamma * (w @ p1) - w @ p0) * z
        z = gamma * lam * z + p1
        w = w + alpha * (1.0 - w @ p1) * z
    np.testing.assert_allclose(res.weights[0, 0, :, 0], w, rtol=1e-13)
    # without traces the first success does not reach s0's weights beyond the overlap
    res0 = linear_q_learning(_track(10), f, seeds=[0], episodes=2, learning_rate=alpha, discount=gamma,
                             epsilon=0.0, eval_every=2, eval_episodes=1)
    assert not np.allclose(res0.weights, res.weights)


@pytest.mark.parametrize("kind", ["tiles", "fourier"])
def test_traces_with_lambda_vanishing_are_the_one_step_learner_bit_for_bit(kind):
    from hirl.linear_q import FourierFeatures, TileFeatures

    feats = TileFeatures(DISC, 4) if kind == "tiles" else FourierFeatures(
        [-1.6, -1.0, -np.pi, -0.3], [1.6, 0.2, np.pi, 0.3], 2, [False, False, True, False])
    kw = dict(seeds=[0, 4], episodes=60, eval_every=30, eval_episodes=10, q_init=0.5, epsilon=0.3,
              learning_rate=0.1, discount=0.9)
    a = linear_q_learning(DOM, feats, **kw)                       # the one-step path (lambda = 0)
    b = linear_q_learning(DOM, feats, trace_decay=1e-300, **kw)   # the trace path, traces vanish at once
    np.testing.assert_array_equal(a.weights, b.weights)
    np.testing.assert_array_equal(a.curve, b.curve)
    np.testing.assert_array_equal(a.steps, b.steps)
    c = linear_q_learning(DOM, feats, trace_decay=0.9, **kw)
    assert not np.array_equal(a.weights, c.weights)  # real traces change the learner


def _watkins_reference(seed, episodes, epsilon, alpha, gamma, lam, max_steps, start=2.5, tol=0.0):
    """Watkins's Q(lambda) on the chain's cells, written out with dense traces and the
    learner's random streams (same draws in the same order); traces that decay to ``tol`` or
    below are dropped. Returns (Q, cuts, drops)."""
    from hirl.streams import epsilon_greedy, next_uniform, seed_streams

    params = np.array([FLIP_CH, N_CH], dtype=np.float64)
    streams = seed_streams(np.array([seed]), 2)
    Q = np.zeros((1, N_CH, 2))
    out = np.empty(1)
    cuts = drops = 0
    for _ in range(episodes):
        x = np.array([start])
        c = int(np.floor(x[0]))
        z = np.zeros((N_CH, 2))
        for _t in range(max_steps):
            a = epsilon_greedy(Q, 0, c, epsilon, streams)
            if Q[0, c, a] < Q[0, c].max():  # exploratory: cut
                z[:] = 0.0
                cuts += 1
            else:
                z *= gamma * lam
                gone = (z != 0.0) & (np.abs(z) <= tol)
                drops += int(gone.sum())
                z[gone] = 0.0
            z[c, a] += 1.0
            status = _chain_step(x, a, next_uniform(streams, 0), params, out)
            if status == 1:
                target = 1.0
            elif status == 2:
                target = LEFT_CH
            else:
                c2 = int(np.floor(out[0]))
                target = gamma * Q[0, c2].max()
            Q[0] += alpha * (target - Q[0, c, a]) * z
            if status != 0:
                break
            x = out.copy()
            c = c2
    return Q[0], cuts, drops


def test_traces_are_watkins_q_lambda_written_out():
    disc = UniformDiscretizer([0.0], [float(N_CH)], [N_CH])
    kw = dict(epsilon=0.4, learning_rate=0.3, discount=0.95)
    res = linear_q_learning(_chain_domain(max_steps=30, start=2.5), CellFeatures(disc), seeds=[7], episodes=40,
                            eval_every=40, eval_episodes=1, failure_reward=LEFT_CH, trace_decay=0.8,
                            trace_tol=0.0, **kw)
    ref, cuts, _ = _watkins_reference(7, 40, kw["epsilon"], kw["learning_rate"], kw["discount"], 0.8, 30)
    assert cuts > 5  # the cut is exercised
    np.testing.assert_allclose(res.weights[0, 0], ref, rtol=1e-12, atol=1e-15)
    # without the cut the reference differs: the test can tell
    assert np.unique(ref).size > 6


def test_traces_dropped_at_the_tolerance_are_watkins_q_lambda_written_out():
    # a trace_tol that drops entries within an episode: the learner's list of live entries is
    # compacted, and after each update only the actions with a listed trace have Q(s') summed
    # again; both must leave the reference's values
    disc = UniformDiscretizer([0.0], [float(N_CH)], [N_CH])
    kw = dict(epsilon=0.1, learning_rate=0.3, discount=0.95)
    lam, tol = 0.8, 0.4  # a trace of 1 drops after 4 decays by 0.76
    res = linear_q_learning(_chain_domain(max_steps=40, start=2.5), CellFeatures(disc), seeds=[3], episodes=100,
                            eval_every=100, eval_episodes=1, failure_reward=LEFT_CH, trace_decay=lam,
                            trace_tol=tol, **kw)
    ref, cuts, drops = _watkins_reference(3, 100, kw["epsilon"], kw["learning_rate"], kw["discount"], lam, 40,
                                          tol=tol)
    assert drops > 20 and cuts > 5  # entries do drop, and traces are cut
    np.testing.assert_allclose(res.weights[0, 0], ref, rtol=1e-12, atol=1e-15)
    keep, _, _ = _watkins_reference(3, 100, kw["epsilon"], kw["learning_rate"], kw["discount"], lam, 40)
    assert np.abs(keep - ref).max() > 0.1  # dropping changes the values: the test can tell


def test_zero_steps_of_traced_weights_that_start_at_minus_zero():
    # a traced step of zero (no reward yet, every Q tied) leaves the weights alone only when none
    # is -0.0: with q_init -0.0 the weights a zero step touches become +0.0, as adding +0.0 makes them
    kw = dict(seeds=[0], episodes=3, eval_every=3, eval_episodes=1, trace_decay=0.9, success_reward=0.0)
    from hirl.linear_q import TileFeatures

    W = linear_q_learning(DOM, TileFeatures(DISC, 4), q_init=-0.0, **kw).weights
    assert np.all(W == 0.0)
    neg = np.signbit(W)
    assert neg.any() and (~neg).any()  # untouched weights keep -0.0, touched ones are +0.0
    assert not np.signbit(linear_q_learning(DOM, TileFeatures(DISC, 4), q_init=0.0, **kw).weights).any()


# --- budgets in time-steps -------------------------------------------------------------

def test_steps_budget_is_the_episode_learner_stopped_at_the_budget():
    disc = UniformDiscretizer([0.0], [float(N_CH)], [N_CH])
    from hirl.linear_q import TileFeatures

    feats = TileFeatures(disc, 4)
    dom = _chain_domain(start=2.5)
    kw = dict(epsilon=0.3, learning_rate=0.1, discount=0.9, eval_episodes=5, failure_reward=LEFT_CH)
    S = 700
    r = linear_q_learning(dom, feats, seeds=[0, 1, 2], steps=S, eval_every_steps=100, episodes=S, **kw)
    with pytest.warns(RuntimeWarning, match="ran out of episodes"):
        linear_q_learning(dom, feats, seeds=[0], steps=S, episodes=20, **kw)
    tot = r.total_steps()
    assert np.all(tot >= S) and np.all(tot < S + dom.max_steps)
    assert r.budget == "steps" and r.curve.shape == (3, 7)
    np.testing.assert_array_equal(r.check_steps[:, -1], tot)
    assert np.all(np.diff(r.check_steps, axis=1) > 0) and np.all(r.check_steps[:, :-1] >= np.arange(100, 700, 100))
    for i, sd in enumerate([0, 1, 2]):
        used = int(r.check_episodes[i, -1])
        e = linear_q_learning(dom, feats, seeds=[sd], episodes=used, eval_every=used, **kw)
        np.testing.assert_array_equal(e.weights[0], r.weights[i])
        np.testing.assert_array_equal(e.steps[0], r.steps[i, :used])
        assert np.all(r.outcome[i, used:] == -1)
    # the curve on a step axis: the last check at or before each grid point
    g = r.curve_at_steps([50, int(r.check_steps[0, 0]), 10 ** 6])
    assert np.isnan(g[0, 0]) and g[0, 1] == r.curve[0, 0] and g[0, 2] == r.curve[0, -1]


def test_new_options_reject_bad_values():
    from hirl.linear_q import FourierFeatures

    f = parking_features(DISC)
    with pytest.raises(ValueError, match="trace_decay"):
        linear_q_learning(DOM, f, seeds=[0], episodes=5, trace_decay=1.5)
    with pytest.raises(ValueError, match="give a budget"):
        linear_q_learning(DOM, f, seeds=[0])
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        linear_q_learning(DOM, f, seeds=[0], steps=0)
    with pytest.raises(ValueError, match="order must be"):
        FourierFeatures([0], [1], -1)
    with pytest.raises(ValueError, match="low < high"):
        FourierFeatures([0, 1], [1, 1], 2)
    with pytest.raises(ValueError, match="lookup must be"):
        CellFeatures(DISC, lookup=np.zeros(3, dtype=int))


def test_training_successes_counts_wins_and_the_step_of_the_first():
    from hirl.linear_q import LinearQResult

    # seed 0: time-out (10 steps), crash (5), success (7), success (3) -> 2 wins, first at 22;
    # seed 1: never wins, its last episode not run (-1) -> 0 wins, inf;
    # seed 2: wins at once -> 1 win, first at 4 (the unrun episode adds no steps)
    outcome = np.array([[0, 2, 1, 1], [0, 0, 2, -1], [1, 0, 0, -1]], dtype=np.int8)
    steps = np.array([[10, 5, 7, 3], [10, 10, 10, 0], [4, 9, 9, 0]])
    res = LinearQResult(np.zeros((3, 1, 1, 1)), np.zeros((3, 1)), np.array([4]), steps, outcome)
    count, first = res.training_successes()
    np.testing.assert_array_equal(count, [2, 0, 1])
    np.testing.assert_array_equal(first, [22.0, np.inf, 4.0])
    bad = LinearQResult(np.zeros((3, 1, 1, 1)), np.zeros((3, 1)), np.array([4]), steps[:, :3], outcome)
    with pytest.raises(ValueError, match="one shape"):
        bad.training_successes()


# --- keep_best: the best greedy policy so far, chosen on selection episodes ---------------

def _returns_written_out(dom, feats, disc, adv, reward, r_succ, r_fail, gamma, weights, episodes, seed):
    """The discounted return of each greedy episode, stepped one car at a time in Python."""
    from hirl.streams import next_uniform

    ev = LinearRolloutEvaluator(dom, feats, episodes=episodes, seed=seed, discretizer=disc, advance=adv)
    out = np.zeros(episodes)
    for e in range(episodes):
        s, st = ev.starts[e].copy(), np.array([ev.noise[e]], dtype=np.uint64)
        x = dom.simulator.coordinates(s[None])[0]
        c = int(disc.transform(x[None])[0])
        j = int(adv[0, c])
        for t in range(dom.max_steps):
            a = int(np.argmax(feats.transform(x[None])[0] @ weights[j]))
            s2 = np.empty_like(s)
            status = dom.step(s, a, next_uniform(st, 0), dom.params, s2)
            r = reward[j, c] + (r_succ if status == 1 else r_fail if status == 2 else 0.0)
            out[e] += gamma ** t * r
            if status != 0:
                break
            s = s2
            x = dom.simulator.coordinates(s[None])[0]
            c = int(disc.transform(x[None])[0])
            j = int(adv[j, c])
    return out


def test_returns_are_the_learners_reward_summed_along_a_written_out_rollout():
    adv, reward = _augmented_setup(2)
    feats = CellFeatures(DISC)
    W = np.random.default_rng(5).normal(size=(1, adv.shape[0], feats.n_features, 9))
    ev = LinearRolloutEvaluator(DOM, feats, episodes=6, seed=3, discretizer=DISC, advance=adv)
    got = ev.returns(W, reward, success_reward=2.0, failure_reward=-0.5, discount=0.9)
    ref = _returns_written_out(DOM, feats, DISC, adv, reward, 2.0, -0.5, 0.9, W[0], 6, 3)
    np.testing.assert_allclose(got[0], ref, rtol=1e-12)
    assert np.unique(np.round(ref, 9)).size > 1  # the episodes differ: a wrong sum would show
    # the success rate read alongside is the rollout's, unchanged by the return's bookkeeping
    np.testing.assert_array_equal(ev.rollout(W).success, ev._run(W, (reward, 2.0, -0.5, 0.9))[0].success)
    with pytest.raises(ValueError, match="discount"):
        ev.returns(W, reward, discount=1.5)
    with pytest.raises(ValueError, match="reward must have shape"):
        ev.returns(W, reward[:, :5])
    with pytest.raises(ValueError, match="needs the evaluator's discretizer"):
        LinearRolloutEvaluator(DOM, feats, episodes=2).returns(W[:, :1], reward[0])


def _keep_best_setup():
    adv, reward = _augmented_setup(3)
    kw = dict(seeds=[0, 4, 7], episodes=240, eval_every=20, eval_episodes=12, eval_seed=11, epsilon=0.3,
              learning_rate=0.1, discount=0.9, q_init=1.0, reward=reward, success_reward=2.0,
              failure_reward=-0.5, discretizer=DISC, advance=adv)
    return CellFeatures(DISC), adv, kw


def test_keep_best_keeps_the_argmax_of_the_selection_scores_and_reports_its_evaluation():
    """A learner without keep_best records its weights at every check; the kept policy at check k
    is the first argmax of the selection returns of checks 0..k (ties: the earliest), the curve
    is the evaluator's score of those kept weights, and learning itself is unchanged. (The
    evaluator scores mean episode length: on this short budget no policy parks, and a success
    curve of zeros could not tell which weights it was given.)"""
    from hirl.streams import sub_seed

    feats, adv, kw = _keep_best_setup()
    ev = LinearRolloutEvaluator(DOM, feats, episodes=12, seed=11, discretizer=DISC, advance=adv)
    score = lambda W: ev.rollout(W).steps.mean(axis=1)  # noqa: E731
    seen = []

    def recording(W):
        seen.append(W.copy())
        return score(W)

    plain = linear_q_learning(DOM, feats, evaluator=recording, **kw)
    kept = linear_q_learning(DOM, feats, keep_best=15, evaluator=score, **kw)
    np.testing.assert_array_equal(kept.steps, plain.steps)      # the option changes no update
    np.testing.assert_array_equal(kept.outcome, plain.outcome)
    sel = LinearRolloutEvaluator(DOM, feats, episodes=15, seed=sub_seed(11, 3), discretizer=DISC, advance=adv)
    scores = np.stack([sel.returns(W, kw["reward"], success_reward=2.0, failure_reward=-0.5,
                                   discount=0.9).mean(axis=1) for W in seen], axis=1)
    np.testing.assert_array_equal(kept.selection, scores)
    K = len(seen)
    for i in range(3):
        for k in range(K):
            best = int(np.argmax(scores[i, :k + 1]))  # np.argmax returns the first of equal maxima
            assert kept.kept_check[i, k] == best
            assert kept.curve[i, k] == score(seen[best][i:i + 1])[0]
        np.testing.assert_array_equal(kept.weights[i], seen[kept.kept_check[i, -1]][i])
    # not trivial: some seed keeps an earlier policy than the latest, and the kept curve differs
    assert np.any(kept.kept_check != np.arange(K)[None, :])
    assert np.any(kept.kept_check[:, -1] > 0)
    assert not np.array_equal(kept.curve, plain.curve)


def test_keep_best_ties_keep_the_earliest_check():
    """One action on the track: every check's greedy policy scores the same, so the first is kept
    for the whole run (its weights, not the final ones)."""
    f = RBFFeatures([0.0], [2.0], [2], cutoff=None)
    kw = dict(seeds=[0], episodes=4, learning_rate=0.1, discount=0.9, epsilon=0.0, eval_every=1, eval_episodes=1)
    first = linear_q_learning(_track(10), f, **{**kw, "episodes": 1})
    res = linear_q_learning(_track(10), f, keep_best=2, **kw)
    final = linear_q_learning(_track(10), f, **kw)
    np.testing.assert_array_equal(res.selection, np.full((1, 4), 0.9))  # success on the 2nd step: gamma * 1
    np.testing.assert_array_equal(res.kept_check, [[0, 0, 0, 0]])
    np.testing.assert_array_equal(res.weights, first.weights)
    assert not np.array_equal(res.weights, final.weights)


def test_keep_best_selection_episodes_are_not_the_evaluation_episodes():
    """The default selection seed draws other start states and other noise than eval_seed's
    episodes; choosing it equal to eval_seed is refused."""
    from hirl.streams import sub_seed

    dom = parking_domain(ParkingSimulator(init_sigma=0.05))  # varied start states
    feats = CellFeatures(DISC)
    ev = LinearRolloutEvaluator(dom, feats, episodes=50, seed=11)
    sel = LinearRolloutEvaluator(dom, feats, episodes=50, seed=sub_seed(11, 3))
    assert not np.isin(sel.noise, ev.noise).any()
    assert not (sel.starts[:, None, :] == ev.starts[None, :, :]).all(axis=2).any()
    with pytest.raises(ValueError, match="select_seed must differ from eval_seed"):
        linear_q_learning(DOM, feats, seeds=[0], episodes=5, eval_every=5, eval_seed=11, keep_best=3,
                          select_seed=11)


def test_keep_best_rejects_bad_values():
    f = CellFeatures(DISC)
    for bad in (0, -2):
        with pytest.raises(ValueError, match="keep_best .*must be a positive integer"):
            linear_q_learning(DOM, f, seeds=[0], episodes=5, eval_every=5, keep_best=bad)
    for bad in (2.5, "20", True, np.nan):
        with pytest.raises(TypeError, match="keep_best .*must be an integer"):
            linear_q_learning(DOM, f, seeds=[0], episodes=5, eval_every=5, keep_best=bad)
    with pytest.raises(ValueError, match="give keep_best too"):
        linear_q_learning(DOM, f, seeds=[0], episodes=5, eval_every=5, select_seed=3)


# --- the Fourier learner's fast paths give the same bits as the general ones ---------------

@pytest.mark.parametrize("domain", ["acrobot", "parking"])
def test_dense_traces_of_the_fourier_map_are_the_entry_list_traces_bit_for_bit(domain):
    # FourierFeatures.dense makes the learner keep its traces by progress block (and sum the
    # next state's Q values while it updates); the entry-list path (dense off) is the
    # reference. The acrobot (3 actions) takes the three-register path, parking (9) the
    # general one; progress blocks make several blocks live at once.
    from hirl.domains.acrobot.env import acrobot_domain
    from hirl.domains.acrobot.features import acrobot_discretizer
    from hirl.domains.acrobot.env import AcrobotSimulator
    from hirl.linear_q import FourierFeatures

    if domain == "acrobot":
        dom, disc = acrobot_domain(AcrobotSimulator()), acrobot_discretizer((4, 4, 4, 4))
        feats = FourierFeatures(AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high, 2,
                                [True, True, False, False])
    else:
        dom, disc = DOM, DISC
        feats = FourierFeatures([-1.6, -1.0, -np.pi, -0.3], [1.6, 0.2, np.pi, 0.3], 2, [False, False, True, False])
    rng = np.random.default_rng(2)
    adv = region_advance(rng.random((2, disc.n_cells)) < 0.3)
    reward = rng.normal(0.0, 0.05, size=(adv.shape[0], disc.n_cells))
    kw = dict(seeds=[1, 6], episodes=8, eval_every=4, eval_episodes=5, q_init=0.8, epsilon=0.2,
              learning_rate=0.1, discount=0.99, trace_decay=0.9, reward=reward, discretizer=disc, advance=adv,
              success_reward=1.0)
    assert feats.dense
    fast = linear_q_learning(dom, feats, **kw)
    feats.dense = False
    slow = linear_q_learning(dom, feats, **kw)
    np.testing.assert_array_equal(fast.weights, slow.weights)
    np.testing.assert_array_equal(fast.curve, slow.curve)
    np.testing.assert_array_equal(fast.steps, slow.steps)
    # not trivial: more than one progress block was learned in, and the traces mattered
    w0 = feats.initial_weights(0.8)[None, None, :, None]
    assert np.any(fast.weights[:, 1:] != w0)
    one_step = linear_q_learning(dom, feats, **{**kw, "trace_decay": 0.0})
    assert not np.array_equal(one_step.weights, fast.weights)


@pytest.mark.parametrize("A", [3, 9])
def test_q_values_are_the_ordered_sums_of_their_products(A):
    # _qvals keeps three sums in registers when there are three actions; both paths must add
    # val[k] * W[idx[k], a] in the order of k, from 0.0, as written out here in Python floats
    from hirl.linear_q import _qvals

    rng = np.random.default_rng(A)
    Wb = rng.normal(size=(50, A)) * 10.0 ** rng.integers(-8, 8, size=(50, A))
    idx = rng.permutation(50)[:37].astype(np.int64)
    val = rng.normal(size=37)
    q = np.empty(A)
    _qvals(Wb, idx, val, 37, q)
    for a in range(A):
        ref = 0.0
        for k in range(37):
            ref += float(val[k]) * float(Wb[idx[k], a])
        assert q[a] == ref


def test_fourier_q_kernel_is_the_kernel_then_the_q_sums_bit_for_bit():
    # the evaluator of a Fourier map takes Q straight from the point (q_kernel): the same bits
    # as the features written out (kernel) and summed (_qvals), three actions (registers) or nine
    from hirl.domains.acrobot.env import AcrobotSimulator
    from hirl.linear_q import FourierFeatures, _fourier_q, _qvals

    lo, hi = AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high
    f = FourierFeatures(lo, hi, 3, [True, True, False, False])
    rng = np.random.default_rng(8)
    X = rng.uniform(np.asarray(lo) * 1.3, np.asarray(hi) * 1.3, (40, 4))
    iw, fw, idx, val = f._buffers()
    for A in (3, 9):
        Wb = rng.normal(size=(f.n_features, A)) * 10.0 ** rng.integers(-6, 6, size=(f.n_features, A))
        q, ref = np.empty(A), np.empty(A)
        for x in X:
            _fourier_q(x, f.ip, f.fp, iw, fw, Wb, q)
            m = f.kernel(x, f.ip, f.fp, iw, fw, idx, val)
            _qvals(Wb, idx, val, m, ref)
            np.testing.assert_array_equal(q, ref)
    # and the whole evaluator: with and without the q kernel, the same episodes step by step
    dom = acrobot_domain_for_tests()
    ev = LinearRolloutEvaluator(dom, f, episodes=6, seed=3)
    W = rng.normal(size=(3, 1, f.n_features, 3)) * 0.01   # policies that switch torque often
    fast = ev.rollout(W)
    f.q_kernel = None
    slow = ev.rollout(W)
    np.testing.assert_array_equal(fast.steps, slow.steps)
    np.testing.assert_array_equal(fast.success, slow.success)
    assert np.unique(fast.steps).size > 3   # the episodes differ (not all capped alike)


def acrobot_domain_for_tests():
    from hirl.domains.acrobot.env import acrobot_domain
    from hirl.domains.acrobot.env import AcrobotSimulator

    return acrobot_domain(AcrobotSimulator())


@pytest.mark.parametrize("budget", ["steps", "episodes"])
def test_concatenated_single_seed_runs_are_the_batched_run(budget):
    """Each seed learns on its own streams, so concatenating the runs of [0], [4] and [7] is the
    run of [0, 4, 7], field by field: how one run per replication becomes one curve. With a
    steps budget the seeds run different numbers of episodes (the batch pads them) and the
    checks' episode axis is the seeds' mean."""
    feats, adv, kw = _keep_best_setup()
    if budget == "steps":
        kw = {**kw, "steps": 2500, "eval_every_steps": 500, "episodes": 400, "eval_every": None}
    batch = linear_q_learning(DOM, feats, keep_best=5, **kw)
    parts = [linear_q_learning(DOM, feats, keep_best=5, **{**kw, "seeds": [s]}) for s in kw["seeds"]]
    joined = LinearQResult.concatenate(parts)
    if budget == "steps":
        assert len({p.steps.shape[1] for p in parts}) > 1          # the padding is exercised
    for name in ("weights", "curve", "eval_episodes", "steps", "outcome", "check_steps", "check_episodes",
                 "selection", "kept_check"):
        a, b = getattr(joined, name), getattr(batch, name)
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name
    assert joined.budget == batch.budget
    parts[1].weights = None                                          # one run dropped its weights
    assert LinearQResult.concatenate(parts).weights is None
    with pytest.raises(ValueError, match="non-empty"):
        LinearQResult.concatenate([])
    plain = linear_q_learning(DOM, feats, **{**kw, "seeds": [0]})
    with pytest.raises(ValueError, match="keep_best"):
        LinearQResult.concatenate([parts[0], plain])
