"""Transition State Clustering: ordered sub-goals from demonstrations (paper Sec. IV).

HIRL's sub-goals are the places where demonstrations switch between locally linear
regimes ``x_{t+1} = A_i x_t + w_t`` (Sec. III-B). :class:`TransitionStateClustering`
finds them in two stages, as in the authors' Transition State Clustering (Krishnan,
Garg et al., ISRR 2015):

1. **Transition identification** (Algorithm 1). Every demonstration is cut into
   windows ``gamma(t) = [x_{t-l+1}, ..., x_t]`` of ``l = window`` steps, optionally
   embedded with an RBF kernel (Sec. "Embedding For Segmentation"), and a
   Dirichlet-process Gaussian mixture (DP-GMM) is fitted to all windows of all
   demonstrations. A GMM over ``(x_{t-1}, x_t)`` is a set of local linear models
   (Appendix B), so a change of the most likely component between ``t`` and ``t+1``
   marks a *transition* at ``t``; ``x_t`` is the *transition state*.
2. **Transition state clustering** (Algorithm 2). A second DP-GMM is fitted to the
   transition states, in the original feature space; clusters through which too few
   demonstrations pass are pruned; the remaining ones, ordered by mean time, are the
   sub-goals ``G = [rho_1, ..., rho_k]``, each the ``z_alpha`` region of a Gaussian.

The DP-GMM is scikit-learn's variational
``BayesianGaussianMixture(weight_concentration_prior_type="dirichlet_process")``, the
same model family as the ``dpcluster`` package the authors used.
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats
from sklearn.base import BaseEstimator
from sklearn.decomposition import KernelPCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import BayesianGaussianMixture
from threadpoolctl import threadpool_limits

from .validation import check_array, check_int, check_real, check_seed

__all__ = [
    "SubGoal",
    "TransitionStateClustering",
    "match_transitions",
    "transition_precision_recall",
    "stack_windows",
    "smooth_labels",
    "gaussian_conditional",
    "least_squares_dynamics",
]


# ---------------------------------------------------------------------------
# Sub-goal regions
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SubGoal:
    """A sub-goal region ``rho = {x : (x - mean)^T covariance^{-1} (x - mean) <= z_alpha^2}``.

    Attributes
    ----------
    mean : (p,) centre of the region, in feature units.
    covariance : (p, p) covariance of the transition states of this cluster.
    time : mean normalised time ``t / (T_i - 1)`` in [0, 1] of its transitions.
    z_alpha : Mahalanobis radius of the region.
    n_demonstrations : number of demonstrations with a transition in this cluster.
    n_transitions : number of transition states in this cluster.
    """

    mean: np.ndarray
    covariance: np.ndarray
    time: float
    z_alpha: float
    n_demonstrations: int = 0
    n_transitions: int = 0

    def __post_init__(self):
        mean = check_array("mean", self.mean, ndim=1, min_size=1)
        check_array("covariance", self.covariance, shape=(mean.size, mean.size))
        check_real("time", self.time)
        check_real("z_alpha", self.z_alpha, low=0.0)

    def mahalanobis(self, X) -> np.ndarray:
        """Mahalanobis distance of points of shape (n, p) or (p,) to the region's centre."""
        X = np.asarray(X, dtype=np.float64)
        p = self.mean.shape[0]
        single = X.ndim == 1
        X2 = X[None, :] if single else X
        if X2.ndim != 2 or X2.shape[1] != p:
            raise ValueError(f"points must have shape (n, {p}) or ({p},), got shape {X.shape}")
        L = np.linalg.cholesky(self.covariance)
        d = np.linalg.solve(L, (X2 - self.mean).T)
        r = np.sqrt(np.sum(d * d, axis=0))
        return r[0] if single else r

    def contains(self, X) -> np.ndarray:
        """Whether points of shape (n, p) (or one point (p,)) lie in the ``z_alpha`` region.

        Returns a bool array of shape (n,), or a 0-d bool array for one point.
        """
        return np.asarray(self.mahalanobis(X) <= self.z_alpha)


# ---------------------------------------------------------------------------
# Building blocks (public so that chapters and tests can check them one by one)
# ---------------------------------------------------------------------------


def stack_windows(x: np.ndarray, window: int) -> np.ndarray:
    """Windows ``gamma(t) = [x_{t-l+1}, ..., x_t]`` for ``t = l-1 .. T-1``.

    ``x`` has shape (T, p); the result has shape (T - l + 1, l * p), oldest step first.
    """
    x = check_array("x", x, ndim=2)
    window = check_int("window", window, low=1, high=x.shape[0])
    T = x.shape[0]
    return np.hstack([x[j : T - window + 1 + j] for j in range(window)])


def smooth_labels(labels: np.ndarray) -> np.ndarray:
    """Remove one-step segments; the first and last steps never start a segment.

    A flip ``a b a`` of one step becomes ``a a a`` (the authors' smoothing). A one-step
    passage ``a b c`` becomes ``a a c``: one transition instead of two one step apart.
    Departure: the authors' code left ``a b c`` alone; but a regime that lasts a single
    step cannot be told from noise with windows of two steps or more. The first and
    last labels are then set to their neighbours', so that neither the first nor the
    last step is ever a transition (as in the authors' code).
    """
    z = np.array(labels, copy=True)
    T = z.shape[0]
    if T < 3:
        z[:] = z[0]
        return z
    for t in range(1, T - 1):
        if z[t] != z[t - 1] and z[t] != z[t + 1]:
            z[t] = z[t - 1]
    z[0] = z[1]
    z[-1] = z[-2]
    return z


def gaussian_conditional(mean: np.ndarray, covariance: np.ndarray, n_in: int):
    """Linear map of ``E[y | x] = K x + c`` for a joint Gaussian over ``(x, y)``.

    ``mean`` (p_x + p_y,), ``covariance`` (p_x + p_y, p_x + p_y), ``x`` the first
    ``n_in`` coordinates. Returns ``K = S_yx S_xx^{-1}`` (p_y, p_x) and
    ``c = mu_y - K mu_x`` (p_y,). This is the Gaussian conditional expectation of
    Appendix B.
    """
    mean = check_array("mean", mean, ndim=1, min_size=2)
    covariance = check_array("covariance", covariance, shape=(mean.size, mean.size))
    n_in = check_int("n_in", n_in, low=1, high=mean.size - 1)
    mu_x, mu_y = mean[:n_in], mean[n_in:]
    S_xx = covariance[:n_in, :n_in]
    S_yx = covariance[n_in:, :n_in]
    K = np.linalg.solve(S_xx, S_yx.T).T
    return K, mu_y - K @ mu_x


def least_squares_dynamics(X: np.ndarray, Y: np.ndarray, weights=None):
    """Weighted least squares ``argmin_{K,c} sum_t w_t ||K x_t + c - y_t||^2``.

    ``X`` (n, p_x), ``Y`` (n, p_y), ``weights`` (n,) or None. Returns ``K`` (p_y, p_x)
    and ``c`` (p_y,). With the responsibilities of a mixture component as weights this
    is the local linear model of Appendix B.
    """
    X = check_array("X", X, ndim=2)
    Y = check_array("Y", Y, shape=(X.shape[0], None))
    if weights is not None:
        check_array("weights", weights, shape=(X.shape[0],), low=0.0)
    n = X.shape[0]
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64)
    Z = np.hstack([X, np.ones((n, 1))])
    sw = np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(Z * sw, Y * sw, rcond=None)
    return coef[:-1].T, coef[-1]


def match_transitions(detected, true, tolerance: int) -> int:
    """Number of one-to-one matches between detected and true times within ``tolerance``.

    Both are 1-D sequences of times in one demonstration. Matching is the maximum
    one-to-one matching with ``|t_detected - t_true| <= tolerance``; on a line, the
    greedy sweep over sorted times finds it.
    """
    tolerance = check_int("tolerance", tolerance, low=0)
    check_array("detected", detected, ndim=1, dtype=np.int64)
    check_array("true", true, ndim=1, dtype=np.int64)
    d = np.sort(np.asarray(detected, dtype=np.int64))
    s = np.sort(np.asarray(true, dtype=np.int64))
    i = j = m = 0
    while i < d.size and j < s.size:
        if abs(int(d[i]) - int(s[j])) <= tolerance:
            m, i, j = m + 1, i + 1, j + 1
        elif d[i] < s[j]:
            i += 1
        else:
            j += 1
    return m


def transition_precision_recall(detected, true_switch_times, tolerance: int = 3):
    """Precision and recall of detected transitions against the true switch times.

    ``detected`` is a list of (demonstration index, time) pairs (as
    ``TransitionStateClustering.transitions_``); ``true_switch_times`` a list with one
    array of true times per demonstration. A detection counts as correct if it is
    matched one-to-one to a true switch of the same demonstration within ``tolerance``
    steps. Returns ``(precision, recall)``; precision is 1.0 when nothing is detected
    and recall is 1.0 when nothing is to be found.
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Integral) or tolerance < 0:
        raise ValueError(f"tolerance must be a non-negative integer, got {tolerance!r}")
    det = check_array("detected", detected, dtype=np.int64) if len(detected) else np.zeros((0, 2), np.int64)
    if det.ndim != 2 or det.shape[1] != 2:
        raise ValueError(f"detected must be (demonstration index, time) pairs, got shape {det.shape}")
    by_demo: dict[int, list[int]] = {}
    for n, t in detected:
        if not 0 <= n < len(true_switch_times):
            raise ValueError(f"detected transition names demonstration {n}, but there are {len(true_switch_times)}")
        by_demo.setdefault(int(n), []).append(int(t))
    n_det = sum(len(v) for v in by_demo.values())
    n_true = sum(len(s) for s in true_switch_times)
    matched = sum(match_transitions(by_demo.get(n, []), s, tolerance) for n, s in enumerate(true_switch_times))
    precision = matched / n_det if n_det else 1.0
    recall = matched / n_true if n_true else 1.0
    return precision, recall


# ---------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------


def _check_demonstrations(demonstrations, window: int, what: str = "demonstration"):
    """Validate a list of (T_i, p) arrays; return them as float64 arrays."""
    if isinstance(demonstrations, np.ndarray):
        if demonstrations.ndim == 3:
            demonstrations = list(demonstrations)
        else:
            raise TypeError(
                "demonstrations must be a list of arrays of shape (T_i, p) (or one array "
                f"of shape (N, T, p)); got an array of shape {demonstrations.shape}. "
                "Wrap a single demonstration in a list."
            )
    if not isinstance(demonstrations, (list, tuple)):
        raise TypeError(
            f"demonstrations must be a list of arrays of shape (T_i, p), got {type(demonstrations).__name__}"
        )
    if len(demonstrations) == 0:
        raise ValueError("demonstrations is empty: need at least one array of shape (T_i, p)")
    out = []
    for i, d in enumerate(demonstrations):
        name = f"{what} {i}" if what == "demonstration" else what
        try:
            a = np.asarray(d, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name} is not a numeric array: {e}") from None
        if a.ndim != 2:
            raise ValueError(f"{name} must be 2-D of shape (T_i, p), got shape {a.shape}")
        if a.shape[1] == 0:
            raise ValueError(f"{name} has no features (shape {a.shape})")
        if out and a.shape[1] != out[0].shape[1]:
            raise ValueError(
                "demonstrations have ragged feature dimensions: demonstration 0 has "
                f"p={out[0].shape[1]} features, demonstration {i} has p={a.shape[1]}"
            )
        if a.shape[0] < window:
            raise ValueError(f"{name} has {a.shape[0]} steps, shorter than the window of {window} steps")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} contains NaN or infinite values")
        out.append(a)
    return out


def _is_int(x) -> bool:
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


_INIT_PARAMS = ("kmeans", "k-means++", "random", "random_from_data")


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


# ---------------------------------------------------------------------------
# The estimator
# ---------------------------------------------------------------------------


class TransitionStateClustering(BaseEstimator):
    """Transition State Clustering (paper Algorithms 1 and 2).

    Parameters
    ----------
    window : int, default 2
        Window length ``l`` of Algorithm 1 (the authors' default). With ``l = 2`` a
        window is ``(x_{t-1}, x_t)``, whose Gaussian components are local linear models
        (Appendix B).
    kernel : {None, "rbf"}, default None
        ``"rbf"`` embeds the windows with kernel PCA before the first DP-GMM (Sec.
        "Embedding For Segmentation"). Off by default, as in the authors' code
        (``normalize=False``).
    n_kernel_components : int or None, default None
        Number ``p'`` of top eigenvectors kept by the embedding; None means the window
        dimension ``l * p`` (the authors' choice).
    kernel_gamma : float or None, default None
        ``gamma`` of the RBF kernel ``exp(-gamma ||w - w'||^2)`` (the paper's
        ``1 / (2 sigma)``); None means ``1 / (l p)``, scikit-learn's default, which
        the authors used.
    n_components : int, default 50
        Truncation of both DP-GMMs (``dpcluster``'s default, the authors' setting);
        lowered to the number of points when there are fewer.
    weight_concentration_prior : float, default 1.0
        Concentration ``alpha`` of the Dirichlet process (stick-breaking
        ``Beta(1, alpha)``), both stages; larger values favour more components.
        Departure: ``dpcluster`` starts at ``alpha = 1`` and re-estimates it at every
        iteration (an improper Gamma hyper-prior); scikit-learn keeps it fixed, so we
        fix it at that starting value. (scikit-learn's default, ``1 / n_components``,
        would favour fewer components.)
    prior_weight : float, default 10
        Strength ``w`` of the Normal-inverse-Wishart prior of the stage-1 DP-GMM, in
        the parametrisation of ``dpcluster``: the prior counts as ``w`` observations
        placed at the mean and covariance of the data, i.e. ``mean_prior = mean(X)``,
        ``kappa_0 = w``, ``Psi_0 = w Cov(X)``, ``nu_0 = d - 1 + w`` degrees of freedom
        (``w = 1`` is scikit-learn's default prior). Departure: ``dpcluster``'s
        default, which the authors used, is ``w = 0.1``. With it (and a fixed
        concentration) the mixture carves every smooth regime into many short pieces
        (precision 0.43 and 0.73 on the development seeds of the two systems of
        :mod:`hirl.synthetic`, against 1.00 with ``w = 10``; grid {0.1, 1, 10}, seeds
        0-9). ``w = 10`` means a component must be carried by clearly more windows
        than one short regime of one demonstration (about ten) before its own
        covariance outweighs the data's.
    subgoal_prior_weight : float, default 1
        The same for the stage-2 DP-GMM over the transition states. Departure from
        ``dpcluster``'s 0.1: on the development seeds, 0.1 split the five transition
        states of a sub-goal so often that the pruning removed nearly every sub-goal
        of the switched system; 3 merged distinct sub-goals of the feedback system
        (grid {0.1, 1, 3}).
    mass_threshold : float, default 0.9
        Each DP-GMM keeps its largest components until they carry this fraction of the
        mixture weight (the authors' 90%, applied in both stages as in their code); a
        point is labelled with its most likely *kept* component.
    min_demo_fraction : float, default 0.9
        A stage-2 cluster is kept only if *more than* this fraction of the
        demonstrations has a transition in it (the authors' test, strict; their default
        0.9, 0.5 in grid worlds). With 0.9 and fewer than 10 demonstrations every
        demonstration must pass through. Must lie in [0, 1); needs at least two
        demonstrations unless 0.
    alpha : float, default 0.05
        Sub-goal regions are the ``1 - alpha`` quantile sets,
        ``z_alpha = sqrt(chi2.ppf(1 - alpha, p))`` (1.96 in one dimension, the paper's
        example). The paper writes the test as ``x^T Sigma^{-1} x <= z_alpha``; with
        its 1.96 that only makes sense as a distance, so we compare the squared
        Mahalanobis distance with ``z_alpha^2``.
    smooth : bool, default True
        Remove one-step label flips ``a b a`` (as the authors' code did).
    standardize : bool, default True
        Centre and scale each coordinate of the windows (and of the transition states)
        to unit variance before the mixtures and the kernel. Departure: the authors fed
        raw features. Their prior is affine equivariant, so standardising changes only
        the initialisation, ``reg_covar`` and the RBF bandwidth, and makes all three
        independent of the units of the features. Sub-goals are reported in the
        original units.
    max_iter : int, default 1000
        Maximum variational iterations of each DP-GMM (scikit-learn's default of 100
        often stops before convergence; ``dpcluster`` allowed 10000).
    tol : float, default 1e-4
        Convergence threshold on the change of the variational lower bound *per
        point* (scikit-learn's ``tol`` is on the total; we pass ``tol * n``).
    on_nonconvergence : {"warn", "raise"}, default "warn"
        What to do when a DP-GMM has not converged after ``max_iter`` iterations
        (``converged_`` records it either way).
    init_params : str, default "kmeans"
        Initialisation of both mixtures (scikit-learn's ``init_params``). Departure:
        ``dpcluster`` started from random responsibilities (``"random"``), which on
        the development seeds merged distinct regimes.
    random_state : int or None
        Seed of the initialisations and of the kernel eigen-solver.

    Other settings, fixed: full covariances; ``reg_covar = 1e-6`` (on standardised
    data); one initialisation; the sub-goal of a cluster is the sample mean and the
    maximum-likelihood covariance of its transition states, plus ``1e-3`` times the
    variance of all transition states on the diagonal (the authors fitted a one-component
    scikit-learn ``GMM``, whose defaults were a *diagonal* covariance and
    ``min_covar = 1e-3``; we keep the full covariance of the paper's ``Sigma_i``).

    Attributes
    ----------
    n_features_in_ : int
        p, the feature dimension.
    labels_ : list of N int arrays of shape (T_i,)
        Smoothed stage-1 component of each step. The first ``l - 1`` steps (no full
        window yet) take the label of the first window.
    transitions_ : list of (demonstration index, time) pairs
        All stage-1 transitions: the label changes between ``t`` and ``t + 1``.
    transition_states_ : ndarray of shape (n_transitions, p)
        The states ``x_t`` of the transitions.
    transition_times_ : ndarray of shape (n_transitions,)
        Their normalised times ``t / (T_i - 1)``.
    transition_cluster_ : ndarray of shape (n_transitions,)
        Stage-2 mixture component of each transition, before pruning.
    transition_subgoal_ : ndarray of shape (n_transitions,)
        Index into ``subgoals_`` of each transition's cluster, -1 if it was pruned.
    subgoal_transitions_ : list of (demonstration index, time) pairs
        The transitions whose cluster was kept: those TSC reports as sub-goal entries.
    subgoals_ : list of SubGoal
        The sub-goal regions, ordered by mean normalised time.
    n_segment_components_ : int
        Number of stage-1 components kept by the mass cut.
    segment_mixture_, subgoal_mixture_ : BayesianGaussianMixture
        The fitted mixtures (on standardised data; ``subgoal_mixture_`` is None when
        fewer than two transitions were found).
    embedding_ : KernelPCA or None
    converged_ : bool
        Whether both DP-GMMs converged.

    Notes
    -----
    The transition states are clustered in the *original* feature space, not in the
    kernel space: the sub-goals must live where the agent's features live, so that
    Algorithm 3 can test ``x in rho_i`` on the agent's own state.

    A transition at ``t`` means the window ending at ``t`` and the one ending at
    ``t + 1`` fall in different components; ``x_t`` is the last state of the old
    regime (the convention of :mod:`hirl.synthetic`). For ``l = 2`` this is the
    authors' time too; for longer windows they reported the first step of the new
    window, ``t - l + 2`` here. Windows that straddle a switch may fall on either
    side, so with ``l > 2`` a transition can be reported up to ``l - 2`` steps late.

    Examples
    --------
    >>> from hirl.synthetic import feedback_controllers
    >>> data = feedback_controllers(5, random_state=0)
    >>> tsc = TransitionStateClustering(random_state=0).fit(data.demonstrations)
    >>> tsc.transitions_[:3]                      # (demonstration, time) pairs
    [(0, 23), (0, 44), (0, 67)]
    >>> [round(g.time, 2) for g in tsc.subgoals_]  # ordered by normalised time
    [0.26, 0.5, 0.75]
    >>> bool(tsc.subgoals_[0].contains(data.demonstrations[0][23]))
    True
    """

    def __init__(
        self,
        window: int = 2,
        *,
        kernel: str | None = None,
        n_kernel_components: int | None = None,
        kernel_gamma: float | None = None,
        n_components: int = 50,
        weight_concentration_prior: float = 1.0,
        prior_weight: float = 10.0,
        subgoal_prior_weight: float = 1.0,
        mass_threshold: float = 0.9,
        min_demo_fraction: float = 0.9,
        alpha: float = 0.05,
        smooth: bool = True,
        standardize: bool = True,
        max_iter: int = 1000,
        tol: float = 1e-4,
        on_nonconvergence: str = "warn",
        init_params: str = "kmeans",
        random_state=None,
    ):
        self.window = window
        self.kernel = kernel
        self.n_kernel_components = n_kernel_components
        self.kernel_gamma = kernel_gamma
        self.n_components = n_components
        self.weight_concentration_prior = weight_concentration_prior
        self.prior_weight = prior_weight
        self.subgoal_prior_weight = subgoal_prior_weight
        self.mass_threshold = mass_threshold
        self.min_demo_fraction = min_demo_fraction
        self.alpha = alpha
        self.smooth = smooth
        self.standardize = standardize
        self.max_iter = max_iter
        self.tol = tol
        self.on_nonconvergence = on_nonconvergence
        self.init_params = init_params
        self.random_state = random_state

    # -- validation -------------------------------------------------------

    def _check_params(self):
        def integer(name, v, low=1):
            if not _is_int(v) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")

        def positive(name, v):
            if not _is_real(v) or not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a positive number, got {v!r}")

        integer("window", self.window)
        integer("n_components", self.n_components)
        integer("max_iter", self.max_iter)
        if self.kernel not in (None, "rbf"):
            raise ValueError(f"kernel must be None or 'rbf', got {self.kernel!r}")
        if self.n_kernel_components is not None:
            integer("n_kernel_components", self.n_kernel_components)
        if self.kernel_gamma is not None:
            positive("kernel_gamma", self.kernel_gamma)
        positive("weight_concentration_prior", self.weight_concentration_prior)
        positive("prior_weight", self.prior_weight)
        positive("subgoal_prior_weight", self.subgoal_prior_weight)
        positive("tol", self.tol)
        if not _is_real(self.mass_threshold) or not 0 < self.mass_threshold <= 1:
            raise ValueError(f"mass_threshold must lie in (0, 1], got {self.mass_threshold!r}")
        if not _is_real(self.min_demo_fraction) or not 0 <= self.min_demo_fraction < 1:
            raise ValueError(
                f"min_demo_fraction must lie in [0, 1), got {self.min_demo_fraction!r} "
                "(a cluster is kept when MORE than this fraction of demonstrations passes through it)"
            )
        if not _is_real(self.alpha) or not 0 < self.alpha < 1:
            raise ValueError(f"alpha must lie in (0, 1), got {self.alpha!r}")
        if self.on_nonconvergence not in ("warn", "raise"):
            raise ValueError(f"on_nonconvergence must be 'warn' or 'raise', got {self.on_nonconvergence!r}")
        if self.init_params not in _INIT_PARAMS:
            raise ValueError(f"init_params must be one of {_INIT_PARAMS}, got {self.init_params!r}")

    # -- one DP-GMM --------------------------------------------------------

    def _fit_mixture(self, Z: np.ndarray, seed: int, stage: str, prior_weight: float):
        """Fit a DP-GMM to Z (n, d); return it and the kept components (mass cut)."""
        n, d = Z.shape
        w = float(prior_weight)
        cov = np.atleast_2d(np.cov(Z, rowvar=False, bias=True))
        # A coordinate constant over Z would make the prior scale singular.
        cov = cov + 1e-6 * np.eye(d) * max(1.0, float(np.trace(cov)) / d)
        gm = BayesianGaussianMixture(
            n_components=min(self.n_components, n),
            covariance_type="full",
            weight_concentration_prior_type="dirichlet_process",
            weight_concentration_prior=float(self.weight_concentration_prior),
            mean_precision_prior=w,
            mean_prior=Z.mean(axis=0),
            degrees_of_freedom_prior=d - 1.0 + w,
            covariance_prior=w * cov,
            max_iter=self.max_iter,
            tol=float(self.tol) * n,
            n_init=1,
            init_params=self.init_params,
            random_state=seed,
        )
        # The matrices are tiny (d x d per component): multi-threaded BLAS and OpenMP
        # only add synchronisation, which on a loaded machine costs seconds.
        with warnings.catch_warnings(), threadpool_limits(1):
            # We report non-convergence ourselves, naming the stage.
            warnings.simplefilter("ignore", ConvergenceWarning)
            gm.fit(Z)
        if not gm.converged_:
            msg = (
                f"the {stage} DP-GMM did not converge in max_iter={self.max_iter} iterations "
                f"(tol={self.tol} per point); increase max_iter or tol"
            )
            if self.on_nonconvergence == "raise":
                raise RuntimeError(msg)
            warnings.warn(msg, ConvergenceWarning, stacklevel=4)
        # Keep the largest components until they carry mass_threshold of the weight.
        weights = gm.weights_
        order = np.argsort(-weights, kind="stable")
        cum = np.cumsum(weights[order])
        n_keep = int(np.searchsorted(cum, self.mass_threshold * cum[-1] - 1e-12)) + 1
        kept = np.sort(order[: min(n_keep, weights.size)])
        return gm, kept

    @staticmethod
    def _assign(gm, kept, Z) -> np.ndarray:
        """Most likely kept component of each row of Z."""
        # The log-probabilities rather than predict_proba: a point whose posterior
        # mass is all on dropped components would have every kept probability
        # underflow to 0. (Private scikit-learn API; tests pin it against predict.)
        logp = gm._estimate_weighted_log_prob(Z)[:, kept]
        return kept[np.argmax(logp, axis=1)]

    def _scaler(self, Z: np.ndarray):
        if not self.standardize:
            return np.zeros(Z.shape[1]), np.ones(Z.shape[1])
        loc = Z.mean(axis=0)
        scale = Z.std(axis=0)
        # A constant coordinate carries no information; leave it unscaled.
        tiny = 1e-12 * np.maximum(1.0, np.abs(loc))
        return loc, np.where(scale > tiny, scale, 1.0)

    def _embed(self, G: np.ndarray) -> np.ndarray:
        Z = (G - self.window_loc_) / self.window_scale_
        if self.embedding_ is not None:
            Z = self.embedding_.transform(Z)
        return Z

    def _window_labels(self, x: np.ndarray) -> np.ndarray:
        """Smoothed per-step labels (T,) of one validated trajectory."""
        lab = self._assign(self.segment_mixture_, self.kept_components_, self._embed(stack_windows(x, self.window)))
        if self.smooth:
            lab = smooth_labels(lab)
        elif lab.size >= 2:
            lab[0], lab[-1] = lab[1], lab[-2]
        return np.concatenate([np.full(self.window - 1, lab[0]), lab])

    # -- fit / predict ----------------------------------------------------

    def fit(self, demonstrations, y=None):
        """Find the transitions and the ordered sub-goals of ``demonstrations``.

        Parameters
        ----------
        demonstrations : list of N arrays of shape (T_i, p)
            Feature trajectories, each with ``T_i >= window`` steps.
        y : ignored

        Returns
        -------
        self
        """
        if isinstance(self.random_state, (numbers.Real, np.number)):
            check_seed("random_state", self.random_state)
        self._check_params()
        demos = _check_demonstrations(demonstrations, self.window)
        N = len(demos)
        if N < 2 and self.min_demo_fraction > 0:
            raise ValueError(
                f"a single demonstration cannot be pruned with min_demo_fraction="
                f"{self.min_demo_fraction}: every cluster would pass trivially. Give at least "
                "2 demonstrations, or min_demo_fraction=0 to keep every cluster"
            )
        p = demos[0].shape[1]
        self.n_features_in_ = p
        seeds = np.random.default_rng(self.random_state).integers(0, 2**31 - 1, size=3)
        seed_segment, seed_kernel, seed_subgoal = (int(s) for s in seeds)

        # Algorithm 1: windows of all demonstrations, one DP-GMM, label changes.
        G = np.vstack([stack_windows(d, self.window) for d in demos])
        if G.shape[0] < 2:
            raise ValueError("need at least 2 windows over all demonstrations to fit a mixture")
        self.window_loc_, self.window_scale_ = self._scaler(G)
        self.embedding_ = None
        if self.kernel == "rbf":
            n_kc = self.n_kernel_components or G.shape[1]
            with threadpool_limits(1):
                self.embedding_ = KernelPCA(
                    n_components=min(n_kc, G.shape[0] - 1),
                    kernel="rbf",
                    gamma=self.kernel_gamma,
                    random_state=seed_kernel,
                ).fit((G - self.window_loc_) / self.window_scale_)
        self.segment_mixture_, self.kept_components_ = self._fit_mixture(
            self._embed(G), seed_segment, "segmentation (Algorithm 1)", self.prior_weight
        )
        self.n_segment_components_ = int(self.kept_components_.size)

        self.labels_ = [self._window_labels(d) for d in demos]
        transitions, states, times = [], [], []
        for i, (d, lab) in enumerate(zip(demos, self.labels_)):
            for t in np.flatnonzero(lab[:-1] != lab[1:]):
                transitions.append((i, int(t)))
                states.append(d[t])
                times.append(t / max(d.shape[0] - 1, 1))
        self.transitions_ = transitions
        self.transition_states_ = np.array(states, dtype=np.float64).reshape(-1, p)
        self.transition_times_ = np.array(times, dtype=np.float64)

        # Algorithm 2: cluster the transition states in feature space, prune, order.
        self._fit_subgoals(N, p, seed_subgoal)
        self.converged_ = bool(
            self.segment_mixture_.converged_
            and (self.subgoal_mixture_ is None or self.subgoal_mixture_.converged_)
        )
        return self

    def _fit_subgoals(self, N: int, p: int, seed: int) -> None:
        Y = self.transition_states_
        n = Y.shape[0]
        self.transition_subgoal_ = np.full(n, -1, dtype=np.int64)
        self.transition_cluster_ = np.full(n, -1, dtype=np.int64)
        self.subgoals_ = []
        self.subgoal_transitions_ = []
        self.subgoal_mixture_ = None
        if n < 2:
            warnings.warn(f"only {n} transition(s) found: no sub-goal can be estimated", RuntimeWarning, stacklevel=3)
            return
        loc, scale = self._scaler(Y)
        Ys = (Y - loc) / scale
        self.subgoal_mixture_, kept = self._fit_mixture(
            Ys, seed, "transition-state (Algorithm 2)", self.subgoal_prior_weight
        )
        cluster = self._assign(self.subgoal_mixture_, kept, Ys)
        self.transition_cluster_ = cluster
        z = float(np.sqrt(stats.chi2.ppf(1.0 - self.alpha, p)))
        ridge = 1e-3 * np.diag(np.var(Y, axis=0) + 1e-12)
        demo_of = np.array([i for i, _ in self.transitions_])
        found = []
        for c in np.unique(cluster):
            members = cluster == c
            n_demos = int(np.unique(demo_of[members]).size)
            # The authors' test is strict: more than min_demo_fraction of the demos.
            if n_demos / N > self.min_demo_fraction:
                found.append((float(self.transition_times_[members].mean()), int(c), n_demos))
        found.sort()
        for k, (time, c, n_demos) in enumerate(found):
            members = cluster == c
            Yc = Y[members]
            self.transition_subgoal_[members] = k
            self.subgoals_.append(
                SubGoal(
                    mean=Yc.mean(axis=0),
                    covariance=np.atleast_2d(np.cov(Yc, rowvar=False, bias=True)) + ridge,
                    time=time,
                    z_alpha=z,
                    n_demonstrations=n_demos,
                    n_transitions=int(members.sum()),
                )
            )
        self.subgoal_transitions_ = [tr for tr, g in zip(self.transitions_, self.transition_subgoal_) if g >= 0]

    def _check_fitted(self):
        if not hasattr(self, "segment_mixture_"):
            raise ValueError("this TransitionStateClustering is not fitted yet; call fit(demonstrations) first")

    def predict(self, trajectory) -> np.ndarray:
        """Smoothed stage-1 component of every step of a trajectory: (T, p) -> (T,) ints."""
        self._check_fitted()
        (x,) = _check_demonstrations([trajectory], self.window, what="trajectory")
        if x.shape[1] != self.n_features_in_:
            raise ValueError(
                f"trajectory has p={x.shape[1]} features, the model was fitted with p={self.n_features_in_}"
            )
        return self._window_labels(x)

    def predict_transitions(self, trajectory) -> np.ndarray:
        """Times ``t`` of the transitions of a trajectory (label change from t to t+1)."""
        lab = self.predict(trajectory)
        return np.flatnonzero(lab[:-1] != lab[1:])

    def subgoal_index(self, X) -> np.ndarray:
        """Index of the first sub-goal region containing each point of X (n, p), -1 if none."""
        self._check_fitted()
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        out = np.full(X.shape[0], -1, dtype=np.int64)
        for k in range(len(self.subgoals_) - 1, -1, -1):
            out[self.subgoals_[k].contains(X)] = k
        return out
