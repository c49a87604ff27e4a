"""The TSC chapter's tables and figures (hirl.book.tsc): each checked against an
independent count or a direct call of the algorithm it composes, on small cases."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

from hirl import synthetic  # noqa: E402
from hirl.book import tsc as T  # noqa: E402
from hirl.stats import mean_ci  # noqa: E402


def fake_scores(**metrics):
    """Score dicts of len(each list) seeds: metric -> one value a seed."""
    n = len(next(iter(metrics.values())))
    return [{m: v[i] for m, v in metrics.items()} for i in range(n)]


# --- SeedSweep -------------------------------------------------------------------------

def test_seed_sweep_fits_each_condition_and_seed_once_and_returns_the_direct_scores(monkeypatch):
    calls = []
    direct = synthetic.segment_and_score

    def counting(*args):
        calls.append(args)
        return direct(*args)

    monkeypatch.setattr(synthetic, "segment_and_score", counting)
    runner = T.SeedSweep([100, 101], tolerance=3, n_jobs=1)
    first = runner.run([("switched", "switched", 3, None, None)])
    # a sweep's default point, under another key, is the same fit: no new call
    again = runner.run([(("switched", 2), "switched", 3, None, None), ("w3", "switched", 3, None, {"window": 3})])
    assert len(calls) == 2 + 2
    assert all(r is s for r, s in zip(again[("switched", 2)], first["switched"], strict=True))
    for seed, got in zip([100, 101], first["switched"]):
        want = direct("switched", seed, 3, None, None, 3)
        assert {k: v for k, v in got.items() if k != "seconds"} == {k: v for k, v in want.items() if k != "seconds"}
    assert again["w3"][0]["precision"] == direct("switched", 100, 3, None, {"window": 3}, 3)["precision"]


def test_seed_sweep_refuses_no_seeds():
    with pytest.raises(ValueError, match="at least one seed"):
        T.SeedSweep([], tolerance=3)


# --- the score and kernel tables -------------------------------------------------------

def test_score_table_skips_undefined_seeds_and_keeps_the_systems_and_metrics_order():
    def res(offset):
        scores = {m: [offset + 0.1, offset + 0.3, offset + 0.8] for m in T.SCORE_METRICS}
        scores["subgoal_error"] = [np.nan, 0.2, 0.4]    # undefined where no sub-goal was learned
        scores["seconds"] = [1.0, 2.0, 3.0 + offset]
        return fake_scores(**scores)

    table = T.score_table({"feedback": res(0.0), "switched": res(1.0)})
    assert [(r[0], r[1]) for r in table.rows] == [(T.SYSTEM_NAMES[s], m) for s in ("feedback", "switched")
                                                  for m in T.SCORE_METRICS]
    err = next(r for r in table.rows if r[:2] == ["switched vehicle", "subgoal_error"])
    assert err[2] == 2 and err[3] == pytest.approx(0.3)
    ci = mean_ci([1.1, 1.3, 1.8])
    prec = next(r for r in table.rows if r[:2] == ["switched vehicle", "precision"])
    assert prec[2:] == [3, float(ci.mean), float(ci.low), float(ci.high)]
    assert table.values["switched_precision_lo"] == float(ci.low)
    assert table.values["mean_seconds"] == pytest.approx(np.mean([1, 2, 3, 1, 2, 4]))
    assert len(table.header) == len(table.rows[0])


def test_kernel_table_puts_each_embedding_beside_the_plain_windows():
    plain = fake_scores(**{m: [0.5, 1.0] for m in T.KERNEL_METRICS})
    rbf = fake_scores(**{m: [0.0, np.nan] for m in T.KERNEL_METRICS})
    table = T.kernel_table({"feedback": plain, "switched": plain}, {"feedback": rbf, "switched": plain})
    assert [r[:2] for r in table.rows] == [["feedback controllers", "none"], ["feedback controllers", "rbf"],
                                           ["switched vehicle", "none"], ["switched vehicle", "rbf"]]
    assert len(table.header) == 2 + 3 * len(T.KERNEL_METRICS) == len(table.rows[0])
    assert table.rows[1][2:5] == [0.0, 0.0, 0.0]     # the one finite seed
    assert table.values["kern_none_feedback_recall"] == 0.75
    assert table.values["kern_rbf_feedback_mean_offset"] == 0.0


# --- sensitivity -----------------------------------------------------------------------

def sweeps():
    return T.sensitivity_sweeps(5, noise_factors=[0.5, 1, 2, 8], windows=[1, 2, 5], concentrations=[0.01, 1],
                                demo_counts=[2, 5, 10], prior_weights=[1, 10, 100])


def test_each_sweeps_default_point_is_written_as_the_defaults_run():
    sw = sweeps()
    defaults = {"noise": 1, "window": 2, "concentration": 1, "demos": 5, "prior_weight": 10}
    for key, v in defaults.items():
        for name in T.SYSTEM_NAMES:
            assert sw[key].condition(name, v) == (5, None, None), key
    n, data_kw, tsc_kw = sw["noise"].condition("switched", 2)
    np.testing.assert_array_equal(data_kw["noise_std"], 2 * np.asarray(synthetic.VEHICLE_NOISE_STD, float))
    assert sw["window"].condition("feedback", 5) == (5, None, {"window": 5})
    assert sw["demos"].condition("feedback", 10) == (10, None, None)


def fake_curves(sw):
    """Scores that encode (sweep, system, value): precision = value / 1000, offsets NaN on one seed."""
    curves = {}
    for key, s in sw.items():
        curves[key] = {}
        for k, name in enumerate(T.SYSTEM_NAMES):
            for v in s.values:
                p = v / 1000 + k / 10
                curves[key][name, v] = fake_scores(precision=[p, p], recall=[p / 2, p / 2], subgoal_recall=[k, k],
                                                   mean_offset=[np.nan, v])
    return curves


def test_sensitivity_table_has_one_row_per_point_in_the_figures_order_and_quotes_the_extremes():
    sw = sweeps()
    table = T.sensitivity_table(fake_curves(sw), sw)
    want = [(key, name, m, v) for key, s in sw.items() for name in T.SYSTEM_NAMES
            for m, _ in T.SENSITIVITY_METRICS for v in s.values]
    assert [tuple(r[:4]) for r in table.rows] == want
    row = next(r for r in table.rows if r[:4] == ["window", "switched", "precision", 5])
    assert row[4:] == [pytest.approx(0.105)] * 3        # equal seeds: a zero-width interval
    v = table.values
    assert (v["nf_mid"], v["nf_hi"], v["w_lo"], v["w_hi"], v["n_hi"]) == (2, 8, 1, 5, 10)
    assert v["n_hi_needed"] == 10                        # 9 of 10 is not MORE than 90%
    assert v["noise_mid_feedback_precision"] == pytest.approx(0.002)
    assert v["w_hi_switched_offset"] == 5.0              # the NaN seed is left out
    assert v["a_hi_switched_subgoal_recall"] == 1.0


def test_plot_sensitivity_draws_the_tables_means():
    sw = sweeps()
    table = T.sensitivity_table(fake_curves(sw), sw)
    fig, axes = plt.subplots(len(T.SENSITIVITY_METRICS), len(sw))
    T.plot_sensitivity(axes, table, sw)
    line = axes[1, 1].get_lines()[1]                     # recall against the window, second system
    np.testing.assert_allclose(line.get_ydata(), [(w / 1000 + 0.1) / 2 for w in sw["window"].values])
    assert axes[2, 0].get_xlabel() == sw["noise"].label
    plt.close(fig)


# --- the vehicle example ---------------------------------------------------------------

def test_vehicle_example_counts_each_clusters_demonstrations_as_the_pruning_does():
    ex = T.vehicle_example(5, seed=100)
    tsc = ex["tsc"]
    by_cluster = {}
    for (demo, _), c in zip(tsc.transitions_, tsc.transition_cluster_):
        by_cluster.setdefault(int(c), set()).add(demo)
    assert ex["demos_per_cluster"] == {c: len(d) for c, d in by_cluster.items()}
    for c, n in ex["demos_per_cluster"].items():
        kept = tsc.transition_subgoal_[tsc.transition_cluster_ == c][0] >= 0
        assert kept == (n / 5 > tsc.min_demo_fraction)
    assert sorted(g.n_demonstrations for g in tsc.subgoals_) == sorted(
        n for c, n in ex["demos_per_cluster"].items() if n / 5 > tsc.min_demo_fraction)
    assert ex["values"]["v_n_true"] == sum(len(s) for s in ex["data"].switch_times)
    assert ex["values"]["v_n_subgoals"] == len(tsc.subgoals_)

    fig, ax = plt.subplots()
    T.plot_vehicle_example(ax, ex)
    ellipses = [p for p in ax.patches if isinstance(p, Ellipse)]
    assert len(ellipses) == len(tsc.subgoals_)
    for e, g in zip(ellipses, tsc.subgoals_):           # the z_alpha region of the position marginal
        w = np.linalg.eigvalsh(g.covariance[:2, :2])
        assert sorted([e.width, e.height]) == pytest.approx(sorted(2 * g.z_alpha * np.sqrt(w)))
    plt.close(fig)


# --- the grid direction study ----------------------------------------------------------

def fake_study(transitions):
    """Demonstrations along a row (demo i at cells (0, 0..5)); goal 0 at (0, 5).
    ``transitions[label]``: the (demo, t) transitions of that stage-1 variant."""
    demos = SimpleNamespace(features=[np.column_stack([np.zeros(6), np.arange(6)]) for _ in range(3)])
    fits = {(s, label): (demos, SimpleNamespace(transitions_=tr)) for s in (7, 8) for label, tr in transitions[s].items()}
    return {"env": SimpleNamespace(goals=[(0, 5)]), "seeds": [7, 8], "fits": fits}


def test_first_contrasting_demo_is_the_first_in_seed_order_near_goal0_only_with_displacements():
    study = fake_study({7: {"windows of states": [(0, 4), (1, 1)], "displacements": [(0, 5), (2, 1)]},
                        8: {"windows of states": [(0, 1)], "displacements": [(1, 4), (0, 5)]}})
    # seed 7: demo 0 is near goal 0 both ways, demos 1 and 2 neither way; seed 8: demo 0 only with displacements
    brute = [(s, i) for s in (7, 8) for i in range(3)
             if not any(j == i and t >= 4 for j, t in study["fits"][s, "windows of states"][1].transitions_)
             and any(j == i and t >= 4 for j, t in study["fits"][s, "displacements"][1].transitions_)]
    assert T.first_contrasting_demo(study, 3) == brute[0] == (8, 0)
    none = fake_study({s: {"windows of states": [(0, 5)], "displacements": [(0, 5)]} for s in (7, 8)})
    with pytest.raises(ValueError, match="no demonstration"):
        T.first_contrasting_demo(none, 3)


def test_grid_direction_study_counts_demos_near_goal0_and_summary_counts_seeds():
    study = T.grid_direction_study(5, [0])
    assert [r[:2] for r in study["rows"]] == [[0, "windows of states"], [0, "displacements"]]
    goal = study["env"].goals[0]
    for row in study["rows"]:
        demos, fit = study["fits"][0, row[1]]
        assert row[-1] == sum(T.near_goal(demos, fit, goal, i) for i in range(5))
        assert row[2] == len(np.unique(np.concatenate(fit.labels_)))
    rows = [[0, "a", 2, 0.5, 0.5, 3], [1, "a", 4, 0.69, 0.9, 2], [2, "a", 3, 0.7, 0.9, 5], [0, "b", 1, 1.0, 1.0, 0]]
    s = T.grid_direction_summary(rows)
    assert s.loc["a", "seeds_mixed"] == 2 and s.loc["a", "seeds_goal0"] == 2
    assert s.loc["a", "components"] == 3 and s.loc["b", "seeds_mixed"] == 0
