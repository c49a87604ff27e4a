"""hirl.book.parking: the parking chapter's tables and verdicts, on written-out learner results.

The chapter's expensive step (the estimated model, MaxEnt fits and 1M-step Q-learners) is
replaced by written-out :class:`hirl.linear_q.LinearQResult` runs, so each test asserts what
the chapter reads off them against an independent computation: the development tables
against a direct filter of the benchmark files, the competence seeds against a hand count of
the written-out episodes, Table 1 against direct reductions of the curves, and the verdicts
against the rules of :mod:`hirl.claims` called directly.
"""

import json

import numpy as np
import pandas as pd
import pytest

from hirl import claims as HCl
from hirl.book import parking as PK
from hirl.linear_q import LinearQResult
from hirl.stats import format_ci, mean_ci

METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL"]
SEEDS = np.array([100, 101, 102])


def run(curve, outcome=None, steps=None):
    curve = np.asarray(curve, dtype=float)
    n, k = curve.shape
    outcome = np.zeros((n, 4), dtype=int) if outcome is None else np.asarray(outcome)
    steps = np.full(outcome.shape, 10) if steps is None else np.asarray(steps)
    return LinearQResult(weights=np.zeros((n, 1, 1, 1)), curve=curve, eval_episodes=np.arange(1, k + 1),
                         steps=steps, outcome=outcome, check_steps=np.tile(np.arange(1, k + 1) * 10.0, (n, 1)),
                         check_episodes=np.tile(np.arange(1, k + 1) * 500.0, (n, 1)), budget="steps")


@pytest.fixture
def runs():
    rng = np.random.default_rng(5)
    out = {(o, m): run(rng.random((3, 5))) for o in ("FO", "PO") for m in METHODS}
    # success learner: seed 100 parks in its 2nd learning episode (after 20 steps), seed 101 in its
    # 4th (after 40 of 40 steps: late), seed 102 never
    out["FO", "Success"] = run([[0.1, 0.9, 0.9, 0.95, 0.9], [0.0, 0.0, 0.0, 0.2, 0.6], [0.0, 0.0, 0.0, 0.0, 0.01]],
                               outcome=[[2, 1, 0, 1], [0, 0, 2, 1], [0, 0, 0, 0]])
    out["PO", "Success"] = run(rng.random((3, 5)))
    return out


def test_learner_dev_table_is_the_declared_rows_of_the_benchmark():
    dev = pd.read_csv(PK.BENCHMARKS / "parking_learner_dev.csv")
    got = PK.learner_dev_table(0.9, 0.0, None, 100)
    fo = dev[(dev.observation == "FO") & (dev.trace_decay == 0.9) & (dev.q_init == 0.0) & dev.rate_decay.isna()]
    rows = fo[fo.keep_best == 100]
    assert len(rows) == 2
    assert got["values"]["dev_chosen_20"] == f"{rows['mean'].mean():.3f}"
    assert got["values"]["dev_final_20"] == f"{fo[fo.keep_best.isna()]['mean'].mean():.3f}"
    assert len(got["table"]) == len(dev)
    assert list(got["table"]["policy reported"]).count("K = 100") == 2
    with pytest.raises(ValueError, match="not a row"):
        PK.learner_dev_table(0.37, 0.0, None)
    with pytest.raises(ValueError, match="not a row"):
        PK.learner_dev_table(0.9, 0.0, None, 7)
    # measured, but not the rule's winner: the final-policy learner lost to the kept best
    with pytest.raises(ValueError, match="not the development measurement's best"):
        PK.learner_dev_table(0.9, 0.0, None)


def _dev_file(tmp_path, rows):
    head = ["setting", "q_init", "trace_decay", "rate_decay", "keep_best", "observation", "seeds", "mean"]
    pd.DataFrame(rows, columns=head).assign(seed_0=0.0).to_csv(tmp_path / "dev.csv", index=False)
    return tmp_path / "dev.csv"


def test_learner_dev_rule_is_the_best_twenty_seed_mean_and_a_tie_keeps_the_earlier_setting(tmp_path):
    """A written-out development file: the declared setting must have the best FO mean over both
    blocks; a setting run on one block only, however good, or a PO row cannot win; on a tie the
    earlier row (the setting declared before) stays."""
    nan = float("nan")
    rows = [["final", 0.0, 0.9, nan, nan, "FO", "0-9", 0.8], ["final", 0.0, 0.9, nan, nan, "FO", "10-19", 0.9],
            ["kept", 0.0, 0.9, nan, 50, "FO", "0-9", 0.9], ["kept", 0.0, 0.9, nan, 50, "FO", "10-19", 0.8],
            ["one block", 0.0, 0.5, nan, nan, "FO", "0-9", 1.0], ["po", 0.0, 0.9, nan, nan, "PO", "0-9", 1.0]]
    path = _dev_file(tmp_path, rows)
    assert PK.learner_dev_table(0.9, 0.0, None, None, path=path)["values"]["dev_kept"] == "0.850 with K = 50"
    with pytest.raises(ValueError, match="not the development measurement's best"):
        PK.learner_dev_table(0.9, 0.0, None, 50, path=path)
    rows[3][-1] = 0.81  # now the kept setting is better by 0.005
    path = _dev_file(tmp_path, rows)
    assert PK.learner_dev_table(0.9, 0.0, None, 50, path=path)["values"]["dev_chosen_20"] == "0.855"
    with pytest.raises(ValueError, match="not the development measurement's best"):
        PK.learner_dev_table(0.9, 0.0, None, None, path=path)


def test_reward_dev_table_refuses_an_ends_it_did_not_choose():
    dev = pd.read_csv(PK.BENCHMARKS / "parking_reward_dev.csv")
    chosen = dev.loc[dev.chosen, "candidate"].unique()[0]
    got = PK.reward_dev_table(chosen)
    assert list(got["table"].index) == list(dev.candidate.unique())
    other = next(c for c in dev.candidate.unique() if c != chosen)
    with pytest.raises(ValueError, match="not the candidate"):
        PK.reward_dev_table(other)


def test_competence_counts_each_seed_by_hand(runs):
    got = PK.competence(runs, {"Success": 0.97}, SEEDS)
    v = got["values"]
    assert got["competent"] is False                    # final mean (0.9 + 0.6 + 0.01) / 3 < 0.8
    assert got["seed_rows"] == [[100, 2, 20, 0.95, 0.9], [101, 1, 40, 0.6, 0.6], [102, 0, "never", 0.01, 0.01]]
    assert (v["comp_n_never_parked"], v["comp_n_late"], v["comp_n_best_high"], v["comp_n_high"]) == (1, 1, 1, 2)
    assert v["comp_n_zero"] == 1 and v["comp_median_first"] == "30"
    assert v["comp_early_final"] == "0.90 (1 seeds)" and v["comp_late_final"] == f"{(0.6 + 0.01) / 2:.2f} (2 seeds)"
    assert v["comp_never_high"].startswith("seed 101 (best check 0.60, 1 parked") and "seed 102" in v["comp_never_high"]
    assert got["rows"][0][:2] == ["FO", float(np.mean([0.9, 0.6, 0.01]))] and got["rows"][0][4] == 0.97


def test_competence_with_the_final_policy_learners_reads_their_greedy_checks(runs):
    """With the same learners reporting every check's greedy policy, a seed's best check is the
    best of those, the extra column is their last check, and the kept policy (the reported curve)
    is compared with it seed by seed."""
    greedy = {("FO", "Success"): run([[0.1, 1.0, 0.9, 0.95, 0.7], [0.0, 0.0, 0.0, 0.2, 0.6],
                                      [0.0, 0.3, 0.0, 0.0, 0.02]]),
              ("PO", "Success"): run([[0.5, 0.5, 0.5, 0.5, 0.4], [0.1, 0.1, 0.1, 0.1, 0.2], [0.0] * 5])}
    got = PK.competence(runs, {"Success": 0.97}, SEEDS, final_runs=greedy)
    v = got["values"]
    assert got["seed_header"] == PK.COMPETENCE_SEEDS_HEADER + ["final check, final policy (FO)"]
    assert got["seed_rows"] == [[100, 2, 20, 1.0, 0.9, 0.7], [101, 1, 40, 0.6, 0.6, 0.6],
                                [102, 0, "never", 0.3, 0.01, 0.02]]
    assert v["comp_final_policy"] == format_ci(mean_ci(np.array([0.7, 0.6, 0.02])))
    assert v["comp_po_final_policy"] == format_ci(mean_ci(np.array([0.4, 0.2, 0.0])))
    assert (v["comp_n_lifted"], v["comp_n_lowered"], v["comp_n_final_policy_high"]) == (1, 1, 0)
    assert (v["comp_n_best_high"], v["comp_n_final_high"]) == (1, 1)
    assert "seed 102 (best check 0.30" in v["comp_never_high"]
    assert got["final"]["FO"].mean == pytest.approx(np.mean([0.9, 0.6, 0.01]))  # the reported curve decides


def test_table1_rows_are_direct_reductions_of_the_curves(runs):
    svm = {(o, k): np.array([0.2, 0.4, 0.6]) for o in ("FO", "PO") for k in ("linear", "rbf")}
    got = PK.table1(runs, svm, METHODS, SEEDS)
    assert [(r[0], r[1]) for r in got["rows"]] == [(f"RC({o})", m) for o in ("FO", "PO") for m in ["Success"] + METHODS]
    c = runs["PO", "HIRL"].curve
    row = got["rows"][[r[:2] for r in got["rows"]].index(["RC(PO)", "HIRL"])]
    assert row[2:] == [format_ci(mean_ci(c.max(axis=1))), format_ci(mean_ci(c.sum(axis=1)), 2),
                       format_ci(mean_ci(c[:, -1]))]
    assert [r[0] for r in got["metrics"]["FO"]] == METHODS and got["metrics"]["FO"][3][4] == pytest.approx(
        runs["FO", "HIRL"].curve.sum(axis=1).mean())
    assert got["best"]["PO", "HIRL"] == float(c.mean(axis=0).max())
    assert got["values"]["n_checks"] == 5
    np.testing.assert_array_equal(got["seeds_json"]["FO"]["curves"]["IRL"], runs["FO", "IRL"].curve)


def test_verdicts_are_the_rules_of_hirl_claims(runs, tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    svm = {(o, k): np.array([0.2, 0.4, 0.6]) for o in ("FO", "PO") for k in ("linear", "rbf")}
    best = {(o, m): float(runs[o, m].curve.mean(axis=0).max()) for o in ("FO", "PO") for m in METHODS}
    planned = {"HIRL": 0.5, "IRL": 0.25, "Success": 1.0}
    got = PK.record_verdicts(runs, svm, competent=False, best=best, planned=planned)
    h, i = runs["FO", "HIRL"], runs["FO", "IRL"]
    direct = HCl.fewer_steps_to_80(h.curve, h.check_steps, i.curve, i.check_steps, competent=False)
    assert got["claims"]["c1"]["parts"] == direct["parts"]
    assert got["claims"]["c1"]["verdict"] == "inconclusive"          # not competent: a failed precondition
    assert got["values"]["c1_measured"].endswith(got["upstream"]) and "parks 0.50, IRL's 0.25" in got["upstream"]
    auc = {m: runs["PO", m].curve.sum(axis=1) for m in ("HIRL", "RL", "IRL", "TSC+Endpoints")}
    direct14 = HCl.highest_auc(auc, preconditions={})
    assert got["claims"]["c14po"]["parts"] == direct14["parts"]
    recorded = json.loads((tmp_path / "claims.json").read_text())
    assert {"C1", "C2", "C3", "C4", "C14"} <= set(json.dumps(recorded).replace('"', " ").split())


def test_robustness_verdict_reads_hirl_at_the_middle_sigma(runs, tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    sigmas = [0.0, 0.05, 0.1]
    rob = {(k, m): np.full((3, 3), 0.5) for k in ("init", "obstacle") for m in ("HIRL", "IRL", "RL", "SVM (RBF)")}
    rob["init", "HIRL"] = np.array([[0.9, 0.85, 0.1]] * 3)      # loses 0.05 at sigma 0.05
    rob["obstacle", "HIRL"] = np.array([[0.9, 0.7, 0.1]] * 3)   # loses 0.2 there
    got = PK.robustness_verdict(rob, sigmas, 0.05, runs, " (upstream)")
    assert list(got["claim"]["parts"].values()) == [True, False]
    assert len(got["rows"]) == 2 * 4 * 3
    assert got["rows"][1] == ["init", "HIRL", 0.05, pytest.approx(0.85), pytest.approx(0.85), pytest.approx(0.85)]


def test_learner_ablation_gives_the_declared_options_to_the_tile_learner_only(monkeypatch):
    """The table and the RBF learner are the earlier one-step learners reporting their final
    policy; only the declared tile learner gets trace_decay and keep_best."""
    from types import SimpleNamespace

    from hirl import parking as HP

    seen = {}

    def recorder(**kw):
        seen[kw["learner"]] = (kw["trace_decay"], kw["keep_best"])
        r = run([[0.0, 0.5]], outcome=[[1, 0]], steps=[[5, 5]])
        return SimpleNamespace(runs={("FO", "Success"): r})

    monkeypatch.setattr(HP, "run_parking_condition", recorder)
    PK.learner_ablation(SEEDS[:1], episodes=2, eval_every=1, grid={}, discount=0.9, epsilon=0.3, learning_rate=0.1,
                        eval_episodes=1, eval_seed=0, n_tilings=8, trace_decay=0.9, keep_best=100)
    assert seen == {"tabular": (0.0, None), "rbf": (0.0, None), "tiles": (0.9, 100)}


def test_planned_table_is_each_rewards_mean_interval_and_its_replications():
    planned = {"Success": np.array([0.8, 0.8, 0.8]), "HIRL": np.array([0.0, 0.6, 0.3])}
    out = PK.planned_table(planned, SEEDS, ["Success", "HIRL"])
    assert out["header"] == ["reward", "mean", "ci_low", "ci_high", "replication 100", "replication 101",
                             "replication 102"]
    ci = mean_ci(planned["HIRL"])
    assert out["rows"][1] == ["HIRL", float(ci.mean), float(ci.low), float(ci.high), 0.0, 0.6, 0.3]
    assert out["means"] == {"Success": pytest.approx(0.8), "HIRL": pytest.approx(0.3)}
    assert out["values"]["plan_HIRL"] == format_ci(ci)
    assert out["values"]["plan_HIRL_n_park"] == 1          # only replication 101 parks at least half
    assert out["values"]["plan_Success_n_park"] == 3


# --- the chapter's remaining cells, each on a small written-out input ---------------------------


def test_figure_hands_the_plot_axes_of_the_asked_shape_and_returns_it_closed():
    import matplotlib.pyplot as plt

    seen = []

    def plot(axes, a, b=None):
        seen.append((np.shape(axes), a, b))

    fig = PK.figure(plot, 1, b=2, shape=(2, 2), figsize=(3, 2), sharey=True)
    assert seen == [((2, 2), 1, 2)]
    assert len(fig.axes) == 4 and tuple(fig.get_size_inches()) == (3.0, 2.0)
    # shared y: one axes' limits move the others'
    fig.axes[0].set_ylim(0, 7)
    assert fig.axes[3].get_ylim() == (0.0, 7.0)
    assert fig.number not in plt.get_fignums()       # closed, or the cell would show it a second time
    fig1 = PK.figure(lambda ax: seen.append(type(ax).__name__))
    assert seen[-1] == "Axes" and fig1.number not in plt.get_fignums()

    def broken(ax):
        raise RuntimeError("no data")

    n_open = len(plt.get_fignums())
    with pytest.raises(RuntimeError, match="no data"):
        PK.figure(broken)
    assert len(plt.get_fignums()) == n_open          # a failed drawing leaves no figure open either


def test_setting_values_counts_the_cells_with_and_without_the_speed():
    from hirl.discretize import UniformDiscretizer

    # 2 x 3 x 2 (x, y, theta) cells, each with 4 speeds: 48 cells, 12 without the speed
    disc = UniformDiscretizer([0, 0, 0, 0], [1, 1, 1, 1], [2, 3, 2, 4])
    v = PK.setting_values(disc, n_seeds=10, first_seed=100, n_demos=5, n_jobs=2, fit_tol=3e-4, discount=0.9,
                          epsilon=0.3, learning_rate=0.1, n_tilings=8, steps=1_000_000, eval_every_steps=50_000,
                          eval_episodes=100, ablation_episodes=2000, trace_decay=0.9, q_init=0.0, ends="absorbing",
                          keep_best=100)
    assert (v["n_cells"], v["n_cells_po"]) == (48, 12)
    assert (v["first_seed"], v["last_seed"], v["n_seeds"]) == (100, 109, 10)
    assert (v["steps_g"], v["eval_every_g"], v["fit_tol_g"], v["ends_g"]) == ("1,000,000", "50,000", "0.0003",
                                                                              '"absorbing"')
    assert (v["disc_g"], v["eps_g"], v["lr_g"], v["lambda_g"], v["keep_best_g"]) == (0.9, 0.3, 0.1, 0.9, 100)


def test_replication_values_are_the_mean_fit_times_and_the_first_replications_crash_pay():
    from types import SimpleNamespace

    first = SimpleNamespace(rewards={"RL": (None, None, None, -4.25)})
    reps = SimpleNamespace(replications=[first, SimpleNamespace(rewards={"RL": (None, None, None, -9.0)})],
                           fit_seconds={"IRL": np.array([10.0, 21.0]), "HIRL": np.array([40.0, 61.0])})
    got = PK.replication_values(reps, t_model=3.21, t_all=123.4)
    assert got["values"] == {"crash_pay": -4.25, "fit_irl": "16", "fit_hirl": "50", "t_reps": "123"}
    assert got["text"] == ("model 3.2 s; per replication: IRL fit 15.5 s, HIRL fit 50.5 s (means); "
                           "all replications 123.4 s")


def test_subgoal_values_count_the_replications_by_their_number_of_subgoals():
    from types import SimpleNamespace

    def rep(k, parked):
        return SimpleNamespace(tsc=SimpleNamespace(subgoals_=list(range(k))),
                               demos=[SimpleNamespace(success=p) for p in parked])

    got = PK.subgoal_values([rep(3, [True, False, True]), rep(2, [True]), rep(3, []), rep(2, [])])
    assert got == {"k_subgoals": 3, "k_subgoals_all": "2 in 2 replications, 3 in 2 replications", "demo_success": 2}
    assert PK.subgoal_values([rep(1, [True])])["k_subgoals_all"] == "1 in 1 replication"


def test_planned_table_frame_is_its_rows_as_the_chapter_shows_them():
    planned = {"Success": np.array([0.8, 0.8, 0.8]), "HIRL": np.array([0.0, 0.6, 0.333])}
    frame = PK.planned_table(planned, SEEDS, ["Success", "HIRL"])["frame"]
    assert list(frame.columns) == ["reward", "mean [95% CI]", "rep. 100", "rep. 101", "rep. 102"]
    assert frame.iloc[1].tolist() == ["HIRL", format_ci(mean_ci(planned["HIRL"])), "0.00", "0.60", "0.33"]


def test_competence_refuses_final_policy_learners_that_learned_other_episodes(runs):
    greedy = {k: run(runs[k].curve, outcome=runs[k].outcome, steps=runs[k].steps) for k in
              (("FO", "Success"), ("PO", "Success"))}
    got = PK.competence(runs, {"Success": 0.97}, SEEDS, final_runs=greedy)
    assert got["frame"].values.tolist() == got["seed_rows"] and list(got["frame"].columns) == got["seed_header"]
    steps = np.array(runs["PO", "Success"].steps)
    steps[1, 2] += 1                                  # one episode of one seed a step longer
    greedy["PO", "Success"] = run(runs["PO", "Success"].curve, steps=steps)
    with pytest.raises(ValueError, match=r"final-policy run \('PO', 'Success'\) learned other episodes"):
        PK.competence(runs, {"Success": 0.97}, SEEDS, final_runs=greedy)


def test_robustness_values_name_the_sigma_they_were_read_at(runs, tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    rob = {(k, m): np.full((3, 2), 0.5) for k in ("init", "obstacle") for m in ("HIRL", "IRL", "RL", "SVM (RBF)")}
    assert PK.robustness_verdict(rob, [0.0, 0.1], 0.1, runs, "")["values"]["sig_mid"] == 0.1


def test_pipeline_record_is_what_record_pipeline_writes(runs, tmp_path, monkeypatch):
    from hirl.summary import record_pipeline

    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    comp = PK.competence(runs, {"Success": 0.97}, SEEDS)
    svm = {(o, k): np.array([0.2, 0.4, 0.6]) for o in ("FO", "PO") for k in ("linear", "rbf")}
    tab1 = PK.table1(runs, svm, METHODS, SEEDS)
    planned = {"Success": 0.97, "RL": 0.0, "IRL": 0.25, "TSC+Endpoints": 0.5, "HIRL": 0.75}
    kw = PK.pipeline_record("PO", comp, tab1, planned, METHODS, trace_decay=0.9, n_tilings=8, steps=1_000_000,
                            keep_best=100)
    assert kw["competence"]["learner"] == ("linear Q(0.9), 8 tilings, success reward, 1,000,000 steps, "
                                           "best of 100 selection episodes kept")
    c = mean_ci(runs["PO", "Success"].curve[:, -1])
    assert kw["competence"]["mean"] == pytest.approx(float(c.mean)) and kw["competence"]["ci"][1] == float(c.high)
    h = mean_ci(runs["PO", "HIRL"].curve[:, -1])
    assert kw["final_success"]["HIRL"] == {"mean": float(h.mean), "ci": [float(h.low), float(h.high)]}
    assert kw["planned_success"] == planned and kw["subgoals"] is None
    assert PK.pipeline_record("FO", comp, tab1, planned, METHODS, trace_decay=0.9, n_tilings=8, steps=10,
                              keep_best=None)["competence"]["learner"].endswith("10 steps")
    data = json.loads(record_pipeline("parking_po", "RC(PO)", **kw).read_text())
    assert data["competence"]["mean"] == pytest.approx(float(c.mean)) and data["domain"] == "RC(PO)"


def test_learner_ablation_frame_names_its_episode_budget(monkeypatch):
    from types import SimpleNamespace

    from hirl import parking as HP

    curves = {"tabular": [[0.0, 0.2], [0.0, 0.4]], "rbf": [[0.1, 0.0], [0.3, 0.0]], "tiles": [[0.5, 1.0], [0.5, 0.8]]}
    monkeypatch.setattr(HP, "run_parking_condition", lambda **kw: SimpleNamespace(
        runs={("FO", "Success"): run(curves[kw["learner"]], outcome=[[1, 0]] * 2, steps=[[5, 5]] * 2)}))
    got = PK.learner_ablation(SEEDS[:2], episodes=2, eval_every=1, grid={}, discount=0.9, epsilon=0.3,
                              learning_rate=0.1, eval_episodes=1, eval_seed=0, n_tilings=8, trace_decay=0.9,
                              keep_best=100)
    assert list(got["frame"].columns) == ["learner", "success at 2 episodes", "Max"]
    tiles = np.array(curves["tiles"])
    assert got["frame"].iloc[2].tolist() == ["tiles", format_ci(mean_ci(tiles[:, -1])),
                                             format_ci(mean_ci(tiles.max(axis=1)))]
    assert got["values"]["abl_rbf"] == format_ci(mean_ci(np.array([0.0, 0.0])))
