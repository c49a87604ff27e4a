"""Tabular representations of continuous domains (parking, acrobot, pinball).

Q-learning (:mod:`hirl.rl`) and MaxEnt IRL work on finite MDPs. For a
continuous domain this module provides

- :class:`UniformDiscretizer`: a box cut into per-dimension uniform bins (with
  optional periodic dimensions such as angles); ``transform(X)`` gives each
  point's cell index, ``centers()`` the cells' centres.
- :func:`estimate_model`: the MDP of the *discretized* system estimated from the
  simulator. For every cell and action, ``samples_per_cell`` states drawn
  uniformly in the cell are stepped once by the real (noisy) simulator; the
  fractions of next cells are the transition probabilities. Two absorbing,
  terminal states are added, one for success and one for failure, and the
  reward ``R[s, a]`` is the probability that (s, a) succeeds (times the
  success reward). The start distribution is the histogram of simulated start
  states.
- :class:`RolloutEvaluator`: greedy tabular policies rolled out in the *real*
  simulator, batched over policies and episodes, returning success rates; an
  instance is an ``evaluator`` for :func:`hirl.rl.q_learning`.

Why this design. The authors learned parking with RBF features; REPRODUCTION.md
leaves the representation to us. A discretization with an estimated model
keeps every learner of the book tabular and exact (the same Q-learning,
MaxEnt IRL and augmentation code as the grid worlds, whose correctness is
tested against brute force), and the learners run on the model in compiled
loops, thousands of episodes per second. What is *approximate* is the state
aggregation: within a cell the dynamics are averaged over a uniform
distribution of states, which is not the distribution a policy induces, so
the estimated model is not the true system and a policy that is optimal on
it can exploit its errors (the classic one: retrying, at a cell that
straddles the goal's boundary, as if the position inside the cell were
redrawn at every step). Hence two rules: grids should put bin edges on the
boundaries of the success set (see :func:`hirl.domains.parking.features.parking_discretizer`),
and policies are always scored in the real simulator (:class:`RolloutEvaluator`),
never on the model, so a learning curve reports what a policy really achieves.

Batch-domain protocol (what the functions here need from a simulator such as
:class:`hirl.domains.parking.env.ParkingSimulator`):

- ``n_actions`` (int) and ``max_steps`` (int, the episode cap);
- ``reset_batch(n, rng) -> states`` (n, D) start states;
- ``step_batch(states, actions, rng) -> (next_states, success, failure)``,
  ``rng`` a ``numpy.random.Generator``; success and failure end an episode;
- ``coordinates(states) -> (n, d)`` the point the discretizer sees;
- ``from_coordinates(X) -> states`` a full state for a point of the box;
- optionally ``valid(states) -> (n,) bool`` (states the system can occupy;
  sampled states that are not are discarded) and ``noise_streams(seeds)``
  (per-episode noise that makes the evaluator use common random numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
import scipy.sparse as sp

from .mdp import TabularMDP

__all__ = ["UniformDiscretizer", "EstimatedModel", "estimate_model", "RolloutEvaluator",
           "RolloutResult"]


@nb.njit(cache=True)
def _transform(X, low, width, bins, periodic, strides, out):
    n, d = X.shape
    for i in range(n):
        c = 0
        for j in range(d):
            k = int(np.floor((X[i, j] - low[j]) / width[j]))
            if periodic[j]:
                k %= bins[j]  # Python-style modulo: non-negative
            elif k < 0:
                k = 0
            elif k >= bins[j]:
                k = bins[j] - 1
            c += k * strides[j]
        out[i] = c


class UniformDiscretizer:
    """A box ``[low, high)`` cut into ``bins[i]`` equal intervals per dimension.

    Parameters
    ----------
    low, high : (d,) bounds of the box.
    bins : (d,) positive ints, bins per dimension.
    periodic : (d,) bool, optional. A periodic dimension wraps with period
        ``high - low`` (e.g. an angle with ``low = -pi - w/2``, ``high = pi - w/2``
        puts a bin centre at 0). Points outside a non-periodic dimension go to
        its first or last bin.
    extent_low, extent_high : (d,) optional, the range of values the system
        can really take. The first and last bins of a dimension then stand for
        ``[extent_low, low + w)`` and ``[high - w, extent_high]``: :meth:`sample`
        draws there, so a model estimated from the samples knows what the edge
        bins hold (e.g. every speed above the last bin's, not only its own).
        Default: the box itself.

    Cells are numbered in C order of the bin multi-index (the last dimension
    varies fastest).
    """

    def __init__(self, low, high, bins, periodic=None, extent_low=None, extent_high=None):
        low = np.asarray(low, dtype=np.float64).ravel()
        high = np.asarray(high, dtype=np.float64).ravel()
        b = np.asarray(bins).ravel()
        d = low.size
        if high.size != d or b.size != d or d == 0:
            raise ValueError(f"low, high and bins must have the same positive length, got {low.size}, {high.size}, {b.size}")
        if b.dtype.kind not in "iu" or np.any(b < 1):
            raise ValueError(f"bins must be positive integers, got {bins!r}")
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(high > low)):
            raise ValueError("the box must be finite with high > low in every dimension")
        per = np.zeros(d, dtype=bool) if periodic is None else np.asarray(periodic, dtype=bool).ravel()
        if per.size != d:
            raise ValueError(f"periodic must have length {d}, got {per.size}")
        self.low, self.high, self.bins, self.periodic = low, high, b.astype(np.int64), per
        self.width = (high - low) / self.bins
        ext_lo = low.copy() if extent_low is None else np.asarray(extent_low, dtype=np.float64).ravel()
        ext_hi = high.copy() if extent_high is None else np.asarray(extent_high, dtype=np.float64).ravel()
        if ext_lo.size != d or ext_hi.size != d:
            raise ValueError(f"extent_low and extent_high must have length {d}")
        if np.any(ext_lo > low + self.width) or np.any(ext_hi < high - self.width):
            raise ValueError("the extent must reach at least into the first and last bins")
        # a periodic dimension has no edge bins
        ext_lo[per], ext_hi[per] = low[per], high[per]
        self.extent_low, self.extent_high = ext_lo, ext_hi
        self.shape = tuple(int(v) for v in self.bins)
        self.n_cells = int(np.prod(self.bins))
        self.n_dims = d
        self.strides = np.array([int(np.prod(self.bins[i + 1:])) for i in range(d)], dtype=np.int64)

    def __repr__(self):
        return f"UniformDiscretizer(bins={self.shape}, n_cells={self.n_cells})"

    def _check_points(self, X):
        X = np.asarray(X, dtype=np.float64)
        if X.ndim == 1 and self.n_dims == 1:
            X = X[:, None]
        if X.ndim != 2 or X.shape[1] != self.n_dims:
            raise ValueError(f"points must have shape (n, {self.n_dims}), got {X.shape}")
        return X

    def multi_index(self, X) -> np.ndarray:
        """(n, d) bin index of each point in each dimension."""
        return self.unravel(self.transform(X))

    def transform(self, X) -> np.ndarray:
        """(n,) int64 cell index of each point (n, d)."""
        X = np.ascontiguousarray(self._check_points(X))
        out = np.empty(X.shape[0], dtype=np.int64)
        _transform(X, self.low, self.width, self.bins, self.periodic, self.strides, out)
        return out

    def unravel(self, cells) -> np.ndarray:
        """(n, d) bin multi-index of cell indices (n,)."""
        c = np.asarray(cells, dtype=np.int64)
        return (c[:, None] // self.strides) % self.bins

    def ravel(self, multi) -> np.ndarray:
        return np.asarray(multi, dtype=np.int64) @ self.strides

    def cell_low(self, cells=None) -> np.ndarray:
        """(n, d) lower corner of the cells (all cells when None)."""
        cells = np.arange(self.n_cells) if cells is None else cells
        return self.low + self.unravel(cells) * self.width

    def centers(self, cells=None) -> np.ndarray:
        """(n, d) centres of the cells (all cells, in index order, when None)."""
        return self.cell_low(cells) + 0.5 * self.width

    def cell_bounds(self, cells=None):
        """(lo, hi), each (n, d): what the cells stand for, edge bins to the extent."""
        cells = np.arange(self.n_cells) if cells is None else np.asarray(cells, dtype=np.int64)
        m = self.unravel(cells)
        lo = self.low + m * self.width
        hi = lo + self.width
        lo = np.where(m == 0, np.minimum(lo, self.extent_low), lo)
        hi = np.where(m == self.bins - 1, np.maximum(hi, self.extent_high), hi)
        return lo, hi

    def sample(self, cells, k: int, rng) -> np.ndarray:
        """``k`` points uniform in each cell: (len(cells) * k, d), cell-major.

        Edge bins are sampled over their whole extent (see ``extent_low``).
        """
        lo, hi = self.cell_bounds(cells)
        u = rng.random((lo.shape[0], k, self.n_dims))
        return (lo[:, None, :] + u * (hi - lo)[:, None, :]).reshape(-1, self.n_dims)

    def project(self, dims):
        """The discretizer of a subset of dimensions and the map cell -> sub-cell.

        Returns ``(sub, mapping)`` with ``mapping`` (n_cells,) int64: e.g. the
        (x, y, theta) cell of each (x, y, theta, v) cell for partial observation.
        """
        dims = [int(i) for i in np.atleast_1d(dims)]
        if len(set(dims)) != len(dims) or min(dims) < 0 or max(dims) >= self.n_dims:
            raise ValueError(f"dims must be distinct indices in [0, {self.n_dims}), got {dims}")
        sub = UniformDiscretizer(self.low[dims], self.high[dims], self.bins[dims], self.periodic[dims],
                                 self.extent_low[dims], self.extent_high[dims])
        mapping = self.unravel(np.arange(self.n_cells))[:, dims] @ sub.strides
        return sub, mapping


@dataclass(frozen=True, eq=False)
class EstimatedModel:
    """The estimated MDP of a discretized domain.

    World states ``0 .. n_cells-1`` are the cells; ``success_state = n_cells``
    and ``failure_state = n_cells + 1`` are absorbing and terminal.

    Attributes
    ----------
    mdp : TabularMDP with ``n_cells + 2`` states, horizon = the domain's
        ``max_steps``, discount 1.
    reward : (W, A) expected true reward: success reward x P(success | s, a).
    discretizer : the :class:`UniformDiscretizer`.
    valid_samples : (n_cells,) number of sampled states per cell the system can
        occupy (0: the cell is unreachable, and every action leads to failure).
    samples_per_cell : the number drawn per cell and action.
    """

    mdp: TabularMDP
    reward: np.ndarray
    discretizer: UniformDiscretizer
    valid_samples: np.ndarray
    samples_per_cell: int

    @property
    def n_cells(self) -> int:
        return self.discretizer.n_cells

    @property
    def success_state(self) -> int:
        return self.n_cells

    @property
    def failure_state(self) -> int:
        return self.n_cells + 1

    def observation(self, dims) -> np.ndarray:
        """(W,) observation index of each world state when only ``dims`` are seen.

        Cells map to their sub-cell (0 .. L-1); the success and failure states to
        L and L+1. Pass as ``observation=`` to :func:`hirl.rl.q_learning`.
        """
        sub, mapping = self.discretizer.project(dims)
        return np.concatenate([mapping, [sub.n_cells, sub.n_cells + 1]]).astype(np.int64)


@nb.njit(cache=True)
def _aggregate(targets, n_rows, K, failure, indptr, indices, data):
    """CSR rows from K sampled targets per row (-1 = discarded sample)."""
    buf = np.empty(K, dtype=np.int64)
    nnz = indptr[0]
    for r in range(n_rows):
        m = 0
        for k in range(K):
            t = targets[r * K + k]
            if t >= 0:
                buf[m] = t
                m += 1
        if m == 0:
            indices[nnz] = failure
            data[nnz] = 1.0
            nnz += 1
        else:
            b = np.sort(buf[:m])
            j = 0
            while j < m:
                j2 = j
                while j2 < m and b[j2] == b[j]:
                    j2 += 1
                indices[nnz] = b[j]
                data[nnz] = (j2 - j) / m
                nnz += 1
                j = j2
        indptr[r + 1] = nnz
    return nnz


def estimate_model(domain, discretizer: UniformDiscretizer, *, samples_per_cell: int = 16,
                   seed: int = 0, initial_samples: int = 1000, success_reward: float = 1.0,
                   chunk_cells: int = 2048, progress: bool = False) -> EstimatedModel:
    """Estimate the tabular MDP of ``domain`` discretized by ``discretizer``.

    For each cell, ``samples_per_cell`` points uniform in the cell are made
    states (``domain.from_coordinates``); states the system cannot occupy
    (``domain.valid``) are discarded; each remaining state is stepped once with
    every action. A row ``P(. | cell, a)`` is the histogram of the next cells,
    with success and failure sent to the two absorbing states; a cell without
    any valid sample fails under every action. Deterministic given ``seed``.

    Cost: ``n_cells * n_actions * samples_per_cell`` simulator steps, done in
    chunks of ``chunk_cells`` cells.
    """
    if isinstance(samples_per_cell, bool) or int(samples_per_cell) != samples_per_cell or samples_per_cell < 1:
        raise ValueError(f"samples_per_cell must be a positive integer, got {samples_per_cell!r}")
    if isinstance(initial_samples, bool) or int(initial_samples) != initial_samples or initial_samples < 1:
        raise ValueError(f"initial_samples must be a positive integer, got {initial_samples!r}")
    K, A, C = int(samples_per_cell), int(domain.n_actions), discretizer.n_cells
    success, failure = C, C + 1
    W = C + 2
    rng = np.random.default_rng(seed)
    n_rows = C * A
    indptr = np.zeros(W * A + 1, dtype=np.int64)
    indices = np.empty(n_rows * K + 2 * A, dtype=np.int64)
    data = np.empty(n_rows * K + 2 * A)
    R = np.zeros((W, A))
    valid_count = np.zeros(C, dtype=np.int64)
    has_valid = hasattr(domain, "valid")
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=C, desc="estimating model", unit="cell", leave=False)
    chunk = max(1, int(chunk_cells))
    for c0 in range(0, C, chunk):
        cells = np.arange(c0, min(C, c0 + chunk))
        nc = cells.size
        X = discretizer.sample(cells, K, rng)
        S = np.asarray(domain.from_coordinates(X))
        ok = np.asarray(domain.valid(S), dtype=bool) if has_valid else np.ones(nc * K, dtype=bool)
        valid_count[cells] = ok.reshape(nc, K).sum(axis=1)
        # (cell, action, sample) order: the K samples of a row are contiguous
        D = S.shape[1]
        S_rep = np.broadcast_to(S.reshape(nc, 1, K, D), (nc, A, K, D)).reshape(-1, D)
        acts = np.broadcast_to(np.arange(A)[None, :, None], (nc, A, K)).reshape(-1)
        ok_rep = np.broadcast_to(ok.reshape(nc, 1, K), (nc, A, K)).reshape(-1)
        nxt, succ, fail = domain.step_batch(S_rep, acts, rng)
        tgt = discretizer.transform(domain.coordinates(nxt))
        tgt[np.asarray(succ, dtype=bool)] = success
        tgt[np.asarray(fail, dtype=bool) & ~np.asarray(succ, dtype=bool)] = failure
        tgt[~ok_rep] = -1
        r0 = c0 * A
        sub_ptr = np.empty(nc * A + 1, dtype=np.int64)
        sub_ptr[0] = indptr[r0]
        _aggregate(tgt, nc * A, K, failure, sub_ptr, indices, data)
        indptr[r0 + 1: r0 + nc * A + 1] = sub_ptr[1:]
        n_ok = np.maximum(ok_rep.reshape(nc, A, K).sum(axis=2), 1)
        R[cells] = success_reward * (np.asarray(succ).reshape(nc, A, K) & ok_rep.reshape(nc, A, K)).sum(axis=2) / n_ok
        if bar is not None:
            bar.update(nc)
    if bar is not None:
        bar.close()
    # absorbing success and failure states
    nnz = indptr[n_rows]
    for k, s in enumerate((success, failure)):
        for a in range(A):
            row = n_rows + k * A + a
            indices[nnz] = s
            data[nnz] = 1.0
            nnz += 1
            indptr[row + 1] = nnz
    P = sp.csr_array((data[:nnz], indices[:nnz], indptr), shape=(W * A, W))
    starts = domain.reset_batch(int(initial_samples), rng)
    c_init = discretizer.transform(domain.coordinates(starts))
    p0 = np.bincount(c_init, minlength=W).astype(np.float64)
    p0 /= p0.sum()
    terminal = np.zeros(W, dtype=bool)
    terminal[[success, failure]] = True
    mdp = TabularMDP.create(P, p0, horizon=int(domain.max_steps), discount=1.0,
                            terminal=terminal, n_actions=A)
    return EstimatedModel(mdp, R, discretizer, valid_count, K)


@dataclass
class RolloutResult:
    """Outcome of :meth:`RolloutEvaluator.rollout`: (n_policies, episodes) arrays."""

    success: np.ndarray
    failure: np.ndarray
    steps: np.ndarray

    @property
    def success_rate(self) -> np.ndarray:
        return self.success.mean(axis=1)


class RolloutEvaluator:
    """Success rates of greedy tabular policies, rolled out in the real simulator.

    Parameters
    ----------
    domain : a batch domain (see the module docstring).
    discretizer : maps the domain's coordinates to cells.
    episodes : episodes per policy.
    seed : the start states and noise of the episodes; every call uses the
        same ones (and, if the domain has ``noise_streams``, episode ``e`` sees
        the same noise under every policy: common random numbers).
    observation : None, (n_cells,) or (n_progress, n_cells) int: the Q-table
        row a policy reads in each cell (default: the cell itself). The 2-d form
        is for augmented policies and needs ``advance``.
    advance : (n_progress, n_cells) int, optional: the progress after entering
        a cell with a given progress (applied at the start state and after
        every step; progress starts at 0).
    horizon : steps per episode (default ``domain.max_steps``).

    Calling the evaluator with ``Q`` (n, L, A) returns the (n,) success rates
    of the greedy policies ``Q.argmax(-1)`` (ties to the lowest action), so
    ``q_learning(..., evaluator=RolloutEvaluator(...))`` works.
    """

    def __init__(self, domain, discretizer: UniformDiscretizer, *, episodes: int = 100, seed: int = 0,
                 observation=None, advance=None, horizon: int | None = None):
        if isinstance(episodes, bool) or int(episodes) != episodes or episodes < 1:
            raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
        self.domain = domain
        self.discretizer = discretizer
        self.episodes = int(episodes)
        self.seed = int(seed)
        C = discretizer.n_cells
        if observation is None:
            obs = np.arange(C, dtype=np.int64)[None, :]
        else:
            obs = np.asarray(observation)
            if obs.dtype.kind not in "iu":
                raise ValueError("observation must be an integer array")
            if obs.ndim == 1:
                if obs.shape[0] < C:
                    raise ValueError(f"observation must cover the {C} cells, got {obs.shape[0]} entries")
                obs = obs[None, :C]
            elif obs.ndim != 2 or obs.shape[1] != C:
                raise ValueError(f"a 2-d observation must have shape (n_progress, {C}), got {obs.shape}")
        self.observation = obs.astype(np.int64)
        P = self.observation.shape[0]
        if advance is None:
            if P != 1:
                raise ValueError("an augmented observation (n_progress, n_cells) needs `advance`")
            self.advance = None
        else:
            adv = np.asarray(advance)
            if adv.shape != (P, C) or adv.dtype.kind not in "iu":
                raise ValueError(f"advance must be an integer array of shape ({P}, {C}), got {adv.shape}")
            if adv.min() < 0 or adv.max() >= P:
                raise ValueError(f"advance values must lie in [0, {P})")
            self.advance = adv.astype(np.int64)
        T = domain.max_steps if horizon is None else horizon
        if isinstance(T, bool) or int(T) != T or T < 1:
            raise ValueError(f"horizon must be a positive integer, got {T!r}")
        self.horizon = int(T)

    def __call__(self, Q) -> np.ndarray:
        Q = np.asarray(Q)
        if Q.ndim != 3:
            raise ValueError(f"Q must have shape (n, L, A), got {Q.shape}")
        return self.rollout(Q.argmax(axis=2)).success_rate

    def rollout(self, policy) -> RolloutResult:
        """Roll out deterministic tabular policies ``policy`` (n, L) of Q-table rows."""
        pol = np.asarray(policy)
        if pol.ndim == 1:
            pol = pol[None, :]
        if pol.ndim != 2 or pol.dtype.kind not in "iu":
            raise ValueError(f"policy must be an integer array (n, L), got {pol.shape}")
        if self.observation.max() >= pol.shape[1]:
            raise ValueError(f"the observation reads row {self.observation.max()} of a {pol.shape[1]}-row policy")
        n, E = pol.shape[0], self.episodes
        dom, disc = self.domain, self.discretizer
        rng = np.random.default_rng(self.seed)
        starts = np.asarray(dom.reset_batch(E, rng))
        N = n * E
        S = np.tile(starts, (n, 1))
        pid = np.repeat(np.arange(n), E)
        crn = hasattr(dom, "noise_streams")
        if crn:
            ep_seeds = rng.integers(0, 2**63 - 1, size=E)
            noise = np.tile(dom.noise_streams(ep_seeds), n)
        else:
            noise = rng
        success = np.zeros(N, dtype=bool)
        failure = np.zeros(N, dtype=bool)
        steps = np.zeros(N, dtype=np.int64)
        alive = np.arange(N)
        cells = disc.transform(dom.coordinates(S))
        prog = np.zeros(N, dtype=np.int64)
        if self.advance is not None:
            prog = self.advance[prog, cells]
        obs = self.observation
        for t in range(self.horizon):
            if alive.size == 0:
                break
            rows = obs[prog[alive], cells[alive]]
            a = pol[pid[alive], rows]
            if crn:
                st = noise[alive]
                nxt, s_ok, s_bad = dom.step_batch(S[alive], a, st)
                noise[alive] = st
            else:
                nxt, s_ok, s_bad = dom.step_batch(S[alive], a, noise)
            S[alive] = nxt
            steps[alive] += 1
            s_ok = np.asarray(s_ok, dtype=bool)
            s_bad = np.asarray(s_bad, dtype=bool) & ~s_ok
            success[alive[s_ok]] = True
            failure[alive[s_bad]] = True
            keep = ~(s_ok | s_bad)
            alive = alive[keep]
            c_new = disc.transform(dom.coordinates(nxt[keep]))
            cells[alive] = c_new
            if self.advance is not None:
                prog[alive] = self.advance[prog[alive], c_new]
        return RolloutResult(success.reshape(n, E), failure.reshape(n, E), steps.reshape(n, E))
