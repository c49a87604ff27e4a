"""Parallel-parking tools: the scripted demonstrator (Fig 3) and the grid of the tabular learners.

The paper does not say how its parking demonstrations were made. Ours come from
a two-phase feedback controller that parks the way a driver is taught to:

1. **Pull up** (phase 0): drive forward along a lane line ``PULL_UP_CLEARANCE``
   beside the parked cars, holding the line with bang-bang steering on a
   heading set point, and stop at the mark where the back-in manoeuvre starts.
   The speed follows a stopping-distance rule: the largest acceleration after
   which braking still stops the car before the mark.
2. **Back in**: reverse at ``REVERSE_LEVEL`` speed steps at full right lock
   (phase 1) until a counter-steered arc at full left lock would end at the
   target depth ``TARGET_DEPTH``; then reverse at full left lock (phase 2),
   going straight whenever the predicted end of the arc is still too shallow
   and slowing to ``CREEP_LEVEL`` for the last ``FINAL_TURN`` of heading, until
   the car is parallel to the kerb; then brake. Braking to a stop in the slot
   ends the episode (parked). If the car stops outside it, phase 3 creeps to
   the middle of the gap holding the heading and stops again.

The mark is planned from the parked cars' actual poses with the nominal
turning radius ``L / tan(30 deg)`` so that the car ends ``REAR_CLEARANCE``
in front of the rear car (the front car's corner is what a parallel park
clips). Every decision is a function of the current state, so the controller
corrects the random steering perturbations as they happen. It runs under
exactly the environment's noise: demonstration ``i`` is the ``ParkingEnv``
episode reset with seed ``episode_seeds(seed, n)[i]`` (:mod:`hirl.streams`) and driven by the
controller, and :func:`demonstrate` returns its states, actions and outcome.
Success rate (1000 episodes each, paper's noise 0.1): 99.7% at the default gap
0.6 m, 100% for gaps 0.65-1.0 m; below 0.6 m the one-manoeuvre back-in fails.

:func:`parking_discretizer` is the grid :mod:`hirl.discretize` uses for this
domain (see its docstring).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numba as nb
import numpy as np

from .rl import check_learner_settings
from .demonstrations import Demonstration
from .streams import episode_seeds
from .validation import check_int, check_real, check_seed, check_seeds
from .domains.parking.env import (
    CAR_LENGTH,
    CAR_WIDTH,
    GAP,
    MAX_STEER,
    NOISE,
    OBSTACLE_LENGTH,
    OBSTACLE_WIDTH,
    REAR_OVERHANG,
    ROOM_YMIN,
    START,
    SLOT_DEPTH,
    STATE_DIM,
    WHEELBASE,
    ACCELERATION,
    DT,
    ParkingConfig,
    draw_episode,
    step_kernel_streams,
)

__all__ = ["goal_centre", "distance_reward", "distance_problem", "parking_features", "learner_features", "planned_successes",
           "PARKING_METHODS", "DEFAULT_METHODS", "LEARNERS", "demonstrate",
           "demonstrator_actions", "parking_discretizer", "ParkingCondition", "run_parking_condition",
           "run_parking_sweep", "REPLICATION_KEYS", "replication_seeds", "run_parking_replication",
           "run_parking_replications", "svm_success", "PHASES"]

PHASES = ("pull up", "reverse, right lock", "reverse, left lock", "align and stop")

PULL_UP_CLEARANCE = 0.1  # [m] lateral gap between the car and the parked cars when pulling up
TARGET_DEPTH = 0.14  # [m] parked rear-axle y above the kerb (the slot's band is 0.075..0.225)
CRUISE_LEVEL = 6  # speed steps (x 0.03 m/s) when pulling up
REVERSE_LEVEL = 3  # speed steps when backing in
CREEP_LEVEL = 2  # speed steps when aligning in the gap
LANE_GAIN = 2.0  # [rad/m] heading set point per metre of lateral error
MAX_SET_HEADING = 0.35  # [rad] bound on the heading set point
ARRIVE_TOLERANCE = 0.03  # [m] pull-up mark reached when this close and stopped
REAR_CLEARANCE = 0.1  # [m] planned gap between the rear bumper and the rear car after backing in
FINAL_TURN = 0.25  # [rad] heading left when the counter arc slows to CREEP_LEVEL
MAX_ARC_HEADING = 1.2  # [rad] leave the right-lock arc at the latest at this heading

_M_PHASE, _M_XS, _M_YS, _M_XP, _M_YP = range(5)
CAR_HALF_WIDTH = CAR_WIDTH / 2


@nb.njit(cache=True)
def _speed_action(d, level, kmax, dvdt):
    """Acceleration in {-1, 0, 1} that drives the speed level towards stopping at signed distance d."""
    sign = 1.0
    if d < 0:
        d, level, sign = -d, -level, -1.0
    if level < 0:
        return int(sign)  # moving away from the mark: brake (and then come back)
    for acc in (1, 0, -1):
        k2 = level + acc
        if k2 > kmax:
            continue
        if k2 < 0:
            k2 = 0
        dist = level * dvdt + dvdt * k2 * (k2 + 1) / 2.0
        if dist <= d:
            return int(acc * sign)
    return int(-sign)


@nb.njit(cache=True)
def _steer_to(theta_set, theta, v, L, dt, max_steer):
    """Bang-bang steering towards a heading set point, with a dead band of half a step's turn."""
    e = theta_set - theta
    turn = abs(v) / L * np.tan(max_steer) * dt
    if abs(e) <= 0.5 * turn or v == 0.0:
        return 0
    s = 1 if e > 0 else -1
    return s if v > 0 else -s


@nb.njit(cache=True)
def _plan(s, mem, half_len_car, half_len_obs, half_wid_obs, offset, R, brake_dist):
    """Targets of the manoeuvre from the actual parked cars: pull-up mark and parked pose."""
    rear_hi = s[4] + half_len_obs * abs(np.cos(s[6])) + half_wid_obs * abs(np.sin(s[6]))
    front_lo = s[7] - half_len_obs * abs(np.cos(s[9])) - half_wid_obs * abs(np.sin(s[9]))
    front_outer = s[8] + half_len_obs * abs(np.sin(s[9])) + half_wid_obs * abs(np.cos(s[9]))
    xp = 0.5 * (rear_hi + front_lo) - offset
    # Back in as close to the rear car as allowed (the front car's corner is
    # the one a parallel park clips), then creep forward to the middle.
    x_arc = min(xp, rear_hi + REAR_CLEARANCE + (half_len_car - offset))
    yp = mem[_M_YP]
    ys = front_outer + PULL_UP_CLEARANCE + CAR_HALF_WIDTH
    dy = ys - yp
    c = 1.0 - dy / (2.0 * R)
    if c < -1.0:
        c = -1.0
    th = np.arccos(c)
    xs = x_arc + 2.0 * R * np.sin(th) + brake_dist
    mem[_M_XS] = xs
    mem[_M_YS] = ys
    mem[_M_XP] = xp


@nb.njit(cache=True)
def _controller(s, mem, L, dt, dv, kmax, max_steer):
    """The demonstrator's action for state ``s`` (10,); updates its memory ``mem``."""
    x, y, th, v = s[0], s[1], s[2], s[3]
    level = int(np.round(v / dv))
    dvdt = dv * dt  # distance per speed level per step
    R = L / np.tan(max_steer)
    phase = int(mem[_M_PHASE])
    if phase == 0:
        d = mem[_M_XS] - x
        if abs(d) < ARRIVE_TOLERANCE and level == 0:
            phase = 1
        else:
            th_set = -LANE_GAIN * (y - mem[_M_YS])
            th_set = min(max(th_set, -MAX_SET_HEADING), MAX_SET_HEADING)
            acc = _speed_action(d, level, CRUISE_LEVEL, dvdt)
            # steer with the speed the car will have during the next step
            st = _steer_to(th_set, th, v if v != 0.0 else acc * dv, L, dt, max_steer)
            mem[_M_PHASE] = phase
            return 3 * (acc + 1) + (st + 1)
    if phase == 1:
        # switch to the counter arc at the step that best hits the target depth
        yf = y - R * (1.0 - np.cos(th))
        vn = v
        acc = -1 if level > -REVERSE_LEVEL else (1 if level < -REVERSE_LEVEL else 0)
        yn = y + vn * np.sin(th) * dt
        thn = th + vn / L * np.tan(-max_steer) * dt
        yfn = y - R * (1.0 - np.cos(thn)) if vn == 0.0 else yn - R * (1.0 - np.cos(thn))
        yp = mem[_M_YP]
        # switch now if the arc end is already deep enough, or if the next step
        # would overshoot the depth by more than stopping here falls short
        if yf <= yp or (yfn < yp and yf - yp <= yp - yfn) or th > MAX_ARC_HEADING:
            phase = 2
        else:
            mem[_M_PHASE] = phase
            return 3 * (acc + 1) + 0
    if phase == 2:
        # slow down for the end of the arc: a short braking distance behind
        target = REVERSE_LEVEL if th > FINAL_TURN else CREEP_LEVEL
        acc = -1 if level > -target else (1 if level < -target else 0)
        turn = abs(v) / L * np.tan(max_steer) * dt
        if th <= 0.5 * turn:
            phase = 3
        else:
            yf = y - R * (1.0 - np.cos(th))
            st = 0 if yf > mem[_M_YP] + 0.005 else 1
            mem[_M_PHASE] = phase
            return 3 * (acc + 1) + (st + 1)
    # phase 3: creep to the middle of the gap holding heading 0 and the depth, then stop
    d = mem[_M_XP] - x
    acc = _speed_action(d, level, CREEP_LEVEL, dvdt)
    direction = 1.0 if d >= 0 else -1.0
    th_set = -LANE_GAIN * (y - mem[_M_YP]) * direction
    th_set = min(max(th_set, -0.15), 0.15)
    vn = v if v != 0.0 else acc * dv
    st = _steer_to(th_set, th, vn, L, dt, max_steer)
    mem[_M_PHASE] = 3
    return 3 * (acc + 1) + (st + 1)


@nb.njit(cache=True)
def _rollout(states, streams, mems, p, max_steps, out_states, out_actions, lengths, status_out):
    n = states.shape[0]
    L, dt, dv, kmax, max_steer = p[1], p[0], p[2], int(p[3]), p[4]
    s = np.empty((1, states.shape[1]))
    nxt = np.empty((1, states.shape[1]))
    a = np.empty(1, dtype=np.int64)
    st = np.empty(1, dtype=np.int8)
    u = np.empty(1)
    stream = np.empty(1, dtype=np.uint64)
    for i in range(n):
        s[0] = states[i]
        stream[0] = streams[i]
        out_states[i, 0] = s[0]
        status_out[i] = 0
        t = 0
        while t < max_steps:
            a[0] = _controller(s[0], mems[i], L, dt, dv, kmax, max_steer)
            step_kernel_streams(s, a, stream, p, nxt, st, u)
            out_actions[i, t] = a[0]
            s[0] = nxt[0]
            t += 1
            out_states[i, t] = s[0]
            if st[0] != 0:
                status_out[i] = st[0]
                break
        lengths[i] = t


def _initial_memory(s, p):
    mem = np.zeros(5)
    mem[_M_YP] = ROOM_YMIN + TARGET_DEPTH
    dvdt = p[2] * p[0]
    brake = dvdt * CREEP_LEVEL * (CREEP_LEVEL + 1) / 2.0
    _plan(s, mem, CAR_LENGTH / 2, OBSTACLE_LENGTH / 2, OBSTACLE_WIDTH / 2,
          CAR_LENGTH / 2 - REAR_OVERHANG, WHEELBASE / np.tan(MAX_STEER), brake)
    return mem


def demonstrate(n: int, seed: int = 0, *, gap: float = GAP, noise: float = NOISE,
                init_sigma: float = 0.0, obstacle_sigma: float = 0.0, start=START,
                successful_only: bool = False, max_tries: int | None = None) -> list[Demonstration]:
    """``n`` demonstrations from the scripted controller, reproducibly.

    Episode ``i`` is ``ParkingEnv(gap, noise, init_sigma, obstacle_sigma, start=start)``
    reset with seed ``episode_seeds(seed, .)[i]``, the first ``n`` words of
    ``numpy.random.SeedSequence(seed)``, so ``demonstrate(5, s)`` is a prefix
    of ``demonstrate(40, s)`` and different ``seed`` give independent episodes.
    With ``successful_only``, failed episodes are dropped until ``n`` parked
    ones are found among the first ``max_tries`` (default ``10 n``) seeds; the
    seeds of the kept ones stay in ``Demonstration.seed``.
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    n = int(n)
    check_seed("seed", seed)
    config = ParkingConfig(gap, noise, init_sigma, obstacle_sigma, start=start)
    tries = n if not successful_only else (10 * n if max_tries is None else int(max_tries))
    if tries < n:
        raise ValueError(f"max_tries ({tries}) must be at least n ({n})")
    seeds = episode_seeds(seed, tries)
    demos = _run(config, seeds)
    if successful_only:
        demos = [d for d in demos if d.success]
        if len(demos) < n:
            raise RuntimeError(f"only {len(demos)} of {tries} demonstrations parked; wanted {n}")
    return demos[:n]


def _run(config: ParkingConfig, seeds) -> list[Demonstration]:
    from gymnasium.utils import seeding

    p = config.params()
    m = len(seeds)
    T = config.max_steps
    starts = np.empty((m, STATE_DIM))
    streams = np.empty(m, dtype=np.uint64)
    mems = np.empty((m, 5))
    for i, s in enumerate(seeds):
        rng, _ = seeding.np_random(int(s))
        starts[i], streams[i] = draw_episode(rng, config)
        mems[i] = _initial_memory(starts[i], p)
    out_states = np.zeros((m, T + 1, STATE_DIM))
    out_actions = np.zeros((m, T), dtype=np.int64)
    lengths = np.zeros(m, dtype=np.int64)
    status = np.zeros(m, dtype=np.int8)
    _rollout(starts, streams, mems, p, T, out_states, out_actions, lengths, status)
    return [
        Demonstration(out_states[i, : lengths[i] + 1].copy(), out_actions[i, : lengths[i]].copy(),
                      success=bool(status[i] == 1), crashed=bool(status[i] == 2), seed=int(seeds[i]))
        for i in range(m)
    ]


def demonstrator_actions(state, memory=None):
    """The controller's action for one full state (10,) (for replay and inspection).

    ``memory`` is the controller's phase and targets (from a previous call);
    returns ``(action, memory)``.
    """
    s = np.asarray(state, dtype=np.float64)
    p = ParkingConfig().params()
    mem = _initial_memory(s, p) if memory is None else memory
    a = _controller(s, mem, p[1], p[0], p[2], int(p[3]), p[4])
    return int(a), mem


def parking_discretizer(gap: float = GAP, *, x_width: float = 0.1, y_bins_in_slot: int = 2,
                        y_top: float = -0.25, heading_bins_in_tolerance: int = 2,
                        speed_levels: int = 5):
    """A grid over the body-centre (x, y), heading and speed aligned with the parking test.

    Coordinates are :meth:`ParkingSimulator.coordinates` (body centre, heading,
    speed). Bin edges fall on the boundaries of the parked set: the centre's x
    range between the nominal parked cars (``x_width`` is adjusted so that a
    whole number of bins spans it), its y band near the kerb
    (``y_bins_in_slot`` bins) and the +-15 degree heading tolerance
    (``heading_bins_in_tolerance`` bins), so every cell is wholly inside or
    wholly outside it: a cell straddling the boundary lets a model-optimal
    policy "retry" its luck. The speed has one bin per level for
    |level| < ``speed_levels`` (0.03 m/s each; at rest is a bin of its own,
    without which the model lets a stopped car drift), and the outermost bins
    hold the faster levels. The y axis is cut at ``y_top``; edge bins stand for
    everything beyond them (the estimate samples there, see
    :class:`hirl.discretize.UniformDiscretizer`'s ``extent_low``).

    Default at gap 0.6 m: 30 x 10 x 24 x 11 = 79,200 cells (0.1 m, 0.075 m,
    15 degrees, 0.03 m/s).
    """
    from .discretize import UniformDiscretizer
    from .domains.parking.env import (HEADING_TOLERANCE, MAX_SPEED, ROOM_XMAX, ROOM_XMIN, ROOM_YMAX, SLOT_X)

    cfg = ParkingConfig(gap=gap)
    a = SLOT_X - cfg.gap / 2 + CAR_LENGTH / 2  # centre x range of a car fitting the slot
    b = SLOT_X + cfg.gap / 2 - CAR_LENGTH / 2
    n_in = max(1, int(round((b - a) / x_width)))
    wx = (b - a) / n_in
    lo_x = a - wx * np.ceil((a - (ROOM_XMIN + CAR_WIDTH / 2)) / wx)
    hi_x = b + wx * np.ceil(((ROOM_XMAX - CAR_WIDTH / 2) - b) / wx)
    y0 = ROOM_YMIN + CAR_WIDTH / 2  # centre y band of a car parallel to the kerb in the slot
    y1 = ROOM_YMIN + SLOT_DEPTH - CAR_WIDTH / 2
    wy = (y1 - y0) / y_bins_in_slot
    lo_y = y0 - wy
    hi_y = y1 + wy * np.ceil((y_top - y1) / wy)
    wt = 2 * HEADING_TOLERANCE / heading_bins_in_tolerance
    nt = int(round(2 * np.pi / wt))
    if abs(nt * wt - 2 * np.pi) > 1e-9:
        raise ValueError("heading_bins_in_tolerance must split 30 degrees into bins that tile the circle")
    lo_t = -HEADING_TOLERANCE
    dv = ACCELERATION * DT
    k = int(speed_levels)
    low = [lo_x, lo_y, lo_t, -(k + 0.5) * dv]
    high = [hi_x, hi_y, lo_t + 2 * np.pi, (k + 0.5) * dv]
    bins = [int(round((hi_x - lo_x) / wx)), int(round((hi_y - lo_y) / wy)), nt, 2 * k + 1]
    # edge bins hold everything beyond them: the room's far parts, the faster speeds
    extent_low = [ROOM_XMIN, ROOM_YMIN, lo_t, -MAX_SPEED - dv / 2]
    extent_high = [ROOM_XMAX, ROOM_YMAX, lo_t + 2 * np.pi, MAX_SPEED + dv / 2]
    return UniformDiscretizer(low, high, bins, periodic=[False, False, True, False],
                              extent_low=extent_low, extent_high=extent_high)


# --- one experimental condition ---------------------------------------------------------

PARKING_METHODS = ("Success", "RL", "IRL", "TSC+Endpoints", "HIRL")
DEFAULT_METHODS = ("RL", "IRL", "TSC+Endpoints", "HIRL")
SVM_KERNELS = ("linear", "rbf")
LEARNERS = ("tiles", "tabular", "rbf")


def goal_centre(sim) -> np.ndarray:
    """(2,) body-centre (x, y) [m] of the middle of the goal region: the middle of the gap
    between the parked cars, halfway between the kerb and the slot's depth."""
    s0 = np.asarray(sim.reset_batch(1, np.random.default_rng(0))[0])
    return np.array([0.5 * (s0[4] + s0[7]), ROOM_YMIN + 0.5 * SLOT_DEPTH])


def distance_reward(sim, discretizer, discount: float):
    """The paper's RL reward for a continuous task: the squared distance to the goal.

    Returns ``(reward (C,), failure_reward)``: every step from cell ``c`` pays
    ``-||xy(c) - g||^2`` (the cell centre's body-centre position against
    :func:`goal_centre`, [m^2]); parking ends the episode with nothing more (the
    penalty stops, as if the car stayed at the goal); a crash pays
    ``min_c reward / (1 - discount)``, the discounted penalty of staying at the
    worst cell for ever, so crashing is never better than any way of driving on
    (without it, ending the episode early would be the optimum of a negative reward).
    """
    if not 0 < discount < 1:
        raise ValueError(f"discount must lie in (0, 1), got {discount!r}")
    xy = discretizer.centers(np.arange(discretizer.n_cells))[:, :2]
    r = -((xy - goal_centre(sim)[None, :]) ** 2).sum(axis=1)
    return r, float(r.min() / (1.0 - discount))


def distance_problem(model, reward, failure_reward):
    """The squared-distance reward as a :class:`hirl.continuous.ContinuousProblem` on the
    estimated model (for :func:`hirl.continuous.planned_success`): ``R[c, a] = reward[c]
    + failure_reward P(crash | c, a)``.

    Not :func:`hirl.continuous.distance_problem`, which pays a failure nothing (so there a
    mostly negative reward makes ending the episode early optimal) and takes a distance
    function of states: here the crash pays :func:`distance_reward`'s ``failure_reward``,
    and the reward is the learner's own (C,) table, so planner and learner see one reward."""
    from .continuous import ContinuousProblem

    mdp = model.mdp
    C, W, A = model.discretizer.n_cells, mdp.n_states, mdp.n_actions
    p_fail = np.asarray(mdp.P[:, C + 1].toarray()).reshape(W, A)
    R = np.zeros((W, A))
    R[:C] = np.asarray(reward)[:, None] + failure_reward * p_fail[:C]
    return ContinuousProblem("RL", mdp, R, np.arange(W))


@dataclass(eq=False)
class ParkingCondition:
    """What :func:`run_parking_condition` returns for one (gap, noise, demonstrations) setting.

    runs : (observation, method) -> the learner's result (``LinearQResult`` for the
        tiles and RBF learners, ``SimulatedQResult`` for the tabular one), observation
        "FO" (x, y, theta, v) or "PO" (x, y, theta).
    svm : (observation, kernel) -> (n_seeds,) success rates of the direct policy
        learners (one fresh demonstration set per seed).
    rewards : method -> (reward, success_reward, advance, failure_reward) handed to the
        learner (a learned reward's outcomes are paid as its MaxEnt model values them).
    problems : method -> :class:`hirl.continuous.ContinuousProblem` of the reward on the
        estimated model (for :func:`hirl.continuous.planned_success`); empty without a model.
    setup : the :class:`hirl.continuous.ContinuousSetup` (None without a model).
    demos : the demonstrations the rewards were learned from.
    tsc : the fitted :class:`hirl.segmentation.TransitionStateClustering` (None if no
        method needed it). regions : (k, C) bool sub-goal cells, the success set last.
    fit_seconds : method -> wall time of its reward fit.
    features : observation -> the learner's feature map (None for the tabular learner).
    """

    gap: float
    noise: float
    n_demos: int
    runs: dict
    svm: dict
    rewards: dict
    demos: list
    tsc: object
    regions: np.ndarray | None
    checks: np.ndarray
    fit_seconds: dict
    problems: dict
    setup: object
    features: dict
    learner: str


def _po_map(disc):
    """(C,) index of each cell's (x, y, theta) sub-cell: the PO learner's view."""
    _, po = disc.project([0, 1, 2])
    return po


def parking_features(discretizer, *, dims=None, cutoff: float | None = 3.0,
                     xy_spacing: float = 0.2, n_headings: int = 12, n_speeds: int = 3):
    """The book's RBF map for the car, over ``ParkingSimulator.coordinates``.

    x and y centres every ``xy_spacing`` m (rounded to a whole number of
    intervals) over ``discretizer``'s box (a :func:`hirl.parking.parking_discretizer`),
    ``n_headings`` periodic heading centres over the discretizer's heading
    period (centred on its bins: one at heading 0), ``n_speeds`` speed centres
    over [-MAX_SPEED, MAX_SPEED]. ``dims=[0, 1, 2]`` for partial observation.
    """
    from .discretize import UniformDiscretizer
    from .domains.parking.env import MAX_SPEED
    from .linear_q import RBFFeatures

    if not isinstance(discretizer, UniformDiscretizer) or discretizer.n_dims != 4:
        raise TypeError("parking_features needs the 4-d parking UniformDiscretizer (x, y, theta, v)")
    if not (np.isfinite(xy_spacing) and xy_spacing > 0):
        raise ValueError(f"xy_spacing must be a positive distance in metres, got {xy_spacing!r}")
    lo, hi = discretizer.low, discretizer.high
    nx = int(round((hi[0] - lo[0]) / xy_spacing)) + 1
    ny = int(round((hi[1] - lo[1]) / xy_spacing)) + 1
    return RBFFeatures([lo[0], lo[1], lo[2], -MAX_SPEED], [hi[0], hi[1], hi[2], MAX_SPEED],
                       np.array([nx, ny, n_headings, n_speeds]), periodic=[False, False, True, False],
                       dims=dims, cutoff=cutoff)


def learner_features(learner: str, disc, observation: str, n_tilings: int = 8):
    """The feature map of ``learner`` ("tiles": ``n_tilings`` tilings of ``disc``; "rbf":
    :func:`parking_features`; "tabular": None) for "FO" or "PO"."""
    from .linear_q import TileFeatures

    dims = None if observation == "FO" else [0, 1, 2]
    if learner == "tiles":
        return TileFeatures(disc, n_tilings, dims=dims)
    if learner == "rbf":
        return parking_features(disc, dims=dims)
    return None


def run_parking_condition(*, gap: float = GAP, noise: float = NOISE, n_demos: int = 5, demo_seed: int = 0,
                          seeds=range(10), episodes: int = 2000, methods=DEFAULT_METHODS,
                          observations=("FO", "PO"), svm_kernels=SVM_KERNELS, svm_demos: int | None = None,
                          grid=None, samples_per_cell: int = 8, irl_horizon: int = 80, discount: float = 0.9,
                          epsilon: float = 0.3, learning_rate: float = 0.1, eval_every: int = 50,
                          eval_episodes: int = 100, eval_seed: int = 2016, model=None,
                          keep_q: bool = True, learner: str = "tabular", n_tilings: int = 8,
                          steps: int | None = None, eval_every_steps: int | None = None,
                          trace_decay: float = 0.0, q_init: float = 0.0,
                          rate_decay: float | None = None, keep_best: int | None = None,
                          ends: str = "zero") -> ParkingCondition:
    """Every method of the parking chapter on one task setting, in the real simulator.

    Methods: "Success" (1 on parking, nothing else: the true reward, the competence
    check), "RL" (the paper's natural reward for continuous tasks, the squared distance
    to the goal, :func:`distance_reward`), "IRL", "TSC+Endpoints", "HIRL". The learned
    rewards come from one demonstration set, ``demonstrate(n_demos, demo_seed, gap=gap,
    noise=noise)``; the Q-learners are independent per seed: ``learner`` "tabular"
    (:func:`hirl.simulated_rl.simulated_q_learning`), "tiles" or "rbf"
    (:func:`hirl.linear_q.linear_q_learning` on :func:`learner_features`). Budget:
    ``episodes`` per seed, or ``steps`` simulator steps per seed (the linear learners;
    ``episodes`` is then the cap). The direct policy learners get ``demonstrate(svm_demos
    or n_demos, 1000 + seed)`` per seed. MaxEnt and the planned-success problems need a
    model of the cells, estimated from this setting's simulator (``samples_per_cell``;
    pass ``model`` to reuse one) — the learners never act on it. ``grid`` are the keyword
    arguments of :func:`parking_discretizer`. The sub-goals are found by TSC on the
    body-centre (x, y, theta) of the demonstrations and hold for every speed, so the PO
    learner is not handed the speed it must not see. ``keep_q=False`` drops the final Q
    tables / weights. ``trace_decay`` (Watkins's lambda), ``q_init`` (initial Q) and
    ``rate_decay`` (Boyan's N0 of a decayed rate, None: constant) and ``keep_best`` (None:
    each check's greedy policy; K: the best greedy policy so far by its discounted return of
    the method's own reward on K selection episodes) are the linear learners'
    (:func:`hirl.linear_q.linear_q_learning`), applied alike to every method. ``ends`` is how the learned
    rewards end an episode (:func:`hirl.continuous.irl_problem`): "zero" (default),
    "absorbing" or "worst_failure"; TSC+Endpoints takes it as
    :func:`hirl.continuous.tsc_endpoints_problem` does.
    """
    import time

    from . import continuous as HC
    from .discretize import estimate_model
    from .domains.parking.env import ParkingSimulator, parking_domain
    from .linear_q import linear_q_learning
    from .augment import region_advance
    from .simulated_rl import simulated_q_learning

    # every check before the first demonstration: a bad value once failed after minutes of work
    for name, v in (("episodes", episodes), ("eval_every", eval_every), ("eval_episodes", eval_episodes),
                    ("n_demos", n_demos), ("samples_per_cell", samples_per_cell), ("irl_horizon", irl_horizon)):
        check_int(name, v, low=1)
    if svm_demos is not None:
        check_int("svm_demos", svm_demos, low=1)
    check_seed("demo_seed", demo_seed)
    check_seed("eval_seed", eval_seed)
    check_seeds("seeds", list(seeds))
    check_learner_settings(epsilon, learning_rate, discount)
    if eval_every > episodes:
        raise ValueError(f"eval_every={eval_every} exceeds episodes={episodes}")
    methods = tuple(methods)
    unknown = set(methods) - set(PARKING_METHODS)
    if unknown:
        raise ValueError(f"unknown methods {sorted(unknown)}; choose from {PARKING_METHODS}")
    bad_obs = set(observations) - {"FO", "PO"}
    if bad_obs:
        raise ValueError(f"observations must be 'FO' and/or 'PO', got {sorted(bad_obs)}")
    bad_k = set(svm_kernels) - set(SVM_KERNELS)
    if bad_k:
        raise ValueError(f"svm_kernels must be among {SVM_KERNELS}, got {sorted(bad_k)}")
    if learner not in LEARNERS:
        raise ValueError(f"learner must be one of {LEARNERS}, got {learner!r}")
    if ends not in HC.ENDS:
        raise ValueError(f"ends must be one of {HC.ENDS}, got {ends!r}")
    if steps is not None and learner == "tabular":
        raise ValueError("a steps budget needs a linear learner ('tiles' or 'rbf')")
    trace_decay = check_real("trace_decay", trace_decay, low=0.0, high=1.0)
    q_init = check_real("q_init", q_init)
    if rate_decay is not None:
        rate_decay = check_real("rate_decay", rate_decay, low=0.0, low_open=True)
    if keep_best is not None:
        keep_best = check_int("keep_best (selection episodes per check)", keep_best, low=1)
    if learner == "tabular" and (trace_decay != 0.0 or q_init != 0.0 or rate_decay is not None
                                 or keep_best is not None):
        raise ValueError("trace_decay, q_init, rate_decay and keep_best are options of the linear learners "
                         "('tiles' or 'rbf')")
    seeds = np.atleast_1d(np.asarray(list(seeds) if not isinstance(seeds, np.ndarray) else seeds))
    if seeds.size == 0 or seeds.dtype.kind not in "iu":
        raise ValueError("seeds must be a non-empty sequence of integers")
    sim = ParkingSimulator(gap=gap, noise=noise)     # validates gap and noise
    disc = parking_discretizer(gap, **(grid or {}))
    po_map = _po_map(disc)
    C = disc.n_cells
    learned = [m for m in methods if m not in ("Success", "RL")]
    demos, tsc, regions, fit_seconds = [], None, None, {}
    rewards, problems, setup = {}, {}, None
    need_model = bool(learned) or model is not None
    if need_model and model is None:
        model = estimate_model(sim, disc, samples_per_cell=samples_per_cell, seed=0)
    if need_model:
        feat = lambda S: sim.coordinates(np.asarray(S))[:, :3]  # noqa: E731
        setup = HC.ContinuousSetup("parking", sim, disc, None, feat, irl_horizon=irl_horizon)
    if "Success" in methods:
        rewards["Success"] = (None, 1.0, None, 0.0)
        if need_model:
            problems["Success"] = HC.rl_problem(model)
    if "RL" in methods:
        r_d, f_d = distance_reward(sim, disc, discount)
        rewards["RL"] = (r_d, 0.0, None, f_d)
        if need_model:
            problems["RL"] = distance_problem(model, r_d, f_d)
    if learned:
        demos = demonstrate(n_demos, seed=demo_seed, gap=gap, noise=noise)
        st, ac = HC.demo_cells(model, sim, demos)
        W = model.mdp.n_states
        adv = None
        if "TSC+Endpoints" in methods or "HIRL" in methods:
            tsc, R_full, centres = HC.learned_regions(setup, demos, random_state=demo_seed)
            # the same regions for every speed: membership of the (x, y, theta) sub-cell
            R_po = np.zeros((R_full.shape[0], po_map.max() + 1), dtype=bool)
            for i in range(R_full.shape[0]):
                R_po[i, po_map[R_full[i]]] = True
            regions = R_po[:, po_map]
            adv = region_advance(regions)                 # (k + 1, C)
        inputs = HC.RewardInputs(setup, model, st, ac, discount, irl_horizon,
                                 regions, None if regions is None else centres, None, ends)
        for m in ("IRL", "TSC+Endpoints", "HIRL"):
            if m not in methods:
                continue
            t0 = time.perf_counter()
            p = HC.build_reward(m, inputs)
            if m != "TSC+Endpoints":
                fit_seconds[m] = time.perf_counter() - t0
            r = p.info["step_reward"]
            # what a learner on the cells is paid: per progress value for the augmented rewards
            step = r[:C] if m == "IRL" else np.stack([r[j * W: j * W + C] for j in range(adv.shape[0])])
            rewards[m] = (step, p.info["success_reward"], None if m == "IRL" else adv, p.info["failure_reward"])
            problems[m] = p
    rewards = {m: rewards[m] for m in methods}
    dom = parking_domain(sim)
    runs, features = {}, {}
    for o in observations:
        base = np.arange(C) if o == "FO" else po_map
        L0 = int(base.max()) + 1
        feats = learner_features(learner, disc, o, n_tilings)
        features[o] = feats
        for m, (r, succ, a, fail) in rewards.items():
            common = dict(seeds=seeds, reward=r, success_reward=succ, failure_reward=fail, advance=a,
                          epsilon=epsilon, learning_rate=learning_rate, discount=discount,
                          eval_episodes=eval_episodes, eval_seed=eval_seed)
            if feats is None:
                P_m = 1 if a is None else a.shape[0]
                obs = np.arange(P_m)[:, None] * L0 + base[None, :]
                runs[o, m] = simulated_q_learning(dom, disc, episodes=episodes, eval_every=eval_every,
                                                  observation=obs if a is not None else obs[0], **common)
                if not keep_q:
                    runs[o, m].Q = None
            else:
                runs[o, m] = linear_q_learning(dom, feats, discretizer=disc, episodes=episodes,
                                               eval_every=eval_every, steps=steps,
                                               eval_every_steps=eval_every_steps, trace_decay=trace_decay,
                                               q_init=q_init, rate_decay=rate_decay, keep_best=keep_best,
                                               **common)
                if not keep_q:
                    runs[o, m].weights = None
    svm = {}
    n_svm = n_demos if svm_demos is None else int(svm_demos)
    for o in observations:
        for kern in svm_kernels:
            svm[o, kern] = np.array([svm_success(kern, o == "FO", n_svm, gap=gap, noise=noise, seed=int(s),
                                                 eval_episodes=eval_episodes, eval_seed=eval_seed)
                                     for s in seeds])
    checks = np.arange(int(eval_every), int(episodes) + 1, int(eval_every)) if steps is None else None
    return ParkingCondition(float(gap), float(noise), int(n_demos), runs, svm, rewards, demos, tsc, regions,
                            checks, fit_seconds, problems, setup, features, learner)


def planned_successes(cond: ParkingCondition, discount: float, eval_episodes: int, eval_seed: int) -> dict:
    """method -> real-simulator success of the optimal policy of its reward on the estimated
    model (:func:`hirl.continuous.planned_success`), for every method of ``cond`` with a problem."""
    from .continuous import planned_success

    return {m: planned_success(p, cond.setup, discount, eval_episodes, eval_seed) for m, p in cond.problems.items()}


def run_parking_sweep(settings, *, n_jobs: int = 1, **common) -> list[ParkingCondition]:
    """:func:`run_parking_condition` for every dict of ``settings`` (merged over ``common``).

    Conditions run through :func:`hirl.runner.map_tasks`: in ``n_jobs`` local processes,
    or on the dask cluster that ``$HIRL_DASK_SCHEDULER`` names; each depends only on its
    own arguments, so the results do not depend on where they ran. Q tables are dropped.
    """
    from .runner import map_tasks

    settings = list(settings)
    if not settings or not all(isinstance(s, dict) for s in settings):
        raise ValueError("settings must be a non-empty list of dicts of run_parking_condition arguments")
    return map_tasks(run_parking_condition, [{**s, "keep_q": False} for s in settings], common=common,
                     n_jobs=n_jobs)


#: purposes of a replication seed's derived seeds (:func:`hirl.streams.sub_seed` keys, as
#: :mod:`hirl.continuous` numbers them): its demonstrations (and TSC), its learner
REPLICATION_KEYS = {"demo_seed": 1, "learner_seed": 3}


def replication_seeds(seed: int) -> dict:
    """``{"demo_seed", "learner_seed"}`` of replication ``seed``: ``sub_seed(seed, key)``
    for the keys of :data:`REPLICATION_KEYS`, so a replication's demonstrations and its
    learner are independent of each other and of every other replication's."""
    from .streams import sub_seed

    seed = check_seed("seed", seed)
    return {name: sub_seed(seed, key) for name, key in REPLICATION_KEYS.items()}


def run_parking_replication(seed: int, **condition) -> ParkingCondition:
    """One full replication of the parking experiment: its own demonstrations, TSC
    segmentation, reward fits and ONE learner seed, all drawn from ``seed``.

    :func:`run_parking_condition` with ``demo_seed`` and ``seeds=[learner_seed]`` of
    :func:`replication_seeds` and the other arguments ``condition`` (``demo_seed`` and
    ``seeds`` are not among them: the replication seed sets both). The estimated model
    is not part of a replication: pass ``model`` to share one (else each estimates the
    same model, seed 0, as :func:`run_parking_condition` does).
    """
    derived = ("demo_seed", "seeds")
    given = sorted(set(condition) & set(derived))
    if given:
        raise TypeError(f"run_parking_replication derives {given} from the replication seed: do not pass them")
    s = replication_seeds(seed)
    return run_parking_condition(demo_seed=s["demo_seed"], seeds=[s["learner_seed"]], **condition)


def run_parking_replications(seeds, *, n_jobs: int = 1, **condition) -> list[ParkingCondition]:
    """:func:`run_parking_replication` for every replication seed of ``seeds``, through
    :func:`hirl.runner.map_tasks` (``n_jobs`` local processes, or the dask cluster that
    ``$HIRL_DASK_SCHEDULER`` names). Each replication depends only on its own seed and
    ``condition``, so the results do not depend on where or beside what they ran.
    ``keep_q`` defaults to False (the learners' final tables are dropped). Returns one
    :class:`ParkingCondition` per seed, in the order of ``seeds``.
    """
    from .runner import map_tasks

    seeds = check_seeds("seeds", seeds)
    if len(set(seeds.tolist())) != seeds.size:
        raise ValueError(f"replication seeds must be distinct (a repeated seed is the same replication): {seeds.tolist()}")
    if "demo_seed" in condition or "seeds" in condition:
        raise TypeError("the replication seeds set each replication's demo_seed and learner seed: do not pass them")
    condition.setdefault("keep_q", False)
    return map_tasks(run_parking_replication, [(int(s),) for s in seeds], common=condition, n_jobs=n_jobs)


def svm_success(kernel: str, observe_velocity: bool, n_demos: int, *, gap: float = GAP, noise: float = NOISE,
                seed: int = 0, eval_episodes: int = 100, eval_seed: int = 2016, init_sigma: float = 0.0,
                obstacle_sigma: float = 0.0) -> float:
    """Success rate of direct policy learning (``SVC``) from ``demonstrate(n_demos, 1000 + seed)``.

    The policy maps the car's (x, y, theta[, v]) to an action and is rolled out in a
    simulator with the same gap and noise (and, for Fig. 6, perturbed poses).
    """
    from . import continuous as HC
    from .domains.parking.env import ParkingSimulator

    sim = ParkingSimulator(gap=gap, noise=noise, init_sigma=init_sigma, obstacle_sigma=obstacle_sigma)
    policy = _svm_policy(kernel, bool(observe_velocity), int(n_demos), float(gap), float(noise), int(seed))
    return float(HC.rollout_policy(sim, policy, episodes=eval_episodes, seed=eval_seed).mean())


@functools.lru_cache(maxsize=256)
def _svm_policy(kernel, observe_velocity, n_demos, gap, noise, seed):
    # cached: Fig. 6 scores the same fitted policy under several perturbations
    from . import continuous as HC
    from .domains.parking.env import ParkingSimulator

    sim = ParkingSimulator(gap=gap, noise=noise)
    d = demonstrate(n_demos, seed=1000 + seed, gap=gap, noise=noise)
    nd = 4 if observe_velocity else 3
    return HC.svm_problem(d, lambda S: sim.coordinates(np.asarray(S))[:, :nd], kernel=kernel,
                          random_state=seed).policy
