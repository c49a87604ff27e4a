"""The tables, figures and verdicts of the parking chapter (``book/parking.md``).

Parallel parking (section VI.B of the paper, Figs. 3 and 6, Table 1's RC rows, claims C1-C4,
C7 and C14). The domain's experiment is :func:`hirl.experiment.run_experiment` on a :class:`hirl.experiment.ParkingTask` (per
replication seed: its own demonstrations, TSC, MaxEnt IRL and HIRL fits, the declared
Q-learner in the real simulator, the planned success of every reward, the SVMs and the
perturbed evaluations); the functions here read the chapter's tables, figures and verdicts
off its pooled result and off the development measurements in ``benchmarks/``. Each returns data: the rows the chapter
writes to ``_build/results`` and the named numbers the prose quotes (``values``: glue name ->
number or text). Each ``plot_*`` function draws one figure onto axes it is given.

Not to be confused with :mod:`hirl.parking`, the domain's experiment module.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..claims import (fewer_steps_to_60, fewer_steps_to_80, highest_auc, record_claim, robust_to_pose_noise,
                      success_after_1250_episodes, success_after_2000_episodes)
from ..figures import plot_mean_ci
from ..stats import format_ci, mean_ci

__all__ = ["BENCHMARKS", "COLORS", "COMPETENCE_HEADER", "COMPETENCE_SEEDS_HEADER", "METRICS_HEADER",
           "ROBUSTNESS_HEADER", "figure", "setting_values", "replication_values", "subgoal_values",
           "learner_dev_table", "reward_dev_table", "plot_demonstrations", "competence", "plot_competence",
           "plot_curves", "table1", "failed_because", "record_verdicts", "planned_table", "plot_robustness",
           "robustness_verdict", "pipeline_record", "learner_ablation", "plot_ablation"]

#: the development measurements the chapter reads (written by the scripts beside them)
BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"

COLORS = {"RL": "tab:gray", "IRL": "tab:blue", "TSC+Endpoints": "tab:green", "HIRL": "tab:red", "Success": "black"}

COMPETENCE_HEADER = ["observation", "final_mean", "ci_low", "ci_high", "planned_optimum"]
COMPETENCE_SEEDS_HEADER = ["seed", "learning episodes that parked", "steps at the first parking", "best check (FO)",
                           "final check (FO)"]  # final: the reported (kept) policy's
METRICS_HEADER = ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low", "auc_ci_high",
                  "n_seeds"]
ROBUSTNESS_HEADER = ["perturbation", "method", "sigma", "mean", "ci_low", "ci_high"]


def figure(plot, *args, shape=(1, 1), figsize=(6.4, 4.8), sharey: bool = False, **kwargs):
    """A new figure of ``shape`` (rows, columns) axes, drawn by ``plot(axes, *args, **kwargs)``
    (``axes``: one Axes for (1, 1), else matplotlib's array of them), returned closed.

    Closed because the chapter glues it: a figure still open at the end of a cell would be
    shown a second time there, outside its caption."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(*shape, figsize=figsize, sharey=sharey)
    try:
        plot(axes, *args, **kwargs)
    finally:
        plt.close(fig)
    return fig


def setting_values(disc, *, n_seeds: int, first_seed: int, n_demos: int, n_jobs: int, fit_tol: float,
                   discount: float, epsilon: float, learning_rate: float, n_tilings: int, steps: int,
                   eval_every_steps: int, eval_episodes: int, ablation_episodes: int, trace_decay: float,
                   q_init: float, ends: str, keep_best) -> dict:
    """The chapter's settings as its prose quotes them (glue name -> value): the cells of the
    grid ``disc`` with the speed (``n_cells``) and without it (``n_cells_po``: the distinct
    (x, y, theta) cells, the partially observed learner's), the replication seeds' range
    (``first_seed``, ``last_seed``), and the learner's parameters, step counts with thousands
    separators and the ends in quotes as the prose prints them."""
    _, po_map = disc.project([0, 1, 2])   # the (x, y, theta) cell of every cell
    return {"n_cells": disc.n_cells, "n_cells_po": int(po_map.max()) + 1, "n_seeds": n_seeds, "n_jobs_g": n_jobs,
            "fit_tol_g": f"{fit_tol:g}", "n_demos_g": n_demos, "first_seed": first_seed,
            "last_seed": first_seed + n_seeds - 1, "disc_g": discount, "eps_g": epsilon, "lr_g": learning_rate,
            "n_tilings": n_tilings, "steps_g": f"{steps:,}", "eval_every_g": f"{eval_every_steps:,}",
            "eval_episodes_g": eval_episodes, "abl_eps": ablation_episodes, "lambda_g": trace_decay,
            "q_init_g": q_init, "ends_g": f'"{ends}"', "keep_best_g": keep_best}


def replication_values(reps, t_model: float, t_all: float) -> dict:
    """What the prose quotes of the replications (``reps``, :class:`hirl.parking.ParkingReplications`):
    ``values`` the crash's pay of the first replication's distance reward (``crash_pay``: its
    largest step penalty, paid for ever), the mean IRL and HIRL fit times per replication
    (``fit_irl``, ``fit_hirl`` [s]) and all replications' wall time ``t_all`` (``t_reps`` [s]);
    ``text`` one line with these and the model's estimation time ``t_model`` [s]. The times are
    wall-clock, so not reproducible bit for bit."""
    irl, hirl = reps.fit_seconds["IRL"].mean(), reps.fit_seconds["HIRL"].mean()
    values = {"crash_pay": reps.replications[0].rewards["RL"][3], "fit_irl": f"{irl:.0f}", "fit_hirl": f"{hirl:.0f}",
              "t_reps": f"{t_all:.0f}"}
    text = (f"model {t_model:.1f} s; per replication: IRL fit {irl:.1f} s, HIRL fit {hirl:.1f} s (means); "
            f"all replications {t_all:.1f} s")
    return {"values": values, "text": text}


def subgoal_values(replications) -> dict:
    """The TSC sub-goals (Fig. 3) as the prose quotes them: how many the first replication found
    (``k_subgoals``), how many replications found each number (``k_subgoals_all``, fewest
    first, "2 in 7 replications, 3 in 1 replication") and how many of the first replication's
    demonstrations parked (``demo_success``)."""
    ks = pd.Series([len(r.tsc.subgoals_) for r in replications]).value_counts().sort_index()
    first = replications[0]
    return {"k_subgoals": len(first.tsc.subgoals_),
            "k_subgoals_all": ", ".join(f"{k} in {n} replication{'s' if n > 1 else ''}" for k, n in ks.items()),
            "demo_success": int(sum(d.success for d in first.demos))}


def learner_dev_table(trace_decay: float, q_init: float, rate_decay, keep_best=None, path: Path | None = None) -> dict:
    """The learner's development measurement (``benchmarks/parking_learner_dev.csv``, seeds 0-19):
    ``dev`` the file as read, ``table`` the chapter's display of it, and ``values`` the declared
    setting's means (``dev_chosen``, ``dev_chosen_20``), the decayed rates' (``dev_decayed``),
    the final-policy learner's (``dev_final_20``: the declared learner without ``keep_best``) and
    the kept-best candidates' (``dev_kept``), each over the 20 development seeds.

    Raises ``ValueError`` if the declared setting (``trace_decay``, ``q_init``, ``rate_decay``,
    ``keep_best``) was not measured, or is not the FO setting with the highest mean over the
    20 development seeds (both blocks; a tie goes to the earlier row, the setting declared
    before): a learner is declared only after its development run, and only by that rule.
    """
    dev = pd.read_csv(path or BENCHMARKS / "parking_learner_dev.csv")
    dev_tab = dev[["setting", "keep_best", "observation", "seeds", "mean"]].copy()
    dev_tab["keep_best"] = dev_tab["keep_best"].map(lambda k: "final policy" if pd.isna(k) else f"K = {k:.0f}")
    dev_tab = dev_tab.rename(columns={"keep_best": "policy reported"})
    dev_tab["seeds that park > 0.5"] = (dev.filter(like="seed_") > 0.5).sum(axis=1).astype(str) + " / 10"
    dev_tab["mean"] = dev_tab["mean"].map(lambda v: f"{v:.3f}")
    fo = dev[dev.observation == "FO"]

    def same(col, v):
        return fo[col].isna() if v is None else fo[col] == v

    base = fo[(fo.trace_decay == trace_decay) & (fo.q_init == q_init) & same("rate_decay", rate_decay)]
    chosen = base[same("keep_best", keep_best).loc[base.index]]
    if chosen.empty:
        raise ValueError("these learner settings are not a row of benchmarks/parking_learner_dev.csv: "
                         "measure them on the development seeds first")
    both = fo.groupby("setting", sort=False).filter(lambda g: set(g.seeds) == {"0-9", "10-19"})
    means20 = both.groupby("setting", sort=False)["mean"].mean()
    best = means20.index[int(np.argmax(means20.to_numpy()))]  # the first of equal maxima
    if chosen.setting.iloc[0] != best:
        raise ValueError(f"the declared learner ({chosen.setting.iloc[0]!r}) is not the development measurement's "
                         f"best FO setting over seeds 0-19 ({best!r}, {means20[best]:.4f}): declare that one")
    decayed = fo[fo.rate_decay.notna()].groupby("rate_decay")["mean"].mean()
    final = base[base.keep_best.isna()]
    kept = base[base.keep_best.notna()].groupby("keep_best")["mean"].mean()
    values = {"dev_chosen": " and ".join(f"{m:.2f} (seeds {sd})" for m, sd in zip(chosen["mean"], chosen["seeds"])),
              "dev_chosen_20": f"{chosen['mean'].mean():.3f}",
              "dev_decayed": ", ".join(f"{m:.3f} with N0 = {n0:.0f}" for n0, m in decayed.items()),
              "dev_final_20": f"{final['mean'].mean():.3f}" if not final.empty else "not measured",
              "dev_kept": ", ".join(f"{m:.3f} with K = {k:.0f}" for k, m in kept.items()) or "not measured"}
    return {"dev": dev, "table": dev_tab.rename(columns={"mean": "mean final success (1M steps)"}), "values": values}


def reward_dev_table(ends: str, path: Path | None = None) -> dict:
    """The learned rewards' ends, chosen on development demonstration seeds
    (``benchmarks/parking_reward_dev.csv``): ``dev`` the file, ``table`` each candidate's mean
    planned success per method with its crash and time-out rates, ``values`` the candidates'
    means (``ends_dev_means``). Raises ``ValueError`` if ``ends`` is not the chosen candidate."""
    ends_dev = pd.read_csv(path or BENCHMARKS / "parking_reward_dev.csv")
    chosen_ends = ends_dev.loc[ends_dev.chosen, "candidate"].unique()
    if list(chosen_ends) != [ends]:
        raise ValueError(f"ends={ends!r} is not the candidate the development measurement chose ({chosen_ends}); "
                         "rerun benchmarks/parking_reward_dev.py or use its choice")
    means = ends_dev.groupby("candidate", sort=False)["mean_planned_success"].mean()
    ends_tab = ends_dev.pivot(index="candidate", columns="method", values="mean_planned_success").loc[means.index]
    ends_tab["crash rate (mean)"] = ends_dev.groupby("candidate", sort=False)["mean_crash"].mean()
    ends_tab["time-out rate (mean)"] = ends_dev.groupby("candidate", sort=False)["mean_timeout"].mean()
    return {"dev": ends_dev, "table": ends_tab.round(2),
            "values": {"ends_dev_means": ", ".join(f"{c} {m:.2f}" for c, m in means.items())}}


def plot_demonstrations(ax, sim, disc, demos, tsc, regions, n_demos: int) -> None:
    """Fig. 3: the demonstrations' paths, the first start pose, each learned sub-goal's mean
    pose (orange car) and the cells of its region (orange dots)."""
    from ..domains.parking.env import draw_car, draw_scene

    draw_scene(ax)
    for i, d in enumerate(demos):
        xy = sim.coordinates(d.states)
        ax.plot(xy[:, 0], xy[:, 1], lw=1, label="demonstrations" if i == 0 else None, color="tab:blue", alpha=0.7)
    draw_car(ax, demos[0].states[0], color="none", alpha=1.0)
    for i, g in enumerate(tsc.subgoals_):
        m = g.mean
        draw_car(ax, sim.from_coordinates([[m[0], m[1], m[2], 0.0]])[0], color="tab:orange", alpha=0.6)
        ax.text(m[0], m[1] + 0.12, f"sub-goal {i + 1}", ha="center", fontsize=8, color="tab:orange")
        cells = np.flatnonzero(regions[i])
        c = disc.centers(cells)
        ax.scatter(c[:, 0], c[:, 1], s=6, color="tab:orange", alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{n_demos} demonstrations and the learned sub-goals")


def competence(runs: dict, planned: dict, seeds, final_runs: dict | None = None) -> dict:
    """The competence check: the declared learner on the true (success) reward, FO and PO.

    Returns ``final`` (observation -> mean interval of the final check), ``competent`` (FO final
    mean >= 0.8, the precondition of every verdict), ``rows`` (``parking_competence.csv``,
    :data:`COMPETENCE_HEADER`), ``seed_rows`` (``seed_header``, :data:`COMPETENCE_SEEDS_HEADER`:
    per seed, when it first parked while learning, its best greedy check and its final
    (reported) check), ``frame`` (those rows as the chapter shows them) and the glue ``values``.

    ``final_runs``: the same learners reporting every check's greedy policy (the declared
    learner without ``keep_best``: the same learning, bit for bit). If given, a seed's "best
    check" is the best of those greedy policies (what a kept policy can at most reach), each
    row also has the final greedy policy's last check (``final check, final policy (FO)``),
    and ``values`` has those means (``comp_final_policy``, ``comp_po_final_policy``), how many
    seeds reach 0.8 with the final policy (``comp_n_final_policy_high``), and how many the
    kept policy ends above / below the final one (``comp_n_lifted``, ``comp_n_lowered``).
    Raises ``ValueError`` if a run of ``final_runs`` did not take the same learning episodes as
    its run in ``runs``: only then does it isolate what keeping the best policy does.
    """
    for k in final_runs or {}:
        # the success learner needs no demonstration, and keep_best changes no update: the
        # same learner seeds must learn the same episodes, step for step
        if not np.array_equal(final_runs[k].steps, runs[k].steps):
            raise ValueError(f"the final-policy run {k} learned other episodes than the reported run: "
                             "it must be the same learning (same learner seeds and settings, keep_best aside)")
    comp, comp_po = runs["FO", "Success"], runs["PO", "Success"]
    comp_final = mean_ci(comp.curve[:, -1])
    comp_po_final = mean_ci(comp_po.curve[:, -1])
    competent = float(comp_final.mean) >= 0.8
    v = {"comp_final": format_ci(comp_final), "comp_po_final": format_ci(comp_po_final),
         "comp_episodes": int(comp.check_episodes[:, -1].mean()), "comp_verdict": "met" if competent else "not met",
         "comp_seeds": ", ".join(f"{x:.2f}" for x in comp.curve[:, -1]),
         "comp_n_high": int((comp.curve[:, -1] > 0.5).sum()),
         "comp_n_zero": int((comp.curve.max(axis=1) < 0.05).sum())}
    rows = [[o, float(c.mean), float(c.low), float(c.high), planned["Success"]]
            for o, c in (("FO", comp_final), ("PO", comp_po_final))]
    # what the final check rests on: when each seed first parked while learning, and its best
    # greedy check (every check's greedy policy) against its reported final check
    greedy = comp.curve if final_runs is None else final_runs["FO", "Success"].curve
    wins, first_win = comp.training_successes()
    seed_rows = [[int(s), int(w), (int(t) if np.isfinite(t) else "never"), float(b), float(f)]
                 for s, w, t, b, f in zip(seeds, wins, first_win, greedy.max(axis=1), comp.curve[:, -1])]
    header = list(COMPETENCE_SEEDS_HEADER)
    if final_runs is not None:
        last = greedy[:, -1]
        for row, x in zip(seed_rows, last):
            row.append(float(x))
        header.append("final check, final policy (FO)")
        v["comp_final_policy"] = format_ci(mean_ci(last))
        v["comp_po_final_policy"] = format_ci(mean_ci(final_runs["PO", "Success"].curve[:, -1]))
        v["comp_n_final_policy_high"] = int((last >= 0.8).sum())
        v["comp_n_lifted"] = int((comp.curve[:, -1] > last).sum())
        v["comp_n_lowered"] = int((comp.curve[:, -1] < last).sum())
    v["comp_n_best_high"] = int((greedy.max(axis=1) >= 0.8).sum())
    v["comp_n_final_high"] = int((comp.curve[:, -1] >= 0.8).sum())
    never_high = greedy.max(axis=1) < 0.8
    v["comp_never_high"] = ", ".join(f"seed {int(s)} (best check {b:.2f}, {int(w)} parked learning episodes)"
                                     for s, b, w in zip(seeds[never_high], greedy.max(axis=1)[never_high],
                                                        wins[never_high])) or "none"
    late = np.isfinite(first_win) & (first_win > 0.5 * comp.total_steps())
    v["comp_n_never_parked"] = int(np.sum(~np.isfinite(first_win)))
    v["comp_n_late"] = int(late.sum())
    early = np.isfinite(first_win) & ~late
    v["comp_early_final"] = (f"{comp.curve[early, -1].mean():.2f} ({int(early.sum())} seeds)" if early.any()
                             else "n/a (no seed)")
    v["comp_late_final"] = (f"{comp.curve[~early, -1].mean():.2f} ({int((~early).sum())} seeds)" if (~early).any()
                            else "n/a (no seed)")
    v["comp_median_first"] = (f"{np.median(first_win[np.isfinite(first_win)]):,.0f}" if np.isfinite(first_win).any()
                              else "never")
    return {"final": {"FO": comp_final, "PO": comp_po_final}, "competent": competent, "rows": rows,
            "seed_rows": seed_rows, "seed_header": header, "frame": pd.DataFrame(seed_rows, columns=header),
            "values": v}


def plot_competence(ax, runs: dict, planned: dict) -> None:
    """The success-reward learner's FO and PO curves against simulator steps (each check's mean
    cumulative steps over seeds), and the planned optimum on the model (dashed)."""
    comp, comp_po = runs["FO", "Success"], runs["PO", "Success"]
    plot_mean_ci(ax, comp.check_steps.mean(axis=0), comp.curve, label="tiles, success reward (FO)", color="black")
    plot_mean_ci(ax, comp_po.check_steps.mean(axis=0), comp_po.curve, label="tiles, success reward (PO)",
                 color="tab:purple")
    ax.axhline(planned["Success"], color="tab:green", ls="--", lw=1, label="planned optimum on the model")
    ax.set_xlabel("simulator steps per seed")
    ax.set_ylabel("success rate (real simulator)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=8)


def plot_curves(axes, runs: dict, svm: dict, methods) -> None:
    """The learning curves (2 x 2 axes: rows steps and episodes, columns FO and PO): each reward's
    success in the real simulator, and the SVMs' success as horizontal lines."""
    for j, o in enumerate(("FO", "PO")):
        for i, xkind in enumerate(("steps", "episodes")):
            ax = axes[i, j]
            for m in ["Success"] + list(methods):
                r = runs[o, m]
                x = r.check_steps.mean(axis=0) if xkind == "steps" else r.check_episodes.mean(axis=0)
                plot_mean_ci(ax, x, r.curve, label=m + (" (true reward)" if m == "Success" else ""),
                             color=COLORS[m], ls=":" if m == "Success" else "-")
            for kern, ls in (("linear", ":"), ("rbf", "--")):
                ci = mean_ci(svm[o, kern])
                ax.axhline(float(ci.mean), color="tab:brown", ls=ls, lw=1, label=f"SVM ({kern})")
            ax.set_xlabel("simulator steps per seed" if xkind == "steps" else "RL episodes (mean over seeds)")
            if i == 0:
                ax.set_title({"FO": "full observation (x, y, theta, v)", "PO": "partial observation (x, y, theta)"}[o])
    axes[0, 0].set_ylabel("success rate (real simulator)")
    axes[1, 0].set_ylabel("success rate (real simulator)")
    axes[0, 0].legend(fontsize=7)


def table1(runs: dict, svm: dict, methods, seeds) -> dict:
    """Table 1's RC rows: per observation and reward, Max, AUC (the sum of the checks) and final
    success over seeds, mean [95% CI].

    Returns ``rows`` (``parking_table1.csv``), ``final`` ((observation, method) -> final
    interval), ``metrics`` (observation -> :data:`METRICS_HEADER` rows, the summary's
    ``<prefix>_metrics.csv``), ``seeds_json`` (observation -> the per-seed curves and their
    checks' steps), ``best`` ((observation, method) -> best mean check) and the glue ``values``.
    """
    rows, final, values = [], {}, {}
    for o in ("FO", "PO"):
        for m in ["Success"] + list(methods):
            c = runs[o, m].curve
            mx, auc, fin = mean_ci(c.max(axis=1)), mean_ci(c.sum(axis=1)), mean_ci(c[:, -1])
            final[o, m] = fin
            rows.append([f"RC({o})", m, format_ci(mx), format_ci(auc, 2), format_ci(fin)])
            values[f"max_{o}_{m}"] = format_ci(mx)
            values[f"auc_{o}_{m}"] = format_ci(auc, 2)
    metrics, seeds_json = {}, {}
    for o in ("FO", "PO"):
        met = [(m, mean_ci(runs[o, m].curve.max(axis=1)), mean_ci(runs[o, m].curve.sum(axis=1))) for m in methods]
        metrics[o] = [[m, mx.mean, mx.low, mx.high, auc.mean, auc.low, auc.high, mx.n] for m, mx, auc in met]
        # each run is checked when its cumulative steps pass a common grid (its episode counts
        # there differ), so the axis is each run's steps
        seeds_json[o] = {"domain": f"RC({o})", "seeds": seeds, "optimum": 1.0,
                         "check_steps": {m: runs[o, m].check_steps for m in methods},
                         "curves": {m: np.asarray(runs[o, m].curve, dtype=float) for m in methods}}
    values["n_checks"] = runs["FO", "Success"].curve.shape[1]
    values["svm_rbf_fo"] = format_ci(mean_ci(svm["FO", "rbf"]))
    values["svm_rbf_po"] = format_ci(mean_ci(svm["PO", "rbf"]))
    best = {(o, m): float(runs[o, m].curve.mean(axis=0).max()) for o in ("FO", "PO") for m in methods}
    return {"rows": rows, "final": final, "metrics": metrics, "seeds_json": seeds_json, "best": best,
            "values": values}


def failed_because(c: dict, upstream: str = "") -> str:
    """A recorded claim's measurement, followed by its failed preconditions (and ``upstream``) if any."""
    return c["measured"] + ("" if not c.get("inconclusive_because") else
                            "; failed precondition: " + ", ".join(c["inconclusive_because"]) + upstream)


def record_verdicts(runs: dict, svm: dict, *, competent: bool, best: dict, planned: dict) -> dict:
    """C1-C4 and C14 (FO and PO) by the rules of :mod:`hirl.claims`, recorded in ``claims.json``;
    returns ``claims`` (glue prefix -> recorded entry), ``upstream`` (the rewards' planned
    success, quoted where a verdict fails a precondition) and the glue ``values``."""
    fo, po = "FO", "PO"
    where = {"chapter": "parking", "figure": "fig-parking-curves"}
    h_fo, i_fo = runs[fo, "HIRL"], runs[fo, "IRL"]
    c1 = record_claim("C1", "RC(FO)", **fewer_steps_to_80(h_fo.curve, h_fo.check_steps, i_fo.curve,
                                                          i_fo.check_steps, competent=competent), **where)
    c2 = record_claim("C2", "RC(FO)", **fewer_steps_to_60(h_fo.curve, h_fo.check_steps, i_fo.curve,
                                                          i_fo.check_steps, competent=competent), **where)
    c3 = record_claim("C3", "RC(FO)", **success_after_1250_episodes(
        h_fo.curve, h_fo.check_episodes, i_fo.curve, i_fo.check_episodes, {k: svm[fo, k] for k in ("linear", "rbf")},
        competent=competent), **where)
    c4 = record_claim("C4", "RC(PO)", **success_after_2000_episodes(
        runs[po, "HIRL"].curve, runs[po, "HIRL"].check_episodes, runs[po, "RL"].curve, runs[po, "RL"].check_episodes,
        runs[po, "IRL"].curve, {k: svm[po, k] for k in ("linear", "rbf")}, competent=competent), **where)
    c14 = {}
    for o in ("FO", "PO"):
        c14[o] = record_claim("C14", f"RC({o})", **highest_auc(
            {m: runs[o, m].curve.sum(axis=1) for m in ("HIRL", "RL", "IRL", "TSC+Endpoints")},
            preconditions={"the declared learner is competent (success-only FO final mean >= 0.8)": competent,
                           f"HIRL learns in {o} (best mean check >= 0.1)": best[o, "HIRL"] >= 0.1}), **where)
    # where a link fails, say which link upstream of the learner it rests on: the rewards' planned success
    upstream = (f" (upstream of the learner: the HIRL reward's optimum on the model parks {planned['HIRL']:.2f}, "
                f"IRL's {planned['IRL']:.2f}, the true reward's {planned['Success']:.2f})")
    claims = {"c1": c1, "c2": c2, "c3": c3, "c4": c4, "c14fo": c14["FO"], "c14po": c14["PO"]}
    values = {}
    for name, c in claims.items():
        values[f"{name}_verdict"] = c["verdict"]
        values[f"{name}_measured"] = failed_because(c, upstream)
    return {"claims": claims, "upstream": upstream, "values": values}


def planned_table(planned: dict, seeds, methods) -> dict:
    """The planned success of every reward over replications: ``planned`` method -> (n,) success
    of its optimal policy on the model (one per replication of ``seeds``). Returns ``rows``
    (``parking_planned_success.csv``: reward, mean, 95% interval, then one column per
    replication), ``header``, ``means`` (method -> mean, what the verdicts quote), ``frame`` (the
    chapter's display: mean [CI] and each replication's success to two decimals) and the glue
    ``values`` (``plan_<method>``: mean [CI]; ``plan_<method>_n_park``: replications whose
    optimum parks at least half the episodes)."""
    header = ["reward", "mean", "ci_low", "ci_high"] + [f"replication {int(s)}" for s in seeds]
    rows, means, values = [], {}, {}
    for m in methods:
        v = np.asarray(planned[m], dtype=float)
        ci = mean_ci(v)
        means[m] = float(ci.mean)
        rows.append([m, float(ci.mean), float(ci.low), float(ci.high)] + v.tolist())
        values[f"plan_{m}"] = format_ci(ci)
        values[f"plan_{m}_n_park"] = int((v >= 0.5).sum())
    frame = pd.DataFrame([[r[0], values[f"plan_{r[0]}"]] + [f"{x:.2f}" for x in r[4:]] for r in rows],
                         columns=["reward", "mean [95% CI]"] + [f"rep. {int(s)}" for s in seeds])
    return {"rows": rows, "header": header, "means": means, "frame": frame, "values": values}


def plot_robustness(axes, rob: dict, sigmas) -> None:
    """Fig. 6 on two axes: success against the start-pose and the obstacle-pose perturbation."""
    for ax, kind in zip(axes, ("init", "obstacle")):
        for m, col in (("HIRL", "tab:red"), ("IRL", "tab:blue"), ("RL", "tab:gray"), ("SVM (RBF)", "black")):
            plot_mean_ci(ax, sigmas, rob[kind, m], label=m, color=col, marker="o")
        ax.set_xlabel(f"sigma of the {'start' if kind == 'init' else 'obstacle'} pose perturbation [m]")
    axes[0].set_ylabel("success rate")
    axes[0].legend(fontsize=8)


def robustness_verdict(rob: dict, sigmas, sig_mid: float, runs: dict, upstream: str) -> dict:
    """C7: HIRL loses at most 0.1 of success with start-pose and with obstacle-pose sigma
    ``sig_mid`` (precondition: HIRL's best success >= 0.1), recorded in ``claims.json``; returns
    the entry (``claim``), ``rows`` (``parking_robustness.csv``, :data:`ROBUSTNESS_HEADER`) and
    the glue ``values`` (with ``sig_mid`` itself, the sigma the prose names)."""
    j = list(sigmas).index(sig_mid)
    ev = robust_to_pose_noise(rob["init", "HIRL"][:, 0], rob["init", "HIRL"][:, j], rob["obstacle", "HIRL"][:, j],
                              sigma=sig_mid, hirl_best=runs["FO", "HIRL"].curve.max(axis=1).mean())
    c7 = record_claim("C7", "parking", **ev, chapter="parking", figure="fig-parking-robust")
    rows = [[kind, m, s, float(ci.mean[i]), float(ci.low[i]), float(ci.high[i])]
            for (kind, m), v in rob.items() for ci in [mean_ci(v)] for i, s in enumerate(sigmas)]
    return {"claim": c7, "rows": rows,
            "values": {"sig_mid": sig_mid, "c7_verdict": c7["verdict"], "c7_measured": failed_because(c7, upstream)}}


def pipeline_record(o: str, comp: dict, tab1: dict, planned: dict, methods, *, trace_decay: float, n_tilings: int,
                    steps: int, keep_best) -> dict:
    """The keyword arguments of :func:`hirl.summary.record_pipeline` for observation ``o`` ("FO"
    or "PO"): no sub-goal ground truth in this domain, the planned success of every reward
    (``planned``: method -> mean, the FO model's: the PO learners act on the same rewards), the
    competence check (``comp``, :func:`competence`: its final interval and the declared learner
    described) and each method's final success (``tab1``, :func:`table1`)."""
    c = comp["final"][o]
    learner = (f"linear Q({trace_decay}), {n_tilings} tilings, success reward, {steps:,} steps"
               + ("" if keep_best is None else f", best of {keep_best} selection episodes kept"))
    return {"subgoals": None, "planned_success": {m: planned[m] for m in ["Success"] + list(methods)},
            "competence": {"learner": learner, "mean": float(c.mean), "ci": [float(c.low), float(c.high)]},
            "final_success": {m: {"mean": float(tab1["final"][o, m].mean),
                                  "ci": [float(tab1["final"][o, m].low), float(tab1["final"][o, m].high)]}
                              for m in methods}}


def learner_ablation(seeds, *, episodes: int, eval_every: int, grid: dict, discount: float, epsilon: float,
                     learning_rate: float, eval_episodes: int, eval_seed: int, n_tilings: int,
                     trace_decay: float, keep_best: int | None = None) -> dict:
    """The learner ablation on the success reward (FO): tabular Q-learning on the cells, linear
    Q-learning on RBF features and the declared tile coding, ``episodes`` each. The declared
    learner's options (``trace_decay``, ``keep_best``) go to the tile learner only: the table and
    the RBF learner are the earlier, one-step learners, reporting their final policies.

    Returns ``curves`` (learner -> (n_seeds, n_checks) success), ``checks`` (the episodes of the
    checks), ``rate`` (learner -> simulator steps per second, evaluations included: measured, so
    not reproducible bit for bit), ``rows`` (``parking_learner_ablation.csv``), ``frame`` (the
    rows as the chapter shows them) and ``values`` (each learner's final success; ``rbf_slow``,
    how many times slower RBF features are)."""
    import time

    from ..experiment import ExperimentSettings, ParkingConditions, run_experiment

    abl, abl_rate = {}, {}
    for lrn in ("tabular", "rbf", "tiles"):
        t1 = time.time()
        # one job in this process (n_jobs=1), so the rate is this learner's alone
        (c_,) = run_experiment(ParkingConditions([dict(episodes=episodes, eval_every=eval_every,
                                                       observations=("FO",), svm_kernels=(), grid=grid,
                                                       discount=discount, epsilon=epsilon,
                                                       learning_rate=learning_rate, eval_episodes=eval_episodes,
                                                       eval_seed=eval_seed, learner=lrn, n_tilings=n_tilings,
                                                       trace_decay=trace_decay if lrn == "tiles" else 0.0,
                                                       keep_best=keep_best if lrn == "tiles" else None)]),
                               ["Success"], seeds, ExperimentSettings(n_jobs=1, progress=False))
        abl[lrn] = c_.runs["FO", "Success"].curve
        abl_rate[lrn] = c_.runs["FO", "Success"].steps.sum() / (time.time() - t1)
    rows = [[lrn, format_ci(mean_ci(v[:, -1])), format_ci(mean_ci(v.max(axis=1)))] for lrn, v in abl.items()]
    values = {"rbf_slow": f"{abl_rate['tiles'] / abl_rate['rbf']:.0f}"}
    for lrn, v in abl.items():
        values[f"abl_{lrn}"] = format_ci(mean_ci(v[:, -1]))
    frame = pd.DataFrame(rows, columns=["learner", f"success at {episodes} episodes", "Max"])
    return {"curves": abl, "checks": np.arange(eval_every, episodes + 1, eval_every), "rate": abl_rate,
            "rows": rows, "frame": frame, "values": values}


def plot_ablation(ax, abl: dict) -> None:
    """The ablation's success curves of the three learners against RL episodes."""
    for lrn, col in (("tabular", "tab:gray"), ("rbf", "tab:blue"), ("tiles", "black")):
        plot_mean_ci(ax, abl["checks"], abl["curves"][lrn], label=lrn, color=col)
    ax.set_xlabel("RL episodes")
    ax.set_ylabel("success rate (success reward)")
    ax.legend(fontsize=8)
