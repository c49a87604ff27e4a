"""The paper's four discrete domains (Sec. VI-A, VI-D, Fig. 2 and Fig. 8).

Each is a :class:`~hirl.domains.gridworld.env.GridWorldEnv` with a fixed map, registered
with gymnasium. The true reward is the authors': +1 for each goal reached in
order, -0.001 per step; an episode ends when the last goal is reached or after
its step limit.

- **2D-MP-1** (``hirl/MotionPlanning1-v0``): goal "0" in the right room, goal "1"
  in the left room beside the start, one narrow opening between them. The
  opening must be crossed once in each direction, so no stationary policy on
  (row, col) can do the task. Action noise 0.1, the authors' value.
- **2D-MP-2** (``hirl/MotionPlanning2-v0``): the paper does not describe it; ours
  is the same two rooms with *three* ordered goals, alternating sides, so the
  opening is crossed three times and the sequence is longer. Noise 0.1.
- **Two-Rooms** (``hirl/TwoRooms-v0``): a wall with a narrow opening, a reward in
  the second room, then back to the start; 50 steps. The goal sits just beyond
  the opening, so a window of the last two cells (the direction of travel)
  already tells whether it was reached: the paper built this domain for the
  sliding-window baseline.
- **Maze** (``hirl/Maze-v0``): 11 x 10 cells, no noise, one goal, and the free
  cells form a tree, so the path from the start to the goal is unique.
"""

from __future__ import annotations

from .env import GridWorldEnv, parse_map

__all__ = ["DOMAINS", "make_domain", "MP1_MAP", "MP2_MAP", "TWO_ROOMS_MAP", "MAZE_MAP"]

STEP_REWARD = -0.001  # the authors' step cost

MP1_MAP = """
############
#S...#.....#
#....#.....#
#..........#
#....#....0#
#1...#.....#
############
"""

MP2_MAP = """
############
#S...#....0#
#....#.....#
#..........#
#....#.....#
#1...#....2#
############
"""

TWO_ROOMS_MAP = """
###########
#.........#
#.........#
#....S....#
#.........#
#####.#####
#.........#
#....0....#
#.........#
#.........#
###########
"""

# 11 rows x 10 columns; the free cells form a tree (checked in the tests).
MAZE_MAP = """
##########
#S.#.....#
##.#.###.#
#..#...#.#
#.####.#.#
#......#.#
######.#.#
#....#.#.#
#.##.#.#.#
#..#...#0#
##########
"""

_two_rooms_start = parse_map(TWO_ROOMS_MAP)[1]

#: name -> keyword arguments of GridWorldEnv
DOMAINS = {
    "2D-MP-1": dict(ascii_map=MP1_MAP, noise=0.1, step_reward=STEP_REWARD),
    "2D-MP-2": dict(ascii_map=MP2_MAP, noise=0.1, step_reward=STEP_REWARD),
    "Two-Rooms": dict(ascii_map=TWO_ROOMS_MAP, noise=0.1, step_reward=STEP_REWARD, max_steps=50,
                      goals=[parse_map(TWO_ROOMS_MAP)[2][0], _two_rooms_start]),
    "Maze": dict(ascii_map=MAZE_MAP, noise=0.0, step_reward=STEP_REWARD),
}

ENV_IDS = {
    "2D-MP-1": "hirl/MotionPlanning1-v0",
    "2D-MP-2": "hirl/MotionPlanning2-v0",
    "Two-Rooms": "hirl/TwoRooms-v0",
    "Maze": "hirl/Maze-v0",
}


def make_domain(name: str, **overrides) -> GridWorldEnv:
    """The named domain ("2D-MP-1", "2D-MP-2", "Two-Rooms", "Maze")."""
    if name not in DOMAINS:
        raise ValueError(f"unknown domain {name!r}; choose from {sorted(DOMAINS)}")
    return GridWorldEnv(**{**DOMAINS[name], **overrides})
