"""hirl.book.pinball: the pinball chapter's tables and verdict, on small written-out cases.

The chapter's expensive steps (pymunk models, TSC fits, Q-learning) are replaced by
written-out demonstrations, segmentations and experiment results, so each test asserts
what the chapter reads off the returned data against an independent count: collisions
near transitions by brute-force enumeration, Max/AUC by direct reductions of the curves,
the verdict's parts by the rule's own comparisons.
"""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from hirl import continuous as HC
from hirl.book import pinball as P
from hirl.demonstrations import Demonstration
from hirl.experiments import ExperimentResult
from hirl.stats import format_ci, mean_ci
from hirl.streams import sub_seed

# --- the segmentation table against a brute-force count -------------------------------------------

#: per seed: demonstrations as (collision steps, length T) and TSC's transitions, kept transitions, sub-goals
CASES = {
    7: {"demos": [([2, 6], 10), ([], 8)], "transitions": [(0, 3), (0, 9), (1, 4)], "kept": [(0, 3)], "k": 1},
    8: {"demos": [([0], 6), ([4], 6)], "transitions": [], "kept": [], "k": 0},          # no transition at all
    9: {"demos": [([1, 2], 9), ([7], 9)], "transitions": [(0, 5), (1, 8), (1, 1)], "kept": [], "k": 0},
}


def demo(collision_steps, T, success):
    flags = np.zeros(T, dtype=bool)
    flags[collision_steps] = True
    return Demonstration(states=np.zeros((T + 1, 4)), actions=np.zeros(T, dtype=np.int64), success=success,
                         collisions=flags)


class FakeSetup:
    """Replication s's demonstrations, found from the seed the chapter draws them with (sub_seed(s, 1))."""
    by_seed = {sub_seed(k, 1): k for k in CASES}

    def demonstrate(self, n, seed):
        s = self.by_seed[seed]
        return [demo(c, T, success=(i == 0)) for i, (c, T) in enumerate(CASES[s]["demos"])][:n]


@pytest.fixture
def fake_tsc(monkeypatch):
    seen = []

    def learned_regions(setup, demos, random_state):
        seen.append(random_state)
        c = CASES[random_state]
        tsc = SimpleNamespace(transitions_=np.array(c["transitions"], dtype=int).reshape(-1, 2),
                              subgoal_transitions_=np.array(c["kept"], dtype=int).reshape(-1, 2),
                              subgoals_=[object()] * c["k"])
        return tsc, None, None

    monkeypatch.setattr(HC, "learned_regions", learned_regions)
    return seen


def brute_force(seed, tol):
    """(hit flags, chance) by enumeration: a transition at t hits if some collision time c
    (= colliding step + 1) has |t - c| <= tol; chance over every state 1..T-1 of every demo."""
    c = CASES[seed]
    times = [[s + 1 for s in steps] for steps, _ in c["demos"]]
    hit = [any(abs(t - ct) <= tol for ct in times[i]) for i, t in c["transitions"]]
    inner = [any(abs(t - ct) <= tol for ct in times[i]) for i, (_, T) in enumerate(c["demos"]) for t in range(1, T)]
    return np.array(hit, dtype=bool), float(np.mean(inner))


def test_segmentation_rows_match_a_brute_force_count_of_collisions_near_transitions(fake_tsc):
    tol = 1
    out = P.segmentation_table(FakeSetup(), [7, 8, 9], n_demos=2, tolerance=tol)
    assert fake_tsc == [7, 8, 9]                       # each replication's TSC seed is the replication's seed
    assert list(out["frame"].columns) == P.SEGMENTATION_HEADER
    assert [r[0] for r in out["rows"]] == [7, 8, 9]
    for row, s in zip(out["rows"], [7, 8, 9]):
        hit, chance = brute_force(s, tol)
        c = CASES[s]
        assert row[1] == len(c["transitions"]) and row[2] == int(hit.sum())
        assert row[3] == sum(len(steps) for steps, _ in c["demos"])
        if hit.size:
            assert row[4] == pytest.approx(hit.mean())
        else:
            assert np.isnan(row[4])
        assert row[5] == pytest.approx(chance)
        assert row[6] == c["k"] and row[7] == len(c["kept"])
        assert row[8] == np.mean([T for _, T in c["demos"]]) and row[9] == 0.5
    # the intervals cover only the replications with transitions (7 and 9), paired fraction - chance
    frac = [brute_force(s, tol)[0].mean() for s in (7, 9)]
    chance = [brute_force(s, tol)[1] for s in (7, 9)]
    v = out["values"]
    assert v["n_seg_reps"] == 2
    assert v["frac_ci"] == format_ci(mean_ci(frac))
    assert v["diff_ci"] == format_ci(mean_ci(np.array(frac) - np.array(chance)))
    assert v["chance_ci"] == format_ci(mean_ci(chance))
    assert v["n_kept_reps"] == 1 and v["kept_frac"] == "n/a"     # one replication kept any: no interval
    assert v["reps_no_subgoal"] == 2
    # the figure's replication is the first one
    h0, _ = brute_force(7, tol)
    assert v["n_trans0"] == 3 and v["n_hit0"] == int(h0.sum())
    assert v["trans_per_demo"] == format_ci(mean_ci(np.array([3, 0, 3]) / 2), 1)


def test_segmentation_needs_a_replication(fake_tsc):
    with pytest.raises(ValueError, match="at least one seed"):
        P.segmentation_table(FakeSetup(), [], n_demos=2, tolerance=1)


# --- the learner's declared budget --------------------------------------------------------------------

def dev_csv(tmp_path, declared):
    frame = pd.DataFrame({"episodes": [600, 2000, 20000], "mean final success": [0.28, 0.654, 0.87],
                          "mean planned success": [0.97, 0.971, 0.97], "declared": declared,
                          "replication 0": [0.0, 0.6, 1.0], "replication 1": [0.5, 0.4, 0.9]})
    path = tmp_path / "dev.csv"
    frame.to_csv(path, index=False)
    return path


def test_learner_dev_table_reads_the_declared_budget_and_counts_replications(tmp_path):
    out = P.learner_dev_table(2000, dev_csv(tmp_path, [False, True, False]))
    assert out["values"] == {"dev_declared_success": "0.65", "dev_planned_success": "0.97", "dev_first": "600",
                             "dev_first_success": "0.28", "dev_largest": "20,000", "dev_largest_success": "0.87"}
    assert out["frame"]["replications >= 0.5"].tolist() == ["1 / 10", "1 / 10", "2 / 10"]


@pytest.mark.parametrize("declared,episodes", [([False, True, False], 600), ([True, True, False], 2000),
                                               ([False, False, False], 2000)])
def test_learner_dev_table_refuses_a_budget_the_rule_did_not_declare(tmp_path, declared, episodes):
    with pytest.raises(ValueError, match="not the budget the development rule declared"):
        P.learner_dev_table(episodes, dev_csv(tmp_path, declared))


def test_the_stored_development_table_declares_the_chapters_budget():
    # the chapter's parameter episodes = 2000; the stored benchmark output must agree
    assert P.learner_dev_table(2000)["dev"]["declared"].sum() == 1


# --- competence, planned success, Table 2 and the verdict on a written-out result ----------------------

METHODS = ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL"]


def result(hirl_level=0.2, rng=np.random.default_rng(3)):
    levels = {"RL": 0.5, "RL (success)": 0.7, "IRL": 0.6, "TSC+Endpoints": 0.4, "HIRL": hirl_level}
    curves = {m: np.clip(lv + 0.05 * rng.standard_normal((6, 3)), 0, 1) for m, lv in levels.items()}
    info = {m: [{"planned": p, "k": 2 + (i % 2)} for i, p in enumerate(np.linspace(0.3, 0.9, 6))] for m in METHODS}
    return ExperimentResult("Pinball", curves, np.array([1000, 2000, 3000]), np.arange(100, 106), 1.0, info)


def test_table2_is_max_and_auc_of_each_curve_beside_the_papers_row():
    res = result()
    t = P.table2(res, METHODS)
    assert [r[0] for r in t["rows"]] == METHODS
    for r in t["rows"]:
        c = res.curves[r[0]]
        assert r[1] == format_ci(mean_ci(c.max(axis=1)))
        assert r[2] == format_ci(mean_ci(c.sum(axis=1)), 2)
        assert tuple(r[3:]) == P.PAPER_TABLE2.get(r[0], ("", ""))
    assert t["values"]["n_checks"] == 3
    assert t["values"]["hirl_k"] == format_ci(mean_ci([2, 3, 2, 3, 2, 3]), 1)
    assert t["values"]["auc_TSC_Endpoints"] == t["rows"][3][2] and "max_RLsuccess" in t["values"]


def test_planned_table_and_competence_read_the_planned_successes():
    res = result()
    planned = P.planned_by_method(res, METHODS)
    assert planned["IRL"].tolist() == pytest.approx(np.linspace(0.3, 0.9, 6).tolist())
    t = P.planned_table(planned, METHODS)
    assert [r[2] for r in t["rows"]] == [4] * 5                  # 0.3, 0.42, 0.54, ... : four at 0.5 or more
    comp = P.competence(res, planned, competence_level=0.65)
    assert comp["final"].mean == pytest.approx(res.curves["RL (success)"][:, -1].mean())
    assert comp["competent"] == bool(res.curves["RL (success)"][:, -1].mean() >= 0.65)
    assert P.competence(res, planned, competence_level=0.99)["values"]["competent"] == "not met"


def segmentation(frac, chance):
    return {"frac_ci": mean_ci(frac), "diff_ci": mean_ci(np.array(frac) - np.array(chance)),
            "seg": {"hit": list(frac), "chance": list(chance)}}


def test_c13_parts_follow_the_stated_rules():
    high = segmentation([0.8, 0.9, 0.85, 0.95], [0.3, 0.35, 0.3, 0.4])
    ev = P.c13_evidence(result(hirl_level=0.1), high, 2, competent=True, competence_level=0.5)
    assert list(ev["parts"].values()) == [True, True, True]
    assert list(ev["preconditions"].values()) == [True]
    # chance as high as the fraction: the second part fails; HIRL best: the third part fails
    flat = segmentation([0.8, 0.9, 0.85, 0.95], [0.85, 0.85, 0.9, 0.9])
    ev = P.c13_evidence(result(hirl_level=0.95), flat, 2, competent=False, competence_level=0.5)
    assert list(ev["parts"].values()) == [True, False, False]
    assert list(ev["preconditions"].values()) == [False]
    low = segmentation([0.2, 0.6, 0.4, 0.5], [0.1, 0.2, 0.1, 0.2])
    assert list(P.c13_evidence(result(), low, 2, True, 0.5)["parts"].values())[0] is False


def test_the_table_figure_marks_each_transition_by_whether_it_falls_at_a_collision(fake_tsc):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgba

    seg = P.segmentation_table(FakeSetup(), [7], n_demos=2, tolerance=1)
    fig, ax = plt.subplots()
    P.plot_collisions(ax, SimpleNamespace(domain=SimpleNamespace(config=None)), seg)   # None: the default table
    circles = [ln for ln in ax.lines if ln.get_marker() == "o" and len(ln.get_xdata()) == 1]
    colours = [to_rgba(ln.get_color()) for ln in circles]
    hit, _ = brute_force(7, 1)
    assert len(circles) == len(CASES[7]["transitions"])
    assert colours.count(to_rgba("tab:green")) == int(hit.sum())
    assert colours.count(to_rgba("tab:orange")) == int((~hit).sum())
    crosses = [ln for ln in ax.lines if ln.get_marker() == "x" and len(ln.get_xdata())]
    assert sum(len(ln.get_xdata()) for ln in crosses) == 2        # the first demonstration's two collisions
    plt.close(fig)
