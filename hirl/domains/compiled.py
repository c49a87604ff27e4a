"""The interface between a simulator and the in-simulator learners.

A simulator that wants to be learned in by :mod:`hirl.linear_q` (and its one-hot case
:mod:`hirl.simulated_rl`) hands over its step and coordinate functions as numba
kernels plus a parameter vector, in a :class:`CompiledDomain`. It lives here, beside
the environments, so that an environment can build its own (``parking_domain``)
without importing the learners: the domain layer knows nothing of the experiment layer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["CompiledDomain"]


@dataclass(frozen=True, eq=False)
class CompiledDomain:
    """A batch domain with numba kernels for the learner's inner loop.

    step : njit ``(s (D,), a int, u float, params, out (D,)) -> int`` status.
    coordinates : njit ``(s (D,), params, out (d,)) -> None``.
    params : float64 parameter vector passed to both.
    n_actions, max_steps, coord_dim : ints.
    reset_batch : ``(n, rng) -> (n, D)`` start states (Python).
    simulator : the batch domain the evaluator rolls out in (``RolloutEvaluator``).
    """

    step: Any
    coordinates: Any
    params: np.ndarray
    n_actions: int
    max_steps: int
    coord_dim: int
    reset_batch: Callable
    simulator: Any
