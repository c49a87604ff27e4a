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
from .stats import format_ci, greater, mean_ci
from .validation import check_array, check_int, check_real

__all__ = ["verdict", "record_claim", "load_claims", "mark_untested", "fewer_demonstrations",
           "faster_reward_convergence", "steps_to", "at_episode", "fewer_steps_to_80", "fewer_steps_to_60",
           "success_after_1250_episodes", "success_after_2000_episodes", "highest_auc",
           "acrobot_speed_and_demonstrations", "policy_learning_and_noise",
           "segmentation_helps_small_gaps", "sequential_task_learned", "irl_best_hirl_slower",
           "near_sliding_window", "near_known_segmentation", "over_segments", "robust_to_pose_noise", "CLAIMS", "SCOPED_PAPER", "LEARNS_LEVEL", "VERDICTS",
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


# --- The rules of the parking and Acrobot claims ------------------------------------
# Each rule below is a pure function from what a chapter measured to the keyword
# arguments of record_claim (paper, measured, parts, preconditions), so that the rule a
# chapter states in its prose is the one tested in tests/test_claims.py, and the paper's
# words are written once, here, instead of in every chapter that checks the claim.

#: What the paper says, as recorded for the scope a chapter checks (record_claim's
#: ``paper``): CLAIMS's text without its domain prefix (the scope names the domain),
#: and, where a rule checks a clause CLAIMS shortens away (C4's "IRL fails to reach the
#: accuracy", C8's "at 100000 steps"), with that clause; C14 in its per-domain form. The
#: texts are those the chapters recorded before the rules moved here, so that the claims
#: ledger stays as it was (C3 says "policy learning" where CLAIMS says "direct policy
#: learning").
SCOPED_PAPER = {
    "C1": CLAIMS["C1"].split(": ", 1)[1],
    "C2": CLAIMS["C2"].split(": ", 1)[1],
    "C3": "after 1250 episodes HIRL 93% vs 60% for the baseline; policy learning 17%",
    "C4": "after 2000 episodes HIRL 86% vs <10% for the baseline and policy learning; IRL fails to reach the accuracy",
    "C5": "with no process noise policy learning is perfect with 5 demos; with a little noise "
          "it drops; it needs 40 demos to match HIRL after 250 episodes",
    "C6": CLAIMS["C6"].split(": ", 1)[1],
    "C8": "HIRL converges 2.5x faster to 60% success; policy learning beats HIRL at 100000 steps only after 25 demos (Fig. 7)",
    "C14": "HIRL has the highest AUC of RL, IRL, TSC+Endpoints, HIRL (Table 1)",
    "C10": "RL fails in the passage; HIRL learns the sequential task and converges faster than K-RL (Fig. 2)",
    "C11": "IRL is best on the Maze; HIRL converges about 60% slower (Table 2, Fig. 8)",
    "C12": "HIRL within 7% of the sliding window's convergence rate",
    "C13": "HIRL over-segments (every collision results in another linear regime); Table 2 Pinball AUC: "
           "RL 6.941, IRL 10.904, TSC+Endpoints 9.315, HIRL 8.331",
    "C15": "HIRL within 10% of the max reward of a-priori perfect segmentation",
    # C16 has a figure in two domains, each read for its own part of the claim
    "C16/acrobot": "policy learning beats HIRL only after 25 demonstrations (Fig. 7 [B])",
    "C16/parking": "HIRL has a higher success rate than the alternatives for a small number of demonstrations "
                   "(Fig. 4 [A])",
    "C7": "HIRL policies robust to initial-pose noise, and to obstacle-pose noise up to ~1 sigma",
}

#: "X learns": X's best mean check (the mean over seeds, at its best check) reaches this.
LEARNS_LEVEL = 0.1
_COMPETENT_FO = "the declared learner is competent (success-only FO final mean >= 0.8)"


def _curves(name: str, curve, *, n_seeds: int | None = None) -> np.ndarray:
    """A (seeds, checks) array of success rates in [0, 1], finite, at least one of each."""
    c = check_array(name, curve, ndim=2, low=0.0, high=1.0)
    if c.shape[0] == 0 or c.shape[1] == 0:
        raise ValueError(f"{name} must have at least one seed and one check, got shape {c.shape}")
    if n_seeds is not None and c.shape[0] != n_seeds:
        raise ValueError(f"{name} has {c.shape[0]} seeds, the other method {n_seeds}: the rule compares "
                         "runs over the same seeds")
    return c


def _checks(name: str, checks, curve_name: str, curve: np.ndarray) -> np.ndarray:
    """Per-seed check positions (steps or episodes) of ``curve``: same shape, non-decreasing."""
    x = check_array(name, checks, low=0.0)
    if x.shape != curve.shape:
        raise ValueError(f"{name} has shape {x.shape} but {curve_name} has shape {curve.shape}: "
                         "each check needs its position")
    if np.any(np.diff(x, axis=1) < 0):
        raise ValueError(f"{name} must be non-decreasing along each seed's checks")
    return x


def _level(level) -> float:
    return check_real("level", level, low=0.0, high=1.0)


def _successes(name: str, x) -> np.ndarray:
    a = check_array(name, x, ndim=1, low=0.0, high=1.0)
    if a.size == 0:
        raise ValueError(f"{name} must hold at least one seed's success rate")
    return a


def _flag(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a boolean, got {type(value).__name__} {value!r}")
    return bool(value)


def _learns(curve: np.ndarray) -> bool:
    return float(curve.mean(axis=0).max()) >= LEARNS_LEVEL


def steps_to(curve, check_steps, level: float) -> np.ndarray:
    """Each seed's simulator steps before its first check reaching ``level``.

    ``curve`` (seeds, checks) holds the greedy policy's success at each check and
    ``check_steps`` (same shape) the steps each seed had taken at that check. A seed
    whose curve never reaches ``level`` gets ``inf``. Returns a float array (seeds,).
    """
    c = _curves("curve", curve)
    s = _checks("check_steps", check_steps, "curve", c)
    level = _level(level)
    out = np.full(c.shape[0], np.inf)
    for i, row in enumerate(c):
        hit = np.flatnonzero(row >= level)
        if hit.size:
            out[i] = s[i, hit[0]]
    return out


def at_episode(curve, check_episodes, episode) -> tuple[np.ndarray, np.ndarray]:
    """Each seed's value at its first check at or after ``episode`` episodes.

    A seed whose last check comes before ``episode`` gives its last check (the run
    ended first). Returns ``(values, episodes)``, each (seeds,): the value read and
    the episode count of the check it was read at.
    """
    c = _curves("curve", curve)
    e = _checks("check_episodes", check_episodes, "curve", c)
    episode = check_real("episode", episode, low=0.0)
    k = np.array([min(int(np.searchsorted(row, episode)), row.size - 1) for row in e])
    rows = np.arange(k.size)
    return c[rows, k], np.asarray(check_episodes)[rows, k]


def _fmt_median(x: float) -> str:
    return "never (median)" if np.isinf(x) else f"{x:.0f}"


def _steps_rule(hirl_curve, hirl_steps, irl_curve, irl_steps, competent, level: float):
    h = _curves("hirl_curve", hirl_curve)
    i = _curves("irl_curve", irl_curve, n_seeds=h.shape[0])
    s_h, s_i = steps_to(h, hirl_steps, level), steps_to(i, irl_steps, level)
    pre = {_COMPETENT_FO: _flag("competent", competent),
           f"HIRL learns (best mean check >= {LEARNS_LEVEL:g})": _learns(h),
           f"IRL learns (best mean check >= {LEARNS_LEVEL:g})": _learns(i)}
    m_h, m_i = float(np.median(s_h)), float(np.median(s_i))
    pct = f"{level * 100:.0f}%"
    measured = (f"median steps to {pct}: HIRL {_fmt_median(m_h)}, IRL {_fmt_median(m_i)}; "
                f"HIRL reached it in {np.isfinite(s_h).sum()}/{h.shape[0]} seeds")
    part_a = (f"HIRL reaches {pct} in at least half the seeds", bool(np.isfinite(s_h).mean() >= 0.5))
    return m_h, m_i, pre, measured, part_a


def fewer_steps_to_80(hirl_curve, hirl_steps, irl_curve, irl_steps, *, competent) -> dict:
    """The rule of C1 (parking FO: "HIRL reaches 80% success in 32% fewer time-steps than IRL").

    Inputs are per-seed success curves (seeds, checks) and the steps at each check
    (:func:`steps_to`), for HIRL and IRL over the same seeds, and whether the declared
    learner is competent. Parts: (a) HIRL reaches 80% in at least half the seeds;
    (b) HIRL's median steps to 80% are finite and at most 0.68 of IRL's (an IRL that
    never reaches it, median inf, counts as slower). Preconditions: the learner is
    competent, HIRL learns and IRL learns (best mean check >= 0.1).
    Returns the keyword arguments of :func:`record_claim` (paper, measured, parts,
    preconditions).
    """
    m_h, m_i, pre, measured, part_a = _steps_rule(hirl_curve, hirl_steps, irl_curve, irl_steps, competent, 0.8)
    parts = dict([part_a, ("HIRL's median steps to 80% <= 0.68 x IRL's",
                           bool(np.isfinite(m_h) and m_h <= 0.68 * m_i))])
    return {"paper": SCOPED_PAPER["C1"], "measured": measured, "parts": parts, "preconditions": pre}


def fewer_steps_to_60(hirl_curve, hirl_steps, irl_curve, irl_steps, *, competent) -> dict:
    """The rule of C2 (parking FO: "vs IRL, HIRL reaches 60% with about 3x fewer time-steps").

    As :func:`fewer_steps_to_80` at 60%, with part (b): HIRL's median steps to 60%
    are finite and IRL's median is at least 2x HIRL's (the paper's "about 3x" with
    room for our coarser checks).
    """
    m_h, m_i, pre, measured, part_a = _steps_rule(hirl_curve, hirl_steps, irl_curve, irl_steps, competent, 0.6)
    parts = dict([part_a, ("IRL's median steps to 60% >= 2 x HIRL's", bool(np.isfinite(m_h) and m_i >= 2 * m_h))])
    return {"paper": SCOPED_PAPER["C2"], "measured": measured, "parts": parts, "preconditions": pre}


def _better_svm(svm: dict) -> float:
    """The better direct policy learner's mean success (the higher mean of the kernels)."""
    if not isinstance(svm, dict) or not svm:
        raise ValueError(f"svm must be a non-empty dict of kernel -> per-seed success rates, got {svm!r}")
    return max(float(np.mean(_successes(f"svm[{k!r}]", v))) for k, v in svm.items())


def success_after_1250_episodes(hirl_curve, hirl_episodes, irl_curve, irl_episodes, svm: dict, *,
                                competent) -> dict:
    """The rule of C3 (parking FO: "after 1250 episodes HIRL 93% vs 60%; policy learning 17%").

    Each seed is read at its first check at or after 1250 episodes
    (:func:`at_episode`; ``*_episodes`` are the episode counts at the checks).
    ``svm`` maps a kernel to the SVM policy learner's per-seed success rates; the
    better kernel (higher mean) is the one compared. Parts: (a) HIRL's mean success
    >= 0.8; (b) HIRL > IRL (Welch one-sided p < 0.05); (c) the better SVM's mean
    <= 0.3. Preconditions as :func:`fewer_steps_to_80`.
    """
    from .stats import format_ci, greater, mean_ci

    h = _curves("hirl_curve", hirl_curve)
    i = _curves("irl_curve", irl_curve, n_seeds=h.shape[0])
    (h_v, h_e), (i_v, _) = at_episode(h, hirl_episodes, 1250), at_episode(i, irl_episodes, 1250)
    best_svm = _better_svm(svm)
    ok_b, p = greater(h_v, i_v)
    measured = (f"at the first check after 1250 episodes (HIRL's seeds at {int(h_e.mean())} on average): HIRL "
                f"{format_ci(mean_ci(h_v))}, IRL {format_ci(mean_ci(i_v))} (p = {p:.3g}); better SVM {best_svm:.3f}")
    parts = {"HIRL mean >= 0.8": float(h_v.mean()) >= 0.8, "HIRL > IRL (p < 0.05)": ok_b,
             "better SVM mean <= 0.3": best_svm <= 0.3}
    pre = {_COMPETENT_FO: _flag("competent", competent),
           f"HIRL learns (best mean check >= {LEARNS_LEVEL:g})": _learns(h),
           f"IRL learns (best mean check >= {LEARNS_LEVEL:g})": _learns(i)}
    return {"paper": SCOPED_PAPER["C3"], "measured": measured, "parts": parts, "preconditions": pre}


def success_after_2000_episodes(hirl_curve, hirl_episodes, rl_curve, rl_episodes, irl_curve, svm: dict, *,
                                competent) -> dict:
    """The rule of C4 (parking PO: "after 2000 episodes HIRL 86% vs <10% for the baseline and
    policy learning; IRL fails to reach the accuracy").

    HIRL and RL are read at each seed's first check at or after 2000 episodes
    (:func:`at_episode`); IRL's whole curve is used. Parts: (a) HIRL's mean success
    >= 0.8; (b) RL's mean < 0.1; (c) the better SVM's mean < 0.1; (d) IRL's mean curve
    (over seeds) never reaches 0.8. Preconditions: the learner is competent (on FO,
    where competence is measured) and HIRL learns in PO (best mean check >= 0.1).
    """
    from .stats import format_ci, mean_ci

    h = _curves("hirl_curve", hirl_curve)
    r = _curves("rl_curve", rl_curve, n_seeds=h.shape[0])
    i = _curves("irl_curve", irl_curve, n_seeds=h.shape[0])
    (h_v, h_e), (r_v, _) = at_episode(h, hirl_episodes, 2000), at_episode(r, rl_episodes, 2000)
    best_svm = _better_svm(svm)
    irl_best = float(i.mean(axis=0).max())
    measured = (f"at the first check after 2000 episodes (HIRL's seeds at {int(h_e.mean())} on average): HIRL "
                f"{format_ci(mean_ci(h_v))}, RL {format_ci(mean_ci(r_v))}, better SVM {best_svm:.3f}; "
                f"IRL's best mean check {irl_best:.3f}")
    parts = {"HIRL mean >= 0.8": float(h_v.mean()) >= 0.8, "RL mean < 0.1": float(r_v.mean()) < 0.1,
             "better SVM mean < 0.1": best_svm < 0.1, "IRL's mean curve never reaches 0.8": irl_best < 0.8}
    pre = {_COMPETENT_FO: _flag("competent", competent),
           f"HIRL learns in PO (best mean check >= {LEARNS_LEVEL:g})": _learns(h)}
    return {"paper": SCOPED_PAPER["C4"], "measured": measured, "parts": parts, "preconditions": pre}


def highest_auc(auc: dict, preconditions: dict, digits: int = 2) -> dict:
    """The rule of C14 in one domain ("HIRL has the highest AUC", Table 1).

    ``auc`` maps a method to its per-seed AUC (the sum of a run's check values) and
    must hold "HIRL"; one part per other method, in ``auc``'s order: HIRL's AUC
    exceeds that method's (Welch one-sided p < 0.05). ``preconditions`` (description
    -> bool) are the chapter's, since what "HIRL learns" means depends on the domain.
    ``digits``: decimals of the mean AUCs in the measured text (the grid chapters' AUCs
    are sums of returns in the hundreds, the continuous ones sums of success rates).
    """
    from .stats import greater

    if not isinstance(auc, dict) or "HIRL" not in auc or len(auc) < 2:
        raise ValueError(f"auc must map 'HIRL' and at least one other method to per-seed AUCs, got keys "
                         f"{list(auc) if isinstance(auc, dict) else auc!r}")
    if not isinstance(preconditions, dict):
        raise TypeError(f"preconditions must be a dict of description -> bool, got {type(preconditions).__name__}")
    d = check_int("digits", digits, low=0)
    a = {m: check_array(f"auc[{m!r}]", v, ndim=1, min_size=2) for m, v in auc.items()}
    tests = {m: greater(a["HIRL"], a[m]) for m in a if m != "HIRL"}
    measured = "; ".join(f"HIRL {np.mean(a['HIRL']):.{d}f} vs {m} {np.mean(a[m]):.{d}f} (p = {p:.3g})"
                         for m, (_, p) in tests.items())
    parts = {f"HIRL's AUC exceeds {m}'s (p < 0.05)": ok for m, (ok, _) in tests.items()}
    pre = {k: _flag(f"preconditions[{k!r}]", v) for k, v in preconditions.items()}
    return {"paper": SCOPED_PAPER["C14"], "measured": measured, "parts": parts, "preconditions": pre}


def acrobot_speed_and_demonstrations(curves: dict, grid, fixed: dict, *, fixed_steps: int, step_budget: int,
                                     competent, competence_level: float, level: float = 0.6,
                                     demo_count: int = 25) -> dict:
    """The rule of C8 (Acrobot: "HIRL converges 2.5x faster to 60% success; policy learning
    beats HIRL at 100000 steps only after 25 demos").

    ``curves`` maps a method (at least "HIRL" and "IRL"; every method is reported)
    to its per-seed success on the step ``grid`` (seeds, len(grid)); ``fixed`` maps a
    demonstration count to {"HIRL", "SVM (linear)", "SVM (RBF)"} -> per-seed success
    at ``fixed_steps`` steps. Speed: on each method's mean curve over seeds, the first
    grid budget with success >= ``level``; the part holds if HIRL's and IRL's are both
    finite and IRL's is at least twice HIRL's. "Policy learning beats HIRL" at a count:
    either SVM's success exceeds HIRL's (Welch one-sided p < 0.05). Parts: no SVM beats
    HIRL at any count below ``demo_count``; an SVM does at ``demo_count`` (false if that
    count was not run). Preconditions: the learner is competent (its success from the
    true reward at ``step_budget`` steps >= ``competence_level``), and HIRL's and IRL's
    mean curves reach ``level``.
    """
    from .experiments import episodes_to_reach
    from .stats import greater
    level = _level(level)
    g = check_array("grid", grid, ndim=1, min_size=1)
    if not isinstance(curves, dict) or not {"HIRL", "IRL"} <= set(curves):
        raise ValueError(f"curves must map at least 'HIRL' and 'IRL' to per-seed curves, got "
                         f"{list(curves) if isinstance(curves, dict) else curves!r}")
    reach = {}
    for m, c in curves.items():
        c = _curves(f"curves[{m!r}]", c)
        if c.shape[1] != g.size:
            raise ValueError(f"curves[{m!r}] has {c.shape[1]} checks but grid has {g.size}")
        reach[m] = episodes_to_reach(c.mean(axis=0), g, level)
    if not isinstance(fixed, dict) or not fixed:
        raise ValueError("fixed must map at least one demonstration count to per-method successes")
    svms = ("SVM (linear)", "SVM (RBF)")
    ns = sorted(fixed)
    for n in ns:
        if not isinstance(fixed[n], dict) or not {"HIRL", *svms} <= set(fixed[n]):
            raise ValueError(f"fixed[{n!r}] must map 'HIRL', 'SVM (linear)' and 'SVM (RBF)' to per-seed successes")
    e_h, e_i = reach["HIRL"], reach["IRL"]
    speed_ok = bool(np.isfinite(e_h) and np.isfinite(e_i) and e_i / e_h >= 2.0)
    speed_txt = "; ".join(f"{m} {'never' if not np.isfinite(e) else f'{int(e):,}'}" for m, e in reach.items())
    beats = {}
    for n in ns:
        h = _successes(f"fixed[{n!r}]['HIRL']", fixed[n]["HIRL"])
        tests = {m: greater(_successes(f"fixed[{n!r}][{m!r}]", fixed[n][m]), h) for m in svms}
        beats[n] = (any(ok for ok, _ in tests.values()), tests)
    low_counts = [n for n in ns if n < demo_count]
    demo_txt = "; ".join(f"{n} demos: HIRL {np.mean(fixed[n]['HIRL']):.2f}, SVM lin {np.mean(fixed[n]['SVM (linear)']):.2f} "
                         f"(p = {beats[n][1]['SVM (linear)'][1]:.3g}), SVM RBF {np.mean(fixed[n]['SVM (RBF)']):.2f} "
                         f"(p = {beats[n][1]['SVM (RBF)'][1]:.3g})" for n in ns)
    pct = f"{level * 100:.0f}%"
    parts = {f"HIRL reaches {pct} at least twice as fast as IRL (mean curves)": speed_ok,
             f"no SVM beats HIRL with {', '.join(map(str, low_counts))} demonstrations (p < 0.05)":
                 not any(beats[n][0] for n in low_counts),
             f"an SVM beats HIRL with {demo_count} demonstrations (p < 0.05)":
                 bool(beats[demo_count][0]) if demo_count in beats else False}
    pre = {f"the learner's success from the true reward at {step_budget:,} steps >= {competence_level}":
               _flag("competent", competent),
           f"HIRL's mean curve reaches {pct} within {step_budget:,} steps": bool(np.isfinite(e_h)),
           f"IRL's mean curve reaches {pct} within {step_budget:,} steps": bool(np.isfinite(e_i))}
    measured = f"first mean-curve step budget at >= {pct} success: {speed_txt}. At {fixed_steps:,} steps: {demo_txt}"
    return {"paper": SCOPED_PAPER["C8"], "measured": measured, "parts": parts, "preconditions": pre}


_HIRL_LEARNS_DEFAULT = f"HIRL learns (best mean check >= {LEARNS_LEVEL:g}, default condition)"


def _kernels(name: str, svm) -> np.ndarray:
    """The better SVM of {"linear": ..., "rbf": ...}: the higher mean, the linear one on a tie."""
    if not isinstance(svm, dict) or set(svm) != {"linear", "rbf"}:
        raise ValueError(f"{name} must map 'linear' and 'rbf' to per-seed success rates, got "
                         f"{list(svm) if isinstance(svm, dict) else svm!r}")
    lin, rbf = _successes(f"{name}['linear']", svm["linear"]), _successes(f"{name}['rbf']", svm["rbf"])
    return lin if lin.mean() >= rbf.mean() else rbf


def policy_learning_and_noise(svm_by_noise: dict, hirl_early, svm_by_demos: dict, *, early: int,
                              hirl_learns) -> dict:
    """The rule of C5 (parking: "with no process noise policy learning is perfect with 5 demos;
    with a little noise it drops; it needs 40 demos to match HIRL after 250 episodes").

    ``svm_by_noise`` maps a process-noise level (0.0 among them) and ``svm_by_demos``
    a demonstration count to {"linear", "rbf"} -> the SVMs' per-seed success;
    "policy learning" is the better kernel (higher mean, linear on a tie) at each
    setting. ``hirl_early`` is HIRL's per-seed success after ``early`` episodes with
    the default demonstrations. Parts: (a) without noise policy learning's mean
    success >= 0.95; (b) at the smallest positive noise it loses at least 0.1 (Welch
    one-sided test of no-noise minus 0.1 > noisy, p < 0.05); (c) with 40 demonstrations
    policy learning is not significantly below HIRL, while with every smaller count it
    is (p < 0.05); false if 40 demonstrations were not run. Precondition: HIRL learns
    in the default condition (``hirl_learns``, the chapter's measurement).
    """
    from .stats import format_ci, greater, mean_ci

    if not isinstance(svm_by_noise, dict) or 0.0 not in svm_by_noise or not any(z > 0 for z in svm_by_noise):
        raise ValueError("svm_by_noise must hold noise 0.0 and at least one positive noise level, got "
                         f"{list(svm_by_noise) if isinstance(svm_by_noise, dict) else svm_by_noise!r}")
    if not isinstance(svm_by_demos, dict) or not svm_by_demos:
        raise ValueError("svm_by_demos must map at least one demonstration count to the SVMs' successes")
    h = _successes("hirl_early", hirl_early)
    z1 = min(z for z in svm_by_noise if z > 0)
    before, after = _kernels("svm_by_noise[0.0]", svm_by_noise[0.0]), _kernels(f"svm_by_noise[{z1}]", svm_by_noise[z1])
    ok_drop, p_drop = greater(before - 0.1, after)
    counts = sorted(svm_by_demos)
    svm_n = {n: _kernels(f"svm_by_demos[{n}]", svm_by_demos[n]) for n in counts}
    ok_40 = not greater(h, svm_n[40])[0] if 40 in svm_n else False
    below = {n: greater(h, svm_n[n]) for n in counts if n < 40}
    both = lambda d: f"linear {np.mean(d['linear']):.3f}, RBF {np.mean(d['rbf']):.3f}"  # noqa: E731
    measured = (f"policy learning {format_ci(mean_ci(before))} without noise ({both(svm_by_noise[0.0])}), "
                f"{format_ci(mean_ci(after))} at noise {z1} ({both(svm_by_noise[z1])}; drop of 0.1 or more: "
                f"p = {p_drop:.3g}); "
                f"HIRL after {early} episodes {format_ci(mean_ci(h))}; policy learning with "
                + ", ".join(f"{n} demos {np.mean(svm_n[n]):.3f}" for n in counts))
    parts = {"without noise policy learning succeeds >= 0.95": float(before.mean()) >= 0.95,
             f"a little noise ({z1}) costs policy learning >= 0.1 (p < 0.05)": ok_drop,
             "policy learning matches HIRL only with 40 demonstrations":
                 ok_40 and all(ok for ok, _ in below.values())}
    pre = {_HIRL_LEARNS_DEFAULT: _flag("hirl_learns", hirl_learns)}
    return {"paper": SCOPED_PAPER["C5"], "measured": measured, "parts": parts, "preconditions": pre}


def segmentation_helps_small_gaps(by_gap: dict, *, hirl_learns, competent) -> dict:
    """The rule of C6 (parking: "segmentation helps most when the obstacle gap is small").

    ``by_gap`` maps a gap between the parked cars [m] to {"HIRL", "RL"} -> per-seed
    success at the end of the budget; at least two gaps. Parts: (a) at the smallest gap
    HIRL beats RL (Welch one-sided p < 0.05); (b) HIRL's advantage (difference of mean
    success) is larger at the smallest gap than at the largest. Preconditions: HIRL
    learns in the default condition, and the learner learns the task from the true
    reward at this budget (``competent``: the success-only learner's mean >= 0.8).
    """
    from .stats import greater

    if not isinstance(by_gap, dict) or len(by_gap) < 2:
        raise ValueError(f"by_gap must map at least two gaps to HIRL's and RL's successes, got {by_gap!r}")
    gaps = sorted(by_gap)
    runs = {}
    for g in gaps:
        if not isinstance(by_gap[g], dict) or not {"HIRL", "RL"} <= set(by_gap[g]):
            raise ValueError(f"by_gap[{g}] must map 'HIRL' and 'RL' to per-seed successes")
        runs[g] = {m: _successes(f"by_gap[{g}][{m!r}]", by_gap[g][m]) for m in ("HIRL", "RL")}
    g_lo, g_hi = gaps[0], gaps[-1]
    adv = {g: float(runs[g]["HIRL"].mean() - runs[g]["RL"].mean()) for g in gaps}
    ok, p = greater(runs[g_lo]["HIRL"], runs[g_lo]["RL"])
    measured = ("HIRL minus RL mean success at " + ", ".join(f"gap {g} m: {adv[g]:+.3f}" for g in gaps)
                + f"; HIRL > RL at {g_lo} m: p = {p:.3g}")
    parts = {"HIRL beats RL at the smallest gap (p < 0.05)": ok,
             "HIRL's advantage is larger at the smallest gap than at the largest": adv[g_lo] > adv[g_hi]}
    pre = {_HIRL_LEARNS_DEFAULT: _flag("hirl_learns", hirl_learns),
           "the learner learns from the true reward at this budget (mean >= 0.8)": _flag("competent", competent)}
    return {"paper": SCOPED_PAPER["C6"], "measured": measured, "parts": parts, "preconditions": pre}


# --- the grid worlds' and pinball's rules (C10-C13, C15) -------------------------------------
# Each takes the per-seed numbers the rule reads and returns record_claim's paper, measured,
# parts and preconditions; a chapter appends to "measured" what its pipeline shows.

def _samples(name: str, x) -> np.ndarray:
    a = check_array(name, x, ndim=1)
    if a.size < 2:
        raise ValueError(f"{name} needs at least two seeds (an interval), got {a.size}")
    return a


def _above(x: np.ndarray, level: float) -> bool:
    return float(mean_ci(x).low) > level


def sequential_task_learned(rl_max, hirl_max, oracle_max, hirl_auc, krl_auc, *, optimum: float) -> dict:
    """C10 on 2D-MP-1 (two goals, each worth 1, so a Max below 1.5 never collects both):
    RL's Max interval lies below 1.5, HIRL's above, and HIRL's AUC exceeds K-RL's (Welch
    one-sided p < 0.05). Precondition: the Oracle's Max interval lies above 1.5."""
    rl, hirl, oracle = (_samples(n, x) for n, x in (("rl_max", rl_max), ("hirl_max", hirl_max),
                                                    ("oracle_max", oracle_max)))
    h_auc, k_auc = _samples("hirl_auc", hirl_auc), _samples("krl_auc", krl_auc)
    ci = {"RL": mean_ci(rl), "HIRL": mean_ci(hirl)}
    faster, p = greater(h_auc, k_auc)
    measured = (f"Max: RL {format_ci(ci['RL'])}, HIRL {format_ci(ci['HIRL'])}, optimum {optimum:.3f}; "
                f"AUC: HIRL {format_ci(mean_ci(h_auc), 1)} vs K-RL {format_ci(mean_ci(k_auc), 1)} "
                f"(Welch one-sided p = {p:.3g})")
    return {"paper": SCOPED_PAPER["C10"], "measured": measured,
            "parts": {"RL's Max interval lies below 1.5 (never both goals)": float(ci["RL"].high) < 1.5,
                      "HIRL's Max interval lies above 1.5 (both goals in order)": float(ci["HIRL"].low) > 1.5,
                      "HIRL's AUC exceeds K-RL's (p < 0.05)": faster},
            "preconditions": {"the Oracle learns the task (its Max interval lies above 1.5)": _above(oracle, 1.5)}}


def irl_best_hirl_slower(auc: dict, *, irl_learns) -> dict:
    """C11 on the Maze: IRL's mean AUC is the highest of ``auc`` (method -> per-seed AUC, RL,
    IRL, TSC+Endpoints and HIRL), and HIRL converges slower (HIRL's mean AUC over IRL's
    below 1; the paper's "60% slower" would be about 0.4). Precondition: IRL learns."""
    need = ("RL", "IRL", "TSC+Endpoints", "HIRL")
    if set(auc) != set(need):
        raise ValueError(f"auc must hold exactly {need}, got {sorted(auc)}")
    a = {m: _samples(f"auc[{m!r}]", auc[m]) for m in auc}
    irl = np.mean(a["IRL"])
    ratio = np.mean(a["HIRL"]) / irl if irl > 0 else float("nan")
    txt = {m: format_ci(mean_ci(a[m]), 1) for m in ("IRL", "HIRL", "RL", "TSC+Endpoints")}
    return {"paper": SCOPED_PAPER["C11"],
            "measured": (f"AUC: IRL {txt['IRL']}, HIRL {txt['HIRL']}, RL {txt['RL']}, "
                         f"TSC+Endpoints {txt['TSC+Endpoints']}; HIRL / IRL = {ratio:.2f}"),
            "parts": {"IRL's mean AUC is the highest of RL, IRL, TSC+Endpoints, HIRL":
                      all(irl >= np.mean(a[m]) for m in need if m != "IRL"),
                      "HIRL converges slower than IRL (AUC ratio below 1)": bool(ratio < 1)},
            "preconditions": {"IRL learns the task (Max interval above 0.5)": _flag("irl_learns", irl_learns)}}


def near_sliding_window(hirl_auc, window_auc, *, window_learns) -> dict:
    """C12 on Two-Rooms: HIRL's mean AUC is at least 93% of the sliding window's ("within 7%
    of its convergence rate"). Precondition: the sliding window learns the task."""
    h, w = _samples("hirl_auc", hirl_auc), _samples("window_auc", window_auc)
    ratio = np.mean(h) / np.mean(w) if np.mean(w) > 0 else float("nan")
    return {"paper": SCOPED_PAPER["C12"],
            "measured": (f"AUC: HIRL {format_ci(mean_ci(h), 1)}, sliding window {format_ci(mean_ci(w), 1)}; "
                         f"ratio {ratio:.2f}"),
            "parts": {"HIRL's mean AUC is at least 93% of the sliding window's": bool(ratio >= 0.93)},
            "preconditions": {"the sliding window learns the task (Max interval above 1.5)":
                              _flag("window_learns", window_learns)}}


def near_known_segmentation(hirl_max, oracle_max, *, oracle_learns: dict) -> dict:
    """C15 in one domain: HIRL's mean Max is at least 90% of the Oracle's (the same IRL with
    the true goals as sub-goals). ``oracle_learns``: the precondition, its wording -> whether
    the Oracle learns the task."""
    h, o = _samples("hirl_max", hirl_max), _samples("oracle_max", oracle_max)
    ratio = np.mean(h) / np.mean(o)
    return {"paper": SCOPED_PAPER["C15"],
            "measured": (f"mean Max HIRL / Oracle = {ratio:.3f} (HIRL {format_ci(mean_ci(h))}, "
                         f"Oracle {format_ci(mean_ci(o))})"),
            "parts": {"HIRL's mean Max is at least 90% of the known segmentation's": ratio >= 0.9},
            "preconditions": {k: _flag("oracle_learns", v) for k, v in oracle_learns.items()}}


def over_segments(fraction, chance, auc: dict, *, tolerance: int, competent, competence_level: float) -> dict:
    """C13 on pinball. ``fraction``/``chance``: per replication, the fraction of TSC's
    transitions within ``tolerance`` steps of a collision, and that fraction for transitions
    at random times; ``auc``: method -> per-seed AUC of RL, IRL, TSC+Endpoints and HIRL.
    Parts: most transitions fall at collisions (the fraction's interval lies above 0.5);
    more often than chance (the difference's interval lies above 0); HIRL's AUC is below
    that of at least one alternative (Welch one-sided p < 0.05). Precondition: the
    success-reward learner is competent (mean final success >= ``competence_level``)."""
    f, c = _samples("fraction", fraction), _samples("chance", chance)
    if f.shape != c.shape:
        raise ValueError(f"fraction and chance need one value per replication each, got {f.size} and {c.size}")
    a = {m: _samples(f"auc[{m!r}]", auc[m]) for m in ("RL", "IRL", "TSC+Endpoints", "HIRL")}
    frac_ci, diff_ci = mean_ci(f), mean_ci(f - c)
    tests = {m: greater(a[m], a["HIRL"]) for m in ["RL", "IRL", "TSC+Endpoints"]}
    measured = (f"fraction of TSC transitions within {tolerance} steps of a collision {format_ci(frac_ci)} "
                f"(chance {format_ci(mean_ci(c))}, difference {format_ci(diff_ci)}); "
                f"AUC: HIRL {np.mean(a['HIRL']):.2f} vs " +
                ", ".join(f"{m} {np.mean(a[m]):.2f} (p = {p:.3g})" for m, (_, p) in tests.items()))
    return {"paper": SCOPED_PAPER["C13"], "measured": measured,
            "parts": {"most learned transitions coincide with collisions (fraction with CI > 0.5)": bool(frac_ci.low > 0.5),
                      "transitions coincide with collisions more often than chance (difference with CI > 0)":
                          bool(diff_ci.low > 0),
                      "HIRL's AUC is below that of at least one alternative (Welch one-sided p < 0.05)":
                          any(ok for ok, _ in tests.values())},
            "preconditions": {f"the success-reward learner's mean final success >= {competence_level}":
                              _flag("competent", competent)}}


def robust_to_pose_noise(unperturbed, start_perturbed, obstacle_perturbed, *, sigma: float, hirl_best) -> dict:
    """C7 on parking: HIRL's mean success loses at most 0.1 with the start pose perturbed by
    ``sigma``, and at most 0.1 with the obstacles' poses perturbed by ``sigma`` (per-replication
    success rates, unperturbed and perturbed). Precondition: HIRL learns (``hirl_best``, the
    mean over replications of each one's best success, reaches 0.1)."""
    h0, hi, ho = (float(_successes(n, x).mean()) for n, x in (("unperturbed", unperturbed),
                                                              ("start_perturbed", start_perturbed),
                                                              ("obstacle_perturbed", obstacle_perturbed)))
    return {"paper": SCOPED_PAPER["C7"],
            "measured": f"HIRL success {h0:.3f} unperturbed, {hi:.3f} with start-pose sigma {sigma} m, "
                        f"{ho:.3f} with obstacle-pose sigma {sigma} m",
            "parts": {"start-pose noise costs HIRL at most 0.1": h0 - hi <= 0.1,
                      "obstacle-pose noise costs HIRL at most 0.1": h0 - ho <= 0.1},
            "preconditions": {"HIRL's best success >= 0.1": float(hirl_best) >= 0.1}}
