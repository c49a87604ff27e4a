"""The tables, figures and verdicts of the 2D motion planning chapter (``book/motion_planning.md``).

The chapter runs the paper's first experiment (Sec. VI-B, Fig. 2) on 2D-MP-1 and our
2D-MP-2 through :func:`hirl.experiment.run_experiment` (a :class:`hirl.experiment.GridTask`), and diagnoses the
segmentation -> reward link on development seeds. Each function here composes those
runs (and the methods of :mod:`hirl.methods`) into one table, figure or verdict of the
chapter; each ``plot_*`` function draws one figure onto axes it is given. A table comes
as its rows (what the chapter writes to ``_build/results``), the named numbers the prose
quotes (``values``: glue name -> number or text) and, where the chapter shows it, the
frame it displays. The tables, figure and C15 rule it shares with the Maze and Two-Rooms
chapter are :mod:`hirl.book.grid_tables`' (re-exported here for the chapter).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import methods as M
from ..claims import highest_auc, sequential_task_learned
from ..domains.gridworld.expert import grid_demonstrations
from ..domains.gridworld.worlds import make_domain
from ..experiment import ExperimentSettings, GridTask, run_experiment
from ..experiments import ExperimentResult, planned_path, planned_success, snapping_rows
from ..figures import draw_grid_map, draw_grid_values
from ..rl import q_learning
from ..stats import format_ci, mean_ci
from ..streams import demonstration_rng
# the tables, figure and C15 rule this chapter shares with the Maze and Two-Rooms chapter
from .grid_tables import (SUBGOALS_HEADER, Tables, c15_evidence, key, learns_task, max_ratio, metrics_frame,
                          pipeline_links, planned_tables, plot_learning_curves, prefix, subgoal_tables)

__all__ = ["DOMAINS", "RULE_DOMAINS", "DIAGNOSIS_PANELS", "SUBGOALS_HEADER", "Tables", "prefix", "key",
           "region_diagnosis", "plot_region_diagnosis", "rule_of_choice", "DEV_QUOTES", "region_rule_values",
           "region_rules_frame", "domain_example", "plot_domain_example", "subgoal_tables", "planned_tables",
           "snapping_table", "plot_learning_curves", "metrics_frame", "pipeline_links", "c10_evidence",
           "c14_evidence", "c15_evidence", "max_ratio", "verdict_evidence", "verdict_values"]

#: the chapter's two held-out domains
DOMAINS = ["2D-MP-1", "2D-MP-2"]
#: the domains on which the region rule is chosen (development seeds)
RULE_DOMAINS = ["2D-MP-1", "2D-MP-2", "Two-Rooms"]
#: the diagnosis figure's panels, (region rule, value of the sequence's end), left to right:
#: last session's rule, the turning points, the turning points with absorbing ends
DIAGNOSIS_PANELS = [("zalpha+transitions", "zero"), ("zalpha+turns", "zero"), ("zalpha+turns", "absorbing")]


# --- from regions to reward: the diagnosis on a development seed (figure) --------------

def region_diagnosis(n_demos: int, demo_epsilon: float, seed: int = 0, domain: str = "2D-MP-1",
                     panels=DIAGNOSIS_PANELS) -> dict:
    """Where the segmentation -> reward link breaks, on one development seed.

    One TSC fit of ``n_demos`` demonstrations (random-action rate ``demo_epsilon``); for
    each (rule, ends) of ``panels``: the learned regions
    (:func:`hirl.methods.grid_subgoal_regions`), HIRL's learning problem, and the most
    likely episode of the policy planned on its reward (:func:`hirl.experiments.planned_path`),
    as cells and learned progress values. ``table`` holds, per panel, the planned success,
    the number of regions ``k``, the progress value where the planned episode ends, whether
    it ends in a terminal state, its steps, and whether the regions contain every goal in
    order; ``values`` the numbers the chapter quotes (``diag_planned_<rule>`` ...).
    """
    env = make_domain(domain)
    model = env.tabular_model()
    demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon, rng=demonstration_rng(seed),
                                model=model)
    tsc, _ = M.learned_subgoals(demos, random_state=seed)
    out, table = [], {}
    for rule, ends in panels:
        R = M.grid_subgoal_regions(model, demos, tsc, rule=rule)
        prob = M.hirl_problem(model, demos, R, ends=ends)
        path = planned_path(prob)
        # an augmented state is progress * n_cells + cell
        cells = model.cells[prob.observation[path] % model.n_cells]
        level = prob.observation[path] // model.n_cells
        out.append({"rule": rule, "ends": ends, "regions": R, "cells": cells, "level": level})
        table[rule if ends == "zero" else f"{rule} {ends}"] = {
            "planned": planned_success(prob), "k": len(R), "final_level": int(level[-1]),
            "ends": bool(prob.mdp.terminal[path[-1]]), "steps": len(path) - 1,
            "contains": bool(M.goals_in_order(model, R, env.goals))}
    values = {}
    for name, d in table.items():
        k = name.replace("+", "_").replace(" ", "_")
        values[f"diag_planned_{k}"] = d["planned"]
        values[f"diag_level_{k}"] = d["final_level"]
        values[f"diag_k_{k}"] = d["k"]
    return {"env": env, "model": model, "panels": out, "table": table, "values": values}


def plot_region_diagnosis(axes, diagnosis: dict) -> None:
    """One panel a (rule, ends): the map, the learned regions shaded one colour each in
    order, the planned episode, labelled with the learned progress value where it advances."""
    env, model = diagnosis["env"], diagnosis["model"]
    for ax, p in zip(axes, diagnosis["panels"]):
        rc, level = p["cells"], p["level"]
        draw_grid_map(ax, env, paths=[rc], title=f"rule {p['rule']!r}, ends {p['ends']!r}")
        for i, r in enumerate(p["regions"]):
            cells_i = model.cells[r]
            ax.scatter(cells_i[:, 1], cells_i[:, 0], s=150, marker="s", alpha=0.22, color=f"C{i + 1}",
                       linewidths=0)
        for t in np.flatnonzero(np.diff(level)) + 1:    # where the learned progress advanced
            ax.text(rc[t, 1] - 0.3, rc[t, 0] + 0.35, f"j={level[t]}", fontsize=8, color="navy")


# --- the region rule and the end's value, chosen on development seeds (table) -----------

def rule_of_choice(rule_rows, in_order_at: float) -> dict:
    """The rule of choice, fixed before the held-out runs: among the learned rules
    (not ``"true goals"``) whose regions contain every goal in order in at least
    ``in_order_at`` of the seeds on every domain, the (rule, ends) with the highest mean,
    over the domains, of HIRL's planned success divided by the task's optimum.

    ``rule_rows``: :func:`hirl.experiments.compare_region_rules`'s rows. Returns ``score``
    ((rule, ends) -> that mean, minus infinity if not eligible), ``chosen``, ``second``
    (the runner-up) and ``values``: what the chapter quotes, including whether the
    package's default (``REGION_RULES[0]``, ``AUGMENTED_ENDS``) is the chosen pair.
    """
    from ..experiments import RULES_HEADER

    df = pd.DataFrame(rule_rows, columns=RULES_HEADER)
    score = {}
    for (rule, ends), g in df[df.rule != "true goals"].groupby(["rule", "ends"]):
        eligible = bool((g["goals_in_order"] >= in_order_at).all())
        score[rule, ends] = float((g["planned"] / g["optimum"]).mean()) if eligible else -np.inf
    if not score:
        raise ValueError("rule_of_choice needs rows of at least one learned rule (not only 'true goals')")
    chosen = max(score, key=score.get)
    second = max((p for p in score if p != chosen), key=score.get)
    values = {"runner_up": f"{second[0]!r} with ends {second[1]!r}",
              "chosen_margin": score[chosen] - score[second],
              "chosen_rule": f"{chosen[0]!r} with ends {chosen[1]!r}",
              "chosen_score": score[chosen],
              "chosen_is_default": "is" if chosen == (M.REGION_RULES[0], M.AUGMENTED_ENDS) else "is NOT"}
    return {"score": score, "chosen": chosen, "second": second, "values": values}


#: The development numbers the chapter quotes from the rule comparison: glue name (``{k}``:
#: the domain's :func:`key`), and the rule, ends and column of the row it is read from.
DEV_QUOTES = [
    ("dev_ok_{k}_zalpha_turns", "zalpha+turns", "zero", "goals_in_order"),
    ("dev_ok_{k}_zalpha_transitions", "zalpha+transitions", "zero", "goals_in_order"),
    ("dev_oracle_zero_{k}", "true goals", "zero", "planned"),
    ("dev_oracle_abs_{k}", "true goals", "absorbing", "planned"),
    ("dev_most_abs_{k}", "most turns", "absorbing", "planned"),
    ("dev_big_abs_{k}", "zalpha+turns", "absorbing", "planned"),
    ("dev_most_ok_{k}", "most turns", "zero", "goals_in_order"),
    ("dev_opt_{k}", "true goals", "zero", "optimum"),
    ("dev_adv_big_{k}", "zalpha+turns", "absorbing", "advance_at_goals"),
    ("dev_complete_big_{k}", "zalpha+turns", "absorbing", "demos_complete"),
    ("dev_skips_big_{k}", "zalpha+turns", "absorbing", "path_skips"),
    ("dev_adv_most_{k}", "most turns", "absorbing", "advance_at_goals"),
    ("dev_turns_ok_{k}", "turns", "absorbing", "goals_in_order"),
    ("dev_turns_adv_{k}", "turns", "absorbing", "advance_at_goals"),
    ("dev_turns_abs_{k}", "turns", "absorbing", "planned"),
    ("dev_turns_cells_{k}", "turns", "absorbing", "median_region_cells"),
    ("dev_adv_oracle_{k}", "true goals", "absorbing", "advance_at_goals"),
    ("dev_pairs_adv_{k}", "turn actions", "absorbing", "advance_at_goals"),
    ("dev_pairs_abs_{k}", "turn actions", "absorbing", "planned"),
    ("dev_pairs_skips_{k}", "turn actions", "absorbing", "path_skips"),
    ("dev_pairs_ok_{k}", "turn actions", "absorbing", "goals_in_order"),
]


def region_rule_values(rule_rows, domains=RULE_DOMAINS) -> dict:
    """The development numbers the chapter quotes from the rule comparison
    (:data:`DEV_QUOTES`, per domain): goals in order, planned success, advances at goals,
    demonstrations complete, skips and region sizes of the rules it discusses; and
    ``n_rules_fitted``, the number of rules that got IRL fits."""
    from ..experiments import RULES_HEADER

    df = pd.DataFrame(rule_rows, columns=RULES_HEADER)
    values = {}
    for d in domains:
        for name, rule, ends, column in DEV_QUOTES:
            row = df[(df.domain == d) & (df.rule == rule) & (df.ends == ends)]
            if row.empty:
                raise ValueError(f"the rule comparison has no row for {d}, rule {rule!r}, ends {ends!r} "
                                 f"(needed for {name.format(k=key(d))})")
            values[name.format(k=key(d))] = float(row.iloc[0][column])
    values["n_rules_fitted"] = df.dropna(subset=["planned"]).rule.nunique()
    return values


def region_rules_frame(rule_rows) -> pd.DataFrame:
    """The rule comparison as shown: planned success as "mean [low, high]", and "not
    fitted" where a rule the choice cannot pick got no IRL fit (instead of NaN)."""
    from ..experiments import RULES_HEADER

    df = pd.DataFrame(rule_rows, columns=RULES_HEADER)
    return (df.assign(planned=[f"{a:.2f} [{b:.2f}, {c:.2f}]" if np.isfinite(a) else "not fitted" for a, b, c in
                               zip(df.planned, df.planned_ci_low, df.planned_ci_high)])
            .drop(columns=["planned_ci_low", "planned_ci_high", "n_seeds", "optimum"])
            .astype(object).where(lambda t: t.notna(), "not fitted")
            .rename(columns={"goals_in_order": "goals in order", "median_region_cells": "median cells",
                             "path_stalls": "stalls", "path_skips": "skips", "advance_at_goals": "advances at goals",
                             "demos_complete": "demos complete"})
            .set_index(["domain", "rule", "ends"]))


# --- the domain, the demonstrations and the learned sub-goals (Fig. 2) -----------------

def domain_example(n_demos: int, demo_epsilon: float, seed: int, episodes: int, domain: str = "2D-MP-1") -> dict:
    """Fig. 2 of the paper for the first replication: its demonstrations, TSC's learned
    regions (the chapter's default rule), and the Q-functions at the end of ``episodes``
    episodes of Q-learning, RL on (x, y) (``q_rl``, (n_cells, 4)) and HIRL on
    (x, y, progress) (``q_hirl``, (levels * n_cells, 4)). ``values``: the number of
    regions (``n_subgoals_seed0``) and the demonstrations' mean length with its interval."""
    env = make_domain(domain)
    model = env.tabular_model()
    demos = grid_demonstrations(env, n_demos, epsilon=demo_epsilon, rng=demonstration_rng(seed),
                                model=model)
    tsc, _ = M.learned_subgoals(demos, random_state=seed)
    regions = M.grid_subgoal_regions(model, demos, tsc)
    rl = M.rl_problem(model)
    hirl = M.hirl_problem(model, demos, regions)
    q_rl = q_learning(rl.mdp, rl.reward, seeds=[seed], episodes=episodes, observation=rl.observation,
                      eval_every=episodes).Q[0]
    q_h = q_learning(hirl.mdp, hirl.reward, seeds=[seed], episodes=episodes,
                     observation=hirl.observation, eval_every=episodes).Q[0]
    return {"env": env, "model": model, "demos": demos, "regions": regions, "q_rl": q_rl, "q_hirl": q_h,
            "values": {"n_subgoals_seed0": len(regions), "demo_len": format_ci(mean_ci(demos.lengths), 1)}}


def plot_domain_example(axes, example: dict) -> None:
    """Four panels: the map with the demonstrations and the learned regions (shaded,
    numbered at their mean cells), then max_a Q with the greedy arrows for RL and for
    HIRL at progress values 0 and 1."""
    env, model, demos = example["env"], example["model"], example["demos"]
    cells = M.region_cells(example["regions"])
    draw_grid_map(axes[0], env, paths=[f for f in demos.features],
                  subgoals=[model.cells[r].mean(axis=0) for r in cells],
                  title="demonstrations and learned sub-goals")
    for i, r in enumerate(cells):       # each region's cells, shaded in its colour
        rc = model.cells[r]
        axes[0].scatter(rc[:, 1], rc[:, 0], s=60, marker="s", alpha=0.25, color=f"C{i}", linewidths=0)
    q_rl, q_h, n = example["q_rl"], example["q_hirl"], model.n_cells
    draw_grid_values(axes[1], env.free, model.cells, q_rl.max(axis=1), arrows=q_rl.argmax(axis=1),
                     goals=env.goals, start=env.start)
    axes[1].set_title("RL on (x, y): max$_a$ Q")
    for j, ax in zip((0, 1), axes[2:]):
        q = q_h[j * n:(j + 1) * n]      # progress value j's block of the augmented states
        draw_grid_values(ax, env.free, model.cells, q.max(axis=1), arrows=q.argmax(axis=1),
                         goals=env.goals, start=env.start)
        ax.set_title(f"HIRL, progress {j}: max$_a$ Q")


# --- the held-out tables ---------------------------------------------------------------

def snapping_table(results: dict, n_seeds: int, n_demos: int, settings, first_seed: int, demo_epsilon: float,
                   n_jobs: int) -> tuple[list, dict, pd.DataFrame]:
    """The authors' snapping (one well-visited cell per sub-goal) beside the regions, on
    the same held-out seeds: HIRL rerun with ``subgoals="snapped"``, then
    :func:`hirl.experiments.snapping_rows` per domain. Returns the rows (all domains),
    the values ``snap_ok_<key>_<mode>`` and ``snap_max_<key>_<mode>``, and the frame shown."""
    from ..experiments import SNAPPING_HEADER

    rows = []
    for domain, res in results.items():
        snapped = run_experiment(GridTask(domain, demo_epsilon=demo_epsilon, subgoals="snapped"), ["HIRL"],
                                 range(first_seed, first_seed + n_seeds),
                                 ExperimentSettings(n_demos=n_demos, learner=settings, n_jobs=n_jobs, planned=True,
                                                    progress=False))
        rows += snapping_rows(res, snapped)
    df = pd.DataFrame(rows, columns=SNAPPING_HEADER)
    values = {}
    for r in rows:
        values[f"snap_ok_{key(r[0])}_{r[1]}"] = r[2]
        values[f"snap_max_{key(r[0])}_{r[1]}"] = r[7]
    frame = pd.DataFrame({"goals in order": df.goals_in_order.to_numpy(),
                          "median cells": df.median_region_cells.to_numpy(),
                          "HIRL planned": [f"{a:.2f} [{b:.2f}, {c:.2f}]" for a, b, c in
                                           zip(df.planned, df.planned_ci_low, df.planned_ci_high)],
                          "HIRL Max": [f"{a:.2f} [{b:.2f}, {c:.2f}]" for a, b, c in
                                       zip(df["max"], df.max_ci_low, df.max_ci_high)]},
                         index=pd.MultiIndex.from_arrays([df.domain, df["sub-goals"]]))
    return rows, values, frame


# --- verdicts ----------------------------------------------------------------------

def c10_evidence(res: ExperimentResult) -> dict:
    """C10 on 2D-MP-1 by :func:`hirl.claims.sequential_task_learned` (rules fixed before the
    runs), its measurement followed by the pipeline's links (:func:`pipeline_links`)."""
    ev = sequential_task_learned(res.max_reward("RL"), res.max_reward("HIRL"), res.max_reward("Oracle"),
                                 res.auc("HIRL"), res.auc("K-RL"), optimum=res.optimum)
    return {**ev, "measured": ev["measured"] + pipeline_links(res)}


def c14_evidence(res: ExperimentResult, n_goals: int) -> dict:
    """C14 in one domain (:func:`hirl.claims.highest_auc`): HIRL's AUC exceeds that of RL,
    IRL and TSC+Endpoints; precondition: one of the four learns the task."""
    others = ["RL", "IRL", "TSC+Endpoints"]
    return highest_auc({m: res.auc(m) for m in ["HIRL"] + others},
                       {f"one of the four methods learns the task (Max interval above {n_goals - 0.5})":
                        any(learns_task(res, m, n_goals) for m in others + ["HIRL"])}, digits=1)


def verdict_evidence(results: dict) -> list[tuple[str, str, dict]]:
    """The chapter's verdicts, as (claim id, scope, evidence for
    :func:`hirl.claims.record_claim`): C10 on 2D-MP-1 (:func:`c10_evidence`), then C14 on
    every domain of ``results`` (domain -> its :class:`~hirl.experiments.ExperimentResult`),
    then C15 on every domain, each judged against that domain's number of goals."""
    n_goals = {d: len(make_domain(d).goals) for d in results}
    return ([("C10", "2D-MP-1", c10_evidence(results["2D-MP-1"]))]
            + [("C14", d, c14_evidence(res, n_goals[d])) for d, res in results.items()]
            + [("C15", d, c15_evidence(res, n_goals[d])) for d, res in results.items()])


def verdict_values(claims, results: dict) -> dict:
    """The verdicts and numbers the prose quotes: ``c10_verdict`` and ``c10_measured`` of the
    C10 entry, ``c14_verdict_<key>`` and ``c15_verdict_<key>`` of every recorded C14 and
    C15 entry (``claims``: the entries :func:`hirl.claims.record_claim` returned), and per
    domain of ``results`` HIRL's Max over the Oracle's (``c15_ratio_<key>``, :func:`max_ratio`)
    with both Max intervals (``oracle_max_<key>``, ``hirl_max_<key>``): C15 compares HIRL with
    the same IRL over the true goals, so that the segmentation is told apart from the reward."""
    values = {}
    for c in claims:
        if c["id"] == "C10":
            values.update(c10_verdict=c["verdict"], c10_measured=c["measured"])
        else:
            values[f"{c['id'].lower()}_verdict_{key(c['scope'])}"] = c["verdict"]
    for d, res in results.items():
        values[f"c15_ratio_{key(d)}"] = max_ratio(res)
        values[f"oracle_max_{key(d)}"] = format_ci(mean_ci(res.max_reward("Oracle")))
        values[f"hirl_max_{key(d)}"] = format_ci(mean_ci(res.max_reward("HIRL")))
    return values
