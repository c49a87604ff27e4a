"""hirl.domains.gridworld.env: the environment and its exact tabular model agree."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hirl.envs  # noqa: F401  (registers the environments)
from hirl.domains.gridworld.env import GridWorldEnv, parse_map
from hirl.mdp import value_iteration

TWO_GOALS = """
#######
#S...0#
#.###.#
#1....#
#######
"""


def test_check_env_passes():
    env = GridWorldEnv(TWO_GOALS, render_mode="rgb_array")
    check_env(env, skip_render_check=False)


def test_registered_with_gymnasium():
    env = gym.make("hirl/GridWorld-v0", ascii_map=TWO_GOALS, noise=0.0)
    obs, info = env.reset(seed=0)
    assert tuple(obs) == (1, 1) and info["progress"] == 0


def test_parse_map():
    free, start, goals = parse_map(TWO_GOALS)
    assert free.shape == (5, 7) and start == (1, 1) and goals == [(1, 5), (3, 1)]
    assert not free[0].any() and free[1, 1:6].all()


@pytest.mark.parametrize(
    "ascii_map, match",
    [
        ("", "empty"),
        ("#S0#\n#..", "same length"),
        ("#S0x", "unknown characters"),
        ("#..0#", "exactly one start"),
        ("#S.1#", "numbered 0, 1"),
        ("#S0.0#", "appears 2 times"),
    ],
)
def test_bad_maps_raise(ascii_map, match):
    with pytest.raises(ValueError, match=match):
        GridWorldEnv(ascii_map)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="noise"):
        GridWorldEnv(TWO_GOALS, noise=1.5)
    with pytest.raises(ValueError, match="max_steps"):
        GridWorldEnv(TWO_GOALS, max_steps=0)
    with pytest.raises(ValueError, match="at least one goal"):
        GridWorldEnv("#S.#")


def test_deterministic_rollout_collects_goals_in_order():
    env = GridWorldEnv(TWO_GOALS, noise=0.0)
    env.reset(seed=0)
    rewards = []
    for a in [3, 3, 3, 3]:                      # right to goal 0
        rewards.append(env.step(a)[1])
    assert rewards == [0, 0, 0, 1.0]
    for a in [1, 1, 2, 2, 2]:                   # down, down, left x3 (passes no goal)
        obs, r, term, trunc, info = env.step(a)
    assert info["progress"] == 1 and not term
    obs, r, term, trunc, info = env.step(2)     # into goal 1
    assert r == 1.0 and term and info["progress"] == 2


def test_goal_1_before_goal_0_pays_nothing():
    env = GridWorldEnv(TWO_GOALS, noise=0.0)
    env.reset(seed=0)
    out = [env.step(a) for a in [1, 1]]          # straight down onto goal 1 first
    assert tuple(out[-1][0]) == (3, 1) and out[-1][1] == 0.0 and out[-1][4]["progress"] == 0


def test_model_matches_simulation_frequencies():
    env = GridWorldEnv(TWO_GOALS, noise=0.3)
    m = env.tabular_model()
    P = m.mdp.dense()
    w0 = int(np.argmax(m.mdp.initial))
    env.reset(seed=123)
    counts = np.zeros(m.mdp.n_states)
    n = 4000
    for _ in range(n):
        env.reset()
        obs = env.step(3)[0]          # "right" from the start cell
        counts[m.cell_index(obs)] += 1
    np.testing.assert_allclose(counts / n, P[w0, 3], atol=4 * np.sqrt(0.25 / n))


def test_model_optimum_is_two_goals_without_noise():
    env = GridWorldEnv(TWO_GOALS, noise=0.0, step_reward=0.0)
    m = env.tabular_model()
    V, _, _ = value_iteration(m.mdp, m.reward)
    assert m.mdp.initial @ V[0] == pytest.approx(2.0)
    # The episode ends exactly when both goals have been reached.
    np.testing.assert_array_equal(m.mdp.terminal, m.progress == 2)
