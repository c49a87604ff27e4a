"""The figures, table and verdicts of the parking sweeps chapter (``book/parking_sweeps.md``).

Section VI.B of the paper varies three things around the parallel-parking task at a fixed
RL budget: the number of demonstrations (Fig. 4 [A], claims C5 and C16), the process noise
(Fig. 4 [B], C5) and the gap between the parked cars (Fig. 5, C6). Every condition is run
by :func:`hirl.experiment.run_experiment` (:class:`hirl.experiment.ParkingConditions`); the functions here name the conditions, read
success off the results (a condition's Q-learners at a check, or its SVMs), build the
chapter's table (:data:`SWEEP_HEADER`, ``parking_sweeps.csv``), draw its figures and record
its verdicts through the tested rules of :mod:`hirl.claims`. They return data; each
``plot_*`` function draws one figure onto axes it is given.

A sweep result ``out`` maps a condition's key to its :class:`hirl.parking.ParkingCondition`:
``("default",)`` for the condition every sweep shares, ``(kind, value)`` for the others
(``kind`` one of ``"demos"``, ``"noise"``, ``"gap"``). A sweep's point at the default value
is the default condition, so it is run once.
"""

from __future__ import annotations

import numpy as np

from ..claims import (SCOPED_PAPER, fewer_demonstrations, policy_learning_and_noise, record_claim,
                      segmentation_helps_small_gaps)
from ..stats import format_ci, mean_ci

__all__ = ["SWEEP_HEADER", "STYLES", "KINDS", "sweep_conditions", "check_indices", "cond", "at", "better_svm",
           "sweep_rows", "plot_sweep", "record_verdicts", "verdict_values", "regularization_values",
           "discussion_values"]

#: the columns of ``parking_sweeps.csv``: one row per figure point, method and check
SWEEP_HEADER = ["figure", "variable", "value", "method", "episodes", "mean", "ci_low", "ci_high", "n_seeds"]

#: colour and line style of each method in the three figures
STYLES = {"HIRL": ("tab:red", "-"), "IRL": ("tab:blue", "-"), "RL": ("tab:gray", "-"),
          "SVM (linear)": ("black", ":"), "SVM (RBF)": ("black", "--")}

#: the variable of each sweep and the methods its non-default conditions run (the SVMs run in every one)
KINDS = {"demos": ("IRL", "HIRL"), "noise": ("RL", "HIRL"), "gap": ("RL", "HIRL")}


def sweep_conditions(*, n_demos: int, noise: float, gap: float, demo_counts, noises, gaps) -> dict:
    """The conditions of the three sweeps: key -> :func:`hirl.parking.run_parking_condition` settings.

    The default condition (``n_demos`` demonstrations, ``noise``, ``gap``) runs every method
    the chapter reads there (the success-only learner for the competence check, RL, IRL and
    HIRL); each other point varies one of the three and runs only the methods its figure
    compares (:data:`KINDS`): RL does not use demonstrations, so the demonstration sweep does
    not rerun it, and IRL is compared only in Fig. 4 [A].
    """
    default = dict(gap=gap, noise=noise, n_demos=n_demos)
    conditions = {("default",): dict(default, methods=("Success", "RL", "IRL", "HIRL"))}
    for kind, name, values, ref in (("demos", "n_demos", demo_counts, n_demos), ("noise", "noise", noises, noise),
                                    ("gap", "gap", gaps, gap)):
        for v in values:
            if v != ref:
                conditions[kind, v] = dict(default, **{name: v}, methods=KINDS[kind])
    return conditions


def check_indices(checks, early: int) -> tuple[int, int]:
    """The indices of the check at ``early`` episodes (the paper's "after 250 episodes") and of
    the last check; raises ``ValueError`` if ``early`` is not one of the ``checks``."""
    checks = np.asarray(checks)
    hit = np.flatnonzero(checks == early)
    if hit.size == 0:
        raise ValueError(f"early = {early} is not one of the checks {checks.tolist()}")
    return int(hit[0]), checks.size - 1


def cond(out: dict, kind: str, v):
    """The condition where ``kind`` takes the value ``v`` (the default one when ``v`` is the default)."""
    return out[kind, v] if (kind, v) in out else out["default",]


def at(c, method: str, i: int) -> np.ndarray:
    """(n_seeds,) success of ``method`` in condition ``c`` at check ``i``; an SVM does not learn by
    trial, so its success is the same at every check."""
    if method.startswith("SVM"):
        return c.svm["FO", "linear" if "linear" in method else "rbf"]
    return c.runs["FO", method].curve[:, i]


def better_svm(c) -> np.ndarray:
    """The better of the two SVMs in condition ``c`` ("policy learning"): the higher mean
    success, the linear one on a tie."""
    lin, rbf = c.svm["FO", "linear"], c.svm["FO", "rbf"]
    return lin if lin.mean() >= rbf.mean() else rbf


def sweep_rows(out: dict, figure: str, kind: str, values, methods, *, checks, i_early: int, i_end: int,
               n_seeds: int) -> list:
    """The rows of ``parking_sweeps.csv`` (:data:`SWEEP_HEADER`) for one figure: for each value of
    the variable and each method, the mean success with its 95% interval at the early check and
    at the last one (an SVM's row has ``episodes`` 0: it does not learn by trial)."""
    rows = []
    for v in values:
        c = cond(out, kind, v)
        for m in methods:
            for lab, i in (("early", i_early), ("end", i_end)):
                if m.startswith("SVM") and lab == "early":
                    continue
                ci = mean_ci(at(c, m, i))
                rows.append([figure, kind, v, m, int(checks[i]) if not m.startswith("SVM") else 0,
                             float(ci.mean), float(ci.low), float(ci.high), n_seeds])
    return rows


def plot_sweep(ax, out: dict, kind: str, values, methods, xlabel: str, *, checks, i_early: int, i_end: int) -> None:
    """One of Figs. 4 [A], 4 [B], 5: each method's mean success with its 95% interval against the
    swept variable, at the last check (circles) and, faded, at the early one (squares).

    The demonstration sweep (``kind`` "demos") does not rerun RL, which uses no demonstrations:
    its final mean success in the default condition is a horizontal line there, and the counts
    are on a log axis."""
    for m in methods:
        col, ls = STYLES[m]
        for lab, i, alpha in (("end", i_end, 1.0), ("early", i_early, 0.5)):
            if m.startswith("SVM") and lab == "early":
                continue
            V = np.stack([at(cond(out, kind, v), m, i) for v in values], axis=1)
            ci = mean_ci(V, axis=0)
            name = m if m.startswith("SVM") else f"{m}, {checks[i]} episodes"
            ax.errorbar(values, ci.mean, yerr=[ci.mean - ci.low, ci.high - ci.mean], color=col, ls=ls,
                        alpha=alpha, marker="o" if lab == "end" else "s", ms=4, capsize=3, label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylim(-0.05, 1.05)
    if kind == "demos":
        rl = mean_ci(at(out["default",], "RL", i_end))
        ax.axhline(float(rl.mean), color="tab:gray", lw=1, label=f"RL (no demonstrations), {checks[i_end]} episodes")
        ax.set_xscale("log")
        ax.set_xticks(values, [str(n) for n in values])
    ax.set_ylabel("success rate (real simulator)")
    ax.legend(fontsize=7)


def record_verdicts(out: dict, comp_sweep, *, demo_counts, noises, gaps, n_demos: int, early: int, i_early: int,
                    i_end: int) -> dict:
    """C5, C6 and C16 by the rules of :mod:`hirl.claims` (fixed before the runs), recorded in
    ``claims.json`` through :func:`hirl.claims.record_claim`; returns ``{"c5": .., "c6": ..,
    "c16": ..}``, the recorded entries.

    Preconditions: HIRL learns (its best mean check in the default condition at least 0.1)
    for all three; C6 also needs the success-only learner (``comp_sweep``, its final success
    per seed) to reach a mean of 0.8.
    """
    hirl_learns = float(out["default",].runs["FO", "HIRL"].curve.mean(axis=0).max()) >= 0.1
    competent = float(np.mean(comp_sweep)) >= 0.8
    pre_h = {"HIRL learns (best mean check >= 0.1, default condition)": hirl_learns}
    kernels = lambda c: {k: c.svm["FO", k] for k in ("linear", "rbf")}  # noqa: E731
    svm_n = {n: better_svm(cond(out, "demos", n)) for n in demo_counts}
    c5 = record_claim("C5", "parking", **policy_learning_and_noise(
        {z: kernels(cond(out, "noise", z)) for z in noises}, at(out["default",], "HIRL", i_early),
        {n: kernels(cond(out, "demos", n)) for n in demo_counts}, early=early, hirl_learns=hirl_learns),
        chapter="parking_sweeps", figure="fig-parking-noise-sweep")
    c6 = record_claim("C6", "parking", **segmentation_helps_small_gaps(
        {g: {m: at(cond(out, "gap", g), m, i_end) for m in ("HIRL", "RL")} for g in gaps},
        hirl_learns=hirl_learns, competent=competent),
        chapter="parking_sweeps", figure="fig-parking-gap-sweep")
    parts16, text16 = fewer_demonstrations({n: at(cond(out, "demos", n), "HIRL", i_end) for n in demo_counts},
                                           svm_n, n_ref=n_demos, level=0.5)
    c16 = record_claim("C16", "parking", paper=SCOPED_PAPER["C16/parking"],
                       measured=text16, parts=parts16, chapter="parking_sweeps", figure="fig-parking-demos-sweep",
                       preconditions=pre_h)
    return {"c5": c5, "c6": c6, "c16": c16}


def verdict_values(claims: dict) -> dict:
    """The glue values of recorded claims (name -> entry): ``<name>_verdict``, ``<name>_measured``
    (followed by the failed preconditions, if any) and ``<name>_parts`` (each part yes or no)."""
    values = {}
    for name, c in claims.items():
        values[f"{name}_verdict"] = c["verdict"]
        values[f"{name}_measured"] = c["measured"] + ("" if not c.get("inconclusive_because") else
                                                      "; failed precondition: " + ", ".join(c["inconclusive_because"]))
        values[f"{name}_parts"] = "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in c["parts"].items())
    return values


def regularization_values(n_demos: int, *, eval_episodes: int, eval_seed: int) -> dict:
    """Why the SVM's C is chosen on held-out demonstrations: a linear SVM on ``n_demos``
    noiseless demonstrations (seed 1000) with scikit-learn's default C = 1 (``c1``) and with
    the held-out choice (``cv``): the fraction of demonstrated actions it copies
    (``copy_<c>``), its success in ``eval_episodes`` noiseless episodes (``park_<c>``) and the
    chosen C (``c_cv``)."""
    from .. import continuous as HC
    from ..domains.parking.env import ParkingSimulator
    from ..domains.parking.expert import demonstrate

    quiet = ParkingSimulator(noise=0.0)
    d0 = demonstrate(n_demos, seed=1000, noise=0.0)
    X0 = np.vstack([x.states[:-1] for x in d0])
    y0 = np.concatenate([x.actions for x in d0])
    values = {}
    for lab, C_ in (("c1", 1.0), ("cv", "cv")):
        prob = HC.svm_problem(d0, lambda S: quiet.coordinates(np.asarray(S)), "linear", C=C_, random_state=0)
        values[f"copy_{lab}"] = float(np.mean(prob.policy(X0) == y0))
        values[f"park_{lab}"] = float(HC.rollout_policy(quiet, prob.policy, episodes=eval_episodes,
                                                        seed=eval_seed).mean())
        if lab == "cv":
            values["c_cv"] = prob.info["C"]
    return values


def discussion_values(out: dict, *, demo_counts, noises, gaps, i_end: int) -> dict:
    """The numbers the discussion quotes: the SVMs' mean success at the sweeps' ends (no noise,
    the most noise, the fewest and many demonstrations), the best mean success of HIRL at any
    check of any condition, and RL's success at the widest gap."""
    mean_svm = lambda kind, v, k: float(np.mean(cond(out, kind, v).svm["FO", k]))  # noqa: E731
    checks = out["default",].checks
    g_hi = max(gaps)
    return {"lin_quiet": mean_svm("noise", 0.0, "linear"),
            "lin_noisiest": mean_svm("noise", max(noises), "linear"),
            "noisiest": max(noises),
            "rbf_worst_noise": min(mean_svm("noise", z, "rbf") for z in noises),
            "rbf_fewest": mean_svm("demos", min(demo_counts), "rbf"),
            "fewest": min(demo_counts),
            "rbf_many": min(mean_svm("demos", n, "rbf") for n in demo_counts if n >= 10),
            "lin_best_demos": max(mean_svm("demos", n, "linear") for n in demo_counts),
            "hirl_all": max(float(at(c, "HIRL", i).mean()) for c in out.values() for i in range(checks.size)),
            "gap_max": g_hi,
            "rl_gap_max": format_ci(mean_ci(at(cond(out, "gap", g_hi), "RL", i_end)))}
