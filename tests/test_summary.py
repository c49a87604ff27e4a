"""hirl.summary: tables and the ledger are computed from result files."""

import json

import numpy as np
import pytest

from hirl import summary as S
from hirl.book import write_csv
from hirl.claims import faster_reward_convergence, mark_untested, record_claim
from hirl.experiments import ExperimentResult


def _metrics(tmp, prefix, values):
    write_csv(f"{prefix}_metrics.csv",
              ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low", "auc_ci_high", "n_seeds"],
              [[m, mx, mx - 0.1, mx + 0.1, auc, auc - 1, auc + 1, 10] for m, (mx, auc) in values.items()])


@pytest.fixture
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    return tmp_path


def test_table_reads_our_numbers_and_flags_a_missing_domain(results):
    _metrics(results, "2dmp1", {"RL": (0.8, 100.0), "IRL": (0.1, -3.0), "TSC+Endpoints": (0.9, 50.0),
                                "HIRL": (1.5, 200.0), "Oracle": (1.9, 300.0)})
    rows = S.build_table(results, S.TABLE1)
    mp1 = {r["method"]: r for r in rows if r["domain"] == "2D-MP-1"}
    assert mp1["HIRL"]["max"] == (1.5, 1.4, 1.6) and mp1["HIRL"]["auc"] == (200.0, 199.0, 201.0)
    assert mp1["HIRL"]["paper_auc"] == 514.113 and not mp1["HIRL"]["missing"]
    acro = [r for r in rows if r["domain"] == "Acrobot"]
    assert len(acro) == 4 and all(r["missing"] and r["max"] is None for r in acro)
    assert {r["method"] for r in rows} == set(S.TABLE_METHODS)   # Oracle is not a table row


def test_repeated_printed_values_are_found():
    rep = dict(S.repeated_values())
    assert {c[0] for c in rep[299.556]} == {"2D-MP-1", "RC(FO)"}
    assert {c[0] for c in rep[514.113]} == {"2D-MP-1", "RC(FO)"}
    assert 0.861 not in rep            # two methods tying in one column is plausible


def test_ledger_lists_every_claim_and_combines_scopes(results):
    record_claim("C14", "2D-MP-1", "p", "m", {"a": True, "b": True}, "ch")
    record_claim("C14", "2D-MP-2", "p", "m", {"a": True, "b": False}, "ch")
    record_claim("C11", "Maze", "p", "m", {"a": False}, "ch")
    record_claim("C12", "Two-Rooms", "p", "m", {"a": True}, "ch")
    assert set(mark_untested()) == {f"C{i}" for i in range(1, 17)} - {"C11", "C12", "C14"}
    rows = S.ledger(results / "claims.json")
    assert [r["id"] for r in rows] == [f"C{i}" for i in range(1, 17)]
    v = {r["id"]: r["verdict"] for r in rows}
    assert v["C14"] == "partly" and v["C11"] == "not reproduced" and v["C12"] == "reproduced"
    assert v["C1"] == "not tested"
    assert S.scorecard(rows) == {"reproduced": 1, "partly": 1, "not reproduced": 1, "inconclusive": 0,
                                 "not tested": 13}
    # a claim recorded later replaces its placeholder
    record_claim("C1", "RC(FO)", "p", "m", {"a": True}, "ch")
    entries = json.loads((results / "claims.json").read_text())
    assert [e["verdict"] for e in entries if e["id"] == "C1"] == ["reproduced"]


def test_bad_claims_raise(results):
    with pytest.raises(ValueError, match="unknown claim"):
        record_claim("C99", "x", "p", "m", {"a": True}, "ch")
    with pytest.raises(ValueError, match="at least one checked part"):
        record_claim("C1", "x", "p", "m", {}, "ch")
    with pytest.raises(TypeError, match="measured must be a non-empty string, got None"):
        record_claim("C1", "x", parts={"a": True}, chapter="ch")
    with pytest.raises(TypeError, match="chapter must be a non-empty string"):
        record_claim("C1", "x", measured="m", parts={"a": True})
    with pytest.raises(TypeError, match="paper must be a non-empty string"):
        record_claim("C1", "x", paper="", measured="m", parts={"a": True}, chapter="ch")


def test_the_paper_text_comes_from_claims_unless_given(results):
    from hirl.claims import CLAIMS

    e = record_claim("C9", "all", measured="m", parts={"a": True}, chapter="ch")
    assert e["paper"] == e["claim"] == CLAIMS["C9"]
    e = record_claim("C9", "one", paper="the abstract's words", measured="m", parts={"a": True}, chapter="ch")
    assert (e["paper"], e["claim"]) == ("the abstract's words", CLAIMS["C9"])


# --- reward convergence (C9) ------------------------------------------------------

def _step_curves(reach_at, checks, n_seeds=10, high=1.0, low=0.0):
    """(n_seeds, n_checks) curves at ``low`` until episode ``reach_at[s]``, ``high`` from then on."""
    reach_at = np.broadcast_to(np.asarray(reach_at, dtype=float), (n_seeds,))
    return np.array([[high if e >= r else low for e in checks] for r in reach_at])


def _seeds_json(prefix, curves, checks, optimum=1.0):
    from hirl.book import write_json
    write_json(f"{prefix}_seeds.json", {"domain": prefix, "eval_episodes": checks, "optimum": optimum,
                                        "curves": curves})


CHECKS = np.arange(10, 201, 10)


def test_write_round_trips_per_seed_curves(results):
    rng = np.random.default_rng(0)
    curves = {"IRL": rng.random((3, 5)), "HIRL": rng.random((3, 5))}
    res = ExperimentResult("D", curves, np.arange(10, 51, 10), np.arange(3), 2.5, info={"IRL": [1, 2, 3]})
    res.write("d")
    data = json.loads((results / "d_seeds.json").read_text())
    # existing keys are kept
    assert {"domain", "seeds", "optimum", "eval_episodes", "max", "auc", "info", "demonstrations",
            "curves"} <= set(data)
    assert data["eval_episodes"] == [10, 20, 30, 40, 50] and data["optimum"] == 2.5
    assert list(data["curves"]) == ["HIRL", "IRL"]          # sorted keys
    for m, c in curves.items():
        assert np.array_equal(np.array(data["curves"][m]), c)   # bit-for-bit, seed order kept
        assert np.array_equal(np.array(data["max"][m]), c.max(axis=1))
    back = S.read_seed_curves(results, "d")
    assert np.array_equal(back["curves"]["HIRL"], curves["HIRL"]) and back["optimum"] == 2.5
    text = (results / "d_seeds.json").read_text()
    res.write("d")
    assert (results / "d_seeds.json").read_text() == text


def test_speedup_six_with_a_degenerate_interval(results):
    _seeds_json("a", {"IRL": _step_curves(60, CHECKS), "HIRL": _step_curves(10, CHECKS)}, CHECKS)
    (row,) = S.reward_convergence(results, {"A": "a"})
    assert row["informative"] and row["level"] == pytest.approx(0.9)
    assert (row["irl_median"], row["hirl_median"]) == (60.0, 10.0)
    assert row["speedup"] == 6.0 and (row["ci_low"], row["ci_high"]) == (6.0, 6.0)
    v = faster_reward_convergence([row])
    assert list(v["parts"].values()) == [True, True] and v["best"]["domain"] == "A"


def test_level_is_ninety_percent_of_the_lower_best_mean_and_uses_the_optimum(results):
    # IRL plateaus at 4 (of an optimum of 10), HIRL at 8: the level is 0.9 * 4 = 3.6,
    # which HIRL passes at 20 and IRL at 100 in every seed.
    irl = _step_curves(100, CHECKS, high=4.0)
    hirl = np.where(CHECKS >= 20, 8.0, np.where(CHECKS >= 10, 3.0, 0.0)) * np.ones((10, 1))
    _seeds_json("b", {"IRL": irl, "HIRL": hirl}, CHECKS, optimum=10.0)
    (row,) = S.reward_convergence(results, {"B": "b"})
    assert row["level"] == pytest.approx(3.6) and row["threshold"] == pytest.approx(1.0)
    assert row["speedup"] == 5.0
    # with an optimum of 50, a best IRL mean of 4 is under 10% of it: not informative
    _seeds_json("b", {"IRL": irl, "HIRL": hirl}, CHECKS, optimum=50.0)
    (row,) = S.reward_convergence(results, {"B": "b"})
    assert not row["informative"] and row["speedup"] is None
    assert row["note"].startswith("IRL never learns: best mean check 4")


def test_a_domain_where_irl_never_learns_is_not_informative_and_does_not_count(results):
    _seeds_json("a", {"IRL": _step_curves(60, CHECKS), "HIRL": _step_curves(10, CHECKS)}, CHECKS)
    _seeds_json("n", {"IRL": _step_curves(60, CHECKS, high=0.05), "HIRL": _step_curves(10, CHECKS)},
                CHECKS, optimum=None)
    rows = S.reward_convergence(results, {"A": "a", "N": "n", "M": "missing"})
    n, m = rows[1], rows[2]
    assert not n["informative"] and n["threshold"] == pytest.approx(0.1)   # success rate
    assert n["note"] == "IRL never learns: best mean check 0.05 < 0.1"
    assert not m["informative"] and "no per-seed curves" in m["note"]
    v = faster_reward_convergence(rows)
    assert v["n_informative"] == 1 and all(v["parts"].values()) and all(v["preconditions"].values())
    assert "Not counted: N (IRL never learns" in v["measured"]
    # no informative domain at all: both parts fail, the text says why, and the claim is inconclusive
    v = faster_reward_convergence(rows[1:])
    assert list(v["parts"].values()) == [False, False] and "no domain is informative" in v["measured"]
    assert list(v["preconditions"].values()) == [False]
    e = record_claim("C9", "all domains", measured=v["measured"], parts=v["parts"], chapter="summary",
                     preconditions=v["preconditions"])
    assert e["verdict"] == "inconclusive"


def test_infinite_medians(results):
    # Levels are per-seed crossings of the level set by the mean: 6 IRL seeds sit at 0.9
    # from the start, 4 jump to 1 at episode 30; best mean 0.94, level 0.846, which the
    # flat seeds pass at the first check: IRL's median is 10, HIRL (20) is slower.
    irl = _step_curves([30] * 4 + [np.inf] * 6, CHECKS)
    irl[4:] = 0.9
    _seeds_json("i", {"IRL": irl, "HIRL": _step_curves(20, CHECKS)}, CHECKS)
    (row,) = S.reward_convergence(results, {"I": "i"})
    assert row["level"] == pytest.approx(0.9 * 0.94)
    assert (row["irl_median"], row["hirl_median"], row["speedup"]) == (10.0, 20.0, 0.5)
    assert row["ci_low"] == 0.5 and list(faster_reward_convergence([row])["parts"].values()) == [False, False]
    # HIRL never reaches the level in most seeds: speedup nan, interval not above 1
    hirl = _step_curves([20] * 3 + [np.inf] * 7, CHECKS)
    hirl[3:] = 0.5
    _seeds_json("h", {"IRL": _step_curves(40, CHECKS), "HIRL": hirl}, CHECKS)
    (row,) = S.reward_convergence(results, {"H": "h"})
    assert row["informative"] and row["hirl_median"] == np.inf and np.isnan(row["speedup"])
    assert np.isnan(row["ci_low"])
    v = faster_reward_convergence([row])
    assert list(v["parts"].values()) == [False, False]
    assert S.speedup(np.inf, 10.0) == np.inf and np.isnan(S.speedup(10.0, np.inf))
    assert np.isnan(S.speedup(np.inf, np.inf)) and S.speedup(30.0, 20.0) == 1.5


def test_only_irl_median_infinite_gives_an_infinite_speedup(results):
    irl = np.zeros((10, CHECKS.size))
    irl[:3, -1] = 1.0                      # 3 seeds learn at the very end: best mean 0.3
    hirl = _step_curves(10, CHECKS, high=0.5)
    _seeds_json("j", {"IRL": irl, "HIRL": hirl}, CHECKS)
    (row,) = S.reward_convergence(results, {"J": "j"})
    assert row["informative"] and row["level"] == pytest.approx(0.27)
    assert row["irl_median"] == np.inf and row["hirl_median"] == 10.0 and row["speedup"] == np.inf
    # IRL's resampled median is finite only when 5 of 10 draws hit its 3 learners
    assert row["ci_high"] == np.inf and 1 < row["ci_low"] <= 20.0
    assert all(faster_reward_convergence([row])["parts"].values())


def test_bootstrap_interval_is_deterministic_and_brackets_the_estimate(results):
    rng = np.random.default_rng(3)
    irl = _step_curves(rng.choice(CHECKS[2:], 12), CHECKS, n_seeds=12)
    hirl = _step_curves(rng.choice(CHECKS[:6], 9), CHECKS, n_seeds=9)
    _seeds_json("r", {"IRL": irl, "HIRL": hirl}, CHECKS)
    a = S.reward_convergence(results, {"R": "r"})
    b = S.reward_convergence(results, {"R": "r"})
    assert a == b
    (row,) = a
    assert row["n_irl"] == 12 and row["n_hirl"] == 9
    assert row["ci_low"] < row["speedup"] < row["ci_high"]
    # the interval belongs to the domain, not to its position in the list
    _seeds_json("a", {"IRL": _step_curves(60, CHECKS), "HIRL": _step_curves(10, CHECKS)}, CHECKS)
    (_, row2) = S.reward_convergence(results, {"A": "a", "R": "r"})
    assert row2 == row
    # the point estimate does not depend on the bootstrap's seed
    (row3,) = S.reward_convergence(results, {"R": "r"}, seed=1)
    assert row3["speedup"] == row["speedup"]
    with pytest.raises(ValueError, match="n_boot must be a positive integer"):
        S.reward_convergence(results, {"R": "r"}, n_boot=0)


def test_format_speedup():
    assert [S.format_speedup(v) for v in (6.0, np.inf, np.nan, None)] == ["6.00", "inf", "undefined", "undefined"]


def test_inconclusive_scopes_do_not_count_and_an_all_inconclusive_claim_is_inconclusive(results):
    # C7: one scope whose precondition failed, one that reproduced -> reproduced
    record_claim("C7", "pose", "p", "m", {"a": True}, "ch", preconditions={"HIRL learns": False})
    record_claim("C7", "obstacles", "p", "m", {"a": True}, "ch", preconditions={"HIRL learns": True})
    # C6: every scope inconclusive -> inconclusive, though its parts 'held'
    record_claim("C6", "gap", "p", "m", {"a": True}, "ch", preconditions={"HIRL learns": False})
    rows = {r["id"]: r for r in S.ledger(results / "claims.json")}
    assert rows["C7"]["verdict"] == "reproduced"
    assert rows["C6"]["verdict"] == "inconclusive"
    assert S.scorecard(list(rows.values()))["inconclusive"] == 1


def test_pipeline_records_round_trip_and_bad_values_are_named(results):
    S.record_pipeline("mp1", "2D-MP-1", subgoals={"mean": 0.9, "ci": [0.7, 1.0]},
                      planned_success={"HIRL": 1.8, "IRL": {"mean": 0.9, "ci": [0.8, 1.0]}},
                      competence={"learner": "tabular Q", "mean": 0.95, "ci": [0.9, 1.0]},
                      final_success=None)
    (d,) = S.read_pipelines(results)
    assert d["domain"] == "2D-MP-1" and d["planned_success"]["HIRL"] == {"mean": 1.8}
    assert d["competence"]["learner"] == "tabular Q" and d["final_success"] is None
    with pytest.raises(ValueError, match="not finite"):
        S.record_pipeline("x", "X", competence={"mean": float("nan")})
    (results / "bad_pipeline.json").write_text("{")
    with pytest.raises(ValueError, match="bad_pipeline.json"):
        S.read_pipelines(results)


def test_pipeline_breaks_at_the_first_failing_link(results):
    S.record_pipeline("a", "A", subgoals={"mean": 0.9, "ci": [0.7, 1.0]},
                      planned_success={"true": 0.8, "HIRL": {"mean": 0.05, "ci": [0.0, 0.1]}},
                      competence={"learner": "tabular Q", "mean": 0.0},
                      final_success={"HIRL": 0.0})
    S.record_pipeline("b", "B", planned_success={"HIRL": 0.5}, competence={"learner": "q", "mean": 0.7},
                      final_success={"HIRL": 0.4})
    S.record_pipeline("c", "C")
    a, b, c = S.read_pipelines(results)
    # A: sub-goals hold; HIRL's reward plans 0.05 < 0.1, so it breaks there, not at the learner
    assert [ok for _, ok in S.pipeline_links(a)] == [True, False, False, False]
    assert S.first_break(a) == "HIRL reward's planned success"
    assert S.first_break(b) == "holds"  # sub-goals unknown (None) is not a failure
    assert S.first_break(c) == "not measured"
    rows = S.pipeline_rows([a])
    assert {(r["link"], r["method"]) for r in rows} == {
        ("subgoals", ""), ("planned_success", "true"), ("planned_success", "HIRL"),
        ("competence", "tabular Q"), ("final_success", "HIRL")}
    hirl = next(r for r in rows if r["method"] == "HIRL" and r["link"] == "planned_success")
    assert (hirl["mean"], hirl["ci_low"], hirl["ci_high"]) == (0.05, 0.0, 0.1)


def test_a_domain_with_curves_on_a_step_axis_says_so(results):
    from hirl.book import write_json
    write_json("s_seeds.json", {"domain": "S", "check_steps": CHECKS * 100,
                                "curves": {"IRL": _step_curves(60, CHECKS), "HIRL": _step_curves(10, CHECKS)}})
    (row,) = S.reward_convergence(results, {"S": "s"})
    assert not row["informative"] and row["note"].startswith("per-seed curves on a step axis only")
