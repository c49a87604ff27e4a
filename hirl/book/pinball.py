"""The tables, figures and verdict of the pinball chapter (``book/pinball.md``).

Pinball is the first of the paper's counter-examples (appendix, C13 and the Table 2
Pinball row): HIRL is said to over-segment, since every collision starts another linear
regime. The chapter chooses the model grid (:func:`hirl.continuous.coarsest_planning_grid`),
measures where Transition State Clustering puts its transitions relative to the
collisions the simulator reports (:func:`hirl.domains.pinball.expert.transitions_at_collisions`),
and runs the methods of :mod:`hirl.continuous` through
:func:`hirl.experiment.run_experiment` (:class:`hirl.experiment.ModelTask`). Each function here composes those
into one table, figure or verdict of the chapter and returns its data: the rows the
chapter writes to ``_build/results``, the named numbers the prose quotes (``values``:
glue name -> number or text) and, where the chapter shows one, the frame it displays.
Each ``plot_*`` function draws one figure onto axes it is given. The same arguments give
the same data (every random draw is seeded from them), except the measured simulator
speed of :func:`simulator_rate`.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import continuous as HC
from ..claims import over_segments
from ..continuous import pinball_setup
from ..domains.pinball.env import PinballSimulator, draw_table
from ..domains.pinball.expert import transitions_at_collisions
from ..figures import plot_mean_ci
from ..stats import format_ci, mean_ci
from ..streams import sub_seed
# claim_values too: the chapter calls it from this module (P.claim_values)
from . import claim_values, interval, method_key, paper_rows

__all__ = ["GRID_HEADER", "SEGMENTATION_HEADER", "PLANNED_HEADER", "TABLE2_HEADER", "PAPER_TABLE2", "IN_SIM_BUDGET",
           "model_grid", "segmentation_table", "plot_collisions", "simulator_rate", "learner_dev_table",
           "planned_by_method", "competence", "plot_competence", "planned_table", "table2", "plot_curves",
           "c13_evidence", "pipeline_record"]

GRID_HEADER = ["bins", "cells", "planned success (mean)", "planned success (worst)"]
SEGMENTATION_HEADER = ["seed", "transitions", "at collisions", "collisions", "fraction", "chance", "sub-goals",
                       "kept transitions", "demo length", "demo success"]
PLANNED_HEADER = ["method", "planned success [95% CI]", "replications >= 0.5"]
TABLE2_HEADER = ["method", "Max [95% CI]", "AUC [95% CI]", "paper Max", "paper AUC"]
#: Table 2 of the paper, Pinball row: method -> (Max, AUC)
PAPER_TABLE2 = {"RL": (0.481, 6.941), "IRL": (0.424, 10.904), "TSC+Endpoints": (0.793, 9.315), "HIRL": (0.722, 8.331)}
#: simulator steps per replication and method of an in-simulator learner, the order of the acrobot budget
IN_SIM_BUDGET = 100_000


# --- the model grid (table) --------------------------------------------------------------

def model_grid(candidate_bins, dev_seeds, *, samples_per_cell: int, discount: float, min_success: float,
               plan_episodes: int, irl_horizon: int, demo_epsilon: float) -> dict:
    """The model grid, by the rule of the acrobot chapter, and the chapter's setup on it.

    The coarsest of ``candidate_bins`` on which the optimal policy of the estimated
    model reaches the target in at least ``min_success`` of ``plan_episodes``
    real-simulator episodes, averaged over ``dev_seeds``
    (:func:`hirl.continuous.coarsest_planning_grid`; candidates after the first
    qualifying one are not run). ``setup`` is the pinball setup on the chosen grid with
    the chapter's MaxEnt horizon and demonstrator noise; ``rows`` one row
    (:data:`GRID_HEADER`) per candidate run.
    """
    chosen, rows, qualified = HC.coarsest_planning_grid(
        lambda b: pinball_setup(bins=b, samples_per_cell=samples_per_cell), candidate_bins, dev_seeds,
        discount=discount, min_success=min_success, eval_episodes=plan_episodes, stop_at_first=True)
    frame = pd.DataFrame(rows, columns=GRID_HEADER)
    setup = pinball_setup(bins=chosen, samples_per_cell=samples_per_cell, irl_horizon=irl_horizon,
                          demo_epsilon=demo_epsilon)
    n_cells = setup.discretizer.n_cells
    row = frame.loc[frame.bins == str(chosen)].iloc[0]
    values = {"bins": str(chosen), "n_cells": n_cells,
              # a model steps every cell and each of the 5 actions samples_per_cell times
              "model_steps": n_cells * 5 * samples_per_cell,
              "grid_planned": float(row["planned success (mean)"]),
              "grid_qualified": "met" if qualified else "not met by any candidate (the best one is used)"}
    return {"chosen": chosen, "rows": rows, "qualified": qualified, "frame": frame, "setup": setup,
            "values": values}


# --- where the transitions fall (table and figure) ----------------------------------------

def segmentation_table(setup, seeds, n_demos: int, tolerance: int) -> dict:
    """Per replication, TSC's transitions against the simulator's collisions (C13's first two parts).

    For each seed ``s`` of ``seeds``: the demonstrations and TSC fit of that replication's
    learning experiment (``sub_seed(s, 1)``, ``random_state=s``), the fraction of all
    transitions (before pruning) within ``tolerance`` steps of a collision time, and the
    chance rate, the fraction of the times a transition could take that lie that close
    (:func:`hirl.domains.pinball.expert.transitions_at_collisions`). ``seg`` holds the
    per-replication fractions of the replications with any transition (``hit``,
    ``chance``) and of those with any kept transition (``kept_hit``); ``frac_ci``,
    ``diff_ci`` and ``chance_ci`` their mean intervals; ``demos`` and ``tsc`` the first
    replication's, for the figure.
    """
    seg_rows, seg = [], {"hit": [], "chance": [], "kept_hit": []}
    first = None
    for s in seeds:
        demos_s = setup.demonstrate(n_demos, sub_seed(s, 1))
        tsc_s, _, _ = HC.learned_regions(setup, demos_s, random_state=s)
        hit, chance = transitions_at_collisions(tsc_s.transitions_, demos_s, tolerance)
        kept, _ = transitions_at_collisions(tsc_s.subgoal_transitions_, demos_s, tolerance)
        n_coll = sum(int(d.collisions.sum()) for d in demos_s)
        seg_rows.append([s, len(tsc_s.transitions_), int(hit.sum()), n_coll, float(hit.mean()) if hit.size else np.nan,
                         chance, len(tsc_s.subgoals_), len(tsc_s.subgoal_transitions_),
                         float(np.mean([len(d) for d in demos_s])), float(np.mean([d.success for d in demos_s]))])
        if hit.size:
            seg["hit"].append(hit.mean())
            seg["chance"].append(chance)
        if kept.size:
            seg["kept_hit"].append(kept.mean())
        if first is None:
            first = (demos_s, tsc_s)
    if first is None:
        raise ValueError("segmentation_table needs at least one seed")
    frame = pd.DataFrame(seg_rows, columns=SEGMENTATION_HEADER)
    frac_ci = mean_ci(seg["hit"])
    diff_ci = mean_ci(np.array(seg["hit"]) - np.array(seg["chance"]))
    chance_ci = mean_ci(seg["chance"])
    demos, tsc = first
    hit0, _ = transitions_at_collisions(tsc.transitions_, demos, tolerance)
    values = {"n_seg_reps": len(seg["hit"]), "frac_ci": format_ci(frac_ci), "chance_ci": format_ci(chance_ci),
              "diff_ci": format_ci(diff_ci),
              "trans_per_demo": format_ci(mean_ci(frame["transitions"] / n_demos), 1),
              "coll_per_demo": format_ci(mean_ci(frame["collisions"] / n_demos), 1),
              "subgoals_ci": format_ci(mean_ci(frame["sub-goals"]), 1),
              "reps_no_subgoal": int((frame["sub-goals"] == 0).sum()),
              # an interval needs two replications with kept transitions
              "kept_frac": format_ci(mean_ci(seg["kept_hit"])) if len(seg["kept_hit"]) >= 2 else "n/a",
              "n_kept_reps": len(seg["kept_hit"]),
              "demo_len": format_ci(mean_ci(frame["demo length"]), 0),
              "demo_succ": float(frame["demo success"].mean()),
              "n_trans0": len(tsc.transitions_), "n_hit0": int(hit0.sum())}
    return {"rows": seg_rows, "frame": frame, "seg": seg, "frac_ci": frac_ci, "diff_ci": diff_ci,
            "chance_ci": chance_ci, "demos": demos, "tsc": tsc, "hit0": hit0, "values": values}


def plot_collisions(ax, setup, segmentation: dict) -> None:
    """The table with the first replication's demonstrations, their collisions (crosses)
    and TSC's transitions (circles: green within the tolerance of a collision, orange elsewhere)."""
    import matplotlib.pyplot as plt  # the data functions need no plotting library
    demos, tsc, hit0 = segmentation["demos"], segmentation["tsc"], segmentation["hit0"]
    draw_table(ax, setup.domain.config)
    colors = plt.cm.tab10(np.arange(len(demos)) % 10)
    for i, d in enumerate(demos):
        ax.plot(d.states[:, 0], d.states[:, 1], lw=1, color=colors[i], zorder=4)
        c = d.collision_times
        ax.plot(d.states[c, 0], d.states[c, 1], "x", ms=5, color="black", zorder=5)
    for (i, t), h in zip(tsc.transitions_, hit0):
        ax.plot(*demos[i].states[t, :2], "o", ms=8, mfc="none", mew=1.5, color="tab:green" if h else "tab:orange",
                zorder=6)
    ax.plot([], [], "x", color="black", label="collision")
    ax.plot([], [], "o", mfc="none", color="tab:green", label="transition at a collision")
    ax.plot([], [], "o", mfc="none", color="tab:orange", label="transition elsewhere")
    ax.legend(fontsize=7, loc="lower left")


# --- the simulator's speed, and the learner's budget ----------------------------------------

def simulator_rate(n_balls: int = 16, n_steps: int = 100, seed: int = 0) -> float:
    """Simulator steps per second of :class:`~hirl.domains.pinball.env.PinballSimulator` here: ``n_balls``
    balls stepped ``n_steps`` times with uniform random actions (a wall-clock measurement)."""
    sim = PinballSimulator()
    S = sim.reset_batch(n_balls)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    n = 0
    for _ in range(n_steps):
        S, _, _ = sim.step_batch(S, rng.integers(0, 5, n_balls), rng)
        n += n_balls
    return n / (time.perf_counter() - t0)


def learner_dev_table(episodes: int, path: Path | None = None) -> dict:
    """The learner's budget, chosen on the development replications by
    ``benchmarks/pinball_learner_dev.py`` (which wrote ``path``): the smallest candidate
    number of Q-learning episodes whose mean final success on the success reward reaches
    the stated level is the row marked ``declared``.

    Raises ``ValueError`` if the table does not declare exactly one budget or the
    declared one is not ``episodes`` (the chapter's parameter). Returns the table as
    read (``dev``), the frame the chapter shows and the numbers its prose quotes.
    """
    if path is None:
        path = Path(__file__).resolve().parents[2] / "benchmarks" / "pinball_learner_dev.csv"
    dev = pd.read_csv(path)
    declared = dev[dev["declared"]]
    if len(declared) != 1 or int(declared["episodes"].iloc[0]) != episodes:
        raise ValueError(f"the chapter's episodes={episodes} is not the budget the development rule declared "
                         f"({declared['episodes'].tolist()}): rerun benchmarks/pinball_learner_dev.py or fix the parameter")
    values = {"dev_declared_success": f"{float(declared['mean final success'].iloc[0]):.2f}",
              "dev_planned_success": f"{float(declared['mean planned success'].iloc[0]):.2f}",
              "dev_first": f"{int(dev['episodes'].iloc[0]):,}",
              "dev_first_success": f"{float(dev['mean final success'].iloc[0]):.2f}",
              "dev_largest": f"{int(dev['episodes'].iloc[-1]):,}",
              "dev_largest_success": f"{float(dev['mean final success'].iloc[-1]):.2f}"}
    frame = dev[["episodes", "mean final success", "mean planned success", "declared"]].copy()
    frame["replications >= 0.5"] = (dev.filter(like="replication ") >= 0.5).sum(axis=1).astype(str) + " / 10"
    return {"dev": dev, "frame": frame.round(3), "values": values}


# --- competence, planned success, Table 2 ---------------------------------------------------

def planned_by_method(res, methods) -> dict:
    """method -> per-replication success of the optimal policy planned on the replication's model."""
    return {m: np.array([i["planned"] for i in res.info[m]]) for m in methods}


def competence(res, planned: dict, competence_level: float) -> dict:
    """The competence check: the learner trained on the success reward ("RL (success)"),
    its final success over the replications against ``competence_level``, and the planned
    optimum of the same models."""
    comp = res.curves["RL (success)"]
    comp_final = mean_ci(comp[:, -1])
    competent = bool(comp_final.mean >= competence_level)
    values = {"comp_final": format_ci(comp_final), "comp_planned": format_ci(mean_ci(planned["RL (success)"])),
              "competent": "met" if competent else "not met"}
    return {"curves": comp, "final": comp_final, "competent": competent,
            "planned_mean": np.mean(planned["RL (success)"]), "values": values}


def plot_competence(ax, x, comp: dict, competence_level: float) -> None:
    """The success-reward learner's curve, the planned optimum (dashed) and the stated level (dotted)."""
    plot_mean_ci(ax, x, comp["curves"], label="learner, success reward", marker="o")
    ax.axhline(comp["planned_mean"], color="k", ls="--", lw=1, label="planned optimum of the model")
    ax.axhline(competence_level, color="grey", ls=":", lw=0.8)
    ax.set_xlabel("Q-learning episodes (on the model)")
    ax.set_ylabel("success rate (simulator)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)


def planned_table(planned: dict, methods) -> dict:
    """Planned success of every reward (:data:`PLANNED_HEADER`): mean interval and the
    replications at 0.5 or more; ``values`` ``plan_<method>``."""
    rows = [[m, format_ci(mean_ci(planned[m])), int(np.sum(planned[m] >= 0.5))] for m in methods]
    values = {f"plan_{method_key(m)}": format_ci(mean_ci(planned[m])) for m in methods}
    frame = pd.DataFrame(rows, columns=["reward", "planned success [95% CI]", "replications >= 0.5"])
    return {"rows": rows, "frame": frame, "values": values}


def table2(res, methods) -> dict:
    """Table 2, Pinball row (:data:`TABLE2_HEADER`): Max and AUC over the replications
    beside the paper's (:data:`PAPER_TABLE2`; blank for a method the paper does not have);
    ``values`` ``max_<method>``, ``auc_<method>``, the number of evaluations ``n_checks``
    and HIRL's number of regions ``hirl_k``."""
    rows, values = paper_rows(res.metrics(), methods, PAPER_TABLE2)
    values["n_checks"] = len(res.eval_episodes)
    ks = np.array([i["k"] for i in res.info["HIRL"]])
    values["hirl_k"] = format_ci(mean_ci(ks), 1)
    return {"rows": rows, "frame": pd.DataFrame(rows, columns=TABLE2_HEADER), "values": values}


def plot_curves(ax, res, methods) -> None:
    """Each method's success rate in the real simulator against Q-learning episodes."""
    for m in methods:
        plot_mean_ci(ax, res.eval_episodes, res.curves[m], label=m, marker="o")
    ax.set_xlabel("Q-learning episodes (on the model)")
    ax.set_ylabel("success rate (real simulator)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)


# --- the verdict -----------------------------------------------------------------------------

def c13_evidence(res, segmentation: dict, tolerance: int, competent: bool, competence_level: float) -> dict:
    """C13 by :func:`hirl.claims.over_segments` (rules fixed before the runs) on the
    per-replication fractions of :func:`segmentation_table` and the methods' AUCs; the
    precondition is the success-reward learner's competence."""
    seg = segmentation["seg"]
    return over_segments(seg["hit"], seg["chance"], {m: res.auc(m) for m in ("RL", "IRL", "TSC+Endpoints", "HIRL")},
                         tolerance=tolerance, competent=competent, competence_level=competence_level)


def pipeline_record(res, planned: dict, comp: dict, methods, episodes: int) -> dict:
    """The keyword arguments of :func:`hirl.summary.record_pipeline` for pinball: the planned
    success of every reward, the learner's competence and every method's final success
    (pinball has no ground-truth sub-goals)."""
    return {"subgoals": None, "planned_success": {m: interval(planned[m]) for m in methods},
            "competence": {"learner": f"tabular Q-learning on the estimated model, success reward, {episodes} episodes",
                           **interval(comp["curves"][:, -1])},
            "final_success": {m: interval(res.curves[m][:, -1]) for m in methods}}
