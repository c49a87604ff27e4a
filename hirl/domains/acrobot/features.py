"""The acrobot's tabular representation: its cells, its features and the authors' sub-goals.

The chapter's models and rewards are built on :func:`acrobot_discretizer`'s cells; TSC
segments :func:`features`; :func:`known_regions` are the sub-goals of the authors' code.
"""

from __future__ import annotations

import numpy as np

from ...discretize import UniformDiscretizer
from .env import AcrobotSimulator, observation, tip_height

__all__ = ["acrobot_discretizer", "features", "known_regions", "BINS", "VELOCITY_BOX", "SUBGOAL_HEIGHTS"]

#: Ordered tip-height sub-goals [m] used by the authors' original code (a fact
#: for the chapter's discussion of the sub-goals TSC should find).
SUBGOAL_HEIGHTS = (0.7, 0.75, 0.8, 1.0)

#: Bins per coordinate (theta1, theta2, dtheta1, dtheta2). Even counts put a bin edge
#: at 0 in every coordinate, so the sign of each velocity (what an energy-pumping
#: policy switches on) is constant within a cell.
BINS = (6, 6, 4, 4)
#: Velocity box [rad/s] cut into bins; beyond it the edge bins reach to gymnasium's
#: bounds (4 pi, 9 pi). About the range swing-up trajectories cover (|dtheta1| < 7,
#: |dtheta2| < 12 in 25 demonstrations).
VELOCITY_BOX = (7.0, 12.0)


def features(states) -> np.ndarray:
    """(n, 6) float64 features for segmentation and policy learning: gymnasium's
    observation (cos t1, sin t1, cos t2, sin t2, dt1, dt2), continuous across the angle wrap."""
    return observation(states).astype(np.float64)


def known_regions(centre_states, heights=SUBGOAL_HEIGHTS[:-1]) -> np.ndarray:
    """(k, C) bool: the authors' ordered tip-height sub-goals as cell regions.

    Region ``i`` holds the cells whose centre's tip rises above ``heights[i]`` [m]
    (0.7, 0.75, 0.8); the authors' last sub-goal, 1.0, is the task's success itself
    (the absorbing success state appended by :mod:`hirl.continuous`).
    """
    h = tip_height(np.asarray(centre_states, dtype=np.float64))
    return np.stack([h > float(x) for x in heights])


def acrobot_discretizer(bins=BINS, velocity_box=VELOCITY_BOX):
    """The :class:`hirl.discretize.UniformDiscretizer` of (theta1, theta2, dtheta1, dtheta2):
    periodic angles on [-pi, pi), velocities on ``+-velocity_box`` with edge bins to the bounds."""
    v1, v2 = (float(v) for v in velocity_box)
    lo, hi = AcrobotSimulator.coordinate_low, AcrobotSimulator.coordinate_high  # gymnasium's bounds
    return UniformDiscretizer([-np.pi, -np.pi, -v1, -v2], [np.pi, np.pi, v1, v2], bins,
                              periodic=[True, True, False, False], extent_low=lo, extent_high=hi)
