"""The parking domain's demonstrator: a scripted controller (Fig 3).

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

The controller's kernels read the simulator's parameter vector through its public layout
(:data:`hirl.domains.parking.env.P_DT` and the rest).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ...demonstrations import Demonstration
from ...streams import episode_seeds
from ...validation import check_seed
from .env import (
    CAR_LENGTH,
    CAR_WIDTH,
    GAP,
    MAX_STEER,
    NOISE,
    OBSTACLE_LENGTH,
    OBSTACLE_WIDTH,
    P_DT,
    P_DV,
    P_KMAX,
    P_L,
    P_STEER,
    REAR_OVERHANG,
    ROOM_YMIN,
    START,
    STATE_DIM,
    WHEELBASE,
    ParkingConfig,
    draw_episode,
    step_kernel_streams,
)

__all__ = ["demonstrate", "demonstrator_actions", "PHASES"]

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
    L, dt, dv, kmax, max_steer = p[P_L], p[P_DT], p[P_DV], int(p[P_KMAX]), p[P_STEER]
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
    dvdt = p[P_DV] * p[P_DT]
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
    a = _controller(s, mem, p[P_L], p[P_DT], p[P_DV], int(p[P_KMAX]), p[P_STEER])
    return int(a), mem
