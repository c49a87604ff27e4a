"""The two-goal grid world that the augmentation and MaxEnt IRL chapters share.

The paper's example of a task that is not Markov in the cell (Sec. IV): a start, a goal
in the right room, then a goal in the left one, so the corridor between the rooms is
crossed rightwards before the first goal and leftwards after it. ``book/augmentation.md``
shows why the state must be augmented with the progress through the goals there, and
``book/maxent_irl.md`` fits its segment features on the same world; both build it with
:func:`two_goal_world` and :func:`goal_augmentation`, so neither chapter's module imports
the other's.
"""

from __future__ import annotations

import numpy as np

from ..augment import augment_mdp, grid_cell_mdp
from ..domains.gridworld.env import GridWorldEnv
from ..mdp import value_iteration

__all__ = ["TWO_GOAL_MAP", "CORRIDOR_COLUMNS", "two_goal_world", "goal_augmentation"]

#: The paper's two-goal grid world (S start, goal 0 in the right room, then goal 1 in the
#: left one, # walls): its corridor is crossed rightwards before goal 0 and leftwards after,
#: so the task is not Markov in the cell. The MaxEnt IRL chapter fits its segment features here.
TWO_GOAL_MAP = """
#############
#1...###....#
#....###....#
#S.........0#
#....###....#
#....###....#
#############
"""

#: The columns of :data:`TWO_GOAL_MAP` between the two rooms (the corridor), inclusive.
CORRIDOR_COLUMNS = (5, 7)


def two_goal_world(noise: float, step_reward: float, map_text: str = TWO_GOAL_MAP) -> dict:
    """The grid world of ``map_text`` and its optimum: value iteration on the world states
    (cell, progress j), where j counts the goals reached in order.

    Returns ``env``, ``model`` (its :class:`~hirl.domains.gridworld.env.GridModel`), ``world`` (the
    world MDP), ``V_opt``, ``Q_opt``, ``pi_opt`` (value iteration's, per step), ``v_opt`` (the
    optimal expected return from the start), ``k`` (the number of goals), ``corridor`` (the
    cell indices in :data:`CORRIDOR_COLUMNS`), ``flip`` (the fraction of non-goal cells where
    the optimal first action differs between j = 0 and j = 1: where no policy on the cell
    alone can be optimal) and the arguments, so that the same world can be made again.
    """
    env = GridWorldEnv(map_text, noise=noise, step_reward=step_reward)
    model = env.tabular_model()          # world states (cell, progress)
    world = model.mdp
    V_opt, Q_opt, pi_opt = value_iteration(world, model.reward)
    lo, hi = CORRIDOR_COLUMNS
    goals = [model.cell_index(g) for g in env.goals]
    flip = np.mean([pi_opt[0][c] != pi_opt[0][model.n_cells + c] for c in range(model.n_cells)
                    if c not in goals])
    return {"env": env, "model": model, "world": world, "V_opt": V_opt, "Q_opt": Q_opt, "pi_opt": pi_opt,
            "v_opt": float(world.initial @ V_opt[0]), "k": len(env.goals),
            "corridor": [model.cell_index(rc) for rc in model.cells if lo <= rc[1] <= hi], "flip": flip,
            "noise": noise, "step_reward": step_reward, "map_text": map_text}


def goal_augmentation(tg: dict):
    """``(base, aug)``: the ``(x, y)`` MDP of the cells (no terminal state) and its product
    with the progress values (:func:`~hirl.augment.augment_mdp`), the sub-goal regions being
    the goal cells and the episode ending when the last one is reached."""
    env, model = tg["env"], tg["model"]
    base = grid_cell_mdp(model)                       # (x, y): no terminal state
    in_region = np.zeros((tg["k"], base.n_states), dtype=bool)
    for i, g in enumerate(env.goals):
        in_region[i, model.cell_index(g)] = True
    return base, augment_mdp(base, in_region, terminal_on_completion=True)
