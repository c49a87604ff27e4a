"""Bad input to the public API raises at once, with a message naming the problem.

One test per kind of bad input that once crashed, returned a silent wrong answer,
or failed with an error that did not say what was wrong (issue 16).
"""

import json
import math

import gymnasium as gym
import numpy as np
import pytest

import hirl.envs  # noqa: F401  (registers the environments)
from hirl import validation as V
from hirl.experiment import GridTask
from hirl.augment import BoxRegion
from hirl.domains.gridworld.env import GridWorldEnv
from hirl.domains.parking.env import ParkingEnv, noise_streams, step_batch
from hirl.experiments import QLearningSettings
from hirl.irl import MaxEntIRL
from hirl.mdp import TabularMDP, sample_trajectories, value_iteration
from hirl.rl import evaluate_greedy, q_learning
from hirl.streams import seed_streams

SMALL = ["S.0"]


def chain(horizon=5):
    """Two states, two actions: action 1 moves to state 1 (terminal)."""
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = P[0, 1, 1] = 1.0
    P[1, :, 1] = 1.0
    return TabularMDP.create(P, [1.0, 0.0], horizon=horizon, terminal=[False, True])


R = np.array([[0.0, 1.0], [0.0, 0.0]])


# --- the crash -------------------------------------------------------------
def test_evaluate_greedy_wrong_q_shape_raises_instead_of_crashing():
    mdp = chain()
    with pytest.raises(ValueError, match=r"Q must have shape \(n_seeds, n_observations, 2\).*\(1, 3, 5\)"):
        evaluate_greedy(mdp, np.zeros((1, 3, 5)), R)
    with pytest.raises(ValueError, match="Q must be 3-D"):
        evaluate_greedy(mdp, np.zeros((3, 2)), R)
    with pytest.raises(ValueError, match="observation index 1 is out of range for 1"):
        evaluate_greedy(mdp, np.zeros((1, 1, 2)), R)
    with pytest.raises(ValueError, match="Q contains NaN"):
        evaluate_greedy(mdp, np.full((1, 2, 2), np.nan), R)
    with pytest.raises(TypeError, match="mdp must be a"):
        evaluate_greedy("maze", np.zeros((1, 2, 2)), R)
    # the right shape still gives the exact value: action 0 everywhere earns nothing
    assert evaluate_greedy(mdp, np.zeros((1, 2, 2)), R).tolist() == [0.0]


# --- silent wrong answers ----------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    ({"q_init": np.nan}, "q_init must be a number, got NaN"),
    ({"q_init": np.inf}, "q_init must be finite"),
    ({"decay_n0": np.nan}, "decay_n0 must be a number, got NaN"),
    ({"episodes": 5, "eval_every": 10}, "eval_every=10 exceeds episodes=5"),
    ({"epsilon": np.nan}, "epsilon must be a number"),
    ({"learning_rate": 0.0}, r"learning_rate must lie in \(0.0, 1.0\], got 0.0"),
    ({"seeds": [-1]}, "seeds must be non-negative integers.*seeds\\[0\\]"),
    ({"seeds": [1.5]}, "seeds must be non-negative integers.*1.5"),
    ({"seeds": ["a"]}, "seeds must be non-negative integers.*str"),
    ({"horizon": np.inf}, "horizon must be an integer, got inf"),
    ({"evaluator": 3}, "evaluator must be callable"),
])
def test_q_learning_bad_settings(kwargs, match):
    args = {"seeds": [0], "episodes": 10, **kwargs}
    with pytest.raises((ValueError, TypeError), match=match):
        q_learning(chain(), R, **args)


def test_evaluator_returning_nan_is_refused():
    with pytest.raises(ValueError, match="evaluator returned NaN or infinite scores after 2 episodes"):
        q_learning(chain(), R, seeds=[0, 1], episodes=4, eval_every=2,
                   evaluator=lambda Q: np.array([0.5, np.nan]))


@pytest.mark.parametrize("kwargs, match", [
    ({"epsilon": 2.0}, r"epsilon must lie in \[0.0, 1.0\], got 2.0"),
    ({"discount": -0.1}, "discount must lie in"),
    ({"decay_n0": np.nan}, "decay_n0 must be a number"),
    ({"episodes": 10, "eval_every": 20}, "eval_every=20 exceeds episodes=10"),
    ({"episodes": 2.5}, "episodes must be an integer, got 2.5"),
])
def test_q_learning_settings_refuse_impossible_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        QLearningSettings(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    ({"theta0": [np.nan, 0.0]}, r"theta0 contains NaN or infinite values \(first at index \(0,\)\)"),
    ({"max_iter": -3}, "max_iter must be a positive integer, got -3"),
    ({"tol": np.nan}, "tol must be a number, got NaN"),
    ({"tol": 0.0}, "tol must be > 0"),
])
def test_maxent_irl_bad_settings(kwargs, match):
    mdp = chain()
    states = np.array([[0, 1, -1, -1, -1, -1]])
    actions = np.array([[1, -1, -1, -1, -1]])
    with pytest.raises(ValueError, match=match):
        MaxEntIRL(**kwargs).fit(mdp, np.eye(2), states, actions)


@pytest.mark.parametrize("kwargs, match", [
    ({"tol": -1.0}, "tol must be > 0"),
    ({"tol": np.nan}, "tol must be a number, got NaN"),
    ({"max_iter": 0}, "max_iter must be a positive integer, got 0"),
])
def test_soft_values_bad_settings(kwargs, match):
    from hirl.irl import soft_values
    with pytest.raises(ValueError, match=match):
        soft_values(chain(), np.zeros(2), **kwargs)


@pytest.mark.parametrize("kw", ["goal_reward", "step_reward", "noise"])
def test_gridworld_refuses_nan_rewards_and_noise(kw):
    with pytest.raises(ValueError, match=f"{kw} must be a number, got NaN"):
        gym.make("hirl/Maze-v0", **{kw: math.nan})


def test_parking_step_batch_refuses_a_short_parameter_vector():
    s = ParkingEnv().config.nominal_state()[None, :]
    with pytest.raises(ValueError, match=r"params must have shape \(27,\), got \(5,\)"):
        step_batch(s, [0], np.random.default_rng(0), params=np.zeros(5))
    with pytest.raises(ValueError, match="noise must lie in"):
        step_batch(s, [0], np.random.default_rng(0), noise=1.5)


@pytest.mark.parametrize("make", [lambda: GridWorldEnv(SMALL), ParkingEnv])
def test_raw_envs_refuse_to_step_before_reset(make):
    env = make()
    with pytest.raises(gym.error.ResetNeeded, match=r"reset\(\) before step\(\)"):
        env.step(0)
    env.reset(seed=0)
    env.step(0)  # and step after reset


@pytest.mark.parametrize("make, allowed", [
    (lambda: GridWorldEnv(SMALL), "takes no options"),
    (ParkingEnv, "takes no options"),
])
def test_reset_options_the_env_would_ignore_are_refused(make, allowed):
    with pytest.raises(ValueError, match=f"{allowed}; got unsupported option\\(s\\) \\['state'\\]"):
        make().reset(seed=0, options={"state": [0, 0]})


def test_pinball_and_acrobot_refuse_unknown_options_but_honour_state():
    from hirl.domains.acrobot.env import AcrobotEnv

    env = AcrobotEnv()
    with pytest.raises(ValueError, match=r"takes only \['high', 'low', 'state'\]; got unsupported option\(s\) \['stat'\]"):
        env.reset(seed=0, options={"stat": [0, 0, 0, 0]})
    _, info = env.reset(seed=0, options={"state": [0.1, 0.2, 0.0, 0.0]})
    assert info["state"].tolist() == [0.1, 0.2, 0.0, 0.0]


def test_box_region_refuses_nan_bounds():
    with pytest.raises(ValueError, match="bounds must be numbers, got NaN"):
        BoxRegion([0.0, np.nan], [1.0, 1.0])


# --- obscure errors ----------------------------------------------------------
@pytest.mark.parametrize("seeds, match", [
    ([-1], r"seeds\[0\] must be a non-negative integer, got -1"),
    ([0, 2.5], r"seeds\[1\] must be an integer, got 2.5"),
    ([True], "boolean"),
])
def test_seed_streams_name_the_bad_seed(seeds, match):
    with pytest.raises(ValueError, match=match):
        seed_streams(seeds)


def test_value_iteration_bad_tolerance_and_iterations():
    mdp = chain().with_horizon(None, discount=0.9)
    with pytest.raises(ValueError, match="tol must be > 0"):
        value_iteration(mdp, R, tol=-1)
    with pytest.raises(ValueError, match="max_iter must be a positive integer"):
        value_iteration(mdp, R, max_iter=0)


@pytest.mark.parametrize("horizon", [math.inf, 2.5, 0, True])
def test_impossible_horizons(horizon):
    P = chain().dense()
    with pytest.raises(ValueError, match="horizon must be"):
        TabularMDP.create(P, [1.0, 0.0], horizon=horizon)
    with pytest.raises(ValueError, match="horizon must be"):
        sample_trajectories(chain(), np.zeros(2, dtype=int), 3, rng=0, horizon=horizon)


def test_sample_trajectories_bad_seed():
    with pytest.raises(ValueError, match="rng \\(a seed\\) must be a non-negative integer, got -4"):
        sample_trajectories(chain(), np.zeros(2, dtype=int), 3, rng=-4)


def test_non_stochastic_transitions_and_terminal_mask():
    P = chain().dense()
    P[0, 1, 1] = 0.5
    with pytest.raises(ValueError, match=r"P\(.\|s=0, a=1\) sums to 0.5"):
        TabularMDP.create(P, [1.0, 0.0], horizon=3)
    with pytest.raises(ValueError, match="terminal must be a boolean mask"):
        TabularMDP.create(chain().dense(), [1.0, 0.0], horizon=3, terminal=[0.5, 2.0])


def test_metrics_csv_missing_a_column_names_file_and_column(tmp_path):
    from hirl.summary import read_metrics

    (tmp_path / "maze_metrics.csv").write_text("method,max_mean,max_ci_low\nRL,1.0,0.5\n")
    with pytest.raises(ValueError, match=r"maze_metrics.csv lacks the column\(s\) \['max_ci_high'"):
        read_metrics(tmp_path, "maze")


def test_truncated_claims_json_names_the_file(tmp_path, monkeypatch):
    from hirl import claims

    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    (tmp_path / "claims.json").write_text(json.dumps([{"id": "C1"}])[:7])
    with pytest.raises(ValueError, match=r"claims.json is not valid JSON \(truncated"):
        claims.load_claims()


# --- late errors ---------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    ({"episodes": -1}, "episodes must be a positive integer, got -1"),
    ({"seeds": [0, -2]}, r"seeds\[1\]"),
    ({"epsilon": np.nan}, "epsilon must be a number"),
    ({"eval_every": 500, "episodes": 100}, "eval_every=500 exceeds episodes=100"),
])
def test_run_parking_condition_fails_before_any_work(kwargs, match, monkeypatch):
    from hirl import parking

    def no_work(*a, **k):
        raise AssertionError("work started before the arguments were checked")

    monkeypatch.setattr(parking, "demonstrate", no_work)
    monkeypatch.setattr(parking, "parking_discretizer", no_work)
    with pytest.raises(ValueError, match=match):
        parking.run_parking_condition(**kwargs)


# --- the helpers themselves ------------------------------------------------------
def test_helpers_accept_good_values_and_convert():
    assert V.check_int("n", 3.0) == 3 and type(V.check_int("n", np.int64(3))) is int
    assert V.check_real("x", np.float32(0.5), low=0, high=1) == 0.5
    assert V.check_real("x", math.inf, allow_inf=True) == math.inf
    assert V.check_seeds("s", range(3)).tolist() == [0, 1, 2]
    a = V.check_array("a", [[1, 2]], shape=(None, 2), dtype=np.int64)
    assert a.dtype == np.int64 and a.shape == (1, 2)
    with pytest.raises(ValueError, match="a must be a rectangular"):
        V.check_array("a", [[1, 2], [3]])
    with pytest.raises(TypeError, match="must hold integers"):
        V.check_array("a", [0.5], dtype=np.int64)


# --- the wider sweep: every public module names its bad input ------------------
def _sweep_cases():
    from hirl import augment as AU
    from hirl import irl
    from hirl import segmentation as SG
    from hirl.stats import greater, mean_ci

    mdp = chain()
    return [
        (lambda: value_iteration(mdp, [[0, 1], [0]]), "reward must be a rectangular array"),
        (lambda: TabularMDP.create("abc", [1.0], horizon=2), "transitions must be numeric"),
        (lambda: irl.one_hot_states(2.5), "n_states must be an integer, got 2.5"),
        (lambda: irl.log_likelihood(mdp, R, [[0, 1, 1], [0]], [[1, 1], [1]]), "states must be a rectangular"),
        (lambda: SG.TransitionStateClustering(random_state=-1).fit([np.zeros((5, 2))] * 3),
         "random_state must be a non-negative integer, got -1"),
        (lambda: SG.stack_windows(np.zeros((2, 2)), 5), r"window must be an integer in \[1, 2\], got 5"),
        (lambda: SG.match_transitions([1], [1], -1), "tolerance must be a non-negative integer"),
        (lambda: SG.gaussian_conditional(np.zeros(2), np.eye(2), 5), r"n_in must be an integer in \[1, 1\]"),
        (lambda: SG.least_squares_dynamics(np.zeros((5, 2)), np.zeros((4, 2))), r"Y must have shape \(5, any\)"),
        (lambda: SG.SubGoal(np.array([np.nan, 0.0]), np.eye(2), 0.5, 2.0), "mean contains NaN"),
        (lambda: SG.SubGoal(np.zeros(2), np.eye(2), 0.5, np.nan), "z_alpha must be a number"),
        (lambda: BoxRegion([0.0], [1.0]).contains(np.array([[np.nan]])), "points contains NaN"),
        (lambda: AU.progress_counts(np.array([[0.5, 1.0]])), "membership must be a boolean array"),
        (lambda: AU.progress_vectors([0, 1], -1), "k must be a non-negative integer"),
        (lambda: mean_ci([1.0, 2.0], axis=3), r"axis 3 is out of range for values of shape \(2,\)"),
        (lambda: greater([1.0, np.nan], [1.0, 2.0]), "a contains NaN"),
        (lambda: greater([1.0, 2.0], [1.0, 2.0], alpha=2), r"alpha must lie in \(0.0, 1.0\)"),
        (lambda: gym.make("hirl/Maze-v0", max_steps=math.inf), "max_steps must be an integer, got inf"),
    ]


@pytest.mark.parametrize("i", range(18))
def test_sweep_of_bad_inputs(i):
    f, match = _sweep_cases()[i]
    with pytest.raises(ValueError, match=match):
        f()


def test_acrobot_step_before_reset():
    from hirl.domains.acrobot.env import AcrobotEnv

    with pytest.raises(gym.error.ResetNeeded, match=r"reset\(\) before step\(\)"):
        AcrobotEnv().step(0)


def test_an_mdp_built_around_create_cannot_reach_the_compiled_loops():
    good = chain()
    bad = TabularMDP(good.P, np.array([1.0]), 2, 2, 5, 1.0, good.terminal)  # initial too short
    with pytest.raises(ValueError, match=r"mdp is inconsistent .*initial \(1,\).*TabularMDP.create"):
        q_learning(bad, R, seeds=[0], episodes=2)
    with pytest.raises(ValueError, match="mdp is inconsistent"):
        evaluate_greedy(bad, np.zeros((1, 2, 2)), R)


@pytest.mark.parametrize("case, match", [
    ("demos_seed", "rng \\(a seed\\) must be a non-negative integer, got -1"),
    ("demos_tries", "max_tries must be a positive integer, got 0"),
    ("hirl_features", "features must be one of"),
    ("reach_shapes", r"eval_episodes must have shape \(2,\), got \(3,\)"),
    ("reach_level", "level must be a number, got NaN"),
    ("grid_domain", "unknown domain 'maze'"),
])
def test_grid_experiment_inputs(case, match):
    from hirl import experiments as E
    from hirl import methods as M
    from hirl.domains.gridworld.expert import grid_demonstrations

    env = GridWorldEnv(SMALL)
    calls = {
        "demos_seed": lambda: grid_demonstrations(env, n=2, rng=-1),
        "demos_tries": lambda: grid_demonstrations(env, n=2, max_tries=0),
        "hirl_features": lambda: M.hirl_problem(env.tabular_model(), None, [1], features="foo"),
        "reach_shapes": lambda: E.episodes_to_reach(np.array([0.1, 0.5]), np.array([1, 2, 3]), 0.2),
        "reach_level": lambda: E.episodes_to_reach(np.array([0.1, 0.5]), np.array([1, 2]), math.nan),
        "grid_domain": lambda: GridTask("maze"),
    }
    with pytest.raises(ValueError, match=match):
        calls[case]()


def test_parking_vector_env_refuses_to_step_before_reset():
    from hirl.domains.parking.env import ParkingVectorEnv

    with pytest.raises(gym.error.ResetNeeded, match=r"ParkingVectorEnv.reset\(\) before step\(\)"):
        ParkingVectorEnv(2).step(np.zeros(2, dtype=int))


@pytest.mark.parametrize("call", ["parking_demo", "episode_seeds", "sub_seed", "acrobot_demo", "pinball_demo",
                                  "acrobot_eval"])
def test_episode_seeds_name_a_negative_seed(call):
    from hirl import streams
    from hirl.domains.acrobot import env as acrobot_env, expert as acrobot
    from hirl.domains.parking import expert as parking
    from hirl.domains.pinball import expert as pinball

    f = {"parking_demo": lambda: parking.demonstrate(2, seed=-1),
         "episode_seeds": lambda: streams.episode_seeds(-1, 3),
         "sub_seed": lambda: streams.sub_seed(-1, 1),
         "acrobot_demo": lambda: acrobot.demonstrations(3, seed=-1),
         "pinball_demo": lambda: pinball.demonstrations(3, seed=-1),
         "acrobot_eval": lambda: acrobot_env.evaluate(lambda o: 0, 1, seed=-1)}[call]
    with pytest.raises(ValueError, match="seed must be a non-negative integer, got -1"):
        f()
