"""The motion planning chapter's tables, figures and verdicts (hirl.book.motion_planning):
the rule of choice against a brute-force search, the tables and verdict rules on
written-out experiment results, and the diagnosis against direct calls of the methods."""

from __future__ import annotations

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl import methods as M  # noqa: E402
from hirl.book import motion_planning as P  # noqa: E402
from hirl.experiments import (RULES_HEADER, SNAPPING_HEADER, ExperimentResult, planned_path,  # noqa: E402
                              planned_success)
from hirl.stats import format_ci, mean_ci  # noqa: E402

NAN = float("nan")


# --- the rule of choice ----------------------------------------------------------------

def rule_row(domain, rule, ends, ok, planned, optimum=2.0, **kw):
    row = dict(domain=domain, rule=rule, ends=ends, goals_in_order=ok, advance_at_goals=0.5, demos_complete=1.0,
               planned=planned, planned_ci_low=planned - 0.1, planned_ci_high=planned + 0.1, optimum=optimum,
               median_region_cells=3.0, path_stalls=0.0, path_skips=0.0, n_seeds=10)
    row.update(kw)
    return [row[h] for h in RULES_HEADER]


def rule_rows(table):
    """table: (rule, ends) -> [(goals in order, planned)] per domain of P.RULE_DOMAINS."""
    return [rule_row(d, rule, ends, ok, pl) for (rule, ends), per in table.items()
            for d, (ok, pl) in zip(P.RULE_DOMAINS, per)]


TABLE = {
    ("turn actions", "absorbing"): [(0.9, 1.0), (0.8, 1.2), (1.0, 0.6)],     # eligible, mean ratio 0.4667
    ("zalpha+turns", "zero"): [(1.0, 1.6), (1.0, 1.0), (0.9, 0.2)],          # eligible, 0.4667 - 0.0333
    ("most turns", "absorbing"): [(0.5, 2.0), (1.0, 2.0), (1.0, 2.0)],       # the best ratio, not eligible
    ("true goals", "absorbing"): [(1.0, 2.0), (1.0, 2.0), (1.0, 2.0)],       # a reference, never chosen
    ("turns", "zero"): [(0.8, 0.0), (0.8, 0.1), (0.8, 0.1)],
}


def test_rule_of_choice_is_the_best_eligible_learned_pair_by_brute_force():
    rows = rule_rows(TABLE)
    got = P.rule_of_choice(rows, in_order_at=0.8)
    # brute force: every learned pair, eligible on every domain, scored by mean planned / optimum
    scores = {}
    for pair, per in TABLE.items():
        if pair[0] != "true goals":
            scores[pair] = np.mean([pl / 2.0 for _, pl in per]) if all(ok >= 0.8 for ok, _ in per) else -np.inf
    ranked = sorted(scores, key=scores.get, reverse=True)
    assert (got["chosen"], got["second"]) == (ranked[0], ranked[1]) == (("turn actions", "absorbing"),
                                                                        ("zalpha+turns", "zero"))
    assert got["score"][("most turns", "absorbing")] == -np.inf
    assert got["values"]["chosen_margin"] == pytest.approx(scores[ranked[0]] - scores[ranked[1]])
    assert got["values"]["chosen_rule"] == "'turn actions' with ends 'absorbing'"
    # the package's default is REGION_RULES[0] with AUGMENTED_ENDS
    default = (M.REGION_RULES[0], M.AUGMENTED_ENDS)
    assert got["values"]["chosen_is_default"] == ("is" if got["chosen"] == default else "is NOT")
    # a stricter threshold leaves "turns" out and changes nothing above it
    assert P.rule_of_choice(rows, in_order_at=0.85)["score"][("turns", "zero")] == -np.inf


def test_rule_of_choice_refuses_rows_of_the_true_goals_alone():
    with pytest.raises(ValueError, match="learned rule"):
        P.rule_of_choice(rule_rows({("true goals", "zero"): [(1.0, 1.0)] * 3}), 0.8)


def full_rule_table():
    rules = ["zalpha+turns", "zalpha+transitions", "turns", "most turns", "turn actions", "true goals"]
    rows = []
    for (i, d), (j, rule), ends in itertools.product(enumerate(P.RULE_DOMAINS), enumerate(rules),
                                                     ("zero", "absorbing")):
        # every number names its row: domain i, rule j, ends (0 zero, 1 absorbing)
        code = 100 * i + 10 * j + (ends == "absorbing")
        planned = NAN if rule == "turns" and ends == "zero" else float(code)
        rows.append(rule_row(d, rule, ends, ok=code, planned=planned, advance_at_goals=code + 0.5,
                             path_skips=code + 0.25, median_region_cells=code + 0.75))
    return rows


def test_region_rule_values_read_each_number_from_its_own_row():
    v = P.region_rule_values(full_rule_table())
    assert v["dev_ok_2DMP2_zalpha_transitions"] == 110                      # domain 1, rule 1, zero
    assert v["dev_oracle_abs_TwoRooms"] == 251                              # domain 2, true goals, absorbing
    assert v["dev_adv_big_2DMP1"] == 1.5 and v["dev_skips_big_2DMP1"] == 1.25
    assert v["dev_turns_cells_2DMP2"] == 121.75
    assert v["dev_pairs_abs_TwoRooms"] == 241 and v["dev_most_ok_2DMP1"] == 30
    assert v["n_rules_fitted"] == 6             # "turns" has a fitted row (absorbing) beside its NaN one


def test_region_rules_frame_says_not_fitted_instead_of_nan():
    frame = P.region_rules_frame(full_rule_table())
    assert frame.loc[("2D-MP-1", "turns", "zero"), "planned"] == "not fitted"
    assert frame.loc[("2D-MP-1", "turns", "absorbing"), "planned"] == "21.00 [20.90, 21.10]"
    assert "optimum" not in frame.columns and "stalls" in frame.columns


# --- the held-out tables and the verdicts, on written-out results ----------------------

def result(domain="2D-MP-1", maxes=None, planned=None, ok=(True, True, False), sizes=None, optimum=1.9,
           n_evals=4):
    """An ExperimentResult whose curves reach ``maxes[method]`` (one per seed) at the last check."""
    maxes = maxes or {}
    n = len(ok)
    curves, info = {}, {}
    for k, m in enumerate(M.METHODS):
        top = np.asarray(maxes.get(m, [0.1 * k] * n), float)
        curves[m] = np.outer(top, np.linspace(0.25, 1.0, n_evals))
        info[m] = [{"planned_success": p} for p in (planned or {}).get(m, [0.5] * n)]
    sizes = sizes or [[3, 5, 1]] * n
    demos = [{"goals_in_order": g, "region_sizes": s} for g, s in zip(ok, sizes)]
    return ExperimentResult(domain, curves, np.arange(1, n_evals + 1) * 10, np.arange(100, 100 + n), optimum,
                            info, demos)


def test_subgoal_tables_take_the_median_region_without_the_end_cell():
    res = result(sizes=[[3, 5, 1], [7, 1], [1]])
    t = P.subgoal_tables({"2D-MP-1": res})
    assert [r[:3] for r in t.rows["2D-MP-1"]] == [[100, True, 3], [101, True, 2], [102, False, 1]]
    assert t.values == {"goals_frac_2dmp1": 2 / 3, "goals_n_2dmp1": 2, "region_median_2dmp1": 5.0}
    assert list(t.frame.index) == [("2D-MP-1", 100), ("2D-MP-1", 101), ("2D-MP-1", 102)]


def test_planned_tables_put_the_optimum_first_and_quote_each_methods_mean():
    res = result(planned={"HIRL": [0.2, 0.4, 0.9], "Oracle": [1.0, 1.0, 1.0]})
    t = P.planned_tables({"2D-MP-2": res})
    rows = t.rows["2D-MP-2"]
    assert rows[0][0] == "true reward (world state)" and rows[0][1] == 1.9
    assert [r[0] for r in rows[1:]] == M.METHODS
    assert t.values["planned_HIRL_2DMP2"] == pytest.approx(0.5) and t.values["planned_Oracle_2DMP2"] == 1.0
    assert "planned_TSC_Endpoints_2DMP2" in t.values
    assert t.frame.loc["true reward (world state)", ("2D-MP-2", "Max")] == ""


def test_metrics_frame_lists_the_methods_in_the_packages_order():
    res = result(maxes={"HIRL": [1.0, 2.0, 3.0]})
    frame = P.metrics_frame({"2D-MP-1": res})
    assert list(frame.index) == M.METHODS
    assert frame.loc["HIRL", ("Max", "2D-MP-1")] == format_ci(mean_ci([1.0, 2.0, 3.0]))
    assert frame.loc["HIRL", ("AUC", "2D-MP-1")] == format_ci(mean_ci(res.auc("HIRL")), 1)


def test_c10_needs_rl_below_and_hirl_above_one_and_a_half_goals_and_the_oracle_learning():
    good = {"RL": [0.9, 1.0, 1.1], "HIRL": [1.8, 1.9, 1.85], "K-RL": [0.5, 0.6, 0.55], "Oracle": [1.9, 1.9, 1.88]}
    ev = P.c10_evidence(result(maxes=good))
    assert list(ev["parts"].values()) == [True, True, True]
    assert list(ev["preconditions"].values()) == [True]
    assert "; links: regions hold every goal in order in 0.7 of seeds" in ev["measured"]
    # RL sometimes collecting both goals: its interval reaches above 1.5
    bad = P.c10_evidence(result(maxes={**good, "RL": [1.0, 1.9, 1.9], "Oracle": [0.1, 1.9, 1.0]}))
    assert list(bad["parts"].values()) == [False, True, True]
    assert list(bad["preconditions"].values()) == [False]


def test_c15_is_the_ratio_of_mean_maxes_at_least_nine_tenths():
    for hirl, holds in (([0.9, 0.9, 0.9], True), ([0.89, 0.9, 0.9], False)):
        res = result(maxes={"HIRL": hirl, "Oracle": [1.0, 1.0, 1.0]})
        assert P.max_ratio(res) == pytest.approx(np.mean(hirl))
        ev = P.c15_evidence(res, n_goals=1)
        assert list(ev["parts"].values()) == [holds]
        assert list(ev["preconditions"].values()) == [True]       # 1.0 > 1 - 0.5
        assert list(P.c15_evidence(res, n_goals=2)["preconditions"].values()) == [False]


def test_c14_precondition_is_one_of_the_four_methods_learning():
    nobody = result(maxes={m: [1.0, 1.1, 1.2] for m in ("HIRL", "RL", "IRL", "TSC+Endpoints")})
    assert list(P.c14_evidence(nobody, n_goals=2)["preconditions"].values()) == [False]
    irl = result(maxes={"HIRL": [1.0, 1.1, 1.2], "IRL": [2.0, 2.0, 2.0]})
    ev = P.c14_evidence(irl, n_goals=2)
    assert list(ev["preconditions"].values()) == [True]
    assert set(ev["parts"]) == {f"HIRL's AUC exceeds {m}'s (p < 0.05)" for m in ("RL", "IRL", "TSC+Endpoints")}


def test_snapping_table_reruns_hirl_snapped_on_the_same_seeds(monkeypatch):
    calls = []

    def fake_run(task, methods, seeds, settings):
        calls.append((task, methods, list(seeds), settings))
        return result(task.domain, maxes={"HIRL": [2.0, 2.0, 2.0]}, planned={"HIRL": [1.0, 1.0, 1.0]},
                      ok=(True, True, True))

    monkeypatch.setattr(P, "run_experiment", fake_run)
    regions = {d: result(d) for d in P.DOMAINS}
    rows, values, frame = P.snapping_table(regions, n_seeds=3, n_demos=5, settings=None, first_seed=100,
                                           demo_epsilon=0.3, n_jobs=1)
    assert [(t.domain, m, t.subgoals, s, st.n_demos, st.planned) for t, m, s, st in calls] == [
        (d, ["HIRL"], "snapped", [100, 101, 102], 5, True) for d in P.DOMAINS]
    assert [r[:2] for r in rows] == [[d, mode] for d in P.DOMAINS for mode in ("regions", "snapped")]
    assert len(rows[0]) == len(SNAPPING_HEADER)
    assert values["snap_ok_2DMP1_regions"] == pytest.approx(2 / 3) and values["snap_max_2DMP2_snapped"] == 2.0
    assert frame.loc[("2D-MP-1", "snapped"), "HIRL Max"] == "2.00 [2.00, 2.00]"


def test_plot_learning_curves_draws_each_shown_method_and_the_optimum():
    results = {d: result(d, optimum=1.5 + k) for k, d in enumerate(P.DOMAINS)}
    fig, axes = plt.subplots(1, 2)
    P.plot_learning_curves(axes, results, ["HIRL", "RL"])
    for ax, res in zip(axes, results.values()):
        lines = ax.get_lines()
        assert [ln.get_label() for ln in lines] == ["HIRL", "RL", "optimum"]
        np.testing.assert_allclose(lines[0].get_ydata(), res.curves["HIRL"].mean(axis=0))
        assert lines[-1].get_ydata()[0] == res.optimum
    plt.close(fig)


# --- the diagnosis and Fig. 2, against direct calls ------------------------------------

def test_region_diagnosis_follows_the_planned_episode_of_hirls_reward():
    panel = ("zalpha+turns", "absorbing")
    d = P.region_diagnosis(5, 0.3, seed=0, panels=[panel])
    (p,) = d["panels"]
    model, env = d["model"], d["env"]
    # the same pipeline called directly
    from hirl.domains.gridworld.expert import grid_demonstrations

    demos = grid_demonstrations(env, 5, epsilon=0.3, rng=np.random.SeedSequence([0, 1]), model=model)
    tsc, _ = M.learned_subgoals(demos, random_state=0)
    R = M.grid_subgoal_regions(model, demos, tsc, rule=panel[0])
    prob = M.hirl_problem(model, demos, R, ends=panel[1])
    path = planned_path(prob)
    np.testing.assert_array_equal(p["regions"], R)
    row = d["table"]["zalpha+turns absorbing"]
    assert row["planned"] == planned_success(prob) == d["values"]["diag_planned_zalpha_turns_absorbing"]
    assert row["steps"] == len(path) - 1 == len(p["cells"]) - 1
    assert row["k"] == len(R) and row["final_level"] == p["level"][-1] == d["values"]["diag_level_zalpha_turns_absorbing"]
    assert np.all(np.diff(p["level"]) >= 0)               # the learned progress never goes back
    assert np.abs(np.diff(p["cells"], axis=0)).sum(axis=1).max() <= 1     # one grid move a step
    assert row["contains"] == bool(M.goals_in_order(model, R, env.goals))


def test_domain_example_q_functions_have_one_block_per_progress_value():
    ex = P.domain_example(5, 0.3, seed=100, episodes=20)
    n = ex["model"].n_cells
    assert ex["q_rl"].shape == (n, 4)
    assert ex["q_hirl"].shape == ((len(ex["regions"]) + 1) * n, 4)   # the plot's blocks of n rows
    assert ex["values"]["n_subgoals_seed0"] == len(ex["regions"])
    assert ex["values"]["demo_len"] == format_ci(mean_ci(ex["demos"].lengths), 1)


def test_region_rule_values_name_a_missing_row():
    rows = [r for r in full_rule_table() if r[1] != "most turns"]
    with pytest.raises(ValueError, match="no row for 2D-MP-1, rule 'most turns', ends 'absorbing'"):
        P.region_rule_values(rows)


# --- the verdicts together -------------------------------------------------------------------

def test_verdict_evidence_is_c10_then_c14_and_c15_per_domain_against_its_own_number_of_goals():
    results = {"2D-MP-1": result("2D-MP-1", maxes={"HIRL": [1.8, 1.9, 1.85], "Oracle": [1.9, 1.9, 1.88]}),
               "2D-MP-2": result("2D-MP-2", maxes={"HIRL": [2.0, 2.2, 2.1], "Oracle": [2.0, 2.1, 2.2]})}
    ev = P.verdict_evidence(results)
    assert [(cid, scope) for cid, scope, _ in ev] == [("C10", "2D-MP-1"), ("C14", "2D-MP-1"), ("C14", "2D-MP-2"),
                                                      ("C15", "2D-MP-1"), ("C15", "2D-MP-2")]
    # 2D-MP-1 has two goals, 2D-MP-2 three: "learns the task" is a Max interval above 1.5 and 2.5
    assert [list(e["preconditions"])[0].endswith(t) for (_, _, e), t in
            zip(ev[3:], ["(Max interval above 1.5)", "(Max interval above 2.5)"])] == [True, True]
    # the Oracle's Max interval on 2D-MP-2 lies above 1.5 but not above 2.5
    assert [list(e["preconditions"].values()) for _, _, e in ev[3:]] == [[True], [False]]
    assert ev[0][2]["paper"].startswith("RL fails in the passage")
    assert ev[3][2]["parts"] == {"HIRL's mean Max is at least 90% of the known segmentation's":
                                 np.mean([1.8, 1.9, 1.85]) / np.mean([1.9, 1.9, 1.88]) >= 0.9}


def test_verdict_values_name_each_verdict_by_claim_and_domain_and_quote_hirl_against_the_oracle():
    results = {d: result(d, maxes={"HIRL": [1.0, 1.2, 1.4], "Oracle": [2.0, 2.0, 2.0]}) for d in P.DOMAINS}
    claims = [{"id": "C10", "scope": "2D-MP-1", "verdict": "partly", "measured": "m10"},
              {"id": "C14", "scope": "2D-MP-2", "verdict": "reproduced", "measured": "m14"},
              {"id": "C15", "scope": "2D-MP-1", "verdict": "not reproduced", "measured": "m15"}]
    v = P.verdict_values(claims, results)
    assert (v["c10_verdict"], v["c10_measured"]) == ("partly", "m10")
    assert v["c14_verdict_2DMP2"] == "reproduced" and v["c15_verdict_2DMP1"] == "not reproduced"
    assert "c14_verdict_2DMP1" not in v                       # only what was recorded
    assert v["c15_ratio_2DMP1"] == pytest.approx(1.2 / 2.0) and v["c15_ratio_2DMP2"] == pytest.approx(0.6)
    assert v["oracle_max_2DMP2"] == format_ci(mean_ci([2.0, 2.0, 2.0]))
    assert v["hirl_max_2DMP1"] == format_ci(mean_ci([1.0, 1.2, 1.4]))
