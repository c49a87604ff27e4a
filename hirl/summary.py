"""Tables 1 and 2 and the claims ledger, rebuilt from the result files.

The experiment chapters write ``<prefix>_metrics.csv`` (Max and AUC with 95%
intervals per method) and entries of ``claims.json``; this module reads them
back, so that the summary changes whenever an experiment's parameters do. A
domain whose file is missing is reported as missing, and a claim that no
chapter tested is listed as *not tested*, never dropped.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .claims import CLAIMS, NOT_TESTED, VERDICTS
from .book import check_claims_current, check_current, read_json
from .streams import named_rng

__all__ = ["record_pipeline", "read_pipelines", "PIPELINE_KEYS", "TABLE1", "TABLE2", "PAPER", "TABLE_METHODS", "read_metrics", "build_table",
           "repeated_values", "ledger", "scorecard", "read_seed_curves", "speedup",
           "reward_convergence", "format_speedup", "BOOTSTRAP_SEED",
           "pipeline_rows", "pipeline_links", "first_break", "LINK_THRESHOLD", "SUBGOAL_THRESHOLD"]

#: Table columns -> the prefix of the result file that holds them.
TABLE1 = {"2D-MP-1": "2dmp1", "2D-MP-2": "2dmp2", "Two-Rooms": "tworooms",
          "RC(FO)": "parking_fo", "RC(PO)": "parking_po", "Acrobot": "acrobot"}
TABLE2 = {"Maze": "maze", "Pinball": "pinball"}
TABLE_METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL"]

#: The paper's printed (Max, AUC) values.
PAPER = {
    "2D-MP-1": {"RL": (0.984, 10.976), "IRL": (0.987, 299.556), "TSC+Endpoints": (1.830, 322.125), "HIRL": (1.835, 514.113)},
    "2D-MP-2": {"RL": (0.861, 15.440), "IRL": (0.861, 16.956), "TSC+Endpoints": (1.764, 14.07), "HIRL": (1.827, 28.632)},
    "Two-Rooms": {"RL": (1.090, 16.270), "IRL": (0.759, 16.270), "TSC+Endpoints": (1.751, 18.953), "HIRL": (1.577, 17.141)},
    "RC(FO)": {"RL": (0.911, 109.76), "IRL": (0.950, 299.556), "TSC+Endpoints": (0.991, 164.127), "HIRL": (0.965, 514.113)},
    "RC(PO)": {"RL": (0.311, 27.419), "IRL": (0.444, 33.128), "TSC+Endpoints": (0.934, 123.115), "HIRL": (0.958, 333.897)},
    "Acrobot": {"RL": (0.944, 3.447), "IRL": (0.920, 44.111), "TSC+Endpoints": (0.906, 20.935), "HIRL": (0.987, 65.512)},
    "Maze": {"RL": (0.960, 2.575), "IRL": (0.914, 3.575), "TSC+Endpoints": (0.944, -0.448), "HIRL": (0.924, 1.448)},
    "Pinball": {"RL": (0.481, 6.941), "IRL": (0.424, 10.904), "TSC+Endpoints": (0.793, 9.315), "HIRL": (0.722, 8.331)},
}


def read_metrics(results: Path, prefix: str) -> dict | None:
    """method -> {"max": (mean, low, high), "auc": (...), "n": n} or None if missing."""
    path = Path(results) / f"{prefix}_metrics.csv"
    if not path.exists():
        return None
    check_current(path)
    out = {}
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        need = ["method"] + [f"{k}_{q}" for k in ("max", "auc") for q in ("mean", "ci_low", "ci_high")] + ["n_seeds"]
        if missing := [c for c in need if c not in (reader.fieldnames or [])]:
            raise ValueError(f"{path} lacks the column(s) {missing}; rerun the chapter that writes it")
        for row in reader:
            f = {k: float(v) for k, v in row.items() if k != "method"}
            out[row["method"]] = {"max": (f["max_mean"], f["max_ci_low"], f["max_ci_high"]),
                                  "auc": (f["auc_mean"], f["auc_ci_low"], f["auc_ci_high"]),
                                  "n": int(f["n_seeds"])}
    return out


def build_table(results: Path, columns: dict) -> list[dict]:
    """One row per (domain, method) of ``TABLE_METHODS``: ours and the paper's.

    Missing domains or methods give rows with ``None`` measurements and
    ``missing=True``.
    """
    rows = []
    for domain, prefix in columns.items():
        met = read_metrics(results, prefix)
        for m in TABLE_METHODS:
            paper_max, paper_auc = PAPER[domain][m]
            ours = None if met is None else met.get(m)
            rows.append({
                "domain": domain, "method": m, "paper_max": paper_max, "paper_auc": paper_auc,
                "max": None if ours is None else ours["max"], "auc": None if ours is None else ours["auc"],
                "n_seeds": None if ours is None else ours["n"], "missing": ours is None,
            })
    return rows


def repeated_values(table: dict = PAPER) -> list[tuple[float, list[tuple[str, str, str]]]]:
    """Printed values that appear in more than one cell of the paper's tables.

    Returns ``[(value, [(domain, method, "Max"|"AUC"), ...]), ...]``: the AUC
    299.556 (IRL, 2D-MP-1 and RC(FO)) and 514.113 (HIRL, same two columns) look
    like copy errors; 16.270 (Two-Rooms RL and IRL) may be a coincidence.
    """
    seen: dict[float, list] = {}
    for domain, methods in table.items():
        for m, (mx, auc) in methods.items():
            seen.setdefault(auc, []).append((domain, m, "AUC"))
            seen.setdefault(mx, []).append((domain, m, "Max"))
    # Equal Max values of different methods in one column are plausible (0.861);
    # a value repeated across *domains*, or an AUC repeated at all, is suspicious.
    out = []
    for v, cells in seen.items():
        if len(cells) > 1 and (len({c[0] for c in cells}) > 1 or cells[0][2] == "AUC"):
            out.append((v, cells))
    return sorted(out, key=lambda x: -x[0])


def ledger(claims_path: Path) -> list[dict]:
    """Every claim C1..C16 with its entries; untested claims get verdict 'not tested'.

    A claim checked in several scopes gets an overall verdict: *reproduced* if
    every scope reproduced it, *not reproduced* if none did even partly,
    *inconclusive* if every scope was inconclusive, else *partly* (scopes that
    were inconclusive do not count towards the others).
    """
    entries = read_json(claims_path) if Path(claims_path).exists() else []
    check_claims_current(entries, Path(claims_path).parent)
    entries = [e for e in entries if e.get("verdict") != NOT_TESTED]
    for e in entries:
        if e.get("verdict") not in VERDICTS:
            raise ValueError(f"claim entry {e.get('id')}/{e.get('scope')} has verdict {e.get('verdict')!r}")
    out = []
    for cid, text in CLAIMS.items():
        mine = [e for e in entries if e["id"] == cid]
        if not mine:
            overall = NOT_TESTED
        else:
            v = {e["verdict"] for e in mine}
            if v == {"inconclusive"}:
                overall = "inconclusive"
            elif (v := v - {"inconclusive"}) == {"reproduced"}:
                overall = "reproduced"
            elif v == {"not reproduced"}:
                overall = "not reproduced"
            else:
                overall = "partly"
        out.append({"id": cid, "claim": text, "verdict": overall, "entries": mine})
    return out


def scorecard(ledger_rows: list[dict]) -> dict:
    """Counts of overall verdicts: reproduced, partly, not reproduced, inconclusive, not tested."""
    keys = list(VERDICTS) + [NOT_TESTED]
    return {k: int(np.sum([r["verdict"] == k for r in ledger_rows])) for k in keys}


# --- Reward convergence (claim C9) ------------------------------------------------
#
# The paper says HIRL's rewards "converge up to 6x faster" than MaxEnt IRL's without
# defining convergence. The rule below is ours, fixed before looking at numbers:
# the episodes each seed needs to reach 90% of the lower of the two methods' best
# mean values, compared through medians over seeds.

#: Seed of the bootstrap's generator (a constant, so the interval is bit-for-bit repeatable).
BOOTSTRAP_SEED = 20160909
#: Fraction of the lower best mean curve that defines the level to reach.
LEVEL_FRACTION = 0.9
#: A domain is informative when both methods' best mean check is at least this
#: fraction of the optimum (or of a success rate of 1 when no optimum is known).
INFORMATIVE_FRACTION = 0.1


def read_seed_curves(results: Path, prefix: str) -> dict | None:
    """Per-seed curves of ``<prefix>_seeds.json``, or None if the file or its curves are missing.

    Returns {"domain", "eval_episodes": (n_evals,), "optimum": float or None,
    "curves": method -> (n_seeds, n_evals) float array}; non-finite values were
    written as null and come back as nan.
    """
    path = Path(results) / f"{prefix}_seeds.json"
    if not path.exists():
        return None
    check_current(path)
    data = read_json(path)
    if "curves" not in data or "eval_episodes" not in data:
        return None
    checks = np.asarray(data["eval_episodes"], dtype=float)
    curves = {}
    for m, c in data["curves"].items():
        arr = np.array([[np.nan if v is None else v for v in row] for row in c], dtype=float)
        if arr.ndim != 2 or arr.shape[1] != checks.size:
            raise ValueError(f"{path.name}: curves of {m!r} have shape {arr.shape}, "
                             f"expected (n_seeds, {checks.size})")
        curves[m] = arr
    opt = data.get("optimum")
    return {"domain": data.get("domain", prefix), "eval_episodes": checks,
            "optimum": None if opt is None else float(opt), "curves": curves}


def speedup(irl_median, hirl_median) -> float:
    """IRL's median episodes over HIRL's: inf if only HIRL gets there, nan if HIRL never does."""
    if not np.isfinite(hirl_median):
        return float("nan")
    if not np.isfinite(irl_median):
        return float("inf")
    return float(irl_median) / float(hirl_median)


def _speedups(irl_medians: np.ndarray, hirl_medians: np.ndarray) -> np.ndarray:
    """Vectorised :func:`speedup`."""
    out = np.full(irl_medians.shape, np.nan)
    h_ok = np.isfinite(hirl_medians)
    i_ok = np.isfinite(irl_medians)
    out[h_ok & ~i_ok] = np.inf
    both = h_ok & i_ok
    out[both] = irl_medians[both] / hirl_medians[both]
    return out


def _bootstrap_interval(e_irl: np.ndarray, e_hirl: np.ndarray, n_boot: int, rng) -> tuple[float, float]:
    """95% percentile interval of the speedup, resampling each method's seeds independently.

    A resample whose HIRL median is inf (speedup nan: HIRL does not get there) is
    ranked below every number, as the least favourable outcome for HIRL; the
    order statistics are taken without interpolation so infinities stay exact,
    and a bound that falls on such a resample is nan.
    """
    i_idx = rng.integers(0, e_irl.size, size=(n_boot, e_irl.size))
    h_idx = rng.integers(0, e_hirl.size, size=(n_boot, e_hirl.size))
    s = _speedups(np.median(e_irl[i_idx], axis=1), np.median(e_hirl[h_idx], axis=1))
    s = np.sort(np.where(np.isnan(s), -np.inf, s))
    lo = float(np.quantile(s, 0.025, method="lower"))
    hi = float(np.quantile(s, 0.975, method="higher"))
    return (np.nan if lo == -np.inf else lo), (np.nan if hi == -np.inf else hi)


def _best_mean(curves: np.ndarray) -> float:
    """Maximum over checks of the mean curve over seeds (nan if no check has a finite mean)."""
    mean = curves.mean(axis=0)
    return float(np.nanmax(mean)) if np.isfinite(mean).any() else float("nan")


def _why_no_curves(path: Path) -> str:
    """Why a domain has no per-seed curves on an episode axis, for the C9 table."""
    data = read_json(path) if path.exists() else {}
    if "check_steps" in data and "eval_episodes" not in data:
        # parking checks its learners at common step counts; their episode counts differ
        # per method and seed, so the file holds no episode axis this rule could count on
        return "per-seed curves on a step axis only (checks at common step counts); this rule counts episodes"
    return "no per-seed curves (chapter not run, or written before curves were stored)"


def reward_convergence(results: Path, columns: dict | None = None, n_boot: int = 2000,
                       seed: int = BOOTSTRAP_SEED) -> list[dict]:
    """Claim C9: how many times faster HIRL's reward is learned than MaxEnt IRL's, per domain.

    For each domain (``columns``: name -> result prefix; default Tables 1 and 2):
    ``best_m`` is the maximum over checks of method m's mean curve over seeds, and
    the level is ``L = 0.9 min(best_IRL, best_HIRL)``. Each seed's episodes to L is
    the first check at which its curve is >= L (inf if never). The speedup is the
    median over seeds of IRL's episodes over the median of HIRL's (inf if only
    HIRL's median is finite, nan if HIRL's is inf), with a 95% percentile
    bootstrap interval (``n_boot`` resamples, seeds of each method resampled
    independently, :func:`hirl.streams.named_rng` ``(seed, prefix)``). A domain is informative
    when ``min(best_IRL, best_HIRL) >= 0.1 optimum`` (``optimum`` from the file
    when finite and positive, else 1: a success rate).

    Returns one dict per domain: domain, prefix, level, irl_median, hirl_median,
    speedup, ci_low, ci_high, best_irl, best_hirl, threshold, n_irl, n_hirl,
    informative, note. Domains without per-seed IRL and HIRL curves get None
    measurements and ``informative=False``.
    """
    from .experiments import episodes_to_reach

    if isinstance(n_boot, bool) or int(n_boot) != n_boot or n_boot < 1:
        raise ValueError(f"n_boot must be a positive integer, got {n_boot!r}")
    columns = {**TABLE1, **TABLE2} if columns is None else columns
    rows = []
    for domain, prefix in columns.items():
        row = {"domain": domain, "prefix": prefix, "level": None, "irl_median": None,
               "hirl_median": None, "speedup": None, "ci_low": None, "ci_high": None,
               "best_irl": None, "best_hirl": None, "threshold": None, "n_irl": None,
               "n_hirl": None, "informative": False, "note": ""}
        rows.append(row)
        data = read_seed_curves(results, prefix)
        if data is None:
            row["note"] = _why_no_curves(Path(results) / f"{prefix}_seeds.json")
            continue
        if not {"IRL", "HIRL"} <= set(data["curves"]):
            row["note"] = "no IRL and HIRL curves"
            continue
        checks = data["eval_episodes"]
        c_i, c_h = data["curves"]["IRL"], data["curves"]["HIRL"]
        best_i, best_h = _best_mean(c_i), _best_mean(c_h)
        opt = data["optimum"]
        threshold = INFORMATIVE_FRACTION * (opt if opt is not None and np.isfinite(opt) and opt > 0 else 1.0)
        low = min(best_i, best_h)
        level = LEVEL_FRACTION * low
        row.update(best_irl=best_i, best_hirl=best_h, threshold=threshold, level=level,
                   n_irl=int(c_i.shape[0]), n_hirl=int(c_h.shape[0]))
        if not (low >= threshold):   # also catches nan
            row["note"] = "; ".join(f"{m} never learns: best mean check {b:.3g} < {threshold:.3g}"
                                    for m, b in (("IRL", best_i), ("HIRL", best_h)) if not b >= threshold)
            continue
        e_i = np.array([episodes_to_reach(c, checks, level) for c in c_i])
        e_h = np.array([episodes_to_reach(c, checks, level) for c in c_h])
        m_i, m_h = float(np.median(e_i)), float(np.median(e_h))
        # One generator per domain, keyed by its prefix: a domain's interval does
        # not depend on which other domains have results.
        rng = named_rng(seed, prefix)
        lo, hi = _bootstrap_interval(e_i, e_h, int(n_boot), rng)
        row.update(irl_median=m_i, hirl_median=m_h, speedup=speedup(m_i, m_h), ci_low=lo,
                   ci_high=hi, informative=True,
                   note=f"{int(np.sum(np.isfinite(e_i)))}/{e_i.size} IRL and "
                        f"{int(np.sum(np.isfinite(e_h)))}/{e_h.size} HIRL seeds reach the level")
    return rows


def format_speedup(v, digits: int = 2) -> str:
    """A speedup or bound as text: 'inf' when only HIRL converges, 'undefined' when HIRL does not."""
    if v is None or np.isnan(v):
        return "undefined"
    return "inf" if np.isinf(v) else f"{v:.{digits}f}"


# --- Where the pipeline holds (one record per experiment domain) ------------------
#
# A comparison of methods measures HIRL only if every link under it works: the
# segmentation finds the sub-goals (where they are known), each reward's optimal
# policy does the task when planned, and the learner learns the task from the true
# reward. Each experiment chapter records these links for its domain in
# ``<prefix>_pipeline.json``; the summary chapter lays them side by side.

PIPELINE_KEYS = ("subgoals", "planned_success", "competence", "final_success")


def _interval(name, v):
    if v is None:
        return None
    if not isinstance(v, dict) or "mean" not in v:
        raise ValueError(f"{name} must be a dict with 'mean' (and optionally 'ci' = [low, high]), got {v!r}")
    mean = float(v["mean"])
    if not np.isfinite(mean):
        raise ValueError(f"{name}: mean is not finite ({mean!r})")
    out = {"mean": mean}
    if v.get("ci") is not None:
        lo, hi = (float(x) for x in v["ci"])
        out["ci"] = [lo, hi]
    out.update({k: w for k, w in v.items() if k not in ("mean", "ci")})
    return out


def record_pipeline(prefix: str, domain: str, *, subgoals: dict | None = None, planned_success: dict | None = None,
                    competence: dict | None = None, final_success: dict | None = None) -> Path:
    """Write ``<prefix>_pipeline.json``: the links of the pipeline measured on one domain.

    - ``subgoals``: ``{"mean": fraction of seeds whose learned sub-goals contain
      every known goal in order, "ci": [lo, hi]}``, or None where no ground truth
      is known.
    - ``planned_success``: method -> success (or true return) of the optimal
      policy of that method's reward, planned on the model and scored by the
      task's true reward: ``{"mean": ..., "ci": ...}`` or a number.
    - ``competence``: the declared learner trained on the task's true reward:
      ``{"learner": description, "mean": final success, "ci": [lo, hi]}``.
    - ``final_success``: method -> ``{"mean": ..., "ci": ...}`` at the end of the
      learning budget.
    """
    from .book import write_json

    def per_method(name, d):
        if d is None:
            return None
        if not isinstance(d, dict):
            raise ValueError(f"{name} must map method -> value, got {type(d).__name__}")
        return {m: _interval(f"{name}[{m!r}]", v if isinstance(v, dict) else {"mean": v}) for m, v in d.items()}

    data = {"domain": str(domain), "subgoals": _interval("subgoals", subgoals),
            "planned_success": per_method("planned_success", planned_success),
            "competence": _interval("competence", competence),
            "final_success": per_method("final_success", final_success)}
    return write_json(f"{prefix}_pipeline.json", data)


def read_pipelines(results: Path) -> list[dict]:
    """Every ``*_pipeline.json`` under ``results``, sorted by file name."""
    out = []
    for p in sorted(Path(results).glob("*_pipeline.json")):
        check_current(p)
        try:
            d = json.loads(p.read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{p} is not valid JSON ({e}); rerun the chapter that writes it") from None
        missing = [k for k in ("domain",) + PIPELINE_KEYS if k not in d]
        if missing:
            raise ValueError(f"{p} lacks {missing}; rerun the chapter that writes it")
        out.append(d)
    return out


#: A link of the pipeline holds when its value reaches this (the same bar as
#: INFORMATIVE_FRACTION: a success rate of 0.1 is the least that shows anything).
LINK_THRESHOLD = INFORMATIVE_FRACTION
#: Sub-goals are found when at least this fraction of seeds finds every known goal in order.
SUBGOAL_THRESHOLD = 0.5


def pipeline_rows(pipelines: list[dict]) -> list[dict]:
    """Long form of :func:`read_pipelines`: one row per (domain, link, method) with
    ``mean``, ``ci_low``, ``ci_high`` (None where not given) and, for competence, the
    learner's description in ``method``."""
    out = []
    for p in pipelines:
        def add(link, method, v):
            if v is None:
                return
            lo, hi = v.get("ci", [None, None])
            out.append({"domain": p["domain"], "link": link, "method": method, "mean": v["mean"],
                        "ci_low": lo, "ci_high": hi})
        add("subgoals", "", p["subgoals"])
        for m, v in (p["planned_success"] or {}).items():
            add("planned_success", m, v)
        comp = p["competence"]
        add("competence", (comp or {}).get("learner", ""), comp)
        for m, v in (p["final_success"] or {}).items():
            add("final_success", m, v)
    return out


def pipeline_links(p: dict, method: str = "HIRL") -> list[tuple[str, bool | None]]:
    """Each link of one domain's pipeline, in order, with whether it holds (None: not measured).

    The sub-goals are found (at least :data:`SUBGOAL_THRESHOLD` of the seeds, where known);
    the planned success of ``method``'s reward, the learner's competence on the true
    reward and ``method``'s final success each reach :data:`LINK_THRESHOLD`.
    """
    def at_least(v, bar):
        return None if v is None else bool(v["mean"] >= bar)

    return [("sub-goals found", at_least(p["subgoals"], SUBGOAL_THRESHOLD)),
            (f"{method} reward's planned success", at_least((p["planned_success"] or {}).get(method), LINK_THRESHOLD)),
            ("learner competent on the true reward", at_least(p["competence"], LINK_THRESHOLD)),
            (f"{method}'s final success", at_least((p["final_success"] or {}).get(method), LINK_THRESHOLD))]


def first_break(p: dict, method: str = "HIRL") -> str:
    """The first link of :func:`pipeline_links` that fails, 'holds' if none, or
    'not measured' if no link was measured."""
    links = pipeline_links(p, method)
    if all(ok is None for _, ok in links):
        return "not measured"
    for name, ok in links:
        if ok is False:
            return name
    return "holds"
