"""hirl.book.composite_tasks: the worked example's rule, the sequence read off a composite policy, its figure.

The rule is checked on every (previous, next) pair against the order written out by hand,
the sequence on a hand-built composite task whose most likely stopping states are known,
and the whole example against the flat solution of the same task on (cell, progress).
"""

import matplotlib

matplotlib.use("Agg")

from types import SimpleNamespace  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl.augment import grid_cell_mdp  # noqa: E402
from hirl.book.composite_tasks import GoalsInOrder, most_likely_sequence, plot_subtasks  # noqa: E402
from hirl.composite import SubTask, solve_composite, solve_subtask  # noqa: E402
from hirl.domains.gridworld.worlds import make_domain  # noqa: E402
from hirl.mdp import value_iteration  # noqa: E402


@pytest.mark.parametrize("k, paid, last", [(2, {(-1, 0), (0, 1)}, (0, 1)),
                                           (3, {(-1, 0), (0, 1), (1, 2)}, (1, 2))])
def test_goals_in_order_pay_each_next_goal_once_and_end_after_the_last(k, paid, last):
    order = GoalsInOrder(k)
    for prev in range(-1, k):
        for nxt in range(k):
            assert order.reward(prev, nxt, s_stop=7) == (1.0 if (prev, nxt) in paid else 0.0)
            assert order.done(prev, nxt) == ((prev, nxt) == last)


def test_goals_in_order_needs_a_goal():
    with pytest.raises(ValueError, match="n_goals"):
        GoalsInOrder(0)


def _task(moves):
    """A composite task of 2 sub-tasks over 2 states (composite states 0..4, 5 the end) whose
    most likely successor of (state, sub-task) is ``moves[state, sub-task]``."""
    T = np.full((5, 2, 6), 0.1)
    for (c, u), nxt in moves.items():
        T[c, u, nxt] = 0.5
    return SimpleNamespace(transitions=T)


def test_the_sequence_follows_the_most_likely_stops_and_skips_no_ops():
    order = GoalsInOrder(2)
    # start -> goal 0 (stops in composite state 1), goal 0 again from there stays in 1 (a
    # no-op), then goal 1 after goal 0 ends the task
    task = _task({(0, 0): 1, (1, 0): 1})
    policy = np.zeros((4, 5), dtype=np.int64)
    policy[2, 1] = 1
    assert most_likely_sequence(policy, task, order.done, 4) == [0, 1]
    # with two decisions only, the no-op uses up the second and the task does not end
    assert most_likely_sequence(policy, task, order.done, 2) == [0]


def test_the_sequence_refuses_a_policy_shorter_than_its_decisions():
    with pytest.raises(ValueError, match="fewer than max_subtasks"):
        most_likely_sequence(np.zeros((2, 5), dtype=np.int64), _task({}), GoalsInOrder(2).done, 3)


def test_the_worked_example_equals_the_flat_optimum_and_visits_the_goals_in_order():
    env = make_domain("2D-MP-1", noise=0.1, step_reward=-0.001)
    model = env.tabular_model()
    cells = grid_cell_mdp(model)
    goal = [model.cell_index(g) for g in env.goals]
    solved = [solve_subtask(cells, SubTask(f"reach goal {i}", np.full(cells.n_states, -0.001),
                                           np.eye(cells.n_states, dtype=bool)[g])) for i, g in enumerate(goal)]
    order = GoalsInOrder(2)
    v_comp, policy, task = solve_composite(cells, solved, order.reward, order.done, max_subtasks=6)
    V, _, _ = value_iteration(model.mdp, model.reward)
    assert v_comp == pytest.approx(float(model.mdp.initial @ V[0]), abs=1e-9)
    assert most_likely_sequence(policy, task, order.done, 6) == [0, 1]

    fig, axes = plt.subplots(1, 2)
    plot_subtasks(axes, env, model, solved)
    assert [ax.get_title() for ax in axes] == ["reach goal 0: policy and -E[steps]",
                                              "reach goal 1: policy and -E[steps]"]
    plt.close(fig)
