"""Acrobot in the paper's setting (Sec. VI "Acrobot"): gymnasium's dynamics, noisy torques.

The environment of the acrobot domain, a leaf (it imports no other part of the package
than :mod:`hirl.streams`, :mod:`hirl.validation` and :mod:`hirl.domains.compiled`):

- :class:`AcrobotEnv`, gymnasium's own ``Acrobot-v1`` (subclassed, its ``step``
  and RK4 untouched) with noisy torques, a 1000-step cap and a success reward;
- :func:`step_batch` and :class:`BatchedAcrobot`, the same equations compiled
  with numba for many pendulums at once (tests check them against gymnasium
  step for step), and :func:`evaluate`, a policy's outcomes in them;
- :func:`domain_step` and :func:`domain_coordinates`, the kernels of the compiled
  domain the in-simulator learners step (one env step of one pendulum from a noise
  draw ``u`` in [0, 1), the protocol of :class:`hirl.domains.compiled.CompiledDomain`),
  on the parameter vector :func:`domain_params` lays out (:data:`P_NOISE`,
  :data:`P_TARGET`); :func:`acrobot_domain` hands them to the learners;
- :class:`AcrobotSimulator` (the batch-domain protocol of :mod:`hirl.discretize`,
  stepping through :func:`domain_step`).

The demonstrator is :mod:`hirl.domains.acrobot.expert`; the cells, features and sub-goal
regions are :mod:`hirl.domains.acrobot.features`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from gymnasium.envs.classic_control.acrobot import AcrobotEnv as _GymAcrobotEnv
from gymnasium.utils import seeding

from ...streams import next_uniform, seed_streams
from ..compiled import CompiledDomain

__all__ = [
    "AcrobotEnv",
    "AcrobotSimulator",
    "BatchedAcrobot",
    "acrobot_domain",
    "step_batch",
    "domain_step",
    "domain_coordinates",
    "domain_params",
    "P_NOISE",
    "P_TARGET",
    "noise_streams",
    "tip_height",
    "goal_distance",
    "observation",
    "evaluate",
    "render_rgb",
    "TARGET_HEIGHT",
    "TORQUES",
    "DT",
    "NOISE",
    "MAX_STEPS",
]

#: Tip height that ends the episode with success [m] (``-cos t1 - cos(t1+t2) > 1``).
TARGET_HEIGHT = 1.0
#: Default torque noise: half-width of the uniform noise added to the torque [N m].
#: The paper says only "the dynamics are noisy"; 0.2 (20% of the torque limit) is ours.
NOISE = 0.2
#: Episode cap [steps] (the paper's 1000; gymnasium's Acrobot-v1 uses 500).
MAX_STEPS = 1000

# The physical constants are read from gymnasium's class, so the compiled copy
# below uses the library's numbers (tests compare the two step for step).
_G = _GymAcrobotEnv
DT = float(_G.dt)  #: integration step of one env step [s]
_M1, _M2 = float(_G.LINK_MASS_1), float(_G.LINK_MASS_2)
_L1 = float(_G.LINK_LENGTH_1)
_LC1, _LC2 = float(_G.LINK_COM_POS_1), float(_G.LINK_COM_POS_2)
_I1 = _I2 = float(_G.LINK_MOI)
_GRAV = 9.8  # [m/s^2], a literal inside gymnasium's _dsdt
_MAX_VEL_1, _MAX_VEL_2 = float(_G.MAX_VEL_1), float(_G.MAX_VEL_2)
#: Torque of each action [N m]: 0 -> -1, 1 -> 0, 2 -> +1.
TORQUES = np.array(_G.AVAIL_TORQUE, dtype=np.float64)
_PI = math.pi


def _check_noise(noise) -> float:
    if isinstance(noise, bool) or not isinstance(noise, (int, float, np.number)) or not np.isfinite(noise):
        raise ValueError(f"noise must be a finite number in [0, 1], got {noise!r}")
    if not (0.0 <= noise <= 1.0):
        raise ValueError(f"noise must lie in [0, 1] (torque noise half-width in N m), got {noise}")
    return float(noise)


def _check_max_steps(max_steps) -> int:
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    return int(max_steps)


# --- the dynamics, compiled ---------------------------------------------------
# A line-by-line copy of gymnasium's AcrobotEnv._dsdt ("book" equations), rk4 with
# t = [0, dt], wrap() and bound(), keeping its order of floating-point operations.

@nb.njit(cache=True, inline="always")
def _dsdt(theta1, theta2, dtheta1, dtheta2, a):
    m1, m2, l1, lc1, lc2, I1, I2, g = _M1, _M2, _L1, _LC1, _LC2, _I1, _I2, _GRAV
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * math.cos(theta2)) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * math.cos(theta2)) + I2
    phi2 = m2 * lc2 * g * math.cos(theta1 + theta2 - _PI / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * dtheta2**2 * math.sin(theta2)
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * math.sin(theta2)
        + (m1 * lc1 + m2 * l1) * g * math.cos(theta1 - _PI / 2)
        + phi2
    )
    ddtheta2 = (
        a + d2 / d1 * phi1 - m2 * l1 * lc2 * dtheta1**2 * math.sin(theta2) - phi2
    ) / (m2 * lc2**2 + I2 - d2**2 / d1)
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    return dtheta1, dtheta2, ddtheta1, ddtheta2


@nb.njit(cache=True, inline="always")
def _wrap(x, m, M):
    diff = M - m
    while x > M:
        x = x - diff
    while x < m:
        x = x + diff
    return x


@nb.njit(cache=True)
def _step_one(s0, s1, s2, s3, a, dt):
    """One env step of one pendulum: RK4 over [0, dt], wrap angles, bound velocities."""
    dt2 = dt / 2.0
    k10, k11, k12, k13 = _dsdt(s0, s1, s2, s3, a)
    k20, k21, k22, k23 = _dsdt(s0 + dt2 * k10, s1 + dt2 * k11, s2 + dt2 * k12, s3 + dt2 * k13, a)
    k30, k31, k32, k33 = _dsdt(s0 + dt2 * k20, s1 + dt2 * k21, s2 + dt2 * k22, s3 + dt2 * k23, a)
    k40, k41, k42, k43 = _dsdt(s0 + dt * k30, s1 + dt * k31, s2 + dt * k32, s3 + dt * k33, a)
    c = dt / 6.0
    n0 = s0 + c * (k10 + 2 * k20 + 2 * k30 + k40)
    n1 = s1 + c * (k11 + 2 * k21 + 2 * k31 + k41)
    n2 = s2 + c * (k12 + 2 * k22 + 2 * k32 + k42)
    n3 = s3 + c * (k13 + 2 * k23 + 2 * k33 + k43)
    n0 = _wrap(n0, -_PI, _PI)
    n1 = _wrap(n1, -_PI, _PI)
    n2 = min(max(n2, -_MAX_VEL_1), _MAX_VEL_1)
    n3 = min(max(n3, -_MAX_VEL_2), _MAX_VEL_2)
    return n0, n1, n2, n3


@nb.njit(cache=True)
def _step_batch(states, torques, dt, out):
    for i in range(states.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = _step_one(
            states[i, 0], states[i, 1], states[i, 2], states[i, 3], torques[i], dt)
    return out


def step_batch(states, torques, dt: float = DT) -> np.ndarray:
    """Advance many acrobots by one env step.

    Parameters
    ----------
    states : (B, 4) array of (theta1, theta2, dtheta1, dtheta2) [rad, rad/s].
    torques : (B,) applied torques [N m], noise included (scalar broadcasts).
    dt : integration step [s] (gymnasium's 0.2).

    Returns
    -------
    (B, 4) float64 next states, equal to gymnasium's ``AcrobotEnv.step`` with the
    "book" dynamics up to floating-point rounding of ``sin``/``cos``.
    """
    s = np.ascontiguousarray(states, dtype=np.float64)
    if s.ndim != 2 or s.shape[1] != 4:
        raise ValueError(f"states must have shape (B, 4), got {np.shape(states)}")
    u = np.ascontiguousarray(np.broadcast_to(np.asarray(torques, dtype=np.float64), (s.shape[0],)))
    return _step_batch(s, u, float(dt), np.empty_like(s))


# --- the compiled domain: one pendulum, one noise draw per step -------------------
# The learners' inner loops (hirl.simulated_rl, hirl.linear_q) step a domain through
# ``step(s, a, u, params, out) -> status`` with ``u`` uniform in [0, 1); the
# simulator below steps through the same kernel, so learner, evaluator and model
# see the same dynamics bit for bit.

#: Layout of the parameter vector of :func:`domain_step` (public: the vector is the
#: kernel's interface): the torque noise half-width [N m], the bar height [m].
P_NOISE, P_TARGET = 0, 1
_TORQUES_C = np.array(_G.AVAIL_TORQUE, dtype=np.float64)  # a constant inside the kernels


def domain_params(noise: float = NOISE) -> np.ndarray:
    """The parameter vector of :func:`domain_step`: (noise half-width [N m], bar height [m])."""
    return np.array([_check_noise(noise), TARGET_HEIGHT], dtype=np.float64)


@nb.njit(cache=True)
def domain_step(s, a, u, p, out):
    """One env step of one pendulum: ``out`` = next state; returns 1 on success, else 0.

    The torque noise is ``U(-noise, noise)`` computed from ``u`` as numpy's
    ``Generator.uniform`` computes it from its double (``low + (high - low) u``),
    so ``u = rng.random()`` reproduces ``rng.uniform(-noise, noise)`` exactly.
    There is no failure outcome (status 2): an episode fails only by its cap.
    """
    noise = p[P_NOISE]
    torque = _TORQUES_C[a]
    if noise > 0.0:
        torque = torque + (-noise + (noise - -noise) * u)
    n0, n1, n2, n3 = _step_one(s[0], s[1], s[2], s[3], torque, DT)
    out[0] = n0
    out[1] = n1
    out[2] = n2
    out[3] = n3
    if -math.cos(n0) - math.cos(n1 + n0) > p[P_TARGET]:  # gymnasium's _terminal, same order
        return 1
    return 0


@nb.njit(cache=True)
def domain_coordinates(s, p, out):
    """What the learners' features and cells read: the raw state (theta1, theta2, dtheta1, dtheta2)."""
    out[0] = s[0]
    out[1] = s[1]
    out[2] = s[2]
    out[3] = s[3]


@nb.njit(cache=True)
def _domain_step_draws(S, A, U, p, out, status):
    for i in range(S.shape[0]):
        status[i] = domain_step(S[i], A[i], U[i], p, out[i])


@nb.njit(cache=True)
def _domain_step_streams(S, A, streams, p, out, status):
    for i in range(S.shape[0]):
        status[i] = domain_step(S[i], A[i], next_uniform(streams, i), p, out[i])


def noise_streams(seeds) -> np.ndarray:
    """Per-pendulum noise streams (uint64 splitmix64 states of :mod:`hirl.streams`) from integer seeds."""
    seeds = np.atleast_1d(np.asarray(seeds))
    if seeds.dtype.kind not in "iu":
        raise ValueError("noise stream seeds must be integers")
    return seed_streams(seeds)


def tip_height(states) -> np.ndarray:
    """Height of the tip above the pivot [m], ``-cos t1 - cos(t1 + t2)``; shape of ``states[..., 0]``."""
    s = np.asarray(states, dtype=np.float64)
    return -np.cos(s[..., 0]) - np.cos(s[..., 1] + s[..., 0])


def goal_distance(states) -> np.ndarray:
    """Distance of the tip below the goal line y = 1 m, ``max(0, 1 - tip height)`` [m] (the
    paper's RL baseline pays minus its square)."""
    return np.maximum(TARGET_HEIGHT - tip_height(states), 0.0)


def observation(states) -> np.ndarray:
    """Gymnasium's observation (cos t1, sin t1, cos t2, sin t2, dt1, dt2), float32, shape (..., 6)."""
    s = np.asarray(states, dtype=np.float64)
    return np.stack([np.cos(s[..., 0]), np.sin(s[..., 0]), np.cos(s[..., 1]), np.sin(s[..., 1]),
                     s[..., 2], s[..., 3]], axis=-1).astype(np.float32)


class AcrobotEnv(_GymAcrobotEnv):
    """
    ## Description
    Gymnasium's ``Acrobot-v1`` in the setting of the paper (Sec. VI, "Acrobot"): a
    two-link pendulum hangs from a fixed pivot; only the joint between the links
    is actuated, with a torque in {-1, 0, +1} N m plus noise, and the agent has
    1000 steps to raise the tip above the bar one link length above the pivot.
    The dynamics are gymnasium's own (``AcrobotEnv.step``, Sutton and Barto's
    "book" equations, RK4 with ``dt = 0.2`` s, angles wrapped to [-pi, pi],
    velocities bounded to 4 pi and 9 pi rad/s); only the noise, the reward and
    the step cap differ.

    ## Action Space
    | Num | Torque on the middle joint |
    |-----|----------------------------|
    | 0 | -1 N m |
    | 1 | 0 N m |
    | 2 | +1 N m |

    **Noise**: every step a draw from U(-noise, +noise) N m is added to the torque
    (gymnasium's ``torque_noise_max``, drawn from ``self.np_random``). The
    paper only says "the dynamics are noisy"; the default 0.2 is ours.

    ## Observation Space
    Gymnasium's ``(6,)`` float32 vector:

    | Num | Observation | Min | Max |
    |-----|-------------|-----|-----|
    | 0 | cos(theta1) | -1 | 1 |
    | 1 | sin(theta1) | -1 | 1 |
    | 2 | cos(theta2) | -1 | 1 |
    | 3 | sin(theta2) | -1 | 1 |
    | 4 | dtheta1 [rad/s] | -4 pi | 4 pi |
    | 5 | dtheta2 [rad/s] | -9 pi | 9 pi |

    ``theta1 = 0`` is link 1 hanging down; ``theta2`` is relative to link 1. The
    raw state (theta1, theta2, dtheta1, dtheta2) is ``info["state"]`` and the
    tip height ``-cos(theta1) - cos(theta1 + theta2)`` [m] is ``info["tip_height"]``.

    ## Rewards
    1 on the step the tip rises above the bar (tip height > 1 m), 0 otherwise,
    so the return is the success indicator and the expected return the success
    probability, as in the paper (gymnasium's version pays -1 per step).

    ## Starting State
    Gymnasium's: each of the four state variables uniform in [-0.1, 0.1]
    (``options={"low": ..., "high": ...}`` changes the bounds;
    ``options={"state": s}`` starts from the raw state ``s``).

    ## Episode End
    Terminated when the tip height exceeds 1 m; truncated after ``max_steps``
    steps (default 1000, the paper's; gymnasium's is 500). The cap is counted by
    the environment itself, so ``gymnasium.make`` adds no ``TimeLimit``.

    ## Arguments
    ``noise`` in [0, 1] (torque noise half-width [N m]), ``max_steps`` (positive
    int), ``render_mode`` (None or "rgb_array", drawn with numpy: pygame is not
    needed).

    ## Notes
    The authors' code rewarded ordered sub-goals on the tip height,
    :data:`hirl.domains.acrobot.features.SUBGOAL_HEIGHTS` = (0.7, 0.75, 0.8, 1.0) [m].
    :func:`step_batch` and :class:`BatchedAcrobot` are compiled copies of these dynamics
    for many pendulums at once; :func:`hirl.domains.acrobot.expert.demonstrations` is a
    swing-up demonstrator.

    ## Version History
    - v0: this version (registered as ``hirl/Acrobot-v0``).

    ## References
    - Sutton, R. S., Barto, A. G. (2018). Reinforcement Learning: An Introduction.
    - Krishnan et al. (2016). HIRL, Sec. VI "Acrobot".
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 15}

    def __init__(self, noise: float = NOISE, max_steps: int = MAX_STEPS, render_mode=None):
        noise = _check_noise(noise)
        max_steps = _check_max_steps(max_steps)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        super().__init__(render_mode=render_mode)
        self.noise = noise
        self.torque_noise_max = noise  # read by gymnasium's step()
        self.max_steps = max_steps
        self._t = 0

    def reset(self, *, seed=None, options=None):
        from ...validation import check_reset_options  # local: keeps this module's imports as they were

        options = check_reset_options(type(self).__name__, options, allowed=("state", "low", "high"))
        state = options.pop("state", None)
        super().reset(seed=seed, options=options or None)
        if state is not None:
            state = np.asarray(state, dtype=np.float64)
            if state.shape != (4,) or not np.all(np.isfinite(state)):
                raise ValueError(f"options['state'] must be 4 finite numbers, got {state!r}")
            self.state = state.copy()
        self._t = 0
        return self._get_ob(), self._info()

    def step(self, a):
        if not self.action_space.contains(a):
            raise ValueError(f"invalid action {a!r}; use 0, 1 or 2")
        if self.state is None:
            from gymnasium.error import ResetNeeded
            raise ResetNeeded("call AcrobotEnv.reset() before step()")
        obs, _, terminated, _, _ = super().step(int(a))  # gymnasium's dynamics and noise
        self._t += 1
        truncated = (not terminated) and self._t >= self.max_steps
        return obs, float(terminated), terminated, truncated, self._info()

    def _info(self):
        s = np.array(self.state, dtype=np.float64)
        t1, t2 = float(s[0]), float(s[1])
        return {"state": s, "tip_height": -math.cos(t1) - math.cos(t2 + t1)}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return render_rgb(np.asarray(self.state, dtype=np.float64))


def render_rgb(state, size: int = 250) -> np.ndarray:
    """A (size, size, 3) uint8 picture of one acrobot state: links, pivot, the bar at 1 m."""
    t1, t2 = float(state[0]), float(state[1])
    extent = _L1 + float(_G.LINK_LENGTH_2) + 0.2  # [m] half-width of the view
    px = np.linspace(-extent, extent, size)
    X, Y = np.meshgrid(px, px[::-1])  # image rows go down, y goes up
    p0 = np.array([0.0, 0.0])
    p1 = p0 + _L1 * np.array([math.sin(t1), -math.cos(t1)])
    p2 = p1 + float(_G.LINK_LENGTH_2) * np.array([math.sin(t1 + t2), -math.cos(t1 + t2)])
    img = np.full((size, size, 3), 255, dtype=np.uint8)
    img[np.abs(Y - TARGET_HEIGHT) < extent / size] = (0, 0, 0)
    for a, b in ((p0, p1), (p1, p2)):
        ab = b - a
        u = np.clip(((X - a[0]) * ab[0] + (Y - a[1]) * ab[1]) / (ab @ ab), 0.0, 1.0)
        d = np.hypot(X - a[0] - u * ab[0], Y - a[1] - u * ab[1])
        img[d < 0.08] = (0, 204, 204)
    for p in (p0, p1):
        img[np.hypot(X - p[0], Y - p[1]) < 0.1] = (204, 204, 0)
    return img


class BatchedAcrobot:
    """``n_envs`` copies of :class:`AcrobotEnv` advanced in lock step (compiled RK4).

    Same dynamics, noise, reward and cap as :class:`AcrobotEnv`, on raw states
    (theta1, theta2, dtheta1, dtheta2). A pendulum that has terminated or been
    truncated is *done*: it holds still and earns 0 until the next reset (no
    auto-reset).

    Parameters
    ----------
    n_envs : number of pendulums.
    noise : torque noise half-width [N m] in [0, 1].
    max_steps : step cap.

    Attributes (after :meth:`reset`)
    ----------
    states : (n_envs, 4) float64 current raw states.
    t : (n_envs,) steps taken; done : (n_envs,) bool; success : (n_envs,) bool.
    """

    def __init__(self, n_envs: int, noise: float = NOISE, max_steps: int = MAX_STEPS):
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
        self.n_envs = int(n_envs)
        self.noise = _check_noise(noise)
        self.max_steps = _check_max_steps(max_steps)
        self.states = None

    def reset(self, seed=None, states=None) -> np.ndarray:
        """Start a new episode for every pendulum; returns the (n_envs, 4) states.

        ``seed`` is None, an int (one generator for the whole batch) or a
        sequence of ``n_envs`` ints (one generator per pendulum: pendulum ``i``
        then draws exactly what ``AcrobotEnv.reset(seed=seed[i])`` and its
        steps draw, so it reproduces that env). ``states`` (n_envs, 4) replaces
        the random start.
        """
        n = self.n_envs
        if seed is None or np.isscalar(seed):
            self._rngs = None
            self._rng = seeding.np_random(None if seed is None else int(seed))[0]
            start = self._rng.uniform(-0.1, 0.1, size=(n, 4))
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != n:
                raise ValueError(f"seed must be an int or {n} ints, got {len(seeds)}")
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
            start = np.stack([r.uniform(-0.1, 0.1, size=(4,)) for r in self._rngs])
        # gymnasium stores its random start in float32
        start = start.astype(np.float32).astype(np.float64)
        if states is not None:
            start = np.array(states, dtype=np.float64)
            if start.shape != (n, 4) or not np.all(np.isfinite(start)):
                raise ValueError(f"states must be finite with shape ({n}, 4), got {start.shape}")
        self.states = start
        self.t = np.zeros(n, dtype=np.int64)
        self.done = np.zeros(n, dtype=bool)
        self.success = np.zeros(n, dtype=bool)
        return self.states.copy()

    def step(self, actions):
        """Apply ``actions`` (n_envs,) in {0, 1, 2}.

        Returns ``(states, reward, terminated, truncated)``; the flags are True
        only on the step where a pendulum's episode ends.
        """
        if self.states is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(actions)
        if a.shape != (self.n_envs,) or not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() > 2:
            raise ValueError(f"actions must be {self.n_envs} integers in {{0, 1, 2}}")
        torque = TORQUES[a]
        if self.noise > 0:
            if self._rngs is None:
                torque = torque + self._rng.uniform(-self.noise, self.noise, size=self.n_envs)
            else:
                live = np.flatnonzero(~self.done)
                torque = torque.copy()
                for i in live:
                    torque[i] += self._rngs[i].uniform(-self.noise, self.noise)
        nxt = step_batch(self.states, torque)
        live = ~self.done
        self.states[live] = nxt[live]
        self.t[live] += 1
        terminated = live & (tip_height(self.states) > TARGET_HEIGHT)
        truncated = live & ~terminated & (self.t >= self.max_steps)
        self.success |= terminated
        self.done |= terminated | truncated
        return self.states.copy(), terminated.astype(np.float64), terminated, truncated


def evaluate(policy, n_episodes: int, seed: int = 0, noise: float = NOISE,
             max_steps: int = MAX_STEPS) -> tuple[np.ndarray, np.ndarray]:
    """Run ``policy`` for ``n_episodes`` episodes at once (one shared generator).

    Returns ``(success, steps)``: (n_episodes,) bool and int64 steps to the end.
    """
    if seed is not None:
        from ...validation import check_seed

        check_seed("seed", seed)
    env = BatchedAcrobot(n_episodes, noise=noise, max_steps=max_steps)
    env.reset(seed=seed)
    while not env.done.all():
        env.step(np.asarray(policy(env.states), dtype=np.int64))
    return env.success.copy(), env.t.copy()


# --- the batch-domain protocol (hirl.discretize) ------------------------------

class AcrobotSimulator:
    """Stateless batched acrobot for model estimation, learning curves and evaluation.

    Follows the batch-domain protocol of :mod:`hirl.discretize`: the dynamics,
    noise, success test and step cap of :class:`AcrobotEnv`, on raw states
    (theta1, theta2, dtheta1, dtheta2) [rad, rad/s].

    - :meth:`reset_batch` draws gymnasium's start (each variable uniform in
      [-0.1, 0.1], stored in float32 as gymnasium does);
    - :meth:`step_batch` adds ``U(-noise, noise)`` N m to each torque, one draw per
      pendulum from the given generator or noise stream, and integrates with
      :func:`domain_step` (the kernel the compiled learners step);
      success = tip height above :data:`TARGET_HEIGHT`; there is no failure state
      (an episode only fails by running out of its ``max_steps``).

    With a batch of one and the env's own generator, the draws are exactly those of
    :class:`AcrobotEnv` (``reset`` draws ``uniform(-0.1, 0.1, 4)``, each ``step``
    one ``uniform(-noise, noise)``), so the simulator reproduces the env step for step.

    Parameters
    ----------
    noise : torque noise half-width [N m] in [0, 1] (default :data:`NOISE`).
    max_steps : episode cap (default 1000, the paper's).
    """

    n_actions = 3
    #: names and natural box of the coordinates (periodic angles, gymnasium's velocity bounds)
    coordinate_names = ("theta1", "theta2", "dtheta1", "dtheta2")
    coordinate_low = np.array([-_PI, -_PI, -_MAX_VEL_1, -_MAX_VEL_2])
    coordinate_high = np.array([_PI, _PI, _MAX_VEL_1, _MAX_VEL_2])
    periodic = np.array([True, True, False, False])

    def __init__(self, noise: float = NOISE, max_steps: int = MAX_STEPS):
        self.noise = _check_noise(noise)
        self.max_steps = _check_max_steps(max_steps)
        self.params = domain_params(self.noise)

    def __repr__(self):
        return f"AcrobotSimulator(noise={self.noise}, max_steps={self.max_steps})"

    def reset_batch(self, n: int, rng) -> np.ndarray:
        """(n, 4) start states drawn from ``rng`` (a Generator or a seed)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        rng = np.random.default_rng(rng)
        return rng.uniform(-0.1, 0.1, size=(int(n), 4)).astype(np.float32).astype(np.float64)

    def step_batch(self, states, actions, rng):
        """One step of every pendulum: ``(next_states (n, 4), success (n,), failure (n,))``.

        ``rng`` is a ``numpy.random.Generator`` (one ``uniform(-noise, noise)`` per
        pendulum and step, none without noise: the env's draws) or a uint64 array
        (n,) of per-pendulum streams from :meth:`noise_streams`, advanced in place
        (one uniform per step, as the compiled learners draw). Both go through
        :func:`domain_step`.
        """
        s = np.ascontiguousarray(states, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != 4:
            raise ValueError(f"states must have shape (n, 4), got {s.shape}")
        a = np.asarray(actions)
        if a.shape != (s.shape[0],) or a.dtype.kind not in "iu":
            raise ValueError(f"actions must be an integer array of shape ({s.shape[0]},)")
        if a.size and (a.min() < 0 or a.max() > 2):
            raise ValueError("actions must lie in {0, 1, 2}")
        a = np.ascontiguousarray(a, dtype=np.int64)
        n = s.shape[0]
        out = np.empty_like(s)
        status = np.empty(n, dtype=np.int8)
        if isinstance(rng, np.random.Generator):
            # rng.random(n) is the double rng.uniform(-noise, noise, n) scales (tested)
            u = rng.random(n) if self.noise > 0 else np.zeros(n)
            _domain_step_draws(s, a, u, self.params, out, status)
        else:
            if not (isinstance(rng, np.ndarray) and rng.dtype == np.uint64 and rng.shape == (n,)):
                raise ValueError(f"rng must be a numpy Generator or a uint64 array of {n} noise streams "
                                 "(noise_streams)")
            _domain_step_streams(s, a, rng, self.params, out, status)
        return out, status == 1, np.zeros(n, dtype=bool)

    @staticmethod
    def noise_streams(seeds) -> np.ndarray:
        """Per-pendulum noise streams for :meth:`step_batch` (see :func:`noise_streams`)."""
        return noise_streams(seeds)

    @staticmethod
    def coordinates(states) -> np.ndarray:
        """(n, 4) what the discretizer sees: the raw state (theta1, theta2, dtheta1, dtheta2)."""
        s = np.asarray(states, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != 4:
            raise ValueError(f"states must have shape (n, 4), got {s.shape}")
        return s.copy()

    @staticmethod
    def from_coordinates(X) -> np.ndarray:
        """States (n, 4) for points ``X`` (n, 4): angles wrapped to [-pi, pi), velocities bounded."""
        X = np.array(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != 4:
            raise ValueError(f"coordinates must have shape (n, 4), got {X.shape}")
        X[:, :2] = (X[:, :2] + _PI) % (2 * _PI) - _PI
        X[:, 2] = np.clip(X[:, 2], -_MAX_VEL_1, _MAX_VEL_1)
        X[:, 3] = np.clip(X[:, 3], -_MAX_VEL_2, _MAX_VEL_2)
        return X


def acrobot_domain(simulator) -> CompiledDomain:
    """The :class:`~hirl.domains.compiled.CompiledDomain` of an :class:`AcrobotSimulator`.

    Its step is :func:`domain_step`, the kernel the simulator itself steps through, so
    the learners, the rollout evaluators and the model estimate share the dynamics bit
    for bit; the coordinates are the raw state.
    """
    if not isinstance(simulator, AcrobotSimulator):
        raise TypeError(f"acrobot_domain needs an AcrobotSimulator, got {type(simulator).__name__}")
    return CompiledDomain(domain_step, domain_coordinates, simulator.params, simulator.n_actions,
                          simulator.max_steps, 4, simulator.reset_batch, simulator)
