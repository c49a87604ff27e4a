"""Pinball's demonstrator: a planner along a shortest-path distance field, and noisy
demonstrations by it that keep the environment's collision flags, which
:func:`transitions_at_collisions` tests segmentations against."""

from __future__ import annotations

import math
import os

import numpy as np

from ...demonstrations import Demonstration
from ...streams import episode_seeds, exploration_rng
from ...validation import check_epsilon, check_int
from .env import ACTIONS, MAX_STEPS, MAX_VELOCITY, NOISE, PinballConfig, PinballEnv, polygon_distance, read_config

__all__ = ["PinballPlanner", "demonstrations", "free_space", "transitions_at_collisions"]


def free_space(config: PinballConfig, resolution: float = 0.01, clearance: float = 0.0):
    """Cells of a regular grid whose centre the ball's centre may occupy.

    Returns ``(free, distance)``: (G, G) bool and float arrays indexed
    ``[row, col]`` with centre ``((col + 0.5) h, (row + 0.5) h)``, ``h = 1/G``;
    ``distance`` is from the centre to the nearest polygon (0 inside one;
    :func:`hirl.domains.pinball.env.polygon_distance`), and a cell is free
    when it is at least ``ball_radius + clearance`` away.
    """
    G = int(round(1.0 / resolution))
    c = (np.arange(G) + 0.5) / G
    X, Y = np.meshgrid(c, c)
    dist = polygon_distance(config, np.column_stack([X.ravel(), Y.ravel()])).reshape(G, G)
    return dist >= config.ball_radius + clearance, dist


class PinballPlanner:
    """A demonstrator: feedback control along a shortest-path distance field.

    Planning: the table is gridded at ``resolution``; cells whose centre keeps
    ``clearance`` beyond the ball radius from every polygon are free; Dijkstra
    over the 8-connected free cells gives each cell its path length ``D`` to
    the target. Control, every step: among 32 headings, take the one whose
    point ``lookahead`` ahead has the smallest ``D`` and is reached by a
    straight free segment; the desired velocity is ``speed`` along it, and the
    action is the push that brings the (clipped) velocity closest to it.

    ``planner(obs)`` takes one observation (x, y, xdot, ydot) and returns an action.
    """

    def __init__(self, config=None, resolution: float = 0.01, clearance: float = 0.01,
                 speed: float = 1.0, lookahead: float = 0.06):
        if config is None or isinstance(config, (str, os.PathLike)):
            config = read_config(config)
        if speed <= 0 or lookahead <= 0 or resolution <= 0:
            raise ValueError("speed, lookahead and resolution must be positive")
        self.config = config
        self.speed = float(speed)
        self.lookahead = float(lookahead)
        self.free_, _ = free_space(config, resolution, clearance)
        self.distance_ = self._distance_field()
        ang = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        self._headings = np.column_stack([np.cos(ang), np.sin(ang)])

    def _distance_field(self) -> np.ndarray:
        from scipy.sparse import coo_array
        from scipy.sparse.csgraph import dijkstra

        free = self.free_
        G = free.shape[0]
        h = 1.0 / G
        idx = np.arange(G * G).reshape(G, G)
        rows, cols, w = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            r0, r1 = max(0, -dr), G - max(0, dr)
            c0, c1 = max(0, -dc), G - max(0, dc)
            a = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            if dr and dc:  # no diagonal step past a blocked corner
                a &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
            rows.append(idx[r0:r1, c0:c1][a])
            cols.append(idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][a])
            w.append(np.full(a.sum(), h * math.hypot(dr, dc)))
        graph = coo_array((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(G * G, G * G)).tocsr()
        c = (np.arange(G) + 0.5) * h
        X, Y = np.meshgrid(c, c)
        tx, ty = self.config.target
        goal = free & ((X - tx) ** 2 + (Y - ty) ** 2 < self.config.target_radius ** 2)
        if not goal.any():
            raise ValueError("no free grid cell lies inside the target; refine the resolution")
        D = dijkstra(graph, directed=False, indices=idx[goal], min_only=True)
        return D.reshape(G, G)

    def _cell(self, p):
        G = self.free_.shape[0]
        col = np.clip((np.asarray(p)[..., 0] * G).astype(np.int64), 0, G - 1)
        row = np.clip((np.asarray(p)[..., 1] * G).astype(np.int64), 0, G - 1)
        return row, col

    def heading(self, position) -> np.ndarray:
        """The unit direction the ball should move in from ``position`` (2,)."""
        p = np.asarray(position, dtype=np.float64)
        fr = np.linspace(0.2, 1.0, 5)[:, None, None]
        seg = p + fr * self.lookahead * self._headings  # (5, 32, 2)
        r, c = self._cell(seg)
        D = self.distance_[r, c]  # inf off the free cells
        ok = np.isfinite(D).all(axis=0)
        if ok.any():
            score = np.where(ok, D[-1], np.inf)
            return self._headings[int(np.argmin(score))]
        # too close to a wall for any clear segment: head for the best nearby free cell
        G = self.free_.shape[0]
        r0, c0 = self._cell(p)
        k = 5
        rr, cc = np.mgrid[max(0, r0 - k):min(G, r0 + k + 1), max(0, c0 - k):min(G, c0 + k + 1)]
        d = self.distance_[rr, cc]
        if not np.isfinite(d).any():
            return np.zeros(2)
        i = np.unravel_index(np.argmin(d), d.shape)
        q = (np.array([cc[i], rr[i]]) + 0.5) / G
        v = q - p
        n = np.hypot(*v)
        return v / n if n > 0 else np.zeros(2)

    def __call__(self, obs) -> int:
        obs = np.asarray(obs, dtype=np.float64)
        want = self.speed * self.heading(obs[:2])
        v = np.clip(obs[2:] + ACTIONS, -MAX_VELOCITY, MAX_VELOCITY)
        return int(np.argmin(((v - want) ** 2).sum(axis=1)))


def demonstrations(n: int, seed: int = 0, noise: float = NOISE, max_steps: int = MAX_STEPS,
                   config=None, policy=None, epsilon: float = 0.0) -> list[Demonstration]:
    """``n`` noisy demonstrations by ``policy`` (default :class:`PinballPlanner`).

    Episode ``i`` runs :class:`PinballEnv` reset with ``episode_seeds(seed, n)[i]`` (:mod:`hirl.streams`)
    (the first ``m`` demonstrations do not depend on ``n``). ``states`` are the
    (T + 1, 4) observations, ``actions`` the demonstrator's actions before the
    environment's action noise, ``collisions`` the (T,) ``info["collision"]``
    flags. With probability ``epsilon`` the demonstrator
    itself acts at random (the authors' experts kept epsilon = 0.3). Failed
    episodes are kept, with ``success`` False.
    """
    n = check_int("the number of demonstrations n", n, low=1)
    epsilon = check_epsilon(epsilon)
    env = PinballEnv(config=config, noise=noise, max_steps=max_steps)
    if policy is None:
        policy = _planner(env.config)
    out = []
    for s in episode_seeds(seed, n):
        obs, _ = env.reset(seed=s)
        explore = exploration_rng(s)  # apart from the env's own draws
        S, A, C = [obs], [], []
        done = success = False
        while not done:
            a = int(policy(obs))
            if epsilon > 0 and explore.random() < epsilon:
                a = int(explore.integers(len(ACTIONS)))
            obs, _, success, truncated, info = env.step(a)
            S.append(obs)
            A.append(a)
            C.append(bool(info["collision"]))
            done = success or truncated
        out.append(Demonstration(np.array(S), np.array(A, dtype=np.int64), bool(success),
                                 collisions=np.array(C, dtype=bool)))
    return out


_PLANNERS: dict = {}


def _planner(config: PinballConfig) -> "PinballPlanner":
    # The Dijkstra field costs ~0.1 s; demonstrations are drawn once per replication.
    key = id(config)
    if key not in _PLANNERS or _PLANNERS[key][0] is not config:
        _PLANNERS[key] = (config, PinballPlanner(config))
    return _PLANNERS[key][1]


def transitions_at_collisions(transitions, demos, tolerance: int = 2):
    """Which TSC transitions fall at a collision, and the rate expected by chance.

    ``transitions`` : (demonstration index, state index t) pairs (TSC's
    ``transitions_``); ``demos`` : :class:`~hirl.demonstrations.Demonstration` list. A transition
    at ``t`` *coincides* with a collision if a collision time ``c`` (first state
    after a colliding step, :attr:`~hirl.demonstrations.Demonstration.collision_times`) has
    ``|t - c| <= tolerance``. Returns ``(hit, chance)``: ``hit`` (n_transitions,)
    bool; ``chance`` the fraction of the times a transition can take (states 1 .. T-1
    of every demonstration, TSC never marks the first or last) that lie within
    ``tolerance`` of a collision, i.e. the rate of a segmentation blind to collisions.
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, np.integer)) or tolerance < 0:
        raise ValueError(f"tolerance must be a non-negative integer, got {tolerance!r}")
    for i, d in enumerate(demos):
        if getattr(d, "collisions", None) is None:
            raise ValueError(f"demonstration {i} has no collision record (use pinball.demonstrations)")
        if len(d.collisions) != len(d.actions):
            raise ValueError(f"demonstration {i}: {len(d.collisions)} collision flags for {len(d.actions)} steps")
    near = []
    for d in demos:
        T = len(d.actions)
        m = np.zeros(T + 1, dtype=bool)
        for c in d.collision_times:
            m[max(0, c - tolerance): c + tolerance + 1] = True
        near.append(m)
    hit = np.zeros(len(transitions), dtype=bool)
    for k, (i, t) in enumerate(transitions):
        i, t = int(i), int(t)
        if not (0 <= i < len(demos)) or not (0 <= t < len(near[i])):
            raise ValueError(f"transition {k} = ({i}, {t}) lies outside the demonstrations")
        hit[k] = near[i][t]
    inner = np.concatenate([m[1:-1] for m in near])
    chance = float(inner.mean()) if inner.size else 0.0
    return hit, chance
