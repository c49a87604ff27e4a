"""hirl.rl: batched Q-learning against value iteration."""

import numpy as np
import pytest

from hirl.domains.gridworld.env import GridWorldEnv
from hirl.mdp import TabularMDP, value_iteration, expected_return
from hirl.rl import evaluate_greedy, learning_rate_schedule, q_learning

SMALL = """
######
#S...#
#.##.#
#...0#
######
"""


def test_learning_rate_schedule_is_the_authors_decay():
    a = learning_rate_schedule(3, 0.1, 100)
    np.testing.assert_allclose(a, [0.1 * 101 / (100 + k ** 1.1) for k in (1, 2, 3)])
    np.testing.assert_allclose(learning_rate_schedule(4, 0.3, None), 0.3)


def test_q_learning_converges_to_value_iteration_q_star():
    # A random discounted MDP where every state is visited often: Q-learning's
    # fixed point is Q*, so with enough updates the tables must agree.
    rng = np.random.default_rng(0)
    S, A, g = 4, 2, 0.5
    P = rng.random((S, A, S)) + 0.2
    P /= P.sum(axis=2, keepdims=True)
    R = rng.random((S, A))
    mdp = TabularMDP.create(P, np.full(S, 1 / S), horizon=50, discount=1.0)
    _, Q_star, pi_star = value_iteration(mdp.with_horizon(None, g), R, tol=1e-12)
    res = q_learning(mdp, R, seeds=[0, 1, 2], episodes=600, epsilon=1.0, learning_rate=0.2,
                     decay_n0=10, discount=g, eval_every=600)
    assert np.max(np.abs(res.Q - Q_star)) < 0.05
    assert np.all(res.greedy() == pi_star)


def test_q_learning_greedy_policy_reaches_the_grid_optimum():
    env = GridWorldEnv(SMALL, noise=0.1, step_reward=-0.01)
    m = env.tabular_model()
    V, _, _ = value_iteration(m.mdp, m.reward)
    res = q_learning(m.mdp, m.reward, seeds=range(5), episodes=300, decay_n0=100)
    np.testing.assert_allclose(res.curve[:, -1], m.mdp.initial @ V[0], atol=0.02)


def test_exact_evaluation_matches_policy_evaluation():
    env = GridWorldEnv(SMALL, noise=0.2, step_reward=-0.01)
    m = env.tabular_model()
    rng = np.random.default_rng(5)
    Q = rng.normal(size=(3, m.mdp.n_states, 4))
    got = evaluate_greedy(m.mdp, Q, m.reward)
    want = [expected_return(m.mdp, q.argmax(axis=1), m.reward) for q in Q]
    np.testing.assert_allclose(got, want, rtol=1e-10)


def test_observation_map_shares_q_rows():
    # The agent sees only the cell: the (cell, progress) world has 2 progress values.
    env = GridWorldEnv(SMALL, noise=0.0)
    m = env.tabular_model()
    res = q_learning(m.mdp, m.reward, seeds=[0], episodes=5, observation=m.cell)
    assert res.Q.shape == (1, m.n_cells, 4)


def test_seeds_are_independent_and_deterministic():
    env = GridWorldEnv(SMALL, noise=0.1)
    m = env.tabular_model()
    a = q_learning(m.mdp, m.reward, seeds=[3, 4, 5], episodes=20)
    b = q_learning(m.mdp, m.reward, seeds=[7, 4], episodes=20)
    c = q_learning(m.mdp, m.reward, seeds=[3, 4, 5], episodes=20)
    np.testing.assert_array_equal(a.Q, c.Q)
    np.testing.assert_array_equal(a.curve, c.curve)
    # seed 4 gives the same run whatever runs beside it
    np.testing.assert_array_equal(a.Q[1], b.Q[1])
    assert not np.array_equal(a.Q[0], a.Q[1])


def test_evaluator_replaces_exact_evaluation():
    env = GridWorldEnv(SMALL, noise=0.1)
    m = env.tabular_model()
    res = q_learning(m.mdp, m.reward, seeds=[0, 1], episodes=4, eval_every=2,
                     evaluator=lambda Q: np.full(Q.shape[0], 7.0))
    np.testing.assert_array_equal(res.curve, 7.0)
    np.testing.assert_array_equal(res.eval_episodes, [2, 4])
    with pytest.raises(ValueError, match="evaluator must return"):
        q_learning(m.mdp, m.reward, seeds=[0, 1], episodes=2, evaluator=lambda Q: np.zeros(3))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"seeds": []}, "at least one seed"),
        ({"episodes": 0}, "episodes must be a positive integer"),
        ({"episodes": -3}, "episodes must be a positive integer"),
        ({"epsilon": 1.5}, "epsilon"),
        ({"learning_rate": 0.0}, "learning_rate"),
        ({"discount": -0.1}, "discount"),
        ({"eval_every": 0}, "eval_every"),
        ({"decay_n0": -1}, "decay_n0"),
        ({"seeds": [0.5]}, "integers"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    m = GridWorldEnv(SMALL).tabular_model()
    base = {"seeds": [0], "episodes": 2}
    with pytest.raises(ValueError, match=match):
        q_learning(m.mdp, m.reward, **{**base, **kwargs})


def test_bad_observation_map_raises():
    m = GridWorldEnv(SMALL).tabular_model()
    with pytest.raises(ValueError, match="observation must be an integer array"):
        q_learning(m.mdp, m.reward, seeds=[0], episodes=1, observation=np.zeros(3, dtype=int))
