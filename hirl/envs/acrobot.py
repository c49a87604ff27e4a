"""Acrobot in the paper's setting (Sec. VI "Acrobot"): gymnasium's dynamics, noisy torques.

Three things live here:

- :class:`AcrobotEnv`, gymnasium's own ``Acrobot-v1`` (subclassed, its ``step``
  and RK4 untouched) with noisy torques, a 1000-step cap and a success reward;
- :func:`step_batch` and :class:`BatchedAcrobot`, the same equations compiled
  with numba for many pendulums at once (tests check them against gymnasium
  step for step);
- :func:`swing_up_action` and :func:`demonstrations`, an energy-pumping
  demonstrator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control.acrobot import AcrobotEnv as _GymAcrobotEnv
from gymnasium.utils import seeding

__all__ = [
    "AcrobotEnv",
    "BatchedAcrobot",
    "Demonstration",
    "step_batch",
    "tip_height",
    "observation",
    "swing_up_action",
    "demonstrations",
    "SUBGOAL_HEIGHTS",
    "TARGET_HEIGHT",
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
#: Ordered tip-height sub-goals [m] used by the authors' original code (a fact
#: for the chapter's discussion of the sub-goals TSC should find; not used here).
SUBGOAL_HEIGHTS = (0.7, 0.75, 0.8, 1.0)

# The physical constants are read from gymnasium's class so that the compiled
# copy below cannot drift from the library (numba freezes them at compile time).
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
    if isinstance(noise, bool) or not np.isscalar(noise) or not np.isfinite(noise):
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


def tip_height(states) -> np.ndarray:
    """Height of the tip above the pivot [m], ``-cos t1 - cos(t1 + t2)``; shape of ``states[..., 0]``."""
    s = np.asarray(states, dtype=np.float64)
    return -np.cos(s[..., 0]) - np.cos(s[..., 1] + s[..., 0])


def observation(states) -> np.ndarray:
    """Gymnasium's observation (cos t1, sin t1, cos t2, sin t2, dt1, dt2), float32, shape (..., 6)."""
    s = np.asarray(states, dtype=np.float64)
    return np.stack([np.cos(s[..., 0]), np.sin(s[..., 0]), np.cos(s[..., 1]), np.sin(s[..., 1]),
                     s[..., 2], s[..., 3]], axis=-1).astype(np.float32)
