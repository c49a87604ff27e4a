"""The methods, one registry: where a method's name becomes its learning problem.

Every method the book compares is one :class:`Method` of :data:`METHODS`, in the
book's order, with how it is built on each kind of task:

- ``grid``: from :class:`hirl.methods.GridInputs` (a grid world's true model, its
  demonstrations and sub-goal cells) to a :class:`hirl.methods.LearningProblem`;
- ``continuous``: from :class:`hirl.continuous.RewardInputs` (a continuous domain's
  estimated model, its demonstrations as cells and sub-goal regions) to a
  :class:`hirl.continuous.ContinuousProblem`.

A method without a form for a kind (the sliding window and K-RL exist on the grids only,
the success reward on the continuous domains only) says so when asked for it.
:func:`build` is the one call that turns a name into a problem; the replications of
:mod:`hirl.experiment` and the parking conditions (:func:`hirl.parking.run_parking_condition`)
use it. ``segmented`` methods need the learned sub-goals, and :func:`build` refuses
inputs without them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from . import continuous as HC
from . import methods as M

__all__ = ["Method", "METHODS", "build", "segmented", "names"]

KINDS = ("grid", "continuous")


@dataclass(frozen=True)
class Method:
    """One method: its name, whether it needs the learned sub-goals, and its builders
    (None where the method has no form on that kind of task)."""

    name: str
    segmented: bool
    grid: Callable | None = None
    continuous: Callable | None = None


def _continuous_svm(kernel: str):
    def build_svm(x: HC.RewardInputs) -> HC.ContinuousProblem:
        if x.demos is None:
            raise ValueError("the SVM policies need the demonstrations themselves (RewardInputs.demos)")
        return HC.svm_problem(x.demos, x.setup.featurize, kernel, random_state=x.seed,
                              **dict((x.svm_kwargs or {}).get(kernel, {})))
    return build_svm


def _continuous_rl(x: HC.RewardInputs) -> HC.ContinuousProblem:
    # the paper's RL baseline on a continuous task is the squared distance to the goal;
    # without a distance it is the success reward under the name RL
    return HC.success_problem(x, "RL") if x.distance is None else HC.distance_problem(x.model, x.setup, x.distance)


_TABLE = (
    Method("RL", False, grid=lambda x: M.rl_problem(x.model), continuous=_continuous_rl),
    Method("RL (success)", False, continuous=HC.success_problem),
    Method("IRL", False, grid=lambda x: M.irl_problem(x.model, x.demos),
           continuous=lambda x: HC.irl_problem(x.model, x.states, x.actions, x.discount, x.horizon, ends=x.ends,
                                               tol=x.fit_tol)),
    Method("TSC+Endpoints", True, grid=lambda x: M.tsc_endpoints_problem(x.model, x.cells),
           continuous=lambda x: HC.tsc_endpoints_problem(x.model, x.regions, x.centres, x.setup.centre_features(),
                                                         discount=x.discount, ends=x.ends)),
    Method("HIRL", True, grid=lambda x: M.hirl_problem(x.model, x.demos, x.cells),
           continuous=lambda x: HC.hirl_problem(x.model, x.states, x.actions, x.regions, x.discount, x.horizon,
                                                ends=x.ends, tol=x.fit_tol)),
    Method("HIRL [f; v]", True, grid=lambda x: M.hirl_problem(x.model, x.demos, x.cells, features="progress"),
           continuous=lambda x: HC.hirl_problem(x.model, x.states, x.actions, x.regions, x.discount, x.horizon,
                                                features="progress", ends=x.ends)),
    Method("Sliding window", False, grid=lambda x: M.sliding_window_problem(x.model, x.window)),
    Method("K-RL", True, grid=lambda x: M.k_rl_problem(x.model, x.cells)),
    Method("Oracle", False, grid=lambda x: M.oracle_problem(x.model, x.demos, x.goals), continuous=HC.oracle_problem),
    Method("SVM (linear)", False, grid=lambda x: M.svm_policy(x.model, x.demos, "linear", random_state=x.seed),
           continuous=_continuous_svm("linear")),
    Method("SVM (RBF)", False, grid=lambda x: M.svm_policy(x.model, x.demos, "rbf", random_state=x.seed),
           continuous=_continuous_svm("rbf")),
)
#: name -> :class:`Method`, in the book's order
METHODS = {m.name: m for m in _TABLE}


def _kind(inputs) -> str:
    if isinstance(inputs, M.GridInputs):
        return "grid"
    if isinstance(inputs, HC.RewardInputs):
        return "continuous"
    raise TypeError(f"inputs must be GridInputs or RewardInputs, got {type(inputs).__name__}")


def names(kind: str) -> list[str]:
    """The methods that have a form on ``kind`` ("grid" or "continuous"), in the book's order."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    return [m.name for m in _TABLE if getattr(m, kind) is not None]


def segmented(methods) -> bool:
    """Whether any of ``methods`` needs the learned sub-goals (so a replication runs TSC)."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; choose from {list(METHODS)}")
    return any(METHODS[m].segmented for m in methods)


def build(method: str, inputs):
    """The learning problem of ``method`` built from ``inputs`` (:class:`hirl.methods.GridInputs`
    or :class:`hirl.continuous.RewardInputs`) in one replication."""
    kind = _kind(inputs)
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose from {names(kind)}")
    entry = METHODS[method]
    builder = getattr(entry, kind)
    if builder is None:
        raise ValueError(f"{method} has no {kind} form; the {kind} methods are {names(kind)}")
    if entry.segmented:
        missing = inputs.cells is None if kind == "grid" else (inputs.regions is None or inputs.centres is None)
        if missing:
            raise ValueError(f"{method} needs the learned sub-goals "
                             f"({'cells' if kind == 'grid' else 'regions and centres'})")
    return builder(inputs)
