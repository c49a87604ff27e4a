"""The claims ledger: each chapter records its verdicts in ``claims.json``.

A verdict is computed from measured numbers, never typed: a claim is split into
checkable parts, each part is decided by a rule stated beside it in the chapter
(means and 95% intervals over seeds), and the verdict is *reproduced* when every
part holds, *not reproduced* when none does, *partly* otherwise.

A comparison means something only if the pipeline under it works: a claim that
HIRL is "robust" or "better" says nothing when HIRL (or its baseline) never learns
the task. Such a claim is recorded with *preconditions*, each stated before the
numbers as a description and whether it held (for example "HIRL's best success is
at least 0.1"); when any precondition fails the verdict is *inconclusive*,
whatever the parts say, and the entry names the failed preconditions. Entries are
keyed by claim id and scope (a claim about Table 1 is checked domain by domain),
so chapters can be rerun in any order.
"""

from __future__ import annotations

import numpy as np

from .book import atomic_write_text, json_text, read_json, results_dir, run_stamp

__all__ = ["verdict", "record_claim", "load_claims", "mark_untested", "fewer_demonstrations",
           "faster_reward_convergence", "VERDICTS",
           "NOT_TESTED", "INCONCLUSIVE"]

VERDICTS = ("reproduced", "partly", "not reproduced", "inconclusive")
INCONCLUSIVE = "inconclusive"
NOT_TESTED = "not tested"

#: The claims of the paper (REPRODUCTION.md, section 3), shortened.
CLAIMS = {
    "C1": "Parking FO: HIRL reaches 80% success in 32% fewer time-steps than MaxEnt IRL",
    "C2": "Parking FO: vs IRL, HIRL reaches 60% success with about 3x fewer time-steps",
    "C3": "Parking FO: after 1250 episodes HIRL 93% vs 60% for the baseline; direct policy learning 17%",
    "C4": "Parking PO: after 2000 episodes HIRL 86% vs <10% for the baseline and policy learning",
    "C5": "Parking: policy learning is perfect without process noise, drops with noise, needs 40 demos to match HIRL",
    "C6": "Parking: segmentation helps most when the obstacle gap is small",
    "C7": "Parking: HIRL policies are robust to initial-pose noise and to obstacle-pose noise up to ~1 sigma",
    "C8": "Acrobot: HIRL converges 2.5x faster to 60% success; policy learning beats HIRL only after 25 demos",
    "C9": "HIRL rewards converge up to 6x faster than IRL rewards",
    "C10": "Grid world: RL without augmentation fails in the passage; HIRL learns the sequential policy and converges faster than K-RL",
    "C11": "Maze: IRL is best; HIRL converges ~60% slower",
    "C12": "Two-Rooms: HIRL within 7% of the sliding-window convergence rate",
    "C13": "Pinball: HIRL over-segments (every collision is a new linear regime); worse than alternatives",
    "C14": "Table 1: HIRL has the highest AUC in every domain but Two-Rooms",
    "C15": "Where ground truth is known, HIRL is within 10% of the max reward of a-priori perfect segmentation",
    "C16": "HIRL needs fewer demonstrations than policy learning for the same success",
}


def verdict(parts, preconditions=None) -> str:
    """'reproduced' if every part holds, 'not reproduced' if none, else 'partly'.

    ``preconditions`` (an iterable of booleans, optional): if any is false the
    verdict is 'inconclusive' whatever the parts say.
    """
    parts = [bool(p) for p in parts]
    if not parts:
        raise ValueError("a verdict needs at least one checked part")
    if preconditions is not None and not all(bool(p) for p in preconditions):
        return INCONCLUSIVE
    if all(parts):
        return "reproduced"
    if not any(parts):
        return "not reproduced"
    return "partly"


def record_claim(claim_id: str, scope: str, paper: str | None = None, measured: str | None = None,
                 parts: dict | None = None, chapter: str | None = None, figure: str | None = None,
                 preconditions: dict | None = None) -> dict:
    """Add or replace the entry (claim_id, scope) in ``claims.json``; returns it.

    ``paper`` is what the paper says, for this scope; None (the default) takes the
    claim's text from :data:`CLAIMS`, so that a chapter need not type it again.
    ``measured`` (the numbers, as text) and ``chapter`` are required.
    ``parts`` maps a description of each checked part to whether it held.
    ``preconditions`` (optional) maps a description of each link the claim needs
    (e.g. "HIRL's best success >= 0.1") to whether it held; if any failed, the
    verdict is 'inconclusive' and ``entry["inconclusive_because"]`` lists them.
    """
    if claim_id not in CLAIMS:
        raise ValueError(f"unknown claim {claim_id!r}; ids are C1..C16")
    for name, v in (("measured", measured), ("chapter", chapter)) + ((("paper", paper),) if paper is not None else ()):
        if not isinstance(v, str) or not v:
            raise TypeError(f"{name} must be a non-empty string, got {v!r}")
    if paper is None:
        paper = CLAIMS[claim_id]
    if not isinstance(parts, dict) or not parts:
        raise ValueError(f"a verdict needs at least one checked part: parts must be a non-empty dict of description -> bool, got {parts!r}")
    if preconditions is not None and not isinstance(preconditions, dict):
        raise TypeError(f"preconditions must be a dict of description -> bool, got {type(preconditions).__name__}")
    pre = {k: bool(v) for k, v in (preconditions or {}).items()}
    entry = {"id": claim_id, "scope": scope, "claim": CLAIMS[claim_id], "paper": paper,
             "measured": measured, "parts": {k: bool(v) for k, v in parts.items()},
             "preconditions": pre, "inconclusive_because": [k for k, v in pre.items() if not v],
             "verdict": verdict(parts.values(), pre.values()), "chapter": chapter, "figure": figure,
             "run": run_stamp()}
    path = results_dir() / "claims.json"
    entries = read_json(path) if path.exists() else []
    entries = [e for e in entries if (e["id"], e.get("scope")) != (claim_id, scope)
               and not (e["id"] == claim_id and e["verdict"] == NOT_TESTED)]
    entries.append(entry)
    entries.sort(key=lambda e: (int(e["id"][1:]), e.get("scope") or ""))
    atomic_write_text(path, json_text(entries))
    return entry


def load_claims() -> list[dict]:
    path = results_dir() / "claims.json"
    return read_json(path) if path.exists() else []


def mark_untested() -> list[str]:
    """Add a 'not tested' entry for every claim no chapter has recorded; returns their ids."""
    path = results_dir() / "claims.json"
    entries = load_claims()
    have = {e["id"] for e in entries}
    missing = [c for c in CLAIMS if c not in have]
    for c in missing:
        entries.append({"id": c, "scope": None, "claim": CLAIMS[c], "paper": None, "measured": None,
                        "parts": {}, "verdict": NOT_TESTED, "chapter": None, "figure": None})
    entries.sort(key=lambda e: (int(e["id"][1:]), e.get("scope") or ""))
    atomic_write_text(path, json_text(entries))
    return missing


def fewer_demonstrations(hirl: dict, policy: dict, n_ref: int = 5, level: float = 0.5) -> tuple[dict, str]:
    """The parts of C16 ("HIRL needs fewer demonstrations than policy learning").

    ``hirl`` and ``policy`` map a demonstration count to per-seed success rates at
    the same fixed learning budget; ``policy`` is the better direct policy learner
    (the higher mean) at each count. Two parts:
    (a) with ``n_ref`` demonstrations HIRL's success exceeds policy learning's
    (Welch one-sided p < 0.05); (b) the smallest count at which HIRL's mean
    success reaches ``level`` is smaller than policy learning's (which may never).
    Returns ``(parts, measured text)`` for :func:`record_claim`.
    """
    from .stats import greater

    counts = sorted(hirl)
    if not counts or sorted(policy) != counts:
        raise ValueError("hirl and policy must give results for the same, non-empty demonstration counts")
    if n_ref not in hirl:
        raise ValueError(f"n_ref = {n_ref} is not among the counts {counts}")
    if not 0.0 < level <= 1.0:
        raise ValueError(f"level must lie in (0, 1], got {level!r}")

    def first(d):
        hit = [n for n in counts if float(np.mean(d[n])) >= level]
        return hit[0] if hit else None

    ok_a, p = greater(hirl[n_ref], policy[n_ref])
    n_h, n_p = first(hirl), first(policy)
    ok_b = n_h is not None and (n_p is None or n_h < n_p)
    say = lambda n: "never" if n is None else str(n)
    measured = (f"with {n_ref} demonstrations HIRL {np.mean(hirl[n_ref]):.3f} vs policy learning "
                f"{np.mean(policy[n_ref]):.3f} (p = {p:.3g}); demonstrations to reach {level:g}: "
                f"HIRL {say(n_h)}, policy learning {say(n_p)} (of {', '.join(map(str, counts))})")
    parts = {f"with {n_ref} demonstrations HIRL beats policy learning (p < 0.05)": ok_a,
             f"HIRL reaches {level:g} success with fewer demonstrations than policy learning": ok_b}
    return parts, measured


def faster_reward_convergence(rows: list[dict]) -> dict:
    """The rule of C9 ("HIRL rewards converge up to 6x faster than IRL rewards") on
    :func:`hirl.summary.reward_convergence` rows: its parts, a measured text and counts.

    (a) the bootstrap interval of the speedup is above 1 in a majority of the
    informative domains; (b) the largest point speedup among them is at least 3
    (half the paper's 6). With no informative domain both parts are False, and the
    precondition (some domain is informative) fails: the verdict is inconclusive.
    """
    from .summary import format_speedup

    inf_rows = [r for r in rows if r["informative"]]
    faster = [r for r in inf_rows if r["ci_low"] is not None and r["ci_low"] > 1]
    finite_s = [r for r in inf_rows if not np.isnan(r["speedup"])]
    best = max(finite_s, key=lambda r: r["speedup"]) if finite_s else None
    part_a = bool(inf_rows) and len(faster) > len(inf_rows) / 2
    part_b = best is not None and best["speedup"] >= 3
    others = [f"{r['domain']} ({r['note']})" for r in rows if not r["informative"]]
    if inf_rows:
        measured = ("speedup (median episodes IRL / HIRL to 90% of the lower best mean) "
                    + "; ".join(f"{r['domain']} {format_speedup(r['speedup'])} "
                                f"[{format_speedup(r['ci_low'])}, {format_speedup(r['ci_high'])}]"
                                for r in inf_rows)
                    + f". Interval above 1 in {len(faster)} of {len(inf_rows)} informative domains")
        if best is not None:
            measured += f"; largest {format_speedup(best['speedup'])} ({best['domain']})"
    else:
        measured = "no domain is informative (IRL or HIRL never learns in every domain with curves)"
    if others:
        measured += ". Not counted: " + "; ".join(others)
    parts = {"HIRL's rewards converge faster than IRL's (bootstrap interval above 1) in a majority "
             "of the informative domains": part_a,
             "the largest speedup among informative domains is at least 3x (half the paper's 6x)": part_b}
    pre = {"IRL and HIRL both learn the task in at least one domain (the domain is informative)": bool(inf_rows)}
    return {"parts": parts, "preconditions": pre, "measured": measured, "n_informative": len(inf_rows),
            "n_faster": len(faster), "best": best}
