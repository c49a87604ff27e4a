"""The figures and tables of the chapter "State-space augmentation" (``book/augmentation.md``).

The algorithms live in :mod:`hirl.augment`, :mod:`hirl.mdp` and :mod:`hirl.rl`; this module
composes them into what the chapter shows, one function per figure or table, each returning
data, with a separate ``plot_*`` function per figure that draws onto given axes.
"""

from __future__ import annotations

__all__ = ["TWO_GOAL_MAP"]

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
