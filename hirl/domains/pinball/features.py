"""Pinball's tabular representation: the cells of the chapter's models and the features TSC segments."""

from __future__ import annotations

import numpy as np

from ...discretize import UniformDiscretizer
from .env import MAX_VELOCITY, PinballSimulator

__all__ = ["pinball_discretizer", "features", "BINS", "VELOCITY_BOX"]

#: Default bins per coordinate (x, y, xdot, ydot) of :func:`pinball_discretizer`.
BINS = (10, 10, 3, 3)
#: Velocity box cut into bins [velocity units]; beyond it the edge bins reach the
#: +-2 bounds. With 3 bins the middle one is |v| < 0.5 (about at rest: 2.5 pushes),
#: the outer ones moving either way; the demonstrator flies at speed 1.
VELOCITY_BOX = 1.5


def features(states) -> np.ndarray:
    """(n, 4) float64 features for segmentation and policy learning: the state itself
    (x, y, xdot, ydot). Under a constant push the window (x_{t-1}, x_t) is linear in
    free flight; a bounce changes the regime, which is what the paper's C13 is about."""
    return PinballSimulator.coordinates(states)  # the checked state, copied: what the cells see too


def pinball_discretizer(bins=BINS, velocity_box: float = VELOCITY_BOX):
    """The :class:`hirl.discretize.UniformDiscretizer` of (x, y, xdot, ydot): the unit
    square, velocities on ``+-velocity_box`` with edge bins reaching +-2."""
    v = float(velocity_box)
    if not (0 < v <= MAX_VELOCITY):
        raise ValueError(f"velocity_box must lie in (0, {MAX_VELOCITY}], got {velocity_box!r}")
    return UniformDiscretizer([0.0, 0.0, -v, -v], [1.0, 1.0, v, v], bins,
                              extent_low=[0.0, 0.0, -MAX_VELOCITY, -MAX_VELOCITY],
                              extent_high=[1.0, 1.0, MAX_VELOCITY, MAX_VELOCITY])
