"""The tables and figures of the Transition State Clustering chapter (``book/tsc.md``).

The chapter measures Algorithms 1 and 2 of the paper (Sec. IV), as implemented by
:class:`hirl.segmentation.TransitionStateClustering`, on the two synthetic systems of
:mod:`hirl.synthetic` and on a grid world. Each function here builds the data of one
table or figure from those algorithms; each ``plot_*`` function draws one figure from
that data onto axes it is given. The algorithms themselves stay in
:mod:`hirl.segmentation`, :mod:`hirl.synthetic` and :mod:`hirl.methods`.

Tables are returned as a :class:`Table`: the header and rows written to
``_build/results/`` and the named numbers the chapter's prose quotes (``values``, the
names the chapter glues).
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
import pandas as pd

from .. import methods as M
from .. import synthetic
from ..domains.gridworld.expert import grid_demonstrations
from ..domains.gridworld.worlds import make_domain
from ..figures import draw_region
from ..segmentation import TransitionStateClustering
from ..stats import mean_ci
from ..streams import demonstration_rng

__all__ = ["SYSTEM_NAMES", "SETTINGS_HEADER", "SETTINGS", "SCORE_METRICS", "SENSITIVITY_METRICS",
           "GRID_HEADER", "GRID_BEFORE", "Table", "SeedSweep", "vehicle_example", "plot_vehicle_example",
           "score_table", "kernel_table", "sensitivity_sweeps", "sensitivity_table", "plot_sensitivity",
           "grid_direction_study", "grid_direction_summary", "near_goal", "first_contrasting_demo",
           "plot_grid_stage1"]

#: the two synthetic systems of :mod:`hirl.synthetic`, by key, with the names the tables print
SYSTEM_NAMES = {"feedback": "feedback controllers", "switched": "switched vehicle"}

SETTINGS_HEADER = ["setting", "authors", "ours"]
#: Every setting of the authors' TSC code beside ours; the estimator's docstring gives the
#: reason for each departure. The authors' side comes from the project's reproduction
#: notes and from their public release (``sjyk/tsc-pl``).
SETTINGS = [
    ("window l", "2", "2"),
    ("kernel embedding", "optional RBF kernel PCA, off by default", "same"),
    ("kernel dimension p'", "l p", "l p"),
    ("RBF gamma", "1/(l p) on raw windows", "1/(l p) on standardised windows"),
    ("mixture", "dpcluster variational DP-GMM, NIW prior", "scikit-learn BayesianGaussianMixture, DP prior"),
    ("truncation", "50", "50"),
    ("concentration alpha", "starts at 1, re-estimated each iteration", "1, fixed"),
    ("NIW prior weight, stage 1", "0.1 observation at the data moments", "10 observations"),
    ("NIW prior weight, stage 2", "0.1", "1"),
    ("initialisation", "random responsibilities", "k-means"),
    ("stopping", "change of cluster sizes < 1e-5 n, <= 10000 iterations",
     "change of lower bound < 1e-4 n, <= 1000 iterations; non-convergence warned"),
    ("mass cut", "largest components up to 90% of the weight (70% in the ISRR release), both stages",
     "90%, both stages"),
    ("smoothing", "one-step flips a b a", "a b a and one-step passages a b c"),
    ("first and last steps", "never transitions", "same"),
    ("pruning", "keep a cluster if MORE than 90% of demos pass (50% in grid worlds)", "same, strict"),
    ("stage-1 features", "windows of states", "windows of states; on grids the displacement over 2 steps"),
    ("stage-2 space", "states; DP-GMM over times within each state cluster (ISRR release)",
     "(states, normalised time), one DP-GMM"),
    ("stage-2 covariances", "full (dpcluster)", "diagonal"),
    ("stage-2 restarts", "1", "5, best variational bound"),
    ("merging", "none", "none (optional: clusters whose z_alpha regions overlap)"),
    ("sub-goal Gaussian", "one-component GMM: mean, diagonal covariance + 1e-3",
     "mean, full covariance + 1e-3 x variance of all transition states"),
    ("ordering", "median raw time", "mean normalised time t / (T_i - 1)"),
    ("feature scaling", "none", "each coordinate standardised (sub-goals in original units)"),
    ("region test", "x^T Sigma^-1 x <= z_alpha", "Mahalanobis distance <= z_alpha = sqrt(chi2(1 - alpha, p))"),
]

#: the scores of :func:`hirl.synthetic.evaluate_segmentation` that the scores table reports
SCORE_METRICS = ["precision", "recall", "kept_recall", "subgoal_recall", "subgoal_precision", "subgoal_error",
                 "n_subgoals"]
#: the kernel table's scores
KERNEL_METRICS = ["precision", "recall", "subgoal_recall", "mean_offset"]
#: the sensitivity figure's rows: score and axis label
SENSITIVITY_METRICS = [("precision", "Algorithm 1 precision"), ("recall", "Algorithm 1 recall"),
                       ("subgoal_recall", "sub-goal recall")]


class Table(NamedTuple):
    """A table as written to ``_build/results`` (``header``, ``rows``) and the named
    numbers the chapter quotes from it (``values``: glue name -> number)."""
    header: list
    rows: list
    values: dict


# --- running conditions over seeds --------------------------------------------------

class SeedSweep:
    """Runs TSC conditions on every seed, each (condition, seed) once.

    A condition is ``(key, system, n_demos, data_kwargs, tsc_kwargs)``: ``system`` a key
    of :data:`hirl.synthetic.SYSTEMS`, the kwargs passed to its generator and to
    :class:`~hirl.segmentation.TransitionStateClustering` (``None``: defaults). Each seed
    is one data set, fitted by :func:`hirl.synthetic.segment_and_score`. Results are
    cached by (system, n_demos, settings, seed), not by key, so that each sweep's default
    point, written as the defaults (``None``), is the defaults run and not a second fit.
    """

    def __init__(self, seeds, tolerance: int, n_jobs: int = 1):
        self.seeds = [int(s) for s in seeds]
        if not self.seeds:
            raise ValueError("SeedSweep needs at least one seed")
        self.tolerance = tolerance
        self.n_jobs = n_jobs
        self.cache: dict[str, dict] = {}

    @staticmethod
    def _signature(condition, seed) -> str:
        return repr((condition[1], condition[2], condition[3], condition[4], seed))

    def run(self, conditions, desc: str = "") -> dict:
        """``{key: [score dict of each seed, in seed order]}`` for every condition."""
        from ..runner import map_tasks

        todo = [(c, s) for c in conditions for s in self.seeds if self._signature(c, s) not in self.cache]
        # the sweep's one harness (local processes or a dask cluster), like every experiment's
        results = map_tasks(synthetic.segment_and_score, [(c[1], s, c[2], c[3], c[4], self.tolerance) for c, s in todo],
                            n_jobs=self.n_jobs, progress=desc or None)
        for (c, s), r in zip(todo, results):
            self.cache[self._signature(c, s)] = r
        return {c[0]: [self.cache[self._signature(c, s)] for s in self.seeds] for c in conditions}


# --- Algorithms 1 and 2 on the switched vehicle (figure) ------------------------------

def vehicle_example(n_demos: int, seed: int) -> dict:
    """Algorithms 1 and 2 on one data set of the switched vehicle.

    Returns ``data`` (the :func:`hirl.synthetic.switched_linear_system` data set),
    ``tsc`` (the fitted estimator), ``clusters`` (the stage-2 cluster labels),
    ``demos_per_cluster`` (label -> number of demonstrations with a transition state in
    that cluster, what the pruning counts) and the counts the chapter quotes.
    """
    data = synthetic.switched_linear_system(n_demos, random_state=seed)
    tsc = TransitionStateClustering(random_state=seed).fit(data.demonstrations)
    clusters = np.unique(tsc.transition_cluster_)
    demos_per_cluster = {int(c): len({i for (i, _), cc in zip(tsc.transitions_, tsc.transition_cluster_) if cc == c})
                         for c in clusters}
    return {"data": data, "tsc": tsc, "clusters": clusters, "demos_per_cluster": demos_per_cluster,
            "values": {"v_n_transitions": len(tsc.transitions_),
                       "v_n_true": sum(len(s) for s in data.switch_times),
                       "v_n_clusters": len(clusters),
                       "v_n_subgoals": len(tsc.subgoals_),
                       "v_n_true_subgoals": len(data.subgoals)}}


def plot_vehicle_example(ax, example: dict) -> None:
    """The demonstrations' paths, the transition states coloured by stage-2 cluster
    (grey crosses: pruned clusters), each sub-goal region rho_i as its z_alpha ellipse in
    the position plane, and the true sub-goals."""
    data, tsc = example["data"], example["tsc"]
    for x in data.demonstrations:
        ax.plot(*x[:, :2].T, "-", color="0.75", lw=0.8)
    for c in example["clusters"]:
        sel = tsc.transition_cluster_ == c
        kept = tsc.transition_subgoal_[sel][0] >= 0
        ax.plot(*tsc.transition_states_[sel, :2].T, "o" if kept else "x", ms=6,
                color=f"C{int(c) % 10}" if kept else "0.3",
                label=f"cluster {int(c)}: {example['demos_per_cluster'][int(c)]} demos" + ("" if kept else " (pruned)"))
    for k, g in enumerate(tsc.subgoals_):
        draw_region(ax, g.mean, g.covariance, g.z_alpha, color="k", ls="--")   # its 2-D marginal
        ax.annotate(f"$\\rho_{k + 1}$", g.mean[:2], xytext=(10, -14), textcoords="offset points")
    ax.plot(*data.subgoals[:, :2].T, "k*", ms=10, label="true sub-goals")
    ax.set_aspect("equal")
    ax.set_xlabel("$p_x$ [m]")
    ax.set_ylabel("$p_y$ [m]")
    ax.legend(fontsize=7, loc="lower right")


# --- precision, recall and sub-goal error (tables) -----------------------------------

def _ci(results, metric):
    """Mean and 95% interval of ``metric`` over the seeds where it is defined (finite)."""
    v = np.array([r[metric] for r in results])
    return mean_ci(v[np.isfinite(v)]), int(np.isfinite(v).sum())


def score_table(base: dict) -> Table:
    """Algorithm 1's precision and recall, the kept recall and Algorithm 2's sub-goal
    scores (:data:`SCORE_METRICS`) of each system with the default settings: mean and
    95% interval over the seeds where a score is defined.

    ``base`` is :meth:`SeedSweep.run`'s result keyed by system. Values: ``{system}_{metric}``
    (mean), ``..._lo`` and ``..._hi`` (interval), and ``mean_seconds``, the mean time of one fit.
    """
    rows, values = [], {}
    for name, res in base.items():
        for m in SCORE_METRICS:
            ci, n = _ci(res, m)
            rows.append([SYSTEM_NAMES[name], m, n, float(ci.mean), float(ci.low), float(ci.high)])
            values[f"{name}_{m}"] = float(ci.mean)
            values[f"{name}_{m}_lo"] = float(ci.low)
            values[f"{name}_{m}_hi"] = float(ci.high)
    values["mean_seconds"] = float(np.mean([r["seconds"] for res in base.values() for r in res]))
    return Table(["system", "metric", "n_seeds", "mean", "ci_low", "ci_high"], rows, values)


def kernel_table(base: dict, kernel: dict) -> Table:
    """The scores of :data:`KERNEL_METRICS` without (``"none"``) and with (``"rbf"``) the
    paper's RBF kernel embedding of the windows, per system: mean and interval over the
    seeds where a score is defined. Values: ``kern_{embedding}_{system}_{metric}`` (mean)."""
    rows, values = [], {}
    for name in SYSTEM_NAMES:
        for label, res in (("none", base[name]), ("rbf", kernel[name])):
            row = [SYSTEM_NAMES[name], label]
            for m in KERNEL_METRICS:
                ci, _ = _ci(res, m)
                row += [float(ci.mean), float(ci.low), float(ci.high)]
                values[f"kern_{label}_{name}_{m}"] = float(ci.mean)
            rows.append(row)
    header = ["system", "embedding"] + [f"{m}{s}" for m in KERNEL_METRICS for s in ("", "_ci_low", "_ci_high")]
    return Table(header, rows, values)


# --- sensitivity (figure and table) ------------------------------------------------

class Sweep(NamedTuple):
    """One setting varied: its axis label, its values, and ``condition(system, value)`` ->
    ``(n_demos, data_kwargs, tsc_kwargs)``."""
    label: str
    values: list
    condition: Callable


def sensitivity_sweeps(n_demos: int, noise_factors, windows, concentrations, demo_counts, prior_weights) -> dict:
    """The five sweeps of the sensitivity figure, each varying one setting of TSC (or of
    the data) with the others at their defaults: process noise (times each system's
    default), window l, DP concentration alpha, number of demonstrations N, stage-1 NIW
    prior weight w.

    Each sweep's default value (noise 1, l = 2, alpha = 1, w = 10) is written as the
    defaults (``None``), so that :class:`SeedSweep` reuses the defaults run for it.
    """
    noise_default = {"feedback": np.asarray(synthetic.AGENT_NOISE_STD, float),
                     "switched": np.asarray(synthetic.VEHICLE_NOISE_STD, float)}
    return {
        "noise": Sweep("process noise (x default)", noise_factors,
                       lambda name, v: (n_demos, None if v == 1 else {"noise_std": v * noise_default[name]}, None)),
        "window": Sweep("window l", windows, lambda name, v: (n_demos, None, None if v == 2 else {"window": v})),
        "concentration": Sweep("DP concentration alpha", concentrations,
                               lambda name, v: (n_demos, None, None if v == 1 else {"weight_concentration_prior": v})),
        "demos": Sweep("number of demonstrations N", demo_counts, lambda name, v: (v, None, None)),
        "prior_weight": Sweep("stage-1 prior weight w", prior_weights,
                              lambda name, v: (n_demos, None, None if v == 10 else {"prior_weight": v})),
    }


def sensitivity_curves(runner: SeedSweep, sweeps: dict) -> dict:
    """``{sweep: {(system, value): [score dict of each seed]}}``, every system and value."""
    curves = {}
    for key, sweep in sweeps.items():
        conds = [((name, v), name, *sweep.condition(name, v)) for name in SYSTEM_NAMES for v in sweep.values]
        curves[key] = runner.run(conds, key)
    return curves


def _curve(results) -> list:
    """Mean and interval of each :data:`SENSITIVITY_METRICS` score at every value of a sweep."""
    return [mean_ci([r[m] for r in results]) for m, _ in SENSITIVITY_METRICS]


def sensitivity_table(curves: dict, sweeps: dict) -> Table:
    """The sensitivity figure's points: one row per (sweep, system, score, value) with
    the mean over the seeds and its 95% interval, in the figure's order (sweep, system,
    score, value).

    Values: the numbers the chapter quotes. The extreme and middle values of each sweep
    (``nf_hi``, ``nf_mid`` the smallest noise factor above 1, ``w_lo`` ... ``pw_hi``), the
    number of demonstrations the pruning asks for at the largest N (``n_hi_needed``:
    strictly more than 90%), and per system the mean scores at those values.
    """
    rows = []
    for key, sweep in sweeps.items():
        for name in SYSTEM_NAMES:
            for m, _ in SENSITIVITY_METRICS:
                for v in sweep.values:
                    c = mean_ci([r[m] for r in curves[key][(name, v)]])
                    rows.append([key, name, m, v, float(c.mean), float(c.low), float(c.high)])

    def at(key, name, v, m):
        return float(np.mean([r[m] for r in curves[key][(name, v)]]))

    noise, windows = sweeps["noise"].values, sweeps["window"].values
    alphas, counts, weights = sweeps["concentration"].values, sweeps["demos"].values, sweeps["prior_weight"].values
    nf_hi = max(noise)
    nf_mid = min([v for v in noise if v > 1], default=nf_hi)
    w_lo, w_hi = min(windows), max(windows)
    a_lo, a_hi = min(alphas), max(alphas)
    n_lo, n_hi = min(counts), max(counts)
    pw_lo, pw_hi = min(weights), max(weights)
    values = dict(nf_hi=nf_hi, nf_mid=nf_mid, w_lo=w_lo, w_hi=w_hi, a_lo=a_lo, a_hi=a_hi,
                  n_lo=n_lo, n_hi=n_hi, pw_lo=pw_lo, pw_hi=pw_hi)
    values["n_hi_needed"] = int(np.floor(0.9 * n_hi)) + 1
    for name in SYSTEM_NAMES:
        values[f"noise_mid_{name}_precision"] = at("noise", name, nf_mid, "precision")
        values[f"noise_hi_{name}_precision"] = at("noise", name, nf_hi, "precision")
        values[f"noise_hi_{name}_recall"] = at("noise", name, nf_hi, "recall")
        values[f"w_lo_{name}_precision"] = at("window", name, w_lo, "precision")
        values[f"w_hi_{name}_precision"] = at("window", name, w_hi, "precision")
        # the offset of a detection is undefined on a seed without correct detections
        values[f"w_hi_{name}_offset"] = float(np.nanmean([r["mean_offset"] for r in curves["window"][(name, w_hi)]]))
        values[f"w_hi_{name}_subgoal_recall"] = at("window", name, w_hi, "subgoal_recall")
        values[f"a_lo_{name}_precision"] = at("concentration", name, a_lo, "precision")
        values[f"a_hi_{name}_precision"] = at("concentration", name, a_hi, "precision")
        values[f"a_hi_{name}_subgoal_recall"] = at("concentration", name, a_hi, "subgoal_recall")
        values[f"n_lo_{name}_subgoal_recall"] = at("demos", name, n_lo, "subgoal_recall")
        values[f"n_hi_{name}_subgoal_recall"] = at("demos", name, n_hi, "subgoal_recall")
        values[f"n_hi_{name}_precision"] = at("demos", name, n_hi, "precision")
        values[f"pw_lo_{name}_precision"] = at("prior_weight", name, pw_lo, "precision")
        values[f"pw_hi_{name}_recall"] = at("prior_weight", name, pw_hi, "recall")
        values[f"pw_hi_{name}_precision"] = at("prior_weight", name, pw_hi, "precision")
    return Table(["sweep", "system", "metric", "value", "mean", "ci_low", "ci_high"], rows, values)


def plot_sensitivity(axes, table: Table, sweeps: dict) -> None:
    """Draw :func:`sensitivity_table`'s points: one column of ``axes`` (shape
    (len(SENSITIVITY_METRICS), len(sweeps))) per sweep, one row per score, both systems
    in each panel, the mean with its interval clipped to [0, 1]."""
    df = pd.DataFrame(table.rows, columns=table.header)
    for j, (key, sweep) in enumerate(sweeps.items()):
        for name, style in zip(SYSTEM_NAMES, ("o-", "s--")):
            for i, (m, mlabel) in enumerate(SENSITIVITY_METRICS):
                pts = df[(df.sweep == key) & (df.system == name) & (df.metric == m)]
                ax = axes[i, j]
                ax.plot(sweep.values, pts["mean"].to_numpy(), style, ms=4, label=SYSTEM_NAMES[name])
                ax.fill_between(sweep.values, np.clip(pts.ci_low, 0, 1), np.clip(pts.ci_high, 0, 1), alpha=0.2)
                ax.set_xscale("linear" if key == "window" else "log")
                ax.set_xticks(sweep.values)
                ax.set_xticklabels([f"{v:g}" for v in sweep.values])
                ax.minorticks_off()
                if j == 0:
                    ax.set_ylabel(mlabel)
                if i == len(SENSITIVITY_METRICS) - 1:
                    ax.set_xlabel(sweep.label)
    axes[0, 0].legend(fontsize=8)
    for ax in axes.flat:
        ax.set_ylim(-0.05, 1.05)


# --- on a grid: the direction of travel (table and figure) ---------------------------

GRID_HEADER = ["seed", "stage 1", "components", "horizontal purity", "vertical purity",
               "demos with a transition within 1 cell of goal 0"]
#: stage 1 on windows of states with the synthetic systems' prior, as on main before
#: stage 1 saw the displacements on grids (``hirl.methods.GRID_TSC``)
GRID_BEFORE = dict(segment_on="states", prior_weight=10.0)


def grid_direction_study(n_demos: int, seeds, domain: str = "2D-MP-1", epsilon: float = 0.3) -> dict:
    """Stage 1 on grid demonstrations, on windows of states (:data:`GRID_BEFORE`) and on
    displacements (the grid default, :data:`hirl.methods.GRID_TSC`).

    For each seed: ``n_demos`` demonstrations of the noisy expert (random-action rate
    ``epsilon``), both fits, each one's direction purity (:func:`hirl.methods.direction_purity`)
    and the number of demonstrations with a transition within one cell of goal 0.
    Returns ``env``, ``rows`` (the table, :data:`GRID_HEADER`, in seed order, states
    first) and ``fits`` ((seed, stage-1 label) -> (demonstrations, fit)).
    """
    env = make_domain(domain)
    model = env.tabular_model()
    rows, fits = [], {}
    for seed in seeds:
        demos = grid_demonstrations(env, n_demos, epsilon=epsilon, rng=demonstration_rng(seed),
                                    model=model)
        for label, kw in (("windows of states", GRID_BEFORE), ("displacements", {})):
            fit, _ = M.learned_subgoals(demos, random_state=seed, **kw)
            pur = M.direction_purity(fit, demos)
            near = M.transitions_near(fit, demos, env.goals[0])
            rows.append([seed, label, pur["n_components"], pur["horizontal"], pur["vertical"], near])
            fits[seed, label] = (demos, fit)
    return {"env": env, "seeds": list(seeds), "rows": rows, "fits": fits}


def grid_direction_summary(rows) -> pd.DataFrame:
    """Per stage-1 variant, over the seeds: mean components and horizontal purity, the
    seeds whose left and right moves are mixed (purity below 0.7), and the seeds where
    at least 3 demonstrations have a transition within one cell of goal 0."""
    df = pd.DataFrame(rows, columns=GRID_HEADER)
    return df.groupby("stage 1").agg(
        components=("components", "mean"), horizontal=("horizontal purity", "mean"),
        seeds_mixed=("horizontal purity", lambda v: int(np.sum(np.asarray(v) < 0.7))),
        seeds_goal0=(GRID_HEADER[-1], lambda v: int(np.sum(np.asarray(v) >= 3))))


def near_goal(demos, fit, goal, i: int) -> bool:
    """Whether demonstration ``i`` has a stage-1 transition within one cell (Chebyshev) of ``goal``."""
    g = np.array(goal)
    return any(np.abs(demos.features[i][t] - g).max() <= 1 for j, t in fit.transitions_ if j == i)


def first_contrasting_demo(study: dict, n_demos: int) -> tuple[int, int]:
    """The first (seed, demonstration), in seed order, with no transition near goal 0
    on windows of states and one on displacements: the figure's example of the change."""
    goal = study["env"].goals[0]
    for s in study["seeds"]:
        for i in range(n_demos):
            if (not near_goal(*study["fits"][s, "windows of states"], goal, i)
                    and near_goal(*study["fits"][s, "displacements"], goal, i)):
                return s, i
    raise ValueError("no demonstration has a transition near goal 0 on displacements but not on windows of states")


def plot_grid_stage1(axes, study: dict, seed: int, demo: int) -> None:
    """One demonstration on the map, each step coloured by its stage-1 component, for
    windows of states (``axes[0]``) and displacements (``axes[1]``, sharing the y axis);
    stage-1 transitions as crosses, the goals as stars."""
    env = study["env"]
    for ax, label in zip(axes, ("windows of states", "displacements")):
        demos, fit = study["fits"][seed, label]
        x, lab = demos.features[demo], fit.labels_[demo]
        jit = 0.08 * np.sin(np.arange(len(x)) * 1.7)[:, None]   # separate the two crossings of a cell
        ax.plot(x[:, 1] + jit[:, 0], x[:, 0] + jit[:, 0], color="0.8", lw=0.8, zorder=1)
        ax.scatter(x[:, 1] + jit[:, 0], x[:, 0] + jit[:, 0], c=lab, cmap="tab10", vmin=0, vmax=9, s=18, zorder=2)
        tr = [t for i, t in fit.transitions_ if i == demo]
        ax.scatter(x[tr, 1] + jit[tr, 0], x[tr, 0] + jit[tr, 0], marker="x", color="k", s=40, zorder=3,
                   label="transitions")
        for g, (r, c) in enumerate(env.goals):
            ax.scatter([c], [r], marker="*", s=200, facecolor="none", edgecolor="C3", zorder=4)
            ax.annotate(f"goal {g}", (c, r), textcoords="offset points", xytext=(6, 6), fontsize=8)
        ax.set_title(f"stage 1 on {label}: {len(np.unique(lab))} components", fontsize=9)
        ax.set_xlabel("column")
    axes[0].invert_yaxis()   # rows grow downwards, as in the map (the axes are shared)
    axes[0].set_ylabel("row")
    axes[0].legend(fontsize=7, loc="lower right")
