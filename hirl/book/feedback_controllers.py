"""The tables and figures of the feedback controllers chapter (``book/feedback_controllers.md``).

The chapter checks the paper's Appendix A: a demonstrator that drives a linear system
through a sequence of targets with linear state-feedback controllers
(:func:`hirl.synthetic.feedback_controllers`, :func:`hirl.synthetic.point_mass_controllers`)
produces locally linear regimes whose switches lie in the target regions, and
Transition State Clustering (:class:`hirl.segmentation.TransitionStateClustering`)
should recover those regions. Each function here composes the generator, the
segmentation and its scores (:func:`hirl.synthetic.evaluate_segmentation`) into one
table or figure of the chapter; each ``plot_*`` function draws onto axes it is given.
The same arguments give the same data.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..figures import draw_region
from ..runner import map_tasks
from ..segmentation import TransitionStateClustering, least_squares_dynamics
from ..stats import mean_ci
from ..synthetic import agent, evaluate_segmentation, feedback_controllers, point_mass_controllers, segment_and_score

__all__ = ["REGIMES_HEADER", "SCORES_HEADER", "METRICS", "POINT_MASS_METRICS", "example", "regime_recovery",
           "plot_example", "learned_region_overlap", "data_set_scores", "score_data_sets",
           "score_point_mass", "interval_rows", "point_mass_example", "plot_point_mass"]

REGIMES_HEADER = ["regime", "n_pairs", "error_A_minus_BC", "error_offset"]
SCORES_HEADER = ["metric", "n_seeds", "mean", "ci_low", "ci_high"]
#: the scores of the first-order demonstrator's table, in its rows' order
METRICS = ["precision", "recall", "subgoal_recall", "subgoal_precision", "distance", "spread", "overlap"]
#: the scores of the second-order (point mass) demonstrator's table
POINT_MASS_METRICS = ["precision", "recall", "n_subgoals", "subgoal_recall", "subgoal_precision"]
#: Gaussian samples a learned sub-goal draws to measure how much of it lies in its target region
OVERLAP_SAMPLES = 4000


# --- the demonstrator and one fit (the first table and figure) --------------------------

def example(n_demos: int, seed: int) -> dict:
    """One data set of ``n_demos`` demonstrations of the first-order demonstrator and
    TSC's fit to it (both with ``seed``). ``values``: the critical value ``z_alpha``,
    the target region's radius in cm (``radius_cm``: z_alpha times the standard deviation
    of the first region) and the demonstrations' mean length in steps (``T_mean``);
    ``radius`` is that radius in m."""
    data = feedback_controllers(n_demos, random_state=seed)
    tsc = TransitionStateClustering(random_state=seed).fit(data.demonstrations)
    radius = data.z_alpha * np.sqrt(data.subgoal_covariances[0][0, 0])
    return {"data": data, "tsc": tsc, "radius": radius,
            "values": {"z_alpha": data.z_alpha, "radius_cm": 100 * radius,
                       "T_mean": float(np.mean([len(x) for x in data.demonstrations]))}}


def regime_recovery(data) -> tuple[list, dict]:
    """Each controller is a linear regime: least squares on the pairs (x_t, x_{t+1}) of
    regime i (the regime that produced x_{t+1}) recovers the closed loop A - B C_i and
    its offset B C_i mu_i. Rows as :data:`REGIMES_HEADER`: the regime (1-based), its
    number of pairs, and the Frobenius errors of both; values: the largest error of the
    closed loop (``max_err_A``) and the closed loop's norm (``norm_A``), for scale."""
    A, B, C = agent()
    rows = []
    for i in range(len(data.targets)):
        X = np.vstack([x[:-1][r[1:] == i] for x, r in zip(data.demonstrations, data.regimes)])
        Y = np.vstack([x[1:][r[1:] == i] for x, r in zip(data.demonstrations, data.regimes)])
        K, c = least_squares_dynamics(X, Y)
        rows.append([i + 1, len(X), float(np.linalg.norm(K - (A - B @ C))),
                     float(np.linalg.norm(c - B @ C @ data.targets[i]))])
    return rows, {"max_err_A": max(r[2] for r in rows), "norm_A": float(np.linalg.norm(A - B @ C))}


def plot_example(axes, ex: dict) -> None:
    """Left: the demonstrations, the true transition states, Algorithm 1's detections,
    the target regions rho_i and the learned sub-goal regions (numbered in time order).
    Right: a close-up of the second target, its region and the learned one."""
    data, tsc = ex["data"], ex["tsc"]
    ax = axes[0]
    for n, x in enumerate(data.demonstrations):
        ax.plot(*x.T, "-", color="0.6", lw=0.8)
        ax.plot(*x[data.switch_times[n]].T, "o", mfc="none", mec="k", ms=6,
                label="true transition state" if n == 0 else None)
        found = [t for i, t in tsc.transitions_ if i == n]
        ax.plot(*x[found].T, "x", color="crimson", ms=6, label="detected transition" if n == 0 else None)
    # the last waypoint ends the demonstration and has no region of its own: drawn with the first's shape
    for i, (mu, S) in enumerate(zip(data.targets, [*data.subgoal_covariances, data.subgoal_covariances[0]])):
        draw_region(ax, mu, S, data.z_alpha, color="C0", lw=1.2, label="target region $\\rho_i$" if i == 0 else None)
    for k, g in enumerate(tsc.subgoals_):
        draw_region(ax, g.mean, g.covariance, g.z_alpha, color="C3", ls="--", lw=1.2,
                    label="learned sub-goal region" if k == 0 else None)
        ax.text(*(g.mean + [0.06, -0.08]), str(k + 1), color="C3")
    ax.set_aspect("equal")
    ax.set_xlabel("$x$ [m]")
    ax.set_ylabel("$y$ [m]")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("demonstrations, targets and learned sub-goals")
    ax = axes[1]
    mu = data.targets[1]
    for n, x in enumerate(data.demonstrations):
        ax.plot(*x.T, "-", color="0.6", lw=0.8)
        ax.plot(*x[data.switch_times[n][1]].T, "o", mfc="none", mec="k", ms=8)
    draw_region(ax, mu, data.subgoal_covariances[1], data.z_alpha, color="C0", lw=1.5)
    if len(tsc.subgoals_) > 1:
        g = tsc.subgoals_[1]
        draw_region(ax, g.mean, g.covariance, g.z_alpha, color="C3", ls="--", lw=1.5)
        ax.plot(*g.mean, "+", color="C3", ms=12, mew=2, label="learned mean")
    ax.plot(*mu, "*", color="C0", ms=12, label="target $\\mu_2$")
    ax.set_xlim(mu[0] - 0.25, mu[0] + 0.25)
    ax.set_ylim(mu[1] - 0.25, mu[1] + 0.25)
    ax.set_aspect("equal")
    ax.legend(fontsize=7)
    ax.set_title("close-up of the second target")


# --- what TSC recovers over many data sets (table) -------------------------------------

def learned_region_overlap(g, mu, S, z_alpha: float, rng, n_samples: int = OVERLAP_SAMPLES) -> float:
    """The fraction of the learned sub-goal region ``g`` (``mean``, ``covariance``,
    ``contains``) that lies inside the true region {x : (x - mu)' S^-1 (x - mu) <= z_alpha^2},
    by Monte Carlo: of ``n_samples`` Gaussian samples of the learned sub-goal, those
    inside its own region, and the fraction of those inside the true one."""
    X = rng.multivariate_normal(g.mean, g.covariance, size=n_samples)
    X = X[g.contains(X)]
    e = X - mu
    return np.mean(np.einsum("ni,ij,nj->n", e, np.linalg.inv(S), e) <= z_alpha**2)


def data_set_scores(seed: int, n_demos: int, tolerance: int) -> dict:
    """One data set of the first-order demonstrator (``seed``) and TSC's fit:
    :func:`hirl.synthetic.evaluate_segmentation`'s scores and, when TSC reports as many
    sub-goals as there are targets, the mean distance of a learned mean to its target
    (``distance``, m), the learned region's standard deviation over the true region's
    (``spread``: square root of the ratio of the covariances' traces) and the fraction of
    the learned region inside the true one (``overlap``, :func:`learned_region_overlap`);
    NaN for all three otherwise, since learned and true sub-goals cannot be paired."""
    d = feedback_controllers(n_demos, random_state=seed)
    t = TransitionStateClustering(random_state=seed).fit(d.demonstrations)
    score = evaluate_segmentation(t, d, tolerance)
    if len(t.subgoals_) == len(d.subgoals):
        dist = [np.linalg.norm(g.mean - mu) for g, mu in zip(t.subgoals_, d.subgoals)]
        spread = [np.sqrt(np.trace(g.covariance) / np.trace(S)) for g, S in zip(t.subgoals_, d.subgoal_covariances)]
        rng = np.random.default_rng(seed)   # one generator a data set, drawn in the sub-goals' order
        inside = [learned_region_overlap(g, mu, S, d.z_alpha, rng)
                  for g, mu, S in zip(t.subgoals_, d.subgoals, d.subgoal_covariances)]
        score.update(distance=float(np.mean(dist)), spread=float(np.mean(spread)), overlap=float(np.mean(inside)))
    else:
        score.update(distance=np.nan, spread=np.nan, overlap=np.nan)
    return score


def score_data_sets(seeds, n_demos: int, tolerance: int, n_jobs: int) -> pd.DataFrame:
    """:func:`data_set_scores` of each seed, one row a seed (index: the seeds)."""
    return pd.DataFrame(map_tasks(data_set_scores, [(s, n_demos, tolerance) for s in seeds], n_jobs=n_jobs),
                        index=list(seeds))


def score_point_mass(seeds, n_demos: int, tolerance: int, n_jobs: int) -> pd.DataFrame:
    """The second-order demonstrator's scores (:func:`hirl.synthetic.segment_and_score`
    on ``"point_mass"``), one row a seed."""
    scores = map_tasks(segment_and_score, [("point_mass", s, n_demos) for s in seeds], common={"tolerance": tolerance},
                       n_jobs=n_jobs)
    return pd.DataFrame(scores, index=list(seeds))


def interval_rows(scores: pd.DataFrame, metrics, prefix: str, n_seeds: int | None = None) -> tuple[list, dict]:
    """Mean and 95% interval over the seeds of each metric, rows as :data:`SCORES_HEADER`,
    and the values ``<prefix>_<metric>``, ``..._lo``, ``..._hi``. With ``n_seeds`` None a
    metric's undefined (NaN) seeds are left out and its row counts the rest; with
    ``n_seeds`` given every seed counts (a NaN is then an error of :func:`hirl.stats.mean_ci`)."""
    if missing := [m for m in metrics if m not in scores.columns]:
        raise ValueError(f"the scores have no column(s) {missing}; they have {list(scores.columns)}")
    rows, values = [], {}
    for m in metrics:
        v = scores[m].dropna().values if n_seeds is None else scores[m].values
        ci = mean_ci(v)
        rows.append([m, len(v) if n_seeds is None else n_seeds, float(ci.mean), float(ci.low), float(ci.high)])
        values.update({f"{prefix}_{m}": float(ci.mean), f"{prefix}_{m}_lo": float(ci.low),
                       f"{prefix}_{m}_hi": float(ci.high)})
    return rows, values


# --- the second-order demonstrator (figure) ---------------------------------------------

def point_mass_example(n_demos: int, seed: int) -> dict:
    """One data set of the point mass controlled in acceleration and TSC's fit to it."""
    data = point_mass_controllers(n_demos, random_state=seed)
    return {"data": data, "tsc": TransitionStateClustering(random_state=seed).fit(data.demonstrations)}


def plot_point_mass(axes, ex: dict) -> None:
    """Left: the paths in the plane; right: the speed profiles; both with the true
    transition states (circles) and Algorithm 1's detections (crosses)."""
    data, tsc = ex["data"], ex["tsc"]
    for n, x in enumerate(data.demonstrations):
        speed = np.linalg.norm(x[:, 2:], axis=1)
        axes[0].plot(*x[:, :2].T, "-", color="0.6", lw=0.8)
        axes[0].plot(*x[data.switch_times[n], :2].T, "o", mfc="none", mec="k", ms=6,
                     label="true transition state" if n == 0 else None)
        found = [t for i, t in tsc.transitions_ if i == n]
        axes[0].plot(*x[found, :2].T, "x", color="crimson", ms=6, label="detected transition" if n == 0 else None)
        axes[1].plot(speed, color="0.6", lw=0.8)
        axes[1].plot(data.switch_times[n], speed[data.switch_times[n]], "o", mfc="none", mec="k", ms=6)
        axes[1].plot(found, speed[found], "x", color="crimson", ms=6)
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("$x$ [m]")
    axes[0].set_ylabel("$y$ [m]")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("time step")
    axes[1].set_ylabel("speed [m/s]")
