import numpy as np
import pytest

from hirl.claims import fewer_demonstrations


def _seeds(mean, n=10, spread=0.02):
    return mean + spread * np.linspace(-1, 1, n)


def test_hirl_with_fewer_demonstrations_holds_both_parts():
    hirl = {2: _seeds(0.3), 5: _seeds(0.7), 20: _seeds(0.9)}
    svm = {2: _seeds(0.1), 5: _seeds(0.2), 20: _seeds(0.6)}
    parts, text = fewer_demonstrations(hirl, svm, n_ref=5, level=0.5)
    assert list(parts.values()) == [True, True]
    assert "HIRL 5, policy learning 20" in text


def test_policy_learning_as_good_fails_both_parts():
    hirl = {5: _seeds(0.0, spread=0.0), 25: _seeds(0.0, spread=0.0)}
    svm = {5: _seeds(0.9), 25: _seeds(0.95)}
    parts, text = fewer_demonstrations(hirl, svm, n_ref=5)
    assert list(parts.values()) == [False, False]
    assert "HIRL never, policy learning 5" in text
    # reaching the level at the same count is not "fewer"
    parts, _ = fewer_demonstrations({5: _seeds(0.6)}, {5: _seeds(0.6)}, n_ref=5)
    assert list(parts.values()) == [False, False]


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="same, non-empty"):
        fewer_demonstrations({5: _seeds(0.5)}, {10: _seeds(0.5)})
    with pytest.raises(ValueError, match="n_ref = 3"):
        fewer_demonstrations({5: _seeds(0.5)}, {5: _seeds(0.5)}, n_ref=3)
    with pytest.raises(ValueError, match="level"):
        fewer_demonstrations({5: _seeds(0.5)}, {5: _seeds(0.5)}, level=0.0)


def test_a_failed_precondition_makes_the_verdict_inconclusive(tmp_path, monkeypatch):
    from hirl.claims import record_claim, verdict
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    assert verdict([True, True], [True]) == "reproduced"
    assert verdict([True, True], [True, False]) == "inconclusive"
    assert verdict([False], [False]) == "inconclusive"
    e = record_claim("C7", "pose", "p", "m", {"robust": True}, "ch",
                     preconditions={"HIRL's best success >= 0.1": False, "RL learns": True})
    assert e["verdict"] == "inconclusive"
    assert e["inconclusive_because"] == ["HIRL's best success >= 0.1"]
    e = record_claim("C7", "pose", "p", "m", {"robust": True}, "ch", preconditions={"HIRL learns": True})
    assert e["verdict"] == "reproduced" and e["inconclusive_because"] == []


def test_record_claim_names_bad_parts_and_preconditions(tmp_path, monkeypatch):
    from hirl.claims import record_claim
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    with pytest.raises(ValueError, match="parts"):
        record_claim("C7", "pose", "p", "m", {}, "ch")
    with pytest.raises(TypeError, match="preconditions"):
        record_claim("C7", "pose", "p", "m", {"a": True}, "ch", preconditions=[True])


# --- the rules of C1-C4, C8 and C14 (hirl.claims) ------------------------------------

from hirl.claims import (CLAIMS, SCOPED_PAPER, acrobot_speed_and_demonstrations, at_episode,  # noqa: E402
                         fewer_steps_to_60, fewer_steps_to_80, highest_auc, steps_to,
                         success_after_1250_episodes, success_after_2000_episodes)


def test_steps_to_takes_the_first_check_reaching_the_level_and_inf_if_never():
    curve = [[0.0, 0.5, 0.9, 0.7], [0.0, 0.8, 0.9, 1.0], [0.1, 0.2, 0.3, 0.79]]
    steps = [[100, 200, 300, 400], [150, 250, 350, 450], [100, 200, 300, 400]]
    out = steps_to(curve, steps, 0.8)
    assert out.tolist() == [300.0, 250.0, np.inf]   # the level itself counts as reached (>=)
    assert steps_to(curve, steps, 0.0).tolist() == [100.0, 150.0, 100.0]


def test_at_episode_reads_the_first_check_at_or_after_and_the_last_check_past_the_end():
    curve = [[0.1, 0.4, 0.9], [0.2, 0.6, 0.7]]
    episodes = [[500, 1250, 1800], [600, 1200, 1300]]
    values, at = at_episode(curve, episodes, 1250)
    assert values.tolist() == [0.4, 0.7] and at.tolist() == [1250, 1300]
    values, at = at_episode(curve, episodes, 10_000)       # beyond every check: the last one
    assert values.tolist() == [0.9, 0.7] and at.tolist() == [1800, 1300]
    values, at = at_episode(curve, episodes, 0)
    assert values.tolist() == [0.1, 0.2] and at.tolist() == [500, 600]


def test_steps_to_and_at_episode_refuse_bad_curves():
    with pytest.raises(ValueError, match="rectangular"):
        steps_to([[0.1, 0.9], [0.5]], [[1, 2], [1]], 0.8)
    with pytest.raises(ValueError, match="NaN"):
        steps_to([[0.1, np.nan]], [[1, 2]], 0.8)
    with pytest.raises(ValueError, match="check_steps has shape"):
        steps_to([[0.1, 0.9]], [[1, 2, 3]], 0.8)
    with pytest.raises(ValueError, match="non-decreasing"):
        at_episode([[0.1, 0.9]], [[20, 10]], 15)
    with pytest.raises(ValueError, match="level"):
        steps_to([[0.1, 0.9]], [[1, 2]], 1.5)
    with pytest.raises(ValueError, match="episode"):
        at_episode([[0.1, 0.9]], [[1, 2]], np.nan)
    with pytest.raises(ValueError, match="<= 1"):
        steps_to([[0.1, 2.0]], [[1, 2]], 0.8)       # a success rate above 1 is not one


def _reaching(step_at: list, level=0.9, steps_total=10_000):
    """Per-seed curves with two checks: 0 at step 1, then ``level`` at ``step_at[i]``
    (inf = never: the curve stays at 0.3, learning but never reaching 0.6)."""
    curve, steps = [], []
    for s in step_at:
        if np.isinf(s):
            curve.append([0.0, 0.3]); steps.append([1, steps_total])
        else:
            curve.append([0.0, level]); steps.append([1, s])
    return np.array(curve), np.array(steps)


def test_c1_holds_at_068_of_irl_and_fails_at_070():
    i_c, i_s = _reaching([1000] * 4)
    for hirl_steps, ok in ((670, True), (680, True), (700, False)):
        h_c, h_s = _reaching([hirl_steps] * 4)
        r = fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)
        assert list(r["parts"].values()) == [True, ok], hirl_steps
        assert all(r["preconditions"].values())
    assert r["paper"] == SCOPED_PAPER["C1"] == CLAIMS["C1"].removeprefix("Parking FO: ")
    assert r["measured"] == "median steps to 80%: HIRL 700, IRL 1000; HIRL reached it in 4/4 seeds"


def test_c1_part_a_needs_half_the_seeds_and_a_half_that_never_reaches_makes_the_median_infinite():
    i_c, i_s = _reaching([1000] * 4)
    h_c, h_s = _reaching([100, np.inf, np.inf, np.inf])          # 1 of 4 seeds
    r = fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)
    assert list(r["parts"].values()) == [False, False]
    assert "HIRL never (median)" in r["measured"] and "1/4 seeds" in r["measured"]
    h_c, h_s = _reaching([100, 100, np.inf, np.inf])             # exactly half: (a) holds, median inf
    assert list(fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)["parts"].values()) == [True, False]
    h_c, h_s = _reaching([np.inf] * 4)                            # neither reaches: not "faster"
    i_c, i_s = _reaching([np.inf] * 4)
    assert list(fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)["parts"].values()) == [False, False]


def test_c1_an_irl_that_never_reaches_80_counts_as_slower_but_one_that_never_learns_is_inconclusive(
        tmp_path, monkeypatch):
    from hirl.claims import record_claim
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    h_c, h_s = _reaching([500] * 4)
    i_c, i_s = _reaching([np.inf] * 4)                 # IRL learns (0.3) but never parks 80%
    r = fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)
    assert list(r["parts"].values()) == [True, True] and all(r["preconditions"].values())
    i_c[:] = 0.0                                        # IRL never learns at all
    r = fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)
    assert r["preconditions"]["IRL learns (best mean check >= 0.1)"] is False
    e = record_claim("C1", "RC(FO)", **r, chapter="parking")
    assert e["verdict"] == "inconclusive" and e["inconclusive_because"] == ["IRL learns (best mean check >= 0.1)"]
    i_c[:, 1] = 0.1                                     # a best mean check of exactly 0.1 is learning
    assert fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)["preconditions"]["IRL learns (best mean check >= 0.1)"]
    r = fewer_steps_to_80(h_c, h_s, i_c + 0.5, i_s, competent=False)
    assert r["preconditions"]["the declared learner is competent (success-only FO final mean >= 0.8)"] is False


def test_c2_holds_when_irl_needs_twice_hirls_steps_and_fails_below():
    h_c, h_s = _reaching([500] * 3, level=0.6)
    for irl_steps, ok in ((1000, True), (950, False)):
        i_c, i_s = _reaching([irl_steps] * 3, level=0.6)
        r = fewer_steps_to_60(h_c, h_s, i_c, i_s, competent=True)
        assert list(r["parts"].values()) == [True, ok], irl_steps
    assert r["measured"].startswith("median steps to 60%: HIRL 500, IRL 950")
    assert r["paper"] == CLAIMS["C2"].removeprefix("Parking FO: ")


def test_steps_rules_refuse_mismatched_seeds_and_a_non_boolean_competence():
    h_c, h_s = _reaching([500] * 3)
    i_c, i_s = _reaching([1000] * 4)
    with pytest.raises(ValueError, match="same seeds"):
        fewer_steps_to_80(h_c, h_s, i_c, i_s, competent=True)
    with pytest.raises(TypeError, match="competent"):
        fewer_steps_to_60(h_c, h_s, h_c, h_s, competent=0.9)


def _at_1250(values, episodes=(500, 1000, 1300, 2000)):
    """Curves whose check right after 1250 episodes (the third) holds ``values[i]``."""
    v = np.asarray(values, dtype=float)
    curve = np.column_stack([np.zeros_like(v), 0.5 * v, v, np.full_like(v, 0.99)])
    return curve, np.tile(episodes, (v.size, 1))


def test_c3_reads_the_check_after_1250_episodes_and_applies_each_threshold():
    # means chosen to be exact in binary floating point, so the thresholds are met exactly
    h_c, h_e = _at_1250([0.75, 0.85] * 4)
    i_c, i_e = _at_1250([0.55, 0.65] * 4)
    r = success_after_1250_episodes(h_c, h_e, i_c, i_e, {"linear": [0.25, 0.35] * 4, "rbf": [0.1, 0.2] * 4},
                                    competent=True)
    assert list(r["parts"].values()) == [True, True, True]   # HIRL 0.80 >= 0.8; SVM 0.30 <= 0.3
    assert "HIRL's seeds at 1300 on average" in r["measured"] and "better SVM 0.300" in r["measured"]
    r = success_after_1250_episodes(h_c, h_e, i_c, i_e, {"linear": [0.31] * 8, "rbf": [0.0] * 8},
                                    competent=True)
    assert list(r["parts"].values()) == [True, True, False]  # the better kernel (0.31) is compared
    h_c, h_e = _at_1250([0.77, 0.79, 0.81])
    r = success_after_1250_episodes(h_c, h_e, h_c, h_e, {"linear": [0.1, 0.1, 0.1]}, competent=True)
    assert list(r["parts"].values()) == [False, False, True]  # 0.79 < 0.8, and HIRL = IRL is not ">"
    assert r["paper"] == SCOPED_PAPER["C3"]


def test_c3_refuses_bad_svm_results():
    h_c, h_e = _at_1250([0.8, 0.9])
    with pytest.raises(ValueError, match="svm"):
        success_after_1250_episodes(h_c, h_e, h_c, h_e, {}, competent=True)
    with pytest.raises(ValueError, match="NaN"):
        success_after_1250_episodes(h_c, h_e, h_c, h_e, {"rbf": [0.1, np.nan]}, competent=True)


def test_c4_fails_part_d_when_irls_mean_curve_reaches_08():
    ep = (500, 1500, 2100, 3000)
    h_c, h_e = _at_1250([0.85, 0.87], episodes=ep)
    rl = np.full((2, 4), 0.05)
    irl = np.array([[0.0, 0.7, 0.78, 0.79], [0.0, 0.7, 0.8, 0.79]])   # mean curve peaks at 0.79
    svm = {"linear": [0.05, 0.05], "rbf": [0.0, 0.0]}
    r = success_after_2000_episodes(h_c, h_e, rl, h_e, irl, svm, competent=True)
    assert list(r["parts"].values()) == [True, True, True, True]
    assert "IRL's best mean check 0.790" in r["measured"]
    irl[0, 2] = 0.82                                                   # mean 0.81 at the third check
    r = success_after_2000_episodes(h_c, h_e, rl, h_e, irl, svm, competent=True)
    assert list(r["parts"].values()) == [True, True, True, False]
    irl[:, 2] = 0.8                                                    # reaching 0.8 exactly is reaching it
    r = success_after_2000_episodes(h_c, h_e, rl, h_e, irl, svm, competent=True)
    assert list(r["parts"].values()) == [True, True, True, False]
    r = success_after_2000_episodes(h_c, h_e, rl + 0.05, h_e, irl, {"linear": [0.1, 0.1]}, competent=True)
    assert list(r["parts"].values()) == [True, False, False, False]   # RL 0.1 and SVM 0.1 are not < 0.1
    assert list(r["preconditions"]) == ["the declared learner is competent (success-only FO final mean >= 0.8)",
                                        "HIRL learns in PO (best mean check >= 0.1)"]
    assert r["paper"].endswith("IRL fails to reach the accuracy")


def test_c14_one_part_per_baseline_and_a_tie_is_not_a_win():
    auc = {"HIRL": [10.0, 11.0, 12.0], "RL": [1.0, 2.0, 3.0], "IRL": [10.0, 11.0, 12.0]}
    r = highest_auc(auc, {"HIRL learns": True})
    assert r["parts"] == {"HIRL's AUC exceeds RL's (p < 0.05)": True, "HIRL's AUC exceeds IRL's (p < 0.05)": False}
    assert r["measured"].startswith("HIRL 11.00 vs RL 2.00 (p = ")
    assert r["preconditions"] == {"HIRL learns": True}
    with pytest.raises(ValueError, match="'HIRL'"):
        highest_auc({"RL": [1.0, 2.0]}, {})
    with pytest.raises(TypeError, match="preconditions"):
        highest_auc(auc, {"HIRL learns": "yes"})


def _acrobot(hirl_at=2, irl_at=4, svm={5: 0.2, 10: 0.3, 25: 0.9}, n=4):
    """Curves on a 10-point grid (1000 .. 10000 steps) that jump to 0.7 at index ``*_at``
    (None = never), and fixed-budget successes: HIRL 0.5, each SVM ``svm[count]``."""
    grid = np.arange(1000, 10_001, 1000)
    curve = lambda at: np.tile(np.where(np.arange(10) >= (10 if at is None else at), 0.7, 0.2), (n, 1))  # noqa: E731
    spread = 0.01 * np.arange(n)
    fixed = {k: {"HIRL": 0.5 + spread, "SVM (linear)": v + spread, "SVM (RBF)": 0.0 * spread} for k, v in svm.items()}
    return {"IRL": curve(irl_at), "HIRL": curve(hirl_at)}, grid, fixed


def test_c8_speed_holds_at_twice_and_demonstrations_need_an_svm_win_only_at_25():
    kw = dict(fixed_steps=100_000, step_budget=10_000, competent=True, competence_level=0.9)
    r = acrobot_speed_and_demonstrations(*_acrobot(hirl_at=2, irl_at=5), **kw)   # 3000 vs 6000 steps
    assert list(r["parts"].values()) == [True, True, True] and all(r["preconditions"].values())
    assert list(r["parts"])[1] == "no SVM beats HIRL with 5, 10 demonstrations (p < 0.05)"
    assert r["measured"].startswith("first mean-curve step budget at >= 60% success: IRL 6,000; HIRL 3,000. "
                                    "At 100,000 steps: 5 demos: HIRL 0.52")
    r = acrobot_speed_and_demonstrations(*_acrobot(hirl_at=2, irl_at=4), **kw)   # 3000 vs 5000: 1.67x
    assert list(r["parts"].values())[0] is False
    r = acrobot_speed_and_demonstrations(*_acrobot(svm={5: 0.2, 10: 0.9, 25: 0.9}), **kw)
    assert list(r["parts"].values())[1:] == [False, True]          # an SVM wins already at 10
    r = acrobot_speed_and_demonstrations(*_acrobot(svm={5: 0.2, 10: 0.3}), **kw)
    assert list(r["parts"].values())[1:] == [True, False]          # 25 demonstrations were not run
    r = acrobot_speed_and_demonstrations(*_acrobot(irl_at=None), **kw)
    assert list(r["parts"].values())[0] is False
    assert r["preconditions"]["IRL's mean curve reaches 60% within 10,000 steps"] is False
    assert "IRL never" in r["measured"] and r["paper"] == SCOPED_PAPER["C8"]


def test_c8_refuses_bad_input():
    curves, grid, fixed = _acrobot()
    kw = dict(fixed_steps=100_000, step_budget=10_000, competent=True, competence_level=0.9)
    with pytest.raises(ValueError, match="'HIRL' and 'IRL'"):
        acrobot_speed_and_demonstrations({"HIRL": curves["HIRL"]}, grid, fixed, **kw)
    with pytest.raises(ValueError, match="grid has 9"):
        acrobot_speed_and_demonstrations(curves, grid[:-1], fixed, **kw)
    with pytest.raises(ValueError, match="SVM"):
        acrobot_speed_and_demonstrations(curves, grid, {5: {"HIRL": [0.5, 0.6]}}, **kw)
    fixed[5]["HIRL"] = np.array([0.5, np.nan, 0.5, 0.5])
    with pytest.raises(ValueError, match="NaN"):
        acrobot_speed_and_demonstrations(curves, grid, fixed, **kw)


def test_record_claim_takes_the_paper_text_from_claims_by_default(tmp_path, monkeypatch):
    from hirl.claims import record_claim
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    e = record_claim("C9", "all", measured="m", parts={"a": True}, chapter="ch")
    assert e["paper"] == CLAIMS["C9"]


def _svms(lin, rbf, n=6):
    spread = 0.01 * np.linspace(-1, 1, n)
    return {"linear": lin + spread, "rbf": rbf + spread}


def test_c5_each_part_on_both_sides():
    from hirl.claims import policy_learning_and_noise
    hirl = 0.9 + 0.01 * np.linspace(-1, 1, 6)
    noise = {0.0: _svms(0.96, 0.5), 0.05: _svms(0.7, 0.6), 0.1: _svms(0.99, 0.99)}   # 0.05 is "a little"
    demos = {5: _svms(0.5, 0.6), 20: _svms(0.7, 0.1), 40: _svms(0.9, 0.3)}
    r = policy_learning_and_noise(noise, hirl, demos, early=250, hirl_learns=True)
    assert list(r["parts"].values()) == [True, True, True]
    assert "a little noise (0.05) costs" in list(r["parts"])[1]
    assert "with 5 demos 0.600, 20 demos 0.700, 40 demos 0.900" in r["measured"]   # the better kernel
    assert r["preconditions"] == {"HIRL learns (best mean check >= 0.1, default condition)": True}
    noise[0.0] = _svms(0.94, 0.5)                        # not "perfect"
    noise[0.05] = _svms(0.86, 0.6)                       # loses only 0.08
    demos[20] = _svms(0.9, 0.1)                          # matches HIRL already with 20
    r = policy_learning_and_noise(noise, hirl, demos, early=250, hirl_learns=True)
    assert list(r["parts"].values()) == [False, False, False]
    del demos[40]                                        # 40 not run: (c) cannot hold
    demos[20] = _svms(0.7, 0.1)
    assert list(policy_learning_and_noise(noise, hirl, demos, early=250, hirl_learns=True)["parts"].values())[2] is False
    with pytest.raises(ValueError, match="noise 0.0"):
        policy_learning_and_noise({0.05: _svms(0.5, 0.5)}, hirl, demos, early=250, hirl_learns=True)
    with pytest.raises(ValueError, match="'linear' and 'rbf'"):
        policy_learning_and_noise({0.0: {"linear": [0.5, 0.6]}, 0.1: _svms(0.5, 0.5)}, hirl, demos, early=250,
                                  hirl_learns=True)


def test_c6_needs_a_significant_win_at_the_smallest_gap_and_a_larger_advantage_there():
    from hirl.claims import segmentation_helps_small_gaps
    s = 0.01 * np.linspace(-1, 1, 6)
    by_gap = {1.0: {"HIRL": 0.9 + s, "RL": 0.8 + s}, 0.6: {"HIRL": 0.8 + s, "RL": 0.4 + s}}
    r = segmentation_helps_small_gaps(by_gap, hirl_learns=True, competent=True)
    assert list(r["parts"].values()) == [True, True]
    assert r["measured"].startswith("HIRL minus RL mean success at gap 0.6 m: +0.400, gap 1.0 m: +0.100")
    by_gap[1.0]["RL"] = 0.4 + s                          # advantage 0.5 at the widest gap > 0.4
    assert list(segmentation_helps_small_gaps(by_gap, hirl_learns=True, competent=True)["parts"].values()) == [True, False]
    by_gap[0.6]["RL"] = 0.8 + s                          # no win at the smallest gap
    assert list(segmentation_helps_small_gaps(by_gap, hirl_learns=True, competent=True)["parts"].values()) == [False, False]
    r = segmentation_helps_small_gaps(by_gap, hirl_learns=True, competent=False)
    assert r["preconditions"]["the learner learns from the true reward at this budget (mean >= 0.8)"] is False
    with pytest.raises(ValueError, match="at least two gaps"):
        segmentation_helps_small_gaps({0.6: by_gap[0.6]}, hirl_learns=True, competent=True)
    with pytest.raises(ValueError, match="'HIRL' and 'RL'"):
        segmentation_helps_small_gaps({0.6: {"HIRL": s + 0.5}, 1.0: by_gap[1.0]}, hirl_learns=True, competent=True)


def test_highest_auc_digits_set_the_measured_text_only():
    auc = {"HIRL": [10.0, 12.0, 11.0], "RL": [1.0, 2.0, 3.0]}
    one, two = highest_auc(auc, {}, digits=1), highest_auc(auc, {})
    assert one["measured"].startswith("HIRL 11.0 vs RL 2.0 (p = ")
    assert two["measured"].startswith("HIRL 11.00 vs RL 2.00 (p = ")
    assert one["parts"] == two["parts"]
    with pytest.raises(ValueError, match="digits"):
        highest_auc(auc, {}, digits=-1)


def test_every_scoped_paper_text_belongs_to_a_claim_of_the_ledger():
    # one place for the paper's words: each scoped text names a claim of CLAIMS (and, where a
    # claim has a figure in several domains, the domain after a slash)
    for key, text in SCOPED_PAPER.items():
        claim, _, scope = key.partition("/")
        assert claim in CLAIMS, key
        assert scope in ("", "acrobot", "parking"), key
        assert isinstance(text, str) and text and text == text.strip(), key


def test_the_grid_and_pinball_rules_put_each_threshold_on_both_sides():
    from hirl.claims import (irl_best_hirl_slower, near_known_segmentation, near_sliding_window, over_segments,
                             sequential_task_learned)

    two = np.array([1.9, 2.0, 1.95])        # both goals collected
    one = np.array([1.0, 0.9, 1.1])         # never both
    ev = sequential_task_learned(one, two, two, [5.0, 6.0, 5.5], [1.0, 2.0, 1.5], optimum=2.0)
    assert list(ev["parts"].values()) == [True, True, True] and list(ev["preconditions"].values()) == [True]
    assert ev["paper"] == SCOPED_PAPER["C10"]
    ev = sequential_task_learned(two, one, one, [1.0, 2.0, 1.5], [5.0, 6.0, 5.5], optimum=2.0)
    assert list(ev["parts"].values()) == [False, False, False] and list(ev["preconditions"].values()) == [False]

    auc = {"RL": [1.0, 1.2], "IRL": [10.0, 10.0], "TSC+Endpoints": [3.0, 3.0], "HIRL": [4.0, 4.2]}
    ev = irl_best_hirl_slower(auc, irl_learns=True)
    assert list(ev["parts"].values()) == [True, True] and "HIRL / IRL = 0.41" in ev["measured"]
    ev = irl_best_hirl_slower({**auc, "HIRL": [11.0, 11.0]}, irl_learns=False)
    assert list(ev["parts"].values()) == [False, False] and list(ev["preconditions"].values()) == [False]
    with pytest.raises(ValueError, match="auc must hold exactly"):
        irl_best_hirl_slower({"IRL": [1.0, 2.0]}, irl_learns=True)

    # 93% of the window's AUC is the line: 9.3 passes, 9.2 does not
    assert list(near_sliding_window([9.3, 9.3], [10.0, 10.0], window_learns=True)["parts"].values()) == [True]
    assert list(near_sliding_window([9.2, 9.2], [10.0, 10.0], window_learns=True)["parts"].values()) == [False]
    # 90% of the Oracle's Max is the line
    pre = {"the Oracle learns the task": True}
    assert list(near_known_segmentation([1.8, 1.8], [2.0, 2.0], oracle_learns=pre)["parts"].values()) == [True]
    assert list(near_known_segmentation([1.7, 1.8], [2.0, 2.0], oracle_learns=pre)["parts"].values()) == [False]
    with pytest.raises(TypeError, match="oracle_learns must be a boolean"):
        near_known_segmentation([1.8, 1.8], [2.0, 2.0], oracle_learns={"x": "yes"})

    aucs = {"RL": [1.0, 1.1, 1.2], "IRL": [9.0, 9.5, 9.2], "TSC+Endpoints": [2.0, 2.1, 2.2], "HIRL": [3.0, 3.1, 3.3]}
    ev = over_segments([0.8, 0.9, 0.85], [0.3, 0.35, 0.3], aucs, tolerance=2, competent=True, competence_level=0.5)
    assert list(ev["parts"].values()) == [True, True, True]
    ev = over_segments([0.3, 0.4, 0.35], [0.35, 0.45, 0.3], {**aucs, "HIRL": [20.0, 21.0, 22.0]}, tolerance=2,
                       competent=True, competence_level=0.5)
    assert list(ev["parts"].values()) == [False, False, False]
    with pytest.raises(ValueError, match="one value per replication"):
        over_segments([0.8, 0.9, 0.85], [0.3, 0.35], aucs, tolerance=2, competent=True, competence_level=0.5)
    with pytest.raises(ValueError, match="at least two seeds"):
        near_sliding_window([1.0], [1.0], window_learns=True)


def test_c7_costs_at_most_a_tenth_of_success_under_each_perturbation():
    from hirl.claims import robust_to_pose_noise

    base = [0.9, 0.8, 1.0]
    ev = robust_to_pose_noise(base, [0.85, 0.75, 0.95], [0.75, 0.7, 0.9], sigma=0.05, hirl_best=0.95)
    assert list(ev["parts"].values()) == [True, False]       # 0.9 -> 0.85 costs 0.05, 0.9 -> 0.783 costs 0.117
    assert ev["paper"] == SCOPED_PAPER["C7"] and "0.850 with start-pose sigma 0.05 m" in ev["measured"]
    assert list(robust_to_pose_noise(base, base, base, sigma=0.05, hirl_best=0.05)["preconditions"].values()) == [False]
    with pytest.raises(ValueError, match="start_perturbed"):
        robust_to_pose_noise(base, [1.5, 0.5, 0.5], base, sigma=0.05, hirl_best=1.0)
