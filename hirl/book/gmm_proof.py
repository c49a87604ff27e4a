"""The figures and tables of the chapter "The GMM proof sketch" (``book/gmm_proof.md``).

The paper's Appendix B in two numerical checks: (1) a Gaussian's conditional expectation
over pairs ``(x_t, x_{t+1})`` of a linear system is the least-squares regression of
``x_{t+1}`` on ``x_t`` (:func:`conditional_vs_least_squares`, :func:`convergence_table`);
(2) each component of a mixture over such pairs is a responsibility-weighted local linear
model (:func:`local_models`, :func:`local_models_table`). The estimators are
:func:`hirl.segmentation.gaussian_conditional` and
:func:`hirl.segmentation.least_squares_dynamics`, the switched system
:func:`hirl.synthetic.switched_linear_system`; this module composes them, one function per
figure or table returning data, and a ``plot_*`` function per figure.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.mixture import GaussianMixture

from ..segmentation import gaussian_conditional, least_squares_dynamics
from ..stats import mean_ci
from ..synthetic import switched_linear_system
from ..validation import check_array, check_int, check_seed, check_seed_block

__all__ = ["simulate_linear", "both_estimates", "conditional_vs_least_squares", "convergence_table",
           "plot_convergence", "homogeneous", "local_models", "local_models_table", "plot_local_models"]


def simulate_linear(A, b, T: int, seed: int) -> np.ndarray:
    """(T+1, d) states of ``x_{t+1} = A x_t + b + w_t`` from ``x_0 = 0``, ``w_t`` standard
    normal (seeded by ``seed``)."""
    A = check_array("A", A, ndim=2)
    d = A.shape[0]
    if A.shape != (d, d):
        raise ValueError(f"A must be square, got shape {A.shape}")
    b = check_array("b", b, shape=(d,))
    T = check_int("T", T, low=1)
    rng = np.random.default_rng(check_seed("seed", seed))
    x = np.zeros((T + 1, d))
    for t in range(T):
        x[t + 1] = A @ x[t] + b + rng.standard_normal(d)
    return x


def both_estimates(x: np.ndarray):
    """``(K, c, K_ls, c_ls)``: the conditional map ``E[x_{t+1} | x_t] = K x_t + c`` of the
    maximum-likelihood Gaussian of the pairs of ``x`` (T+1, d), and least squares on them."""
    d = x.shape[1]
    Z = np.hstack([x[:-1], x[1:]])
    K, c = gaussian_conditional(Z.mean(axis=0), np.cov(Z, rowvar=False, bias=True), d)
    K_ls, c_ls = least_squares_dynamics(x[:-1], x[1:])
    return K, c, K_ls, c_ls


def conditional_vs_least_squares(A, b, T: int, n_seeds: int, first_seed: int = 0) -> list[float]:
    """Part 1: per simulation of ``T`` steps, the largest difference between an entry of the
    Gaussian conditional map ``(K, c)`` and the least-squares fit (the identity says 0)."""
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    gap = []
    for s in range(first_seed, first_seed + n_seeds):
        K, c, K_ls, c_ls = both_estimates(simulate_linear(A, b, T, s))
        gap.append(max(np.abs(K - K_ls).max(), np.abs(c - c_ls).max()))
    return gap


def convergence_table(A, b, sizes, n_seeds: int, first_seed: int = 0) -> dict:
    """Part 1: the Frobenius error ``||K - A||_F`` of the conditional (= least-squares)
    estimate from the first ``n`` pairs of one simulation per seed, for each ``n`` of ``sizes``.

    Returns ``error`` (n_seeds, len(sizes)), ``ci`` (its mean and 95% interval over the seeds,
    per size) and ``header``/``rows``, one row per size in the order given.
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    sizes = [check_int(f"sizes[{j}]", n, low=2) for j, n in enumerate(sizes)]
    if not sizes:
        raise ValueError("sizes must list at least one number of pairs, got none")
    A = np.asarray(A, dtype=np.float64)
    err = np.zeros((n_seeds, len(sizes)))
    for i, s in enumerate(range(first_seed, first_seed + n_seeds)):
        x = simulate_linear(A, b, max(sizes), s)
        for j, n in enumerate(sizes):
            K, *_ = both_estimates(x[: n + 1])
            err[i, j] = np.linalg.norm(K - A)
    ci = mean_ci(err)
    return {"error": err, "ci": ci, "header": ["n_pairs", "error_mean", "error_ci_low", "error_ci_high"],
            "rows": [[n, float(m), float(lo), float(hi)] for n, m, lo, hi in zip(sizes, ci.mean, ci.low, ci.high)]}


def plot_convergence(ax, sizes, ci) -> None:
    """The error's mean and interval against the number of pairs (log-log), and a line of
    slope -1/2 through the first mean."""
    ax.loglog(sizes, ci.mean, "o-", label=r"$\|K - A\|_F$ (Gaussian = least squares)")
    ax.fill_between(sizes, ci.low, ci.high, alpha=0.2)
    ax.loglog(sizes, ci.mean[0] * np.sqrt(sizes[0] / np.array(sizes)), "k:", label=r"$\propto 1/\sqrt{n}$")
    ax.set_xlabel("number of pairs $n$")
    ax.set_ylabel("error")
    ax.legend(fontsize=8)


def homogeneous(A_i, c_i) -> np.ndarray:
    """The affine map ``x -> c_i + A_i (x - c_i)`` as a linear map of ``(x, 1)``: (d+1, d+1)."""
    A_i, c_i = np.asarray(A_i, dtype=np.float64), np.asarray(c_i, dtype=np.float64)
    d = len(c_i)
    M = np.eye(d + 1)
    M[:d, :d] = A_i
    M[:d, d] = (np.eye(d) - A_i) @ c_i
    return M


def local_models(seed: int, A_true, centres, *, n_demos: int, regime_steps: int, noise: float):
    """Part 2 for one simulation: ``n_demos`` demonstrations of the switched system whose
    regime i is ``x_{t+1} = c_i + A_i (x_t - c_i) + w_t`` (``A_true``, ``centres``; each regime
    ``regime_steps`` steps, jittered, process noise ``noise``), a full-covariance mixture of as
    many components as regimes fitted to the pairs ``(x_t, x_{t+1})``, and per component:

    ``regime``, the regime that most of its responsibility mass comes from; ``purity``, that
    regime's share of the mass; ``err_mixture``, ``||K_k - A_i||_F`` of its conditional
    expectation; ``err_oracle``, the same of least squares on the regime's pairs with the true
    labels; ``gap_wls``, the largest difference between its conditional map and the
    responsibility-weighted least squares (part 1 says 0).

    Returns ``(rows, gm, data)``: one dict per component, the fitted mixture, the demonstrations.
    """
    m = len(A_true)
    M = np.array([homogeneous(a, c) for a, c in zip(A_true, centres)])
    data = switched_linear_system(n_demos, matrices=M, durations=[regime_steps] * m, jitter=10,
                                  x0=np.array([0.0, 0.0, 1.0]), x0_std=[0.5, 0.5, 0.0],
                                  noise_std=[noise, noise, 0.0], random_state=seed)
    X = np.vstack([d[:-1, :2] for d in data.demonstrations])
    Y = np.vstack([d[1:, :2] for d in data.demonstrations])
    regime = np.concatenate([r[1:] for r in data.regimes])   # regime that produced x_{t+1}
    Z = np.hstack([X, Y])
    gm = GaussianMixture(m, covariance_type="full", random_state=seed).fit(Z)
    resp = gm.predict_proba(Z)
    out = []
    for k in range(m):
        w = resp[:, k]
        i = int(np.bincount(regime, weights=w, minlength=m).argmax())
        mean = w @ Z / w.sum()
        cov = ((Z - mean) * w[:, None]).T @ (Z - mean) / w.sum()
        K, c = gaussian_conditional(mean, cov, 2)
        K_wls, _ = least_squares_dynamics(X, Y, weights=w)
        K_oracle, _ = least_squares_dynamics(X[regime == i], Y[regime == i])
        out.append(dict(seed=seed, component=k, regime=i,
                        purity=float(w[regime == i].sum() / w.sum()),
                        err_mixture=float(np.linalg.norm(K - A_true[i])),
                        err_oracle=float(np.linalg.norm(K_oracle - A_true[i])),
                        gap_wls=float(np.abs(K - K_wls).max())))
    return out, gm, data


def local_models_table(A_true, centres, n_seeds: int, first_seed: int = 0, **settings) -> dict:
    """Part 2 over ``n_seeds`` simulations (``settings`` go to :func:`local_models`).

    Returns ``components`` (a DataFrame, one row per simulation and component),
    ``one_per_regime`` (the fraction of simulations whose components map one-to-one onto the
    regimes), ``header``/``rows`` (one row per regime, numbered from 1: how many simulations
    have a component of it, and the mean and 95% interval over those of the mixture's and the
    oracle's error, each simulation's components of the regime averaged first) and ``ratios``
    (mixture over oracle error, per regime).
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    rows = []
    for s in range(first_seed, first_seed + n_seeds):
        rows += local_models(s, A_true, centres, **settings)[0]
    df = pd.DataFrame(rows)
    one_per_regime = float(np.mean([sorted(g.regime) == list(range(len(A_true))) for _, g in df.groupby("seed")]))
    table = []
    for i in range(len(A_true)):
        sub = df[df.regime == i].groupby("seed")[["err_mixture", "err_oracle"]].mean()
        if len(sub) == 0:
            raise ValueError(f"no mixture component came mostly from regime {i + 1} in any of the "
                             f"{n_seeds} simulations: its error is undefined")
        em, eo = mean_ci(sub.err_mixture.values), mean_ci(sub.err_oracle.values)
        table.append([i + 1, len(sub), float(em.mean), float(em.low), float(em.high),
                      float(eo.mean), float(eo.low), float(eo.high)])
    return {"components": df, "one_per_regime": one_per_regime, "rows": table,
            "header": ["regime", "n_seeds", "mixture_error", "mixture_ci_low", "mixture_ci_high",
                       "oracle_error", "oracle_ci_low", "oracle_ci_high"],
            "ratios": [r[2] / r[5] for r in table]}


def plot_local_models(ax, gm, data, centres) -> None:
    """The demonstrations' states coloured by true regime, each component's one-step
    displacement ``E[x_{t+1} | x_t, k] - x_t`` as arrows within two standard deviations of its
    mean, and the regimes' centres."""
    m = len(centres)
    for d, r in zip(data.demonstrations, data.regimes):
        for i in range(m):
            ax.plot(*d[r == i, :2].T, ".", ms=1.5, color=f"C{i}", alpha=0.5)
    grid = np.stack(np.meshgrid(np.arange(-2, 8.01, 0.5), np.arange(-2, 7.01, 0.5)), -1).reshape(-1, 2)
    for k in range(gm.n_components):
        K, c = gaussian_conditional(gm.means_[k], gm.covariances_[k], 2)
        # Arrows where this component is the most likely one for x_t, and near its mean.
        d = grid - gm.means_[k][:2]
        m2 = np.einsum("ni,ij,nj->n", d, np.linalg.inv(gm.covariances_[k][:2, :2]), d)
        sel = m2 < 4.0
        v = grid[sel] @ K.T + c - grid[sel]
        ax.quiver(*grid[sel].T, *v.T, angles="xy", scale_units="xy", scale=0.4, width=0.004, color="k")
    for i, c in enumerate(centres):
        ax.plot(*c, "*", ms=14, color=f"C{i}", mec="k", label=f"centre of regime {i + 1}")
    ax.set_aspect("equal")
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    ax.legend(fontsize=7, loc="upper right")
