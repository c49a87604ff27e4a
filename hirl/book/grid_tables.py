"""The tables, figure and verdict the two grid-world chapters share (``book/motion_planning.md``, ``book/maze_two_rooms.md``).

Both chapters run the paper's grid experiment through
:func:`hirl.experiment.run_experiment` (:class:`hirl.experiment.GridTask`), on 2D-MP-1 and 2D-MP-2, and on the Maze
and Two-Rooms. What they show of a run in the same way is built here, once: the
sub-goals found, the planned success, Max and AUC, the learning curves, the pipeline's
links, and the C15 rule (HIRL against the known segmentation). A chapter's own tables
and verdicts stay in its module, :mod:`hirl.book.motion_planning` or
:mod:`hirl.book.maze_two_rooms`; neither imports the other.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from .. import methods as M
from ..claims import near_known_segmentation
from ..experiments import ExperimentResult, planned_rows, subgoal_rows
from ..figures import plot_mean_ci
from ..stats import format_ci, mean_ci

__all__ = ["SUBGOALS_HEADER", "Tables", "prefix", "key", "subgoal_tables", "planned_tables", "plot_learning_curves",
           "metrics_frame", "pipeline_links", "learns_task", "max_ratio", "c15_evidence"]

SUBGOALS_HEADER = ["seed", "goals_in_order", "n_regions", "region_sizes"]


class Tables(NamedTuple):
    """Per-domain rows as written (``rows``: domain -> rows), the numbers the prose quotes
    (``values``) and the frame the chapter shows (``frame``)."""
    rows: dict
    values: dict
    frame: pd.DataFrame


def prefix(domain: str) -> str:
    """The results files' prefix of a domain: ``"2D-MP-1"`` -> ``"2dmp1"``."""
    return domain.lower().replace("-", "")


def key(domain: str) -> str:
    """The glue names' form of a domain: ``"2D-MP-1"`` -> ``"2DMP1"``."""
    return domain.replace("-", "")


# --- the held-out tables ---------------------------------------------------------------

def subgoal_tables(results: dict) -> Tables:
    """Per domain and seed (:func:`hirl.experiments.subgoal_rows`): whether the learned
    regions contain every true goal in order, how many regions, their sizes. Values per
    domain: the fraction and number of seeds in order (``goals_frac_<prefix>``,
    ``goals_n_<prefix>``) and the median region size, end cell excluded (``region_median_<prefix>``)."""
    rows, values, frames = {}, {}, {}
    for domain, res in results.items():
        r = subgoal_rows(res)
        k = prefix(domain)
        ok = np.array([x[1] for x in r], dtype=float)
        values[f"goals_frac_{k}"] = float(ok.mean())
        values[f"goals_n_{k}"] = int(ok.sum())
        sizes = np.concatenate([x[3][:-1] for x in r if len(x[3]) > 1] or [np.array([0])])
        values[f"region_median_{k}"] = float(np.median(sizes))
        rows[domain] = r
        frames[domain] = pd.DataFrame(r, columns=["seed", "goals in order", "regions", "sizes [cells]"])
    frame = pd.concat(frames, names=["domain"]).droplevel(1).set_index("seed", append=True)
    return Tables(rows, values, frame)


def planned_tables(results: dict, methods=M.METHODS) -> Tables:
    """Per domain (:func:`hirl.experiments.planned_rows`): each method's planned success
    (the optimal policy of its reward, scored by the true reward) beside the Max of its
    learning curves, the true reward's row first. Values: ``planned_<method>_<key>`` for
    HIRL, the Oracle, IRL and TSC+Endpoints."""
    rows = {domain: planned_rows(res, methods) for domain, res in results.items()}
    by_method = {d: {r[0]: r for r in rs} for d, rs in rows.items()}
    frame = pd.DataFrame({
        (d, col): {r: (f"{v[1]:.2f} [{v[2]:.2f}, {v[3]:.2f}]" if col == "planned" else
                       ("" if not np.isfinite(v[5]) else f"{v[5]:.2f} [{v[6]:.2f}, {v[7]:.2f}]"))
                   for r, v in by_method[d].items()}
        for d in by_method for col in ("planned", "Max")})
    values = {f"planned_{m.replace('+', '_')}_{key(d)}": float(by_method[d][m][1])
              for d in by_method for m in ("HIRL", "Oracle", "IRL", "TSC+Endpoints")}
    return Tables(rows, values, frame)


def plot_learning_curves(axes, results: dict, shown) -> None:
    """One panel a domain: each shown method's expected true return of its greedy
    policy against the episode (mean and 95% interval over seeds), and the optimum."""
    for ax, (domain, res) in zip(axes, results.items()):
        for m in shown:
            plot_mean_ci(ax, res.eval_episodes, res.curves[m], label=m)
        ax.axhline(res.optimum, color="k", ls="--", lw=1, label="optimum")
        ax.set_title(domain)
        ax.set_xlabel("episode")
        ax.set_ylabel("expected true return of greedy policy")


def metrics_frame(results: dict, methods=M.METHODS) -> pd.DataFrame:
    """Max and AUC (the authors' unnormalised sum of the evaluations) of each method,
    mean and 95% interval over seeds, methods as rows in ``methods``' order, domains as columns."""
    rows = []
    for domain, res in results.items():
        met = res.metrics()
        for m in res.methods:
            rows.append({"domain": domain, "method": m, "Max": format_ci(met[m]["max"]),
                         "AUC": format_ci(met[m]["auc"], 1)})
    return pd.DataFrame(rows).pivot(index="method", columns="domain", values=["Max", "AUC"]).reindex(methods)


# --- verdicts ----------------------------------------------------------------------

def pipeline_links(res: ExperimentResult) -> str:
    """The pipeline's links for HIRL, named in each claim's measurement (which one broke):
    the fraction of seeds whose regions hold every goal in order, and the planned success
    of HIRL's and the Oracle's rewards against the optimum."""
    ok = np.mean([bool(d["goals_in_order"]) for d in res.demos_info])

    def ps(m):
        return format_ci(mean_ci(np.array([i["planned_success"] for i in res.info[m]])))

    return (f"; links: regions hold every goal in order in {ok:.1f} of seeds, planned success "
            f"HIRL {ps('HIRL')}, Oracle {ps('Oracle')}, optimum {res.optimum:.2f}")


def learns_task(res: ExperimentResult, method: str, n_goals: int) -> bool:
    """A method learns the task if its Max interval lies above n_goals - 1/2: every goal
    collected in order, whatever the step costs."""
    return float(mean_ci(res.max_reward(method)).low) > n_goals - 0.5


def max_ratio(res: ExperimentResult) -> float:
    """HIRL's mean Max over the Oracle's (the same IRL with the true goals as sub-goals)."""
    return np.mean(res.max_reward("HIRL")) / np.mean(res.max_reward("Oracle"))


def c15_evidence(res: ExperimentResult, n_goals: int) -> dict:
    """C15 in one domain by :func:`hirl.claims.near_known_segmentation` (HIRL's mean Max at
    least 90% of the Oracle's, :func:`max_ratio`); precondition: the Oracle learns the task
    (:func:`learns_task`). The measurement is followed by the pipeline's links."""
    ev = near_known_segmentation(res.max_reward("HIRL"), res.max_reward("Oracle"), oracle_learns={
        f"the Oracle learns the task (Max interval above {n_goals - 0.5})": learns_task(res, "Oracle", n_goals)})
    return {**ev, "measured": ev["measured"] + pipeline_links(res)}
