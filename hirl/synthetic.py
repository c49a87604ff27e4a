"""Synthetic systems whose transitions and sub-goals are known (paper Sec. III-B, App. A).

Transition State Clustering (:mod:`hirl.segmentation`) is only testable where the true
switches are known. This module generates such demonstrations from the two models the
paper describes:

- :func:`feedback_controllers` -- Appendix A. A noisy linear system
  ``x_{t+1} = A x_t + B u_t + w_t`` is driven by a *sequence* of stable linear
  state-feedback controllers ``u_t = -C_i (x_t - mu_i)``. Controller ``i`` hands over to
  controller ``i+1`` as soon as the state enters the target region
  ``rho_i = {x : (x - mu_i)^T Sigma_i^{-1} (x - mu_i) <= z_alpha^2}``. In the error
  coordinates of controller ``i`` the closed loop is ``x_hat_{t+1} = (A - B C_i) x_hat_t
  + w_t``: exactly the locally linear model of Section III-B, whose transition states
  lie in the target regions.
- :func:`switched_linear_system` -- Section III-B. ``x_{t+1} = A_i x_t + w_t`` with the
  regime ``i`` switched at known times (a fixed schedule, jittered per demonstration).

Both return a :class:`LabelledTrajectories`: ``N`` demonstrated state trajectories (a
list of arrays of shape ``(T_i, p)``, no actions), labelled with the true switch times
and the true sub-goals. It is a segmentation benchmark, not a demonstration record, and
so not one of :mod:`hirl.demonstrations`' types: those hold what a demonstrator did
(action indices, how the episode ended) for a learner, this what a segmentation
should find, for :func:`evaluate_segmentation`.

Time convention (shared with :mod:`hirl.segmentation`): a switch at time ``s`` means that
``x_s`` is the last state produced by the old regime and ``x_{s+1}`` the first one
produced by the new regime; ``x_s`` is the *transition state*. Every random draw comes
from ``numpy.random.default_rng(random_state)``, so equal arguments give bit-identical
demonstrations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy import stats

from .validation import check_array

__all__ = [
    "LabelledTrajectories",
    "feedback_controllers",
    "switched_linear_system",
    "agent",
    "point_mass",
    "lqr_gain",
    "vehicle_regimes",
    "z_alpha_for",
    "point_mass_controllers",
    "evaluate_segmentation",
    "segment_and_score",
    "SYSTEMS",
]

# Default system of feedback_controllers: a 2-D first-order (velocity-controlled) agent.
AGENT_DT = 0.1  # [s] time step
AGENT_GAIN = 1.0  # [1/s] proportional gain: closed-loop pole 1 - dt * gain = 0.9 per step
#: Default waypoints [m], visited in order from a start near the origin (a staircase).
AGENT_TARGETS = ((1.0, 0.0), (1.0, 1.0), (2.0, 1.0), (2.0, 2.0))
AGENT_REGION_STD = 0.04  # [m] std of each target region (radius z_alpha * std = 0.098 m)
AGENT_NOISE_STD = 0.005  # [m] process noise per step
AGENT_START_STD = 0.05  # [m] spread of the start position

# Second-order variant (point_mass): a 2-D double integrator, state (x, y, vx, vy).
POINT_MASS_DT = 0.1  # [s] time step
POINT_MASS_REGION_STD = (0.05, 0.05, 0.1, 0.1)  # [m, m, m/s, m/s]
POINT_MASS_NOISE_STD = (0.002, 0.002, 0.01, 0.01)  # [m, m, m/s, m/s] per step

# Default vehicle (switched_linear_system): constant-speed 2-D motion with turns.
VEHICLE_DT = 0.1  # [s] time step
VEHICLE_SPEED = 1.0  # [m/s] initial speed
VEHICLE_TURNS = (0.0, np.pi / 2, 0.0, -np.pi / 2, 0.0)  # [rad] heading change of each regime
VEHICLE_DURATIONS = (40, 30, 40, 30, 40)  # [steps] nominal length of each regime
VEHICLE_JITTER = (5, 0, 5, 0, 5)  # [steps] per-demonstration variation of each length
VEHICLE_NOISE_STD = (0.002, 0.002, 0.005, 0.005)  # [m, m, m/s, m/s] process noise per step
VEHICLE_START_STD = (0.05, 0.05, 0.02, 0.02)  # [m, m, m/s, m/s] spread of the start state


@dataclass(frozen=True, eq=False)
class LabelledTrajectories:
    """State trajectories generated with known transitions, labelled with them.

    The trajectories (``demonstrations``) are what Transition State Clustering is
    fitted to; every other attribute is the answer it should find.

    Attributes
    ----------
    demonstrations : list of N arrays of shape (T_i, p)
        The trajectories ``x_0 .. x_{T_i - 1}`` in feature space.
    switch_times : list of N int arrays of shape (m - 1,)
        For demonstration ``n``, the times ``s`` at which the regime changes: ``x_s``
        is the transition state, ``x_{s+1}`` is the first state of the next regime.
    regimes : list of N int arrays of shape (T_i,)
        ``regimes[n][t]`` is the regime that produced ``x_t`` from ``x_{t-1}``
        (``regimes[n][0] = 0``).
    subgoals : array of shape (m - 1, p)
        The true sub-goals in order: the centres ``mu_i`` of the target regions that
        end a regime (feedback controllers), or the mean transition state of each
        switch over the demonstrations (switched linear systems).
    subgoal_covariances : array of shape (m - 1, p, p) or None
        ``Sigma_i`` of the target regions (feedback controllers); None otherwise.
    z_alpha : float or None
        The Mahalanobis radius of the target regions (feedback controllers).
    targets : array of shape (m, p)
        All regime targets (feedback controllers: the last one ends the demonstration
        and is not a transition), or the regime end states (switched systems: the mean
        state at each switch and at the end).
    matrices : array of shape (m, p, p)
        The linear part ``A_i`` of every regime (``A - B C_i`` for controllers).
    step_length : float or None
        Distance (feature units) travelled per step near the switches, for systems
        without target regions: a transition detected ``k`` steps off is about
        ``k * step_length`` away from the true transition state.
    """

    demonstrations: list
    switch_times: list
    regimes: list
    subgoals: np.ndarray
    subgoal_covariances: np.ndarray | None
    z_alpha: float | None
    targets: np.ndarray
    matrices: np.ndarray
    step_length: float | None = None

    def __post_init__(self):
        # a benchmark whose answer does not fit its trajectories would score a segmentation
        # against the wrong truth without a word, so every label is checked against them
        if not isinstance(self.demonstrations, (list, tuple)) or not self.demonstrations:
            raise ValueError("demonstrations must be a non-empty list of (T_i, p) arrays")
        demos = [check_array(f"demonstrations[{n}]", x, ndim=2, min_size=1) for n, x in enumerate(self.demonstrations)]
        p = demos[0].shape[1]
        if any(x.shape[1] != p for x in demos):
            raise ValueError(f"demonstrations must share their feature dimension, got {sorted({x.shape[1] for x in demos})}")
        N = len(demos)
        if len(self.switch_times) != N or len(self.regimes) != N:
            raise ValueError(f"switch_times and regimes need one entry per demonstration ({N}), "
                             f"got {len(self.switch_times)} and {len(self.regimes)}")
        targets = check_array("targets", self.targets, ndim=2)
        m = targets.shape[0]
        if targets.shape[1] != p:
            raise ValueError(f"targets must have shape (m, {p}), got {targets.shape}")
        check_array("subgoals", self.subgoals, shape=(m - 1, p))
        check_array("matrices", self.matrices, shape=(m, p, p))
        if self.subgoal_covariances is not None:
            check_array("subgoal_covariances", self.subgoal_covariances, shape=(m - 1, p, p))
        for name in ("z_alpha", "step_length"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be None or a positive number, got {v!r}")
        for n, x in enumerate(demos):
            T = x.shape[0]
            reg = check_array(f"regimes[{n}]", self.regimes[n], shape=(T,), dtype=np.int64, low=0, high=m - 1)
            if reg[0] != 0:
                raise ValueError(f"regimes[{n}] must start in regime 0, got {reg[0]}")
            sw = check_array(f"switch_times[{n}]", self.switch_times[n], ndim=1, dtype=np.int64, low=0, high=T - 2)
            if np.any(np.diff(sw) <= 0):
                raise ValueError(f"switch_times[{n}] must increase strictly, got {sw.tolist()}")

    @property
    def n_demonstrations(self) -> int:
        return len(self.demonstrations)

    @property
    def n_features(self) -> int:
        return self.demonstrations[0].shape[1]

    def transitions(self) -> list[tuple[int, int]]:
        """The true transitions as (demonstration index, time) pairs."""
        return [(n, int(s)) for n, st in enumerate(self.switch_times) for s in st]


def z_alpha_for(alpha: float, n_features: int) -> float:
    """Mahalanobis radius of the ``1 - alpha`` region of a p-variate Gaussian.

    ``sqrt(chi2.ppf(1 - alpha, p))``: in one dimension and ``alpha = 0.05`` this is the
    1.96 of the paper's Appendix A; a point lies in the region when
    ``(x - mu)^T Sigma^{-1} (x - mu) <= z_alpha^2``.
    """
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha}")
    return float(np.sqrt(stats.chi2.ppf(1.0 - alpha, n_features)))


def point_mass(dt: float = POINT_MASS_DT, n_dims: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Discrete double integrator: state (position, velocity), control = acceleration.

    Returns ``A`` of shape (2d, 2d) and ``B`` of shape (2d, d), exact for a piecewise
    constant acceleration over each step of ``dt`` seconds.
    """
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    I, Z = np.eye(n_dims), np.zeros((n_dims, n_dims))
    A = np.block([[I, dt * I], [Z, I]])
    B = np.vstack([0.5 * dt**2 * I, dt * I])
    return A, B


def lqr_gain(A, B, Q=None, R=None) -> np.ndarray:
    """Infinite-horizon discrete LQR gain ``C`` (so ``u = -C x`` stabilises ``A - B C``).

    Defaults: ``Q`` penalises the first half of the state (positions), ``R = I``.
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    p, q = B.shape
    if Q is None:
        Q = np.diag(np.r_[np.ones(p // 2), np.zeros(p - p // 2)]) + 1e-9 * np.eye(p)
    if R is None:
        R = np.eye(q)
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    return np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)


def _rng(random_state):
    if isinstance(random_state, np.random.Generator):
        return random_state
    return np.random.default_rng(random_state)


def _is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def _check_n_demos(n_demos):
    if not _is_int(n_demos) or n_demos < 1:
        raise ValueError(f"n_demos must be a positive integer, got {n_demos!r}")


def _std_vector(name, value, p):
    v = np.asarray(value, dtype=np.float64)
    if v.ndim == 0:
        v = np.full(p, float(v))
    if v.shape != (p,):
        raise ValueError(f"{name} must be a scalar or have shape ({p},), got shape {v.shape}")
    if not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError(f"{name} must be finite and non-negative, got {v}")
    return v


def agent() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The default system of :func:`feedback_controllers`: ``(A, B, C)``.

    A 2-D agent whose control is its velocity: ``x_{t+1} = x_t + dt u_t + w_t``
    (``A = I``, ``B = dt I``) with the proportional gain ``C = AGENT_GAIN I``, so every
    closed loop is ``x_hat_{t+1} = (1 - dt * gain) x_hat_t + w_t`` (0.9 per step).
    """
    return np.eye(2), AGENT_DT * np.eye(2), AGENT_GAIN * np.eye(2)


def feedback_controllers(
    n_demos: int = 5,
    *,
    targets=None,
    region_covariances=None,
    alpha: float = 0.05,
    A=None,
    B=None,
    gains=None,
    noise_std=AGENT_NOISE_STD,
    start=None,
    start_std=AGENT_START_STD,
    max_steps_per_target: int = 500,
    random_state=None,
) -> LabelledTrajectories:
    """A sequence of stable linear feedback controllers (paper Appendix A).

    The system is ``x_{t+1} = A x_t + B u_t + w_t`` with ``w_t ~ N(0, diag(noise_std^2))``
    and ``u_t = -C_i (x_t - mu_i)`` while controller ``i`` is active. As soon as the
    state satisfies ``(x - mu_i)^T Sigma_i^{-1} (x - mu_i) <= z_alpha^2`` controller
    ``i + 1`` takes over; the demonstration ends at the state that enters the last
    region. With ``k`` targets there are ``k - 1`` transitions, and every true
    transition state lies inside its region ``rho_i`` (``i < k``).

    Defaults (:func:`agent`): a 2-D velocity-controlled agent (``dt = 0.1`` s,
    gain 1 /s, noise 5 mm per step) climbing a staircase of waypoints 1 m apart
    (:data:`AGENT_TARGETS`), regions of std 4 cm (radius 9.8 cm at ``alpha = 0.05``);
    about 23 steps per leg, 90 per demonstration. They were chosen so that the
    paper's assumptions hold: each regime is a straight exponential approach, the
    transition states of a switch lie within 10 cm of each other while the targets are
    1 m apart (separable clusters). :func:`point_mass` with :func:`lqr_gain` gives a
    second-order variant.

    Parameters
    ----------
    n_demos : number of demonstrations N.
    targets : (k, p) array, the controllers' set points ``mu_1 .. mu_k``. Default:
        :data:`AGENT_TARGETS` (for a 4-D state, the same positions at rest).
    region_covariances : (k, p, p) or (p, p) array, ``Sigma_i`` of the target regions.
        Default ``AGENT_REGION_STD^2 I`` (2-D) or ``diag(POINT_MASS_REGION_STD^2)`` (4-D).
    alpha : the regions are the ``1 - alpha`` quantile sets,
        ``z_alpha = sqrt(chi2.ppf(1 - alpha, p))`` (:func:`z_alpha_for`).
    A, B : (p, p) and (p, q) system matrices. Default: :func:`agent`.
    gains : (q, p) or (k, q, p) array, the feedback gains ``C_i``. Default: the
        agent's gain when ``A`` and ``B`` are defaults, else :func:`lqr_gain`.
    noise_std : scalar or (p,), standard deviation of ``w_t`` per coordinate.
    start : (p,) mean start state (default: the origin). start_std : its spread.
    max_steps_per_target : a controller that has not reached its region after this many
        steps raises ``RuntimeError`` (the region is too small for the noise).
    random_state : seed or ``numpy.random.Generator``.
    """
    _check_n_demos(n_demos)
    if A is None and B is None:
        A, B, default_gain = agent()
    elif A is None or B is None:
        raise ValueError("give both A and B, or neither (the default agent)")
    else:
        default_gain = None
    A, B = np.asarray(A, dtype=np.float64), np.asarray(B, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be square, got shape {A.shape}")
    p = A.shape[0]
    if B.ndim != 2 or B.shape[0] != p:
        raise ValueError(f"B must have shape ({p}, q), got shape {B.shape}")
    q = B.shape[1]
    if targets is None:
        if p not in (2, 4):
            raise ValueError(f"targets must be given for a {p}-dimensional system")
        targets = np.array([list(t) + [0.0] * (p - 2) for t in AGENT_TARGETS])
    targets = np.asarray(targets, dtype=np.float64)
    if targets.ndim != 2 or targets.shape[1] != p or targets.shape[0] < 1:
        raise ValueError(f"targets must have shape (k, {p}) with k >= 1, got shape {targets.shape}")
    if not np.all(np.isfinite(targets)):
        raise ValueError("targets contain NaN or infinite values")
    k = targets.shape[0]
    if region_covariances is None:
        if p == 4:
            region_covariances = np.diag(np.asarray(POINT_MASS_REGION_STD, float) ** 2)
        else:
            region_covariances = AGENT_REGION_STD**2 * np.eye(p)
    S = np.asarray(region_covariances, dtype=np.float64)
    if S.shape == (p, p):
        S = np.broadcast_to(S, (k, p, p)).copy()
    if S.shape != (k, p, p):
        raise ValueError(f"region_covariances must have shape ({p}, {p}) or ({k}, {p}, {p}), got {S.shape}")
    if not np.allclose(S, np.swapaxes(S, 1, 2)):
        raise ValueError("region_covariances must be symmetric")
    try:
        S_chol = np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        raise ValueError("region_covariances must be positive definite") from None
    z = z_alpha_for(alpha, p)
    if gains is None:
        gains = default_gain if default_gain is not None else lqr_gain(A, B)
    C = np.asarray(gains, dtype=np.float64)
    if C.shape == (q, p):
        C = np.broadcast_to(C, (k, q, p)).copy()
    if C.shape != (k, q, p):
        raise ValueError(f"gains must have shape ({q}, {p}) or ({k}, {q}, {p}), got {C.shape}")
    closed = A[None] - B[None] @ C
    radius = np.max(np.abs(np.linalg.eigvals(closed)), axis=1)
    if np.any(radius >= 1.0):
        i = int(np.argmax(radius >= 1.0))
        raise ValueError(f"controller {i} is not stable: spectral radius of A - B C_{i} is {radius[i]:.4f} >= 1")
    noise = _std_vector("noise_std", noise_std, p)
    start = np.zeros(p) if start is None else np.asarray(start, dtype=np.float64)
    if start.shape != (p,) or not np.all(np.isfinite(start)):
        raise ValueError(f"start must be a finite array of shape ({p},), got {start!r}")
    start_sd = _std_vector("start_std", start_std, p)
    if not _is_int(max_steps_per_target) or max_steps_per_target < 1:
        raise ValueError(f"max_steps_per_target must be a positive integer, got {max_steps_per_target!r}")

    rng = _rng(random_state)
    demos, switches, regimes = [], [], []
    for n in range(n_demos):
        x = start + start_sd * rng.standard_normal(p)
        xs, regime, sw = [x], [0], []
        for i in range(k):
            for step in range(max_steps_per_target + 1):
                d = np.linalg.solve(S_chol[i], x - targets[i])
                # A controller runs at least one step, so that consecutive switches
                # never share a time even if a region overlaps the next one.
                if step > 0 and d @ d <= z * z:
                    break
                if step == max_steps_per_target:
                    raise RuntimeError(
                        f"demonstration {n}: controller {i} did not reach its region in "
                        f"{max_steps_per_target} steps (region too small for the noise?)"
                    )
                u = -C[i] @ (x - targets[i])
                x = A @ x + B @ u + noise * rng.standard_normal(p)
                xs.append(x)
                regime.append(i)
            if i < k - 1:
                sw.append(len(xs) - 1)
        demos.append(np.array(xs))
        switches.append(np.array(sw, dtype=np.int64))
        regimes.append(np.array(regime, dtype=np.int64))
    return LabelledTrajectories(
        demonstrations=demos,
        switch_times=switches,
        regimes=regimes,
        subgoals=targets[:-1].copy(),
        subgoal_covariances=S[:-1].copy(),
        z_alpha=z,
        targets=targets.copy(),
        matrices=closed,
    )


def vehicle_regimes(turns=VEHICLE_TURNS, durations=VEHICLE_DURATIONS, dt: float = VEHICLE_DT) -> np.ndarray:
    """Linear maps of a vehicle that drives straight or turns at a constant rate.

    State ``(x, y, vx, vy)``. Regime ``i`` turns the velocity by ``turns[i]`` radians
    spread evenly over its nominal ``durations[i]`` steps:
    ``v_{t+1} = R(turns[i] / durations[i]) v_t``, ``p_{t+1} = p_t + dt v_t``.
    Returns an array of shape (m, 4, 4).
    """
    turns = np.asarray(turns, dtype=np.float64)
    durations = np.asarray(durations, dtype=np.float64)
    if turns.shape != durations.shape or turns.ndim != 1:
        raise ValueError("turns and durations must be 1-D of the same length")
    if np.any(durations <= 0):
        raise ValueError("durations must be positive")
    out = []
    for th, d in zip(turns, durations):
        w = th / d
        c, s = np.cos(w), np.sin(w)
        M = np.eye(4)
        M[0, 2] = M[1, 3] = dt
        M[2:, 2:] = [[c, -s], [s, c]]
        out.append(M)
    return np.array(out)


def switched_linear_system(
    n_demos: int = 5,
    *,
    matrices=None,
    durations=VEHICLE_DURATIONS,
    jitter=VEHICLE_JITTER,
    x0=None,
    x0_std=VEHICLE_START_STD,
    noise_std=VEHICLE_NOISE_STD,
    random_state=None,
) -> LabelledTrajectories:
    """Switched linear system ``x_{t+1} = A_i x_t + w_t`` with known switch times.

    Regime ``i`` lasts ``durations[i] + j`` steps, ``j`` drawn uniformly from
    ``{-jitter[i], ..., jitter[i]}`` independently per demonstration and regime.

    The default system is a vehicle (:func:`vehicle_regimes`), state ``(x, y, vx, vy)``
    in m and m/s: straight, a 90 degree left turn, straight, a 90 degree right turn,
    straight, at 1 m/s with ``dt = 0.1`` s, about 180 steps per demonstration. Only the
    straight segments vary in length (by up to 5 steps, 0.5 m), so that every
    demonstration makes the same turns and each switch happens in a compact region
    (the separability assumption of the paper); the turns themselves are regimes of
    constant turn rate ``A_i = [[I, dt I], [0, R(omega_i)]]``.

    The true sub-goals are the mean transition states of each switch over the
    demonstrations (what Algorithm 2 would estimate given perfect transitions).

    Parameters
    ----------
    n_demos : number of demonstrations N.
    matrices : (m, p, p) array of the ``A_i``; default :func:`vehicle_regimes`.
    durations : (m,) nominal number of steps of each regime.
    jitter : int or (m,) ints, the maximum change of each duration (steps).
    x0 : (p,) mean initial state (default: at the origin heading along +x at 1 m/s).
    x0_std, noise_std : scalars or (p,) standard deviations of the initial state and
        of ``w_t``.
    random_state : seed or ``numpy.random.Generator``.
    """
    _check_n_demos(n_demos)
    durations = np.asarray(durations)
    if durations.ndim != 1 or durations.size < 1 or not np.issubdtype(durations.dtype, np.integer):
        raise ValueError(f"durations must be a 1-D sequence of integers, got {durations!r}")
    if matrices is None:
        if durations.size != len(VEHICLE_TURNS):
            raise ValueError(
                f"the default vehicle has {len(VEHICLE_TURNS)} regimes; give matrices for "
                f"{durations.size} durations"
            )
        matrices = vehicle_regimes(durations=VEHICLE_DURATIONS)
    M = np.asarray(matrices, dtype=np.float64)
    if M.ndim != 3 or M.shape[1] != M.shape[2]:
        raise ValueError(f"matrices must have shape (m, p, p), got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError("matrices contain NaN or infinite values")
    m, p, _ = M.shape
    if durations.size != m:
        raise ValueError(f"durations has {durations.size} entries for {m} matrices")
    jit = np.asarray(jitter)
    if jit.ndim == 0:
        jit = np.full(m, jit)
    if jit.shape != (m,) or not np.issubdtype(jit.dtype, np.integer) or np.any(jit < 0):
        raise ValueError(f"jitter must be a non-negative integer or {m} of them, got {jitter!r}")
    if np.any(durations - jit < 1):
        raise ValueError("every duration must exceed its jitter, so that a regime lasts at least 1 step")
    if x0 is None:
        if p != 4:
            raise ValueError("x0 must be given when the system is not the default 4-D vehicle")
        x0 = np.array([0.0, 0.0, VEHICLE_SPEED, 0.0])
    x0 = np.asarray(x0, dtype=np.float64)
    if x0.shape != (p,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be a finite array of shape ({p},), got {x0!r}")
    x0_sd = _std_vector("x0_std", x0_std, p)
    noise = _std_vector("noise_std", noise_std, p)

    rng = _rng(random_state)
    demos, switches, regimes = [], [], []
    for _ in range(n_demos):
        lengths = durations + rng.integers(-jit, jit + 1)
        x = x0 + x0_sd * rng.standard_normal(p)
        xs, regime, sw = [x], [0], []
        for i in range(m):
            for _ in range(int(lengths[i])):
                x = M[i] @ x + noise * rng.standard_normal(p)
                xs.append(x)
                regime.append(i)
            if i < m - 1:
                sw.append(len(xs) - 1)
        demos.append(np.array(xs))
        switches.append(np.array(sw, dtype=np.int64))
        regimes.append(np.array(regime, dtype=np.int64))
    ends = np.array([[d[s] for s in list(st) + [len(d) - 1]] for d, st in zip(demos, switches)])
    targets = ends.mean(axis=0)
    return LabelledTrajectories(
        demonstrations=demos,
        switch_times=switches,
        regimes=regimes,
        subgoals=targets[:-1].copy(),
        subgoal_covariances=None,
        z_alpha=None,
        targets=targets,
        matrices=M.copy(),
        step_length=float(np.median([np.median(np.linalg.norm(np.diff(d, axis=0), axis=1)) for d in demos])),
    )


def point_mass_controllers(n_demos: int = 5, **kwargs) -> LabelledTrajectories:
    """:func:`feedback_controllers` on the second-order point mass (:func:`point_mass`).

    State ``(x, y, vx, vy)``, LQR gains (:func:`lqr_gain`), the same waypoints at
    rest, regions ``diag(POINT_MASS_REGION_STD^2)``, noise ``POINT_MASS_NOISE_STD``
    and a start at rest. Every regime is still linear, but its windows trace a curve
    (the speed rises, then falls), not a straight line as for the first-order agent.
    """
    A, B = point_mass()
    kw = dict(A=A, B=B, gains=lqr_gain(A, B), noise_std=POINT_MASS_NOISE_STD,
              start_std=(0.05, 0.05, 0.0, 0.0))
    kw.update(kwargs)
    return feedback_controllers(n_demos, **kw)


#: The synthetic systems by name (used by the chapters' sensitivity studies).
SYSTEMS = {
    "feedback": feedback_controllers,
    "point_mass": point_mass_controllers,
    "switched": switched_linear_system,
}


def evaluate_segmentation(tsc, data: LabelledTrajectories, tolerance: int = 3) -> dict:
    """Score a fitted :class:`hirl.segmentation.TransitionStateClustering` on known answers.

    Returns a dict of floats:

    - ``precision``, ``recall``: of all Algorithm-1 transitions against the true switch
      times (one-to-one matches within ``tolerance`` steps, pooled over demonstrations);
    - ``kept_precision``, ``kept_recall``: the same for the transitions whose sub-goal
      cluster survived the pruning;
    - ``n_subgoals``: number of sub-goals reported; ``n_true``: number of true ones;
    - ``subgoal_recall``: fraction of true sub-goals with a reported sub-goal within the
      stated distance -- inside the true target region ``rho_i`` (feedback controllers:
      every true transition state lies there and the region is convex) or within
      ``tolerance * step_length`` (switched systems);
    - ``subgoal_precision``: fraction of reported sub-goals within the stated distance
      of some true sub-goal (1.0 when none is reported);
    - ``subgoal_error``: mean distance from each true sub-goal to the nearest reported
      one, in feature units (NaN when none is reported);
    - ``mean_offset``: mean signed lag (steps) of the detections that lie within
      ``tolerance`` of a true switch of their demonstration, to the nearest one
      (positive: late; NaN when there is none).
    """
    from .segmentation import transition_precision_recall

    p, r = transition_precision_recall(tsc.transitions_, data.switch_times, tolerance)
    kp, kr = transition_precision_recall(tsc.subgoal_transitions_, data.switch_times, tolerance)
    means = np.array([g.mean for g in tsc.subgoals_], dtype=np.float64).reshape(-1, data.n_features)
    true = data.subgoals
    if data.subgoal_covariances is not None:
        near = np.zeros((len(means), len(true)), dtype=bool)
        for j, (mu, S) in enumerate(zip(true, data.subgoal_covariances)):
            d = means - mu
            near[:, j] = np.einsum("ni,ij,nj->n", d, np.linalg.inv(S), d) <= data.z_alpha**2
    else:
        radius = tolerance * (data.step_length or 0.0)
        near = np.linalg.norm(means[:, None, :] - true[None, :, :], axis=2) <= radius
    dist = np.linalg.norm(means[:, None, :] - true[None, :, :], axis=2)
    lags = []
    for n, t in tsc.transitions_:
        d = int(t) - np.asarray(data.switch_times[n])
        if d.size and np.min(np.abs(d)) <= tolerance:
            lags.append(int(d[np.argmin(np.abs(d))]))
    return {
        "precision": float(p),
        "recall": float(r),
        "kept_precision": float(kp),
        "kept_recall": float(kr),
        "n_subgoals": float(len(means)),
        "n_true": float(len(true)),
        "subgoal_recall": float(near.any(axis=0).mean()) if len(true) else 1.0,
        "subgoal_precision": float(near.any(axis=1).mean()) if len(means) else 1.0,
        "subgoal_error": float(dist.min(axis=0).mean()) if len(means) else float("nan"),
        "mean_offset": float(np.mean(lags)) if lags else float("nan"),
    }


def segment_and_score(system: str, seed: int, n_demos: int = 5, data_kwargs=None, tsc_kwargs=None,
                      tolerance: int = 3) -> dict:
    """Generate ``n_demos`` demonstrations of ``SYSTEMS[system]`` with ``seed``, fit TSC
    (``random_state=seed``) and return :func:`evaluate_segmentation` plus ``seconds``."""
    import time
    import warnings

    from .segmentation import TransitionStateClustering

    if system not in SYSTEMS:
        raise ValueError(f"unknown system {system!r}; choose one of {sorted(SYSTEMS)}")
    data = SYSTEMS[system](n_demos, random_state=seed, **(data_kwargs or {}))
    t = time.perf_counter()
    with warnings.catch_warnings():
        # A sweep may leave every transition pruned; that is a result, not an error.
        warnings.simplefilter("ignore", RuntimeWarning)
        tsc = TransitionStateClustering(random_state=seed, **(tsc_kwargs or {})).fit(data.demonstrations)
    out = evaluate_segmentation(tsc, data, tolerance)
    out["seconds"] = time.perf_counter() - t
    out["converged"] = float(tsc.converged_)
    return out
