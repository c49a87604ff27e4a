"""The Maze and Two-Rooms chapter's tables, figure data and verdicts (hirl.book.maze_two_rooms):
the verdict rules C11, C12 and C15 on written-out results whose AUCs and Maxes are known
by construction, the snapping table's rerun, and the maps against direct calls."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl import methods as M  # noqa: E402
from hirl.book import maze_two_rooms as G  # noqa: E402
from hirl.book import motion_planning as P  # noqa: E402
from hirl.domains.gridworld.expert import grid_demonstrations  # noqa: E402
from hirl.domains.gridworld.worlds import make_domain  # noqa: E402
from hirl.experiments import SNAPPING_HEADER, ExperimentResult  # noqa: E402
from hirl.stats import format_ci, mean_ci  # noqa: E402


def result(domain="Maze", curves=None, planned=None, ok=(True, True, False), n_evals=4, optimum=0.9):
    """An ExperimentResult of three seeds; ``curves[method]`` is each seed's curve (one row
    a seed); a method not given gets a flat curve at 0.01 * its index."""
    curves = {m: np.asarray((curves or {}).get(m, np.full((len(ok), n_evals), 0.01 * k)), float)
              for k, m in enumerate(M.METHODS)}
    info = {m: [{"planned_success": p, "subgoal_rc": [np.array([[1, 1], [3, 5]]), np.array([[9, 8]])]}
                for p in (planned or {}).get(m, [0.5] * len(ok))] for m in M.METHODS}
    demos = [{"goals_in_order": g, "region_sizes": [2, 1]} for g in ok]
    return ExperimentResult(domain, curves, np.arange(1, n_evals + 1) * 10, np.arange(100, 100 + len(ok)),
                            optimum, info, demos)


def flat(level, n_seeds=3, n_evals=4):
    """Seeds whose curve sits at ``level`` (a number or one per seed): AUC = n_evals * level."""
    return np.outer(np.broadcast_to(level, (n_seeds,)), np.ones(n_evals))


# --- C11: IRL best on the Maze, HIRL slower -----------------------------------------------

def test_c11_holds_when_irls_auc_is_the_highest_and_hirl_is_slower():
    res = result(curves={"IRL": flat(0.9), "HIRL": flat(0.36), "RL": flat(0.1), "TSC+Endpoints": flat(0.2)})
    ev = G.c11_evidence(res)
    assert list(ev["parts"].values()) == [True, True]
    assert list(ev["preconditions"].values()) == [True]       # IRL's Max interval 0.9 > 1 goal - 0.5
    # the ratio of mean AUCs, 0.36 / 0.9, as the measurement quotes it
    assert ev["measured"].endswith("HIRL / IRL = 0.40")
    assert ev["measured"].startswith(f"AUC: IRL {format_ci(mean_ci(res.auc('IRL')), 1)}, ")


def test_c11_fails_its_first_part_when_another_table_method_beats_irl():
    # TSC+Endpoints above IRL; K-RL above IRL too, but K-RL is not a Table 2 method
    res = result(curves={"IRL": flat(0.9), "HIRL": flat(1.0), "TSC+Endpoints": flat(0.95), "K-RL": flat(5.0)})
    assert list(G.c11_evidence(res)["parts"].values()) == [False, False]
    only_krl = result(curves={"IRL": flat(0.9), "HIRL": flat(0.5), "K-RL": flat(5.0)})
    assert list(G.c11_evidence(only_krl)["parts"].values()) == [True, True]


def test_c11_without_any_irl_auc_gives_no_ratio_and_a_failed_precondition():
    ev = G.c11_evidence(result(curves={"IRL": flat(0.0), "HIRL": flat(0.3)}))
    assert ev["measured"].endswith("HIRL / IRL = nan")
    assert ev["parts"]["HIRL converges slower than IRL (AUC ratio below 1)"] is False
    assert list(ev["preconditions"].values()) == [False]


# --- C12: HIRL within 7% of the sliding window on Two-Rooms -----------------------------

@pytest.mark.parametrize("hirl, holds", [(0.93, True), (0.929, False), (1.2, True)])
def test_c12_needs_hirls_auc_at_least_93_percent_of_the_windows(hirl, holds):
    res = result("Two-Rooms", curves={"Sliding window": flat(1.0), "HIRL": flat(hirl)})
    ev = G.c12_evidence(res)
    assert list(ev["parts"].values()) == [holds]
    assert f"; ratio {hirl:.2f}; links: regions hold every goal in order in 0.7 of seeds" in ev["measured"]


def test_c12_precondition_counts_the_two_goals_of_two_rooms():
    # a Max of 1.6 collects both goals (above 2 - 0.5), 1.4 does not
    for level, learned in ((1.6, True), (1.4, False)):
        res = result("Two-Rooms", curves={"Sliding window": flat(level), "HIRL": flat(level)})
        assert list(G.c12_evidence(res)["preconditions"].values()) == [learned]
    assert len(make_domain("Two-Rooms").goals) == 2 and len(make_domain("Maze").goals) == 1


# --- C15: within 10% of the known segmentation ------------------------------------------

def test_c15_is_the_ratio_of_mean_maxes_with_this_chapters_precondition():
    oracle = [[0.0, 1.0, 1.0, 1.0], [1.0, 0.5, 0.0, 0.0], [0.2, 0.4, 1.0, 0.9]]   # Max 1 on every seed
    for hirl, holds in ((0.9, True), (0.89, False)):
        res = result(curves={"Oracle": oracle, "HIRL": flat([hirl, hirl, hirl])})
        ev = G.c15_evidence(res)
        assert G.max_ratio(res) == pytest.approx(hirl)
        assert list(ev["parts"].values()) == [holds]
        assert ev["preconditions"] == {"the Oracle learns the task": True}
        assert ev["measured"].startswith(f"mean Max HIRL / Oracle = {hirl:.3f} (HIRL ")
    # the same Oracle on Two-Rooms does not collect both goals
    assert G.c15_evidence(result("Two-Rooms", curves={"Oracle": oracle}))["preconditions"] == {
        "the Oracle learns the task": False}


def test_the_shared_tables_are_the_motion_planning_chapters_not_a_copy():
    for name in ("subgoal_tables", "planned_tables", "metrics_frame", "plot_learning_curves", "pipeline_links",
                 "max_ratio", "prefix", "key"):
        assert getattr(G, name) is getattr(P, name), name
    assert [G.prefix(d) for d in G.DOMAINS] == ["maze", "tworooms"]
    assert [G.key(d) for d in G.DOMAINS] == ["Maze", "TwoRooms"]


# --- the snapping table -----------------------------------------------------------------

def test_snapping_table_reruns_hirl_snapped_on_two_rooms_with_the_chapters_window(monkeypatch):
    calls = []

    def fake_run(task, methods, seeds, settings):
        calls.append((task, methods, list(seeds), settings))
        return result(task.domain, curves={"HIRL": flat([2.0, 2.0, 1.0])}, planned={"HIRL": [1.0, 1.0, 1.0]},
                      ok=(True, False, False))

    monkeypatch.setattr(G, "run_experiment", fake_run)
    regions = result("Two-Rooms", ok=(True, True, True))
    rows, values, frame = G.snapping_table(regions, n_seeds=3, n_demos=5, settings=None, first_seed=100,
                                           demo_epsilon=0.3, window=2, n_jobs=1)
    ((task, methods, seeds, settings),) = calls
    assert task.domain == "Two-Rooms"
    assert (methods, task.subgoals, task.window, seeds, settings.n_demos, settings.planned) == (
        ["HIRL"], "snapped", 2, [100, 101, 102], 5, True)
    assert [r[:2] for r in rows] == [["Two-Rooms", "regions"], ["Two-Rooms", "snapped"]]
    assert len(rows[0]) == len(SNAPPING_HEADER)
    assert values == {"snap_ok_regions": 1.0, "snap_ok_snapped": pytest.approx(1 / 3)}
    assert list(frame.index) == ["regions", "snapped"]
    ci = mean_ci([2.0, 2.0, 1.0])
    assert frame.loc["snapped", "HIRL Max"] == f"{ci.mean:.2f} [{ci.low:.2f}, {ci.high:.2f}]"
    assert frame.loc["snapped", "HIRL planned"] == "1.00 [1.00, 1.00]"


# --- the maps of Fig. 8 -----------------------------------------------------------------

def test_first_replication_maps_redraw_the_experiments_demonstrations_and_region_means():
    maps = G.first_replication_maps({"Maze": result("Maze")}, n_demos=3, demo_epsilon=0.3, first_seed=100)
    m = maps["Maze"]
    env = make_domain("Maze")
    direct = grid_demonstrations(env, 3, epsilon=0.3, rng=np.random.SeedSequence([100, 1]),
                                 model=env.tabular_model())
    assert len(m["demos"].features) == 3
    for a, b in zip(m["demos"].features, direct.features):
        np.testing.assert_array_equal(a, b)
    # each region's mean (row, column) in order: the first HIRL seed's regions of result()
    np.testing.assert_allclose(m["subgoals"], [[2.0, 3.0], [9.0, 8.0]])
    fig, axes = plt.subplots(1, 1, squeeze=False)
    G.plot_maps(axes[0], maps)
    assert axes[0, 0].get_title() == "Maze: demonstrations and learned sub-goals"
    plt.close(fig)
