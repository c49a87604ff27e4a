"""Tests of the parallel-parking environment, its batched simulation and demonstrator."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import TimeLimit

import hirl.envs  # noqa: F401  (registers the ids)
from hirl.domains.parking.env import (
    CAR_LENGTH,
    CAR_WIDTH,
    DT,
    MAX_STEER,
    OBSTACLE_LENGTH,
    REAR_OVERHANG,
    ROOM_YMIN,
    WHEELBASE,
    ParkingConfig,
    ParkingEnv,
    ParkingSimulator,
    ParkingVectorEnv,
    car_corners,
    draw_scene,
    noise_streams,
    rectangles_intersect,
    step_batch,
)
from hirl.domains.parking.expert import demonstrate
from hirl.streams import episode_seeds

OFF = CAR_LENGTH / 2 - REAR_OVERHANG  # rear axle -> body centre


def state(x, y, theta, v, gap=0.6):
    s = ParkingConfig(gap=gap).nominal_state()
    s[:4] = x, y, theta, v
    return s


def step1(s, action, noise=0.0):
    out, parked, crashed = step_batch(np.atleast_2d(s), [action], np.random.default_rng(0), noise=noise)
    return out[0], bool(parked[0]), bool(crashed[0])


# --- kinematics --------------------------------------------------------------

def test_straight_step_by_hand():
    s1, parked, crashed = step1(state(-1.0, 0.0, 0.0, 0.09), 4)  # coast, wheels straight
    assert not parked and not crashed
    np.testing.assert_allclose(s1[:4], [-1.0 + 0.09 * 0.3, 0.0, 0.0, 0.09], atol=1e-15)


def test_turning_step_by_hand():
    x, y, th, v = -0.5, 0.2, 0.3, 0.12
    s1, _, _ = step1(state(x, y, th, v), 5)  # coast, steer left (+30 deg)
    np.testing.assert_allclose(s1[0], x + v * np.cos(th) * 0.3, atol=1e-15)
    np.testing.assert_allclose(s1[1], y + v * np.sin(th) * 0.3, atol=1e-15)
    np.testing.assert_allclose(s1[2], th + v / 0.3 * np.tan(np.pi / 6) * 0.3, atol=1e-15)
    assert s1[3] == pytest.approx(v)
    # accelerate + steer right: position and heading use the speed *before* the step
    s2, _, _ = step1(state(x, y, th, v), 6)
    np.testing.assert_allclose(s2[2], th - v / 0.3 * np.tan(np.pi / 6) * 0.3, atol=1e-15)
    assert s2[3] == pytest.approx(v + 0.03)
    # reversing with the wheels to the right turns the heading up (classic back-in)
    s3, _, _ = step1(state(x, y, th, -v), 3)
    assert s3[2] > th
    assert (WHEELBASE, DT, MAX_STEER) == (0.3, 0.3, np.pi / 6)


def test_speed_grid_limits_and_heading_wrap():
    s, _, _ = step1(state(-1.0, 0.3, 0.0, 0.3), 7)  # accelerate at top speed
    assert s[3] == pytest.approx(0.3)
    s, _, _ = step1(state(-1.0, 0.3, 0.0, -0.3), 1)
    assert s[3] == pytest.approx(-0.3)
    # the speed stays exactly on its 0.03 m/s grid: up 5 levels and down 5 is exactly 0
    s = state(-1.0, 0.3, 0.0, 0.0)
    for a in [7] * 5 + [1] * 5:
        s, _, _ = step1(s, a)
    assert s[3] == 0.0
    s, _, _ = step1(state(0.0, 0.3, np.pi - 0.01, 0.3), 5)
    assert -np.pi <= s[2] < -np.pi + 0.2  # wrapped to [-pi, pi)


def test_env_step_matches_hand_computation():
    env = ParkingEnv(noise=0.0)
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [-1.0, -0.45, 0.0, 0.0])
    obs, r, term, trunc, info = env.step(8)  # accelerate, steer left: at rest nothing turns
    np.testing.assert_allclose(obs, [-1.0, -0.45, 0.0, 0.03])
    obs, *_ = env.step(8)
    np.testing.assert_allclose(obs, [-1.0 + 0.03 * 0.3, -0.45, 0.03 / 0.3 * np.tan(np.pi / 6) * 0.3, 0.06])


# --- noise -------------------------------------------------------------------

def test_steering_noise_frequency_and_size():
    """Infer the steering angle from the heading change of cars at top speed."""
    n = 40_000
    S = np.tile(state(-1.0, 0.3, 0.0, 0.3), (n, 1))
    for action, nominal in [(4, 0.0), (5, MAX_STEER)]:
        nxt, _, _ = step_batch(S, np.full(n, action), np.random.default_rng(1), noise=0.1)
        phi = np.arctan(nxt[:, 2] * WHEELBASE / (0.3 * DT))
        dphi = phi - nominal
        perturbed = np.abs(dphi) > 1e-9
        np.testing.assert_allclose(np.abs(dphi[perturbed]), np.deg2rad(5.0), atol=1e-9)
        freq = perturbed.mean()
        assert abs(freq - 0.1) < 4.5 * np.sqrt(0.1 * 0.9 / n)
        up = (dphi[perturbed] > 0).mean()
        assert abs(up - 0.5) < 4.5 * np.sqrt(0.25 / perturbed.sum())
    # no noise, no perturbation
    nxt, _, _ = step_batch(S, np.full(n, 4), np.random.default_rng(1), noise=0.0)
    assert np.all(nxt[:, 2] == 0.0)


def test_env_reports_its_perturbation():
    env = ParkingEnv(noise=0.5)
    env.reset(seed=3)
    seen = [env.step(4)[4]["steering_perturbation"] for _ in range(400)]
    vals = np.unique(np.round(np.rad2deg(seen), 9))
    assert set(vals) <= {-5.0, 0.0, 5.0}
    assert abs(np.mean(np.abs(seen) > 0) - 0.5) < 0.1


# --- collisions --------------------------------------------------------------

def test_rectangles_touching_overlapping_separated():
    a = (0.0, 0.0, 0.0, 1.0, 0.5)
    assert rectangles_intersect(a, (1.0, 0.0, 0.0, 1.0, 0.5))  # edges touch at x = 0.5
    assert rectangles_intersect(a, (1.0 - 1e-9, 0.0, 0.0, 1.0, 0.5))
    assert not rectangles_intersect(a, (1.0 + 1e-9, 0.0, 0.0, 1.0, 0.5))
    assert rectangles_intersect(a, (1.0, 0.5, 0.0, 1.0, 0.5))  # corners touch
    assert not rectangles_intersect(a, (1.0, 0.5 + 1e-9, 0.0, 1.0, 0.5))
    # a 45-degree square whose bounding box overlaps the unit square but which is
    # separated along the diagonal: only an exact test gets this right
    c_touch = (np.sqrt(0.5) + 0.5) / np.sqrt(2)
    b = lambda c: (c, c, np.pi / 4, 1.0, 1.0)  # noqa: E731
    unit = (0.0, 0.0, 0.0, 1.0, 1.0)
    assert not rectangles_intersect(unit, b(c_touch + 1e-9))
    assert rectangles_intersect(unit, b(c_touch - 1e-9))


def _polygons_intersect(P, Q):
    """Independent check: convex polygons meet iff an edge pair crosses or one holds a vertex of the other."""
    def xprod(u, w):
        return u[0] * w[1] - u[1] * w[0]

    def inside(p, poly):
        d = [xprod(poly[(i + 1) % 4] - poly[i], p - poly[i]) for i in range(4)]
        return all(x >= 0 for x in d) or all(x <= 0 for x in d)

    def cross(p1, p2, q1, q2):
        d1, d2 = xprod(p2 - p1, q1 - p1), xprod(p2 - p1, q2 - p1)
        d3, d4 = xprod(q2 - q1, p1 - q1), xprod(q2 - q1, p2 - q1)
        return d1 * d2 <= 0 and d3 * d4 <= 0

    return (any(inside(p, Q) for p in P) or any(inside(q, P) for q in Q)
            or any(cross(P[i], P[(i + 1) % 4], Q[j], Q[(j + 1) % 4]) for i in range(4) for j in range(4)))


def test_separating_axis_against_polygon_geometry():
    from hirl.domains.parking.env import _box_corners

    rng = np.random.default_rng(0)
    agree = 0
    for _ in range(600):
        a = (*rng.uniform(-0.3, 0.3, 2), rng.uniform(-np.pi, np.pi), *rng.uniform(0.1, 0.5, 2))
        b = (*rng.uniform(-0.3, 0.3, 2), rng.uniform(-np.pi, np.pi), *rng.uniform(0.1, 0.5, 2))
        P, Q = _box_corners(*a), _box_corners(*b)
        agree += rectangles_intersect(a, b) == _polygons_intersect(P, Q)
    assert agree == 600


def test_car_touching_a_parked_car_or_the_kerb_crashes():
    sim = ParkingSimulator(gap=0.6)
    front = ParkingConfig(gap=0.6).nominal_obstacles()[1]
    y = front[1]
    x_touch = front[0] - OBSTACLE_LENGTH / 2 - (CAR_LENGTH - REAR_OVERHANG)  # front bumper on its rear bumper
    S = np.array([state(x_touch - 1e-9, y, 0.0, 0.0), state(x_touch + 1e-9, y, 0.0, 0.0),
                  state(-1.0, ROOM_YMIN + CAR_WIDTH / 2 + 1e-9, 0.0, 0.0),
                  state(-1.0, ROOM_YMIN + CAR_WIDTH / 2 - 1e-9, 0.0, 0.0),
                  state(-1.0, -0.45, 0.0, 0.0)])
    np.testing.assert_array_equal(sim.valid(S), [True, False, True, False, True])
    # the exact touching pose, computed the way the simulator does, collides
    c = car_corners(state(x_touch, y, 0.0, 0.0))
    assert c[:, 0].max() == pytest.approx(front[0] - OBSTACLE_LENGTH / 2, abs=1e-15)


def test_driving_into_the_front_car_ends_the_episode():
    env = ParkingEnv(noise=0.0)
    env.reset(seed=0)
    y = env.state[8]
    env.unwrapped._state[0, :4] = [0.2, y, 0.0, 0.09]  # rear axle in the gap, heading to the front car
    for _ in range(40):
        obs, r, term, trunc, info = env.step(4)
        if term:
            break
    assert term and info["crashed"] and not info["parked"] and r == 0.0


# --- success -----------------------------------------------------------------

def test_braking_to_a_stop_in_the_slot_parks():
    cfg = ParkingConfig(gap=0.6)
    yc = cfg.nominal_obstacles()[0, 1]
    x_mid = 0.25 - OFF  # rear axle of a car centred in the gap
    s, parked, crashed = step1(state(x_mid, yc, 0.0, 0.03), 1)  # brake, straight
    assert parked and not crashed and s[3] == 0.0
    # already at rest: nothing moves, nothing arrives
    assert not step1(state(x_mid, yc, 0.0, 0.0), 4)[1]
    # still moving after the step
    assert not step1(state(x_mid, yc, 0.0, 0.06), 1)[1]
    # heading within / beyond 15 degrees (braking step: heading unchanged straight)
    assert step1(state(x_mid, yc + 0.02, np.deg2rad(14.5), 0.03), 1)[1]
    assert not step1(state(x_mid, yc + 0.02, np.deg2rad(15.5), 0.03), 1)[1]
    # centre too far from the kerb, or not between the parked cars
    assert not step1(state(x_mid, -0.7, 0.0, 0.03), 1)[1]
    assert not step1(state(x_mid + 0.2, -0.7 - 0.2, 0.0, 0.03), 1)[1]


def test_reward_and_termination_in_env():
    env = ParkingEnv(noise=0.0)
    env.reset(seed=0)
    env.unwrapped._state[0, :4] = [0.25 - OFF, env.state[5], 0.0, 0.03]
    obs, r, term, trunc, info = env.step(1)
    assert r == 1.0 and term and not trunc and info["parked"]


# --- single vs vector --------------------------------------------------------

def _random_actions(n_steps, n_envs, seed):
    rng = np.random.default_rng(seed)
    # biased towards speeding up so that episodes end by crashes as well as by the time limit
    return rng.choice(9, size=(n_steps, n_envs), p=[0.05] * 3 + [0.1] * 3 + [0.1833, 0.1834, 0.1833])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_equals_sync_vector_of_single_envs(mode):
    n, T, cap = 6, 260, 40
    kw = dict(gap=0.6, noise=0.3, init_sigma=0.05, obstacle_sigma=0.02)
    ref = SyncVectorEnv([lambda: TimeLimit(ParkingEnv(**kw), cap) for _ in range(n)], autoreset_mode=mode)
    vec = ParkingVectorEnv(n, max_episode_steps=cap, autoreset_mode=mode, **kw)
    o1, _ = ref.reset(seed=11)
    o2, _ = vec.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    ends = {"term": 0, "trunc": 0}
    for a in _random_actions(T, n, 5):
        r1 = ref.step(a)
        r2 = vec.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        if mode == AutoresetMode.SAME_STEP and r1[2].any() | r1[3].any():
            m = r1[4]["_final_obs"]
            np.testing.assert_array_equal(m, r2[4]["_final_obs"])
            np.testing.assert_array_equal(np.stack(r1[4]["final_obs"][m]), r2[4]["final_obs"][m])
        ends["term"] += r1[2].sum()
        ends["trunc"] += r1[3].sum()
    assert ends["term"] > 5 and ends["trunc"] > 5  # both kinds of episode end were exercised


def test_step_batch_streams_reproduce_single_env():
    """The array function with per-car streams is the environment, car by car."""
    from hirl.domains.parking.env import draw_episode
    from gymnasium.utils import seeding

    cfg = ParkingConfig(noise=0.3)
    seeds = [3, 4, 5]
    starts, keys = zip(*(draw_episode(seeding.np_random(s)[0], cfg) for s in seeds))
    S, streams = np.array(starts), np.array(keys, dtype=np.uint64)
    envs = [ParkingEnv(noise=0.3) for _ in seeds]
    for e, s in zip(envs, seeds):
        e.reset(seed=s)
    acts = np.random.default_rng(0).integers(0, 9, size=(50, 3))
    for a in acts:
        S, _, _ = step_batch(S, a, streams, params=cfg.params())
        for i, e in enumerate(envs):
            e.step(int(a[i]))
            np.testing.assert_array_equal(S[i], e.state)


def test_noise_streams_are_per_car():
    a = noise_streams([1, 2, 3])
    b = noise_streams([2])
    assert a.dtype == np.uint64 and a[1] == b[0]
    with pytest.raises(ValueError, match="integers"):
        noise_streams([1.5])


# --- gymnasium API -----------------------------------------------------------

@pytest.mark.parametrize("env_id, dim", [("hirl/Parking-v0", 4), ("hirl/ParkingPO-v0", 3)])
def test_check_env_and_registration(env_id, dim):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == 200
    assert env.observation_space.shape == (dim,)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (dim,) and env.observation_space.contains(obs)
    vec = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, ParkingVectorEnv)
    assert vec.reset(seed=0)[0].shape == (4, dim)


def test_truncation_after_200_steps():
    env = gym.make("hirl/Parking-v0", noise=0.0)
    env.reset(seed=0)
    for t in range(200):
        obs, r, term, trunc, _ = env.step(4)  # never moves
    assert trunc and not term


def test_render_and_scene_drawing():
    env = ParkingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert (img != 255).any()
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    draw_scene(ax, start=True)
    assert len(ax.patches) >= 5  # room, kerb, slot, two parked cars, start car


# --- demonstrator ------------------------------------------------------------

def test_demonstrator_parks_on_held_out_seeds():
    demos = demonstrate(300, seed=2024)
    rate = np.mean([d.success for d in demos])
    assert rate >= 0.97  # measured 0.997 over 1000 seeds; under the paper's noise 0.1
    d = demos[0]
    assert d.states.shape == (len(d) + 1, 10) and d.actions.dtype.kind == "i"
    # the car backs in: it drives forward, then reverses
    v = d.states[:, 3]
    assert v.max() > 0.1 and v.min() < -0.05 and np.argmax(v) < np.argmin(v)


def test_demonstrations_replay_in_the_environment():
    demos = demonstrate(3, seed=5, noise=0.2, init_sigma=0.03)
    for d in demos:
        env = ParkingEnv(noise=0.2, init_sigma=0.03)
        env.reset(seed=d.seed)
        np.testing.assert_array_equal(env.state, d.states[0])
        for t, a in enumerate(d.actions):
            _, r, term, _, info = env.step(int(a))
            np.testing.assert_array_equal(env.state, d.states[t + 1])
        assert term and (r == 1.0) == d.success and d.crashed == (r == 0.0)
    # a longer request extends a shorter one
    more = demonstrate(6, seed=5, noise=0.2, init_sigma=0.03)
    assert [m.seed for m in more[:3]] == [d.seed for d in demos]
    assert len(set(episode_seeds(5, 50))) == 50


# --- arguments ---------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(gap=-0.1), "gap must be a positive"),
    (dict(gap=0.0), "gap must be a positive"),
    (dict(gap=5.0), "does not fit"),
    (dict(noise=1.5), r"noise must be a probability in \[0, 1\]"),
    (dict(noise=-0.1), r"noise must be a probability in \[0, 1\]"),
    (dict(init_sigma=-0.01), "init_sigma must be a non-negative"),
    (dict(obstacle_sigma=-1.0), "obstacle_sigma must be a non-negative"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ParkingEnv(**kwargs)
    with pytest.raises(ValueError, match=match):
        ParkingSimulator(**kwargs)


def test_bad_inputs():
    env = ParkingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="invalid action"):
        env.step(9)
    with pytest.raises(ValueError, match="shape"):
        step_batch(np.zeros((3, 4)), [0, 0, 0], np.random.default_rng(0))
    with pytest.raises(ValueError, match="actions must lie"):
        step_batch(np.zeros((2, 10)), [0, 9], np.random.default_rng(0))
    with pytest.raises(ValueError, match="noise streams"):
        step_batch(np.zeros((2, 10)), [0, 1], np.zeros(3, dtype=np.uint64))
    with pytest.raises(ValueError, match="render_mode"):
        ParkingEnv(render_mode="human")
    with pytest.raises(ValueError, match="num_envs"):
        ParkingVectorEnv(0)


def test_condition_runner_names_bad_arguments():
    from hirl.experiment import ParkingConditions
    from hirl.parking import run_parking_condition

    with pytest.raises(ValueError, match="unknown methods"):
        run_parking_condition(methods=("RL", "GAIL"))
    with pytest.raises(ValueError, match="observations"):
        run_parking_condition(observations=("FO", "XY"))
    with pytest.raises(ValueError, match="svm_kernels"):
        run_parking_condition(svm_kernels=("poly",))
    with pytest.raises(ValueError, match="seeds"):
        run_parking_condition(seeds=[])
    with pytest.raises(ValueError, match="gap"):
        run_parking_condition(gap=-0.1)
    with pytest.raises(ValueError, match="noise"):
        run_parking_condition(noise=1.5)
    with pytest.raises(ValueError, match="list of dicts"):
        ParkingConditions([])
    with pytest.raises(ValueError, match="trace_decay"):
        run_parking_condition(learner="tiles", trace_decay=1.5)
    with pytest.raises(ValueError, match="q_init"):
        run_parking_condition(learner="tiles", q_init=float("nan"))
    with pytest.raises(ValueError, match="linear learners"):
        run_parking_condition(learner="tabular", trace_decay=0.9)
    with pytest.raises(ValueError, match="ends must be one of"):
        run_parking_condition(ends="pinned")
    with pytest.raises(ValueError, match="linear learners"):
        run_parking_condition(learner="tabular", keep_best=20)
    with pytest.raises(ValueError, match="keep_best .*positive integer"):
        run_parking_condition(learner="tiles", keep_best=0)
    with pytest.raises(TypeError, match="keep_best .*integer"):
        run_parking_condition(learner="tiles", keep_best=2.5)


def test_condition_runner_hands_its_ends_to_the_learned_rewards_and_their_learners(monkeypatch):
    """``ends`` reaches the IRL fit, and the learner is paid the outcomes as the fitted
    problem values them (the fit itself is replaced by a recorder: the fits with these
    ends are tested in test_continuous.py, and a parking fit takes minutes)."""
    from hirl import continuous as HC
    from hirl.domains.parking.features import parking_discretizer
    from hirl.parking import run_parking_condition

    grid = dict(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
    C = parking_discretizer(**grid).n_cells
    seen = {}

    def recorder(model, states, actions, discount, horizon, *, ends="zero", base_features=None, tol=None):
        seen["ends"], seen["discount"], seen["horizon"], seen["tol"] = ends, discount, horizon, tol
        r = np.arange(model.mdp.n_states, dtype=np.float64)
        return HC.ContinuousProblem("IRL", model.mdp, None, None,
                                    info={"step_reward": r, "success_reward": 7.5, "failure_reward": -3.25})

    monkeypatch.setattr(HC, "irl_problem", recorder)
    c = run_parking_condition(methods=("IRL",), observations=(), svm_kernels=(), grid=grid, irl_horizon=80,
                              discount=0.9, ends="worst_failure", samples_per_cell=1, fit_tol=2e-4)
    assert seen == {"ends": "worst_failure", "discount": 0.9, "horizon": 80, "tol": 2e-4}
    r, succ, adv, fail = c.rewards["IRL"]
    np.testing.assert_array_equal(r, np.arange(C))
    assert (succ, adv, fail) == (7.5, None, -3.25)


def test_condition_runner_is_the_learner_it_wraps():
    """The success reward alone through run_parking_condition equals the learners called directly."""
    from hirl.domains.parking.env import ParkingSimulator
    from hirl.linear_q import TileFeatures, linear_q_learning
    from hirl.domains.parking.env import parking_domain
    from hirl.domains.parking.features import parking_discretizer
    from hirl.parking import run_parking_condition
    from hirl.simulated_rl import simulated_q_learning

    grid = dict(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
    c = run_parking_condition(methods=("Success",), observations=("FO",), svm_kernels=(), seeds=[3, 4], episodes=20,
                              eval_every=10, eval_episodes=5, grid=grid)
    dom, disc = parking_domain(ParkingSimulator()), parking_discretizer(**grid)
    d = simulated_q_learning(dom, disc, seeds=[3, 4], episodes=20, eval_every=10, eval_episodes=5, eval_seed=2016)
    r = c.runs["FO", "Success"]
    assert np.array_equal(r.Q, d.Q) and np.array_equal(r.curve, d.curve) and np.array_equal(r.steps, d.steps)
    assert list(c.checks) == [10, 20] and c.svm == {}
    t = run_parking_condition(methods=("Success",), observations=("PO",), svm_kernels=(), seeds=[3], steps=300,
                              episodes=50, eval_every_steps=100, eval_episodes=5, grid=grid, learner="tiles")
    e = linear_q_learning(dom, TileFeatures(disc, 8, dims=[0, 1, 2]), seeds=[3], steps=300, episodes=50,
                          eval_every_steps=100, eval_episodes=5, eval_seed=2016, discretizer=disc)
    assert np.array_equal(t.runs["PO", "Success"].weights, e.weights)
    assert np.array_equal(t.runs["PO", "Success"].check_steps, e.check_steps)
    # the declared learner's options reach the learner (and change what it learns)
    kw = dict(seeds=[3], steps=300, episodes=50, eval_every_steps=100, eval_episodes=5)
    lam = run_parking_condition(methods=("Success",), observations=("FO",), svm_kernels=(), grid=grid,
                                learner="tiles", trace_decay=0.9, q_init=0.5, **kw)
    e = linear_q_learning(dom, TileFeatures(disc, 8), eval_seed=2016, discretizer=disc, trace_decay=0.9,
                          q_init=0.5, **kw)
    one = linear_q_learning(dom, TileFeatures(disc, 8), eval_seed=2016, discretizer=disc, **kw)
    assert np.array_equal(lam.runs["FO", "Success"].weights, e.weights)
    assert not np.array_equal(e.weights, one.weights)


def test_distance_reward_is_the_squared_distance_to_the_slot_centre():
    from hirl.domains.parking.env import ROOM_YMIN, SLOT_DEPTH, SLOT_X, ParkingSimulator
    from hirl.domains.parking.features import goal_centre, parking_discretizer
    from hirl.parking import distance_reward

    sim = ParkingSimulator()
    disc = parking_discretizer(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
    g = goal_centre(sim)
    np.testing.assert_allclose(g, [SLOT_X, ROOM_YMIN + SLOT_DEPTH / 2])  # the gap's middle, the slot's middle
    r, fail = distance_reward(sim, disc, 0.9)
    cells = np.array([0, 7, disc.n_cells - 1])
    for c in cells:
        x, y = disc.centers(np.array([c]))[0, :2]
        assert r[c] == pytest.approx(-((x - g[0]) ** 2 + (y - g[1]) ** 2))
    assert fail == pytest.approx(r.min() / 0.1) and fail < r.min() / (1 - 0.9) + 1e-12
    with pytest.raises(ValueError, match="discount"):
        distance_reward(sim, disc, 1.0)


def test_keep_best_reaches_every_methods_learner_with_its_own_reward():
    """keep_best applies to each method alike: the true reward's and the distance reward's
    learners keep their best policy by their own reward's return, as linear_q_learning does
    when called directly with that reward."""
    from hirl.domains.parking.env import ParkingSimulator, parking_domain
    from hirl.linear_q import TileFeatures, linear_q_learning
    from hirl.domains.parking.features import parking_discretizer
    from hirl.parking import run_parking_condition

    grid = dict(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=2, y_top=-0.4)
    kw = dict(seeds=[3, 5], steps=900, episodes=80, eval_every_steps=150, eval_episodes=5)
    c = run_parking_condition(methods=("Success", "RL"), observations=("FO",), svm_kernels=(), grid=grid,
                              learner="tiles", trace_decay=0.9, keep_best=4, **kw)
    dom, disc = parking_domain(ParkingSimulator()), parking_discretizer(**grid)
    for m in ("Success", "RL"):
        r, succ, adv, fail = c.rewards[m]
        e = linear_q_learning(dom, TileFeatures(disc, 8), eval_seed=2016, discretizer=disc, trace_decay=0.9,
                              keep_best=4, reward=r, success_reward=succ, failure_reward=fail, advance=adv, **kw)
        got = c.runs["FO", m]
        for name in ("weights", "curve", "selection", "kept_check"):
            np.testing.assert_array_equal(getattr(got, name), getattr(e, name))
    # the distance reward's return is not the success reward's: each learner is scored by its own
    assert not np.array_equal(c.runs["FO", "RL"].selection, c.runs["FO", "Success"].selection)


def test_the_kernel_parameter_layout_is_public_and_what_the_demonstrator_reads():
    # The demonstrator's kernels (hirl.domains.parking.expert) read the simulator's vector by
    # these names; a layout edited in one place only would hand them another quantity.
    from hirl.domains.parking import env as E

    names = [n for n in dir(E) if n.startswith("P_")]
    index = sorted(getattr(E, n) for n in names if n != "P_TAN") + list(range(E.P_TAN, E.P_TAN + 9))
    assert index == list(range(E.N_PARAMS))      # every slot named once, the 9 tangents last
    p = E.ParkingConfig(noise=0.25).params()
    assert (p[E.P_DT], p[E.P_L], p[E.P_STEER], p[E.P_NOISE]) == (E.DT, E.WHEELBASE, E.MAX_STEER, 0.25)
    assert p[E.P_DV] == E.ACCELERATION * E.DT and p[E.P_KMAX] == round(E.MAX_SPEED / (E.ACCELERATION * E.DT))
