"""A grid world with ordered goals, built from an ASCII map (paper Sec. VI-A)."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import scipy.sparse as sp
from gymnasium import spaces

from ...mdp import TabularMDP
from ...validation import check_int, check_real, check_reset_called, check_reset_options

__all__ = ["GridWorldEnv", "GridModel", "parse_map", "ACTIONS"]

#: (row, col) displacement of each action: up, down, left, right.
ACTIONS = np.array([[-1, 0], [1, 0], [0, -1], [0, 1]], dtype=np.int64)


def parse_map(ascii_map) -> tuple[np.ndarray, tuple[int, int], list[tuple[int, int]]]:
    """Read a map: '#' wall, '.' free, 'S' start, digits '0'..'9' ordered goals.

    Returns ``(free, start, goals)``: a bool array (rows, cols) of free cells,
    the start cell and the goal cells in the order they must be reached.
    """
    if isinstance(ascii_map, str):
        lines = [ln.strip() for ln in ascii_map.strip("\n").splitlines()]
        lines = [ln for ln in lines if ln]
    else:
        lines = [str(ln) for ln in ascii_map]
    if not lines:
        raise ValueError("the map is empty")
    widths = {len(ln) for ln in lines}
    if len(widths) != 1:
        raise ValueError(f"map rows must all have the same length, got lengths {sorted(widths)}")
    allowed = set("#.S0123456789")
    bad = {c for ln in lines for c in ln} - allowed
    if bad:
        raise ValueError(f"map has unknown characters {sorted(bad)}; use '#', '.', 'S' and digits")
    grid = np.array([list(ln) for ln in lines])
    free = grid != "#"
    starts = np.argwhere(grid == "S")
    if len(starts) != 1:
        raise ValueError(f"the map needs exactly one start 'S', found {len(starts)}")
    goals = []
    digits = sorted({c for c in grid.ravel() if c.isdigit()})
    for i, d in enumerate(digits):
        if d != str(i):
            raise ValueError(f"goals must be numbered 0, 1, ... without gaps; found {digits}")
        cells = np.argwhere(grid == d)
        if len(cells) != 1:
            raise ValueError(f"goal '{d}' appears {len(cells)} times; each goal is one cell")
        goals.append(tuple(int(v) for v in cells[0]))
    return free, tuple(int(v) for v in starts[0]), goals


@dataclass(frozen=True, eq=False)
class GridModel:
    """The exact tabular model of a :class:`GridWorldEnv`.

    World states are (cell, progress) pairs, indexed ``progress * n_cells + cell``,
    where ``progress`` counts the goals reached so far in order. States with
    every goal reached are terminal.

    Attributes
    ----------
    mdp : the world MDP (horizon = the environment's step limit, no discount).
    reward : (W, A) expected true reward of each state-action.
    cell, progress : (W,) the cell index and progress of each world state.
    cells : (n_cells, 2) the (row, col) of each free cell.
    """

    mdp: TabularMDP
    reward: np.ndarray
    cell: np.ndarray
    progress: np.ndarray
    cells: np.ndarray
    shape: tuple[int, int]

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    def features(self) -> np.ndarray:
        """(W, 2) float (row, col) of each world state: the featurization f(s)."""
        return self.cells[self.cell].astype(np.float64)

    def cell_index(self, rc) -> int:
        hits = np.flatnonzero((self.cells == np.asarray(rc)).all(axis=1))
        if hits.size == 0:
            raise ValueError(f"{tuple(rc)} is not a free cell")
        return int(hits[0])


class GridWorldEnv(gym.Env):
    """
    ## Description
    An agent moves on a grid from the start 'S' and must visit the goals '0',
    '1', ... in order. Goal i pays only once goals 0..i-1 have been reached; the
    episode ends when the last goal is reached. This is the paper's 2D motion
    planning domain: with two goals across a narrow passage, the same cells
    must be crossed in two directions, so the task is not Markov in (row, col).

    ## Action Space
    | Num | Action |
    |-----|--------|
    | 0 | up (row - 1) |
    | 1 | down (row + 1) |
    | 2 | left (col - 1) |
    | 3 | right (col + 1) |

    With probability ``noise`` the chosen action is replaced by one drawn
    uniformly from the four (as in rlpy's GridWorld, used by the authors).
    Moving into a wall or off the grid leaves the agent in place.

    ## Observation Space
    ``MultiDiscrete([rows, cols])``: the agent's (row, col). Task progress is
    *not* observed; it is returned in ``info["progress"]``.

    ## Rewards
    ``goal_reward`` on reaching the next goal in order, ``step_reward`` on
    every step (the authors used -0.001).

    ## Starting State
    The 'S' cell, progress 0.

    ## Episode End
    Terminated when every goal has been reached; truncated after
    ``max_steps`` steps (default ``2 * rows * cols``, the authors' cap).

    ## Arguments
    ``ascii_map`` (str or list of str), ``noise`` in [0, 1], ``goal_reward``,
    ``step_reward``, ``max_steps``, ``render_mode`` (None or "rgb_array"),
    ``goals`` (optional list of (row, col) replacing the map's digits, so that a
    goal may sit on the start cell).

    The exact model for planning is :meth:`tabular_model`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}

    def __init__(self, ascii_map, noise: float = 0.1, goal_reward: float = 1.0,
                 step_reward: float = 0.0, max_steps: int | None = None, render_mode=None,
                 goals=None):
        self.free, self.start, self.goals = parse_map(ascii_map)
        if goals is not None:
            # Explicit goals, e.g. a final goal on the start cell ("return to the start").
            self.goals = [tuple(int(v) for v in g) for g in goals]
            for g in self.goals:
                if len(g) != 2 or not (0 <= g[0] < self.free.shape[0] and 0 <= g[1] < self.free.shape[1]) \
                        or not self.free[g]:
                    raise ValueError(f"goal {g} is not a free cell of the map")
        if not self.goals:
            raise ValueError("the map needs at least one goal '0'")
        check_real("noise", noise, low=0.0, high=1.0)
        check_real("goal_reward", goal_reward)
        check_real("step_reward", step_reward)
        rows, cols = self.free.shape
        if max_steps is None:
            max_steps = 2 * rows * cols
        check_int("max_steps", max_steps, low=1)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.noise = float(noise)
        self.goal_reward = float(goal_reward)
        self.step_reward = float(step_reward)
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(4)
        self.observation_space = spaces.MultiDiscrete([rows, cols])
        self._pos = np.array(self.start)
        self._progress = 0

    # dynamics shared by step() and the tabular model
    def _move(self, pos, action):
        nxt = pos + ACTIONS[action]
        rows, cols = self.free.shape
        if 0 <= nxt[0] < rows and 0 <= nxt[1] < cols and self.free[nxt[0], nxt[1]]:
            return nxt
        return pos

    def _advance(self, pos, progress):
        """Progress after entering ``pos``, and the goal reward earned."""
        if progress < len(self.goals) and tuple(pos) == self.goals[progress]:
            return progress + 1, self.goal_reward
        return progress, 0.0

    def reset(self, *, seed=None, options=None):
        check_reset_options(type(self).__name__, options)
        super().reset(seed=seed)
        self._pos = np.array(self.start, dtype=np.int64)
        self._progress = 0
        self._hirl_reset_done = True
        return self._pos.copy(), {"progress": 0}

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}")
        check_reset_called(self)
        if self.np_random.random() < self.noise:
            action = int(self.np_random.integers(4))
        self._pos = self._move(self._pos, int(action))
        self._progress, bonus = self._advance(self._pos, self._progress)
        terminated = self._progress == len(self.goals)
        reward = self.step_reward + bonus
        return self._pos.copy(), reward, bool(terminated), False, {"progress": self._progress}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        px = 16
        img = np.where(self.free, 235, 60).astype(np.uint8)
        img = np.repeat(img[:, :, None], 3, axis=2)
        for i, g in enumerate(self.goals):
            img[g] = (60, 160, 60) if i >= self._progress else (170, 220, 170)
        img[tuple(self._pos)] = (200, 40, 40)
        return np.kron(img, np.ones((px, px, 1), dtype=np.uint8))

    def tabular_model(self) -> GridModel:
        """The exact (cell, progress) MDP of this environment, with its reward."""
        cells = np.argwhere(self.free)
        n_cells, k, A = len(cells), len(self.goals), 4
        index = -np.ones(self.free.shape, dtype=np.int64)
        index[cells[:, 0], cells[:, 1]] = np.arange(n_cells)
        W = n_cells * (k + 1)
        rows_, cols_, vals = [], [], []
        R = np.zeros((W, A))
        for p in range(k + 1):
            for c, rc in enumerate(cells):
                w = p * n_cells + c
                for a in range(A):
                    # intended action with prob 1 - noise, each action noise/4
                    probs = np.full(A, self.noise / A)
                    probs[a] += 1.0 - self.noise
                    for b in range(A):
                        if probs[b] == 0:
                            continue
                        nxt = self._move(rc, b)
                        p2, bonus = self._advance(nxt, p) if p < k else (p, 0.0)
                        rows_.append(w * A + a)
                        cols_.append(p2 * n_cells + index[nxt[0], nxt[1]])
                        vals.append(probs[b])
                        R[w, a] += probs[b] * (self.step_reward + bonus)
        P = sp.csr_array((vals, (rows_, cols_)), shape=(W * A, W))  # sums duplicates
        initial = np.zeros(W)
        initial[index[self.start]] = 1.0
        progress = np.repeat(np.arange(k + 1), n_cells)
        terminal = progress == k
        mdp = TabularMDP.create(P, initial, horizon=self.max_steps, discount=1.0,
                                terminal=terminal, n_actions=A)
        return GridModel(mdp, R, np.tile(np.arange(n_cells), k + 1), progress, cells,
                         self.free.shape)
