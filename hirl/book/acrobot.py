"""The tables, figures and verdicts of the acrobot chapter (``book/acrobot.md``).

The chapter rebuilds the paper's acrobot (Sec. VI, Fig. 7 [A] and [B], the Table 1 row)
and the verdicts on C8, C14 and C16: rewards are fitted and planned on an estimated
tabular model (:mod:`hirl.continuous`), every policy is learned by linear Q-learning
stepping the simulator (:class:`hirl.continuous.SimulatedLearner`), and curves are read
at budgets of simulator steps. Each function here composes those into one table, figure
or verdict of the chapter and returns its data: the rows the chapter writes to
``_build/results``, the named numbers the prose quotes (``values``: glue name -> number
or text) and, where the chapter shows one, the frame it displays. Each ``plot_*``
function draws one figure onto axes it is given. The same arguments give the same data
(every random draw is seeded from them), except the measured learning speeds of
:func:`learner_dev_table`.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import pandas as pd

from .. import continuous as HC
from ..claims import SCOPED_PAPER, acrobot_speed_and_demonstrations, fewer_demonstrations, highest_auc
from ..continuous import acrobot_setup
from ..domains.acrobot.features import acrobot_discretizer
from ..domains.acrobot.features import SUBGOAL_HEIGHTS
from ..domains.acrobot.env import AcrobotSimulator, goal_distance, tip_height
from ..experiment import ExperimentSettings, SimulatorTask, run_experiment
from ..experiments import ExperimentResult
from ..figures import plot_mean_ci
from ..linear_q import CellFeatures, FourierFeatures, LinearRolloutEvaluator, TileFeatures
from ..stats import format_ci, mean_ci
from ..streams import sub_seed
# shared with the pinball chapter (the same glue names, verdict texts and pipeline records)
from . import claim_values, interval, method_key as key, paper_rows

__all__ = ["GRID_HEADER", "CURVE_HEADER", "PLANNED_HEADER", "TABLE1_HEADER", "DEMOS_HEADER", "PAPER_TABLE1",
           "TABLE1_METHODS", "METHODS_B", "TILES", "TABULAR", "StepGrid", "key", "parameter_values", "model_grid",
           "step_grid", "step_curves", "learner_candidates", "make_learner", "learner_dev_table", "declared_learner",
           "untrained_success", "first_demonstrations", "plot_demonstrations", "on_step_curves", "competence",
           "plot_competence", "curve_rows", "planned_table", "reward_returns_table", "plot_curves", "table1",
           "demonstration_counts", "plot_demonstration_counts", "demonstration_rows", "c8_evidence",
           "c14_evidence", "c16_evidence", "verdict_evidence", "claim_values", "pipeline_record", "final_summary",
           "figure"]

GRID_HEADER = ["bins", "cells", "planned success (mean)", "planned success (worst)"]
CURVE_HEADER = ["steps", "mean", "ci_low", "ci_high"]
PLANNED_HEADER = ["method", "planned success [95% CI]", "replications >= 0.6"]
TABLE1_HEADER = ["method", "Max [95% CI]", "AUC [95% CI]", "paper Max", "paper AUC"]
DEMOS_HEADER = ["n_demos", "method", "mean", "ci_low", "ci_high"]
#: Table 1 of the paper, Acrobot row: method -> (Max, AUC)
PAPER_TABLE1 = {"RL": (0.944, 3.447), "IRL": (0.920, 44.111), "TSC+Endpoints": (0.906, 20.935), "HIRL": (0.987, 65.512)}
#: the rows of the chapter's Table 1: the paper's four methods, then the success-only learner
TABLE1_METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL", "RL (success)"]
#: the methods of Fig. 7 [B]
METHODS_B = ["HIRL", "SVM (linear)", "SVM (RBF)"]
#: the candidate learners' names (the Fourier learner's name carries its order and lambda)
TILES, TABULAR = "tile coding", "tabular (one-hot cells)"


def parameter_values(p: dict) -> dict:
    """The chapter's parameters (``p``: name -> value, as in its parameters cell) as the
    prose quotes them: glue name -> number or text."""
    return {"n_seeds": p["n_seeds"], "seed_range": f"{p['first_seed']}-{p['first_seed'] + p['n_seeds'] - 1}",
            "dev_range": f"{p['dev_seeds'][0]}-{p['dev_seeds'][-1]}",
            **{k: p[k] for k in ("fourier_order", "fourier_lambda", "return_episodes", "n_demos", "eval_episodes")},
            "episodes": f"{p['episodes']:,}", "eval_every_steps": f"{p['eval_every_steps']:,}",
            "step_budget": f"{p['step_budget']:,}", "fixed_steps": f"{p['fixed_steps']:,}",
            "grid_every": f"{p['grid_every']:,}",
            **{k: p[k] for k in ("discount", "epsilon", "learning_rate", "noise", "max_steps", "demo_epsilon",
                                 "irl_horizon", "samples_per_cell")},
            "planned_min": p["planned_success_min"], "competence_level": p["competence_level"],
            "tile_bins": str(p["tile_bins"]), "n_tilings": p["n_tilings"],
            "demo_counts": ", ".join(str(n) for n in p["demo_counts"]),
            "c_linear": ", ".join(f"{c:g}" for c in p["svm_c_grid"]["linear"]),
            "c_rbf": ", ".join(f"{c:g}" for c in p["svm_c_grid"]["rbf"])}


def figure(plot, figsize, *args, **kwargs):
    """A new figure of ``figsize`` [in] with one axes, drawn by ``plot(ax, *args, **kwargs)``
    (one of the ``plot_*`` functions here), and closed: the chapter glues it, and an open
    figure would also be shown where it is made."""
    import matplotlib.pyplot as plt  # the data functions need no plotting library
    fig, ax = plt.subplots(figsize=figsize)
    plot(ax, *args, **kwargs)
    plt.close(fig)
    return fig


# --- the model grid (table) ------------------------------------------------------------------

def model_grid(candidate_bins, dev_seeds, *, samples_per_cell: int, discount: float, min_success: float,
               irl_horizon: int, demo_epsilon: float, eval_episodes: int = 100) -> dict:
    """The model grid: the coarsest of ``candidate_bins`` on which the optimal policy of the
    success reward, planned on the estimated model, succeeds in at least ``min_success``
    of ``eval_episodes`` simulator episodes, averaged over the models of ``dev_seeds``
    (:func:`hirl.continuous.coarsest_planning_grid`, every candidate run), and the
    chapter's setup on it. Raises ``ValueError`` if no candidate qualifies (the chapter
    declares none of them a fallback)."""
    chosen, rows, qualified = HC.coarsest_planning_grid(
        lambda b: acrobot_setup(bins=b, samples_per_cell=samples_per_cell), candidate_bins, dev_seeds,
        discount=discount, min_success=min_success, eval_episodes=eval_episodes)
    if not qualified:
        raise ValueError(f"no candidate grid of {list(candidate_bins)} satisfies the planning rule "
                         f"(planned success >= {min_success}): {rows}")
    setup = acrobot_setup(bins=chosen, samples_per_cell=samples_per_cell, irl_horizon=irl_horizon,
                          demo_epsilon=demo_epsilon)
    n_cells = setup.discretizer.n_cells
    # a model steps every cell and each of the 3 torques samples_per_cell times
    values = {"bins": str(chosen), "n_cells": n_cells, "model_steps": n_cells * 3 * samples_per_cell}
    return {"chosen": chosen, "rows": rows, "frame": pd.DataFrame(rows, columns=GRID_HEADER), "setup": setup,
            "values": values}


# --- budgets in simulator steps --------------------------------------------------------------

class StepGrid(NamedTuple):
    """The step budgets at which curves are read (``steps``) and the index of the fixed budget."""
    steps: np.ndarray
    k_fixed: int


def step_grid(grid_every: int, step_budget: int, fixed_steps: int) -> StepGrid:
    """Every ``grid_every`` steps up to ``step_budget``; raises ``ValueError`` if
    ``fixed_steps`` (where C8 and Fig. 7 [B] read the curves) is not one of them."""
    grid = np.arange(grid_every, step_budget + 1, grid_every)
    k_fixed = int(np.searchsorted(grid, fixed_steps))
    if k_fixed >= grid.size or grid[k_fixed] != fixed_steps:
        raise ValueError(f"fixed_steps={fixed_steps} is not a multiple of grid_every={grid_every} "
                         f"within step_budget={step_budget}")
    return StepGrid(grid, k_fixed)


def step_curves(curves, steps, grid, budgets=None) -> np.ndarray:
    """(n, len(grid)) success within each step budget; before a run's first check, 0 (the
    untrained greedy policy, all values equal, applies a constant torque and never swings up).

    ``steps`` (n, n_checks): the steps each run had taken at its checks. ``budgets``
    (n_checks,), for a steps-budget learner (:meth:`hirl.continuous.SimulatedLearner.check_budgets`):
    the budget each check was scheduled at; a check is then read at its budget (the
    learner had taken at least that many steps, its episode in progress completed).
    Raises ``ValueError`` if a run's check came before its budget (the run ran out of
    episodes: raise the episode cap).
    """
    if budgets is not None:
        S, b = np.asarray(steps), np.asarray(budgets)
        if S.ndim != 2 or S.shape[1] != b.size:
            raise ValueError(f"steps must be (n, {b.size}) for {b.size} check budgets, got {S.shape}")
        short = np.argwhere(S < b[None, :])
        if short.size:
            i, k = short[0]
            raise ValueError(f"run {i} was checked at {int(S[i, k]):,} steps, before its budget of "
                             f"{int(b[k]):,}: it ran out of episodes")
        steps = np.broadcast_to(b, S.shape)
    return np.nan_to_num(HC.on_step_grid(curves, steps, grid), nan=0.0)


# --- the learner (table) -----------------------------------------------------------------------

def learner_candidates(tile_bins, n_tilings: int, fourier_order: int, fourier_lambda: float, dev_seeds) -> dict:
    """The candidate learners: name -> (feature map, lambda, development replications).

    The authors' Fourier basis of ``fourier_order`` (coupled, the two angles periodic)
    with Watkins Q(lambda) (first: the issue's rule declares it unless tiles learn
    better, :func:`declared_learner`), tile coding (``n_tilings`` offset copies of a
    ``tile_bins`` grid of the raw state) and the tabular ablation (one-hot cells of that
    grid), each measured on all of ``dev_seeds``.
    """
    lo, hi = AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high
    return {
        fourier_name(fourier_order, fourier_lambda):
            (FourierFeatures(lo, hi, fourier_order, [True, True, False, False]), fourier_lambda, list(dev_seeds)),
        TILES: (TileFeatures(acrobot_discretizer(tile_bins), n_tilings), 0.0, list(dev_seeds)),
        TABULAR: (CellFeatures(acrobot_discretizer(tile_bins)), 0.0, list(dev_seeds)),
    }


def fourier_name(order, lam) -> str:
    """The Fourier candidate's name in the tables."""
    return f"Fourier order {order}, lambda {lam}"


def make_learner(candidates: dict, name: str, **settings) -> HC.SimulatedLearner:
    """The candidate ``name``'s learner with the chapter's ``settings`` (episodes (a cap),
    steps, eval_every_steps, eval_episodes, epsilon, learning_rate, discount; see
    :class:`hirl.continuous.SimulatedLearner`)."""
    settings = {"eval_every": 1, **settings}  # unused under a steps budget, but a field of the learner
    f, lam, _ = candidates[name]
    return HC.SimulatedLearner(f, **settings, trace_decay=lam, name=name)


def learner_dev_table(candidates: dict, domain, grid: StepGrid, settings: dict, *, fixed_steps: int,
                      step_budget: int) -> dict:
    """The development measurement of the feature map: each candidate learns the success
    reward (optimistic start, q_init 1) on its development replications, with the
    chapter's ``settings`` (a steps budget); its success at ``fixed_steps`` and
    ``step_budget`` steps, and its speed in simulator steps per second (learning and
    checks, after a one-episode run that compiles the kernels).

    ``values`` holds the numbers the prose quotes: ``dev_<key>_fixed`` and
    ``dev_<key>_final`` (``key``: "fourier", "tiles", "tabular"), ``<key>_rate``, and
    ``learning_steps``, the steps the candidates learned from (the same for all: the
    budget).
    """
    rows, curves, rates, keys = [], {}, {}, {}
    for name, (f, lam, seeds) in candidates.items():
        keys[name] = "tiles" if name == TILES else "tabular" if name == TABULAR else "fourier"
        HC.SimulatedLearner(f, episodes=1, eval_every=1, eval_episodes=1, trace_decay=lam).run(
            domain, seeds[:1], eval_seed=12345, q_init=1.0)  # compiles outside the timing
        learner = make_learner(candidates, name, **settings)
        t0 = time.perf_counter()
        r = learner.run(domain, seeds, eval_seed=12345, q_init=1.0)
        rates[name] = float(r.steps.sum() / (time.perf_counter() - t0))
        curves[name] = c = step_curves(r.curve, HC.checked_steps(r), grid.steps, learner.check_budgets())
        rows.append([name, f.n_features, len(seeds), format_ci(mean_ci(c[:, grid.k_fixed])),
                     format_ci(mean_ci(c[:, -1])), f"{rates[name]:,.0f}"])
    cols = ["learner", "features", "replications", f"success at {fixed_steps:,} steps",
            f"success at {step_budget:,} steps", "steps/s (learning and checks)"]
    values = {}
    for name, k in keys.items():
        values[f"dev_{k}_fixed"] = format_ci(mean_ci(curves[name][:, grid.k_fixed]))
        values[f"dev_{k}_final"] = format_ci(mean_ci(curves[name][:, -1]))
        values[f"{k}_rate"] = f"{rates[name]:,.0f}"
    return {"rows": rows, "cols": cols, "curves": curves, "rates": rates, "values": values,
            "frame": pd.DataFrame(rows, columns=cols)}


def declared_learner(dev: dict, fourier: str) -> dict:
    """The issue's rule, on the development measurement ``dev`` (:func:`learner_dev_table`):
    the authors' Fourier learner (candidate ``fourier``), unless tile coding learns the
    task better from the true reward, i.e. its mean success at the end of the budget
    (the competence measure) is higher. Returns the chosen name and ``values``
    (``declared``, the name; ``declared_why``, the comparison in words)."""
    f_final, t_final = float(dev["curves"][fourier][:, -1].mean()), float(dev["curves"][TILES][:, -1].mean())
    name = TILES if t_final > f_final else fourier
    why = (f"tile coding's mean success at the end of the budget, {t_final:.3f}, is higher than the Fourier "
           f"learner's {f_final:.3f}" if name == TILES else
           f"the Fourier learner's mean success at the end of the budget, {f_final:.3f}, is at least tile "
           f"coding's {t_final:.3f}")
    return {"name": name, "values": {"declared": name, "declared_why": why}}


def untrained_success(domain, features, seed: int, episodes: int = 100) -> float:
    """Success rate of the untrained greedy policy (the learner's optimistic start, every
    value 1: all actions tie, the first is taken) on ``episodes`` simulator episodes."""
    w = np.repeat(features.initial_weights(1.0)[:, None], 3, axis=1)
    return float(LinearRolloutEvaluator(domain, features, episodes=episodes, seed=seed)(w[None, None])[0])


# --- the demonstrations and the learned sub-goals (figure) --------------------------------------

def first_demonstrations(setup, n_demos: int, seed: int) -> dict:
    """The first held-out replication's demonstrations (``sub_seed(seed, 1)``), TSC's
    sub-goals on them and their model-cell regions (:func:`hirl.continuous.learned_regions`,
    ``random_state=seed``); ``values``: the number of sub-goals, the mean demonstration
    length, the tip height of each sub-goal's mean state and each region's number of cells."""
    demos = setup.demonstrate(n_demos, sub_seed(seed, 1))
    tsc, regions, _ = HC.learned_regions(setup, demos, random_state=seed)
    # a sub-goal's mean is in observation features (cos t1, sin t1, cos t2, sin t2, dt1, dt2)
    sub_heights = [float(tip_height(np.r_[np.arctan2(g.mean[1], g.mean[0]), np.arctan2(g.mean[3], g.mean[2]),
                                          g.mean[4:]])) for g in tsc.subgoals_]
    values = {"n_subgoals": len(tsc.subgoals_), "demo_len": float(np.mean([len(d) for d in demos])),
              "sub_heights": ", ".join(f"{h:.2f}" for h in sub_heights),
              "region_cells": ", ".join(str(int(n)) for n in regions.sum(axis=1))}
    return {"demos": demos, "tsc": tsc, "regions": regions, "values": values}


def plot_demonstrations(ax, first: dict) -> None:
    """The demonstrations' tip height over time, TSC's kept transitions (circles, one colour
    per sub-goal) and the authors' hand-set sub-goal heights (dotted)."""
    import matplotlib.pyplot as plt  # the data functions need no plotting library
    demos, tsc = first["demos"], first["tsc"]
    for i, d in enumerate(demos):
        ax.plot(tip_height(d.states), lw=1, label=f"demo {i + 1}")
    colors = plt.cm.tab10(np.linspace(0, 1, max(1, len(tsc.subgoals_))))
    for (i, t), j in zip(tsc.transitions_, tsc.transition_subgoal_):
        if j >= 0:
            ax.plot(t, tip_height(demos[i].states[t]), "o", ms=6, mfc="none", color=colors[j])
    for h in SUBGOAL_HEIGHTS:
        ax.axhline(h, color="grey", ls=":", lw=0.8)
    ax.set_xlabel("step")
    ax.set_ylabel("tip height [m]")
    ax.legend(fontsize=7, ncol=5, loc="lower right")


# --- the methods' curves on the step grid ---------------------------------------------------------

def on_step_curves(res, methods, grid: StepGrid, learner) -> dict:
    """method -> (n, len(grid)) success at each step budget, every check read at the budget
    it was scheduled at (``learner.check_budgets()``, :func:`step_curves`); a cloned
    policy (SVM) does not learn by RL, so its final success is repeated at every budget.
    Raises ``ValueError`` if a learned method's run was checked before a budget (it ran
    out of episodes, and its curve would be read short)."""
    learned = [m for m in methods if not m.startswith("SVM")]
    on_steps = {m: step_curves(res.curves[m], res.steps[m], grid.steps, learner.check_budgets()) for m in learned}
    for m in methods:
        if m.startswith("SVM"):
            on_steps[m] = np.repeat(res.final[m][:, None], grid.steps.size, axis=1)
    return on_steps


# --- competence (figure and two tables) --------------------------------------------------------------

def competence(res, on_steps: dict, tab_learner, domain, grid: StepGrid, competence_level: float) -> dict:
    """The competence check: the declared learner on the success reward ("RL (success)"),
    and the tabular ablation on the same replications, learner and evaluation seeds;
    the target ``competence_level`` on the mean success at the end of the budget; the
    planned optimum of the models."""
    comp = on_steps["RL (success)"]
    comp_final = mean_ci(comp[:, -1])
    tab = []
    for s in res.seeds:
        r = tab_learner.run(domain, [sub_seed(int(s), 3) % 2**62], eval_seed=sub_seed(int(s), 2), q_init=1.0)
        tab.append(step_curves(r.curve, HC.checked_steps(r), grid.steps, tab_learner.check_budgets())[0])
    tab = np.array(tab)
    competent = bool(comp_final.mean >= competence_level)
    planned_rl = mean_ci(res.planned["RL (success)"])
    values = {"comp_final": format_ci(comp_final), "tab_final": format_ci(mean_ci(tab[:, -1])),
              "tab_fixed": format_ci(mean_ci(tab[:, grid.k_fixed])),
              "comp_fixed": format_ci(mean_ci(comp[:, grid.k_fixed])), "comp_planned": format_ci(planned_rl),
              "competent": "met" if competent else "not met"}
    return {"curves": comp, "tabular": tab, "final": comp_final, "competent": competent, "planned": planned_rl,
            "values": values}


def plot_competence(ax, grid: StepGrid, comp: dict, competence_level: float, declared: str) -> None:
    """The declared learner's (named ``declared``) and the tabular learner's curves on the
    success reward, the planned optimum (dashed) and the target (dotted)."""
    plot_mean_ci(ax, grid.steps, comp["curves"], label=f"{declared} (declared), success reward")
    plot_mean_ci(ax, grid.steps, comp["tabular"], label="tabular (ablation), success reward")
    ax.axhline(comp["planned"].mean, color="k", ls="--", lw=1, label="planned optimum of the model")
    ax.axhline(competence_level, color="grey", ls=":", lw=0.8)
    ax.set_xlabel("simulator steps")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8, loc="lower right")


def curve_rows(grid: StepGrid, curves) -> list:
    """A curve's mean and 95% interval at every step budget (:data:`CURVE_HEADER`)."""
    return [[int(g), *(float(v) for v in (c.mean, c.low, c.high))] for g, c in
            zip(grid.steps, [mean_ci(curves[:, k]) for k in range(grid.steps.size)])]


# --- planned success, and planned against learned (tables) ----------------------------------------

def planned_table(res, learned) -> dict:
    """Planned success of every learned reward (:data:`PLANNED_HEADER`): mean interval and
    the replications at 0.6 or more; ``values`` ``plan_<method>`` and ``plan_n_<method>``."""
    rows = [[m, format_ci(mean_ci(res.planned[m])), int(np.sum(res.planned[m] >= 0.6))] for m in learned]
    values = {}
    for m in learned:
        values[f"plan_{key(m)}"] = format_ci(mean_ci(res.planned[m]))
        values[f"plan_n_{key(m)}"] = int(np.sum(res.planned[m] >= 0.6))
    frame = pd.DataFrame(rows, columns=["reward", "planned success [95% CI]", "replications >= 0.6"])
    return {"rows": rows, "frame": frame, "values": values}


def reward_returns_table(res, on_steps: dict, methods, step_budget: int) -> dict:
    """Planned against learned, per reward of ``methods``: planned and learned success, the
    reward's discounted return summed along the same simulator episodes under the planned
    and the learned policy (:func:`hirl.continuous.reward_returns`), the replications where
    the learned policy earns more, and the fraction of steps each spends in a start cell.
    ``values``: ``ret_l_``, ``ret_p_``, ``ret_n_``, ``start_l_``, ``start_p_<method>``."""
    rows, values = [], {}
    for m in methods:
        ret = {k: np.array([i["returns"][k] for i in res.info[m]])
               for k in ("learned_return", "planned_return", "learned_at_start", "planned_at_start")}
        rows.append([m, format_ci(mean_ci(res.planned[m])), format_ci(mean_ci(on_steps[m][:, -1])),
                     format_ci(mean_ci(ret["planned_return"]), 1), format_ci(mean_ci(ret["learned_return"]), 1),
                     int(np.sum(ret["learned_return"] > ret["planned_return"])),
                     format_ci(mean_ci(ret["planned_at_start"])), format_ci(mean_ci(ret["learned_at_start"]))])
        k = m.replace("+", "_").replace(" ", "")   # these names keep parentheses (no such method here)
        values[f"start_l_{k}"] = format_ci(mean_ci(ret["learned_at_start"]))
        values[f"start_p_{k}"] = format_ci(mean_ci(ret["planned_at_start"]))
        values[f"ret_l_{k}"] = format_ci(mean_ci(ret["learned_return"]), 1)
        values[f"ret_p_{k}"] = format_ci(mean_ci(ret["planned_return"]), 1)
        values[f"ret_n_{k}"] = int(np.sum(ret["learned_return"] > ret["planned_return"]))
    cols = ["reward", "planned success", f"learned success at {step_budget:,} steps", "return, planned policy",
            "return, learned policy", "replications: learned > planned", "time at start, planned",
            "time at start, learned"]
    return {"rows": rows, "cols": cols, "frame": pd.DataFrame(rows, columns=cols), "values": values}


# --- Fig. 7 [A] and Table 1 ---------------------------------------------------------------------------

def plot_curves(ax, grid: StepGrid, on_steps: dict, methods, fixed_steps: int) -> None:
    """Fig. 7 [A]: each method's success against simulator steps (SVMs dashed), the 60% level
    of C8 and its fixed budget (dotted)."""
    for m in methods:
        plot_mean_ci(ax, grid.steps, on_steps[m], label=m, ls="--" if m.startswith("SVM") else "-")
    ax.axhline(0.6, color="grey", lw=0.8, ls=":")
    ax.axvline(fixed_steps, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("simulator steps")
    ax.set_ylabel("success rate (simulator)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)


def table1(res, on_steps: dict, grid: StepGrid, methods) -> dict:
    """Table 1, Acrobot row: the curves on the step grid as an
    :class:`~hirl.experiments.ExperimentResult` (``result``, which the chapter writes), Max
    (the largest value of a curve) and AUC (the sum of its values at the step budgets) of
    :data:`TABLE1_METHODS` beside the paper's (:data:`PAPER_TABLE1`); ``values``
    ``max_<method>``, ``auc_<method>`` and the number of step budgets ``n_grid``."""
    result = ExperimentResult("Acrobot", {m: on_steps[m] for m in methods}, grid.steps, res.seeds, 1.0,
                              {m: res.info[m] for m in methods}, res.demos)
    rows, values = paper_rows(result.metrics(), TABLE1_METHODS, PAPER_TABLE1)
    values["n_grid"] = int(grid.steps.size)
    return {"result": result, "rows": rows, "frame": pd.DataFrame(rows, columns=TABLE1_HEADER), "values": values}


# --- Fig. 7 [B]: success against the number of demonstrations --------------------------------------------

def demonstration_counts(setup, learner, on_steps: dict, grid: StepGrid, *, n_demos: int, demo_counts,
                         n_seeds: int, first_seed: int, n_jobs: int, svm_kwargs: dict) -> dict:
    """n -> method of :data:`METHODS_B` -> per-replication success at the fixed budget
    (``grid.k_fixed``). ``n_demos`` reuses the main run's curves (``on_steps``); every
    other count of ``demo_counts`` runs HIRL and the SVMs on its own replications (same
    seeds). Raises ``ValueError`` if a HIRL run was checked before a budget
    (:func:`step_curves`)."""
    fixed = {n_demos: {m: on_steps[m][:, grid.k_fixed] for m in METHODS_B}}
    for n in demo_counts:
        if n in fixed:
            continue
        r = run_experiment(SimulatorTask(setup, distance=goal_distance, svm_kwargs=svm_kwargs), METHODS_B,
                           range(first_seed, first_seed + n_seeds),
                           ExperimentSettings(n_demos=n, learner=learner, n_jobs=n_jobs))
        # raises if a HIRL run was checked before a budget (it ran out of episodes)
        curve = step_curves(r.curves["HIRL"], r.steps["HIRL"], grid.steps, learner.check_budgets())
        fixed[n] = {"HIRL": curve[:, grid.k_fixed],
                    "SVM (linear)": r.final["SVM (linear)"], "SVM (RBF)": r.final["SVM (RBF)"]}
    return fixed


def plot_demonstration_counts(ax, fixed: dict, fixed_steps: int) -> None:
    """Fig. 7 [B]: success at the fixed budget against the number of demonstrations (SVMs dashed)."""
    ns = sorted(fixed)
    for m in METHODS_B:
        plot_mean_ci(ax, ns, np.column_stack([fixed[n][m] for n in ns]), label=m, marker="o",
                     ls="--" if m.startswith("SVM") else "-")
    ax.set_xlabel("demonstrations")
    ax.set_ylabel(f"success at {fixed_steps:,} steps")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)


def demonstration_rows(fixed: dict) -> dict:
    """Fig. 7 [B]'s data (:data:`DEMOS_HEADER`), count by count, and ``b_summary``, its text."""
    ns = sorted(fixed)
    rows = [[n, m, *[float(v) for v in (mean_ci(fixed[n][m]).mean, mean_ci(fixed[n][m]).low,
                                        mean_ci(fixed[n][m]).high)]] for n in ns for m in METHODS_B]
    summary = "; ".join(f"{n} demonstrations: " + ", ".join(f"{m} {format_ci(mean_ci(fixed[n][m]))}"
                                                            for m in METHODS_B) for n in ns)
    return {"rows": rows, "frame": pd.DataFrame(rows, columns=["demos", "method", "mean", "ci_low", "ci_high"]),
            "values": {"b_summary": summary}}


# --- the verdicts ------------------------------------------------------------------------------------------

def _competence_text(step_budget: int, competence_level: float) -> str:
    return f"the learner's success from the true reward at {step_budget:,} steps >= {competence_level}"


def c8_evidence(on_steps: dict, grid: StepGrid, fixed: dict, *, fixed_steps: int, step_budget: int,
                competent: bool, competence_level: float) -> dict:
    """C8 by :func:`hirl.claims.acrobot_speed_and_demonstrations` on the learned methods'
    curves and Fig. 7 [B]'s successes at the fixed budget."""
    return acrobot_speed_and_demonstrations(
        {m: on_steps[m] for m in ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL"]}, grid.steps, fixed,
        fixed_steps=fixed_steps, step_budget=step_budget, competent=competent, competence_level=competence_level)


def c14_evidence(table: dict, on_steps: dict, *, step_budget: int, competent: bool, competence_level: float) -> dict:
    """C14 by :func:`hirl.claims.highest_auc` on Table 1's AUCs; preconditions: the learner
    is competent, and HIRL's reward is learned at all (mean success at ``step_budget``
    steps at least 0.1)."""
    return highest_auc(
        {m: table["result"].auc(m) for m in ["HIRL", "RL", "IRL", "TSC+Endpoints"]},
        preconditions={_competence_text(step_budget, competence_level): competent,
                       f"HIRL's reward is learned: mean success at {step_budget:,} steps >= 0.1":
                           bool(on_steps["HIRL"][:, -1].mean() >= 0.1)})


def c16_evidence(fixed: dict, *, n_demos: int, fixed_steps: int, step_budget: int, competent: bool,
                 competence_level: float) -> dict:
    """C16 by :func:`hirl.claims.fewer_demonstrations` against the better SVM (higher mean)
    at each count; preconditions: the learner is competent, and HIRL's mean success at
    ``fixed_steps`` reaches 0.1 at some count."""
    ns = sorted(fixed)
    better = {n: max((fixed[n][m] for m in ["SVM (linear)", "SVM (RBF)"]), key=np.mean) for n in ns}
    parts, text = fewer_demonstrations({n: fixed[n]["HIRL"] for n in ns}, better, n_ref=n_demos, level=0.5)
    hirl_learns = bool(max(np.mean(fixed[n]["HIRL"]) for n in ns) >= 0.1)
    return {"paper": SCOPED_PAPER["C16/acrobot"], "measured": text,
            "parts": parts,
            "preconditions": {_competence_text(step_budget, competence_level): competent,
                              f"HIRL's mean success at {fixed_steps:,} steps reaches 0.1 at some count": hirl_learns}}


def verdict_evidence(on_steps: dict, grid: StepGrid, fixed: dict, table: dict, *, n_demos: int, fixed_steps: int,
                     step_budget: int, competent: bool, competence_level: float) -> dict:
    """The chapter's three verdicts in the order it records them: claim id -> the keyword
    arguments of :func:`hirl.claims.record_claim` (the evidence of :func:`c8_evidence`,
    :func:`c14_evidence` and :func:`c16_evidence`, and the figure each verdict reads)."""
    where = dict(step_budget=step_budget, competent=competent, competence_level=competence_level)
    return {"C8": {**c8_evidence(on_steps, grid, fixed, fixed_steps=fixed_steps, **where), "figure": "fig-ac-curves"},
            "C14": {**c14_evidence(table, on_steps, **where), "figure": "fig-ac-curves"},
            "C16": {**c16_evidence(fixed, n_demos=n_demos, fixed_steps=fixed_steps, **where),
                    "figure": "fig-ac-demos-b"}}


def pipeline_record(res, on_steps: dict, comp: dict, methods, learner_name: str, step_budget: int) -> dict:
    """The keyword arguments of :func:`hirl.summary.record_pipeline` for the acrobot: the planned
    success of every learned reward, the learner's competence and every method's final
    success (the acrobot has no ground-truth sub-goals)."""
    learned = [m for m in methods if not m.startswith("SVM")]
    return {"subgoals": None, "planned_success": {m: interval(res.planned[m]) for m in learned},
            "competence": {"learner": f"{learner_name}, success reward, {step_budget:,} steps",
                           **interval(comp["curves"][:, -1])},
            "final_success": {m: interval(on_steps[m][:, -1]) for m in methods}}


def final_summary(res, on_steps: dict, learned) -> str:
    """Each learned reward's mean planned success beside its mean learned success at the end of the budget."""
    return "; ".join(f"{m}: planned {np.mean(res.planned[m]):.2f}, learned "
                     f"{np.mean(on_steps[m][:, -1]):.2f}" for m in learned)
