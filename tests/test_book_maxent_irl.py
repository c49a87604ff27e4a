"""hirl.book.maxent_irl: the MaxEnt IRL chapter's checks and tables, on small cases.

Each test asserts what the chapter's prose reads off the returned data, or a property the
data must have if the composition is right (rows complete and ordered, columns that agree
with the arrays they summarise, values that a direct call of the algorithm gives again).
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl.augment import grid_cell_mdp  # noqa: E402
from hirl.book import maxent_irl as chapter  # noqa: E402
from hirl.book.two_goals import TWO_GOAL_MAP  # noqa: E402
from hirl.domains.gridworld.env import GridWorldEnv  # noqa: E402
from hirl.irl import planned_outcomes  # noqa: E402
from hirl.maxent_checks import deterministic_mdp, enumerate_trajectories, room_problem  # noqa: E402
from hirl.mdp import expected_return, value_iteration  # noqa: E402


def test_gradient_points_check_each_objective_against_finite_differences():
    g = chapter.gradient_points(first_seed=3)
    assert g["h"] == 1e-6   # the step the chapter glues is the one used
    names = [f"{v}, {o}" for v, o in chapter.GRADIENT_OBJECTIVES]
    assert list(g["points"]) == names and list(g["errors"]) == names
    for name, (fd, an) in g["points"].items():
        assert g["errors"][name] == np.max(np.abs(fd - an))
        assert g["errors"][name] < 1e-6
    # each objective really is another gradient (stochastic dynamics: the likelihood's has the
    # re-anchoring correction, the dual's not), so the check did not test one three times
    an = [g["points"][n][1] for n in names]
    assert np.abs(an[0] - an[1]).max() > 1e-3 and np.abs(an[0] - an[2]).max() > 1e-3


def test_deterministic_enumeration_lists_every_trajectory_and_every_variant_matches():
    det = chapter.deterministic_enumeration(first_seed=0)
    assert det["n_trajectories"] == len(enumerate_trajectories(deterministic_mdp()))
    assert det["max_abs_error"] < 1e-10


def test_brute_force_table_rows_and_the_2008_subtlety():
    bf = chapter.brute_force_table(3, first_seed=5)
    assert [r[0] for r in bf["rows"]] == [5, 6, 7]
    assert all(len(r) == len(bf["header"]) for r in bf["rows"])
    assert [r[1] for r in bf["rows"]] == bf["trajectory_error"]
    assert [r[2] for r in bf["rows"]] == bf["gaps_2008"]
    assert max(bf["trajectory_error"]) < 1e-10       # "trajectory" is the exact marginal
    assert min(bf["gaps_2008"]) > 1e-2                # the 2008 algorithm is not, with noise
    exact, v2008, causal = bf["example"]              # the first seed's
    assert bf["rows"][0][2] == pytest.approx(np.abs(v2008 - exact).sum(), abs=1e-15)
    assert bf["rows"][0][3] == pytest.approx(np.abs(causal - exact).sum(), abs=1e-15)
    S, A, T = bf["shape"]
    # no terminal state: every model visits T + 1 states in expectation
    for D in bf["example"]:
        assert D.shape == (S,) and D.sum() == pytest.approx(T + 1, abs=1e-12)


def test_peer_comparison_agrees_with_irl_maxent_and_reports_its_own_arrays():
    peer = chapter.peer_comparison(first_seed=1, size=4, slip=0.3)
    for v in ("2008", "causal"):
        assert peer[f"ours_{v}"].shape == peer[f"peer_{v}"].shape == (16,)
        assert peer[f"max_abs_diff_{v}"] == np.max(np.abs(peer[f"ours_{v}"] - peer[f"peer_{v}"]))
        assert peer[f"max_abs_diff_{v}"] < 1e-9
    assert peer["world"].size == 4 and peer["world"].p_slip == 0.3


def test_recovery_table_rows_summarise_the_fits_in_the_order_given():
    rec = chapter.recovery_table(0.1, [200, 5], n_seeds=2, first_seed=0)
    assert [r[0] for r in rec["rows"]] == [200, 5]
    assert rec["agree"].shape == rec["regret"].shape == (2, 2)
    for i, row in enumerate(rec["rows"]):
        assert row[1] == pytest.approx(rec["agree"][i].mean()) and row[4] == pytest.approx(rec["regret"][i].mean())
        assert row[2] <= row[1] <= row[3] and row[5] <= row[4] <= row[6]
    assert np.all((rec["agree"] >= 0) & (rec["agree"] <= 1))
    assert np.all(rec["regret"] >= -1e-9)              # nothing plans better than the optimum
    room, F, theta = room_problem(0.1)
    _, _, pi = value_iteration(room, F @ theta)
    assert rec["best"] == expected_return(room, pi, F @ theta)
    assert rec["agree"][0].min() >= 0.9                 # 200 demonstrations recover the policy


def test_offset_table_is_complete_and_the_absorbing_optimum_ignores_the_shift():
    off = chapter.offset_table([1.0, -1.0, 0.0], 2, n_cells=6, slip=0.1, demos=10, epsilon=0.1, l2=0.1)
    assert [(r[0], r[1]) for r in off["rows"]] == [(e, c) for e in ("zero", "absorbing") for c in (1.0, -1.0, 0.0)]
    assert len(off["header"]) == len(off["rows"][0]) == 11
    assert sorted(off["ci"]) == sorted((e, k, i) for e in ("zero", "absorbing") for k in chapter.OUTCOMES
                                       for i in range(3))
    for row in off["rows"]:
        assert row[2] + row[5] + row[8] == pytest.approx(1.0, abs=1e-9)   # the outcomes partition
    absorbing = [r[2] for r in off["rows"] if r[0] == "absorbing"]
    assert max(absorbing) - min(absorbing) < 1e-12
    zero = [r[2] for r in off["rows"] if r[0] == "zero"]
    assert max(zero) - min(zero) > 0.1                 # with ends worth 0 the shift decides
    mdp, succ = off["mdp"], off["success"]
    assert succ == 6 and off["ci"]["zero", "failure", 2].mean == off["rows"][2][5]
    true_r = np.zeros((mdp.n_states, 3))
    true_r[:succ] = mdp.dense()[:succ, :, succ]
    assert off["true_outcomes"] == planned_outcomes(mdp, true_r, [succ], discount=mdp.discount,
                                                    horizon=mdp.horizon)
    report = chapter.offset_report(off, 2).splitlines()
    assert len(report) == 2 + len(off["rows"]) and report[1].startswith("zero         +1.0")


def test_segment_features_table_returns_are_the_fitted_rewards_planned():
    seg = chapter.segment_features_table(1, n_demos=5, expert_epsilon=0.3, l2=0.1, noise=0.1,
                                         step_reward=-0.001, first_seed=2)
    assert seg["names"][0] == "IRL on (x, y)" and seg["names"][1:] == list(chapter.SEGMENT_FEATURES)
    assert [r[0] for r in seg["rows"]] == seg["names"]
    model = GridWorldEnv(TWO_GOAL_MAP, noise=0.1, step_reward=-0.001).tabular_model()
    world = model.mdp
    V, _, _ = value_iteration(world, model.reward)
    assert seg["v_opt"] == float(world.initial @ V[0]) and all(r[4] == seg["v_opt"] for r in seg["rows"])
    # planned again from the stored rewards of the first (here the only) seed
    for name in chapter.SEGMENT_FEATURES:              # on the augmented states = the world's
        pi = value_iteration(seg["aug"].mdp, seg["fitted"][name])[2]
        assert seg["returns"][name][0] == expected_return(world, pi, model.reward)
    pi = value_iteration(grid_cell_mdp(model), seg["fitted"]["IRL on (x, y)"])[2]
    assert seg["returns"]["IRL on (x, y)"][0] == expected_return(world, pi[:, model.cell], model.reward)
    for name in seg["names"]:
        assert seg["returns"][name][0] <= seg["v_opt"] + 1e-9
    xy = chapter.xy_baseline_summary(seg)
    assert model.cell_index(xy["top"]) == int(np.argmax(seg["fitted"]["IRL on (x, y)"]))
    assert xy["both"] <= xy["goal0"] <= 1


def test_plots_draw_the_returned_data():
    bf = chapter.brute_force_table(1, first_seed=0)
    fig, ax = plt.subplots()
    chapter.plot_brute_force_example(ax, bf["example"], horizon=bf["shape"][2])
    heights = np.array([p.get_height() for p in ax.patches]).reshape(3, -1)
    np.testing.assert_array_equal(heights, np.array(bf["example"]))
    assert ax.get_ylabel() == "expected visits, $t = 0..4$"
    plt.close(fig)
    g = chapter.gradient_points(first_seed=0)
    fig, ax = plt.subplots()
    chapter.plot_gradient_points(ax, g["points"])
    lines = ax.get_lines()
    assert len(lines) == 4                                # one per objective and the diagonal
    np.testing.assert_array_equal(lines[0].get_xdata(), g["points"]["causal, likelihood"][0])
    lo, hi = lines[-1].get_xdata()
    assert lo == min(min(fd.min(), an.min()) for fd, an in g["points"].values())
    assert hi == max(max(fd.max(), an.max()) for fd, an in g["points"].values())
    plt.close(fig)


@pytest.mark.parametrize("call, match", [
    (lambda: chapter.brute_force_table(0), "n_seeds must be a positive integer"),
    (lambda: chapter.brute_force_table(2, first_seed=-1), "first_seed must be a non-negative"),
    (lambda: chapter.recovery_table(0.1, [], 2), "demonstrations must list"),
    (lambda: chapter.recovery_table(0.1, [5, 0], 2), r"demonstrations\[1\] must be a positive integer"),
    (lambda: chapter.offset_table([0.0, 0.0], 2, n_cells=6, slip=0.1, demos=5, epsilon=0.1, l2=0.1),
     "offsets must be distinct"),
    (lambda: chapter.offset_table([0.0], 2, n_cells=6, slip=0.1, demos=5, epsilon=1.5, l2=0.1),
     r"epsilon must lie in \[0, 1\]"),
    (lambda: chapter.gradient_points(h=0.0), "h must be > 0"),
    (lambda: chapter.segment_features_table(1, n_demos=5, expert_epsilon=-0.1, l2=0.1, noise=0.1,
                                            step_reward=0.0), r"expert_epsilon must lie in \[0.0, 1.0\]"),
])
def test_bad_arguments_are_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()
