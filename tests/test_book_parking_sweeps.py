"""hirl.book.parking_sweeps: the parking sweeps chapter's conditions, table and verdicts, on written-out results.

The chapter's expensive step (MaxEnt fits and Q-learning per condition) is replaced by
written-out :class:`FakeCondition` results, so each test asserts what the chapter reads
off them against an independent computation: the conditions against an enumeration of
the three sweeps, the table rows against direct means of the curves, the verdicts
against the rules of :mod:`hirl.claims` called directly.
"""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from hirl import claims as HCl
from hirl.book import parking_sweeps as PS
from hirl.stats import format_ci, mean_ci

DEMOS, NOISES, GAPS = [2, 5, 40], [0.0, 0.1, 0.4], [0.6, 1.0]
CHECKS = np.array([250, 500, 750])


def condition(rng, methods, svm_level):
    """A condition with every learner's (4 seeds, 3 checks) curve and both SVMs' successes drawn from rng."""
    runs = {("FO", m): SimpleNamespace(curve=rng.random((4, CHECKS.size))) for m in methods}
    svm = {("FO", k): np.clip(svm_level + 0.1 * rng.standard_normal(4), 0, 1) for k in ("linear", "rbf")}
    return SimpleNamespace(runs=runs, svm=svm, checks=CHECKS, fit_seconds={"HIRL": 1.0})


@pytest.fixture
def out():
    rng = np.random.default_rng(3)
    conditions = PS.sweep_conditions(n_demos=5, noise=0.1, gap=0.6, demo_counts=DEMOS, noises=NOISES, gaps=GAPS)
    return {k: condition(rng, c["methods"], svm_level=0.3 + 0.1 * i) for i, (k, c) in enumerate(conditions.items())}


def test_conditions_are_the_three_sweeps_with_the_default_run_once():
    conditions = PS.sweep_conditions(n_demos=5, noise=0.1, gap=0.6, demo_counts=DEMOS, noises=NOISES, gaps=GAPS)
    expected = [("default",)] + [("demos", n) for n in DEMOS if n != 5] + [("noise", z) for z in NOISES if z != 0.1] \
        + [("gap", g) for g in GAPS if g != 0.6]
    assert list(conditions) == expected
    assert conditions["default",] == dict(gap=0.6, noise=0.1, n_demos=5, methods=("Success", "RL", "IRL", "HIRL"))
    # each point varies exactly its own variable from the default
    assert conditions["demos", 40] == dict(gap=0.6, noise=0.1, n_demos=40, methods=("IRL", "HIRL"))
    assert conditions["noise", 0.4] == dict(gap=0.6, noise=0.4, n_demos=5, methods=("RL", "HIRL"))
    assert conditions["gap", 1.0] == dict(gap=1.0, noise=0.1, n_demos=5, methods=("RL", "HIRL"))


def test_check_indices_and_a_budget_that_is_not_a_check():
    assert PS.check_indices(CHECKS, 500) == (1, 2)
    with pytest.raises(ValueError, match="early = 300"):
        PS.check_indices(CHECKS, 300)


def test_default_value_reads_the_default_condition_and_svm_is_flat(out):
    assert PS.cond(out, "noise", 0.1) is out["default",]
    assert PS.cond(out, "noise", 0.4) is out["noise", 0.4]
    c = out["gap", 1.0]
    np.testing.assert_array_equal(PS.at(c, "RL", 1), c.runs["FO", "RL"].curve[:, 1])
    for i in range(3):
        np.testing.assert_array_equal(PS.at(c, "SVM (RBF)", i), c.svm["FO", "rbf"])


def test_better_svm_is_the_higher_mean_and_linear_on_a_tie():
    c = SimpleNamespace(svm={("FO", "linear"): np.array([0.2, 0.4]), ("FO", "rbf"): np.array([0.5, 0.0])})
    assert PS.better_svm(c) is c.svm["FO", "linear"]   # 0.3 against 0.25
    c.svm["FO", "rbf"] = np.array([0.6, 0.0])   # a tie at 0.3: linear
    assert PS.better_svm(c) is c.svm["FO", "linear"]
    c.svm["FO", "rbf"] = np.array([0.7, 0.0])
    assert PS.better_svm(c) is c.svm["FO", "rbf"]


def test_table_rows_are_direct_means_of_each_point(out):
    methods = ["HIRL", "RL", "SVM (linear)"]
    rows = PS.sweep_rows(out, "4B", "noise", NOISES, methods, checks=CHECKS, i_early=0, i_end=2, n_seeds=4)
    # per value: HIRL early+end, RL early+end, one SVM row
    assert len(rows) == len(NOISES) * 5 and all(len(r) == len(PS.SWEEP_HEADER) for r in rows)
    assert [(r[2], r[3], r[4]) for r in rows[:5]] == [(0.0, "HIRL", 250), (0.0, "HIRL", 750), (0.0, "RL", 250),
                                                     (0.0, "RL", 750), (0.0, "SVM (linear)", 0)]
    by = {(r[2], r[3], r[4]): r for r in rows}
    curve = out["default",].runs["FO", "RL"].curve          # noise 0.1 is the default condition
    ci = mean_ci(curve[:, 2])
    assert by[0.1, "RL", 750][5:] == [float(np.mean(curve[:, 2])), float(ci.low), float(ci.high), 4]
    assert by[0.4, "SVM (linear)", 0][5] == pytest.approx(out["noise", 0.4].svm["FO", "linear"].mean())


def test_plot_draws_one_errorbar_per_method_and_check(out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    PS.plot_sweep(ax, out, "gap", GAPS, ["HIRL", "SVM (RBF)"], "gap", checks=CHECKS, i_early=0, i_end=2)
    labels = ax.get_legend_handles_labels()[1]
    plt.close(fig)
    assert labels == ["HIRL, 750 episodes", "HIRL, 250 episodes", "SVM (RBF)"]

    # the demonstration sweep: RL (not rerun there) as the default condition's final mean, counts on a log axis
    fig, ax = plt.subplots()
    PS.plot_sweep(ax, out, "demos", DEMOS, ["HIRL"], "demos", checks=CHECKS, i_early=0, i_end=2)
    handles, labels = ax.get_legend_handles_labels()
    assert labels == ["RL (no demonstrations), 750 episodes", "HIRL, 750 episodes", "HIRL, 250 episodes"]
    assert handles[0].get_ydata()[0] == pytest.approx(out["default",].runs["FO", "RL"].curve[:, 2].mean())
    assert ax.get_xscale() == "log" and [t.get_text() for t in ax.get_xticklabels()] == ["2", "5", "40"]
    assert ax.get_ylabel() == "success rate (real simulator)"
    plt.close(fig)


def test_verdicts_are_the_rules_of_hirl_claims(out, tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    comp = out["default",].runs["FO", "Success"].curve[:, -1]
    got = PS.record_verdicts(out, comp, demo_counts=DEMOS, noises=NOISES, gaps=GAPS, n_demos=5, early=250,
                             i_early=0, i_end=2)
    assert list(got) == ["c5", "c6", "c16"]
    hirl_learns = float(out["default",].runs["FO", "HIRL"].curve.mean(axis=0).max()) >= 0.1
    kernels = lambda c: {k: c.svm["FO", k] for k in ("linear", "rbf")}  # noqa: E731
    direct = HCl.policy_learning_and_noise({z: kernels(PS.cond(out, "noise", z)) for z in NOISES},
                                           out["default",].runs["FO", "HIRL"].curve[:, 0],
                                           {n: kernels(PS.cond(out, "demos", n)) for n in DEMOS}, early=250,
                                           hirl_learns=hirl_learns)
    assert got["c5"]["parts"] == direct["parts"] and got["c5"]["measured"] == direct["measured"]
    by_gap = {g: {m: PS.cond(out, "gap", g).runs["FO", m].curve[:, 2] for m in ("HIRL", "RL")} for g in GAPS}
    direct6 = HCl.segmentation_helps_small_gaps(by_gap, hirl_learns=hirl_learns,
                                                competent=float(comp.mean()) >= 0.8)
    assert got["c6"]["parts"] == direct6["parts"]
    recorded = json.loads((tmp_path / "claims.json").read_text())
    assert json.dumps(recorded).count('"parking_sweeps"') >= 3
    values = PS.verdict_values(got)
    assert values["c6_verdict"] == got["c6"]["verdict"]
    assert values["c16_parts"] == "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in got["c16"]["parts"].items())
    if got["c5"].get("inconclusive_because"):
        assert values["c5_measured"].endswith(", ".join(got["c5"]["inconclusive_because"]))


def test_discussion_values_are_the_extremes_of_the_sweeps(out):
    v = PS.discussion_values(out, demo_counts=DEMOS, noises=NOISES, gaps=GAPS, i_end=2)
    assert v["lin_quiet"] == float(np.mean(out["noise", 0.0].svm["FO", "linear"]))
    assert v["rbf_worst_noise"] == min(float(np.mean(PS.cond(out, "noise", z).svm["FO", "rbf"])) for z in NOISES)
    assert v["rbf_many"] == float(np.mean(out["demos", 40].svm["FO", "rbf"]))    # the only count >= 10
    assert v["hirl_all"] == max(float(c.runs["FO", "HIRL"].curve[:, i].mean()) for c in out.values() for i in range(3))
    assert v["gap_max"] == 1.0 and v["fewest"] == 2
    assert v["rl_gap_max"] == format_ci(mean_ci(out["gap", 1.0].runs["FO", "RL"].curve[:, 2]))
