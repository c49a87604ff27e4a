"""The worked example of the chapter "From sub-tasks to composite tasks" (``book/composite_tasks.md``).

The composite task itself is :mod:`hirl.composite`; this module holds what the chapter
adds on top of it: the rule of the worked example (the goals, in order), reading the
composite policy off as a sequence of sub-tasks, and the figure of the solved sub-tasks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..figures import draw_grid_values
from ..validation import check_int

__all__ = ["GoalsInOrder", "most_likely_sequence", "plot_subtasks"]


@dataclass(frozen=True)
class GoalsInOrder:
    """The global reward ``R_c`` and stopping rule ``T_c`` of "visit goals 0, 1, ..., k-1 in order",
    with sub-task ``i`` the walk to goal ``i``.

    Running sub-task ``nxt`` right after ``prev`` (-1 at the start) pays 1 when ``nxt`` is the
    next goal of the order, whatever state it stops in, and 0 otherwise; the task ends when the
    last goal is run right after the one before it. The methods have the signatures
    :func:`hirl.composite.solve_composite` expects.
    """

    n_goals: int

    def __post_init__(self):
        check_int("n_goals", self.n_goals, low=1)

    def reward(self, prev: int, nxt: int, s_stop: int) -> float:
        return 1.0 if nxt == prev + 1 and 0 <= nxt < self.n_goals else 0.0

    def done(self, prev: int, nxt: int) -> bool:
        return (prev, nxt) == (self.n_goals - 2, self.n_goals - 1)


def most_likely_sequence(policy: np.ndarray, task, done, max_subtasks: int) -> list:
    """The sub-tasks the composite ``policy`` (decisions, composite states) runs when every
    sub-task stops in its most likely composite state, from the start state 0.

    Re-running a sub-task that has already stopped costs nothing and changes nothing, so value
    iteration may schedule such no-ops; they are skipped. The sequence ends with the sub-task
    after which ``done(prev, next)`` ends the task, or after ``max_subtasks`` decisions.
    """
    max_subtasks = check_int("max_subtasks", max_subtasks, low=1)
    if policy.shape[0] < max_subtasks:
        raise ValueError(f"the policy has {policy.shape[0]} decisions, fewer than max_subtasks = {max_subtasks}")
    sequence, state, prev = [], 0, -1
    for t in range(max_subtasks):
        u = int(policy[t, state])
        if done(prev, u):
            sequence.append(u)
            break
        nxt = int(np.argmax(task.transitions[state, u]))
        if nxt != state:
            sequence.append(u)
        state, prev = nxt, u
    return sequence


def plot_subtasks(axes, env, model, solved) -> None:
    """One panel per solved sub-task: its policy (arrows) over minus the expected steps until it stops."""
    for ax, st in zip(axes, solved):
        draw_grid_values(ax, env.free, model.cells, -st.steps, arrows=st.policy, goals=env.goals,
                         start=env.start)
        ax.set_title(f"{st.task.name}: policy and -E[steps]")
