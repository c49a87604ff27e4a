"""State-space augmentation with sub-goal progress (paper Sections III-C and V-A).

HIRL's task model is a sequence of sub-goal regions ``G = [rho_0, ..., rho_{k-1}]``
reached in order. Whether the agent may collect the reward of ``rho_i`` depends on
whether ``rho_{i-1}`` was reached before, so the task is not Markov in the robot's
state alone. Algorithm 3 of the paper compresses the history ``H_t`` into a progress
vector ``v in {0, 1}^k``; the agent then acts on the augmented state ``(s, v)``.

Convention (Algorithm 3, processed one step at a time):

* ``v_t`` encodes the history ``x_0, ..., x_t`` *including* the current point, so the
  bit of a region turns on at the very step that enters it (the grid world does the
  same: a goal counts as reached in the state that stands on it);
* bit ``i`` turns on at step ``t`` if ``x_t`` lies in ``rho_i`` and bit ``i - 1`` was
  already on after step ``t - 1`` (or ``i = 0``). Bits never turn off;
* hence at most one bit turns on per step: a point lying in ``rho_i`` and
  ``rho_{i+1}`` at once only turns on bit ``i`` and must be entered (or stayed in) one
  more step for bit ``i + 1``. Where regions overlap, Algorithm 3's ``find(G, x)`` is
  read as "the next region in order that contains ``x``", so that an earlier region
  overlapping a later one cannot block progress.

Sub-goal regions over (state, action) pairs, the paper's features ``f(s, a)``: region
``rho_i`` may also hold pairs ``(s, a)``; it is then passed on the transition
``(s, a, s')`` that *takes* such an action there (the bit turns on in the state that
follows, ``x_{t+1}``), whatever ``s'`` the dynamics draw. A region of states alone is
the special case with no pairs, and gives the same augmented MDP as before.

Bits turn on in order, so ``v`` is always ``1..10..0`` and is fully described by its
count ``j = sum(v)`` in ``0..k``: the augmented state space is the product of the
states with only ``k + 1`` progress values, not with the history.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import gymnasium as gym
import numpy as np
import scipy.sparse as sp
from gymnasium import spaces

from .mdp import TabularMDP
from .validation import check_array, check_int

__all__ = [
    "BoxRegion",
    "region_membership",
    "progress_counts",
    "encode_progress",
    "progress_vectors",
    "region_advance",
    "by_progress",
    "pair_advance",
    "reachable_states",
    "AugmentedMDP",
    "augment_mdp",
    "grid_cell_mdp",
    "ProgressWrapper",
]


@dataclass(frozen=True)
class BoxRegion:
    """An axis-aligned box ``low <= x <= high`` (inclusive), in feature units.

    A minimal sub-goal region for hand-given tasks; any object with a
    ``contains(X) -> bool array`` method can stand in its place (for instance
    :class:`hirl.segmentation.SubGoal`).
    """

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self):
        low = np.atleast_1d(np.asarray(self.low, dtype=np.float64))
        high = np.atleast_1d(np.asarray(self.high, dtype=np.float64))
        if low.shape != high.shape or low.ndim != 1:
            raise ValueError(f"low and high must be vectors of one shape, got {low.shape} and {high.shape}")
        if np.isnan(low).any() or np.isnan(high).any():
            raise ValueError(f"a box's bounds must be numbers, got NaN in low={low} or high={high}")
        if np.any(low > high):
            raise ValueError("a box needs low <= high in every coordinate")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @classmethod
    def around(cls, center, half_width=0.5) -> "BoxRegion":
        c = np.atleast_1d(np.asarray(center, dtype=np.float64))
        return cls(c - half_width, c + half_width)

    def contains(self, X) -> np.ndarray:
        """Whether points (n, p) (or one point (p,)) lie in the box: bool (n,) or 0-d."""
        X = check_array("points", X)
        single = X.ndim == 1
        X2 = X[None] if single else X
        if X2.ndim != 2 or X2.shape[1] != self.low.shape[0]:
            raise ValueError(f"points must have shape (n, {self.low.shape[0]}), got {X.shape}")
        inside = np.all((X2 >= self.low) & (X2 <= self.high), axis=1)
        return np.asarray(inside[0]) if single else inside


def region_membership(regions: Sequence, X) -> np.ndarray:
    """(k, n) bool: whether point ``X[t]`` (features, shape (n, p)) lies in region ``i``.

    With the features of every state of a tabular MDP as ``X`` this is the
    ``in_region`` argument of :func:`augment_mdp`.
    """
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None]
    if len(regions) == 0:
        raise ValueError("at least one sub-goal region is needed")
    rows = []
    for i, reg in enumerate(regions):
        if not hasattr(reg, "contains"):
            raise TypeError(f"region {i} has no contains(X) method")
        inside = np.asarray(reg.contains(X), dtype=bool).reshape(-1)
        if inside.shape != (X.shape[0],):
            raise ValueError(
                f"region {i}.contains returned shape {inside.shape} for {X.shape[0]} points"
            )
        rows.append(inside)
    return np.stack(rows)


def _entry_only(entry_only, k: int) -> np.ndarray:
    if entry_only is None:
        return np.zeros(k, dtype=bool)
    e = np.asarray(entry_only)
    if e.dtype != bool or e.shape != (k,):
        raise ValueError(f"entry_only must be a bool array of shape ({k},), got {e.dtype} {e.shape}")
    return e


def progress_counts(inside: np.ndarray, entry_only=None) -> np.ndarray:
    """Progress counts ``j_t`` in 0..k from a membership array ``inside`` (k, T).

    ``inside[i, t]`` says whether point ``t`` lies in region ``i``. The count
    increases by one at step ``t`` exactly when ``inside[j_{t-1}, t]`` holds (Algorithm
    3, see the module docstring); ``j_{-1} = 0``.

    ``entry_only`` (k,) bool marks regions that count only when *entered*: bit ``i``
    then also needs point ``t - 1`` outside ``rho_i`` (and never turns on at ``t = 0``).
    This is for a region that contains the start (a task that ends where it began):
    without it, the sequence could be completed by standing still.
    """
    raw = np.asarray(inside)
    if raw.dtype.kind not in "biu" or (raw.dtype.kind in "iu" and raw.size and not np.isin(raw, (0, 1)).all()):
        raise ValueError(f"membership must be a boolean array (k, T), got {raw.dtype} values")
    inside = raw.astype(bool)
    if inside.ndim != 2:
        raise ValueError(f"membership must have shape (k, T), got {inside.shape}")
    k, T = inside.shape
    entry = _entry_only(entry_only, k)
    out = np.empty(T, dtype=np.int64)
    j = 0
    # A sequential scan: step t's update depends on the count after step t-1.
    for t in range(T):
        if j < k and inside[j, t] and not (entry[j] and (t == 0 or inside[j, t - 1])):
            j += 1
        out[t] = j
    return out


def progress_vectors(counts, k: int) -> np.ndarray:
    """Progress bits ``v`` (..., k) as uint8 from counts (...): ``v_i = 1`` iff ``i < j``."""
    k = check_int("k", k, low=0)
    counts = check_array("counts", counts, dtype=np.int64, low=0, high=k)
    return (np.arange(k) < counts[..., None]).astype(np.uint8)


def region_advance(in_region) -> np.ndarray:
    """(k + 1, C) int: the progress after entering cell ``c`` with progress ``j``.

    Algorithm 3 as a table: ``j + 1`` if ``j < k`` and cell ``c`` lies in region ``j``,
    else ``j`` (a later region entered early does nothing). ``in_region`` is (k, C)
    bool. The one definition for the simulated learners (parking, acrobot, pinball).
    """
    R = np.asarray(in_region)
    if R.ndim != 2 or R.dtype != bool:
        raise ValueError(f"in_region must be a (k, C) bool array, got {R.dtype} {R.shape}")
    k, C = R.shape
    hit = np.vstack([R, np.zeros((1, C), dtype=bool)])
    return (np.arange(k + 1)[:, None] + hit).astype(np.int64)


def pair_advance(in_pair) -> np.ndarray:
    """(k + 1, S, A) int: the progress after taking action ``a`` in state ``s`` with progress ``j``.

    The (state, action) generalisation of :func:`region_advance`: ``j + 1`` if ``j < k``
    and the pair ``(s, a)`` lies in region ``j`` (``in_pair`` (k, S, A) bool), else
    ``j``. It holds for every successor ``s'``; :func:`augment_mdp` combines it with the
    state part of the regions (a region is passed by either).
    """
    R = np.asarray(in_pair)
    if R.ndim != 3 or R.dtype != bool:
        raise ValueError(f"in_pair must be a (k, S, A) bool array, got {R.dtype} {R.shape}")
    k, S, A = R.shape
    hit = np.concatenate([R, np.zeros((1, S, A), dtype=bool)])
    return (np.arange(k + 1)[:, None, None] + hit).astype(np.int64)


def _check_pairs(in_pair, k: int, S: int, A: int) -> np.ndarray | None:
    if in_pair is None:
        return None
    Q = np.asarray(in_pair)
    if Q.dtype != bool or Q.shape != (k, S, A):
        raise ValueError(f"in_pair must be a bool array of shape (k, S, A) = ({k}, {S}, {A}), "
                         f"got {Q.dtype} {Q.shape}")
    return Q


def by_progress(x, n_base: int) -> np.ndarray:
    """An array over augmented states split by progress: ``(k + 1, n_base, ...)``.

    ``x`` has a leading axis of ``(k + 1) * n_base`` augmented states in the layout
    ``w = j * n_base + s`` (:meth:`AugmentedMDP.index`, and every product of cells and
    progress in this package), so that ``by_progress(x, n_base)[j, s]`` is the value of base
    state ``s`` with progress ``j``: how a reward learned on the augmented MDP becomes one
    reward per progress value for a learner that tracks the progress itself. A view of ``x``.
    """
    n_base = check_int("n_base", n_base, low=1)
    x = np.asarray(x)
    if x.ndim == 0 or x.shape[0] == 0 or x.shape[0] % n_base:
        raise ValueError(f"an array over augmented states has a leading axis that is a positive multiple of "
                         f"n_base={n_base}, got shape {x.shape}")
    return x.reshape(x.shape[0] // n_base, n_base, *x.shape[1:])


def reachable_states(mdp: TabularMDP) -> np.ndarray:
    """(S,) bool: the states reachable from the initial distribution (any horizon),
    through non-terminal states (no flow out of a terminal state)."""
    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a TabularMDP, got {type(mdp).__name__}")
    P = mdp.P
    # state -> state adjacency: the source state of every stored transition
    src = np.repeat(np.arange(P.shape[0]) // mdp.n_actions, np.diff(P.indptr))
    adj = sp.csr_array((np.ones(P.nnz), (src, P.indices)), shape=(mdp.n_states, mdp.n_states))
    seen = mdp.initial > 0
    frontier = seen.copy()
    while frontier.any():
        nxt = (adj.T @ (frontier & ~mdp.terminal).astype(np.float64)) > 0
        frontier = nxt & ~seen
        seen |= nxt
    return seen


def encode_progress(regions: Sequence, history, entry_only=None) -> np.ndarray:
    """Algorithm 3: the progress vectors ``v_t`` (T, k) of a history of features (T, p).

    ``regions`` is the ordered list of sub-goals (objects with ``contains``). Row ``t``
    of the result encodes ``x_0 .. x_t`` (see the module docstring for when a bit
    turns on). Returns uint8 zeros and ones.
    """
    X = check_array("history", history, finite=False)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2:
        raise ValueError(f"a history must have shape (T, p), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("the history contains NaN or infinite values")
    inside = region_membership(regions, X)
    return progress_vectors(progress_counts(inside, entry_only), len(regions))


# --- the augmented tabular MDP -------------------------------------------------


@dataclass(frozen=True, eq=False)
class AugmentedMDP:
    """The product of a tabular MDP with the ``k + 1`` progress values.

    Augmented state ``w = j * S + s`` stands for base state ``s`` with progress count
    ``j`` (the same layout as :class:`hirl.domains.gridworld.env.GridModel`).

    Attributes
    ----------
    mdp : the augmented :class:`~hirl.mdp.TabularMDP`, with S * (k + 1) states.
    base_state : (S (k+1),) base state of each augmented state.
    progress : (S (k+1),) progress count j in 0..k of each augmented state.
    in_region : (k, S) bool, the sub-goal membership of the base states.
    entry_only : (k,) bool, regions that count only when entered from outside
        (see :func:`progress_counts`).
    in_pair : (k, S, A) bool or None, the (state, action) pairs of the regions (see
        the module docstring).
    """

    mdp: TabularMDP
    base_state: np.ndarray
    progress: np.ndarray
    in_region: np.ndarray
    entry_only: np.ndarray | None = None
    in_pair: np.ndarray | None = None

    @property
    def n_base(self) -> int:
        return self.in_region.shape[1]

    @property
    def k(self) -> int:
        return self.in_region.shape[0]

    def index(self, s, j):
        """Augmented index of base state(s) ``s`` with progress ``j``."""
        return np.asarray(j) * self.n_base + np.asarray(s)

    def progress_bits(self) -> np.ndarray:
        """(S (k+1), k) uint8: the progress vector v of every augmented state."""
        return progress_vectors(self.progress, self.k)

    def split(self, x) -> np.ndarray:
        """An array over the augmented states as ``(k + 1, S, ...)``, one base array per
        progress value: the inverse of :meth:`index` (:func:`by_progress`)."""
        x = np.asarray(x)
        if x.shape[:1] != (self.mdp.n_states,):
            raise ValueError(f"the array to split has leading dimension {x.shape[:1]}, expected "
                             f"({self.mdp.n_states},): one entry per augmented state")
        return by_progress(x, self.n_base)

    def lift(self, x) -> np.ndarray:
        """A base array with leading axis S (reward, features, policy) on the augmented states."""
        x = x.toarray() if sp.issparse(x) else np.asarray(x)
        if x.shape[:1] != (self.n_base,):
            raise ValueError(f"the array to lift has leading dimension {x.shape[:1]}, expected ({self.n_base},)")
        return x[self.base_state]

    def lift_trajectories(self, states, actions=None) -> np.ndarray:
        """Base-state trajectories (N, T+1), padded with -1, as augmented states.

        The progress of each trajectory is computed with Algorithm 3 from the
        sub-goal membership of its base states (and, for regions with (state, action)
        pairs, of the actions (N, T) taken, padded with -1; then required); padding
        stays -1.
        """
        st = np.asarray(states)
        if st.ndim == 1:
            st = st[None]
        if st.ndim != 2 or st.dtype.kind not in "iu":
            raise ValueError(f"states must be an integer array (N, T+1), got {st.dtype} {st.shape}")
        S = self.n_base
        valid = st >= 0
        if np.any(st[valid] >= S) or np.any(st < -1):
            raise ValueError(f"base states must lie in [0, {S}) or be -1 padding")
        N, L = st.shape
        pairs = self.in_pair is not None and bool(self.in_pair.any())
        if pairs:
            if actions is None:
                raise ValueError("regions with (state, action) pairs need the actions to lift trajectories")
            ac = np.asarray(actions)
            if ac.ndim == 1:
                ac = ac[None]
            A = self.in_pair.shape[2]
            if ac.dtype.kind not in "iu" or ac.shape[0] != N or ac.shape[1] < L - 1:
                raise ValueError(f"actions must be an integer array (N, T) = ({N}, {L - 1}), got {ac.dtype} {ac.shape}")
            if np.any(ac >= A) or np.any(ac < -1):
                raise ValueError(f"actions must lie in [0, {A}) or be -1 padding")
        j = np.zeros(N, dtype=np.int64)
        out = np.full_like(st, -1, dtype=np.int64)
        k = self.k
        entry = _entry_only(self.entry_only, k)
        prev = np.full(N, -1)
        # Vectorized over trajectories; the scan over time is inherent (Algorithm 3).
        for t in range(L):
            ok = valid[:, t]
            s = np.where(ok, st[:, t], 0)
            can = ok & (j < k)
            hit = np.zeros(N, dtype=bool)
            hit[can] = self.in_region[j[can], s[can]]
            # an entry-only region needs the previous state outside it (none at t = 0)
            was_in = np.zeros(N, dtype=bool)
            had = can & (prev >= 0)
            was_in[had] = self.in_region[j[had], prev[had]]
            hit &= ~(entry[np.minimum(j, k - 1)] & (was_in | (prev < 0)))
            if pairs and t > 0:
                # the pair (x_{t-1}, a_{t-1}) taken on the way into x_t
                a = ac[:, t - 1]
                took = had & (a >= 0)
                hit[took] |= self.in_pair[j[took], prev[took], a[took]]
            prev = np.where(ok, s, prev)
            j = j + hit
            out[ok, t] = j[ok] * S + st[ok, t]
        return out

    def reachable(self) -> np.ndarray:
        """(S (k+1),) bool: states reachable from the initial distribution (any horizon)."""
        return reachable_states(self.mdp)


def augment_mdp(mdp: TabularMDP, in_region, terminal_on_completion: bool = False,
                entry_only=None, in_pair=None) -> AugmentedMDP:
    """The product MDP of ``mdp`` with the progress counts of ordered sub-goals.

    Parameters
    ----------
    mdp : the base MDP with S states.
    in_region : bool array (k, S); ``in_region[i, s]`` says that base state ``s`` lies
        in sub-goal ``rho_i``.
    terminal_on_completion : also end the episode when the last sub-goal is reached
        (progress ``k``), as the grid world does.
    entry_only : (k,) bool or None; region ``i`` then counts only on a step from a
        state outside it into it, and never at the start (:func:`progress_counts`).
    in_pair : bool array (k, S, A) or None; ``in_pair[i, s, a]`` says that the pair
        ``(s, a)`` lies in ``rho_i`` (:func:`pair_advance`). None (or all False): regions
        of states only, the same MDP bit for bit.

    Transitions: from ``(s, j)`` under action ``a`` the base state moves to ``s'``
    with ``P(s' | s, a)`` and the count becomes ``j + 1`` if ``j < k`` and ``s'`` lies
    in ``rho_j`` (or ``(s, a)`` does), else stays ``j``. The start ``s0 ~ p0`` gets count 1 if ``s0`` lies
    in ``rho_0``. Terminal states, horizon and discount are those of ``mdp``.

    The construction is vectorized: block ``j`` of rows is the base CSR matrix with
    its column indices shifted, so 10^5 augmented states take milliseconds.
    """
    if not isinstance(mdp, TabularMDP):
        raise TypeError(f"mdp must be a TabularMDP, got {type(mdp).__name__}")
    R = np.asarray(in_region)
    if R.ndim == 1:
        R = R[None]
    S, A = mdp.n_states, mdp.n_actions
    if R.ndim != 2 or R.shape[1] != S:
        raise ValueError(f"in_region must have shape (k, S) = (k, {S}), got {np.shape(in_region)}")
    if R.shape[0] == 0:
        raise ValueError("at least one sub-goal region is needed")
    if R.dtype != bool:
        if not np.all(np.isin(R, (0, 1))):
            raise ValueError("in_region must be a bool (or 0/1) array")
        R = R.astype(bool)
    k = R.shape[0]
    entry = _entry_only(entry_only, k)
    Q = _check_pairs(in_pair, k, S, A)
    P = mdp.P
    nnz = P.nnz
    inc = np.vstack([R, np.zeros((1, S), dtype=bool)])  # no progress after the last goal
    cols = P.indices.astype(np.int64)
    rows = np.repeat(np.arange(S * A), np.diff(P.indptr))  # row s * A + a of each entry
    src = rows // A  # source state of each entry
    blocks = []
    for j in range(k + 1):
        step = inc[j][cols]
        if j < k and entry[j]:
            step = step & ~R[j][src]
        if Q is not None and j < k:
            # the pair (s, a) of each stored transition's row s * A + a
            step = step | Q[j].reshape(-1)[rows]
        blocks.append(cols + S * (j + step))
    indices = np.concatenate(blocks)
    data = np.tile(P.data, k + 1)
    indptr = np.concatenate(
        [P.indptr[:-1].astype(np.int64) + j * nnz for j in range(k + 1)] + [np.array([(k + 1) * nnz])]
    )
    W = S * (k + 1)
    Pa = sp.csr_array((data, indices, indptr), shape=(W * A, W))
    initial = np.zeros(W)
    j0 = (R[0] & ~entry[0]).astype(np.int64)
    np.add.at(initial, j0 * S + np.arange(S), mdp.initial)
    progress = np.repeat(np.arange(k + 1), S)
    terminal = np.tile(mdp.terminal, k + 1)
    if terminal_on_completion:
        terminal = terminal | (progress == k)
    aug = TabularMDP.create(Pa, initial, mdp.horizon, mdp.discount, terminal, n_actions=A)
    return AugmentedMDP(aug, np.tile(np.arange(S), k + 1), progress, R.copy(), entry.copy(),
                        None if Q is None else Q.copy())


def grid_cell_mdp(model, horizon: int | None = None) -> TabularMDP:
    """The (x, y) MDP of a grid world: its cells, without the task progress.

    ``model`` is a :class:`hirl.domains.gridworld.env.GridModel`. The dynamics are those of the world
    states with progress 0, their successors mapped to cells; no state is terminal.
    Augmenting this MDP with the goal cells as sub-goals (``terminal_on_completion``)
    gives back the world MDP.
    """
    n, A = model.n_cells, model.mdp.n_actions
    P = model.mdp.P[: n * A].tocoo()
    Pc = sp.csr_array((P.data, (P.row, model.cell[P.col])), shape=(n * A, n))  # sums duplicates
    return TabularMDP.create(Pc, model.mdp.initial[:n], horizon or model.mdp.horizon,
                             model.mdp.discount, n_actions=A)


# --- the gymnasium wrapper -----------------------------------------------------


class ProgressWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Adds the progress bits of Algorithm 3 to any environment's observation.

    Parameters
    ----------
    env : the environment.
    regions : ordered sub-goals, objects with ``contains(X (n, p)) -> bool (n,)``.
    features : callable mapping an observation to its feature vector (p,), in the
        units of the regions. Default: the observation itself, flattened.

    Observation: the progress bits ``v`` (k,) appended to the observation. A ``Box``
    becomes a ``Box`` with k more coordinates in [0, 1]; ``MultiDiscrete`` gains k
    entries of size 2; ``Discrete(n)`` becomes ``MultiDiscrete([n, 2, ..., 2])``; any
    other space becomes ``Dict(observation=..., progress=MultiBinary(k))``.
    ``info["subgoal_progress"]`` holds the count ``j``. Rewards and episode ends are
    those of ``env``: the wrapper only remembers.
    """

    def __init__(self, env: gym.Env, regions: Sequence, features: Callable | None = None):
        # recorded so that gymnasium can rebuild the wrapped environment from its spec
        gym.utils.RecordConstructorArgs.__init__(self, regions=regions, features=features)
        gym.Wrapper.__init__(self, env)
        if len(regions) == 0:
            raise ValueError("at least one sub-goal region is needed")
        self.regions = list(regions)
        self.features = features if features is not None else (
            lambda o: np.asarray(o, dtype=np.float64).ravel())
        self.k = len(self.regions)
        base = env.observation_space
        k = self.k
        if isinstance(base, spaces.Box):
            low = np.concatenate([base.low.ravel(), np.zeros(k)]).astype(base.dtype)
            high = np.concatenate([base.high.ravel(), np.ones(k)]).astype(base.dtype)
            self.observation_space = spaces.Box(low, high, dtype=base.dtype)
            self._mode = "box"
        elif isinstance(base, spaces.MultiDiscrete) and base.nvec.ndim == 1:
            self.observation_space = spaces.MultiDiscrete(
                np.concatenate([base.nvec, np.full(k, 2)]).astype(base.dtype), dtype=base.dtype)
            self._mode = "multidiscrete"
        elif isinstance(base, spaces.Discrete):
            self.observation_space = spaces.MultiDiscrete(np.r_[base.n, np.full(k, 2)])
            self._mode = "discrete"
        else:
            self.observation_space = spaces.Dict(
                {"observation": base, "progress": spaces.MultiBinary(k)})
            self._mode = "dict"
        self._count = 0

    def _update(self, obs):
        if self._count < self.k:
            x = np.asarray(self.features(obs), dtype=np.float64).ravel()
            if bool(np.asarray(self.regions[self._count].contains(x[None])).reshape(-1)[0]):
                self._count += 1

    def _observe(self, obs):
        v = progress_vectors(self._count, self.k)
        if self._mode == "box":
            return np.concatenate([np.asarray(obs).ravel(), v]).astype(self.observation_space.dtype)
        if self._mode == "multidiscrete":
            return np.concatenate([np.asarray(obs), v]).astype(self.observation_space.dtype)
        if self._mode == "discrete":
            return np.r_[int(obs), v].astype(self.observation_space.dtype)
        return {"observation": obs, "progress": v.astype(np.int8)}

    @property
    def progress(self) -> int:
        """The current progress count j."""
        return self._count

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._count = 0
        self._update(obs)
        return self._observe(obs), {**info, "subgoal_progress": self._count}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._update(obs)
        return self._observe(obs), reward, terminated, truncated, {**info, "subgoal_progress": self._count}
