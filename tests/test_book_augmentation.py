"""hirl.book.augmentation: the augmentation chapter's figures and tables, on small cases.

Each test asserts what the chapter reads off the returned data against an independent
computation (an enumeration of histories, a direct call of Q-learning, written-out Q
tables whose answer is known), or a property the data must have if the composition is right.
"""

import matplotlib

matplotlib.use("Agg")

from types import SimpleNamespace  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl.augment import grid_cell_mdp  # noqa: E402
from hirl.book import augmentation as chapter  # noqa: E402
from hirl.mdp import TabularMDP  # noqa: E402
from hirl.rl import q_learning  # noqa: E402
from hirl.stats import mean_ci  # noqa: E402


@pytest.fixture(scope="module")
def tg():
    return chapter.two_goal_world(noise=0.1, step_reward=-0.001)


def test_two_goal_world_corridor_and_the_cells_where_the_phases_disagree(tg):
    model, pi = tg["model"], tg["pi_opt"][0]
    lo, hi = chapter.CORRIDOR_COLUMNS
    free_in_columns = [i for i, (r, c) in enumerate(model.cells) if lo <= c <= hi]
    assert tg["corridor"] == free_in_columns and len(free_in_columns) == hi - lo + 1   # one row wide
    n = model.n_cells
    # the prose: the optimal action in the corridor is "right" before goal 0 and "left" after
    assert all(pi[c] == chapter.RIGHT and pi[n + c] == chapter.LEFT for c in tg["corridor"])
    goals = {model.cell_index(g) for g in tg["env"].goals}
    flips = [pi[c] != pi[n + c] for c in range(n) if c not in goals]
    assert tg["flip"] == np.mean(flips) and len(flips) == n - 2
    assert tg["v_opt"] == float(tg["world"].initial @ tg["V_opt"][0])


def _histories_by_enumeration(model, length):
    """Distinct cell sequences of ``length`` moves from the start, listed one by one."""
    base = grid_cell_mdp(model)
    P = base.dense()                                   # (S, A, S)
    succ = [np.flatnonzero(P[s].sum(axis=0) > 0) for s in range(base.n_states)]
    seqs = [(int(s),) for s in np.flatnonzero(base.initial > 0)]
    for _ in range(length):
        seqs = [q + (int(s2),) for q in seqs for s2 in succ[q[-1]]]
    return len(set(seqs))


def test_history_counts_equal_an_enumeration_of_the_histories(tg):
    hist = chapter.history_counts(tg, lengths=(3, 1, 4))
    assert [r[0] for r in hist["rows"]] == [3, 1, 4] and len(hist["counts"]) == 5
    assert hist["counts"][0] == 1.0
    for t in range(5):
        assert hist["counts"][t] == _histories_by_enumeration(tg["model"], t)
    assert all(r[1] == hist["counts"][r[0]] and r[2] == tg["k"] + 1 for r in hist["rows"])
    with pytest.raises(ValueError, match="lengths must list"):
        chapter.history_counts(tg, lengths=())
    with pytest.raises(ValueError, match=r"lengths\[0\] must be a non-negative integer"):
        chapter.history_counts(tg, lengths=(-1,))


def test_progress_rollout_turns_the_bits_on_in_order_on_the_goals(tg):
    roll = chapter.progress_rollout(tg, first_seed=3)
    bits = roll["progress"]
    assert np.array_equal(bits, roll["offline"])
    assert np.all(np.diff(bits, axis=0) >= 0)                       # never turn off
    assert np.all(bits[:, 1] <= bits[:, 0])                         # in order: v is 1..10..0
    assert roll["on"][0] < roll["on"][1] == roll["steps"]           # goal 1 ends the episode
    for i, t in enumerate(roll["on"]):
        assert tuple(roll["cells"][t]) == tuple(tg["env"].goals[i]) and bits[t - 1, i] == 0


def test_augmented_model_check_tells_identical_from_different(tg):
    check = chapter.augmented_model_check(tg)
    assert check["identical"] and check["max_diff"] == 0.0
    assert tg["model"].n_cells < check["reachable"] <= check["aug"].mdp.n_states
    world = tg["world"]
    no_end = TabularMDP.create(world.P, world.initial, horizon=world.horizon, n_actions=world.n_actions)
    assert not chapter.augmented_model_check(dict(tg, world=no_end))["identical"]


def test_q_learning_comparison_is_the_direct_call_for_both_observations(tg):
    settings = dict(episodes=15, epsilon=0.3, learning_rate=0.1, decay_n0=100, discount=0.9)
    runs = chapter.q_learning_comparison(tg, [4, 5], **settings)
    world, model = tg["world"], tg["model"]
    xy = q_learning(world, model.reward, observation=model.cell, seeds=np.array([4, 5]), **settings)
    aug = q_learning(world, model.reward, seeds=np.array([4, 5]), **settings)
    np.testing.assert_array_equal(runs["xy"].curve, xy.curve)
    np.testing.assert_array_equal(runs["augmented"].curve, aug.curve)
    assert runs["xy"].Q.shape[1] == model.n_cells and runs["augmented"].Q.shape[1] == world.n_states
    assert [r[0] for r in runs["rows"]] == ["x,y", "x,y,j"]
    for row, res in zip(runs["rows"], (xy, aug)):
        assert row[1] == float(mean_ci(res.curve[:, -1]).mean) and row[4] == float(res.curve.max(axis=1).mean())
        assert row[4] >= row[1] and row[7] == tg["v_opt"]
    assert runs["curves"]["seeds"].tolist() == [4, 5]
    np.testing.assert_array_equal(runs["curves"]["xy"]["mean"], xy.curve.mean(axis=0))


def test_q_value_maps_read_the_corridor_of_written_out_q_tables(tg):
    n, A, corridor = tg["model"].n_cells, 4, tg["corridor"]
    # two seeds; greedy "right" everywhere for the (x, y) learner; the augmented learner
    # "right" in phase 0 and "left" in phase 1 but for one corridor cell of phase 1
    Q_xy = np.zeros((2, n, A))
    Q_xy[:, :, chapter.RIGHT] = 1.0
    Q_aug = np.zeros((2, 2 * n, A))
    Q_aug[:, :n, chapter.RIGHT] = 2.0
    Q_aug[:, n:, chapter.LEFT] = 3.0
    Q_aug[:, n + corridor[0], chapter.LEFT] = 0.0
    Q_aug[:, n + corridor[0], 0] = 1.0
    runs = {"xy": SimpleNamespace(Q=Q_xy), "augmented": SimpleNamespace(Q=Q_aug)}
    maps = chapter.q_value_maps(tg, runs)
    assert maps["corridor_right"] == 1.0 and maps["xy_corridor_right"] == 1.0
    assert maps["corridor_left"] == pytest.approx(1 - 1 / len(corridor))
    titles = [p[0] for p in maps["panels"]]
    assert titles == ["(x, y) learner", "(x, y, j) learner, j = 0", "(x, y, j) learner, j = 1"]
    assert np.all(maps["panels"][2][1][np.arange(n) != corridor[0]] == 3.0)
    fig, axes = plt.subplots(1, 3)
    chapter.plot_q_value_maps(axes, tg, maps)
    assert [ax.images[0].get_clim() for ax in axes] == [(0, 3.0)] * 3     # one colour scale
    plt.close(fig)
