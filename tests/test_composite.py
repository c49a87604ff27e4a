"""hirl.composite: sub-task outcomes and the composite optimum on hand-checkable grids."""

import numpy as np
import pytest

from hirl.augment import grid_cell_mdp
from hirl.composite import SubTask, solve_composite, solve_subtask
from hirl.domains.gridworld.env import GridWorldEnv
from hirl.mdp import value_iteration

CORRIDOR = """
########
#1.S..0#
########
"""


def setup(noise=0.0):
    env = GridWorldEnv(CORRIDOR, noise=noise, step_reward=-0.01)
    model = env.tabular_model()
    cells = grid_cell_mdp(model)
    goals = [model.cell_index(g) for g in env.goals]
    tasks = [SubTask(f"g{i}", np.full(cells.n_states, -0.01), np.eye(cells.n_states, dtype=bool)[g])
             for i, g in enumerate(goals)]
    return env, model, cells, goals, [solve_subtask(cells, t) for t in tasks]


def test_deterministic_outcomes_and_steps():
    env, model, cells, goals, solved = setup()
    s0 = int(np.argmax(cells.initial))
    # start (1,3): goal 0 at (1,6) is 3 steps right, goal 1 at (1,1) 2 steps left
    assert solved[0].steps[s0] == pytest.approx(3) and solved[1].steps[s0] == pytest.approx(2)
    assert solved[0].outcome[s0, goals[0]] == pytest.approx(1)
    assert solved[0].value[s0] == pytest.approx(-0.03)
    np.testing.assert_allclose(solved[1].outcome.sum(axis=1), 1.0)


def test_composite_matches_the_flat_optimum_under_noise():
    env, model, cells, goals, solved = setup(noise=0.2)
    v, policy, _ = solve_composite(
        cells, solved, lambda p, n, s: 1.0 if (p, n) in ((-1, 0), (0, 1)) else 0.0,
        lambda p, n: (p, n) == (0, 1))
    V, _, _ = value_iteration(model.mdp.with_horizon(400), model.reward)
    assert v == pytest.approx(float(model.mdp.initial @ V[0]), abs=1e-6)
    assert policy[0, 0] == 0      # goal 0 first


def test_stopping_rule_that_never_holds_raises():
    env, model, cells, goals, _ = setup()
    with pytest.raises(ValueError, match="never holds"):
        solve_subtask(cells, SubTask("none", np.zeros(cells.n_states), np.zeros(cells.n_states, bool)))
    with pytest.raises(ValueError, match="has shape"):
        solve_subtask(cells, SubTask("bad", np.zeros(cells.n_states), np.zeros(3, bool)))
