"""hirl.book.acrobot: the acrobot chapter's tables and verdicts, on small written-out cases.

The chapter's expensive steps (model estimates, IRL fits, learning in the simulator) are
replaced by written-out curves and experiment records, so each test asserts what the
chapter reads off the returned data against an independent computation: the curves on
the step grid by a loop over the checks, Max/AUC by direct reductions, the verdicts'
inputs by the rule functions of hirl.claims called by hand.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from hirl import continuous as HC
from hirl.book import acrobot as P
from hirl.claims import acrobot_speed_and_demonstrations, fewer_demonstrations, highest_auc
from hirl.domains.acrobot.env import acrobot_domain
from hirl.stats import format_ci, mean_ci

LEARNED = ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL"]
METHODS = LEARNED + ["SVM (linear)", "SVM (RBF)"]


# --- the step grid -------------------------------------------------------------------------------------

def test_step_grid_indexes_the_fixed_budget_and_refuses_one_off_the_grid():
    g = P.step_grid(5_000, 150_000, 100_000)
    assert g.steps[0] == 5_000 and g.steps[-1] == 150_000 and g.steps.size == 30
    assert g.steps[g.k_fixed] == 100_000
    for fixed in (102_000, 155_000):
        with pytest.raises(ValueError, match="fixed_steps"):
            P.step_grid(5_000, 150_000, fixed)


def brute_force_on_grid(curve, steps, grid):
    """The last check taken within each budget, 0 before the first check."""
    out = []
    for b in grid:
        within = [y for y, s in zip(curve, steps) if s <= b]
        out.append(within[-1] if within else 0.0)
    return out


def test_step_curves_read_the_last_check_within_each_budget_and_zero_before_the_first():
    curves = np.array([[0.1, 0.5, 0.9], [0.3, 0.2, 0.4]])
    steps = np.array([[700, 1200, 2600], [400, 1000, 1000]])
    grid = np.array([500, 1000, 1500, 3000])
    got = P.step_curves(curves, steps, grid)
    for c, s, row in zip(curves, steps, got):
        assert row.tolist() == brute_force_on_grid(c, s, grid)
    assert got[0, 0] == 0.0 and got[1, 1] == 0.4   # two checks at 1000 steps: the later one counts


def fake_run(min_last_step=3000):
    grid = P.step_grid(500, 2000, 1000)
    rng = np.random.default_rng(0)
    curves = {m: rng.uniform(size=(4, 5)) for m in LEARNED}
    steps = {m: np.cumsum(np.full((4, 5), min_last_step // 5), axis=1) for m in LEARNED}
    final = {m: rng.uniform(size=4) for m in METHODS if m.startswith("SVM")}
    return grid, SimpleNamespace(curves=curves, steps=steps, final=final)


def test_step_curves_read_a_steps_budget_check_at_its_budget_and_refuse_one_taken_early():
    # a steps-budget learner checks on reaching each budget, its episode completed: the
    # check is read at the budget it was scheduled at, not at the steps it happened to reach
    curves = np.array([[0.1, 0.5, 0.9], [0.3, 0.2, 0.4]])
    steps = np.array([[1040, 2003, 3990], [1000, 2500, 3000]])
    budgets = np.array([1000, 2000, 3000])
    grid = np.array([500, 1000, 2000, 3000])
    got = P.step_curves(curves, steps, grid, budgets)
    for c, row in zip(curves, got):
        assert row.tolist() == brute_force_on_grid(c, budgets, grid)
    assert got[0].tolist() == [0.0, 0.1, 0.5, 0.9]   # read at the budgets, though taken past them
    # without budgets the first run's checks (1040, 2003, 3990 steps) would be read one budget late
    assert P.step_curves(curves, steps, grid)[0].tolist() == [0.0, 0.0, 0.1, 0.5]
    early = steps.copy()
    early[1, 2] = 2990   # ran out of episodes before its last budget
    with pytest.raises(ValueError, match="run 1 was checked at 2,990 steps, before its budget of 3,000"):
        P.step_curves(curves, early, grid, budgets)
    with pytest.raises(ValueError, match=r"must be \(n, 2\) for 2 check budgets"):
        P.step_curves(curves, steps, grid, budgets[:2])


def test_on_step_curves_repeat_a_cloned_policy_and_refuse_a_run_short_of_the_budget():
    grid, res = fake_run()
    learner = SimpleNamespace(check_budgets=lambda: np.arange(1, 6) * 600)   # the fake runs check every 600 steps
    on = P.on_step_curves(res, METHODS, grid, learner)
    assert list(on) == METHODS
    for m in LEARNED:
        for i in range(4):
            assert on[m][i].tolist() == brute_force_on_grid(res.curves[m][i], res.steps[m][i], grid.steps)
    for m in ("SVM (linear)", "SVM (RBF)"):
        assert on[m].shape == (4, grid.steps.size) and np.all(on[m] == res.final[m][:, None])
    _, short = fake_run(min_last_step=1500)
    with pytest.raises(ValueError, match="before its budget"):
        P.on_step_curves(short, METHODS, grid, learner)


def test_curve_rows_are_the_mean_interval_at_each_budget():
    grid = P.step_grid(500, 2000, 1000)
    curves = np.random.default_rng(1).uniform(size=(6, 4))
    rows = P.curve_rows(grid, curves)
    assert [r[0] for r in rows] == [500, 1000, 1500, 2000]
    for k, r in enumerate(rows):
        c = mean_ci(curves[:, k])
        assert r[1:] == [float(c.mean), float(c.low), float(c.high)]


# --- the tables on a written-out experiment ----------------------------------------------------------------

def experiment(hirl_final=0.5, n=6):
    rng = np.random.default_rng(2)
    grid = P.step_grid(500, 2000, 1000)
    on_steps = {m: np.clip(rng.uniform(size=(n, grid.steps.size)) * (hirl_final * 2 if m == "HIRL" else 1), 0, 1)
                for m in METHODS}
    planned = {m: np.linspace(0.3, 0.9, n) for m in LEARNED}
    ret = {"learned_return": [1.0, 5.0, 2.0, 7.0, 0.5, 3.0], "planned_return": [2.0, 4.0, 2.0, 6.0, 1.0, 1.0],
           "learned_at_start": [0.5] * n, "planned_at_start": [0.1] * n}
    info = {m: [{"returns": {k: v[i] for k, v in ret.items()}} for i in range(n)] for m in METHODS}
    res = SimpleNamespace(planned=planned, info=info, seeds=np.arange(100, 100 + n), demos=[])
    return grid, on_steps, res, ret


def test_table1_is_max_and_auc_on_the_step_grid_beside_the_papers_row():
    grid, on_steps, res, _ = experiment()
    t = P.table1(res, on_steps, grid, METHODS)
    assert [r[0] for r in t["rows"]] == P.TABLE1_METHODS
    for r in t["rows"]:
        c = on_steps[r[0]]
        assert r[1] == format_ci(mean_ci(c.max(axis=1))) and r[2] == format_ci(mean_ci(c.sum(axis=1)), 2)
        assert tuple(r[3:]) == P.PAPER_TABLE1.get(r[0], ("", ""))
    assert t["values"]["n_grid"] == 4 and t["values"]["max_RLsuccess"] == t["rows"][-1][1]
    assert np.all(t["result"].eval_episodes == grid.steps) and t["result"].methods == METHODS


def test_planned_and_returns_tables_count_replications_as_stated():
    grid, on_steps, res, ret = experiment()
    p = P.planned_table(res, LEARNED)
    assert [r[2] for r in p["rows"]] == [int(np.sum(np.linspace(0.3, 0.9, 6) >= 0.6))] * 5
    assert p["values"]["plan_n_TSC_Endpoints"] == p["rows"][3][2]
    diag = ["RL", "IRL", "TSC+Endpoints", "HIRL"]
    r = P.reward_returns_table(res, on_steps, diag, step_budget=2000)
    learned_more = sum(a > b for a, b in zip(ret["learned_return"], ret["planned_return"]))
    assert [row[5] for row in r["rows"]] == [learned_more] * 4 == [3] * 4
    assert r["values"]["ret_n_TSC_Endpoints"] == 3
    assert r["values"]["ret_l_HIRL"] == format_ci(mean_ci(np.array(ret["learned_return"])), 1)
    assert r["rows"][0][2] == format_ci(mean_ci(on_steps["RL"][:, -1]))
    assert r["cols"][2] == "learned success at 2,000 steps"


def test_demonstration_rows_are_ordered_by_count_then_method():
    fixed = {25: {m: np.full(3, 0.25) for m in P.METHODS_B}, 5: {m: np.array([0.1, 0.2, 0.3]) for m in P.METHODS_B}}
    d = P.demonstration_rows(fixed)
    assert [(r[0], r[1]) for r in d["rows"]] == [(n, m) for n in (5, 25) for m in P.METHODS_B]
    assert d["rows"][0][2] == pytest.approx(0.2)
    assert d["values"]["b_summary"].startswith("5 demonstrations: HIRL ")


# --- the verdicts' inputs -------------------------------------------------------------------------------------

def test_c16_compares_hirl_with_the_better_svm_at_each_count():
    fixed = {5: {"HIRL": np.array([0.6, 0.7, 0.8]), "SVM (linear)": np.array([0.1, 0.2, 0.1]),
                 "SVM (RBF)": np.array([0.3, 0.3, 0.4])},
             25: {"HIRL": np.array([0.9, 0.8, 0.9]), "SVM (linear)": np.array([0.9, 1.0, 0.9]),
                  "SVM (RBF)": np.array([0.5, 0.6, 0.5])}}
    ev = P.c16_evidence(fixed, n_demos=5, fixed_steps=1000, step_budget=2000, competent=True, competence_level=0.9)
    parts, text = fewer_demonstrations({n: fixed[n]["HIRL"] for n in (5, 25)},
                                       {5: fixed[5]["SVM (RBF)"], 25: fixed[25]["SVM (linear)"]}, n_ref=5, level=0.5)
    assert ev["parts"] == parts and ev["measured"] == text
    assert list(ev["preconditions"].values()) == [True, True]
    low = {n: {m: v * 0.05 for m, v in f.items()} for n, f in fixed.items()}
    assert list(P.c16_evidence(low, n_demos=5, fixed_steps=1000, step_budget=2000, competent=False,
                               competence_level=0.9)["preconditions"].values()) == [False, False]


def test_c14_needs_hirls_reward_learned():
    grid, on_steps, res, _ = experiment()
    table = P.table1(res, on_steps, grid, METHODS)
    ev = P.c14_evidence(table, on_steps, step_budget=2000, competent=True, competence_level=0.9)
    direct = highest_auc({m: on_steps[m].sum(axis=1) for m in ["HIRL", "RL", "IRL", "TSC+Endpoints"]},
                         preconditions={"a": True, "b": True})
    assert ev["parts"] == direct["parts"]
    assert list(ev["preconditions"].values()) == [True, True]
    grid, on_steps, res, _ = experiment(hirl_final=0.01)
    ev = P.c14_evidence(P.table1(res, on_steps, grid, METHODS), on_steps, step_budget=2000, competent=True,
                        competence_level=0.9)
    assert list(ev["preconditions"].values()) == [True, False]


# --- the chapter's set-up -------------------------------------------------------------------------------------

PARAMS = dict(n_seeds=10, first_seed=100, dev_seeds=list(range(10)), fourier_order=3,
              fourier_lambda=0.9, return_episodes=10, n_demos=5, episodes=5000, eval_every_steps=10_000,
              eval_episodes=50, step_budget=150_000, fixed_steps=100_000, grid_every=10_000, discount=0.99, epsilon=0.2,
              learning_rate=0.1, noise=1.0, max_steps=1000, demo_epsilon=0.3, irl_horizon=200, samples_per_cell=64,
              planned_success_min=0.95, competence_level=0.9, tile_bins=(6, 6, 6, 6), n_tilings=8,
              demo_counts=[5, 25], svm_c_grid={"linear": (0.01, 0.1, 1.0, 10.0), "rbf": (0.01, 100.0)})


def test_parameter_values_format_the_parameters_as_the_prose_quotes_them():
    v = P.parameter_values(PARAMS)
    assert v["seed_range"] == "100-109" and v["dev_range"] == "0-9" and v["episodes"] == "5,000"
    assert v["step_budget"] == "150,000" and v["grid_every"] == "10,000" and v["planned_min"] == 0.95
    assert v["eval_every_steps"] == "10,000"
    assert v["tile_bins"] == "(6, 6, 6, 6)" and v["demo_counts"] == "5, 25"
    assert v["c_linear"] == "0.01, 0.1, 1, 10" and v["c_rbf"] == "0.01, 100"
    with pytest.raises(KeyError):
        P.parameter_values({k: x for k, x in PARAMS.items() if k != "n_tilings"})


def test_model_grid_uses_the_rules_choice_and_refuses_when_none_qualifies(monkeypatch):
    calls = []

    def rule(make_setup, candidate_bins, dev_seeds, **kw):
        calls.append(kw)
        return (4, 4, 4, 4), [["(4, 4, 4, 4)", 256, 0.97, 0.9]], kw["min_success"] <= 0.97

    monkeypatch.setattr(HC, "coarsest_planning_grid", rule)
    g = P.model_grid([(4, 4, 4, 4)], [0], samples_per_cell=64, discount=0.99, min_success=0.95, irl_horizon=200,
                     demo_epsilon=0.3)
    assert calls[0]["eval_episodes"] == 100 and "stop_at_first" not in calls[0]   # every candidate is run
    n = g["setup"].discretizer.n_cells
    assert n == 256 and g["values"] == {"bins": "(4, 4, 4, 4)", "n_cells": 256, "model_steps": 256 * 3 * 64}
    with pytest.raises(ValueError, match="no candidate grid"):
        P.model_grid([(4, 4, 4, 4)], [0], samples_per_cell=64, discount=0.99, min_success=0.99, irl_horizon=200,
                     demo_epsilon=0.3)


def test_candidates_are_fourier_tiles_and_the_tabular_ablation_on_the_development_replications():
    c = P.learner_candidates((4, 4, 4, 4), 2, 1, 0.9, [0, 1, 2, 3])
    fourier = P.fourier_name(1, 0.9)
    assert list(c) == [fourier, P.TILES, P.TABULAR] and fourier == "Fourier order 1, lambda 0.9"
    n_tab, n_tiles = c[P.TABULAR][0].n_features, c[P.TILES][0].n_features
    assert n_tab == 4 ** 4 and n_tiles % 2 == 0 and n_tiles >= 2 * n_tab   # 2 tilings of (at least) the tabular grid
    assert [lam for _, lam, _ in c.values()] == [0.9, 0.0, 0.0]
    assert all(seeds == [0, 1, 2, 3] for _, _, seeds in c.values())   # every candidate on every replication
    learner = P.make_learner(c, P.TABULAR, episodes=7, steps=500, eval_every_steps=200, eval_episodes=2,
                             epsilon=0.2, learning_rate=0.1, discount=0.99)
    assert (learner.name, learner.trace_decay, learner.episodes, learner.steps) == (P.TABULAR, 0.0, 7, 500)
    assert learner.check_budgets().tolist() == [200, 400, 500]   # linear_q_learning's schedule


def test_steps_budget_learner_checks_at_its_budgets_and_refuses_half_a_budget():
    from hirl.domains.acrobot.env import AcrobotSimulator

    c = P.learner_candidates((4, 4, 4, 4), 2, 1, 0.9, [0])
    learner = P.make_learner(c, P.TILES, episodes=400, steps=3_000, eval_every_steps=1_000, eval_episodes=2,
                             epsilon=0.2, learning_rate=0.1, discount=0.99)
    r = learner.run(acrobot_domain(AcrobotSimulator()), [3, 4], eval_seed=1, q_init=1.0)
    b = learner.check_budgets()
    assert b.tolist() == [1_000, 2_000, 3_000] and r.curve.shape == (2, 3)
    steps = HC.checked_steps(r)   # each seed's own steps at its checks: at or past the budget, within an episode
    assert np.all(steps >= b) and np.all(steps < b + 1000)
    np.testing.assert_array_equal(steps[:, -1], r.steps.sum(axis=1))
    with pytest.raises(ValueError, match="both steps and eval_every_steps"):
        P.make_learner(c, P.TILES, episodes=4, steps=3_000, eval_episodes=2)
    with pytest.raises(ValueError, match="eval_every_steps must be a positive integer"):
        P.make_learner(c, P.TILES, episodes=4, steps=3_000, eval_every_steps=0, eval_episodes=2)


def test_declared_learner_is_fourier_unless_tiles_end_higher():
    fourier = P.fourier_name(3, 0.9)
    dev = lambda f, t: {"curves": {fourier: np.array([[0.0, f[0]], [0.2, f[1]]]),   # noqa: E731
                                   P.TILES: np.array([[0.9, t[0]], [0.9, t[1]]])}}
    assert P.declared_learner(dev((1.0, 0.8), (0.9, 0.9)), fourier)["name"] == fourier   # a tie: the authors'
    d = P.declared_learner(dev((1.0, 0.6), (0.9, 0.9)), fourier)                          # 0.8 < 0.9
    assert d["name"] == P.TILES and d["values"]["declared"] == P.TILES
    assert "0.900" in d["values"]["declared_why"] and "0.800" in d["values"]["declared_why"]
    # the end of the budget decides, not the earlier checks (tiles lead at the first one)
    assert P.declared_learner(dev((0.95, 0.95), (0.9, 0.9)), fourier)["name"] == fourier


def test_untrained_policy_is_the_optimistic_start_of_any_map():
    # the untrained weights give every state the value 1 (all actions tie): for tiles all
    # weights 1, for the Fourier basis only the constant feature's
    from hirl.domains.acrobot.env import AcrobotSimulator

    c = P.learner_candidates((4, 4, 4, 4), 2, 2, 0.9, [0])
    dom = acrobot_domain(AcrobotSimulator())
    for name in (P.fourier_name(2, 0.9), P.TILES):
        f = c[name][0]
        w = f.initial_weights(1.0)
        X = np.random.default_rng(0).uniform(AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high,
                                             (50, 4))
        np.testing.assert_allclose(f.transform(X) @ w, 1.0, atol=1e-12)
        assert P.untrained_success(dom, f, 100, episodes=5) == 0.0   # a constant torque never swings up


def test_checked_steps_of_an_episode_budget_are_the_steps_summed_to_each_check():
    # checked_steps reads each seed's own count (check_steps); under an episode budget that is
    # the cumulative sum of the episodes' steps at every check, as it was computed before
    from hirl.domains.acrobot.env import AcrobotSimulator

    c = P.learner_candidates((4, 4, 4, 4), 2, 1, 0.9, [0])
    learner = P.make_learner(c, P.TILES, episodes=9, eval_every=3, eval_episodes=2, epsilon=0.2,
                             learning_rate=0.1, discount=0.99)
    assert learner.check_budgets() is None
    r = learner.run(acrobot_domain(AcrobotSimulator()), [3, 4], eval_seed=1, q_init=1.0)
    np.testing.assert_array_equal(HC.checked_steps(r), np.cumsum(r.steps, axis=1)[:, [2, 5, 8]])
    assert np.unique(HC.checked_steps(r)[:, -1]).size == 2   # the seeds' counts differ


# --- the verdicts together, and the figures -----------------------------------------------------------------

def test_verdict_evidence_is_each_claims_rule_on_the_chapters_data_in_order():
    grid, on_steps, res, _ = experiment()
    table = P.table1(res, on_steps, grid, METHODS)
    fixed = {5: {m: on_steps[m][:, grid.k_fixed] for m in P.METHODS_B},
             25: {m: on_steps[m][:, -1] for m in P.METHODS_B}}
    where = dict(step_budget=2000, competent=False, competence_level=0.9)
    ev = P.verdict_evidence(on_steps, grid, fixed, table, n_demos=5, fixed_steps=1000, **where)
    assert list(ev) == ["C8", "C14", "C16"]
    assert [e["figure"] for e in ev.values()] == ["fig-ac-curves", "fig-ac-curves", "fig-ac-demos-b"]
    # C8: the rule of hirl.claims called directly on the five learned methods' curves
    c8 = acrobot_speed_and_demonstrations({m: on_steps[m] for m in LEARNED}, grid.steps, fixed, fixed_steps=1000,
                                          **where)
    assert {k: v for k, v in ev["C8"].items() if k != "figure"} == c8
    # C14: the AUC is the sum of a curve's values at the step budgets
    c14 = highest_auc({m: on_steps[m].sum(axis=1) for m in ["HIRL", "RL", "IRL", "TSC+Endpoints"]},
                      preconditions={"a": False, "b": True})
    assert ev["C14"]["parts"] == c14["parts"] and ev["C14"]["measured"] == c14["measured"]
    # C16: against the better SVM at each count
    better = {n: max((fixed[n][m] for m in ["SVM (linear)", "SVM (RBF)"]), key=np.mean) for n in (5, 25)}
    parts, text = fewer_demonstrations({n: fixed[n]["HIRL"] for n in (5, 25)}, better, n_ref=5, level=0.5)
    assert ev["C16"]["parts"] == parts and ev["C16"]["measured"] == text
    # the learner's failed competence reaches every verdict as its first precondition
    assert [list(e["preconditions"].values())[0] for e in ev.values()] == [False, False, False]


def test_figure_draws_the_plot_on_one_axes_of_the_given_size_and_closes_it():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seen = []

    def plot(ax, x, *, label):
        seen.append((ax, x, label))
        ax.plot([0, 1], [x, x], label=label)

    fig = P.figure(plot, (6, 3.5), 0.25, label="HIRL")
    (ax, x, label), = seen
    assert fig.axes == [ax] and (x, label) == (0.25, "HIRL")
    assert tuple(fig.get_size_inches()) == (6, 3.5)
    assert fig.number not in plt.get_fignums()          # closed: shown only where the chapter glues it
    assert ax.get_lines()[0].get_label() == "HIRL"
