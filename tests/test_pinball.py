"""Pinball: the table reader, the pymunk physics, the environment API and the demonstrator."""

import gymnasium as gym
import matplotlib
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from matplotlib.path import Path

import hirl.envs  # noqa: F401  (registers hirl/Pinball-v0)
from hirl.domains.pinball.env import (
    ACTIONS, DRAG, IMPULSE, MAX_VELOCITY, PinballConfig, PinballEnv, draw_table, parse_config, polygon_distance,
    read_config, triangulate,
)
from hirl.domains.pinball.expert import PinballPlanner, demonstrations, free_space

matplotlib.use("Agg")

BORDERS = """
polygon 0.0 0.0 0.0 0.01 1.0 0.01 1.0 0.0
polygon 0.0 0.0 0.01 0.0 0.01 1.0 0.0 1.0
polygon 0.0 1.0 0.0 0.99 1.0 0.99 1.0 1.0
polygon 1.0 1.0 0.99 1.0 0.99 0.0 1.0 0.0
"""
#: Borders and one triangle whose lower edge runs from (0.2, 0.3) to (0.8, 0.6).
SLANTED = "ball 0.02\ntarget 0.9 0.9 0.04\nstart 0.5 0.2\n" + BORDERS + \
    "polygon 0.2 0.3 0.8 0.6 0.2 0.8\n"


def _distance_to_polygons(config, pts):
    """Distance from each point to the nearest polygon (negative inside one)."""
    d = np.full(len(pts), np.inf)
    for poly in config.polygons:
        for a, b in zip(poly, np.roll(poly, -1, axis=0)):
            e = b - a
            u = np.clip(((pts - a) @ e) / (e @ e), 0.0, 1.0)
            d = np.minimum(d, np.hypot(*(pts - a - u[:, None] * e).T))
        d[Path(poly).contains_points(pts)] = -1.0
    return d


# --- the distance to the polygons --------------------------------------------------


#: sha256 of free_space's (distance, free) arrays on the packaged table, recorded from the
#: demonstrator's own copy of the distance before it used polygon_distance (commit 1c015c8):
#: the demonstrator's grid, hence its demonstrations, stay bit for bit what they were.
FREE_SPACE_SHA256 = {(0.01, 0.0): ("26b8df97ee6ba752", "b4c20c9a5a3b2ea7"),
                     (0.01, 0.01): ("26b8df97ee6ba752", "69fa7c6a43066003"),
                     (0.005, 0.0): ("fc3cd1905e48549c", "7215cd45c4cf4b57"),
                     (0.0123, 0.02): ("dfaf5726d8c18a45", "afd43fd5218f80a8")}


@pytest.mark.parametrize("resolution, clearance", list(FREE_SPACE_SHA256))
def test_free_space_is_bit_for_bit_the_grid_of_before(resolution, clearance):
    import hashlib

    free, dist = free_space(read_config(), resolution, clearance)
    assert dist.dtype == np.float64 and free.dtype == bool
    got = tuple(hashlib.sha256(a.tobytes()).hexdigest()[:16] for a in (dist, free))
    assert got == FREE_SPACE_SHA256[resolution, clearance]


def test_polygon_distance_against_a_second_formulation():
    """On random points of the slanted table and the packaged one: the distance of
    :func:`_distance_to_polygons` (its own vector arithmetic) outside every polygon, 0 inside."""
    rng = np.random.default_rng(5)
    pts = rng.random((5000, 2))
    for cfg in (parse_config(SLANTED), read_config()):
        ref = _distance_to_polygons(cfg, pts)
        d = polygon_distance(cfg, pts)
        assert (ref < 0).any() and (ref > 0).any()
        np.testing.assert_allclose(d, np.where(ref < 0, 0.0, ref), rtol=1e-12, atol=1e-15)
    # by hand: the triangle's lower edge from (0.2, 0.3) to (0.8, 0.6), seen from below its middle
    n = np.array([0.3, -0.6]) / np.hypot(0.3, -0.6)   # the outward normal of that edge
    p = np.array([0.5, 0.45]) + 0.05 * n
    assert polygon_distance(parse_config(SLANTED), p[None])[0] == pytest.approx(0.05, rel=1e-12)
    assert polygon_distance(parse_config(SLANTED), np.zeros((0, 2))).shape == (0,)

# --- the table file ---------------------------------------------------------------

def test_reader_parses_the_packaged_table():
    c = read_config()
    assert c.ball_radius == 0.02 and c.target_radius == 0.04
    np.testing.assert_array_equal(c.target, [0.9, 0.2])
    np.testing.assert_array_equal(c.starts, [[0.2, 0.9]])
    assert len(c.polygons) == 10 and len(c.borders) == 4 and len(c.obstacles) == 6
    assert [len(p) for p in c.polygons] == [4, 4, 4, 4, 7, 8, 6, 6, 6, 4]
    np.testing.assert_array_equal(c.polygons[4][0], [0.35, 0.4])
    np.testing.assert_array_equal(c.polygons[5][-1], [0.09, 0.55])
    np.testing.assert_array_equal(c.polygons[9], [[0.75, 0.025], [0.8, 0.24], [0.725, 0.27], [0.7, 0.025]])
    # the borders close the unit square
    assert all(p.min() == 0.0 or p.max() == 1.0 for p in c.borders)


def test_reader_accepts_comments_blank_lines_and_several_starts(tmp_path):
    f = tmp_path / "t.cfg"
    f.write_text("# a table\n\nball 0.03  # small\ntarget 0.5 0.5 0.1\nstart 0.1 0.1 0.2 0.2\n"
                 "polygon 0 0 1 0 0 1\n")
    c = read_config(f)
    assert c.ball_radius == 0.03 and c.starts.shape == (2, 2) and len(c.polygons) == 1
    np.testing.assert_array_equal(c.start, [0.1, 0.1])


@pytest.mark.parametrize("text, match", [
    ("ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\nwall 0 0 1 1", r"line 4: unknown item 'wall'"),
    ("ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\npolygon 0 0 1 0 1", r"line 4: 'polygon' expects at least 3"),
    ("ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\npolygon 0 0 1 1", r"line 4: 'polygon' expects at least 3"),
    ("ball 0.02\ntarget 0.9 0.2\nstart 0.2 0.9", r"line 2: 'target' expects X Y RADIUS"),
    ("ball 0.02\ntarget 0.9 0.2 -1\nstart 0.2 0.9", r"line 2: 'target' expects X Y RADIUS with RADIUS > 0"),
    ("ball -0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9", r"line 1: 'ball' expects one positive radius"),
    ("ball 0.02\nball 0.03\ntarget 0.9 0.2 0.04\nstart 0.2 0.9", r"line 2: 'ball' given twice"),
    ("ball abc\ntarget 0.9 0.2 0.04\nstart 0.2 0.9", r"line 1: 'ball' expects numbers, got 'abc'"),
    ("ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2", r"line 3: 'start' expects X Y pairs"),
    ("ball 0.02\ntarget nan 0.2 0.04\nstart 0.2 0.9", r"line 2: 'target' has a non-finite number"),
    ("ball 0.02\nstart 0.2 0.9", r"missing 'target'"),
])
def test_reader_rejects_malformed_lines(text, match):
    with pytest.raises(ValueError, match=match):
        parse_config(text, source="bad.cfg")


def test_triangulate_covers_each_polygon_with_convex_pieces():
    c = read_config()
    for poly in c.polygons:
        pieces = triangulate(poly)
        area = abs(0.5 * np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1]))
        got = 0.0
        for piece in pieces:
            n = len(piece)
            e = np.roll(piece, -1, axis=0) - piece  # edge i runs from vertex i to i + 1
            cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
            assert min(cross) > 0  # convex, counter-clockwise
            # no Steiner points: every corner is a corner of the polygon
            assert all(np.any(np.all(np.isclose(poly, v), axis=1)) for v in piece)
            got += 0.5 * np.sum(piece[:, 0] * np.roll(piece[:, 1], -1) - np.roll(piece[:, 0], -1) * piece[:, 1])
        assert got == pytest.approx(area, rel=1e-12)
    # 7- and 8-vertex obstacles are non-convex: more than one piece
    assert len(triangulate(c.polygons[4])) > 1 and len(triangulate(c.polygons[5])) > 1
    with pytest.raises(ValueError, match="self-intersecting"):
        triangulate([[0, 0], [1, 1], [1, 0], [0, 1], [0.5, -1.0]])
    with pytest.raises(ValueError, match="degenerate"):
        triangulate([[0, 0], [1, 1], [2, 2]])


# --- physics ------------------------------------------------------------------------

def _run_until_collision(env, state, max_steps=50):
    env.reset(options={"state": state})
    for t in range(1, max_steps + 1):
        obs, _, _, _, info = env.step(4)  # "none": free flight
        if info["collision"]:
            return obs, t
    raise AssertionError("no collision")


@pytest.mark.parametrize("v", [(1.0, -1.0), (0.5, -1.5), (1.6, -0.8), (-1.2, -0.9)])
def test_reflection_off_the_bottom_border(v):
    env = PinballEnv(noise=0.0)
    obs, t = _run_until_collision(env, (0.5, 0.1, *v))
    undragged = obs[2:] / DRAG ** t
    # angle of incidence = angle of reflection, speed preserved (elasticity 1)
    np.testing.assert_allclose(undragged, [v[0], -v[1]], rtol=0, atol=1e-9)


@pytest.mark.parametrize("v", [(-1.0, 0.6), (0.3, 1.2), (-0.2, 1.0)])
def test_reflection_off_a_slanted_edge(v):
    env = PinballEnv(config=parse_config(SLANTED), noise=0.0)
    r = env.config.ball_radius
    a, b = np.array([0.2, 0.3]), np.array([0.8, 0.6])
    d = (b - a) / np.linalg.norm(b - a)
    n = np.array([d[1], -d[0]])  # outward normal, away from the triangle
    v = np.array(v)
    assert v @ n < 0
    contact = (a + b) / 2 + r * n
    start = contact - 0.1 * v / np.linalg.norm(v)
    obs, t = _run_until_collision(env, (*start, *v))
    expected = v - 2 * (v @ n) * n
    undragged = obs[2:] / DRAG ** t
    np.testing.assert_allclose(undragged, expected, rtol=0, atol=1e-9)
    # the angles with the edge agree (incidence = reflection) and the speed is kept
    assert np.linalg.norm(undragged) == pytest.approx(np.linalg.norm(v), rel=1e-12)
    assert abs(undragged @ d) == pytest.approx(abs(v @ d), rel=1e-9)


def test_free_flight_push_and_drag():
    env = PinballEnv(noise=0.0)
    env.reset(options={"state": (0.5, 0.95, 0.0, 0.0)})
    obs, *_ = env.step(0)  # push +x
    np.testing.assert_allclose(obs, [0.5 + IMPULSE * 0.02, 0.95, IMPULSE * DRAG, 0.0], atol=1e-12)
    for _ in range(30):  # velocity components stay clipped
        obs, *_ = env.step(0)
    assert obs[2] <= MAX_VELOCITY


def test_ball_stays_in_the_table_over_long_random_runs():
    env = PinballEnv(noise=0.1)
    env.reset(seed=0)
    c = env.config
    rng = np.random.default_rng(0)
    S = []
    for i in range(30_000):
        if i % 15 == 0:  # hold actions for a while: fast, wall-pressing runs
            a = int(rng.integers(5))
        obs, _, te, tr, _ = env.step(a)
        S.append(obs)
        if te or tr:
            env.reset()
    S = np.array(S)
    assert np.all((S[:, :2] >= 0) & (S[:, :2] <= 1))
    assert np.all(np.abs(S[:, 2:]) <= MAX_VELOCITY)
    # the centre never enters a polygon, and overlaps walls by well under the quarter
    # radius a substep can travel (no tunnelling)
    assert _distance_to_polygons(c, S[:, :2]).min() > 0.7 * c.ball_radius
    # pressing against a wall for a long time does not push the ball into it
    env = PinballEnv(noise=0.0)
    env.reset(options={"state": (0.2, 0.5, -1.0, 0.0)})
    xs = [env.step(1)[0][0] for _ in range(500)]
    assert min(xs) > 0.01 + 0.7 * c.ball_radius


def test_same_seed_same_episode():
    def run(seed):
        env = PinballEnv()
        env.reset(seed=seed)
        return np.array([env.step(i % 5)[0] for i in range(300)])
    np.testing.assert_array_equal(run(5), run(5))
    assert not np.array_equal(run(5), run(6))


# --- rewards, termination, API ----------------------------------------------------------

def test_reaching_the_target_terminates_with_the_goal_reward():
    env = PinballEnv(noise=0.0)
    tx, ty = env.config.target
    env.reset(options={"state": (tx - 0.07, ty, 1.0, 0.0)})
    rewards, done = [], False
    while not done:
        _, r, done, tr, _ = env.step(4)
        rewards.append(r)
        assert not tr
    assert rewards[-1] == 1.0 and sum(rewards[:-1]) == 0.0
    # RLPy's scheme: -1 per "none" step, -5 per push, 10000 at the target
    env = PinballEnv(noise=0.0, goal_reward=10000.0, step_reward=-1.0, thrust_reward=-5.0)
    env.reset()
    assert env.step(4)[1] == -1.0 and env.step(0)[1] == -5.0
    env.reset(options={"state": (tx - 0.07, ty, 1.0, 0.0)})
    while not (out := env.step(4))[2]:
        pass
    assert out[1] == 10000.0


def test_truncation_after_max_steps():
    env = PinballEnv(max_steps=7)
    env.reset(seed=0)
    assert [env.step(4)[3] for _ in range(7)] == [False] * 6 + [True]


def test_registered_env_passes_check_env_and_renders():
    env = gym.make("hirl/Pinball-v0")
    assert env.unwrapped.max_steps == 1000 and env.unwrapped.noise == 0.1
    check_env(env.unwrapped)
    env = gym.make("hirl/Pinball-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    # the ball is drawn at the start (0.2, 0.9), y growing downwards
    assert tuple(frame[int(0.9 * 400), int(0.2 * 400)]) == (20, 20, 20)


def test_draw_table():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    draw_table(ax)
    assert len(ax.patches) == 10 + 2  # polygons, target, start
    assert ax.get_ylim() == (1.0, 0.0)
    plt.close(fig)


@pytest.mark.parametrize("kwargs, match", [
    ({"noise": -0.1}, "noise must lie in"),
    ({"noise": 1.5}, "noise must lie in"),
    ({"max_steps": 0}, "max_steps must be a positive integer"),
    ({"max_steps": -1}, "max_steps must be a positive integer"),
    ({"render_mode": "human"}, "render_mode must be None or 'rgb_array'"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PinballEnv(**kwargs)


def test_bad_config_state_and_action():
    with pytest.raises(TypeError, match="config must be a PinballConfig"):
        PinballEnv(config=3)
    env = PinballEnv()
    with pytest.raises(ValueError, match="overlapping the table's polygons"):
        env.reset(options={"state": (0.47, 0.5, 0.0, 0.0)})  # inside an obstacle
    with pytest.raises(ValueError, match="must be 4 finite numbers"):
        env.reset(options={"state": (0.4, 0.6)})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="invalid action"):
        env.step(5)
    assert isinstance(env.config, PinballConfig) and len(ACTIONS) == 5


# --- the demonstrator --------------------------------------------------------------------

def test_demonstrator_reaches_the_target_on_held_out_seeds():
    demos = demonstrations(40, seed=31337)
    rate = np.mean([d.success for d in demos])
    assert rate >= 0.95  # measured: 1.0 on 600 episodes at noise 0.1 and 0.3
    for d in demos:
        assert d.states.shape == (len(d) + 1, 4)
        assert np.hypot(*(d.states[-1, :2] - [0.9, 0.2])) < 0.04 or not d.success
    first = demonstrations(3, seed=31337)
    for a, b in zip(first, demos):
        np.testing.assert_array_equal(a.states, b.states)


def test_planner_distance_field_decreases_toward_the_target():
    p = PinballPlanner()
    G = p.free_.shape[0]
    start = p.distance_[int(0.9 * G), int(0.2 * G)]
    assert np.isfinite(start) and start > np.hypot(0.7, 0.7)  # the path bends around obstacles
    assert p.distance_[int(0.2 * G), int(0.9 * G)] == 0.0
    assert not np.isfinite(p.distance_[int(0.5 * G), int(0.47 * G)])  # inside an obstacle


def test_epsilon_exploring_demonstrations():
    demos = demonstrations(10, seed=5, epsilon=0.3)
    assert np.mean([d.success for d in demos]) >= 0.9  # measured: 1.0 on 200
    with pytest.raises(ValueError, match="epsilon must lie in"):
        demonstrations(2, epsilon=-0.1)
    with pytest.raises(ValueError, match="number of demonstrations n must be"):
        demonstrations(0)


# --- the batch simulator (hirl.discretize protocol) and the collision bookkeeping ----------

import copy  # noqa: E402

from hirl.domains.pinball.env import PinballSimulator  # noqa: E402
from hirl.domains.pinball.expert import transitions_at_collisions  # noqa: E402
from hirl.domains.pinball.features import BINS, features  # noqa: E402
from hirl.demonstrations import Demonstration  # noqa: E402
from hirl.continuous import pinball_setup  # noqa: E402
from hirl.domains.pinball.features import pinball_discretizer  # noqa: E402


@pytest.mark.parametrize("noise", [0.0, 0.1, 0.5])
def test_simulator_reproduces_the_env_step_for_step(noise):
    """Same seeds, same actions: the batch of one equals PinballEnv bit for bit,
    including the target test and the collision flag."""
    env, sim = PinballEnv(noise=noise), PinballSimulator(noise=noise)
    n_coll = 0
    for ep in range(3):
        obs, _ = env.reset(seed=ep)
        rng = copy.deepcopy(env.np_random)  # the env's generator, in the same state
        s = sim.reset_batch(1, rng)
        assert np.array_equal(s[0], obs)
        pol = np.random.default_rng(100 + ep)
        for _ in range(400):
            a = int(pol.integers(5))
            obs, _, term, trunc, info = env.step(a)
            s, ok, bad = sim.step_batch(s, np.array([a]), rng)
            assert np.array_equal(s[0], obs)
            assert bool(ok[0]) == term and not bad[0]
            assert bool(sim.last_collision[0]) == info["collision"]
            n_coll += info["collision"]
            if term:
                break
    assert n_coll > 0  # the runs did exercise bounces


def test_simulator_batch_equals_balls_one_at_a_time_without_noise():
    sim = PinballSimulator(noise=0.0)
    r = np.random.default_rng(0)
    S = np.column_stack([r.uniform(0, 1, (400, 2)), r.uniform(-2, 2, (400, 2))])
    S = S[sim.valid(S)][:100]
    A = r.integers(0, 5, len(S))
    nxt, ok, _ = sim.step_batch(S, A, r)
    for i in range(len(S)):
        n1, o1, _ = sim.step_batch(S[i:i + 1], A[i:i + 1], r)
        assert np.array_equal(n1[0], nxt[i]) and o1[0] == ok[i]


def test_reused_body_equals_a_fresh_body():
    """The ball re-enters the space every step; that must equal a new pymunk body."""
    from hirl.domains.pinball.env import _advance

    e1, e2 = PinballEnv(noise=0.0), PinballEnv(noise=0.0)
    sim = PinballSimulator()
    r = np.random.default_rng(1)
    S = np.column_stack([r.uniform(0, 1, (600, 2)), r.uniform(-2, 2, (600, 2))])
    S = S[sim.valid(S)]
    e2._place_ball(*S[0], fresh=True)
    for s in S:
        a = int(r.integers(5))
        e1._place_ball(*s, fresh=True)
        e2._place_ball(*s)
        o1 = _advance(e1.space, e1._body, e1.config, s, a, e1.dt, e1._max_substep)
        o2 = _advance(e2.space, e2._body, e2.config, s, a, e2.dt, e2._max_substep)
        assert np.array_equal(o1[0], o2[0]) and o1[1:] == o2[1:]


def test_simulator_protocol_parts():
    sim = PinballSimulator()
    cfg = sim.config
    s0 = sim.reset_batch(3, np.random.default_rng(0))
    assert s0.shape == (3, 4) and np.allclose(s0, [*cfg.start, 0, 0])
    X = np.array([[-0.1, 1.2, 3.0, -5.0], [0.5, 0.5, 0.1, 0.2]])
    S = sim.from_coordinates(X)
    assert np.allclose(S[0], [0.0, 1.0, 2.0, -2.0]) and np.allclose(S[1], X[1])
    assert np.array_equal(sim.coordinates(S), S)
    # valid: the start is free; a ball centred on a border or just touching one is not
    assert sim.valid(s0).all()
    touching = [0.5, 0.01 + 0.5 * cfg.ball_radius, 0, 0]
    clear = [0.5, 0.01 + 1.5 * cfg.ball_radius, 0, 0]
    assert list(sim.valid(np.array([[0.005, 0.5, 0, 0], touching, clear]))) == [False, False, True]
    # a ball started in the target succeeds at once
    nxt, ok, bad = sim.step_batch(np.array([[*cfg.target, 0.0, 0.0]]), np.array([4]), np.random.default_rng(0))
    assert ok[0] and not bad[0]


def test_model_estimation_and_setup_run_on_the_simulator():
    from hirl.discretize import estimate_model

    setup = pinball_setup(bins=(4, 4, 2, 2), samples_per_cell=2)
    assert setup.discretizer.n_cells == 64 and BINS == (10, 10, 3, 3)
    model = estimate_model(setup.domain, setup.discretizer, samples_per_cell=2, seed=0)
    assert np.allclose(model.mdp.P.sum(axis=1), 1.0)
    # cells fully inside an obstacle or border have no valid sample
    assert (model.valid_samples == 0).any() and (model.valid_samples > 0).any()
    assert features(np.zeros((2, 4))).shape == (2, 4)
    c = setup.discretizer.transform(np.array([[0.2, 0.9, 0.0, 0.0]]))
    assert 0 <= c[0] < 64


def test_demonstrations_record_collisions_as_the_env_reports_them():
    demos = demonstrations(2, seed=3, epsilon=0.3)
    env = PinballEnv()
    from hirl.streams import episode_seeds
    for d, s in zip(demos, episode_seeds(3, 2)):
        assert isinstance(d, Demonstration) and not d.crashed and d.seed is None
        assert d.collisions.shape == d.actions.shape and d.collisions.dtype == bool
        # replay the executed actions: the env reports the same collisions
        env.reset(seed=s)
        flags = [env.step(int(a))[4]["collision"] for a in d.actions]
        assert np.array_equal(flags, d.collisions)
        assert np.array_equal(d.collision_times, np.flatnonzero(d.collisions) + 1)
    assert sum(int(d.collisions.sum()) for d in demos) > 0


def test_transitions_at_collisions_known_answer():
    T = 10
    coll = np.zeros(T, dtype=bool)
    coll[3] = True  # collision time 4
    d = Demonstration(np.zeros((T + 1, 4)), np.zeros(T, dtype=np.int64), True, collisions=coll)
    hit, chance = transitions_at_collisions([(0, 2), (0, 4), (0, 6), (0, 7), (0, 9)], [d], tolerance=2)
    assert list(hit) == [True, True, True, False, False]
    # states 1..9 near time 4 (+-2): 2, 3, 4, 5, 6 -> 5 of 9
    assert chance == pytest.approx(5 / 9)
    hit0, chance0 = transitions_at_collisions([(0, 4), (0, 5)], [d], tolerance=0)
    assert list(hit0) == [True, False] and chance0 == pytest.approx(1 / 9)


def test_bad_inputs_raise_clear_errors():
    sim = PinballSimulator()
    rng = np.random.default_rng(0)
    s = sim.reset_batch(2)
    with pytest.raises(ValueError, match="shape \\(n, 4\\)"):
        sim.step_batch(np.zeros((2, 3)), np.array([0, 1]), rng)
    with pytest.raises(ValueError, match="integer array of shape"):
        sim.step_batch(s, np.array([0.0, 1.0]), rng)
    with pytest.raises(ValueError, match="actions must lie in"):
        sim.step_batch(s, np.array([0, 5]), rng)
    with pytest.raises(TypeError, match="numpy Generator"):
        sim.step_batch(s, np.array([0, 1]), 7)
    with pytest.raises(ValueError, match="finite"):
        sim.step_batch(np.full((1, 4), np.nan), np.array([0]), rng)
    with pytest.raises(ValueError, match="positive integer"):
        sim.reset_batch(0)
    with pytest.raises(ValueError, match="noise"):
        PinballSimulator(noise=1.5)
    with pytest.raises(ValueError, match="coordinates must have shape"):
        sim.from_coordinates(np.zeros(4))
    with pytest.raises(ValueError, match="velocity_box"):
        pinball_discretizer(velocity_box=3.0)
    d = Demonstration(np.zeros((3, 4)), np.zeros(2, dtype=np.int64), True, collisions=np.zeros(2, dtype=bool))
    with pytest.raises(ValueError, match="outside the demonstrations"):
        transitions_at_collisions([(0, 5)], [d])
    with pytest.raises(ValueError, match="tolerance"):
        transitions_at_collisions([], [d], tolerance=-1)
    with pytest.raises(ValueError, match="no collision record"):
        transitions_at_collisions([], [Demonstration(np.zeros((3, 4)), np.zeros(2, dtype=np.int64), True)])


def test_simulator_pickles_for_joblib():
    import pickle

    sim = pickle.loads(pickle.dumps(PinballSimulator(noise=0.2, max_steps=50)))
    assert sim.noise == 0.2 and sim.max_steps == 50
    nxt, _, _ = sim.step_batch(sim.reset_batch(1), np.array([0]), np.random.default_rng(0))
    assert nxt.shape == (1, 4)


def test_goal_distance_is_the_distance_to_the_target_centre():
    from hirl.domains.pinball.env import PinballSimulator

    sim = PinballSimulator()
    tx, ty = sim.config.target
    S = np.array([[tx, ty, 0.0, 0.0], [tx + 0.3, ty - 0.4, 1.0, -1.0], [0.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(sim.goal_distance(S), [0.0, 0.5, np.hypot(tx, ty)], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        sim.goal_distance(np.zeros((2, 3)))
