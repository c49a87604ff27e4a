"""hirl.augment: Algorithm 3's encoder, the product MDP, and the gymnasium wrapper."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
import scipy.sparse as sp
from gymnasium.utils.env_checker import check_env

from hirl.augment import (AugmentedMDP, BoxRegion, ProgressWrapper, augment_mdp, encode_progress,
                          grid_cell_mdp, pair_advance, progress_counts, progress_vectors,
                          reachable_states, region_advance, region_membership)
from hirl.domains.gridworld.env import GridWorldEnv
from hirl.domains.gridworld.env import ACTIONS
from hirl.mdp import TabularMDP, sample_trajectories

TWO_GOALS = """
#########
#S..#..1#
#...#...#
#.......#
#...#...#
#0..#...#
#########
"""

# Three 1-D regions: [0, 1], [2, 3] and [2.5, 4] (the last two overlap).
REGIONS = [BoxRegion([0.0], [1.0]), BoxRegion([2.0], [3.0]), BoxRegion([2.5], [4.0])]


def _random_kernel(rng, S, A, density):
    """A random (S, A, S) transition kernel with about ``density`` of its entries nonzero."""
    P = rng.random((S, A, S)) * (rng.random((S, A, S)) < density)
    P[:, :, 0] += 1e-3
    return P / P.sum(axis=2, keepdims=True)


def _dense_product(P, R, entry_only=False, pairs=None):
    """The product MDP's (W, A, W) kernel, written out from its definition: from
    (s, j) to s' the count becomes j + 1 iff s' lies in region j (and, for entry-only
    regions, s does not), or the pair (s, a) lies in region j."""
    S, A, _ = P.shape
    k = R.shape[0]
    W = S * (k + 1)
    Pd = np.zeros((W, A, W))
    for j in range(k + 1):
        for s in range(S):
            for a in range(A):
                for s2 in range(S):
                    hit = j < k and R[j, s2] and not (entry_only and R[j, s])
                    hit = hit or (pairs is not None and j < k and pairs[j, s, a])
                    Pd[j * S + s, a, (j + 1 if hit else j) * S + s2] += P[s, a, s2]
    return Pd


def bits(*rows):
    return np.array(rows, dtype=np.uint8)


@pytest.mark.parametrize(
    "history, expected",
    [
        # Entering region 1 before region 0 does not count; bit 1 turns on at the step
        # that enters [2, 3] once bit 0 is on.
        ([5, 2.5, 0.5, 5, 2.2], bits([0, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0])),
        # Starting inside region 0 turns bit 0 on at t = 0; re-entering changes nothing.
        ([0.5, 5, 0.2, 5], bits([1, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0])),
        # 2.7 lies in regions 1 and 2: one bit per step, so region 2 needs a second step.
        ([0.5, 2.7, 2.7], bits([1, 0, 0], [1, 1, 0], [1, 1, 1])),
        ([0.5, 2.7, 5.0, 3.5], bits([1, 0, 0], [1, 1, 0], [1, 1, 0], [1, 1, 1])),
        # Bits never turn off, whatever comes later.
        ([0.5, 2.1, 3.9, 0.0, 9.0], bits([1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 1, 1], [1, 1, 1])),
    ],
)
def test_encoder_on_hand_made_histories(history, expected):
    v = encode_progress(REGIONS, np.asarray(history)[:, None])
    np.testing.assert_array_equal(v, expected)


def test_encoder_follows_algorithm_3_literally():
    """Random 2-D histories and disjoint boxes: the encoder equals the paper's loop."""
    rng = np.random.default_rng(0)
    regions = [BoxRegion.around(c, 0.6) for c in ([0, 0], [3, 0], [3, 3], [0, 3])]
    for _ in range(50):
        X = rng.integers(-1, 5, size=(30, 2)).astype(float)
        e = np.zeros(4, dtype=np.uint8)
        rows = []
        for x in X:  # Algorithm 3: find the region, set its bit if the previous one is set
            hits = [i for i, g in enumerate(regions) if g.contains(x)]
            if hits:
                i = hits[0]
                if i == 0 or e[i - 1] == 1:
                    e[i] = 1
            rows.append(e.copy())
        np.testing.assert_array_equal(encode_progress(regions, X), np.array(rows))


def test_progress_vectors_are_prefixes_of_ones():
    rng = np.random.default_rng(1)
    inside = rng.random((4, 200)) < 0.3
    j = progress_counts(inside)
    assert j.min() >= 0 and j.max() <= 4 and np.all(np.diff(j) >= 0) and np.all(np.diff(j) <= 1)
    v = progress_vectors(j, 4)
    # v is 1..10..0: sorted non-increasing along the bits, and sums to the count
    assert np.all(np.diff(v.astype(int), axis=1) <= 0)
    np.testing.assert_array_equal(v.sum(axis=1), j)


def _goal_regions(env, model):
    R = np.zeros((len(env.goals), model.n_cells), dtype=bool)
    for i, g in enumerate(env.goals):
        R[i, model.cell_index(g)] = True
    # the same from regions over the cells' (row, col) features
    regions = [BoxRegion.around(g, 0.5) for g in env.goals]
    np.testing.assert_array_equal(region_membership(regions, model.cells), R)
    return R


def test_product_mdp_equals_the_grid_worlds_direct_construction():
    """Augmenting the (x, y) MDP with the goal cells gives GridModel's (cell, progress) MDP."""
    env = GridWorldEnv(TWO_GOALS, noise=0.2)
    model = env.tabular_model()  # built by explicit loops over cells, progress and actions
    base = grid_cell_mdp(model)
    aug = augment_mdp(base, _goal_regions(env, model), terminal_on_completion=True)
    assert isinstance(aug, AugmentedMDP) and aug.mdp.n_states == model.mdp.n_states
    assert abs(aug.mdp.P - model.mdp.P).max() == 0.0
    np.testing.assert_array_equal(aug.mdp.terminal, model.mdp.terminal)
    np.testing.assert_array_equal(aug.mdp.initial, model.mdp.initial)
    np.testing.assert_array_equal(aug.base_state, model.cell)
    np.testing.assert_array_equal(aug.progress, model.progress)
    assert aug.mdp.horizon == model.mdp.horizon


def test_product_mdp_against_a_dense_loop_construction():
    rng = np.random.default_rng(2)
    S, A, k = 6, 3, 2
    P = _random_kernel(rng, S, A, 0.5)
    p0 = rng.random(S)
    p0 /= p0.sum()
    term = np.zeros(S, dtype=bool)
    term[5] = True
    R = np.zeros((k, S), dtype=bool)
    R[0, [1, 2]] = True
    R[1, [2, 4]] = True  # state 2 lies in both regions
    mdp = TabularMDP.create(P, p0, horizon=7, discount=0.95, terminal=term)
    aug = augment_mdp(mdp, R)
    Pd = _dense_product(P, R)
    init = np.zeros(S * (k + 1))
    for s in range(S):
        init[(1 if R[0, s] else 0) * S + s] += p0[s]
    np.testing.assert_allclose(aug.mdp.dense(), Pd, atol=1e-15)
    np.testing.assert_allclose(aug.mdp.initial, init)
    np.testing.assert_array_equal(aug.mdp.terminal, np.tile(term, k + 1))
    assert aug.mdp.horizon == 7 and aug.mdp.discount == 0.95


def test_k_plus_one_reachable_progress_values_and_lifted_trajectories():
    env = GridWorldEnv(TWO_GOALS, noise=0.1)
    model = env.tabular_model()
    base = grid_cell_mdp(model)
    R = _goal_regions(env, model)
    aug = augment_mdp(base, R, terminal_on_completion=True)
    reach = aug.reachable()
    assert set(np.unique(aug.progress[reach])) == {0, 1, 2}
    # (goal-0 cell, progress 0) cannot be reached: standing on goal 0 means progress >= 1
    assert not reach[aug.index(model.cell_index(env.goals[0]), 0)]
    # Trajectories of the base MDP, lifted by the encoder, are trajectories of the product.
    st, ac, _ = sample_trajectories(base, np.full((base.n_states, 4), 0.25), 40, rng=3)
    lifted = aug.lift_trajectories(st)
    ok = st >= 0
    np.testing.assert_array_equal(aug.base_state[lifted[ok]], st[ok])
    for i in range(st.shape[0]):
        L = ok[i].sum()
        j = progress_counts(R[:, st[i, :L]])
        np.testing.assert_array_equal(aug.progress[lifted[i, :L]], j)
        rows = lifted[i, : L - 1] * 4 + ac[i, : L - 1]
        assert np.all(np.asarray(aug.mdp.P[rows, lifted[i, 1:L]]).ravel() > 0)
    # lift() copies base arrays to every progress value
    x = np.arange(base.n_states, dtype=float)
    np.testing.assert_array_equal(aug.lift(x), np.tile(x, 3))


def test_ten_to_the_five_augmented_states_build_quickly():
    # a 100x100 open room, built straight from its dynamics (walls at the border)
    n, A = 100, 4
    S = n * n
    rc = np.argwhere(np.ones((n, n), dtype=bool))[:, None, :] + ACTIONS[None]
    nxt = np.clip(rc, 0, n - 1)
    P = sp.csr_array((np.ones(S * A), (np.arange(S * A), (nxt[..., 0] * n + nxt[..., 1]).ravel())),
                     shape=(S * A, S))
    p0 = np.zeros(S)
    p0[0] = 1
    base = TabularMDP.create(P, p0, horizon=50, n_actions=A)
    R = np.zeros((9, S), dtype=bool)
    R[np.arange(9), np.arange(9) * 1000 + 7] = True
    aug = augment_mdp(base, R)
    assert aug.mdp.n_states == 100_000 and aug.mdp.P.nnz == 10 * P.nnz


def test_wrapper_passes_check_env_and_tracks_progress():
    env = GridWorldEnv(TWO_GOALS, noise=0.1, render_mode="rgb_array")
    regions = [BoxRegion.around(g, 0.5) for g in env.goals]
    wrapped = ProgressWrapper(env, regions)
    with warnings.catch_warnings():
        # check_env notes that it prefers unwrapped environments; the wrapper is what we check
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(wrapped, skip_render_check=True)
    assert wrapped.observation_space == gym.spaces.MultiDiscrete([7, 9, 2, 2])
    obs, info = wrapped.reset(seed=4)
    history, seen = [obs[:2]], [obs[2:]]
    rng = np.random.default_rng(4)
    for _ in range(300):
        obs, r, term, trunc, info = wrapped.step(int(rng.integers(4)))
        history.append(obs[:2])
        seen.append(obs[2:])
        # with the goal cells as regions, the learned progress is the true progress
        assert info["subgoal_progress"] == info["progress"]
        if term or trunc:
            break
    np.testing.assert_array_equal(np.array(seen), encode_progress(regions, np.array(history)))


def test_wrapper_on_a_box_environment():
    env = gym.make("MountainCar-v0").unwrapped
    wrapped = ProgressWrapper(env, [BoxRegion([-0.6, -1.0], [-0.4, 1.0])])
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(wrapped, skip_render_check=True)
    obs, info = wrapped.reset(seed=0)
    assert obs.shape == (3,) and obs[2] == (1.0 if -0.6 <= obs[0] <= -0.4 else 0.0)


@pytest.mark.parametrize(
    "in_region, match",
    [
        (np.zeros((2, 5), dtype=bool), r"shape \(k, S\)"),
        (np.full((2, 6), 0.5), "bool"),
        (np.zeros((0, 6), dtype=bool), "at least one"),
    ],
)
def test_augment_rejects_bad_regions(in_region, match):
    mdp = TabularMDP.create(np.full((6, 2, 6), 1 / 6), np.full(6, 1 / 6), horizon=3)
    with pytest.raises(ValueError, match=match):
        augment_mdp(mdp, in_region)


def test_encoder_rejects_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        encode_progress(REGIONS, np.array([[0.0], [np.nan]]))
    with pytest.raises(TypeError, match="contains"):
        encode_progress([object()], np.zeros((3, 1)))
    with pytest.raises(ValueError, match="at least one"):
        encode_progress([], np.zeros((3, 1)))
    with pytest.raises(ValueError, match="low <= high"):
        BoxRegion([1.0], [0.0])


def test_entry_only_regions_against_a_dense_loop_and_the_encoder():
    # A region that contains the start counts only when entered from outside
    # (Two-Rooms ends where it starts): the start gives progress 0, and standing still
    # inside the region never advances. Checked against a dense loop written from the
    # definition, and the lifted trajectories against progress_counts.
    rng = np.random.default_rng(5)
    S, A, k = 6, 3, 2
    P = _random_kernel(rng, S, A, 0.6)
    p0 = np.zeros(S)
    p0[[0, 3]] = 0.5
    mdp = TabularMDP.create(P, p0, horizon=9, discount=1.0)
    R = np.zeros((k, S), dtype=bool)
    R[0, [0, 1]] = True     # contains start state 0
    R[1, [3, 4]] = True     # contains start state 3
    entry = np.array([True, True])
    aug = augment_mdp(mdp, R, entry_only=entry)
    Pd = _dense_product(P, R, entry_only=True)
    np.testing.assert_allclose(aug.mdp.dense(), Pd, atol=1e-15)
    np.testing.assert_allclose(aug.mdp.initial[:S], p0)        # progress 0 at the start
    # known answers: standing in the start region never counts; leaving and re-entering does
    assert progress_counts(R[:, [0, 0, 1, 1]], entry).tolist() == [0, 0, 0, 0]
    assert progress_counts(R[:, [0, 2, 1, 3, 4]], entry).tolist() == [0, 0, 1, 2, 2]
    assert progress_counts(R[:, [0, 2, 1, 2, 4]], entry).tolist() == [0, 0, 1, 1, 2]
    assert progress_counts(R[:, [0, 0, 1, 3]]).tolist() == [1, 1, 1, 2]  # without: counts at t = 0
    st, ac, _ = sample_trajectories(mdp, np.full((S, A), 1 / A), 60, rng=4)
    lifted = aug.lift_trajectories(st)
    for i in range(st.shape[0]):
        L = int((st[i] >= 0).sum())
        np.testing.assert_array_equal(aug.progress[lifted[i, :L]], progress_counts(R[:, st[i, :L]], entry))
        rows = lifted[i, : L - 1] * A + ac[i, : L - 1]
        assert np.all(np.asarray(aug.mdp.P[rows, lifted[i, 1:L]]).ravel() > 0)


def test_region_advance_is_algorithm_3_on_cells():
    # regions 0 = {1, 2}, 1 = {2, 3}: the table against progress_counts one step at a time
    R = np.zeros((2, 5), dtype=bool)
    R[0, [1, 2]] = True
    R[1, [2, 3]] = True
    adv = region_advance(R)
    assert adv.shape == (3, 5)
    for path in ([0, 3, 1, 2, 4], [2, 2, 3], [3, 1, 1, 4, 3]):
        j, got = 0, []
        for c in path:
            j = adv[j, c]
            got.append(int(j))
        assert got == progress_counts(R[:, path]).tolist()
    with pytest.raises(ValueError, match="bool"):
        region_advance(np.zeros((2, 3), dtype=int))


def test_reachable_states_against_a_breadth_first_search():
    rng = np.random.default_rng(7)
    S, A = 9, 2
    P = np.zeros((S, A, S))
    for s in range(S):        # states 6-8 lead only among themselves: not reachable from 3
        for a in range(A):
            succ = np.arange(6) if s < 6 else np.array([6, 7, 8])
            P[s, a, rng.choice(succ, 2, replace=False)] = 0.5
    p0 = np.zeros(S)
    p0[3] = 1.0
    term = np.zeros(S, dtype=bool)
    term[[2, 5]] = True
    mdp = TabularMDP.create(P, p0, horizon=5, discount=1.0, terminal=term)
    seen, todo = {3}, [3]
    while todo:     # written from the definition: no flow out of a terminal state
        s = todo.pop()
        if term[s]:
            continue
        for s2 in np.flatnonzero(P[s].sum(axis=0) > 0):
            if int(s2) not in seen:
                seen.add(int(s2))
                todo.append(int(s2))
    expect = np.zeros(S, dtype=bool)
    expect[list(seen)] = True
    assert 1 < expect.sum() < S
    np.testing.assert_array_equal(reachable_states(mdp), expect)
    with pytest.raises(TypeError, match="TabularMDP"):
        reachable_states(P)


def _pair_scan(R, pairs, states, actions):
    """Algorithm 3 with (state, action) pairs, one step at a time from the definition:
    the count after x_t advances iff x_t lies in region j or (x_{t-1}, a_{t-1}) does."""
    j, out = 0, []
    for t, s in enumerate(states):
        k = R.shape[0]
        if j < k and (R[j, s] or (t > 0 and pairs[j, states[t - 1], actions[t - 1]])):
            j += 1
        out.append(j)
    return out


def test_pair_regions_against_a_dense_loop_and_a_scan():
    # Regions of (state, action) pairs: the product kernel against the loop written from
    # the definition, the lifted trajectories against a literal scan, and every lifted
    # step a transition the product MDP allows.
    rng = np.random.default_rng(11)
    S, A, k = 6, 3, 3
    P = _random_kernel(rng, S, A, 0.6)
    p0 = rng.random(S)
    p0 /= p0.sum()
    mdp = TabularMDP.create(P, p0, horizon=12, discount=1.0)
    R = np.zeros((k, S), dtype=bool)
    R[2, 5] = True                      # the last region is a state, entered
    Q = np.zeros((k, S, A), dtype=bool)
    Q[0, 1, 2] = Q[0, 3, 0] = True      # region 0: action 2 in state 1, or action 0 in 3
    Q[1, 3, 0] = Q[1, 4, 1] = True      # region 1 shares a pair with region 0
    aug = augment_mdp(mdp, R, in_pair=Q)
    np.testing.assert_allclose(aug.mdp.dense(), _dense_product(P, R, pairs=Q), atol=1e-15)
    # a pair is passed by taking its action: the start only counts through state regions
    init = np.zeros(S * (k + 1))
    init[:S] = p0
    np.testing.assert_allclose(aug.mdp.initial, init)
    st, ac, _ = sample_trajectories(mdp, np.full((S, A), 1 / A), 80, rng=6)
    lifted = aug.lift_trajectories(st, ac)
    assert len(np.unique(aug.progress[lifted[lifted >= 0]])) == k + 1   # every value reached
    for i in range(st.shape[0]):
        L = int((st[i] >= 0).sum())
        assert aug.progress[lifted[i, :L]].tolist() == _pair_scan(R, Q, st[i, :L], ac[i])
        rows = lifted[i, : L - 1] * A + ac[i, : L - 1]
        assert np.all(np.asarray(aug.mdp.P[rows, lifted[i, 1:L]]).ravel() > 0)
    # the advance table: Algorithm 3 on pairs, one step at a time, against the scan
    adv = pair_advance(Q)
    assert adv.shape == (k + 1, S, A)
    no_states = np.zeros((k, S), dtype=bool)
    for i in range(5):
        L = int((st[i] >= 0).sum())
        j, got = 0, [0]
        for t in range(L - 1):
            j = adv[j, st[i, t], ac[i, t]]
            got.append(int(j))
        assert got == _pair_scan(no_states, Q, st[i, :L], ac[i])


def test_state_regions_give_the_same_mdp_bit_for_bit_with_empty_pairs():
    # The generalisation must not move today's MDP: no pairs (None or all False) gives
    # the same CSR arrays, initial distribution and terminals, exactly.
    rng = np.random.default_rng(3)
    S, A, k = 7, 4, 2
    P = _random_kernel(rng, S, A, 0.5)
    p0 = rng.random(S)
    p0 /= p0.sum()
    mdp = TabularMDP.create(P, p0, horizon=5, discount=0.9)
    R = np.zeros((k, S), dtype=bool)
    R[0, [0, 2]] = True
    R[1, [2, 6]] = True
    entry = np.array([True, False])
    for term in (False, True):
        old = augment_mdp(mdp, R, terminal_on_completion=term, entry_only=entry)
        new = augment_mdp(mdp, R, terminal_on_completion=term, entry_only=entry,
                          in_pair=np.zeros((k, S, A), dtype=bool))
        for name in ("data", "indices", "indptr"):
            a, b = getattr(old.mdp.P, name), getattr(new.mdp.P, name)
            assert a.dtype == b.dtype and np.array_equal(a, b)
        assert np.array_equal(old.mdp.initial, new.mdp.initial)
        assert np.array_equal(old.mdp.terminal, new.mdp.terminal)
        st, ac, _ = sample_trajectories(mdp, np.full((S, A), 1 / A), 20, rng=1)
        assert np.array_equal(old.lift_trajectories(st), new.lift_trajectories(st, ac))
    # In a deterministic world, entering region j's states is taking a pair that leads
    # there: the two product kernels agree (the start aside, which pairs cannot count).
    nxt = rng.integers(0, S, size=(S, A))
    det = np.zeros((S, A, S))
    det[np.arange(S)[:, None], np.arange(A)[None], nxt] = 1.0
    dmdp = TabularMDP.create(det, np.eye(S)[1], horizon=5)    # start 1 lies in no region
    by_states = augment_mdp(dmdp, R)
    by_pairs = augment_mdp(dmdp, np.zeros_like(R), in_pair=R[:, nxt])
    np.testing.assert_array_equal(by_states.mdp.dense(), by_pairs.mdp.dense())
    np.testing.assert_array_equal(pair_advance(R[:, nxt]),
                                  region_advance(R)[:, nxt])


def test_pair_regions_reject_bad_input():
    mdp = TabularMDP.create(_random_kernel(np.random.default_rng(0), 4, 2, 0.7), np.full(4, 0.25), horizon=3)
    R = np.zeros((2, 4), dtype=bool)
    with pytest.raises(ValueError, match="in_pair"):
        augment_mdp(mdp, R, in_pair=np.zeros((2, 4, 3), dtype=bool))      # 3 actions, the MDP has 2
    with pytest.raises(ValueError, match="in_pair"):
        augment_mdp(mdp, R, in_pair=np.zeros((2, 4, 2), dtype=int))
    with pytest.raises(ValueError, match="in_pair"):
        pair_advance(np.zeros((2, 4), dtype=bool))
    Q = np.zeros((2, 4, 2), dtype=bool)
    Q[0, 1, 1] = True
    aug = augment_mdp(mdp, R, in_pair=Q)
    st = np.array([[0, 1, 2, -1]])
    with pytest.raises(ValueError, match="need the actions"):
        aug.lift_trajectories(st)
    with pytest.raises(ValueError, match="actions must lie"):
        aug.lift_trajectories(st, np.array([[0, 2, -1]]))
    with pytest.raises(ValueError, match="actions must be an integer array"):
        aug.lift_trajectories(st, np.array([[0, 1]]))


def test_by_progress_is_the_inverse_of_the_augmented_index():
    """split / by_progress put every augmented state's value at (its progress, its base state),
    the layout AugmentedMDP.index defines, for arrays with trailing axes too."""
    from hirl.augment import by_progress

    rng = np.random.default_rng(3)
    P = rng.random((6, 2, 6))
    mdp = TabularMDP.create(P / P.sum(axis=2, keepdims=True), np.full(6, 1 / 6), horizon=10)
    regions = np.zeros((2, 6), dtype=bool)
    regions[0, 1] = regions[1, 4] = True
    aug = augment_mdp(mdp, regions)
    rng = np.random.default_rng(0)
    x = rng.random((aug.mdp.n_states, 3))
    split = aug.split(x)
    assert split.shape == (3, 6, 3)
    for j in range(3):
        for s in range(6):
            np.testing.assert_array_equal(split[j, s], x[aug.index(s, j)])
            assert aug.base_state[aug.index(s, j)] == s and aug.progress[aug.index(s, j)] == j
    np.testing.assert_array_equal(by_progress(x[:, 0], 6), split[:, :, 0])
    with pytest.raises(ValueError, match="multiple of n_base=6"):
        by_progress(np.zeros(13), 6)
    with pytest.raises(ValueError, match="multiple of n_base"):
        by_progress(np.zeros(0), 6)
    with pytest.raises(ValueError, match="expected \\(18,\\)"):
        aug.split(np.zeros(12))
