"""Tests of the uniform discretizer, the estimated tabular model and the rollout evaluator."""

import numpy as np
import pytest
from scipy.stats import binom

from hirl.discretize import RolloutEvaluator, UniformDiscretizer, estimate_model
from hirl.domains.parking.env import HEADING_TOLERANCE, ParkingSimulator
from hirl.mdp import value_iteration
from hirl.domains.parking.features import parking_discretizer
from hirl.rl import q_learning


class Conveyor:
    """A 1-d toy domain: x moves by +-step (action 1 / 0); each move fails with prob. ``slip``.

    Success when x >= 1, failure when x < 0. Its discretized dynamics are
    known in closed form, which is what the tests compare the estimate with.
    """

    n_actions = 2

    def __init__(self, step=0.0625, slip=0.0, start=0.5, max_steps=50):
        self.step, self.slip, self.start, self.max_steps = step, slip, start, max_steps

    def reset_batch(self, n, rng):
        return np.full((n, 1), self.start)

    def step_batch(self, S, a, rng):
        move = np.where(np.asarray(a) == 1, self.step, -self.step)
        if self.slip:
            move = move * (rng.random(len(move)) >= self.slip)
        x = S[:, 0] + move
        return x[:, None], x >= 1.0, x < 0.0

    def coordinates(self, S):
        return S

    def from_coordinates(self, X):
        return np.asarray(X, dtype=np.float64)


# --- discretizer -------------------------------------------------------------

def test_transform_matches_brute_force_and_centers_round_trip():
    d = UniformDiscretizer([0, -1, 0], [1, 1, 2 * np.pi], [4, 3, 6], periodic=[False, False, True])
    assert d.n_cells == 72 and d.shape == (4, 3, 6)
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(-0.5, 1.5, 500), rng.uniform(-1.5, 1.5, 500), rng.uniform(-10, 10, 500)])
    idx = d.transform(X)
    for x, c in zip(X, idx):
        i = min(max(int(np.floor(x[0] / 0.25)), 0), 3)  # clipped
        j = min(max(int(np.floor((x[1] + 1) / (2 / 3))), 0), 2)
        k = int(np.floor((x[2] % (2 * np.pi)) / (np.pi / 3))) % 6  # wrapped
        assert c == (i * 3 + j) * 6 + k
    np.testing.assert_array_equal(d.transform(d.centers()), np.arange(d.n_cells))
    np.testing.assert_array_equal(d.ravel(d.unravel(idx)), idx)
    np.testing.assert_array_equal(d.transform(X + [0, 0, 2 * np.pi]), idx)  # periodic


def test_samples_lie_in_their_cells_and_edge_bins_reach_the_extent():
    d = UniformDiscretizer([0, 0], [1, 1], [5, 2], extent_low=[-1, 0], extent_high=[1, 3])
    cells = np.arange(d.n_cells)
    X = d.sample(cells, 200, np.random.default_rng(1))
    np.testing.assert_array_equal(d.transform(X), np.repeat(cells, 200))
    first_x = X[np.repeat(d.unravel(cells)[:, 0] == 0, 200), 0]
    top_y = X[np.repeat(d.unravel(cells)[:, 1] == 1, 200), 1]
    assert first_x.min() < -0.9 and first_x.max() < 0.2  # bin [0, 0.2) stands for [-1, 0.2)
    assert top_y.max() > 2.9  # bin [0.5, 1) stands for [0.5, 3]


def test_project_maps_cells_to_sub_cells():
    d = UniformDiscretizer([0, 0, 0, 0], [1, 1, 1, 1], [3, 4, 5, 2])
    sub, mapping = d.project([0, 2])
    assert sub.shape == (3, 5)
    np.testing.assert_array_equal(mapping, sub.transform(d.centers()[:, [0, 2]]))


@pytest.mark.parametrize("args, match", [
    (([0], [1], [0]), "bins must be positive"),
    (([0], [1], [2.5]), "bins must be positive"),
    (([0, 0], [1], [2, 2]), "same positive length"),
    (([1], [0], [2]), "high > low"),
    (([0], [1], [4], None, [0.5], None), "extent must reach"),
])
def test_bad_discretizer_arguments(args, match):
    with pytest.raises(ValueError, match=match):
        UniformDiscretizer(*args)


def test_bad_points_shape():
    with pytest.raises(ValueError, match="shape"):
        UniformDiscretizer([0, 0], [1, 1], [2, 2]).transform(np.zeros((3, 3)))


# --- estimated model ---------------------------------------------------------

def test_estimated_model_matches_closed_form_and_is_stochastic():
    dom = Conveyor(step=0.05)
    disc = UniformDiscretizer([0.0], [1.0], [10])
    K = 4000
    m = estimate_model(dom, disc, samples_per_cell=K, seed=0)
    P = m.mdp.dense()
    C = disc.n_cells
    np.testing.assert_allclose(P.sum(axis=2), 1.0, atol=1e-12)
    tol = 5 * np.sqrt(0.25 / K)
    for c in range(C):
        # +0.05 from a uniform point of a 0.1 cell: stay or move up, half each
        up = m.success_state if c == C - 1 else c + 1
        down = m.failure_state if c == 0 else c - 1
        assert abs(P[c, 1, c] - 0.5) < tol and abs(P[c, 1, up] - 0.5) < tol
        assert abs(P[c, 0, c] - 0.5) < tol and abs(P[c, 0, down] - 0.5) < tol
        assert P[c, 1, c] + P[c, 1, up] == pytest.approx(1.0)
    assert m.reward[C - 1, 1] == pytest.approx(P[C - 1, 1, m.success_state])
    assert m.reward[:C - 1].max() == 0.0 and m.reward[C - 1, 0] == 0.0
    for s in (m.success_state, m.failure_state):  # absorbing and terminal
        np.testing.assert_array_equal(P[s, :, s], 1.0)
        assert m.mdp.terminal[s]
    assert m.mdp.initial[disc.transform([[0.5]])[0]] == 1.0
    assert m.mdp.horizon == dom.max_steps


def test_estimation_is_deterministic_and_discards_invalid_samples():
    class Walled(Conveyor):
        def valid(self, S):
            return ~((S[:, 0] >= 0.3) & (S[:, 0] < 0.4))  # cell 3 cannot be occupied

    disc = UniformDiscretizer([0.0], [1.0], [10])
    a = estimate_model(Walled(slip=0.3), disc, samples_per_cell=50, seed=3)
    b = estimate_model(Walled(slip=0.3), disc, samples_per_cell=50, seed=3)
    assert (a.mdp.P != b.mdp.P).nnz == 0
    assert a.valid_samples[3] == 0 and a.valid_samples[2] == 50
    np.testing.assert_array_equal(a.mdp.dense()[3, :, a.failure_state], 1.0)


def test_parking_model_rows_and_structure():
    sim = ParkingSimulator()
    disc = parking_discretizer(x_width=0.3, y_top=-0.4, heading_bins_in_tolerance=1, speed_levels=2)
    m = estimate_model(sim, disc, samples_per_cell=4, seed=0)
    row_sums = np.asarray(m.mdp.P.sum(axis=1)).ravel()
    np.testing.assert_allclose(row_sums, 1.0, atol=1e-12)
    assert m.mdp.n_states == disc.n_cells + 2 and m.mdp.n_actions == 9
    start = disc.transform(sim.coordinates(sim.reset_batch(1, 0)))[0]
    assert m.mdp.initial[start] == 1.0
    assert 0.0 <= m.reward.min() and m.reward.max() <= 1.0 and m.reward.max() > 0
    # cells inside a parked car hold no valid state
    inside = disc.transform([[sim.config.nominal_obstacles()[1, 0], sim.config.nominal_obstacles()[1, 1], 0, 0]])
    assert m.valid_samples[inside[0]] == 0
    obs = m.observation([0, 1, 2])
    sub, mapping = disc.project([0, 1, 2])
    assert obs.shape == (m.mdp.n_states,) and obs.max() == sub.n_cells + 1
    np.testing.assert_array_equal(obs[:disc.n_cells], mapping)


def test_parking_grid_is_aligned_with_the_parking_test():
    """Every cell is wholly inside or wholly outside the parked set (centre box x heading)."""
    from hirl.domains.parking.env import _in_slot

    sim = ParkingSimulator(gap=0.7)
    disc = parking_discretizer(0.7)
    p = sim.params
    rng = np.random.default_rng(0)
    X = rng.uniform([-1.4, -1.0, -0.6, 0.0], [1.4, -0.6, 0.6, 0.0], size=(20000, 4))
    S = sim.from_coordinates(X)
    member = np.array([_in_slot(s, p) for s in S]) & (np.abs(X[:, 2]) <= HEADING_TOLERANCE)
    cells = disc.transform(X)
    for c in np.unique(cells[member]):
        assert member[cells == c].all()
    assert member.sum() > 100


# --- evaluator ---------------------------------------------------------------

def test_evaluator_success_steps_and_horizon():
    dom = Conveyor()
    disc = UniformDiscretizer([0.0], [1.0], [10])
    up, down = np.ones((1, 10), dtype=np.int64), np.zeros((1, 10), dtype=np.int64)
    res = RolloutEvaluator(dom, disc, episodes=5).rollout(np.vstack([up, down]))
    np.testing.assert_array_equal(res.success_rate, [1.0, 0.0])
    np.testing.assert_array_equal(res.steps[0], 8)  # 0.5 + 8 * 0.0625 = 1
    np.testing.assert_array_equal(res.failure[1], True)
    assert RolloutEvaluator(dom, disc, episodes=5, horizon=7).rollout(up).success_rate[0] == 0.0


def test_evaluator_success_rate_matches_binomial():
    dom = Conveyor(slip=0.4)
    disc = UniformDiscretizer([0.0], [1.0], [10])
    E, H = 4000, 14
    rate = RolloutEvaluator(dom, disc, episodes=E, seed=2, horizon=H).rollout(np.ones((1, 10), dtype=np.int64))
    exact = binom.sf(7, H, 0.6)  # at least 8 of H moves succeed
    assert abs(rate.success_rate[0] - exact) < 5 * np.sqrt(exact * (1 - exact) / E)


def test_evaluator_follows_progress():
    """Augmented policies: progress 1 after entering the top cell, where the policy turns back."""
    dom = Conveyor()
    disc = UniformDiscretizer([0.0], [1.0], [10])
    observation = np.vstack([np.arange(10), 10 + np.arange(10)])
    advance = np.zeros((2, 10), dtype=np.int64)
    advance[0, 9] = 1
    advance[1, :] = 1
    policy = np.r_[np.ones(10), np.zeros(10)].astype(np.int64)
    res = RolloutEvaluator(dom, disc, episodes=2, observation=observation, advance=advance).rollout(policy)
    assert res.failure.all() and not res.success.any()
    np.testing.assert_array_equal(res.steps, 7 + 16)  # up to 0.9375, then 16 steps to -0.0625 < 0
    with pytest.raises(ValueError, match="needs `advance`"):
        RolloutEvaluator(dom, disc, observation=observation)


def test_evaluator_as_q_learning_evaluator():
    dom = Conveyor(slip=0.2)
    disc = UniformDiscretizer([0.0], [1.0], [10])
    m = estimate_model(dom, disc, samples_per_cell=64, seed=0)
    ev = RolloutEvaluator(dom, disc, episodes=20, seed=0)
    res = q_learning(m.mdp, m.reward, seeds=[0, 1, 2], episodes=30, evaluator=ev, discount=0.95)
    assert res.curve.shape == (3, 30)
    assert np.all((res.curve >= 0) & (res.curve <= 1))
    # planning on the model solves this toy, and the evaluator agrees
    _, _, pi = value_iteration(m.mdp, m.reward)
    assert ev.rollout(pi[0, :10][None, :]).success_rate[0] > 0.95
    assert ev(np.random.default_rng(0).random((2, 12, 2))).shape == (2,)


def test_parking_evaluator_uses_common_random_numbers():
    sim = ParkingSimulator(noise=0.3, init_sigma=0.05)
    disc = parking_discretizer(x_width=0.3, y_top=-0.4, heading_bins_in_tolerance=1, speed_levels=2)
    rng = np.random.default_rng(0)
    p1, p2 = rng.integers(0, 9, (2, disc.n_cells))
    ev = RolloutEvaluator(sim, disc, episodes=50, seed=4)
    alone = ev.rollout(p1[None, :])
    both = ev.rollout(np.vstack([p1, p2]))
    np.testing.assert_array_equal(alone.steps[0], both.steps[0])
    np.testing.assert_array_equal(alone.failure[0], both.failure[0])
    with pytest.raises(ValueError, match="episodes"):
        RolloutEvaluator(sim, disc, episodes=0)
    with pytest.raises(ValueError, match="observation must cover"):
        RolloutEvaluator(sim, disc, observation=np.zeros(3, dtype=np.int64))
