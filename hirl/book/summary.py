"""The tables of the summary chapter (``book/summary.md``): Tables 1 and 2 of the paper
beside ours, the reward-convergence comparison (claim C9), the pipeline's links and the
claims ledger.

:mod:`hirl.summary` reads the result files the experiment chapters wrote (checking that
each is current) and computes the numbers; each function here turns what it returns into
one table of the chapter: the rows the chapter writes to ``_build/results``, the frame
(or Markdown) it shows, and the named values its prose quotes (glue name -> value). The
same arguments give the same data.
"""

from __future__ import annotations

import pandas as pd

from .. import summary as S

__all__ = ["TABLE_HEADER", "CONVERGENCE_HEADER", "PIPELINE_HEADER", "paper_table", "repeated_frame",
           "convergence_rows", "convergence_values", "convergence_frame", "pipeline_values", "pipeline_frame",
           "ledger_markdown"]

TABLE_HEADER = ["domain", "method", "paper_max", "paper_auc", "max_mean", "max_ci_low", "max_ci_high", "auc_mean",
                "auc_ci_low", "auc_ci_high", "n_seeds"]
CONVERGENCE_HEADER = ["domain", "level", "irl_median_episodes", "hirl_median_episodes", "speedup", "ci_low",
                      "ci_high", "informative", "note"]
PIPELINE_HEADER = ["domain", "link", "method", "mean", "ci_low", "ci_high"]


# --- Tables 1 and 2 ---------------------------------------------------------------------

def _interval(v, d: int) -> str:
    """(mean, low, high) as "mean [low, high]" with ``d`` decimals, "missing" for None."""
    return "missing" if v is None else f"{v[0]:.{d}f} [{v[1]:.{d}f}, {v[2]:.{d}f}]"


def paper_table(results, columns: dict, digits: int) -> tuple[list, pd.DataFrame, list]:
    """One of the paper's tables (``columns``: domain -> result prefix, as
    :data:`hirl.summary.TABLE1`) beside ours, from the chapters' ``<prefix>_metrics.csv``
    (:func:`hirl.summary.build_table`). Returns the rows as :data:`TABLE_HEADER` (None
    where a domain has no results), the frame shown (Max with ``digits`` decimals, AUC
    with one; index domain, method) and the domains that have no results yet."""
    if isinstance(digits, bool) or not isinstance(digits, int) or digits < 0:
        raise ValueError(f"digits (decimals shown for Max) must be a whole number >= 0, got {digits!r}")
    rows = S.build_table(results, columns)
    written = [[r["domain"], r["method"], r["paper_max"], r["paper_auc"],
                *(r["max"] or (None,) * 3), *(r["auc"] or (None,) * 3), r["n_seeds"]] for r in rows]
    frame = pd.DataFrame([{"domain": r["domain"], "method": r["method"],
                           "Max (paper)": f"{r['paper_max']:.3f}", "Max (ours)": _interval(r["max"], digits),
                           "AUC (paper)": f"{r['paper_auc']:.3f}", "AUC (ours)": _interval(r["auc"], 1)}
                          for r in rows])
    missing = sorted({r["domain"] for r in rows if r["missing"]})
    return written, frame.set_index(["domain", "method"]), missing


def repeated_frame(repeated) -> pd.DataFrame:
    """The printed values that stand in more than one cell (:func:`hirl.summary.repeated_values`),
    one row a value with the cells (domain, method, Max or AUC) where it stands."""
    return pd.DataFrame([{"value": v, "cells": "; ".join(f"{d} {m} {k}" for d, m, k in cells)}
                         for v, cells in repeated])


# --- reward convergence (C9) --------------------------------------------------------------

def convergence_rows(conv: list[dict]) -> list[list]:
    """:func:`hirl.summary.reward_convergence`'s rows as written, :data:`CONVERGENCE_HEADER`."""
    return [[r["domain"], r["level"], r["irl_median"], r["hirl_median"], r["speedup"], r["ci_low"], r["ci_high"],
             r["informative"], r["note"]] for r in conv]


def convergence_values(conv: list[dict], evidence: dict, claim: dict, n_boot: int) -> dict:
    """What the chapter quotes of the C9 comparison: the rule's fractions in percent
    (``c9_level_pct``, ``c9_informative_pct``), the resamples, how many domains there are,
    count and are faster (``evidence``: :func:`hirl.claims.faster_reward_convergence`),
    the largest speedup, the domains not counted with why, and the recorded ``claim``'s
    verdict and parts."""
    best = evidence["best"]
    return {
        "c9_level_pct": 100 * S.LEVEL_FRACTION,
        "c9_informative_pct": 100 * S.INFORMATIVE_FRACTION,
        "c9_n_boot": n_boot,
        "c9_n_domains": len(conv),
        "c9_n_informative": evidence["n_informative"],
        "c9_n_faster": evidence["n_faster"],
        "c9_best": "none" if best is None else f"{S.format_speedup(best['speedup'])}x ({best['domain']})",
        "c9_not_counted": "; ".join(f"{r['domain']} ({r['note']})" for r in conv if not r["informative"]) or "none",
        "c9_verdict": claim["verdict"],
        "c9_parts": "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in claim["parts"].items()),
    }


def _episodes(v, d: int = 0) -> str:
    """A median number of episodes (or a level): "" for None, "never" for infinity."""
    return "" if v is None else ("never" if v == float("inf") else f"{v:.{d}f}")


def _speedup_interval(r: dict) -> str:
    return "" if r["speedup"] is None else " ".join(
        [S.format_speedup(r["speedup"]), f"[{S.format_speedup(r['ci_low'])}, {S.format_speedup(r['ci_high'])}]"])


def convergence_frame(conv: list[dict]) -> pd.DataFrame:
    """The C9 table as shown, one row a domain: the level, both medians, the speedup with
    its interval, and whether the domain counts (and why not)."""
    return pd.DataFrame([{"domain": r["domain"], "level": _episodes(r["level"], 3),
                          "IRL median episodes": _episodes(r["irl_median"]),
                          "HIRL median episodes": _episodes(r["hirl_median"]),
                          "speedup [95% interval]": _speedup_interval(r), "counts": "yes" if r["informative"] else "no",
                          "note": r["note"]} for r in conv]).set_index("domain")


# --- the pipeline's links ---------------------------------------------------------------

def pipeline_values(pipelines: list[dict]) -> dict:
    """The rule's thresholds (``pl_subgoal_pct`` in percent, ``pl_threshold``), the number
    of domains recorded and where each one's HIRL pipeline breaks (:func:`hirl.summary.first_break`)."""
    return {"pl_subgoal_pct": 100 * S.SUBGOAL_THRESHOLD, "pl_threshold": S.LINK_THRESHOLD,
            "pl_n_domains": len(pipelines),
            "pl_breaks": "; ".join(f"{p['domain']}: {S.first_break(p)}" for p in pipelines)
            or "no domain recorded yet"}


def _link(v, d: int = 2) -> str:
    """A link's mean, with its interval where the chapter gave one; "" when not measured."""
    if v is None:
        return ""
    ci = v.get("ci")
    return f"{v['mean']:.{d}f}" + (f" [{ci[0]:.{d}f}, {ci[1]:.{d}f}]" if ci else "")


def pipeline_frame(pipelines: list[dict]) -> pd.DataFrame | None:
    """One row a domain: sub-goals found, each method's planned success, the learner's
    competence, each method's final success and the link where HIRL's pipeline breaks;
    the methods are every method any domain recorded, in first-seen order. None when no
    chapter has recorded its pipeline."""
    methods = list(dict.fromkeys(m for p in pipelines for m in list(p["planned_success"] or {})
                                 + list(p["final_success"] or {})))
    table = []
    for p in pipelines:
        row = {"domain": p["domain"], "sub-goals found": _link(p["subgoals"]) or "not known"}
        row.update({f"planned: {m}": _link((p["planned_success"] or {}).get(m)) for m in methods})
        comp = p["competence"]
        row["competence"] = "" if comp is None else f"{_link(comp)} ({comp.get('learner', '')})"
        row.update({f"final: {m}": _link((p["final_success"] or {}).get(m)) for m in methods})
        row["breaks at"] = S.first_break(p)
        table.append(row)
    return pd.DataFrame(table).set_index("domain") if table else None


# --- the claims ledger ------------------------------------------------------------------

def ledger_markdown(ledger_rows: list[dict]) -> str:
    """The ledger (:func:`hirl.summary.ledger`) as a Markdown table, one line a claim's
    entry (a claim no chapter tested: one line "not tested"), with the failed
    preconditions of an inconclusive verdict and a link to the chapter."""
    lines = ["| claim | paper | verdict | measured | where |", "|---|---|---|---|---|"]
    for r in ledger_rows:
        if not r["entries"]:
            lines.append(f"| {r['id']} | {r['claim']} | **not tested** | no chapter covers it yet | |")
        for e in r["entries"]:
            where = f'<a href="{e["chapter"]}.html">{e["chapter"]}</a>' if e.get("chapter") else ""
            failed = e.get("inconclusive_because") or []
            why = f" (failed precondition: {'; '.join(failed)})" if failed else ""
            lines.append(f"| {r['id']} ({e['scope']}) | {e['paper']} | **{e['verdict']}**{why} | "
                         f"{e['measured']} | {where} |")
    return "\n".join(lines)
