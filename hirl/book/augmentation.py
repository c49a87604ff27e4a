"""The figures and tables of the chapter "State-space augmentation" (``book/augmentation.md``).

The algorithms live in :mod:`hirl.augment` (Algorithm 3, the product MDP, the online
wrapper), :mod:`hirl.mdp` (value iteration) and :mod:`hirl.rl` (Q-learning); this module
composes them into what the chapter shows, one function per figure or table, each returning
data, and a ``plot_*`` function per figure that draws onto given axes. The chapter's world
is :func:`hirl.book.two_goals.two_goal_world`, which the MaxEnt IRL chapter shares
(re-exported here with its map and :func:`~hirl.book.two_goals.goal_augmentation`).
"""

from __future__ import annotations

import numpy as np

from ..augment import BoxRegion, ProgressWrapper, encode_progress, grid_cell_mdp
from ..domains.gridworld.env import GridWorldEnv
from ..figures import draw_grid_values, plot_mean_ci
from ..rl import q_learning
from ..stats import mean_ci
from ..validation import check_int, check_seed
from .two_goals import CORRIDOR_COLUMNS, TWO_GOAL_MAP, goal_augmentation, two_goal_world

__all__ = ["TWO_GOAL_MAP", "CORRIDOR_COLUMNS", "LEFT", "RIGHT", "two_goal_world", "plot_optimal_values",
           "history_counts", "progress_rollout", "plot_progress_rollout", "goal_augmentation",
           "augmented_model_check", "q_learning_comparison", "plot_learning_curves", "q_value_maps",
           "plot_q_value_maps"]

#: The grid world's actions "left" and "right" (0 up, 1 down, 2 left, 3 right).
LEFT, RIGHT = 2, 3


def plot_optimal_values(axes, tg: dict) -> None:
    """Optimal V_0 and first action on the map, one axis per progress value j (``axes[j]``)."""
    env, model = tg["env"], tg["model"]
    n = model.n_cells
    for j, ax in enumerate(axes):
        block = slice(j * n, (j + 1) * n)
        draw_grid_values(ax, env.free, model.cells, tg["V_opt"][0][block], arrows=tg["pi_opt"][0][block],
                         goals=env.goals, start=env.start)
        ax.set_title(f"optimal $V_0$ and action, progress $j = {j}$")


def history_counts(tg: dict, lengths=(1, 5, 10, 20, 50)) -> dict:
    """How many distinct cell sequences (histories) of each length start at the start cell,
    counting every move that the action noise makes possible, against the k + 1 progress
    values that replace them.

    A move is possible from cell s to s' if some action reaches s' with positive probability;
    the number of histories of length t ending in each cell is then the t-th power of that
    0/1 matrix applied to the start. Returns ``counts`` (length -> histories, for every length
    up to the largest asked) and ``header``/``rows``, one row per length asked.
    """
    lengths = [check_int(f"lengths[{i}]", t, low=0) for i, t in enumerate(lengths)]
    if not lengths:
        raise ValueError("lengths must list at least one history length, got none")
    base = grid_cell_mdp(tg["model"])               # the (x, y) MDP: cells only
    adj = (base.P > 0).astype(np.float64)           # (S*A, S): which cells a move can reach
    A = base.n_actions
    step = np.zeros((base.n_states, base.n_states))
    for a in range(A):
        step = np.maximum(step, adj[a::A].toarray())  # cell -> cell, any action
    counts = [1.0]
    paths = (base.initial.copy() > 0).astype(np.float64)
    for t in range(1, max(lengths) + 1):
        paths = step.T @ paths                      # number of distinct histories ending in each cell
        counts.append(float(paths.sum()))
    return {"counts": counts, "header": ["length", "histories", "progress_values"],
            "rows": [[t, counts[t], tg["k"] + 1] for t in lengths]}


def progress_rollout(tg: dict, first_seed: int = 0) -> dict:
    """One rollout of the optimal policy (which sees the cell and j) through
    :class:`~hirl.augment.ProgressWrapper` on a fresh copy of the grid world, the sub-goal
    regions being the goal cells.

    Returns ``cells`` (L+1, 2) and ``progress`` (L+1, k), the bits the wrapper appended to each
    observation; ``offline``, :func:`~hirl.augment.encode_progress` of the same cells (Algorithm
    3 on the whole history: the chapter asserts it equals ``progress``); ``on`` (k,), the step
    at which each bit turned on; ``steps`` = L.
    """
    env, model, pi_opt = tg["env"], tg["model"], tg["pi_opt"]
    regions = [BoxRegion.around(g, 0.5) for g in env.goals]   # the goal cells, in (row, col)
    wrapped = ProgressWrapper(GridWorldEnv(tg["map_text"], noise=tg["noise"], step_reward=tg["step_reward"]),
                              regions)
    obs, _ = wrapped.reset(seed=check_seed("first_seed", first_seed))
    cells_seen, progress_seen = [obs[:2]], [obs[2:]]
    for t in range(tg["world"].horizon):
        j = int(obs[2:].sum())
        a = int(pi_opt[t][j * model.n_cells + model.cell_index(obs[:2])])
        obs, _, terminated, truncated, _ = wrapped.step(a)
        cells_seen.append(obs[:2])
        progress_seen.append(obs[2:])
        if terminated or truncated:
            break
    cells_seen, progress_seen = np.array(cells_seen), np.array(progress_seen)
    return {"cells": cells_seen, "progress": progress_seen, "offline": encode_progress(regions, cells_seen),
            "on": [int(np.argmax(progress_seen[:, i])) for i in range(tg["k"])], "steps": len(cells_seen) - 1}


def plot_progress_rollout(ax, tg: dict, rollout: dict) -> None:
    """The rollout's cells on the map, one colour per progress vector v, the phases drawn
    slightly offset so that both crossings of the corridor show; the goals numbered."""
    env, k = tg["env"], tg["k"]
    cells_seen, progress_seen = rollout["cells"], rollout["progress"]
    ax.imshow(np.where(env.free, 1.0, 0.3), cmap="gray", vmin=0, vmax=1)
    jj = progress_seen.sum(axis=1)
    for j, color in zip(range(k + 1), ["tab:blue", "tab:orange", "tab:green"]):
        pts = cells_seen[jj == j] + 0.15 * (j - 0.5)     # offset the phases so both crossings show
        if len(pts):
            ax.plot(pts[:, 1], pts[:, 0], "o-", ms=4, color=color,
                    label=f"$v$ = {progress_seen[jj == j][0].tolist()}")
    for i, (r_, c_) in enumerate(env.goals):
        ax.text(c_, r_, str(i), ha="center", va="center", color="red", fontweight="bold")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=3, fontsize=8)


def augmented_model_check(tg: dict) -> dict:
    """The product of the ``(x, y)`` MDP with the goal cells' progress against the world model
    that the grid world builds directly. Returns ``aug``, ``max_diff`` (the largest difference
    of a transition probability), ``identical`` (transitions, terminal and start states all
    equal) and ``reachable`` (how many augmented states the start can reach)."""
    world = tg["world"]
    _, aug = goal_augmentation(tg)
    diff = float(abs(aug.mdp.P - world.P).max())
    same = diff == 0.0 and np.array_equal(aug.mdp.terminal, world.terminal) \
        and np.array_equal(aug.mdp.initial, world.initial)
    return {"aug": aug, "max_diff": diff, "identical": same, "reachable": int(aug.reachable().sum())}


def q_learning_comparison(tg: dict, seeds, **settings) -> dict:
    """The paper's Figure 2 question: the same Q-learner (``settings``: episodes, epsilon,
    learning_rate, decay_n0, discount) learns from the true reward seeing the cell only
    (``"xy"``) or the cell and the progress (``"augmented"``), in the same world; each scored
    after every episode by the exact expected true return of its greedy policy.

    Returns both :class:`~hirl.rl.QLearningResult` (``xy``, ``augmented``), ``final`` and
    ``best`` (name -> interval over seeds of the last and the best score),
    ``header``/``rows`` (one row per learner, "x,y" first) and ``curves``, the record of the
    mean curves with their intervals.
    """
    world, model = tg["world"], tg["model"]
    seeds = np.asarray(seeds)
    res_xy = q_learning(world, model.reward, observation=model.cell, seeds=seeds, **settings)   # sees (x, y)
    res_aug = q_learning(world, model.reward, seeds=seeds, **settings)                        # sees (x, y, j)
    final = {"xy": mean_ci(res_xy.curve[:, -1]), "augmented": mean_ci(res_aug.curve[:, -1])}
    best = {"xy": mean_ci(res_xy.curve.max(axis=1)), "augmented": mean_ci(res_aug.curve.max(axis=1))}
    rows = [[label, float(f.mean), float(f.low), float(f.high), float(m.mean), float(m.low), float(m.high),
             tg["v_opt"]] for label, f, m in (("x,y", final["xy"], best["xy"]),
                                              ("x,y,j", final["augmented"], best["augmented"]))]
    return {"xy": res_xy, "augmented": res_aug, "final": final, "best": best,
            "header": ["state", "final_mean", "final_ci_low", "final_ci_high", "max_mean", "max_ci_low",
                       "max_ci_high", "optimum"], "rows": rows,
            "curves": {"episodes": res_xy.eval_episodes, "seeds": seeds, "xy": mean_ci(res_xy.curve).as_dict(),
                       "augmented": mean_ci(res_aug.curve).as_dict()}}


def plot_learning_curves(ax, tg: dict, runs: dict) -> None:
    """Mean and 95% interval of both learners' scores over the episodes, and the optimum."""
    res_xy, res_aug = runs["xy"], runs["augmented"]
    plot_mean_ci(ax, res_aug.eval_episodes, res_aug.curve, label="state (x, y, j)")
    plot_mean_ci(ax, res_xy.eval_episodes, res_xy.curve, label="state (x, y)")
    ax.axhline(tg["v_opt"], color="k", ls="--", lw=1, label="optimum")
    ax.set_xlabel("episode")
    ax.set_ylabel("expected true return")
    ax.legend(loc="center right")


def q_value_maps(tg: dict, runs: dict) -> dict:
    """The learned values max_a Q (mean over seeds) and greedy actions at the end of learning.

    Returns ``panels``: (title, values (cells,), greedy actions (cells,)) for the ``(x, y)``
    learner and for the ``(x, y, j)`` learner at each j; and the fractions of the corridor's
    cells whose greedy action points right before goal 0 (``corridor_right``), left after it
    (``corridor_left``), and right for the ``(x, y)`` learner (``xy_corridor_right``).
    """
    model, corridor = tg["model"], tg["corridor"]
    res_xy, res_aug = runs["xy"], runs["augmented"]
    n = model.n_cells
    Vxy = res_xy.Q.max(axis=2).mean(axis=0)                   # (cells,) mean over seeds
    Qaug = res_aug.Q.mean(axis=0)                             # (world states, A)
    panels = [("(x, y) learner", Vxy, res_xy.Q.mean(axis=0).argmax(axis=1))]
    for j in range(tg["k"]):
        block = slice(j * n, (j + 1) * n)
        panels.append((f"(x, y, j) learner, j = {j}", Qaug[block].max(axis=1), Qaug[block].argmax(axis=1)))
    return {"panels": panels,
            "corridor_right": np.mean([Qaug[c].argmax() == RIGHT for c in corridor]),
            "corridor_left": np.mean([Qaug[n + c].argmax() == LEFT for c in corridor]),
            "xy_corridor_right": np.mean([res_xy.Q.mean(axis=0)[c].argmax() == RIGHT for c in corridor])}


def plot_q_value_maps(axes, tg: dict, maps: dict) -> None:
    """Each panel of :func:`q_value_maps` on the map, one axis each, on one colour scale from 0."""
    env, model = tg["env"], tg["model"]
    vmax = max(p[1].max() for p in maps["panels"])
    for ax, (title, values, arrows) in zip(axes, maps["panels"]):
        draw_grid_values(ax, env.free, model.cells, values, arrows=arrows, goals=env.goals,
                         start=env.start, vmin=0, vmax=vmax)
        ax.set_title(title)
