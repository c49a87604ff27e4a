"""The parking domain's tabular representation: the grid aligned with the parking test,
its partially observed view, and the goal the distance reward measures to.

The learners' feature maps over it (tiles, RBFs) are the experiment's choice and live in
:mod:`hirl.parking` (they are :mod:`hirl.linear_q`'s classes).
"""

from __future__ import annotations

import numpy as np

from ...discretize import UniformDiscretizer
from .env import (
    ACCELERATION,
    CAR_LENGTH,
    CAR_WIDTH,
    DT,
    GAP,
    HEADING_TOLERANCE,
    MAX_SPEED,
    ROOM_XMAX,
    ROOM_XMIN,
    ROOM_YMAX,
    ROOM_YMIN,
    SLOT_DEPTH,
    SLOT_X,
    ParkingConfig,
)

__all__ = ["parking_discretizer", "po_cells", "goal_centre"]


def parking_discretizer(gap: float = GAP, *, x_width: float = 0.1, y_bins_in_slot: int = 2,
                        y_top: float = -0.25, heading_bins_in_tolerance: int = 2,
                        speed_levels: int = 5):
    """A grid over the body-centre (x, y), heading and speed aligned with the parking test.

    Coordinates are :meth:`ParkingSimulator.coordinates` (body centre, heading,
    speed). Bin edges fall on the boundaries of the parked set: the centre's x
    range between the nominal parked cars (``x_width`` is adjusted so that a
    whole number of bins spans it), its y band near the kerb
    (``y_bins_in_slot`` bins) and the +-15 degree heading tolerance
    (``heading_bins_in_tolerance`` bins), so every cell is wholly inside or
    wholly outside it: a cell straddling the boundary lets a model-optimal
    policy "retry" its luck. The speed has one bin per level for
    |level| < ``speed_levels`` (0.03 m/s each; at rest is a bin of its own,
    without which the model lets a stopped car drift), and the outermost bins
    hold the faster levels. The y axis is cut at ``y_top``; edge bins stand for
    everything beyond them (the estimate samples there, see
    :class:`hirl.discretize.UniformDiscretizer`'s ``extent_low``).

    Default at gap 0.6 m: 30 x 10 x 24 x 11 = 79,200 cells (0.1 m, 0.075 m,
    15 degrees, 0.03 m/s).
    """
    cfg = ParkingConfig(gap=gap)
    a = SLOT_X - cfg.gap / 2 + CAR_LENGTH / 2  # centre x range of a car fitting the slot
    b = SLOT_X + cfg.gap / 2 - CAR_LENGTH / 2
    n_in = max(1, int(round((b - a) / x_width)))
    wx = (b - a) / n_in
    lo_x = a - wx * np.ceil((a - (ROOM_XMIN + CAR_WIDTH / 2)) / wx)
    hi_x = b + wx * np.ceil(((ROOM_XMAX - CAR_WIDTH / 2) - b) / wx)
    y0 = ROOM_YMIN + CAR_WIDTH / 2  # centre y band of a car parallel to the kerb in the slot
    y1 = ROOM_YMIN + SLOT_DEPTH - CAR_WIDTH / 2
    wy = (y1 - y0) / y_bins_in_slot
    lo_y = y0 - wy
    hi_y = y1 + wy * np.ceil((y_top - y1) / wy)
    wt = 2 * HEADING_TOLERANCE / heading_bins_in_tolerance
    nt = int(round(2 * np.pi / wt))
    if abs(nt * wt - 2 * np.pi) > 1e-9:
        raise ValueError("heading_bins_in_tolerance must split 30 degrees into bins that tile the circle")
    lo_t = -HEADING_TOLERANCE
    dv = ACCELERATION * DT
    k = int(speed_levels)
    low = [lo_x, lo_y, lo_t, -(k + 0.5) * dv]
    high = [hi_x, hi_y, lo_t + 2 * np.pi, (k + 0.5) * dv]
    bins = [int(round((hi_x - lo_x) / wx)), int(round((hi_y - lo_y) / wy)), nt, 2 * k + 1]
    # edge bins hold everything beyond them: the room's far parts, the faster speeds
    extent_low = [ROOM_XMIN, ROOM_YMIN, lo_t, -MAX_SPEED - dv / 2]
    extent_high = [ROOM_XMAX, ROOM_YMAX, lo_t + 2 * np.pi, MAX_SPEED + dv / 2]
    return UniformDiscretizer(low, high, bins, periodic=[False, False, True, False],
                              extent_low=extent_low, extent_high=extent_high)


def po_cells(disc):
    """(C,) index of each cell's (x, y, theta) sub-cell: what a learner sees of the cell
    under partial observation (``hirl/ParkingPO-v0`` hides the speed)."""
    _, po = disc.project([0, 1, 2])
    return po


def goal_centre(sim) -> np.ndarray:
    """(2,) body-centre (x, y) [m] of the middle of the goal region: the middle of the gap
    between the parked cars, halfway between the kerb and the slot's depth."""
    s0 = np.asarray(sim.reset_batch(1, np.random.default_rng(0))[0])
    return np.array([0.5 * (s0[4] + s0[7]), ROOM_YMIN + 0.5 * SLOT_DEPTH])
