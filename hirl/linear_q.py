"""Linear Q-learning in the real simulator over a feature map: the book's one learner.

Every continuous domain learns here: ``Q(s, a) = w[a] . phi(s)`` over features
of the continuous coordinates, stepping the real simulator (numba, batched over
seeds, one random stream per seed). The feature maps are instances of one
interface (:class:`FeatureMap`): one-hot cells (:class:`CellFeatures`, with which
this *is* the tabular learner :func:`hirl.simulated_rl.simulated_q_learning`,
bit for bit), tile coding (:class:`TileFeatures`), normalized Gaussian RBFs
(:class:`RBFFeatures`) and the Fourier basis (:class:`FourierFeatures`). Options:
optimistic initial values (``q_init``), Watkins's Q(lambda) (``trace_decay``),
and budgets in simulator steps (``steps``; every result carries each seed's
cumulative steps at each check, so curves can be drawn against time-steps).

Feature maps
------------
:class:`RBFFeatures` -- Gaussian RBFs on a uniform grid of centres over the
domain's coordinates (:attr:`CompiledDomain.coordinates`; for parking: body
centre x, y [m], heading theta [rad], speed v [m/s]):

- per dimension ``n_centres[d]`` centres. A bounded dimension has them at
  ``linspace(low, high, n)`` (spacing ``h = (high - low) / (n - 1)``); a
  periodic one (heading) at ``low + (k + 1/2) h`` with ``h = (high - low) / n``,
  and distances are wrapped to the nearest image. The width (standard
  deviation) is the spacing ``h``: ``g_d(k) = exp(-((x_d - c_k) / h)^2 / 2)``.
- a bounded coordinate outside ``[low, high]`` is first clamped to it (as the
  edge bins of :class:`hirl.discretize.UniformDiscretizer` stand for
  everything beyond them).
- the feature of centre ``k = (k_1, ..., k_D)`` is the normalized product
  ``phi_k(x) = prod_d g_d(k_d) / sum_k' prod_d g_d(k'_d)`` (C order of ``k``,
  last dimension fastest), so ``sum_k phi_k(x) = 1``. Why normalized: ``Q(s, a)``
  is then a weighted *average* of the weights near ``s``, the initial weight is
  the initial Q value, and the change a step makes to ``Q(s, a)`` itself,
  ``alpha * delta * |phi(s)|^2 <= alpha * delta``, is at most the tabular one
  (equal for one-hot features), so the tabular learning rate 0.1 keeps its
  meaning.
- ``dims`` keeps a subset of the coordinates (partial observation drops the
  speed: ``dims=[0, 1, 2]``).
- truncation, for speed: only the centres within ``cutoff`` widths of the point
  in every dimension are evaluated (a product of per-dimension windows of at
  most ``floor(2 cutoff) + 1`` centres) and the kept ones are renormalized.
  Because the Gaussian and the normalization factorize over dimensions, the
  truncated features are exactly ``phi`` restricted to the window and divided
  by ``prod_d (1 - eps_d)``, where ``eps_d`` is the share of dimension ``d``'s
  Gaussian mass beyond the cutoff. The cost: ``|phi_trunc - phi|_1 =
  2 (1 - prod_d (1 - eps_d))``, and with ``eps_d <= beta(cutoff) = T / (T + 1 +
  exp(-1/2))``, ``T = 2 sum_{m >= 0} exp(-(cutoff + m)^2 / 2)`` (the omitted
  centres are beyond ``cutoff`` widths on either side; the kept ones include
  the two neighbours of the point, of mass >= 1 + exp(-1/2)), this is at most
  :meth:`RBFFeatures.truncation_bound` (0.056 for cutoff 3 when two dimensions
  are truncated, as for parking: y and v have fewer centres than a window).
  Every Q value then moves by at most ``bound * max |w|``.

:class:`CellFeatures` -- the exact one-hot feature of the cell of a
:class:`hirl.discretize.UniformDiscretizer` (optionally of the sub-grid of
``dims``). With it the linear learner *is* the tabular one, bit for bit (tested).

:func:`hirl.parking.parking_features` -- the book's fixed RBF choice for the car (decided
before any result): x and y every 0.2 m over the parking discretizer's bounds,
12 headings (30 degrees apart, one at 0), 3 speeds over [-0.3, 0.3] m/s.

Learner: :func:`linear_q_learning`
-------------------------------
The augmented state (progress ``j`` of Algorithm 3, from an ``advance`` (P, C)
table over cells) has one weight block per progress value:
``Q(s, j, a) = w[j, :, a] . phi(s)``; weights ``(n_seeds, P, F, A)``. Linear
semi-gradient Q-learning, ``w[j, :, a] += alpha (target - Q(s, j, a)) phi(s)``
with ``target = r + gamma max_a' Q(s', j', a')``; no bootstrap after success or
failure, and the episode cap (a time limit) bootstraps. Per step the reward
``reward[j, c]`` of (progress, cell of s) plus ``success_reward`` /
``failure_reward`` on the step that ends so; the progress is updated on the cell
of the continuous state after every step. Exploration, start states and
process noise use one stream per seed (the tabular learner is this learner on
one-hot cells). With ``trace_decay = lambda > 0``: Watkins's Q(lambda) with
accumulating traces on (progress block, feature, action), ``z <- gamma lambda z``
before ``z[j, :, a] += phi(s)`` when the action taken is greedy (ties count as
greedy), ``z <- 0`` when it is exploratory, and every weight moves by
``alpha delta z``; entries that decay to ``trace_tol`` or below are dropped, and
the traces are reset at every episode start.

Evaluation, the one rollout engine: :class:`LinearRolloutEvaluator` rolls out
the greedy policy of any feature map's weights (a table is its one-hot case;
ties to the lowest action) in the real simulator on the same start states and
common random numbers as :class:`hirl.discretize.RolloutEvaluator` with the same
``seed``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numba as nb
import numpy as np

from .discretize import RolloutResult, UniformDiscretizer
from .rl import check_learner_settings
from .simulated_rl import CompiledDomain, cell_index, reward_table  # shared with the tabular learner
from .streams import epsilon_greedy, keyed_rng, next_uniform, seed_streams, sub_seed
from .validation import check_int, check_real

U = np.uint64  # an index known to be >= 0 (see _fourier_kernel)

__all__ = ["FeatureMap", "RBFFeatures", "CellFeatures", "TileFeatures", "FourierFeatures", "LinearQResult", "linear_q_learning",
           "LinearRolloutEvaluator"]


# --- feature kernels ----------------------------------------------------------------
# A feature kernel is an njit function
#     kernel(x (d,), ip int64[:], fp float64[:], iwork int64[:], fwork float64[:],
#            idx int64[:], val float64[:]) -> m
# writing the m active features of the coordinate point x (indices into 0..F-1 and
# values) to idx[:m], val[:m]; ip and fp are the map's packed parameters and
# iwork/fwork scratch space. The learner and the evaluator take any such kernel.


@nb.njit(cache=True)
def _rbf_kernel(x, ip, fp, iwork, fwork, idx, val):
    # ip: [D, dims(D), n(D), periodic(D), strides(D), maxwin]; fp: [low(D), high(D), h(D), cutoff]
    D = ip[0]
    maxwin = ip[1 + 4 * D]
    cutoff = fp[3 * D]
    wins = iwork[D * maxwin:]  # window sizes
    for d in range(D):
        xd = x[ip[1 + d]]
        n = ip[1 + D + d]
        per = ip[1 + 2 * D + d]
        lo = fp[d]
        hi = fp[D + d]
        h = fp[2 * D + d]
        base = d * maxwin
        w = 0
        if n == 1:
            iwork[base] = 0
            fwork[base] = 1.0
            w = 1
        elif per != 0:
            u = (xd - lo) / h - 0.5  # centre k sits at u = k
            u = u - n * np.floor(u / n)
            if cutoff <= 0.0 or 2.0 * cutoff + 1.0 >= n:
                half = 0.5 * n
                for k in range(n):
                    dd = u - k
                    if dd >= half:
                        dd -= n
                    elif dd < -half:
                        dd += n
                    iwork[base + w] = k
                    fwork[base + w] = np.exp(-0.5 * dd * dd)
                    w += 1
            else:
                k0 = int(np.ceil(u - cutoff))
                k1 = int(np.floor(u + cutoff))
                for k in range(k0, k1 + 1):
                    dd = u - k
                    kk = k % n
                    iwork[base + w] = kk
                    fwork[base + w] = np.exp(-0.5 * dd * dd)
                    w += 1
        else:
            if xd < lo:
                xd = lo
            elif xd > hi:
                xd = hi
            u = (xd - lo) / h
            k0 = 0
            k1 = n - 1
            if cutoff > 0.0:
                a = int(np.ceil(u - cutoff))
                b = int(np.floor(u + cutoff))
                if a > k0:
                    k0 = a
                if b < k1:
                    k1 = b
            for k in range(k0, k1 + 1):
                dd = u - k
                iwork[base + w] = k
                fwork[base + w] = np.exp(-0.5 * dd * dd)
                w += 1
        s = 0.0
        for q in range(w):
            s += fwork[base + q]
        for q in range(w):
            fwork[base + q] /= s
        wins[d] = w
    # Expand the product, last dimension first (C order: dimension 0 varies slowest).
    # In place: the copies for q >= 1 go beyond the m entries so far, then q = 0 scales them.
    m = 1
    idx[0] = 0
    val[0] = 1.0
    for d in range(D - 1, -1, -1):
        w = wins[d]
        base = d * maxwin
        stride = ip[1 + 3 * D + d]
        for q in range(w - 1, 0, -1):
            kk = iwork[base + q] * stride
            g = fwork[base + q]
            off = q * m
            for p in range(m):
                idx[off + p] = idx[p] + kk
                val[off + p] = val[p] * g
        kk = iwork[base] * stride
        g = fwork[base]
        for p in range(m):
            idx[p] += kk
            val[p] *= g
        m *= w
    return m


@nb.njit(cache=True)
def _cell_kernel(x, ip, fp, iwork, fwork, idx, val):
    # ip: [D, dims(D), bins(D), periodic(D), strides(D), use_lookup, lookup(C)]; fp: [low(D), width(D)].
    # The same arithmetic as UniformDiscretizer.transform, so the cell is the same.
    D = ip[0]
    c = 0
    for d in range(D):
        bins = ip[1 + D + d]
        k = int(np.floor((x[ip[1 + d]] - fp[d]) / fp[D + d]))
        if ip[1 + 2 * D + d] != 0:
            k %= bins
        elif k < 0:
            k = 0
        elif k >= bins:
            k = bins - 1
        c += k * ip[1 + 3 * D + d]
    if ip[1 + 4 * D] != 0:  # a table row per cell (the tabular learner's observation)
        c = ip[2 + 4 * D + c]
    idx[0] = c
    val[0] = 1.0
    return 1


@nb.njit(cache=True, error_model="numpy")
def _tile_kernel(x, ip, fp, iwork, fwork, idx, val):
    # ip: [D, dims(D), bins(D), periodic(D), tiles(D), strides(D), disp(D), n_tilings, per_tiling];
    # fp: [low(D), width(D), shift(D, n_tilings)]. Tiling t is the base grid shifted by
    # shift[d, t] = (t * disp_d mod n) / n of a bin in dimension d; a bounded dimension has
    # bins + 1 tiles so the shifted grid covers it. Why this shape (the kernel was a third of a
    # tile learner's step): the shifts are a table (TileFeatures computes them with the
    # arithmetic this kernel once did per point, so the same bits), dimension by dimension the
    # point is scaled once and the tilings run in a loop without branches for a bounded
    # dimension (the compiler does them as vectors), idx accumulating the tile index (integer
    # sums: any order is exact); a periodic bin is reduced with a division only when it left
    # [0, bins). error_model "numpy": no zero-division checks (width > 0 and bins >= 1 are
    # validated), whose error paths kept reference counting of every array argument in the
    # compiled kernel. Indices are unsigned (U: no test for negative indexing).
    D = ip[0]
    nt = ip[1 + 6 * D]
    per_tiling = ip[2 + 6 * D]
    inv = 1.0 / nt
    for t in range(nt):
        idx[U(t)] = t * per_tiling
        val[U(t)] = inv
    for d in range(D):
        u = (x[U(ip[U(1 + d)])] - fp[U(d)]) / fp[U(D + d)]  # the point in bin units
        bins = ip[U(1 + D + d)]
        stride = ip[U(1 + 4 * D + d)]
        sh = 2 * D + d * nt  # where shift[d, 0] sits in fp
        if ip[U(1 + 2 * D + d)] != 0:
            for t in range(nt):
                k = int(np.floor(u + fp[U(sh + t)]))
                if k < 0 or k >= bins:
                    k %= bins
                idx[U(t)] += k * stride
        else:
            for t in range(nt):
                k = int(np.floor(u + fp[U(sh + t)]))
                idx[U(t)] += min(max(k, 0), bins) * stride
    return nt


@nb.njit(cache=True, inline="always")
def _fourier_grid(x, ip, fp, fwork):
    # fwork <- exp(i c w_d) of every dimension, then their products over the grid of c (below)
    # ip: [D, dims(D), periodic(D), K, n, position in fwork of feature k's grid value (K)];
    # fp: [low(D), span(D), frequency unit (D: pi bounded, 2 pi periodic), scale(K)].
    # Feature k = scale_k cos(sum_d c_kd w_d) (or sin), w_d = unit_d u_d, u the point scaled
    # to [0, 1]. Why by products: cos/sin of the sum is the real/imaginary part of
    # prod_d exp(i c_kd w_d). exp(i c w_d) for the dimension's c (0..n bounded, -n..n
    # periodic) takes 2 n trig calls per dimension; the products over the whole grid of
    # c are built one dimension at a time (a product per grid point, the cos and the sin
    # of a c share one), so a point costs about one complex product per grid point
    # instead of one cos per feature (equal to the sum's cos up to rounding).
    # Every computed index into fwork is cast to unsigned (U): a signed index costs a test
    # for Python's negative indexing on every access, which was half of this kernel's time.
    D = ip[0]
    n = ip[2 + 2 * D]
    # fwork: per dimension its exp(i c w_d) (re, im) from its lowest c up, then the grid
    t = 0
    for d in range(D):
        u = (x[ip[1 + d]] - fp[d]) / fp[D + d]
        per = ip[1 + D + d] != 0
        if per:
            u -= np.floor(u)
        elif u < 0.0:
            u = 0.0
        elif u > 1.0:
            u = 1.0
        w = fp[2 * D + d] * u
        z = t + 2 * n if per else t  # where c = 0 sits
        fwork[U(z)] = 1.0
        fwork[U(z + 1)] = 0.0
        for c in range(1, n + 1):
            cr = np.cos(c * w)
            ci = np.sin(c * w)
            fwork[U(z + 2 * c)] = cr
            fwork[U(z + 2 * c + 1)] = ci
            if per:
                fwork[U(z - 2 * c)] = cr
                fwork[U(z - 2 * c + 1)] = -ci
        t += 2 * (2 * n + 1) if per else 2 * (n + 1)
    G = t  # the grid starts here; grid point (c_0, ..., c_{D-1}), last dimension fastest
    size = 0
    e = 0
    for d in range(D):
        L = 2 * n + 1 if ip[1 + D + d] != 0 else n + 1
        if d == 0:
            for c in range(L):
                fwork[U(G + 2 * c)] = fwork[U(2 * c)]
                fwork[U(G + 2 * c + 1)] = fwork[U(2 * c + 1)]
            size = L
        else:  # in place, from the top: point p * L + c = point p times exp(i c w_d)
            for p in range(size - 1, -1, -1):
                gr = fwork[U(G + 2 * p)]
                gi = fwork[U(G + 2 * p + 1)]
                for c in range(L - 1, -1, -1):
                    ar = fwork[U(e + 2 * c)]
                    ai = fwork[U(e + 2 * c + 1)]
                    q = G + 2 * (p * L + c)
                    fwork[U(q)] = gr * ar - gi * ai
                    fwork[U(q + 1)] = gr * ai + gi * ar
            size *= L
        e += 2 * L


@nb.njit(cache=True)
def _fourier_kernel(x, ip, fp, iwork, fwork, idx, val):
    _fourier_grid(x, ip, fp, fwork)
    D = ip[0]
    K = ip[1 + 2 * D]
    p0 = 3 + 2 * D
    f0 = 3 * D
    for k in range(K):
        idx[k] = k
        val[k] = fp[U(f0 + k)] * fwork[U(ip[U(p0 + k)])]
    return K


@nb.njit(cache=True)
def _fourier_q(x, ip, fp, iwork, fwork, Wb, q):
    # Q(x, .) = Wb' phi(x) without writing phi out (the evaluator's greedy choice): each
    # feature's value is formed as in _fourier_kernel and multiplied into the sums in the
    # order of _qvals, so the values are the same bits as the kernel followed by _qvals
    _fourier_grid(x, ip, fp, fwork)
    D = ip[0]
    K = ip[1 + 2 * D]
    _qsum(Wb, ip[3 + 2 * D:3 + 2 * D + K], fp[3 * D:3 * D + K], K, q, fwork, True)


@nb.njit(cache=True)
def _no_q(x, ip, fp, iwork, fwork, Wb, q):
    # the q_kernel of a map without one (never called: the evaluator sums Q over the active features)
    pass


@nb.njit(cache=True)
def _dense(kernel, X, ip, fp, iwork, fwork, idx, val, out):
    for i in range(X.shape[0]):
        m = kernel(X[i], ip, fp, iwork, fwork, idx, val)
        for k in range(m):
            out[i, idx[k]] += val[k]


class FeatureMap:
    """The one interface of the learner's feature maps (see the kernel protocol above).

    A map reads a coordinate vector of length ``n_inputs`` and has ``n_features``
    features of which at most ``max_active`` are non-zero at a point. The learner
    and the evaluator call only ``kernel`` with the packed ``ip``/``fp``;
    :meth:`initial_weights` says which weights give every state the value ``q_init``.
    Instances: :class:`CellFeatures`, :class:`TileFeatures`, :class:`RBFFeatures`,
    :class:`FourierFeatures`.
    """

    kernel: Callable
    ip: np.ndarray
    fp: np.ndarray
    n_inputs: int      # length of the coordinate vector the map reads
    n_features: int    # F
    max_active: int    # an upper bound on the active features of a point
    #: every point has all F features active, as indices 0..F-1 in order (the Fourier basis):
    #: the learner then keeps its traces by progress block, not entry by entry
    dense: bool = False
    #: optional njit ``q_kernel(x, ip, fp, iwork, fwork, Wb (F, A), q (A,))`` writing Q(x, .)
    #: with the same bits as ``kernel`` followed by the sum over the active features (the
    #: evaluator then calls it instead)
    q_kernel = None
    iwork_size: int
    fwork_size: int

    def initial_weights(self, q_init: float) -> np.ndarray:
        """(F,) weights with ``Q(s) = q_init`` at every point: every weight ``q_init``
        for the maps whose features sum to 1 (cells, tiles, RBFs)."""
        return np.full(self.n_features, float(q_init))

    def _buffers(self):
        return (np.zeros(self.iwork_size, dtype=np.int64), np.zeros(self.fwork_size),
                np.zeros(self.max_active, dtype=np.int64), np.zeros(self.max_active))

    def _check_points(self, X):
        X = np.asarray(X, dtype=np.float64)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != self.n_inputs:
            raise ValueError(f"points must have shape (n, {self.n_inputs}), got {X.shape}")
        if not np.all(np.isfinite(X)):
            raise ValueError("points must be finite")
        return np.ascontiguousarray(X)

    def active(self, x):
        """The active features of one point ``x`` (n_inputs,): (indices (m,), values (m,))."""
        X = self._check_points(x)
        if X.shape[0] != 1:
            raise ValueError("active() takes one point")
        iw, fw, idx, val = self._buffers()
        m = self.kernel(X[0], self.ip, self.fp, iw, fw, idx, val)
        return idx[:m].copy(), val[:m].copy()

    def transform(self, X) -> np.ndarray:
        """(n, F) dense features of points ``X`` (n, n_inputs)."""
        X = self._check_points(X)
        out = np.zeros((X.shape[0], self.n_features))
        _dense(self.kernel, X, self.ip, self.fp, *self._buffers(), out)
        return out


def _as_int_vector(name, v, d):
    a = np.asarray(v)
    if a.ndim == 0:
        a = np.full(d, a)
    a = a.ravel()
    if a.size != d:
        raise ValueError(f"{name} must have length {d}, got {a.size}")
    if a.dtype.kind not in "iu":
        raise ValueError(f"{name} must be integers, got dtype {a.dtype}")
    return a.astype(np.int64)


def _check_box(low, high):
    """(low, high, d): the bounds as float vectors of one positive length d, finite, low < high."""
    low = np.asarray(low, dtype=np.float64).ravel()
    high = np.asarray(high, dtype=np.float64).ravel()
    d = low.size
    if d == 0 or high.size != d:
        raise ValueError(f"low and high must have the same positive length, got {low.size} and {high.size}")
    if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
        raise ValueError("low and high must be finite")
    if np.any(high <= low):
        raise ValueError(f"every dimension needs low < high, not so in dimensions "
                         f"{np.flatnonzero(high <= low).tolist()}")
    return low, high, d


def _check_dims(dims, d):
    if dims is None:
        return np.arange(d, dtype=np.int64)
    dd = np.atleast_1d(np.asarray(dims))
    if dd.ndim != 1 or dd.size == 0 or dd.dtype.kind not in "iu":
        raise ValueError(f"dims must be a non-empty sequence of coordinate indices, got {dims!r}")
    dd = dd.astype(np.int64)
    if len(set(dd.tolist())) != dd.size or dd.min() < 0 or dd.max() >= d:
        raise ValueError(f"dims must be distinct indices in [0, {d}), got {dd.tolist()}")
    return dd


class RBFFeatures(FeatureMap):
    """Normalized Gaussian RBFs on a uniform grid of centres (see the module docstring).

    Parameters
    ----------
    low, high : (d,) bounds per coordinate (units of the coordinates; for a
        periodic one, ``high - low`` is the period).
    n_centres : (d,) positive ints, centres per coordinate.
    periodic : (d,) bool, optional.
    dims : the coordinates used (default all); the others are ignored.
    cutoff : only the centres within ``cutoff`` widths per dimension are
        evaluated (>= 1; None: all centres, exact).

    Attributes: ``centres`` (list of (n_d,) arrays of the used dims), ``spacing``
    (D,) = the widths, ``n_features`` F = prod of the used ``n_centres``.
    """

    kernel = staticmethod(_rbf_kernel)

    def __init__(self, low, high, n_centres, periodic=None, *, dims=None, cutoff: float | None = 3.0):
        low, high, d = _check_box(low, high)
        n = _as_int_vector("n_centres", n_centres, d)
        if np.any(n < 1):
            raise ValueError(f"n_centres must be at least 1 per dimension, got {n.tolist()}")
        per = np.zeros(d, dtype=bool) if periodic is None else np.asarray(periodic, dtype=bool).ravel()
        if per.size != d:
            raise ValueError(f"periodic must have length {d}, got {per.size}")
        if cutoff is not None:
            if isinstance(cutoff, bool) or not np.isfinite(cutoff) or cutoff < 1.0:
                raise ValueError(f"cutoff must be a number of widths >= 1 (or None), got {cutoff!r}")
            cutoff = float(cutoff)
        dims = _check_dims(dims, d)
        self.low, self.high, self.n_centres, self.periodic = low, high, n, per
        self.dims, self.cutoff, self.n_inputs = dims, cutoff, d
        lo, hi, nn, pp = low[dims], high[dims], n[dims], per[dims]
        span = hi - lo
        h = np.where(pp, span / nn, np.where(nn > 1, span / np.maximum(nn - 1, 1), span))
        self.spacing = h
        self.centres = [lo[i] + (np.arange(nn[i]) + 0.5) * h[i] if pp[i]
                        else (np.linspace(lo[i], hi[i], nn[i]) if nn[i] > 1 else np.array([(lo[i] + hi[i]) / 2]))
                        for i in range(dims.size)]
        D = dims.size
        if cutoff is None:
            win = nn.copy()
        else:
            win = np.minimum(nn, int(np.floor(2 * cutoff)) + 1)
            win[pp & (2 * cutoff + 1 >= nn)] = nn[pp & (2 * cutoff + 1 >= nn)]
        self.window = win
        strides = np.array([int(np.prod(nn[i + 1:])) for i in range(D)], dtype=np.int64)
        maxwin = int(win.max())
        self.ip = np.concatenate([[D], dims, nn, pp.astype(np.int64), strides, [maxwin]]).astype(np.int64)
        self.fp = np.concatenate([lo, hi, h, [0.0 if cutoff is None else cutoff]]).astype(np.float64)
        self.n_features = int(np.prod(nn))
        self.max_active = int(np.prod(win))
        self.iwork_size, self.fwork_size = D * maxwin + D, D * maxwin

    def __repr__(self):
        return (f"RBFFeatures(n_centres={tuple(int(v) for v in self.n_centres[self.dims])}, "
                f"dims={self.dims.tolist()}, cutoff={self.cutoff}, n_features={self.n_features})")

    def untruncated(self) -> "RBFFeatures":
        """The same map evaluating every centre (``cutoff=None``)."""
        return RBFFeatures(self.low, self.high, self.n_centres, self.periodic, dims=self.dims, cutoff=None)

    def truncated_dims(self) -> np.ndarray:
        """Indices (into the used dims) whose window is smaller than the grid."""
        return np.flatnonzero(self.window < self.n_centres[self.dims])

    def truncation_bound(self) -> float:
        """Upper bound on ``|phi_trunc(x) - phi(x)|_1`` over all points (module docstring)."""
        if self.cutoff is None:
            return 0.0
        k = self.truncated_dims().size
        if k == 0:
            return 0.0
        m = np.arange(60)
        T = 2.0 * np.exp(-0.5 * (self.cutoff + m) ** 2).sum()
        beta = T / (T + 1.0 + np.exp(-0.5))
        return float(2.0 * (1.0 - (1.0 - beta) ** k))


class CellFeatures(FeatureMap):
    """One-hot feature of the cell of ``discretizer`` (F = its cells), or of the
    sub-grid of ``dims`` (:meth:`UniformDiscretizer.project`).

    ``lookup`` (optional, (C',) int over the cells of that grid): the feature of
    cell ``c`` is ``lookup[c]`` (F = ``lookup.max() + 1``), i.e. one weight row per
    *class* of cells: the tabular learner's ``observation`` (several cells may
    share a row). With it the linear learner is the tabular one, bit for bit.
    """

    kernel = staticmethod(_cell_kernel)

    def __init__(self, discretizer: UniformDiscretizer, *, dims=None, lookup=None):
        if not isinstance(discretizer, UniformDiscretizer):
            raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(discretizer).__name__}")
        d = discretizer.n_dims
        dims = _check_dims(dims, d)
        sub = discretizer if dims.size == d and np.all(dims == np.arange(d)) else discretizer.project(dims)[0]
        self.discretizer, self.sub, self.dims, self.n_inputs = discretizer, sub, dims, d
        D = dims.size
        if lookup is None:
            tail = [0]
            self.n_features = sub.n_cells
        else:
            lk = np.asarray(lookup)
            if lk.dtype.kind not in "iu" or lk.shape != (sub.n_cells,):
                raise ValueError(f"lookup must be an integer array of shape ({sub.n_cells},), "
                                 f"got {lk.dtype} {lk.shape}")
            if lk.min() < 0:
                raise ValueError("lookup rows must be non-negative")
            tail = np.concatenate([[1], lk.astype(np.int64)])
            self.n_features = int(lk.max()) + 1
        self.lookup = None if lookup is None else np.asarray(lookup, dtype=np.int64)
        self.ip = np.concatenate([[D], dims, sub.bins, sub.periodic.astype(np.int64), sub.strides,
                                  tail]).astype(np.int64)
        self.fp = np.concatenate([sub.low, sub.width]).astype(np.float64)
        self.max_active = 1
        self.iwork_size = self.fwork_size = 1

    def __repr__(self):
        return f"CellFeatures(dims={self.dims.tolist()}, n_features={self.n_features})"


class TileFeatures(FeatureMap):
    """Tile coding: ``n_tilings`` offset copies of a discretizer's grid, one active tile each.

    Tiling ``t`` shifts the grid by ``(t * (2 d + 1) mod n_tilings) / n_tilings`` of a
    bin in dimension ``d`` (odd displacements 1, 3, 5, ..., the asymmetric offsets
    Sutton and Barto recommend, which avoid the diagonal artefacts of equal shifts),
    so the tiles of all tilings together resolve ``n_tilings`` times finer than one
    grid while every update generalizes over a bin's width. Each active tile has
    value ``1 / n_tilings`` (the features sum to 1, as the normalized RBFs, so a
    weight is a Q value and ``q_init`` the initial one). A step moves ``Q(s, a)``
    itself by ``alpha delta |phi|^2 = alpha delta / n_tilings``: at the same
    ``learning_rate`` a state's own value moves ``n_tilings`` times less than a
    table's, the rest of the step generalizing to the neighbours. A bounded dimension has ``bins + 1``
    tiles per tiling (the shifted grid must cover the range; points beyond it are
    clamped, as the discretizer's edge bins are), a periodic one ``bins``.
    """

    kernel = staticmethod(_tile_kernel)

    def __init__(self, discretizer: UniformDiscretizer, n_tilings: int = 8, *, dims=None):
        if not isinstance(discretizer, UniformDiscretizer):
            raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(discretizer).__name__}")
        if isinstance(n_tilings, bool) or int(n_tilings) != n_tilings or n_tilings < 1:
            raise ValueError(f"n_tilings must be a positive integer, got {n_tilings!r}")
        d = discretizer.n_dims
        dims = _check_dims(dims, d)
        sub = discretizer if dims.size == d and np.all(dims == np.arange(d)) else discretizer.project(dims)[0]
        D = dims.size
        per = sub.periodic.astype(np.int64)
        tiles = sub.bins + (1 - per)
        strides = np.ones(D, dtype=np.int64)
        for j in range(D - 2, -1, -1):
            strides[j] = strides[j + 1] * tiles[j + 1]
        per_tiling = int(np.prod(tiles))
        disp = 2 * np.arange(D, dtype=np.int64) + 1
        self.discretizer, self.sub, self.dims, self.n_inputs = discretizer, sub, dims, d
        self.n_tilings = int(n_tilings)
        self.ip = np.concatenate([[D], dims, sub.bins, per, tiles, strides, disp,
                                  [self.n_tilings, per_tiling]]).astype(np.int64)
        # the kernel's shift table (D, n_tilings) in bins: the arithmetic the kernel once did per
        # point (an integer times the double 1 / n_tilings), so the same doubles
        t = np.arange(self.n_tilings, dtype=np.int64)[None, :]
        shift = ((t * disp[:, None]) % self.n_tilings) * (1.0 / self.n_tilings)
        self.fp = np.concatenate([sub.low, sub.width, shift.ravel()]).astype(np.float64)
        self.n_features = self.n_tilings * per_tiling
        self.max_active = self.n_tilings
        self.iwork_size, self.fwork_size = 1, D

    def __repr__(self):
        return f"TileFeatures(n_tilings={self.n_tilings}, dims={self.dims.tolist()}, n_features={self.n_features})"


class FourierFeatures(FeatureMap):
    """The Fourier basis of order ``n`` (Konidaris, Osentoski and Thomas 2011), coupled.

    Each used coordinate is scaled to ``u_d = (x_d - low_d) / (high_d - low_d)`` in
    [0, 1] (a bounded one clamped to it, a periodic one wrapped: ``u_d mod 1``).

    - bounded dimensions only: the paper's basis ``cos(pi c . u)`` for every
      integer vector ``c`` in ``{0, ..., n}^D``: ``(n + 1)^D`` features.
    - periodic dimensions (why different: ``cos(pi c u)`` with odd ``c`` is not
      periodic, so wrapping the heading would put a jump at ``low``): a periodic
      coordinate enters with whole periods, ``2 pi k u_d``, ``k`` in ``{-n, ..., n}``,
      and both phases, ``cos`` and ``sin`` of ``pi c_b . u_b + 2 pi k . u_p``, so the
      products of the bounded cosines with ``cos`` and ``sin`` of every periodic
      frequency up to ``n`` are spanned. Duplicates are dropped: with ``c_b = 0`` only
      ``k`` whose first non-zero entry is positive, and ``k = 0`` has no ``sin``.
      The features are then continuous across the wrap and periodic.

    Learning rates: Konidaris et al. scale the rate of feature ``i`` by
    ``1 / ||c_i||`` (1 for the constant). A per-feature rate is the same
    algorithm as a single rate on the features scaled by the root of theirs
    (reparametrize ``w_i = sqrt(s_i) v_i``), so feature ``i`` carries
    ``sqrt(s_i / S) cos(...)`` with ``s_i = 1 / ||c_i||`` (a periodic ``k``
    counts as the frequency ``2 k``) and ``S = sum_i s_i``: then ``|phi|^2 <= 1``,
    so a step changes ``Q(s, a)`` by at most ``alpha * delta`` and the tabular
    learning rate keeps its meaning as for the other maps. ``q_init`` sets the
    constant feature's weight (:meth:`initial_weights`).

    Attributes: ``coefficients`` (K, D) integer frequency vectors of the used dims
    (periodic entries are ``k``; the first row is the constant ``c = 0``),
    ``phase`` (K,) 0 (cos) or -pi/2 (sin), ``scale`` (K,).
    """

    kernel = staticmethod(_fourier_kernel)
    q_kernel = staticmethod(_fourier_q)

    def __init__(self, low, high, order: int, periodic=None, *, dims=None):
        import itertools

        low, high, d = _check_box(low, high)
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
            raise ValueError(f"order must be a non-negative integer, got {order!r}")
        per = np.zeros(d, dtype=bool) if periodic is None else np.asarray(periodic, dtype=bool).ravel()
        if per.size != d:
            raise ValueError(f"periodic must have length {d}, got {per.size}")
        dims = _check_dims(dims, d)
        pp = per[dims]
        D = dims.size
        n = int(order)
        ranges = [range(-n, n + 1) if pp[i] else range(0, n + 1) for i in range(D)]
        coefs, phases = [], []
        for c in itertools.product(*ranges):
            c = np.array(c, dtype=np.int64)
            kp = c[pp]
            if kp.size and np.any(kp != 0):
                if not np.any(c[~pp] != 0) and kp[np.flatnonzero(kp)[0]] < 0:
                    continue  # the same feature as -c (up to the sign of its sin)
                coefs += [c, c]
                phases += [0.0, -np.pi / 2]
            else:
                if np.any(kp != 0):
                    continue
                coefs.append(c)
                phases.append(0.0)
        C = np.array(coefs, dtype=np.int64).reshape(-1, D)
        first = np.lexsort((np.array(phases), np.abs(C).sum(axis=1)), axis=0)[:1]  # the constant
        order_ = np.concatenate([first, np.delete(np.arange(C.shape[0]), first)])
        C, phases = C[order_], [phases[i] for i in order_]
        freq = np.where(pp[None, :], 2 * C, C).astype(np.float64)  # in units of pi
        norm = np.sqrt((freq ** 2).sum(axis=1))
        s_i = np.where(norm > 0, 1.0 / np.where(norm > 0, norm, 1.0), 1.0)
        scale = np.sqrt(s_i / s_i.sum())
        self.low, self.high, self.periodic, self.order = low, high, per, n
        self.dims, self.n_inputs = dims, d
        self.coefficients, self.phase, self.scale = C, np.array(phases), scale
        K = C.shape[0]
        # the kernel's grid of c: dimension d runs over its own range (0..n, or -n..n periodic)
        L = np.where(pp, 2 * n + 1, n + 1)
        strides = np.concatenate([np.cumprod(L[::-1])[::-1][1:], [1]])
        grid_index = ((C + np.where(pp, n, 0)) * strides).sum(axis=1)
        # the kernel's fwork: exp(i c w_d) of every dimension (2 L_d numbers each), then the
        # grid (re, im per point); feature k reads its point's re (cos) or im (sin)
        position = 2 * L.sum() + 2 * grid_index + (self.phase != 0)
        self.ip = np.concatenate([[D], dims, pp.astype(np.int64), [K, n], position]).astype(np.int64)
        self.fp = np.concatenate([low[dims], high[dims] - low[dims], np.where(pp, 2 * np.pi, np.pi),
                                  scale]).astype(np.float64)
        self.n_features = self.max_active = K
        self.dense = True  # the kernel writes idx[k] = k for every k < K
        self.iwork_size, self.fwork_size = 1, int(2 * L.sum() + 2 * np.prod(L))

    def initial_weights(self, q_init: float) -> np.ndarray:
        """Only the constant feature (the first) is weighted: ``Q = q_init`` everywhere."""
        w = np.zeros(self.n_features)
        w[0] = float(q_init) / self.scale[0]
        return w

    def __repr__(self):
        return (f"FourierFeatures(order={self.order}, dims={self.dims.tolist()}, "
                f"periodic={self.periodic[self.dims].tolist()}, n_features={self.n_features})")


# --- compiled loops -----------------------------------------------------------------

@nb.njit(cache=True, inline="always")
def _qterm(idx, val, fw, k, grid):
    # term k of a Q sum: (row, value); grid (the Fourier q_kernel): row k, value val[k] (the
    # feature's scale) times its grid value fw[idx[k]], the product _fourier_kernel forms
    if grid:
        return U(k), val[k] * fw[U(idx[k])]
    return U(idx[k]), val[k]


@nb.njit(cache=True, inline="always")
def _qsum(Wb, idx, val, m, q, fw, grid):
    # q[a] = sum_k v_k Wb[r_k, a] over the terms of _qterm, summed in the order of k (both paths
    # below add the same products in the same order, so both give the same bits)
    A = q.shape[0]
    if A == 3:  # the acrobot's torques: three sums in registers, not in q (which the compiler
        q0 = 0.0  # must re-store every step, as q might alias Wb); the Fourier map's 1504 features
        q1 = 0.0  # made this loop a third of a learning step
        q2 = 0.0
        for k in range(m):
            r, f = _qterm(idx, val, fw, k, grid)
            q0 += f * Wb[r, 0]
            q1 += f * Wb[r, 1]
            q2 += f * Wb[r, 2]
        q[0] = q0
        q[1] = q1
        q[2] = q2
        return
    for a in range(A):
        q[a] = 0.0
    for k in range(m):
        r, f = _qterm(idx, val, fw, k, grid)
        for a in range(A):
            q[a] += f * Wb[r, a]


@nb.njit(cache=True, inline="always")
def _qvals(Wb, idx, val, m, q):
    # q[a] = sum_k val[k] Wb[idx[k], a], in the order of k. A few active features (cells, tiles):
    # action by action, each sum in a register (_qval: the same products added in the same order
    # as _qsum, so the same bits); in _qsum's general loop q[a] is stored and reloaded at every
    # feature, as q might alias Wb (by register sums the tile and the tabular learners ran some
    # 10-15% faster). Many (RBF): _qsum's one pass, reading each row's A contiguous weights once.
    if m <= 16:
        for a in range(q.shape[0]):
            q[a] = _qval(Wb, idx, val, m, a)
        return
    _qsum(Wb, idx, val, m, q, val, False)


@nb.njit(cache=True, inline="always")
def _qval(Wb, idx, val, m, a):
    q = 0.0
    for k in range(m):
        q += val[k] * Wb[idx[k], a]
    return q


@nb.njit(cache=True, inline="always")
def _traced_block(Wflat, z, off, F, A, g, gl, trace_tol, val2, q, fuse):
    # One block (progress value) of dense traces, z[off:off + F A] in the (F, A) order of the
    # weights: every entry with a trace moves by g z and its trace decays by gamma lambda (dropped
    # at trace_tol or below), as the sparse path does entry by entry (an entry without a trace,
    # z == 0, is not touched). fuse: the block is that of the next state, whose Q values
    # (features val2, all F of them, in order) are summed here from the updated weights, in
    # the order of _qvals (feature by feature), instead of in a second pass over the block.
    # Returns the number of entries whose trace is still live.
    live = 0
    if A == 3 and fuse:
        q0 = 0.0
        q1 = 0.0
        q2 = 0.0
        for f in range(F):
            for b in range(3):
                pos = U(off + 3 * f + b)
                zp = z[pos]
                if zp != 0.0:
                    Wflat[pos] += g * zp
                    v = zp * gl
                    if abs(v) <= trace_tol:
                        z[pos] = 0.0
                    else:
                        z[pos] = v
                        live += 1
            h = val2[f]
            pos = U(off + 3 * f)
            q0 += h * Wflat[pos]
            q1 += h * Wflat[U(off + 3 * f + 1)]
            q2 += h * Wflat[U(off + 3 * f + 2)]
        q[0] = q0
        q[1] = q1
        q[2] = q2
        return live
    if fuse:
        for b in range(A):
            q[b] = 0.0
    for f in range(F):
        for b in range(A):
            pos = U(off + A * f + b)
            zp = z[pos]
            if zp != 0.0:
                Wflat[pos] += g * zp
                v = zp * gl
                if abs(v) <= trace_tol:
                    z[pos] = 0.0
                else:
                    z[pos] = v
                    live += 1
        if fuse:
            h = val2[f]
            for b in range(A):
                q[b] += h * Wflat[U(off + A * f + b)]
    return live


@nb.njit(cache=True)
def _learn(step, coords, feat, params, ip, fp, iwork, fwork, starts, e1, target_steps, ep_next, cum, W, qbuf,
           streams, use_cells, advance, reward, r_succ, r_fail, epsilon, alpha0, rate_n0, gamma, lam, trace_tol, z,
           zpos, T, low, width, bins, periodic, strides, coord_dim, max_active, dense, zero_idle, steps_out,
           outcome_out):
    # Seed i runs whole episodes from ep_next[i] while ep_next[i] < e1 and (target_steps < 0 or
    # its cumulative steps cum[i] < target_steps). lam > 0: Watkins Q(lambda) with accumulating
    # traces z (flat over (P, F, A), zero outside the zpos[:nz] list of live entries).
    # dense (a map whose every point has all F features active, in order: the Fourier basis):
    # the list holds live progress *blocks* instead, each updated as a whole (_traced_block),
    # the same arithmetic entry by entry, without an index per entry.
    # zero_idle: no weight is -0.0, so a traced step of g == 0 may skip the weights (x + 0 is x
    # for every x but -0.0; and a sum is -0.0 only if both terms are, so no weight ever becomes
    # -0.0 unless one started so).
    n, P, F, A = W.shape
    D = starts.shape[2]
    s = np.empty(D)
    s2 = np.empty(D)
    x = np.empty(coord_dim)
    idx = np.empty(max_active, dtype=np.int64)
    val = np.empty(max_active)
    idx2 = np.empty(max_active, dtype=np.int64)
    val2 = np.empty(max_active)
    q2 = np.empty(A)
    # sparse traces: the actions with a listed trace entry since the last cut (a superset of those
    # the traced update moves), so only their Q(s', j', .) need summing again (below)
    traced = np.zeros(A, dtype=np.bool_)
    gl = gamma * lam
    FA = F * A
    for i in range(n):
        q = qbuf[i, 0]
        Wflat = W[i].reshape(P * F * A)
        while ep_next[i] < e1 and (target_steps < 0 or cum[i] < target_steps):
            e = ep_next[i]
            alpha = alpha0
            if rate_n0 > 0.0:  # Boyan's decay, rlpy's "boyan" mode: by the episode's number e + 1
                alpha = alpha0 * (rate_n0 + 1.0) / (rate_n0 + (e + 1.0) ** 1.1)
            for d in range(D):
                s[d] = starts[i, e, d]
            coords(s, params, x)
            m = feat(x, ip, fp, iwork, fwork, idx, val)
            c = 0
            if use_cells:
                c = cell_index(x, low, width, bins, periodic, strides)
            j = advance[0, c]
            _qvals(W[i, j], idx, val, m, q)
            t = 0
            outcome = 0
            nz = 0
            traced[:] = False
            while t < T:
                a = epsilon_greedy(qbuf, i, 0, epsilon, streams)
                if lam > 0.0:
                    mx = q[0]
                    for b in range(1, A):
                        if q[b] > mx:
                            mx = q[b]
                    # the decay by gamma lambda was done with the last update (one pass over the traces)
                    if q[a] < mx:  # exploratory: Watkins cuts the traces
                        if dense:
                            for p in range(nz):
                                z[zpos[p] * FA:(zpos[p] + 1) * FA] = 0.0
                        else:
                            for p in range(nz):
                                z[zpos[p]] = 0.0
                            traced[:] = False
                        nz = 0
                    base = j * FA + a
                    if dense:
                        for k in range(m):
                            z[U(base + idx[k] * A)] += val[k]
                        listed = False
                        for p in range(nz):
                            if zpos[p] == j:
                                listed = True
                        if not listed:
                            zpos[nz] = j
                            nz += 1
                    else:
                        traced[a] = True
                        for k in range(m):
                            pos = base + idx[k] * A
                            if z[pos] == 0.0:
                                zpos[nz] = pos
                                nz += 1
                            z[pos] += val[k]
                u = next_uniform(streams, i)
                status = step(s, a, u, params, s2)
                r = reward[j, c]
                t += 1
                c2 = c
                j2 = j
                m2 = 0
                if status == 1:
                    target = r + r_succ
                elif status == 2:
                    target = r + r_fail
                else:
                    coords(s2, params, x)
                    m2 = feat(x, ip, fp, iwork, fwork, idx2, val2)
                    if use_cells:
                        c2 = cell_index(x, low, width, bins, periodic, strides)
                    j2 = advance[j, c2]
                    _qvals(W[i, j2], idx2, val2, m2, q2)
                    mx = q2[0]
                    for b in range(1, A):
                        if q2[b] > mx:
                            mx = q2[b]
                    target = r + gamma * mx
                # semi-gradient step: w[j, :, a] += alpha * (target - Q(s, j, a)) * phi(s)  (or * z)
                g = alpha * (target - q[a])
                fused = False  # q already holds Q(s', j', .) of the updated weights
                if lam > 0.0 and dense:
                    k2 = 0
                    for p in range(nz):
                        jb = zpos[p]
                        fuse = status == 0 and jb == j2
                        if _traced_block(Wflat, z, jb * FA, F, A, g, gl, trace_tol, val2, q, fuse) > 0:
                            zpos[k2] = jb
                            k2 += 1
                        fused = fused or fuse
                    nz = k2
                elif lam > 0.0:
                    # and the next step's decay, the same values as decaying there: entries at
                    # trace_tol or below are dropped. Two passes, why: an entry drops out only
                    # after many steps (some 50 at the parking chapter's lambda, discount and
                    # trace_tol), so the first pass (every listed entry) has no branch
                    # and no list to rewrite, and the list is compacted only on the steps where
                    # some entry dropped (a dropped entry is the one whose trace is now 0).
                    # A zero step (g == 0: no reward yet, every Q tied) adds a zero to each
                    # weight, which leaves its bits unless the weight is -0.0 (see zero_idle):
                    # then only the traces decay
                    moves = g != 0.0 or not zero_idle
                    dropped = False
                    for p in range(nz):
                        pos = U(zpos[U(p)])
                        zp = z[pos]
                        if moves:
                            Wflat[pos] += g * zp
                        v = zp * gl
                        out = abs(v) <= trace_tol
                        z[pos] = 0.0 if out else v
                        dropped |= out
                    if dropped:
                        k2 = 0
                        for p in range(nz):
                            pos = zpos[U(p)]
                            if z[U(pos)] != 0.0:
                                zpos[U(k2)] = pos
                                k2 += 1
                        nz = k2
                else:
                    Wb = W[i, j]
                    for k in range(m):
                        Wb[idx[k], a] += g * val[k]
                if status != 0:
                    outcome = status
                    break
                for d in range(D):
                    s[d] = s2[d]
                idx, idx2 = idx2, idx  # s' is the next step's s: its features, without a copy
                val, val2 = val2, val
                m = m2
                if lam > 0.0 and dense:  # the traced update may have moved every Q(s', j', .)
                    if not fused:
                        _qvals(W[i, j2], idx, val, m, q)
                elif lam > 0.0:
                    # it moved only the weights of traced actions: the others keep Q(s', j', b) of
                    # before the update, the same weights summed in the same order, so the same
                    # bits as summing them again (one action's sum is independent of the others')
                    Wb = W[i, j2]
                    for b in range(A):
                        q[b] = _qval(Wb, idx, val, m, b) if traced[b] else q2[b]
                else:
                    for b in range(A):
                        q[b] = q2[b]
                    if j2 == j:  # the update moved Q(s', j, a) too (the features overlap)
                        q[a] = _qval(W[i, j], idx, val, m, a)
                c = c2
                j = j2
            if dense:
                for p in range(nz):
                    z[zpos[p] * FA:(zpos[p] + 1) * FA] = 0.0
            else:
                for p in range(nz):
                    z[zpos[p]] = 0.0
            steps_out[i, e] = t
            outcome_out[i, e] = outcome
            cum[i] += t
            ep_next[i] = e + 1


@nb.njit(cache=True)
def _rollout(step, coords, feat, qfeat, fused, params, ip, fp, iwork, fwork, W, starts, ep_streams, use_adv,
             advance, low, width, bins, periodic, strides, coord_dim, max_active, T, success, failure, steps,
             want_ret, use_cells, reward, r_succ, r_fail, gamma, ret):
    # fused: the map's qfeat gives Q(x, .) directly (the Fourier basis, whose every feature is
    # active: no list of active features to write and read back); otherwise feat, then _qvals.
    # want_ret: ret[i, e] is the episode's discounted return of the reward a learner is paid
    # (_learn's r: reward[j, c] of the state a step leaves, plus r_succ / r_fail on the step
    # that ends so); use_cells: c is that state's cell (else 0, a (P, 1) reward table)
    n, P, F, A = W.shape
    E, D = starts.shape
    s = np.empty(D)
    s2 = np.empty(D)
    x = np.empty(coord_dim)
    idx = np.empty(max_active, dtype=np.int64)
    val = np.empty(max_active)
    q = np.empty(A)
    st = np.empty(1, dtype=np.uint64)
    for i in range(n):
        for e in range(E):
            for d in range(D):
                s[d] = starts[e, d]
            st[0] = ep_streams[e]
            coords(s, params, x)
            m = 0
            if not fused:
                m = feat(x, ip, fp, iwork, fwork, idx, val)
            c = 0
            if use_adv or use_cells:
                c = cell_index(x, low, width, bins, periodic, strides)
            j = 0
            if use_adv:
                j = advance[0, c]
            t = 0
            G = 0.0
            g = 1.0
            while t < T:
                if fused:
                    qfeat(x, ip, fp, iwork, fwork, W[i, j], q)
                else:
                    _qvals(W[i, j], idx, val, m, q)
                a = 0
                best = q[0]
                for b in range(1, A):
                    if q[b] > best:  # ties to the lowest action, as argmax
                        best = q[b]
                        a = b
                u = next_uniform(st, 0)
                status = step(s, a, u, params, s2)
                t += 1
                if want_ret:  # the learner's order of sums: (step reward + end reward), times gamma^t
                    r = reward[j, c]
                    if status == 1:
                        r = r + r_succ
                    elif status == 2:
                        r = r + r_fail
                    G += g * r
                    g *= gamma
                if status == 1:
                    success[i, e] = True
                    break
                if status == 2:
                    failure[i, e] = True
                    break
                for d in range(D):
                    s[d] = s2[d]
                coords(s, params, x)
                if not fused:
                    m = feat(x, ip, fp, iwork, fwork, idx, val)
                if use_adv or use_cells:
                    c = cell_index(x, low, width, bins, periodic, strides)
                if use_adv:
                    j = advance[j, c]
            steps[i, e] = t
            ret[i, e] = G


# --- validation helpers -------------------------------------------------------------

def _check_domain_features(domain, features):
    if not isinstance(domain, CompiledDomain):
        raise TypeError(f"domain must be a CompiledDomain (see hirl.domains.parking.env.parking_domain), "
                        f"got {type(domain).__name__}")
    if not isinstance(features, FeatureMap):
        raise TypeError(f"features must be a FeatureMap (CellFeatures, TileFeatures, RBFFeatures, "
                        f"FourierFeatures), got {type(features).__name__}")
    if features.n_inputs != domain.coord_dim:
        raise ValueError(f"the features read {features.n_inputs} coordinates, the domain has {domain.coord_dim}")


def _check_discretizer(discretizer, domain):
    if not isinstance(discretizer, UniformDiscretizer):
        raise TypeError(f"discretizer must be a UniformDiscretizer, got {type(discretizer).__name__}")
    if discretizer.n_dims != domain.coord_dim:
        raise ValueError(f"the discretizer has {discretizer.n_dims} dimensions, the domain's coordinates "
                         f"{domain.coord_dim}")


def _check_advance(advance, C):
    adv = np.asarray(advance)
    if adv.dtype.kind not in "iu":
        raise ValueError(f"advance must be an integer array, got dtype {adv.dtype}")
    if adv.ndim != 2 or adv.shape[1] != C:
        raise ValueError(f"advance must have shape (P, {C}), got {adv.shape}")
    if adv.min() < 0 or adv.max() >= adv.shape[0]:
        raise ValueError(f"advance values must lie in [0, {adv.shape[0]})")
    return np.ascontiguousarray(adv, dtype=np.int64)


def _positive_int(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer, float)) or int(v) != v or v < 1:
        raise ValueError(f"{name} must be a positive integer, got {v!r}")
    return int(v)


def _grid_arrays(discretizer):
    d = discretizer
    return d.low, d.width, d.bins, d.periodic, d.strides


def _dummy_grid(dim):
    return (np.zeros(dim), np.ones(dim), np.ones(dim, dtype=np.int64), np.zeros(dim, dtype=np.bool_),
            np.zeros(dim, dtype=np.int64))


class LinearRolloutEvaluator:
    """Success rates of greedy linear policies, rolled out in the real simulator.

    Parameters
    ----------
    domain : :class:`hirl.simulated_rl.CompiledDomain`.
    features : the learner's feature map.
    episodes, seed : as :class:`hirl.discretize.RolloutEvaluator`: the start
        states are ``domain.reset_batch(episodes, default_rng(seed))`` and
        episode ``e``'s noise is the stream of the ``e``-th seed drawn next
        (common random numbers); the same ``seed`` gives the same episodes as a
        ``RolloutEvaluator`` on ``domain.simulator``.
    discretizer, advance : (P, C) progress update on the cells of
        ``discretizer`` (both or neither), applied at the start state and after
        every step, as in learning.
    horizon : steps per episode (default ``domain.max_steps``).

    Calling it with weights (n, P, F, A) returns the (n,) success rates of the
    greedy policies ``argmax_a w[j, :, a] . phi(s)`` (ties to the lowest action).
    """

    def __init__(self, domain: CompiledDomain, features, *, episodes: int = 100, seed: int = 0,
                 discretizer: UniformDiscretizer | None = None, advance=None, horizon: int | None = None):
        _check_domain_features(domain, features)
        self.domain, self.features = domain, features
        self.episodes = _positive_int("episodes", episodes)
        self.seed = int(seed)
        self.horizon = _positive_int("horizon", domain.max_steps if horizon is None else horizon)
        if advance is None:
            self.advance = np.zeros((1, 1), dtype=np.int64)
            self.discretizer = discretizer
            self._grid = _dummy_grid(domain.coord_dim)
        else:
            if discretizer is None:
                raise ValueError("advance is indexed by cell: pass the discretizer too")
            _check_discretizer(discretizer, domain)
            self.advance = _check_advance(advance, discretizer.n_cells)
            self.discretizer = discretizer
            self._grid = _grid_arrays(discretizer)
        self.use_adv = advance is not None
        rng = np.random.default_rng(self.seed)
        # the draws of RolloutEvaluator.rollout, in its order
        self.starts = np.ascontiguousarray(domain.reset_batch(self.episodes, rng), dtype=np.float64)
        ep_seeds = rng.integers(0, 2**63 - 1, size=self.episodes)
        sim = domain.simulator
        ns = getattr(sim, "noise_streams", None)
        self.noise = np.asarray(ns(ep_seeds) if ns is not None else seed_streams(ep_seeds), dtype=np.uint64)

    @property
    def n_progress(self) -> int:
        return self.advance.shape[0]

    def _check_weights(self, weights):
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 3:
            w = w[:, None]
        F, A = self.features.n_features, self.domain.n_actions
        if w.ndim != 4 or w.shape[1:] != (self.n_progress, F, A):
            raise ValueError(f"weights must have shape (n, {self.n_progress}, {F}, {A}), got {np.shape(weights)}")
        return np.ascontiguousarray(w)

    def _run(self, weights, ret_args=None):
        # ret_args None: success, failure and steps only; else (reward (P, C), r_succ, r_fail, gamma)
        w = self._check_weights(weights)
        n, E = w.shape[0], self.episodes
        success = np.zeros((n, E), dtype=bool)
        failure = np.zeros((n, E), dtype=bool)
        steps = np.zeros((n, E), dtype=np.int64)
        ret = np.zeros((n, E))
        f, dom = self.features, self.domain
        iw, fw, _, _ = f._buffers()
        use_cells = ret_args is not None and self.discretizer is not None
        grid = _grid_arrays(self.discretizer) if use_cells else self._grid
        R, rs, rf, gamma = (np.zeros((1, 1)), 0.0, 0.0, 1.0) if ret_args is None else ret_args
        qk = f.q_kernel
        _rollout(dom.step, dom.coordinates, f.kernel, _no_q if qk is None else qk, qk is not None, dom.params, f.ip,
                 f.fp, iw, fw, w, self.starts, self.noise, self.use_adv, self.advance, *grid,
                 int(dom.coord_dim), int(f.max_active), self.horizon, success, failure, steps,
                 ret_args is not None, use_cells, R, rs, rf, gamma, ret)
        return RolloutResult(success, failure, steps), ret

    def rollout(self, weights) -> RolloutResult:
        """(n, episodes) success, failure and steps of the greedy policies of ``weights``."""
        return self._run(weights)[0]

    def returns(self, weights, reward=None, *, success_reward: float = 1.0, failure_reward: float = 0.0,
                discount: float = 1.0) -> np.ndarray:
        """(n, episodes) discounted returns of the greedy policies of ``weights``, of a reward paid
        as :func:`linear_q_learning` pays it: per step ``reward[j, c]`` of the (progress, cell) of
        the state the step leaves, plus ``success_reward`` / ``failure_reward`` on the step that
        ends the episode so; the ``t``-th step (t = 0, 1, ...) weighted ``discount**t``, and a
        time-out adds nothing beyond its steps. ``reward``: None (zeros), (C,) or (P, C) over the
        cells of the evaluator's ``discretizer`` (required for a reward over cells)."""
        for name, v in (("success_reward", success_reward), ("failure_reward", failure_reward)):
            check_real(name, v)
        g = check_real("discount", discount, low=0.0, high=1.0)
        if reward is not None and self.discretizer is None:
            raise ValueError("a reward over cells needs the evaluator's discretizer")
        if self.discretizer is not None:
            _check_discretizer(self.discretizer, self.domain)
        C = 1 if self.discretizer is None else self.discretizer.n_cells
        R = reward_table(reward, self.n_progress, C)
        return self._run(weights, (R, float(success_reward), float(failure_reward), g))[1]

    def __call__(self, weights) -> np.ndarray:
        return self.rollout(weights).success_rate


@dataclass
class LinearQResult:
    """What :func:`linear_q_learning` returns (mirrors :class:`hirl.simulated_rl.SimulatedQResult`).

    weights : (n_seeds, P, F, A) final weights. curve : (n_seeds, n_checks)
    evaluator scores (success rates). eval_episodes : (n_checks,) episodes
    completed at each check (also ``checks``; with a ``steps`` budget the seeds'
    mean, rounded). steps : (n_seeds, E) simulator steps per learning episode.
    outcome : (n_seeds, E) 0 time-out, 1 success, 2 failure, -1 not run (a seed
    whose ``steps`` budget ended first). check_steps, check_episodes :
    (n_seeds, n_checks) each seed's cumulative simulator steps and episodes at
    each check: the x axis of a curve against time-steps. budget : "episodes" or
    "steps". With ``keep_best``: weights are the kept weights, curve the kept policies'
    scores, selection (n_seeds, n_checks) each check's greedy policy's score on the
    selection episodes, kept_check (n_seeds, n_checks) the index of the check whose
    policy is kept at each check (None without ``keep_best``).
    """

    weights: np.ndarray
    curve: np.ndarray
    eval_episodes: np.ndarray
    steps: np.ndarray
    outcome: np.ndarray
    check_steps: np.ndarray | None = None
    check_episodes: np.ndarray | None = None
    budget: str = "episodes"
    selection: np.ndarray | None = None
    kept_check: np.ndarray | None = None

    @property
    def checks(self) -> np.ndarray:
        return self.eval_episodes

    def total_steps(self) -> np.ndarray:
        """(n_seeds,) simulator steps each seed learned from."""
        return self.steps.sum(axis=1)

    def training_successes(self) -> tuple[np.ndarray, np.ndarray]:
        """Per seed, how often its *learning* episodes succeeded, and when it first did.

        Returns ``(count, first_step)``: (n_seeds,) number of learning episodes that
        ended in success, and (n_seeds,) the cumulative simulator steps at the end of
        the first one (``inf`` for a seed that never succeeded). With a sparse success
        reward no update carries value before the first success, so this separates a
        seed that never found the goal from one that found it and still failed.
        """
        out = np.asarray(self.outcome)
        steps = np.asarray(self.steps)
        if out.ndim != 2 or out.shape != steps.shape:
            raise ValueError(f"outcome and steps must be (n_seeds, episodes) arrays of one shape, "
                             f"got {out.shape} and {steps.shape}")
        won = out == 1
        cum = np.cumsum(np.where(out >= 0, steps, 0), axis=1)  # episodes not run (-1) add no steps
        first = np.full(out.shape[0], np.inf)
        any_won = won.any(axis=1)
        first[any_won] = cum[any_won, won[any_won].argmax(axis=1)]
        return won.sum(axis=1), first

    @classmethod
    def concatenate(cls, results) -> "LinearQResult":
        """The runs of ``results`` as one run over all their seeds, in order.

        Each seed learns and is evaluated on its own streams, so this is what one
        :func:`linear_q_learning` call over the same seeds returns (tested): per-seed arrays are
        stacked (the episode arrays padded with episodes not run, 0 steps and outcome -1, as a
        steps budget pads a batch), a steps budget's ``eval_episodes`` is recomputed as the
        seeds' rounded mean, and ``weights`` is kept only if every run kept it. This is how one
        run per replication becomes the curve over replications.
        """
        results = list(results)
        if not results or not all(isinstance(r, LinearQResult) for r in results):
            raise ValueError("concatenate needs a non-empty sequence of LinearQResult")
        first = results[0]
        budgets = {r.budget for r in results}
        if len(budgets) != 1:
            raise ValueError(f"cannot concatenate runs of different budgets: {sorted(budgets)}")
        n_checks = {r.curve.shape[1] for r in results}
        if len(n_checks) != 1:
            raise ValueError(f"cannot concatenate runs with different numbers of checks: {sorted(n_checks)}")
        if first.budget == "episodes" and not all(np.array_equal(r.eval_episodes, first.eval_episodes)
                                                  for r in results):
            raise ValueError("cannot concatenate episode-budget runs checked at different episodes")
        kept = {r.selection is not None for r in results}
        if len(kept) != 1:
            raise ValueError("cannot concatenate runs with and without keep_best")
        E = max(r.steps.shape[1] for r in results)

        def pad(a, fill):
            return np.concatenate([a, np.full((a.shape[0], E - a.shape[1]), fill, dtype=a.dtype)], axis=1)

        stack = lambda name: (None if getattr(first, name) is None  # noqa: E731
                              else np.concatenate([getattr(r, name) for r in results]))
        steps = np.concatenate([pad(r.steps, 0) for r in results])
        outcome = np.concatenate([pad(r.outcome, -1) for r in results])
        check_eps = stack("check_episodes")
        if first.budget == "steps":
            eval_eps = np.round(check_eps.mean(axis=0)).astype(np.int64)
        else:
            eval_eps = first.eval_episodes.copy()
        weights = (np.concatenate([r.weights for r in results]) if all(r.weights is not None for r in results)
                   else None)
        return cls(weights, stack("curve"), eval_eps, steps, outcome, stack("check_steps"), check_eps,
                   first.budget, stack("selection"), stack("kept_check"))

    def curve_at_steps(self, grid) -> np.ndarray:
        """(n_seeds, len(grid)) each seed's score at cumulative steps ``grid``: the last
        check at or before the grid point (NaN before the first check)."""
        g = np.asarray(grid, dtype=np.float64).ravel()
        out = np.full((self.curve.shape[0], g.size), np.nan)
        for i in range(self.curve.shape[0]):
            k = np.searchsorted(self.check_steps[i], g, side="right") - 1
            ok = k >= 0
            out[i, ok] = self.curve[i, k[ok]]
        return out


def linear_q_learning(domain: CompiledDomain, features, *, seeds, episodes: int | None = None, reward=None,
                      success_reward: float = 1.0, failure_reward: float = 0.0,
                      discretizer: UniformDiscretizer | None = None, advance=None, epsilon: float = 0.3,
                      learning_rate: float = 0.1, discount: float = 0.9, eval_every: int = 100,
                      eval_episodes: int = 100, eval_seed: int = 12345, evaluator=None, q_init: float = 0.0,
                      trace_decay: float = 0.0, trace_tol: float = 1e-6, steps: int | None = None,
                      eval_every_steps: int | None = None, rate_decay: float | None = None,
                      keep_best: int | None = None, select_seed: int | None = None,
                      progress: bool = False) -> LinearQResult:
    """Epsilon-greedy linear (semi-gradient) Q-learning stepping the real simulator, one car per seed.

    Parameters
    ----------
    domain : :class:`hirl.simulated_rl.CompiledDomain` (e.g. ``hirl.domains.parking.env.parking_domain``).
    features : a :class:`FeatureMap` (cells, tiles, RBFs, Fourier) over the domain's coordinates (F features).
    seeds : ints, one independent learner each (the streams of ``simulated_q_learning``).
    episodes : learning episodes per seed; with ``steps``, the most episodes a seed may run
        (default ``steps // 10``; a seed that runs out first is warned about, and its
        ``total_steps`` shows it).
    reward : None (zeros), (C,) or (P, C): reward per step taken from (progress, cell); needs ``discretizer``.
    success_reward, failure_reward : paid on the step that ends the episode so.
    discretizer : the cells ``reward`` and ``advance`` are indexed by (C cells).
    advance : (P, C) int progress update (Algorithm 3 on cells); None: no progress (P = 1).
    epsilon, learning_rate, discount : the usual (the authors': 0.3, 0.1, 0.9).
    eval_every : the greedy policies are scored after every this many episodes.
    eval_episodes, eval_seed : of the default :class:`LinearRolloutEvaluator`.
    evaluator : optional callable ``weights (n, P, F, A) -> (n,)`` replacing the default.
    q_init : the initial Q value of every state (:meth:`FeatureMap.initial_weights`);
        optimistic values (the largest return) make a greedy learner explore.
    trace_decay : lambda of Watkins's Q(lambda) (accumulating traces ``z <- gamma
        lambda z + phi(s)`` on the action taken, all weights moved by
        ``alpha delta z``, traces cut after an exploratory action); 0 is one-step
        Q-learning, bit for bit. Trace entries that decay to ``trace_tol`` or less are dropped.
    steps : a budget in simulator time-steps per seed instead of episodes: each seed
        runs whole episodes until its cumulative steps reach ``steps`` (the last
        episode completes), scored every ``eval_every_steps`` steps (default
        ``steps // 20``) and at the end; ``eval_every`` is then unused.
    rate_decay : None (default): the rate is ``learning_rate`` throughout. A number
        ``N0 > 0``: the authors' decayed rate (rlpy's "boyan" mode; their code used
        ``N0 = 100``), ``learning_rate (N0 + 1) / (N0 + e^1.1)`` in a seed's ``e``-th
        learning episode (1, 2, ...), so the greedy policy settles instead of moving
        with every late update.
    keep_best : None (default): the policy of a check is the learner's greedy policy then,
        and ``weights`` are the final ones. An integer ``K >= 1``: keep the best greedy
        policy seen so far. At every check each seed's greedy policy is also rolled out on
        ``K`` *selection* episodes (their own start states and noise, from ``select_seed``)
        and scored by the mean discounted return, at ``discount``, of the reward it learns
        from (``reward``, ``success_reward``, ``failure_reward``, paid as in learning:
        :meth:`LinearRolloutEvaluator.returns`), never by the task's success, so a learned
        reward's learner is held to the same rule. A seed keeps the weights of its
        best-scoring check so far (ties keep the earlier check); its curve at a check is the
        evaluator's score of the kept weights (evaluated when they are kept: the evaluator
        must score each row on its own, as the default does), and ``weights`` are the kept
        weights at the end (episodes learned after the last check are never scored, so never
        kept). Learning itself is unchanged. Costs ``K`` greedy episodes per seed and check. The scores and the kept check are in ``selection`` and ``kept_check``.
    select_seed : the seed of the selection episodes (default ``sub_seed(eval_seed, 3)``);
        must differ from ``eval_seed``, whose episodes are the reported ones.
    progress : show a progress bar over the checks.
    """
    _check_domain_features(domain, features)
    seeds = np.atleast_1d(np.asarray(seeds))
    if seeds.size == 0 or seeds.dtype.kind not in "iu" or seeds.ndim != 1:
        raise ValueError("seeds must be a non-empty 1-d sequence of integers")
    if steps is None:
        if episodes is None:
            raise ValueError("give a budget: episodes (per seed) or steps (per seed)")
        E = _positive_int("episodes", episodes)
        every = _positive_int("eval_every", eval_every)
    else:
        S = _positive_int("steps", steps)
        E = _positive_int("episodes", max(S // 10, 1) if episodes is None else episodes)
        every = _positive_int("eval_every_steps", max(S // 20, 1) if eval_every_steps is None else eval_every_steps)
    _positive_int("eval_episodes", eval_episodes)
    check_learner_settings(epsilon, learning_rate, discount)
    for name, v in (("success_reward", success_reward), ("failure_reward", failure_reward), ("q_init", q_init),
                    ("trace_tol", trace_tol)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
            raise ValueError(f"{name} must be finite (a number), got {v!r}")
    if not (isinstance(trace_decay, (int, float, np.integer, np.floating)) and 0.0 <= trace_decay <= 1.0):
        raise ValueError(f"trace_decay (lambda) must lie in [0, 1], got {trace_decay!r}")
    if trace_tol < 0:
        raise ValueError(f"trace_tol must be >= 0, got {trace_tol!r}")
    if rate_decay is not None and (isinstance(rate_decay, bool)
                                   or not isinstance(rate_decay, (int, float, np.integer, np.floating))
                                   or not np.isfinite(rate_decay) or rate_decay <= 0):
        raise ValueError(f"rate_decay (Boyan's N0) must be None or a finite number > 0, got {rate_decay!r}")
    n0 = -1.0 if rate_decay is None else float(rate_decay)
    if keep_best is not None:
        keep_best = check_int("keep_best (selection episodes per check)", keep_best, low=1)
        select_seed = (sub_seed(int(eval_seed), 3) if select_seed is None
                       else check_int("select_seed", select_seed, low=0))
        if select_seed == int(eval_seed):
            raise ValueError(f"select_seed must differ from eval_seed ({eval_seed}): the policy kept must not be "
                             "chosen on the episodes it is reported on")
    elif select_seed is not None:
        raise ValueError("select_seed is the seed of keep_best's selection episodes: give keep_best too")
    if (reward is not None or advance is not None) and discretizer is None:
        raise ValueError("reward and advance are indexed by cell: pass the discretizer")
    if discretizer is not None:
        _check_discretizer(discretizer, domain)
        C = discretizer.n_cells
        grid = _grid_arrays(discretizer)
    else:
        C = 1
        grid = _dummy_grid(domain.coord_dim)
    adv = np.zeros((1, C), dtype=np.int64) if advance is None else _check_advance(advance, C)
    P = adv.shape[0]
    R = reward_table(reward, P, C)
    if evaluator is None:
        evaluator = LinearRolloutEvaluator(domain, features, episodes=int(eval_episodes), seed=int(eval_seed),
                                           discretizer=discretizer, advance=advance)
    n, A, F = seeds.size, int(domain.n_actions), features.n_features
    # under a learner seed, key 1 draws its episodes' start states and key 2 its noise streams
    starts = np.stack([np.asarray(domain.reset_batch(E, keyed_rng(int(s), 1)), dtype=np.float64) for s in seeds])
    streams = seed_streams(seeds, 2)
    w0 = np.asarray(features.initial_weights(float(q_init)), dtype=np.float64)
    W = np.empty((n, P, F, A))
    W[...] = w0[None, None, :, None]
    qbuf = np.zeros((n, 1, A))  # Q(s, j, .) of each seed's current state, read by epsilon_greedy
    steps_ep = np.zeros((n, E), dtype=np.int64)
    outcome = np.full((n, E), -1 if steps is not None else 0, dtype=np.int8)
    lam = float(trace_decay)
    z = np.zeros(P * F * A if lam > 0 else 1)
    zpos = np.zeros(P * F * A if lam > 0 else 1, dtype=np.int64)
    ep_next = np.zeros(n, dtype=np.int64)
    cum = np.zeros(n, dtype=np.int64)
    if steps is None:
        schedule = [(int(e1), -1) for e1 in np.arange(every, E + 1, every)]
    else:
        targets = list(range(every, S, every)) + [S]
        schedule = [(E, int(tg)) for tg in targets]
    checks_n = len(schedule)
    curve = np.zeros((n, checks_n))
    check_steps = np.zeros((n, checks_n), dtype=np.int64)
    check_eps = np.zeros((n, checks_n), dtype=np.int64)
    iw, fw, _, _ = features._buffers()
    use_cells = discretizer is not None
    zero_idle = not bool(np.any(np.signbit(w0) & (w0 == 0.0)))  # no -0.0 weight (only q_init = -0.0 gives one)

    def learn(e1, target):
        _learn(domain.step, domain.coordinates, features.kernel, domain.params, features.ip, features.fp, iw, fw,
               starts, e1, target, ep_next, cum, W, qbuf, streams, use_cells, adv, R, float(success_reward),
               float(failure_reward), float(epsilon), float(learning_rate), n0, float(discount), lam,
               float(trace_tol), z, zpos, int(domain.max_steps), *grid, int(domain.coord_dim),
               int(features.max_active), bool(features.dense), zero_idle, steps_ep, outcome)

    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=checks_n, desc="checks", leave=False)
    if keep_best is not None:
        selector = LinearRolloutEvaluator(domain, features, episodes=keep_best, seed=select_seed,
                                          discretizer=discretizer, advance=advance)
        selection = np.zeros((n, checks_n))
        kept_check = np.zeros((n, checks_n), dtype=np.int64)
        W_kept = W.copy()
    for k, (e1, target) in enumerate(schedule):
        learn(e1, target)
        if keep_best is None:
            curve[:, k] = np.asarray(evaluator(W), dtype=np.float64)
        else:  # score the greedy policy on the selection episodes; keep it if it beats every earlier check
            selection[:, k] = selector.returns(W, R if use_cells else None, success_reward=float(success_reward),
                                               failure_reward=float(failure_reward),
                                               discount=float(discount)).mean(axis=1)
            better = selection[:, k] > selection[:, :k].max(axis=1) if k else np.ones(n, dtype=bool)
            kept_check[:, k] = np.where(better, k, kept_check[:, k - 1] if k else 0)
            W_kept[better] = W[better]
            curve[:, k] = curve[:, k - 1] if k else 0.0
            if better.any():  # the kept policy of the other seeds was scored when it was kept
                curve[better, k] = np.asarray(evaluator(W_kept[better]), dtype=np.float64)
        check_steps[:, k] = cum
        check_eps[:, k] = ep_next
        if bar is not None:
            bar.update(1)
    if steps is None and (not schedule or schedule[-1][0] < E):  # episodes after the last check
        learn(E, -1)
    if bar is not None:
        bar.close()
    if steps is not None:
        short = np.flatnonzero(cum < S)
        if short.size:
            import warnings
            warnings.warn(f"seeds {seeds[short].tolist()} ran out of episodes (episodes={E}) before the "
                          f"budget of {S} steps; raise episodes", RuntimeWarning, stacklevel=2)
        used = int(ep_next.max())
        steps_ep, outcome = steps_ep[:, :used].copy(), outcome[:, :used].copy()
        eval_eps = np.round(check_eps.mean(axis=0)).astype(np.int64)
    else:
        eval_eps = np.array([e1 for e1, _ in schedule], dtype=np.int64)
    if keep_best is not None:
        return LinearQResult(W_kept, curve, eval_eps, steps_ep, outcome, check_steps, check_eps,
                             "episodes" if steps is None else "steps", selection, kept_check)
    return LinearQResult(W, curve, eval_eps, steps_ep, outcome, check_steps, check_eps,
                         "episodes" if steps is None else "steps")
