"""The tables, figure and verdicts of the Maze and Two-Rooms chapter (``book/maze_two_rooms.md``).

The chapter runs the paper's grid experiment (Sec. VI-E, Fig. 8) on the Maze and on
Two-Rooms through :func:`hirl.experiment.run_experiment` (a :class:`hirl.experiment.GridTask`), exactly as
``book/motion_planning.md`` does on 2D-MP-1 and 2D-MP-2. The tables the two chapters
share (sub-goals found, planned success, Max and AUC, the learning curves, the
pipeline's links) are built by the same functions, re-exported here from
:mod:`hirl.book.grid_tables` so that neither chapter carries a copy. What is this
chapter's own: the snapping table on Two-Rooms alone, the maps of Fig. 8 and the
verdicts C11 (the Maze), C12 (Two-Rooms) and C15 (both) with their preconditions.
The same arguments give the same data.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..claims import irl_best_hirl_slower, near_sliding_window
from ..domains.gridworld.expert import grid_demonstrations
from ..domains.gridworld.worlds import make_domain
from ..experiment import ExperimentSettings, GridTask, run_experiment
from ..experiments import ExperimentResult, SNAPPING_HEADER, snapping_rows
from ..figures import draw_grid_map
from ..streams import demonstration_rng
from . import grid_tables
from .grid_tables import (SUBGOALS_HEADER, Tables, key, learns_task, max_ratio, metrics_frame, pipeline_links,
                          planned_tables, plot_learning_curves, prefix, subgoal_tables)

__all__ = ["DOMAINS", "SHOWN", "TABLE_METHODS", "SUBGOALS_HEADER", "Tables", "prefix", "key", "subgoal_tables",
           "planned_tables", "metrics_frame", "plot_learning_curves", "pipeline_links", "max_ratio",
           "snapping_table", "first_replication_maps", "plot_maps", "learns", "c11_evidence", "c12_evidence",
           "c15_evidence"]

#: the chapter's two domains, in the order of its figure's columns
DOMAINS = ["Maze", "Two-Rooms"]
#: the methods whose learning curves Fig. 8 shows
SHOWN = ["RL", "IRL", "TSC+Endpoints", "HIRL", "HIRL [f; v]", "Sliding window", "Oracle"]
#: the methods of the paper's Table 2 row for the Maze, among which C11 says IRL is best
TABLE_METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL"]


# --- the authors' snapping beside the regions, on Two-Rooms (table) --------------------

def snapping_table(regions: ExperimentResult, n_seeds: int, n_demos: int, settings, first_seed: int,
                   demo_epsilon: float, window: int, n_jobs: int, domain: str = "Two-Rooms"
                   ) -> tuple[list, dict, pd.DataFrame]:
    """The authors' snapping (one well-visited cell per sub-goal) beside the regions of
    ``regions`` (the held-out run of ``domain``), on the same seeds: HIRL rerun with
    ``subgoals="snapped"``, then :func:`hirl.experiments.snapping_rows`. Returns the rows
    as written, the values ``snap_ok_<mode>`` (fraction of seeds whose sub-goals contain
    every goal in order) and the frame shown, one row per mode."""
    snapped = run_experiment(GridTask(domain, demo_epsilon=demo_epsilon, window=window, subgoals="snapped"), ["HIRL"],
                             range(first_seed, first_seed + n_seeds),
                             ExperimentSettings(n_demos=n_demos, learner=settings, n_jobs=n_jobs, planned=True,
                                                progress=False))
    rows = snapping_rows(regions, snapped)
    values = {f"snap_ok_{r[1]}": r[2] for r in rows}
    frame = pd.DataFrame({"goals in order": [r[2] for r in rows], "median cells": [r[3] for r in rows],
                          "HIRL planned": [f"{r[4]:.2f} [{r[5]:.2f}, {r[6]:.2f}]" for r in rows],
                          "HIRL Max": [f"{r[7]:.2f} [{r[8]:.2f}, {r[9]:.2f}]" for r in rows]},
                         index=[r[1] for r in rows])
    return rows, values, frame


# --- the maps of Fig. 8 -----------------------------------------------------------------

def first_replication_maps(results: dict, n_demos: int, demo_epsilon: float, first_seed: int) -> dict:
    """Per domain, what the top row of Fig. 8 shows for the first replication: the
    environment, its demonstrations (redrawn with the seed the experiment used,
    ``demonstration_rng(first_seed)``) and the mean cell (row, column) of each learned
    sub-goal region of HIRL, in order."""
    maps = {}
    for domain, res in results.items():
        env = make_domain(domain)
        demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon,
                                    rng=demonstration_rng(first_seed), model=env.tabular_model())
        maps[domain] = {"env": env, "demos": demos,
                        "subgoals": [np.mean(r, axis=0) for r in res.info["HIRL"][0]["subgoal_rc"]]}
    return maps


def plot_maps(axes, maps: dict) -> None:
    """One panel a domain: the map, the demonstrations and the learned sub-goals
    (numbered circles at each region's mean cell)."""
    for ax, (domain, m) in zip(axes, maps.items()):
        draw_grid_map(ax, m["env"], paths=m["demos"].features, subgoals=m["subgoals"],
                      title=f"{domain}: demonstrations and learned sub-goals")


# --- verdicts ---------------------------------------------------------------------------

def learns(res: ExperimentResult, method: str) -> bool:
    """A method learns the task if its Max interval lies above the number of the domain's
    goals minus 1/2: every goal collected in order, whatever the step costs."""
    return learns_task(res, method, len(make_domain(res.domain).goals))


def c11_evidence(maze: ExperimentResult) -> dict:
    """C11 on the Maze by :func:`hirl.claims.irl_best_hirl_slower` over :data:`TABLE_METHODS`'
    AUCs; precondition: IRL learns the task (:func:`learns`)."""
    return irl_best_hirl_slower({m: maze.auc(m) for m in TABLE_METHODS}, irl_learns=learns(maze, "IRL"))


def c12_evidence(rooms: ExperimentResult) -> dict:
    """C12 on Two-Rooms by :func:`hirl.claims.near_sliding_window`; precondition: the sliding
    window learns the task. The measurement is followed by the pipeline's links."""
    ev = near_sliding_window(rooms.auc("HIRL"), rooms.auc("Sliding window"),
                             window_learns=learns(rooms, "Sliding window"))
    return {**ev, "measured": ev["measured"] + pipeline_links(rooms)}


def c15_evidence(res: ExperimentResult) -> dict:
    """C15 in one domain: HIRL's mean Max is at least 90% of the Oracle's (the same IRL
    with the true goals as sub-goals, :func:`max_ratio`). Precondition: the Oracle learns
    the task. The rule is :func:`hirl.book.grid_tables.c15_evidence`'s; only the
    precondition's wording is this chapter's (without the threshold, as its claims were
    recorded), so that its claims file stays what it was."""
    ev = grid_tables.c15_evidence(res, len(make_domain(res.domain).goals))
    (held,) = ev["preconditions"].values()
    return {**ev, "preconditions": {"the Oracle learns the task": held}}
