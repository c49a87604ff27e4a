"""Acrobot: gymnasium's dynamics in the paper's setting, the compiled batch copy, the demonstrator."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.acrobot import AcrobotEnv as GymAcrobot
from gymnasium.utils.env_checker import check_env

import hirl.envs  # noqa: F401  (registers hirl/Acrobot-v0)
from hirl.domains.acrobot.env import (
    MAX_STEPS, NOISE, TORQUES, AcrobotEnv, BatchedAcrobot, evaluate, observation, step_batch, tip_height,
)
from hirl.domains.acrobot.features import SUBGOAL_HEIGHTS
from hirl.domains.acrobot.expert import demonstrations, swing_up_action
from hirl.experiment import ExperimentSettings, SimulatorTask, run_experiment
from hirl.streams import episode_seeds

# The compiled copy may differ from numpy's sin/cos in the last bit; one step
# of error stays at rounding level.
ONE_STEP_ATOL = 1e-12


def _random_states(rng, n):
    return np.column_stack([
        rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n),
        rng.uniform(-4 * np.pi, 4 * np.pi, n), rng.uniform(-9 * np.pi, 9 * np.pi, n)])


def test_step_batch_equals_gymnasium_step_from_any_state():
    rng = np.random.default_rng(0)
    S = _random_states(rng, 300)
    u = rng.uniform(-2.0, 2.0, 300)  # noisy torques included
    gym_env = GymAcrobot()
    gym_env.reset(seed=0)
    expected = []
    for s, ui in zip(S, u):
        gym_env.state = s.copy()
        gym_env.AVAIL_TORQUE = [ui, ui, ui]  # instance copy: any torque through gymnasium's step
        gym_env.step(0)
        expected.append(gym_env.state)
    np.testing.assert_allclose(step_batch(S, u), np.array(expected), rtol=0, atol=ONE_STEP_ATOL)
    # wrapped angles and bounded velocities
    out = step_batch(S, u)
    assert np.all(np.abs(out[:, :2]) <= np.pi)
    assert np.all(np.abs(out[:, 2]) <= 4 * np.pi) and np.all(np.abs(out[:, 3]) <= 9 * np.pi)


def test_env_without_noise_is_gymnasium_acrobot_step_for_step():
    ours = AcrobotEnv(noise=0.0)
    ref = gym.make("Acrobot-v1").unwrapped
    o1, info = ours.reset(seed=3)
    o2, _ = ref.reset(seed=3)
    rng = np.random.default_rng(1)
    np.testing.assert_array_equal(o1, o2)
    for t in range(400):
        prev = np.asarray(ours.state, dtype=np.float64).copy()
        a = int(rng.integers(3))
        o1, r1, te1, tr1, info = ours.step(a)
        o2, r2, te2, _, _ = ref.step(a)
        np.testing.assert_array_equal(o1, o2)  # same code path: bit-identical
        assert te1 == te2 and r1 == float(te2) and not tr1
        # and the compiled copy agrees, one step at a time along the trajectory
        np.testing.assert_allclose(step_batch(prev[None], TORQUES[a])[0], info["state"],
                                   rtol=0, atol=ONE_STEP_ATOL)
        if te1:
            ours.reset(seed=t)
            ref.reset(seed=t)


def test_batch_reproduces_single_envs_under_noise_with_the_same_draws():
    seeds = [11, 12, 13, 14]
    noise = 0.5
    batch = BatchedAcrobot(len(seeds), noise=noise)
    S = batch.reset(seed=seeds)
    envs = [AcrobotEnv(noise=noise) for _ in seeds]
    infos = [e.reset(seed=s)[1] for e, s in zip(envs, seeds)]
    np.testing.assert_array_equal(S, np.array([i["state"] for i in infos]))
    rng = np.random.default_rng(5)
    live = np.ones(len(seeds), dtype=bool)
    for t in range(300):
        # mostly the swing-up, so that episodes end at different times
        a = np.where(rng.random(len(seeds)) < 0.8, swing_up_action(batch.states), rng.integers(0, 3, len(seeds)))
        S, r, te, tr = batch.step(a)
        for i, e in enumerate(envs):
            if not live[i]:
                continue
            _, ri, tei, tri, info = e.step(int(a[i]))
            np.testing.assert_allclose(S[i], info["state"], rtol=0, atol=1e-9)
            assert (r[i], te[i], tr[i]) == (ri, tei, tri)
            live[i] = not (tei or tri)
        if not live.any():
            break
    assert not live.any() and batch.done.all() and batch.success.all()


def test_finished_pendulums_hold_still():
    batch = BatchedAcrobot(2, noise=0.0, max_steps=3)
    up = [np.pi, 0.0, 0.0, 0.0]
    batch.reset(states=[up, [0.0, 0.0, 0.0, 0.0]])
    S, r, te, tr = batch.step(np.array([1, 1]))
    assert te.tolist() == [True, False] and r.tolist() == [1.0, 0.0]
    frozen = S[0].copy()
    for _ in range(2):
        S, r, te, tr = batch.step(np.array([2, 2]))
    np.testing.assert_array_equal(S[0], frozen)
    assert tr.tolist() == [False, True] and batch.t.tolist() == [1, 3]
    assert batch.success.tolist() == [True, False]


def test_success_reward_and_termination_at_the_tip_test():
    env = AcrobotEnv(noise=0.0)
    # link 1 pointing up, link 2 folded down: the tip is at the pivot's height + 1 - 1 = 0
    obs, info = env.reset(options={"state": [np.pi, np.pi, 0.0, 0.0]})
    assert info["tip_height"] == pytest.approx(0.0, abs=1e-12)
    # near the inverted equilibrium the tip stays above 1 m after one step
    env.reset(options={"state": [np.pi, 0.0, 0.0, 0.0]})
    _, r, te, tr, info = env.step(1)
    assert te and r == 1.0 and not tr and info["tip_height"] > 1.0
    # hanging down: no reward, not terminated
    env.reset(seed=0)
    _, r, te, tr, info = env.step(1)
    assert (r, te, tr) == (0.0, False, False) and info["tip_height"] < -1.9
    # along random episodes, reward == terminated == (tip height > 1)
    env = AcrobotEnv(noise=0.3)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        _, r, te, tr, info = env.step(int(rng.integers(3)))
        assert r == float(te) and te == (info["tip_height"] > 1.0)
        assert info["tip_height"] == pytest.approx(float(tip_height(info["state"])))
        if te or tr:
            env.reset()


def test_authors_subgoal_heights_are_recorded():
    assert SUBGOAL_HEIGHTS == (0.7, 0.75, 0.8, 1.0)


def test_truncation_after_max_steps():
    env = AcrobotEnv(noise=0.0, max_steps=5)
    env.reset(seed=0)
    flags = [env.step(1)[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]
    assert AcrobotEnv().max_steps == MAX_STEPS == 1000


def test_observation_helper_matches_env():
    env = AcrobotEnv()
    obs, info = env.reset(seed=4)
    for _ in range(20):
        obs, _, _, _, info = env.step(2)
    np.testing.assert_allclose(observation(info["state"]), obs, atol=1e-6)


def test_registered_env_passes_check_env():
    env = gym.make("hirl/Acrobot-v0")
    assert env.unwrapped.max_steps == 1000 and env.unwrapped.noise == NOISE
    check_env(env.unwrapped)
    img = gym.make("hirl/Acrobot-v0", render_mode="rgb_array")
    img.reset(seed=0)
    frame = img.render()
    assert frame.shape == (250, 250, 3) and frame.dtype == np.uint8


@pytest.mark.parametrize("kwargs, match", [
    ({"noise": -0.1}, "noise must lie in"),
    ({"noise": 1.5}, "noise must lie in"),
    ({"noise": float("nan")}, "noise must be a finite number"),
    ({"max_steps": 0}, "max_steps must be a positive integer"),
    ({"max_steps": -5}, "max_steps must be a positive integer"),
    ({"max_steps": 10.5}, "max_steps must be a positive integer"),
    ({"render_mode": "human"}, "render_mode must be None or 'rgb_array'"),
])
def test_bad_env_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        AcrobotEnv(**kwargs)


def test_bad_batch_arguments():
    with pytest.raises(ValueError, match="noise must lie in"):
        BatchedAcrobot(3, noise=2.0)
    with pytest.raises(ValueError, match="max_steps must be a positive integer"):
        BatchedAcrobot(3, max_steps=0)
    with pytest.raises(ValueError, match="n_envs must be a positive integer"):
        BatchedAcrobot(0)
    b = BatchedAcrobot(3)
    with pytest.raises(RuntimeError, match="call reset"):
        b.step(np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="seed must be an int or 3 ints"):
        b.reset(seed=[1, 2])
    b.reset(seed=0)
    with pytest.raises(ValueError, match="actions must be 3 integers"):
        b.step(np.array([0, 1, 3]))
    with pytest.raises(ValueError, match=r"states must have shape \(B, 4\)"):
        step_batch(np.zeros((2, 3)), 0.0)
    env = AcrobotEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="invalid action"):
        env.step(7)
    with pytest.raises(ValueError, match="options\\['state'\\] must be 4 finite numbers"):
        env.reset(options={"state": [0.0, 1.0]})


def test_demonstrations_swing_up_on_held_out_seeds():
    demos = demonstrations(20, seed=2024, noise=NOISE)
    assert all(d.success for d in demos)
    for d in demos:
        assert d.states.shape == (len(d) + 1, 4) and set(np.unique(d.actions)) <= {0, 2}
        assert tip_height(d.states[-1]) > 1.0 and np.all(tip_height(d.states[:-1]) <= 1.0)
    # the first demonstrations do not depend on how many are asked for
    short = demonstrations(3, seed=2024)
    for a, b in zip(short, demos):
        np.testing.assert_array_equal(a.states, b.states)
    # the stated rate: every one of 2000 noisy episodes swings up, in ~86 steps on average
    success, steps = evaluate(swing_up_action, 2000, seed=99)
    assert success.mean() >= 0.995
    assert 70 < steps[success].mean() < 110


def test_demonstration_replays_in_the_single_env():
    d = demonstrations(2, seed=7)[1]
    env = AcrobotEnv()
    _, info = env.reset(seed=episode_seeds(7, 2)[1])
    states = [info["state"]]
    for a in d.actions:
        _, _, te, _, info = env.step(int(a))
        states.append(info["state"])
    assert te
    np.testing.assert_allclose(np.array(states), d.states, rtol=0, atol=1e-9)


def test_epsilon_exploring_demonstrations():
    demos = demonstrations(10, seed=5, epsilon=0.3)
    assert all(d.success for d in demos)
    assert 1 in np.concatenate([d.actions for d in demos])  # random actions were taken
    with pytest.raises(ValueError, match="epsilon must lie in"):
        demonstrations(2, epsilon=1.5)
    with pytest.raises(ValueError, match="number of demonstrations n must be"):
        demonstrations(0)


# --- the batch-domain simulator ---------------------------------------------------

from gymnasium.utils import seeding  # noqa: E402

from hirl.domains.acrobot.features import acrobot_discretizer  # noqa: E402
from hirl.domains.acrobot.env import AcrobotSimulator  # noqa: E402
from hirl.domains.acrobot.features import features, known_regions  # noqa: E402


@pytest.mark.parametrize("noise", [0.0, 0.2, 1.0])
def test_simulator_reproduces_the_env_step_for_step(noise):
    """A batch of one with the env's own generator draws what the env draws."""
    sim = AcrobotSimulator(noise=noise)
    for seed in (0, 5):
        env = AcrobotEnv(noise=noise)
        _, info = env.reset(seed=seed)
        rng = seeding.np_random(seed)[0]
        s = sim.reset_batch(1, rng)
        np.testing.assert_array_equal(s[0], info["state"])
        acts = np.random.default_rng(seed).integers(0, 3, 600)
        for t, a in enumerate(acts):
            _, r, te, tr, info = env.step(int(a))
            s, ok, bad = sim.step_batch(s, np.array([a]), rng)
            np.testing.assert_allclose(s[0], info["state"], rtol=0, atol=1e-9)
            assert bool(ok[0]) == te and not bad[0]
            if te:
                break


def test_simulator_success_is_the_tip_test_and_protocol_shapes():
    sim = AcrobotSimulator(noise=0.0)
    up = np.array([[np.pi, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    nxt, ok, bad = sim.step_batch(up, np.array([1, 1]), np.random.default_rng(0))
    assert ok.tolist() == [True, False] and bad.tolist() == [False, False]
    np.testing.assert_array_equal(ok, tip_height(nxt) > 1.0)
    S = sim.reset_batch(1000, np.random.default_rng(1))
    assert S.shape == (1000, 4) and np.all(np.abs(S) <= 0.1)
    np.testing.assert_array_equal(sim.coordinates(S), S)
    X = np.array([[3 * np.pi / 2, -3 * np.pi / 2, 20.0, -40.0]])
    Y = sim.from_coordinates(X)
    np.testing.assert_allclose(Y[0], [-np.pi / 2, np.pi / 2, 4 * np.pi, -9 * np.pi])
    assert sim.max_steps == MAX_STEPS and sim.n_actions == 3


def test_simulator_bad_inputs():
    sim = AcrobotSimulator()
    with pytest.raises(ValueError, match="noise must lie in"):
        AcrobotSimulator(noise=3.0)
    with pytest.raises(ValueError, match=r"states must have shape \(n, 4\)"):
        sim.step_batch(np.zeros((2, 3)), np.array([0, 1]), np.random.default_rng(0))
    with pytest.raises(ValueError, match="actions must lie in"):
        sim.step_batch(np.zeros((2, 4)), np.array([0, 3]), np.random.default_rng(0))
    with pytest.raises(ValueError, match="actions must be an integer array"):
        sim.step_batch(np.zeros((2, 4)), np.array([0.5, 1.0]), np.random.default_rng(0))
    with pytest.raises(ValueError, match="n must be a positive integer"):
        sim.reset_batch(0, 0)


def test_discretizer_puts_bin_edges_at_zero_and_covers_the_bounds():
    disc = acrobot_discretizer((6, 6, 4, 4))
    eps = 1e-9
    # the sign of each velocity is constant within a cell
    a = disc.multi_index(np.array([[0, 0, eps, eps], [0, 0, -eps, -eps]]))
    assert a[0, 2] != a[1, 2] and a[0, 3] != a[1, 3]
    # angles wrap, velocities beyond the box go to the edge bins
    np.testing.assert_array_equal(disc.transform(np.array([[np.pi - eps, 0, 0, 0]])),
                                  disc.transform(np.array([[-np.pi - eps, 0, 0, 0]])))
    lo, hi = disc.cell_bounds()
    assert lo[:, 2].min() == pytest.approx(-4 * np.pi) and hi[:, 3].max() == pytest.approx(9 * np.pi)


def test_features_and_known_regions():
    S = np.array([[np.pi, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 2.0], [np.pi / 2, 0.0, 0, 0]])
    np.testing.assert_allclose(features(S)[1], [1, 0, 1, 0, 1, 2], atol=1e-7)
    R = known_regions(S)
    assert R.shape == (3, 3)
    # tip heights 2, -2, 0 against 0.7, 0.75, 0.8
    assert R[:, 0].all() and not R[:, 1].any() and not R[:, 2].any()


# --- the compiled domain of the in-simulator learners ---------------------------------

from hirl.domains.acrobot.env import acrobot_domain  # noqa: E402
from hirl.domains.acrobot.env import domain_coordinates, domain_params, domain_step, noise_streams  # noqa: E402
from hirl.streams import next_uniform  # noqa: E402


def _kernel_trajectory(s0, actions, draws, noise):
    """States and statuses of domain_step along ``actions`` with noise draws ``draws`` in [0, 1)."""
    p = domain_params(noise)
    s, out = np.array(s0, dtype=np.float64), np.empty(4)
    S, status = [s.copy()], []
    for a, u in zip(actions, draws):
        st = domain_step(s, int(a), float(u), p, out)
        s = out.copy()
        S.append(s)
        status.append(st)
        if st:
            break
    return np.array(S), status


@pytest.mark.parametrize("noise", [0.0, 0.2, 1.0])
def test_compiled_step_is_the_batched_env_bit_for_bit(noise):
    """Same seeds and actions: domain_step fed the env generator's doubles is BatchedAcrobot exactly."""
    for seed in (0, 3, 8):
        batch = BatchedAcrobot(1, noise=noise, max_steps=600)
        S0 = batch.reset(seed=[seed])
        twin = seeding.np_random(seed)[0]  # the generator of AcrobotEnv.reset(seed=seed)
        start = twin.uniform(-0.1, 0.1, size=4).astype(np.float32).astype(np.float64)
        np.testing.assert_array_equal(S0[0], start)
        acts = np.random.default_rng(seed + 100).integers(0, 3, 600)
        # noise draws: one double per step (uniform(-noise, noise) scales exactly this double)
        draws = twin.random(600) if noise > 0 else np.zeros(600)
        traj, status = _kernel_trajectory(start, acts, draws, noise)
        ref = [S0[0].copy()]
        for a in acts[: len(traj) - 1]:
            S, r, te, _ = batch.step(np.array([a]))
            ref.append(S[0].copy())
            assert bool(te[0]) == bool(status[len(ref) - 2] == 1)
        np.testing.assert_array_equal(traj, np.array(ref))


@pytest.mark.parametrize("noise", [0.0, 0.2])
def test_compiled_step_follows_the_gymnasium_env(noise):
    """Against AcrobotEnv itself (numpy's RK4): the same trajectory to rounding (1e-9 over 600 steps)."""
    env = AcrobotEnv(noise=noise)
    _, info = env.reset(seed=4)
    twin = seeding.np_random(4)[0]
    twin.uniform(-0.1, 0.1, size=4)
    acts = np.random.default_rng(9).integers(0, 3, 600)
    draws = twin.random(600) if noise > 0 else np.zeros(600)
    traj, status = _kernel_trajectory(info["state"], acts, draws, noise)
    for t, a in enumerate(acts[: len(traj) - 1]):
        _, r, te, _, info = env.step(int(a))
        np.testing.assert_allclose(traj[t + 1], info["state"], rtol=0, atol=1e-9)
        assert te == (status[t] == 1) and r == float(status[t] == 1)


def test_simulator_steps_through_the_kernel_with_generators_and_streams():
    sim = AcrobotSimulator(noise=0.5)
    S = np.random.default_rng(0).uniform(-3, 3, size=(50, 4))
    A = np.random.default_rng(1).integers(0, 3, 50)
    # generator path = the old arithmetic TORQUES[a] + rng.uniform(-noise, noise), bit for bit
    nxt, ok, bad = sim.step_batch(S, A, np.random.default_rng(7))
    torque = TORQUES[A] + np.random.default_rng(7).uniform(-0.5, 0.5, size=50)
    np.testing.assert_array_equal(nxt, step_batch(S, torque))
    np.testing.assert_array_equal(ok, tip_height(nxt) > 1.0)
    assert not bad.any()
    # stream path: one splitmix64 double per pendulum and step, advanced in place
    streams = noise_streams(np.arange(50))
    copy = streams.copy()
    nxt2, _, _ = sim.step_batch(S, A, streams)
    u = np.array([next_uniform(copy, i) for i in range(50)])
    np.testing.assert_array_equal(streams, copy)
    np.testing.assert_array_equal(nxt2, step_batch(S, TORQUES[A] + (-0.5 + 1.0 * u)))
    with pytest.raises(ValueError, match="uint64 array of 50 noise streams"):
        sim.step_batch(S, A, streams[:3])
    with pytest.raises(ValueError, match="noise stream seeds must be integers"):
        noise_streams([0.5])


def test_compiled_domain_protocol():
    sim = AcrobotSimulator(noise=0.3, max_steps=700)
    dom = acrobot_domain(sim)
    assert (dom.n_actions, dom.max_steps, dom.coord_dim) == (3, 700, 4)
    np.testing.assert_array_equal(dom.params, [0.3, 1.0])
    x = np.empty(4)
    s = np.array([0.1, -0.2, 0.3, -0.4])
    domain_coordinates(s, dom.params, x)
    np.testing.assert_array_equal(x, sim.coordinates(s[None])[0])
    # the bar test: straight up succeeds, hanging down does not (no failure outcome)
    out = np.empty(4)
    assert domain_step(np.array([np.pi, 0, 0, 0.0]), 1, 0.5, dom.params, out) == 1
    assert domain_step(np.zeros(4), 1, 0.5, dom.params, out) == 0
    with pytest.raises(TypeError, match="needs an AcrobotSimulator"):
        acrobot_domain(object())
    with pytest.raises(ValueError, match="noise must lie in"):
        domain_params(2.0)


# --- the in-simulator methods (hirl.continuous) --------------------------------------

from hirl import continuous as HC  # noqa: E402


def test_on_step_grid_is_the_last_check_within_each_budget():
    rng = np.random.default_rng(0)
    curves = rng.random((3, 6))
    steps = np.cumsum(rng.integers(1, 50, size=(3, 6)), axis=1)
    grid = np.arange(5, 250, 7)
    out = HC.on_step_grid(curves, steps, grid)
    for i in range(3):
        for k, b in enumerate(grid):
            within = [j for j in range(6) if steps[i, j] <= b]  # brute force
            if within:
                assert out[i, k] == curves[i, max(within)]
            else:
                assert np.isnan(out[i, k])
    with pytest.raises(ValueError, match="increasing"):
        HC.on_step_grid(curves, steps, [5, 5])
    with pytest.raises(ValueError, match="cumulative"):
        HC.on_step_grid(curves, steps[:, ::-1], grid)


def _small_model(bins=(4, 4, 2, 2)):
    from hirl.discretize import estimate_model
    from hirl.continuous import acrobot_setup

    setup = acrobot_setup(bins=bins, samples_per_cell=4)
    return setup, estimate_model(setup.domain, setup.discretizer, samples_per_cell=4, seed=0)


def test_tip_distance_reward_is_its_definition():
    setup, model = _small_model()
    from hirl.domains.acrobot.env import goal_distance

    prob = HC.distance_problem(model, setup, goal_distance)
    C = model.n_cells
    h = -np.cos(setup.centre_states()[:, 0]) - np.cos(setup.centre_states()[:, 0] + setup.centre_states()[:, 1])
    expect = -np.maximum(1.0 - h, 0.0) ** 2
    for a in range(3):
        np.testing.assert_allclose(prob.reward[:C, a], expect, rtol=0, atol=1e-12)
    assert np.all(prob.reward[C:] == 0)  # the outcomes end the episode and pay nothing
    assert prob.reward.max() <= 0 and prob.reward.min() >= -9.0  # the tip is within 2 m of the pivot


def test_learner_tables_value_the_outcomes_as_the_planner():
    from hirl.mdp import value_iteration

    setup, model = _small_model()
    from hirl.domains.acrobot.env import goal_distance

    prob = HC.distance_problem(model, setup, goal_distance)
    R, r_s, r_f, q0, V = HC.learner_tables(prob, model, 0.95)
    np.testing.assert_array_equal(R, prob.reward[: model.n_cells, 0][None, :])
    assert r_s == 0.0 and r_f == 0.0  # terminal outcomes have value 0
    assert q0 == 0.0  # a reward <= 0 has the largest return 0
    V2 = value_iteration(prob.mdp.with_horizon(None, 0.95), prob.reward)[0]
    np.testing.assert_array_equal(V, V2)
    # a shifted reward moves the optimistic start to the largest optimal value
    shifted = HC.ContinuousProblem("x", prob.mdp, prob.reward + 10.0, prob.observation)
    shifted.reward[model.n_cells:] = 0.0
    _, _, _, q1, V1 = HC.learner_tables(shifted, model, 0.95)
    assert q1 == pytest.approx(V1.max()) and q1 > 0
    # state rewards only
    bad = HC.ContinuousProblem("x", prob.mdp, np.arange(prob.reward.size, dtype=float).reshape(prob.reward.shape),
                               prob.observation)
    with pytest.raises(ValueError, match="state rewards"):
        HC.learner_tables(bad, model, 0.95)


def test_simulated_learner_settings_are_checked():
    from hirl.linear_q import TileFeatures

    f = TileFeatures(acrobot_discretizer((4, 4, 2, 2)), 2)
    with pytest.raises(ValueError, match="episodes must be a positive integer"):
        HC.SimulatedLearner(f, episodes=0, eval_every=1, eval_episodes=1)
    setup, _ = _small_model()
    with pytest.raises(ValueError, match="unknown"):
        run_experiment(SimulatorTask(setup, distance=tip_height), ["PPO"],
                       settings=ExperimentSettings(learner=HC.SimulatedLearner(f, 2, 1, 1)))
    with pytest.raises(TypeError, match="SimulatedLearner"):
        run_experiment(SimulatorTask(setup, distance=tip_height), ["RL"], settings=ExperimentSettings(learner=object()))
    with pytest.raises(ValueError, match="needs settings.learner"):
        run_experiment(SimulatorTask(setup, distance=tip_height), ["RL"])
    with pytest.raises(ValueError, match="give the task a distance"):
        run_experiment(SimulatorTask(setup), ["RL"], settings=ExperimentSettings(learner=HC.SimulatedLearner(f, 2, 1, 1)))


def test_the_kernel_parameter_layout_is_public():
    from hirl.domains.acrobot.env import P_NOISE, P_TARGET, TARGET_HEIGHT

    p = domain_params(0.3)
    assert sorted((P_NOISE, P_TARGET)) == list(range(len(p)))
    assert (p[P_NOISE], p[P_TARGET]) == (0.3, TARGET_HEIGHT)
