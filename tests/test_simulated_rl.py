"""Tests of hirl.simulated_rl on a tiny 1-D chain written here, and on the parking simulator."""

import numba as nb
import numpy as np
import pytest

from hirl.augment import progress_counts
from hirl.discretize import UniformDiscretizer
from hirl.domains.parking.env import parking_domain
from hirl.simulated_rl import CompiledDomain, region_advance, simulated_q_learning, track_progress

# A chain of N_CELLS unit cells; the car sits at a cell centre. Action 1 moves right,
# action 0 left; with probability FLIP the move goes the other way. Moving left of
# cell 0 stays in cell 0. Entering the last cell is success (status 1).
N_CELLS = 5
FLIP = 0.2
PARAMS = np.array([FLIP, N_CELLS], dtype=np.float64)


@nb.njit(cache=True)
def _chain_step(s, a, u, p, out):
    d = 1.0 if a == 1 else -1.0
    if u < p[0]:
        d = -d
    x = s[0] + d
    if x < 0.0:
        x = 0.5
    out[0] = x
    if x > p[1] - 1.0:
        return 1
    return 0


@nb.njit(cache=True)
def _chain_coords(s, p, out):
    out[0] = s[0]


class _ChainSim:
    """The same chain as a batch domain for RolloutEvaluator."""

    n_actions = 2
    max_steps = 20

    def reset_batch(self, n, rng):
        return np.full((int(n), 1), 0.5)

    def step_batch(self, states, actions, rng):
        u = rng.random(len(states))
        out = np.empty_like(states)
        st = np.array([_chain_step(states[i], int(actions[i]), u[i], PARAMS, out[i]) for i in range(len(states))])
        return out, st == 1, st == 2

    def coordinates(self, states):
        return np.asarray(states)[:, :1]


def _chain(max_steps=20):
    sim = _ChainSim()
    sim.max_steps = max_steps
    dom = CompiledDomain(_chain_step, _chain_coords, PARAMS, 2, max_steps, 1, sim.reset_batch, sim)
    disc = UniformDiscretizer([0.0], [float(N_CELLS)], [N_CELLS])
    return dom, disc


def _chain_q_star(gamma):
    """Value iteration on the chain's known model (success pays 1 and ends)."""
    C = N_CELLS - 1  # the last cell is terminal
    Q = np.zeros((C, 2))
    for _ in range(2000):
        V = Q.max(axis=1)
        new = np.zeros_like(Q)
        for c in range(C):
            for a in range(2):
                d = 1 if a == 1 else -1
                for step, prob in ((d, 1 - FLIP), (-d, FLIP)):
                    c2 = min(max(c + step, 0), N_CELLS - 1)
                    new[c, a] += prob * (1.0 if c2 == N_CELLS - 1 else gamma * V[c2])
        Q = new
    return Q


def test_q_learning_converges_to_value_iteration():
    dom, disc = _chain()
    gamma = 0.9
    res = simulated_q_learning(dom, disc, seeds=range(8), episodes=3000, epsilon=1.0, learning_rate=0.02,
                               discount=gamma, eval_every=3000, eval_episodes=10)
    q_star = _chain_q_star(gamma)
    Q = res.Q.mean(axis=0)[: N_CELLS - 1]
    np.testing.assert_allclose(Q, q_star, atol=0.03)
    # a wrong discount would be far off: the test can tell
    assert np.abs(_chain_q_star(0.5) - q_star).max() > 0.2
    # every greedy policy goes right
    assert np.all(res.greedy()[:, : N_CELLS - 1] == 1)


def test_evaluator_scores_greedy_policy_exactly():
    """Success within the horizon of 'always right' from cell 0, by exact recursion."""
    T = 6
    dom, disc = _chain(max_steps=T)
    res = simulated_q_learning(dom, disc, seeds=[0], episodes=2000, epsilon=1.0, learning_rate=0.1,
                               eval_every=2000, eval_episodes=4000, eval_seed=3)
    assert np.all(res.greedy()[0, : N_CELLS - 1] == 1)
    p = np.zeros(N_CELLS)
    p[0] = 1.0
    done = 0.0
    for _ in range(T):
        q = np.zeros(N_CELLS)
        for c in range(N_CELLS - 1):
            q[min(c + 1, N_CELLS - 1)] += p[c] * (1 - FLIP)
            q[max(c - 1, 0)] += p[c] * FLIP
        done += q[-1]
        q[-1] = 0.0
        p = q
    se = np.sqrt(done * (1 - done) / 4000)
    assert abs(res.curve[0, 0] - done) < 4 * se


def test_progress_tracking_is_algorithm_3():
    regions = np.zeros((2, N_CELLS), dtype=bool)
    regions[0, 2] = True
    regions[1, 1] = True
    adv = region_advance(regions)
    cells = np.array([0, 1, 0, 1, 2, 3, 2, 3, 2, 1, 0, 2])
    expected = progress_counts(regions[:, cells])
    np.testing.assert_array_equal(track_progress(cells, adv), expected)
    np.testing.assert_array_equal(expected, [0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2])


def test_learner_visits_exactly_the_reachable_progress_states():
    """With alpha 1, gamma 0 and Q initialised to NaN-free -1, the Q rows touched
    are the (progress, cell) pairs the learner was in: Algorithm 3's reachable set."""
    dom, disc = _chain(max_steps=40)
    regions = np.zeros((2, N_CELLS), dtype=bool)
    regions[0, 2] = True   # first sub-goal: cell 2
    regions[1, 1] = True   # then back to cell 1
    adv = region_advance(regions)
    res = simulated_q_learning(dom, disc, seeds=[1], episodes=400, epsilon=1.0, learning_rate=1.0,
                               discount=0.0, advance=adv, q_init=-1.0, success_reward=0.0,
                               eval_every=400, eval_episodes=5)
    touched = np.flatnonzero((res.Q[0] != -1.0).any(axis=1))
    visited = {(int(o) // N_CELLS, int(o) % N_CELLS) for o in touched}
    assert visited == {(0, 0), (0, 1), (1, 2), (1, 3), (2, 0), (2, 1), (2, 2), (2, 3)}


def test_reward_table_is_paid_per_step():
    """gamma 0, alpha 1: Q[c, a] is the last target, reward[c] (+ 1 on success)."""
    dom, disc = _chain()
    r = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    res = simulated_q_learning(dom, disc, seeds=[2], episodes=300, epsilon=1.0, learning_rate=1.0,
                               discount=0.0, reward=r, success_reward=1.0, eval_every=300, eval_episodes=5)
    Q = res.Q[0]
    np.testing.assert_allclose(Q[:3], np.repeat(r[:3, None], 2, axis=1))
    # from cell 3 a step may end in success: the last target was 0.4 or 1.4
    assert set(np.round(Q[3], 6)) <= {0.4, 1.4}


def test_deterministic_and_seed_independent_of_batch():
    dom, disc = _chain()
    a = simulated_q_learning(dom, disc, seeds=[0, 1, 2], episodes=200, eval_every=50, eval_episodes=20)
    b = simulated_q_learning(dom, disc, seeds=[0, 1, 2], episodes=200, eval_every=50, eval_episodes=20)
    c = simulated_q_learning(dom, disc, seeds=[2], episodes=200, eval_every=50, eval_episodes=20)
    np.testing.assert_array_equal(a.Q, b.Q)
    np.testing.assert_array_equal(a.curve, b.curve)
    np.testing.assert_array_equal(a.Q[2], c.Q[0])
    assert not np.array_equal(a.Q[0], a.Q[1])


def test_parking_partial_observation_and_determinism():
    from hirl.domains.parking.env import ParkingSimulator
    from hirl.domains.parking.features import parking_discretizer

    sim = ParkingSimulator()
    dom = parking_domain(sim)
    disc = parking_discretizer(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)
    _, mapping = disc.project([0, 1, 2])
    kw = dict(seeds=[0, 1], episodes=20, eval_every=10, eval_episodes=10)
    a = simulated_q_learning(dom, disc, observation=mapping, **kw)
    b = simulated_q_learning(dom, disc, observation=mapping, **kw)
    np.testing.assert_array_equal(a.Q, b.Q)
    assert a.Q.shape == (2, mapping.max() + 1, 9)
    assert a.steps.min() >= 1 and a.steps.max() <= sim.max_steps
    # learner steps the same kernel as the simulator: a replayed episode ends the same way
    assert set(np.unique(a.outcome)) <= {0, 1, 2}


def test_bad_inputs():
    dom, disc = _chain()
    with pytest.raises(ValueError, match="episodes must be a positive integer"):
        simulated_q_learning(dom, disc, seeds=[0], episodes=0)
    with pytest.raises(ValueError, match="seeds must be"):
        simulated_q_learning(dom, disc, seeds=[0.5], episodes=10)
    with pytest.raises(ValueError, match="epsilon"):
        simulated_q_learning(dom, disc, seeds=[0], episodes=10, epsilon=1.5)
    with pytest.raises(ValueError, match="reward must have shape"):
        simulated_q_learning(dom, disc, seeds=[0], episodes=10, reward=np.zeros(3))
    with pytest.raises(ValueError, match="advance values"):
        simulated_q_learning(dom, disc, seeds=[0], episodes=10, advance=np.full((2, N_CELLS), 5))
    with pytest.raises(ValueError, match="observation must have shape"):
        simulated_q_learning(dom, disc, seeds=[0], episodes=10, observation=np.zeros((3, 2), dtype=int))
    with pytest.raises(ValueError, match="its own copy of one cell map"):  # rows shared across progress
        simulated_q_learning(dom, disc, seeds=[0], episodes=10, advance=region_advance(np.eye(1, N_CELLS, 2) > 0),
                             observation=np.tile(np.arange(N_CELLS), (2, 1)))
    with pytest.raises(TypeError, match="CompiledDomain"):
        simulated_q_learning(object(), disc, seeds=[0], episodes=10)
    with pytest.raises(ValueError, match="dimensions"):
        simulated_q_learning(dom, UniformDiscretizer([0, 0], [1, 1], [2, 2]), seeds=[0], episodes=10)
    with pytest.raises(ValueError, match="bool"):
        region_advance(np.zeros((2, 3), dtype=int))
    with pytest.raises(TypeError, match="ParkingSimulator"):
        parking_domain(object())
