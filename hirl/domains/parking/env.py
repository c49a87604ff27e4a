"""Parallel parking between two parked cars (paper Sec. VI-B; Figs 1, 3-6).

Three views of one simulation, all driven by the same compiled kernel
(:func:`_step_one`), so they agree bit for bit:

- :class:`ParkingEnv`, a gymnasium environment (``hirl/Parking-v0``, and
  ``hirl/ParkingPO-v0`` which hides the speed);
- :class:`ParkingVectorEnv`, a :class:`gymnasium.vector.VectorEnv` stepping many
  cars as arrays, equal step for step to N seeded :class:`ParkingEnv`;
- :class:`ParkingSimulator` and :func:`step_batch`, stateless array functions for
  learners' tight loops and for estimating tabular models (:mod:`hirl.discretize`).

Every car state is a float64 vector of length :data:`STATE_DIM` = 10::

    [x, y, theta, v, rear_x, rear_y, rear_theta, front_x, front_y, front_theta]

the car's rear-axle position [m], heading [rad] and signed speed [m/s], then the
centre and heading of the two obstacle cars (constant within an episode). The
obstacles travel with the state so that every car of a batch can have its own
perturbed scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import gymnasium as gym
import numba as nb
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from ...streams import next_uniform, seed_streams
from ...validation import check_array, check_real, check_reset_called, check_reset_options
from ..compiled import CompiledDomain

__all__ = [
    "ParkingEnv",
    "ParkingVectorEnv",
    "ParkingSimulator",
    "ParkingConfig",
    "step_batch",
    "noise_streams",
    "parking_domain",
    "draw_episode",
    "step_kernel_streams",
    "car_corners",
    "rectangles_intersect",
    "draw_scene",
    "draw_car",
    "ACTIONS",
    "STATE_DIM",
    "N_ACTIONS",
]

STATE_DIM = 10
N_ACTIONS = 9
#: (acceleration sign, steering sign) of each action: index = 3 * (accel + 1) + (steer + 1).
ACTIONS = np.array([[a, s] for a in (-1, 0, 1) for s in (-1, 0, 1)], dtype=np.int64)

# --- physical constants (rlpy RCCar, which the authors' code used) -----------------
ROOM_XMIN, ROOM_XMAX = -1.5, 1.5  # [m] the room is 3 m x 2 m; its walls are obstacles
ROOM_YMIN, ROOM_YMAX = -1.0, 1.0  # [m] the kerb is the wall y = ROOM_YMIN
DT = 0.3  # [s] time step
WHEELBASE = 0.3  # [m] rlpy's CAR_LENGTH "L": theta' = theta + v / L * tan(phi) * dt
CAR_LENGTH = 0.3  # [m] body length
CAR_WIDTH = 0.15  # [m] body width
REAR_OVERHANG = 0.05  # [m] body behind the rear axle (rlpy REAR_WHEEL_RELATIVE_LOC)
ACCELERATION = 0.1  # [m/s^2] per unit of the acceleration action
MAX_SPEED = 0.3  # [m/s] |v| <= MAX_SPEED
MAX_STEER = np.pi / 6  # [rad] steering angle of the steering actions +-1
NOISE_ANGLE = np.deg2rad(5.0)  # [rad] size of the random steering perturbation
NOISE = 0.1  # probability of the steering perturbation (paper)
# --- the parking scene (ours: the paper gives none of these) -----------------------
OBSTACLE_LENGTH, OBSTACLE_WIDTH = 0.3, 0.15  # [m] the parked cars are the agent's size
KERB_CLEARANCE = 0.025  # [m] between the kerb and the parked cars
SLOT_X = 0.25  # [m] x of the middle of the gap between the parked cars
SLOT_DEPTH = 0.3  # [m] parked: a car parallel to the kerb at the same centre lies this close to it
HEADING_TOLERANCE = np.deg2rad(15.0)  # [rad] parked heading within 15 degrees (paper)
GAP = 0.6  # [m] default bumper-to-bumper gap between the parked cars (2 car lengths)
START = (-1.0, -0.45, 0.0)  # [m, m, rad] nominal start: behind the rear car, in the lane
MAX_STEPS = 200  # episode cap (paper)

#: Layout of the parameter vector of the kernels (floats, so one array carries them): public,
#: because the vector is the kernel's interface (the demonstrator's kernels read it too).
P_DT, P_L, P_DV, P_KMAX, P_STEER, P_NOISE_ANGLE, P_NOISE = range(7)
P_HALF_LEN, P_HALF_WID, P_OFFSET, P_OBS_HALF_LEN, P_OBS_HALF_WID = range(7, 12)
P_XMIN, P_XMAX, P_YMIN, P_YMAX, P_SLOT_Y, P_HEAD_TOL = range(12, 18)
P_TAN = 18  # 9 entries: tan(steer * MAX_STEER + perturbation), steer and perturbation in (-1, 0, 1)
N_PARAMS = 27


def _check_sigma(name, value):
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a non-negative finite number, got {value}")
    return value


@dataclass(frozen=True)
class ParkingConfig:
    """The episode distribution of the parking task, validated.

    Parameters
    ----------
    gap : float
        Bumper-to-bumper distance between the two parked cars [m], > 0.
    noise : float in [0, 1]
        Probability that a step's steering angle gets +5 or -5 degrees (each sign
        with probability ``noise / 2``).
    init_sigma : float >= 0
        Standard deviation of the start pose perturbation: ``sigma`` [m] on x and
        y and ``sigma / CAR_LENGTH`` [rad] on the heading (a rotation that moves
        the car's ends by about ``sigma``).
    obstacle_sigma : float >= 0
        The same for the pose of each parked car (``sigma / OBSTACLE_LENGTH`` on
        its heading).
    max_steps : int
        Episode cap (truncation).
    start : (x, y, theta)
        Nominal start pose of the rear axle [m, m, rad] (default :data:`START`).
    """

    gap: float = GAP
    noise: float = NOISE
    init_sigma: float = 0.0
    obstacle_sigma: float = 0.0
    max_steps: int = MAX_STEPS
    start: tuple = START

    def __post_init__(self):
        gap = float(self.gap)
        if not np.isfinite(gap) or gap <= 0:
            raise ValueError(f"gap must be a positive distance in metres, got {self.gap}")
        if gap > ROOM_XMAX - ROOM_XMIN - 2 * OBSTACLE_LENGTH:
            raise ValueError(f"gap {gap} m does not fit two parked cars in the {ROOM_XMAX - ROOM_XMIN} m room")
        noise = float(self.noise)
        if not (0.0 <= noise <= 1.0):
            raise ValueError(f"noise must be a probability in [0, 1], got {self.noise}")
        ms = self.max_steps
        if isinstance(ms, bool) or int(ms) != ms or ms < 1:
            raise ValueError(f"max_steps must be a positive integer, got {ms!r}")
        object.__setattr__(self, "gap", gap)
        object.__setattr__(self, "noise", noise)
        object.__setattr__(self, "init_sigma", _check_sigma("init_sigma", self.init_sigma))
        object.__setattr__(self, "obstacle_sigma", _check_sigma("obstacle_sigma", self.obstacle_sigma))
        object.__setattr__(self, "max_steps", int(ms))
        st = tuple(float(v) for v in np.asarray(self.start, dtype=np.float64).ravel())
        if len(st) != 3 or not np.all(np.isfinite(st)):
            raise ValueError(f"start must be a finite pose (x, y, theta), got {self.start!r}")
        object.__setattr__(self, "start", st)

    def params(self) -> np.ndarray:
        """The kernels' parameter vector (physics, scene and noise), float64 (18,)."""
        p = np.zeros(N_PARAMS)
        p[P_DT], p[P_L] = DT, WHEELBASE
        p[P_DV] = ACCELERATION * DT
        p[P_KMAX] = round(MAX_SPEED / (ACCELERATION * DT))
        p[P_STEER], p[P_NOISE_ANGLE], p[P_NOISE] = MAX_STEER, NOISE_ANGLE, self.noise
        p[P_HALF_LEN], p[P_HALF_WID] = CAR_LENGTH / 2, CAR_WIDTH / 2
        p[P_OFFSET] = CAR_LENGTH / 2 - REAR_OVERHANG
        p[P_OBS_HALF_LEN], p[P_OBS_HALF_WID] = OBSTACLE_LENGTH / 2, OBSTACLE_WIDTH / 2
        p[P_XMIN], p[P_XMAX], p[P_YMIN], p[P_YMAX] = ROOM_XMIN, ROOM_XMAX, ROOM_YMIN, ROOM_YMAX
        p[P_SLOT_Y] = ROOM_YMIN + SLOT_DEPTH
        p[P_HEAD_TOL] = HEADING_TOLERANCE
        # the steering angle takes 9 values: tabulate their tangents once
        for i, st in enumerate((-1, 0, 1)):
            for j, d in enumerate((-1, 0, 1)):
                p[P_TAN + 3 * i + j] = np.tan(st * MAX_STEER + d * NOISE_ANGLE)
        return p

    def nominal_obstacles(self) -> np.ndarray:
        """(2, 3) centre x, y [m] and heading [rad] of the rear and front parked cars."""
        y = ROOM_YMIN + KERB_CLEARANCE + OBSTACLE_WIDTH / 2
        half = self.gap / 2 + OBSTACLE_LENGTH / 2
        return np.array([[SLOT_X - half, y, 0.0], [SLOT_X + half, y, 0.0]])

    def nominal_state(self) -> np.ndarray:
        """(10,) the unperturbed start state: car at ``start`` at rest, nominal obstacles."""
        s = np.zeros(STATE_DIM)
        s[:3] = self.start
        s[4:] = self.nominal_obstacles().ravel()
        return s

    @cached_property
    def _reset_arrays(self):
        si, so = self.init_sigma, self.obstacle_sigma
        scale = np.array([si, si, si / CAR_LENGTH] + [so, so, so / OBSTACLE_LENGTH] * 2)
        return self.nominal_state(), scale

    def perturb(self, z: np.ndarray) -> np.ndarray:
        """Start states (n, 10) from standard normal draws ``z`` (n, 9).

        ``z[:, :3]`` perturb the car's (x, y, theta), ``z[:, 3:9]`` the rear then
        front obstacle's (x, y, theta). The draws are taken whatever the sigmas,
        so one seed gives the same start pose with and without obstacle noise.
        """
        z = np.asarray(z, dtype=np.float64)
        if z.ndim != 2 or z.shape[1] != 9:
            raise ValueError(f"perturbation draws must have shape (n, 9), got {z.shape}")
        nominal, scale = self._reset_arrays
        s = np.tile(nominal, (z.shape[0], 1))
        s[:, :3] += z[:, :3] * scale[:3]
        s[:, 4:] += z[:, 3:] * scale[3:]
        for j in (2, 6, 9):
            s[:, j] = _wrap_np(s[:, j])
        return s


def _wrap_np(t):
    return t - 2 * np.pi * np.floor((t + np.pi) / (2 * np.pi))


def draw_episode(rng: np.random.Generator, config: ParkingConfig):
    """The random draws of one reset: start state (10,) and the noise stream key.

    Single and vector environments both reset through this function, in this
    order, which is what makes them agree under the same seeds.
    """
    z = rng.standard_normal(9)
    key = rng.integers(0, 2**64, dtype=np.uint64)
    nominal, scale = config._reset_arrays
    s = nominal.copy()
    s[:3] += z[:3] * scale[:3]
    s[4:] += z[3:] * scale[3:]
    for j in (2, 6, 9):
        s[j] = s[j] - 2 * np.pi * np.floor((s[j] + np.pi) / (2 * np.pi))
    return s, np.uint64(key)


# --- random numbers: one splitmix64 stream per car ---------------------------------

_next_uniform = next_uniform  # the package's splitmix64 stream (hirl.streams)


def noise_streams(seeds) -> np.ndarray:
    """Per-car noise streams (uint64 splitmix64 states) from integer seeds.

    A stream yields one uniform number per step; car i's noise depends only on
    its own stream, so a car's trajectory does not depend on the batch around it.
    """
    seeds = np.atleast_1d(np.asarray(seeds))
    if seeds.dtype.kind not in "iu":
        raise ValueError("noise stream seeds must be integers")
    return seed_streams(seeds)


# --- geometry ----------------------------------------------------------------------

@nb.njit(cache=True, inline="always")
def _boxes_intersect(ax, ay, ac, as_, ahl, ahw, bx, by, bc, bs, bhl, bhw):
    """Separating-axis test of two closed rectangles (centre, cos, sin, half sizes).

    Two convex polygons are disjoint iff some edge normal separates them; a
    rectangle has two. Touching (zero gap on every axis) counts as intersecting.
    """
    dx = bx - ax
    dy = by - ay
    # axes of A: (ac, as_), (-as_, ac)
    for k in range(4):
        if k == 0:
            nx, ny = ac, as_
        elif k == 1:
            nx, ny = -as_, ac
        elif k == 2:
            nx, ny = bc, bs
        else:
            nx, ny = -bs, bc
        ra = ahl * abs(ac * nx + as_ * ny) + ahw * abs(-as_ * nx + ac * ny)
        rb = bhl * abs(bc * nx + bs * ny) + bhw * abs(-bs * nx + bc * ny)
        if abs(dx * nx + dy * ny) > ra + rb:
            return False
    return True


@nb.njit(cache=True, inline="always")
def _wrap(t):
    return t - 2.0 * np.pi * np.floor((t + np.pi) / (2.0 * np.pi))


@nb.njit(cache=True)
def _collides(s, p):
    """Whether the car of state ``s`` (10,) touches a wall or a parked car."""
    c, sn = np.cos(s[2]), np.sin(s[2])
    hl, hw, off = p[P_HALF_LEN], p[P_HALF_WID], p[P_OFFSET]
    cx, cy = s[0] + off * c, s[1] + off * sn
    ex = hl * abs(c) + hw * abs(sn)
    ey = hl * abs(sn) + hw * abs(c)
    if cx - ex <= p[P_XMIN] or cx + ex >= p[P_XMAX] or cy - ey <= p[P_YMIN] or cy + ey >= p[P_YMAX]:
        return True
    # Bounding circles first: most states are far from both parked cars, and
    # the exact test costs two more cosines and sines.
    reach = np.sqrt(hl * hl + hw * hw) + np.sqrt(p[P_OBS_HALF_LEN] ** 2 + p[P_OBS_HALF_WID] ** 2)
    for j in range(2):
        ox, oy, ot = s[4 + 3 * j], s[5 + 3 * j], s[6 + 3 * j]
        if (ox - cx) ** 2 + (oy - cy) ** 2 > reach * reach:
            continue
        if _boxes_intersect(cx, cy, c, sn, hl, hw, ox, oy, np.cos(ot), np.sin(ot),
                            p[P_OBS_HALF_LEN], p[P_OBS_HALF_WID]):
            return True
    return False


@nb.njit(cache=True)
def _in_slot(s, p):
    """Whether the car's body centre is where a car parallel to the kerb fits the slot.

    The slot: between the parked cars' axis-aligned bounding boxes, within
    SLOT_DEPTH of the kerb. A centre box (not the rotated body) keeps the test
    a box in the (x, y) of the centre, which a grid can align with.
    """
    c, sn = np.cos(s[2]), np.sin(s[2])
    hl, hw, off = p[P_HALF_LEN], p[P_HALF_WID], p[P_OFFSET]
    cx, cy = s[0] + off * c, s[1] + off * sn
    ohl, ohw = p[P_OBS_HALF_LEN], p[P_OBS_HALF_WID]
    rear_hi = s[4] + ohl * abs(np.cos(s[6])) + ohw * abs(np.sin(s[6]))
    front_lo = s[7] - ohl * abs(np.cos(s[9])) - ohw * abs(np.sin(s[9]))
    return cx - hl >= rear_hi and cx + hl <= front_lo and cy + hw <= p[P_SLOT_Y]


# --- dynamics ----------------------------------------------------------------------

@nb.njit(cache=True)
def _step_one(s, a, u, p, out):
    """One step of one car; returns 0 running, 1 parked, 2 crashed; writes ``out``.

    ``u`` in [0, 1) decides the steering perturbation: -NOISE_ANGLE if
    u < noise / 2, +NOISE_ANGLE if noise / 2 <= u < noise, none otherwise.
    """
    accel = a // 3 - 1
    steer = a % 3  # 0, 1, 2 = right, straight, left
    d = 1
    if u < 0.5 * p[P_NOISE]:
        d = 0  # -NOISE_ANGLE
    elif u < p[P_NOISE]:
        d = 2  # +NOISE_ANGLE
    tan_phi = p[P_TAN + 3 * steer + d]
    x, y, th, v = s[0], s[1], s[2], s[3]
    dt = p[P_DT]
    # Explicit Euler on the kinematic bicycle (rear-axle reference), as rlpy RCCar:
    # position and heading move with the speed held during the step.
    out[0] = x + v * np.cos(th) * dt
    out[1] = y + v * np.sin(th) * dt
    out[2] = _wrap(th + v / p[P_L] * tan_phi * dt)
    # The speed lives on a grid of ACCELERATION * DT steps; keeping it there
    # exactly (an integer level times the step) makes "stopped" mean v == 0.
    kmax = p[P_KMAX]
    level0 = np.round(v / p[P_DV])
    level = level0 + accel
    if level > kmax:
        level = kmax
    elif level < -kmax:
        level = -kmax
    out[3] = level * p[P_DV]
    for j in range(4, 10):
        out[j] = s[j]
    if _collides(out, p):
        # The reference point may be past a wall only on a crash; keep the
        # terminal observation inside the room, as rlpy bounds x and y.
        out[0] = min(max(out[0], p[P_XMIN]), p[P_XMAX])
        out[1] = min(max(out[1], p[P_YMIN]), p[P_YMAX])
        return 2
    # Parked = brought to a stop in the slot: moving before the step, at rest
    # after it. (A car already at rest does not move, so it cannot arrive.)
    if level == 0 and level0 != 0 and abs(out[2]) <= p[P_HEAD_TOL] and _in_slot(out, p):
        return 1
    return 0


@nb.njit(cache=True)
def _step_kernel(state, actions, u, p, out, status):
    for i in range(state.shape[0]):
        status[i] = _step_one(state[i], actions[i], u[i], p, out[i])


@nb.njit(cache=True)
def step_kernel_streams(state, actions, streams, p, out, status, u):
    for i in range(state.shape[0]):
        u[i] = _next_uniform(streams, i)
        status[i] = _step_one(state[i], actions[i], u[i], p, out[i])


@nb.njit(cache=True)
def _collides_kernel(state, p, out):
    for i in range(state.shape[0]):
        out[i] = _collides(state[i], p)


def _as_state(state) -> np.ndarray:
    s = np.ascontiguousarray(state, dtype=np.float64)
    if s.ndim != 2 or s.shape[1] != STATE_DIM:
        raise ValueError(f"parking states must have shape (n, {STATE_DIM}), got {np.shape(state)}")
    return s


def _as_actions(actions, n) -> np.ndarray:
    a = np.asarray(actions)
    if a.dtype.kind not in "iu":
        raise ValueError("actions must be integers in [0, 9)")
    a = np.ascontiguousarray(np.broadcast_to(a, (n,)), dtype=np.int64)
    if n and (a.min() < 0 or a.max() >= N_ACTIONS):
        raise ValueError(f"actions must lie in [0, {N_ACTIONS}), got range [{a.min()}, {a.max()}]")
    return a


@lru_cache(maxsize=64)
def _default_params_cached(noise: float) -> np.ndarray:
    p = ParkingConfig(noise=noise).params()
    p.flags.writeable = False
    return p


def _default_params(noise: float) -> np.ndarray:
    return _default_params_cached(noise)


def step_batch(state, actions, rng, *, noise: float = NOISE, params=None):
    """Step many cars at once.

    Parameters
    ----------
    state : (n, 10) float array (see the module docstring for the layout).
    actions : (n,) ints in [0, 9), or one int for every car.
    rng : ``numpy.random.Generator`` (one ``rng.random(n)`` per call) or a uint64
        array (n,) of per-car streams from :func:`noise_streams`, advanced in place.
        Either way car i uses one uniform number ``u_i`` per step: steering
        -5 degrees if ``u_i < noise / 2``, +5 degrees if ``u_i < noise``.
    noise : probability of the steering perturbation (ignored if ``params`` given).
    params : optional kernel parameter vector (:meth:`ParkingConfig.params`).

    Returns
    -------
    next_state (n, 10), parked (n,) bool, crashed (n,) bool. A parked or crashed
    car has ended its episode; stepping it further is allowed but meaningless.
    """
    s = _as_state(state)
    n = s.shape[0]
    a = _as_actions(actions, n)
    if params is None:
        p = _default_params(check_real("noise", noise, low=0.0, high=1.0))
    else:
        # the compiled kernel reads these by position: a short vector reads garbage
        p = check_array("params", params, shape=(N_PARAMS,))
    out = np.empty_like(s)
    status = np.empty(n, dtype=np.int8)
    if isinstance(rng, np.random.Generator):
        _step_kernel(s, a, rng.random(n), p, out, status)
    else:
        streams = rng
        if not (isinstance(streams, np.ndarray) and streams.dtype == np.uint64 and streams.shape == (n,)):
            raise ValueError(
                f"rng must be a numpy Generator or a uint64 array of {n} noise streams (noise_streams)"
            )
        step_kernel_streams(s, a, streams, p, out, status, np.empty(n))
    return out, status == 1, status == 2


def car_corners(state) -> np.ndarray:
    """Corners (..., 4, 2) of the car body: front-left, front-right, rear-right, rear-left."""
    s = np.asarray(state, dtype=np.float64)
    x, y, th = s[..., 0], s[..., 1], s[..., 2]
    c, sn = np.cos(th), np.sin(th)
    lon = np.array([CAR_LENGTH - REAR_OVERHANG, CAR_LENGTH - REAR_OVERHANG, -REAR_OVERHANG, -REAR_OVERHANG])
    lat = np.array([CAR_WIDTH / 2, -CAR_WIDTH / 2, -CAR_WIDTH / 2, CAR_WIDTH / 2])
    cx = x[..., None] + lon * c[..., None] - lat * sn[..., None]
    cy = y[..., None] + lon * sn[..., None] + lat * c[..., None]
    return np.stack([cx, cy], axis=-1)


def _box_corners(cx, cy, th, length, width):
    c, sn = np.cos(th), np.sin(th)
    lon = np.array([1, 1, -1, -1]) * length / 2
    lat = np.array([1, -1, -1, 1]) * width / 2
    return np.stack([cx + lon * c - lat * sn, cy + lon * sn + lat * c], axis=-1)


def rectangles_intersect(a, b) -> bool:
    """Exact test of two closed rectangles ``(cx, cy, theta, length, width)``.

    The separating-axis test the simulator uses; touching counts as intersecting.
    """
    ax, ay, at, al, aw = (float(v) for v in a)
    bx, by, bt, bl, bw = (float(v) for v in b)
    return bool(_boxes_intersect(ax, ay, np.cos(at), np.sin(at), al / 2, aw / 2,
                                 bx, by, np.cos(bt), np.sin(bt), bl / 2, bw / 2))


class ParkingSimulator:
    """Stateless batched parking task for learners, model estimation and evaluation.

    Follows the batch-domain protocol of :mod:`hirl.discretize`: ``reset_batch``,
    ``step_batch``, ``coordinates``, ``from_coordinates``, ``valid``. Arguments
    as :class:`ParkingConfig`; ``observe_velocity=False`` makes :meth:`observe`
    drop the speed.
    """

    n_actions = N_ACTIONS
    #: names of :meth:`coordinates` (body centre [m], heading [rad], speed [m/s])
    coordinate_names = ("x_centre", "y_centre", "theta", "v")

    def __init__(self, gap: float = GAP, noise: float = NOISE, init_sigma: float = 0.0,
                 obstacle_sigma: float = 0.0, max_steps: int = MAX_STEPS,
                 observe_velocity: bool = True, start=START):
        self.config = ParkingConfig(gap, noise, init_sigma, obstacle_sigma, max_steps, start)
        self.observe_velocity = bool(observe_velocity)
        self._params = self.config.params()

    @property
    def max_steps(self) -> int:
        return self.config.max_steps

    @property
    def params(self) -> np.ndarray:
        return self._params.copy()

    def reset_batch(self, n: int, rng) -> np.ndarray:
        """(n, 10) start states drawn from ``rng`` (a Generator or seed), vectorized.

        (The vector environment instead draws each car from its own seeded
        generator to match single environments; both have the same distribution.)
        """
        rng = np.random.default_rng(rng)
        return self.config.perturb(rng.standard_normal((int(n), 9)))

    def step_batch(self, state, actions, rng):
        """:func:`step_batch` with this task's noise: ``(next_state, parked, crashed)``."""
        return step_batch(state, actions, rng, params=self._params)

    @staticmethod
    def noise_streams(seeds) -> np.ndarray:
        """Per-car noise streams for :meth:`step_batch` (see :func:`noise_streams`)."""
        return noise_streams(seeds)

    def coordinates(self, state) -> np.ndarray:
        """(n, 4) what the discretizer sees: the body centre (x_c, y_c) [m], theta, v.

        The centre rather than the rear axle, because the parking test is a box
        in the centre's position (a grid can then align with it).
        """
        s = np.asarray(state, dtype=np.float64)
        off = CAR_LENGTH / 2 - REAR_OVERHANG
        out = s[:, :4].copy()
        out[:, 0] += off * np.cos(s[:, 2])
        out[:, 1] += off * np.sin(s[:, 2])
        return out

    def from_coordinates(self, X) -> np.ndarray:
        """States (n, 10) with body-centre coordinates ``X`` (n, 4), nominal obstacles.

        Speeds are rounded to the speed grid the dynamics live on.
        """
        X = np.asarray(X, dtype=np.float64)
        s = np.tile(self.config.nominal_state(), (X.shape[0], 1))
        off = CAR_LENGTH / 2 - REAR_OVERHANG
        s[:, 0] = X[:, 0] - off * np.cos(X[:, 2])
        s[:, 1] = X[:, 1] - off * np.sin(X[:, 2])
        s[:, 2] = _wrap_np(X[:, 2])
        dv = ACCELERATION * DT
        s[:, 3] = np.clip(np.round(X[:, 3] / dv), -self._params[P_KMAX], self._params[P_KMAX]) * dv
        return s

    def valid(self, state) -> np.ndarray:
        """(n,) True where the car touches neither a wall nor a parked car."""
        s = _as_state(state)
        out = np.empty(s.shape[0], dtype=np.bool_)
        _collides_kernel(s, self._params, out)
        return ~out

    def observe(self, state) -> np.ndarray:
        """Observations (n, 4) = (x, y, theta, v), or (n, 3) without the speed."""
        s = np.asarray(state)
        return s[:, :4].copy() if self.observe_velocity else s[:, :3].copy()


# --- gymnasium environments --------------------------------------------------------

def _observation_space(observe_velocity: bool) -> spaces.Box:
    low = np.array([ROOM_XMIN, ROOM_YMIN, -np.pi, -MAX_SPEED])
    high = np.array([ROOM_XMAX, ROOM_YMAX, np.pi, MAX_SPEED])
    k = 4 if observe_velocity else 3
    return spaces.Box(low[:k], high[:k], dtype=np.float64)


class ParkingEnv(gym.Env):
    """
    ## Description
    Parallel parking (Krishnan et al. 2016, Sec. VI-B). A car with non-holonomic
    (kinematic bicycle) dynamics starts in the lane behind two cars parked along
    the kerb and must stop in the gap between them, heading along the kerb. The
    natural solution has two steps, *pulling up* beside the front car and
    *backing in*, which is what makes the task long-horizon with a delayed reward.

    The dynamics are rlpy's ``RCCar`` (used by the authors): with rear-axle
    position (x, y), heading theta, speed v, steering angle phi and acceleration
    a, explicit Euler with ``dt = 0.3 s``::

        x' = x + v cos(theta) dt          theta' = wrap(theta + v / L tan(phi) dt)
        y' = y + v sin(theta) dt          v'     = clip(v + a dt, -0.3, 0.3)

    with ``L = 0.3 m``. ``a dt`` is a multiple of 0.03 m/s, so the speed takes
    the 21 values ``k * 0.03 m/s``, k = -10..10, and is kept exactly on them.
    The room is 3 m x 2 m (x in [-1.5, 1.5], y in [-1, 1]); the kerb is the
    wall y = -1. The car body is rlpy's 0.3 m x 0.15 m rectangle, from 0.05 m
    behind the rear axle to 0.25 m in front of it; the parked cars have the
    same size. The minimum turning radius of the rear axle is
    0.3 / tan(30 deg) = 0.52 m, so a one-manoeuvre back-in needs a gap of
    about 0.52 m; the default gap is 0.6 m (two car lengths). With the
    paper's 15 degree tolerance, an angled forward entry is possible too: the
    two-step solution (pull up, back in) is the demonstrators', not the only one.

    ## Action Space
    ``Discrete(9)``: action ``i`` = acceleration ``i // 3 - 1`` times 0.1 m/s^2
    and steering ``i % 3 - 1`` times 30 degrees (positive = left, i.e. heading
    increasing when driving forward).

    | Num | Acceleration [m/s^2] | Steering [deg] |
    |-----|-----|-----|
    | 0 | -0.1 | -30 |
    | 1 | -0.1 | 0 |
    | 2 | -0.1 | +30 |
    | 3 | 0 | -30 |
    | 4 | 0 | 0 |
    | 5 | 0 | +30 |
    | 6 | +0.1 | -30 |
    | 7 | +0.1 | 0 |
    | 8 | +0.1 | +30 |

    At every step, with probability ``noise`` the steering angle gets -5 or +5
    degrees (each with probability ``noise / 2``), whatever the action.

    ## Observation Space
    ``Box`` float64 (float64 so that the speed grid and the start pose are exact):

    | Num | Observation | Min | Max |
    |-----|-----|-----|-----|
    | 0 | x of the rear axle [m] | -1.5 | 1.5 |
    | 1 | y of the rear axle [m] | -1.0 | 1.0 |
    | 2 | heading theta [rad], 0 = along the kerb, facing +x | -pi | pi |
    | 3 | speed v [m/s] (negative = reversing) | -0.3 | 0.3 |

    ``hirl/ParkingPO-v0`` (``observe_velocity=False``) observes only rows 0-2.
    The parked cars' poses are not observed; ``info["obstacles"]`` (2, 3) gives
    them (centre x, y, heading of the rear then the front car) and
    ``info["state"]`` the full 10-vector.

    ## Rewards
    1 on the step that parks the car, 0 otherwise: the return is the success
    indicator and its expectation the success probability.

    ## Starting State
    At rest at (x, y, theta) = (-1.0, -0.45, 0): in the lane, behind the rear
    parked car, facing the gap. With ``init_sigma`` > 0, N(0, init_sigma^2) [m]
    is added to x and y and N(0, (init_sigma / 0.3)^2) [rad] to theta; the
    parked cars' poses likewise with ``obstacle_sigma`` (heading sigma / 0.3).
    Nominally the parked cars lie 0.025 m from the kerb with the gap centred at
    x = 0.25 m.

    ## Episode End
    Collision and success are tested at the end of each step, exactly on the
    rotated rectangles (separating-axis test; a step moves the car at most
    0.09 m, less than any body dimension, so nothing is jumped over).

    1. Termination, reward 0 (*crashed*): the car body touches or overlaps a
       parked car or a wall (leaving the room, including over the kerb).
    2. Termination, reward 1 (*parked*): the step brings the car to a stop
       (speed nonzero before the step, exactly 0 after it: the braking step
       from +-0.03 m/s), with |heading| <= 15 degrees, and the car's body
       centre where a car parallel to the kerb would fit between the parked
       cars (their axis-aligned bounding boxes) within 0.3 m of the kerb.
       A car at rest does not move, so it cannot arrive anywhere by staying.
    3. Truncation after 200 steps (the ``TimeLimit`` added at registration).

    ## Arguments
    ``gap`` (default 0.6 m = two car lengths, > 0), ``noise`` (probability of
    the steering perturbation, in [0, 1], default 0.1), ``init_sigma`` and
    ``obstacle_sigma`` (>= 0, default 0), ``observe_velocity`` (default True),
    ``render_mode`` (None or "rgb_array"), ``start`` (nominal start pose
    (x, y, theta), default (-1.0, -0.45, 0))::

        gym.make("hirl/Parking-v0", gap=0.5, noise=0.0)
        gym.make("hirl/ParkingPO-v0")
        gym.make_vec("hirl/Parking-v0", num_envs=1000)  # ParkingVectorEnv

    ## Version History
    * v0: first version (this book).

    ## References
    * S. Krishnan, A. Garg, R. Liaw, L. Miller, F. T. Pokorny, K. Goldberg.
      HIRL: Hierarchical Inverse Reinforcement Learning for Long-Horizon Tasks
      with Delayed Rewards. arXiv:1604.06508, 2016.
    * A. Geramifard et al. RLPy: A Value-Function-Based Reinforcement Learning
      Framework for Education and Research. JMLR 16, 2015 (domain ``RCCar``).
    * S. M. LaValle. Planning Algorithms, 2006, Sec. 13.1.2 (simple car).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / DT)}  # real time

    def __init__(self, gap: float = GAP, noise: float = NOISE, init_sigma: float = 0.0,
                 obstacle_sigma: float = 0.0, observe_velocity: bool = True, render_mode=None,
                 start=START):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = ParkingConfig(gap, noise, init_sigma, obstacle_sigma, start=start)
        self.observe_velocity = bool(observe_velocity)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.observation_space = _observation_space(self.observe_velocity)
        self._params = self.config.params()
        self._state = self.config.nominal_state()[None, :]
        self._stream = np.zeros(1, dtype=np.uint64)
        self._out = np.empty_like(self._state)
        self._status = np.zeros(1, dtype=np.int8)
        self._u = np.empty(1)
        self._action = np.zeros(1, dtype=np.int64)
        self._figure = None

    @property
    def state(self) -> np.ndarray:
        """The full state (10,) (car, then obstacles)."""
        return self._state[0].copy()

    def _obs(self):
        k = 4 if self.observe_velocity else 3
        return self._state[0, :k].copy()

    def _info(self, parked=False, crashed=False, perturbation=0.0):
        return {"state": self._state[0].copy(), "obstacles": self._state[0, 4:].reshape(2, 3).copy(),
                "parked": parked, "crashed": crashed, "steering_perturbation": perturbation}

    def reset(self, *, seed=None, options=None):
        check_reset_options(type(self).__name__, options)
        super().reset(seed=seed)
        s, key = draw_episode(self.np_random, self.config)
        self._state[0] = s
        self._stream[0] = key
        self._hirl_reset_done = True
        return self._obs(), self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}; actions are integers in [0, 9)")
        check_reset_called(self)
        self._action[0] = int(action)
        step_kernel_streams(self._state, self._action, self._stream, self._params,
                             self._out, self._status, self._u)
        self._state, self._out = self._out, self._state
        status = int(self._status[0])
        p = self._params[P_NOISE]
        u = self._u[0]
        pert = -NOISE_ANGLE if u < p / 2 else (NOISE_ANGLE if u < p else 0.0)
        parked, crashed = status == 1, status == 2
        return self._obs(), float(parked), parked or crashed, False, self._info(parked, crashed, pert)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return _render_rgb(self, [self._state[0]])

    def close(self):
        self._figure = None


class ParkingVectorEnv(VectorEnv):
    """``num_envs`` parking cars stepped together as arrays.

    Equal, step for step, to ``SyncVectorEnv`` of ``num_envs`` ``ParkingEnv``
    wrapped in ``TimeLimit(max_episode_steps)``: ``reset(seed=s)`` seeds car i
    with ``s + i`` (or ``seed[i]`` for a list), each car keeps its own
    generator for the start states of its later episodes and its own noise
    stream, and the observations, rewards, terminations and truncations are
    those of the single environments.

    Autoreset (``autoreset_mode``, gymnasium's semantics):

    - ``"NextStep"`` (default): the step after a car's episode ends ignores its
      action and resets it, returning the new start observation with reward 0
      and terminated = truncated = False.
    - ``"SameStep"``: a car is reset in the step that ends its episode; the
      returned observation is the new start, and ``info["final_obs"]`` /
      ``info["_final_obs"]`` hold the last observation and its mask.
    - ``"Disabled"``: no resets; stepping a finished car raises.

    Truncation happens when a car has taken ``max_episode_steps`` steps in its
    episode (also if it terminated on that step, as ``TimeLimit`` does).
    ``info`` holds ``"parked"`` and ``"crashed"`` (n,) bool arrays.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / DT),
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, gap: float = GAP, noise: float = NOISE, init_sigma: float = 0.0,
                 obstacle_sigma: float = 0.0, observe_velocity: bool = True,
                 max_episode_steps: int = MAX_STEPS, autoreset_mode=AutoresetMode.NEXT_STEP,
                 render_mode=None, start=START):
        if isinstance(num_envs, bool) or int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.config = ParkingConfig(gap, noise, init_sigma, obstacle_sigma, max_episode_steps, start)
        self.observe_velocity = bool(observe_velocity)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = dict(self.metadata, autoreset_mode=self.autoreset_mode)
        self.render_mode = render_mode
        self.single_action_space = spaces.Discrete(N_ACTIONS)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, N_ACTIONS))
        self.single_observation_space = _observation_space(self.observe_velocity)
        k = self.single_observation_space.shape[0]
        self.observation_space = spaces.Box(
            np.tile(self.single_observation_space.low, (self.num_envs, 1)),
            np.tile(self.single_observation_space.high, (self.num_envs, 1)),
            shape=(self.num_envs, k), dtype=np.float64,
        )
        self._params = self.config.params()
        n = self.num_envs
        self._state = np.tile(self.config.nominal_state(), (n, 1))
        self._next = np.empty_like(self._state)
        self._streams = np.zeros(n, dtype=np.uint64)
        self._u = np.empty(n)
        self._status = np.zeros(n, dtype=np.int8)
        self._elapsed = np.zeros(n, dtype=np.int64)
        self._done = np.zeros(n, dtype=bool)
        self._rngs: list[np.random.Generator | None] = [None] * n

    @property
    def states(self) -> np.ndarray:
        """The full states (num_envs, 10)."""
        return self._state.copy()

    def _obs(self):
        k = 4 if self.observe_velocity else 3
        return self._state[:, :k].copy()

    def _reset_car(self, i):
        s, key = draw_episode(self._rngs[i], self.config)
        self._state[i] = s
        self._streams[i] = key
        self._elapsed[i] = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"a list of seeds must have num_envs={n} entries, got {len(seeds)}")
        options = check_reset_options(type(self).__name__, options, allowed=("reset_mask",)) or None
        mask = np.ones(n, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (n,):
                raise ValueError(f"options['reset_mask'] must have shape ({n},)")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            self._reset_car(i)
        self._done[mask] = False
        self._hirl_reset_done = True
        return self._obs(), {}

    def step(self, actions):
        check_reset_called(self)
        n = self.num_envs
        a = _as_actions(actions, n)
        mode = self.autoreset_mode
        resetting = self._done.copy() if mode == AutoresetMode.NEXT_STEP else np.zeros(n, dtype=bool)
        if mode == AutoresetMode.DISABLED and self._done.any():
            raise RuntimeError("stepping a finished car with autoreset disabled; reset it first")
        # Every car is stepped; a car being reset then gets a new start state
        # and a new noise stream, so what the step did to it does not matter.
        live = ~resetting
        step_kernel_streams(self._state, a, self._streams, self._params, self._next, self._status, self._u)
        self._state, self._next = self._next, self._state
        self._elapsed[live] += 1
        parked = (self._status == 1) & live
        crashed = (self._status == 2) & live
        terminated = parked | crashed
        truncated = live & (self._elapsed >= self.config.max_steps)
        reward = parked.astype(np.float64)
        for i in np.flatnonzero(resetting):
            self._reset_car(i)
        done = terminated | truncated
        info = {"parked": parked, "crashed": crashed}
        if mode == AutoresetMode.SAME_STEP and done.any():
            info["final_obs"] = np.where(done[:, None], self._obs(), np.nan)
            info["_final_obs"] = done.copy()
            for i in np.flatnonzero(done):
                self._reset_car(i)
            self._done[:] = False
        else:
            self._done = done
        return self._obs(), reward, terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return tuple(_render_rgb(self, [s]) for s in self._state)


# --- drawing -----------------------------------------------------------------------

def draw_car(ax, state, *, color="tab:blue", alpha=0.8, label=None, arrow=True, zorder=3):
    """Draw the car body at ``state`` (>= 3 entries: x, y, theta) on a matplotlib Axes."""
    from matplotlib.patches import Polygon

    s = np.asarray(state, dtype=np.float64)
    poly = Polygon(car_corners(s), closed=True, facecolor=color, edgecolor="black",
                   linewidth=0.6, alpha=alpha, label=label, zorder=zorder)
    ax.add_patch(poly)
    if arrow:
        c, sn = np.cos(s[2]), np.sin(s[2])
        ax.plot([s[0], s[0] + 0.2 * c], [s[1], s[1] + 0.2 * sn], color="black",
                linewidth=0.6, zorder=zorder + 1)
    return poly


def draw_scene(ax, obstacles=None, *, gap: float = GAP, slot: bool = True, room: bool = True,
               start: bool = False):
    """Draw the room, the kerb, the parked cars and the target slot on ``ax``.

    ``obstacles`` (2, 3) or a full state (10,) gives the parked cars' poses
    (default: the nominal ones for ``gap``). ``start`` also draws the nominal
    start pose. Sets equal aspect and the room's limits; returns ``ax``.
    """
    from matplotlib.patches import Polygon, Rectangle

    cfg = ParkingConfig(gap=gap)
    if obstacles is None:
        obs = cfg.nominal_obstacles()
    else:
        obs = np.asarray(obstacles, dtype=np.float64)
        obs = obs[4:].reshape(2, 3) if obs.shape == (STATE_DIM,) else obs.reshape(2, 3)
    if room:
        ax.add_patch(Rectangle((ROOM_XMIN, ROOM_YMIN), ROOM_XMAX - ROOM_XMIN, ROOM_YMAX - ROOM_YMIN,
                               fill=False, edgecolor="black", linewidth=1.0))
    ax.add_patch(Rectangle((ROOM_XMIN, ROOM_YMIN - 0.04), ROOM_XMAX - ROOM_XMIN, 0.04,
                           facecolor="0.55", edgecolor="none", zorder=1))
    ax.text(ROOM_XMAX - 0.02, ROOM_YMIN - 0.02, "kerb", ha="right", va="center", fontsize=7,
            color="white", zorder=2)
    if slot:
        ohl, ohw = OBSTACLE_LENGTH / 2, OBSTACLE_WIDTH / 2
        rear_hi = obs[0, 0] + ohl * abs(np.cos(obs[0, 2])) + ohw * abs(np.sin(obs[0, 2]))
        front_lo = obs[1, 0] - ohl * abs(np.cos(obs[1, 2])) - ohw * abs(np.sin(obs[1, 2]))
        ax.add_patch(Rectangle((rear_hi, ROOM_YMIN), max(front_lo - rear_hi, 0.0), SLOT_DEPTH,
                               facecolor="tab:green", alpha=0.18, edgecolor="tab:green",
                               linestyle="--", zorder=1))
    for o in obs:
        ax.add_patch(Polygon(_box_corners(o[0], o[1], o[2], OBSTACLE_LENGTH, OBSTACLE_WIDTH),
                             closed=True, facecolor="0.35", edgecolor="black", linewidth=0.6, zorder=2))
    if start:
        draw_car(ax, np.array(START), color="none", alpha=1.0, arrow=True)
    ax.set_xlim(ROOM_XMIN - 0.02, ROOM_XMAX + 0.02)
    ax.set_ylim(ROOM_YMIN - 0.06, ROOM_YMAX + 0.02)
    ax.set_aspect("equal")
    return ax


def _render_rgb(env, states):
    """An (H, W, 3) uint8 frame of the scene with the cars at ``states``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = getattr(env, "_figure", None)
    if fig is None:
        fig = Figure(figsize=(4.5, 3.2), dpi=100)
        FigureCanvasAgg(fig)
        env._figure = fig
    fig.clear()
    ax = fig.add_axes((0, 0, 1, 1))
    s0 = np.asarray(states[0])
    draw_scene(ax, s0[4:].reshape(2, 3), gap=env.config.gap)
    for s in states:
        draw_car(ax, s)
    ax.set_axis_off()
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()


# --- the compiled domain of the in-simulator learners -----------------------------------

@nb.njit(cache=True)
def _parking_coordinates(s, p, out):
    # body centre (x, y), heading, speed: ParkingSimulator.coordinates
    off = p[P_OFFSET]
    out[0] = s[0] + off * np.cos(s[2])
    out[1] = s[1] + off * np.sin(s[2])
    out[2] = s[2]
    out[3] = s[3]


def parking_domain(simulator):
    """The :class:`hirl.simulated_rl.CompiledDomain` of a :class:`ParkingSimulator`: the
    environment's own step kernel and the body-centre coordinates, for the learners."""
    if not isinstance(simulator, ParkingSimulator):
        raise TypeError(f"parking_domain needs a ParkingSimulator, got {type(simulator).__name__}")
    return CompiledDomain(_step_one, _parking_coordinates, simulator.params, simulator.n_actions,
                          simulator.max_steps, 4, simulator.reset_batch, simulator)
