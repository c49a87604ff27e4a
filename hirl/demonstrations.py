"""Demonstrations: the two forms a demonstration takes, one type each.

A demonstration is recorded in one of two forms, and each has one type here:

- :class:`Demonstration` -- one episode of a *continuous* domain: real-valued
  states s_0 .. s_T and the action indices the demonstrator took, with how it
  ended. The continuous domains' demonstrators return lists of these (acrobot's
  swing-up, pinball's planner, the scripted parking controller), validated on
  construction so that the segmentation, the discretized models and the IRL can
  trust their shapes.
- :class:`Demonstrations` -- N demonstrations of a *tabular* MDP as one batch of
  padded index arrays (states (N, L+1), actions (N, L), -1 after each end). The
  grid demonstrator (:func:`hirl.domains.gridworld.expert.grid_demonstrations`) returns it on the world's states; the MaxEnt IRL
  (:mod:`hirl.irl`) builds it from the arrays it is fitted to and checks it on
  the (augmented) MDP it fits (:meth:`Demonstrations.check_on`), which gives the
  (step, state, action) decisions and end flags its objectives sum over. A list
  of continuous :class:`Demonstration` becomes one on a discretized model through
  :func:`hirl.continuous.demo_cells`.

They are two types because they are two things: a continuous episode has no
state index (its states are vectors, of one length each), a tabular batch no
vectors; neither can be written in the other's form without a model between
them. (The synthetic systems of :mod:`hirl.synthetic` return
:class:`hirl.synthetic.LabelledTrajectories`: state trajectories without actions,
labelled with their true switch times and sub-goals, a segmentation benchmark
rather than a demonstration record.)

The domains' experts (``hirl/domains/<name>/expert.py``) import this module for the
types; it imports only :mod:`hirl.mdp` and the argument checks, so the domains stay below
the experiment layer.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from .mdp import TabularMDP
from .validation import WrongTypeError, check_array, check_int, check_seed

__all__ = ["Demonstration", "Demonstrations"]


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One demonstrated episode of a continuous domain, checked on construction.

    Attributes
    ----------
    states : (T + 1, d) float64, finite: states s_0 .. s_T as the domain's
        demonstrator records them (raw acrobot states, pinball observations, full
        parking states with the parked cars' poses).
    actions : (T,) int64 action indices a_0 .. a_{T-1} >= 0, as executed by the
        demonstrator (after its own epsilon-exploration, before the environment's
        noise).
    success : whether the episode ended at the goal (acrobot's bar, pinball's
        target, parking's slot).
    crashed : whether it ended in a failure state (parking's collisions; the
        other domains have none, so False).
    seed : the environment reset seed that replays the episode, where the
        demonstrator records it (parking), else None.
    collisions : (T,) bool ``info["collision"]`` of each step, where the domain
        reports collisions (pinball), else None: ``collisions[t]`` is the move
        from ``states[t]`` to ``states[t + 1]``.
    """

    # The extras are typed fields with neutral defaults rather than an ``info``
    # mapping: each is read by name (a replay needs ``seed``, the collision test
    # ``collisions``), so as fields they are checked here (a seed, T flags), appear
    # in this docstring, and a misspelt one is an error instead of a silent new key.
    states: np.ndarray
    actions: np.ndarray
    success: bool
    crashed: bool = False
    seed: int | None = None
    collisions: np.ndarray | None = None

    def __post_init__(self):
        states = check_array("Demonstration states", self.states, ndim=2)
        raw = np.asarray(self.actions)
        # float actions would be a continuous control passed by mistake, not indices
        if raw.dtype.kind not in "iu":
            raise WrongTypeError(f"Demonstration actions must be integer action indices, got dtype {raw.dtype}")
        actions = check_array("Demonstration actions", raw, ndim=1, dtype=np.int64, low=0)
        if len(states) != len(actions) + 1:
            raise ValueError(f"a Demonstration has one more state than actions (s_0 .. s_T, a_0 .. a_(T-1)); "
                             f"got {len(states)} states and {len(actions)} actions")
        for name in ("success", "crashed"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise WrongTypeError(f"Demonstration {name} must be a bool, got {getattr(self, name)!r}")
        if self.success and self.crashed:
            raise ValueError("a Demonstration cannot both succeed and crash")
        seed = None if self.seed is None else check_seed("Demonstration seed", self.seed)
        collisions = self.collisions
        if collisions is not None:
            collisions = np.asarray(collisions)
            if collisions.dtype != bool or collisions.shape != actions.shape:
                raise ValueError(f"Demonstration collisions must be one bool flag per step, shape {actions.shape}; "
                                 f"got dtype {collisions.dtype} and shape {collisions.shape}")
        # frozen: the checked (and, where needed, converted) values replace the inputs
        for name, value in (("states", states), ("actions", actions), ("success", bool(self.success)),
                            ("crashed", bool(self.crashed)), ("seed", seed), ("collisions", collisions)):
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        """The number of steps T."""
        return len(self.actions)

    @property
    def collision_times(self) -> np.ndarray:
        """Indices ``t + 1`` of the first state after each colliding step ``t``."""
        if self.collisions is None:
            raise ValueError("this demonstration has no collision record (its domain reports none)")
        return np.flatnonzero(self.collisions) + 1


@dataclass(frozen=True, eq=False)
class Demonstrations:
    """N demonstrations of one tabular MDP: padded arrays of state and action indices.

    The one batch type of every tabular learner: the grid demonstrator returns it
    (on the world's states), and the MaxEnt IRL (:mod:`hirl.irl`) builds one from the
    ``(states, actions)`` arrays it is fitted to (on the augmented model's states) and
    checks it on that MDP (:meth:`check_on`). Checked on construction, so that a
    ragged, empty, float or wrongly padded input fails here, naming the problem.

    Attributes
    ----------
    states : (N, L+1) int64 state indices, -1 after each episode's end (a 1-D
        input is one demonstration).
    actions : (N, L) int64 action indices, -1 after the end: ``actions[i, t]`` is -1
        exactly where ``states[i, t + 1]`` is.
    features : None, or a list of N arrays (lengths[i] + 1, p): f(s_t) along each
        demonstration (the grid demonstrator's cell coordinates, which the
        segmentation reads).
    n_discarded : rollouts the demonstrator drew and discarded because they failed
        the task (0 where nothing was discarded).

    Derived on construction: ``lengths`` (N,), the number of actions of each, and the
    decisions ``t``, ``s``, ``a`` (M,): the step, state and action of every
    non-padded step, sorted by step. ``complete`` is None until :meth:`check_on`
    gives, per demonstration, whether it ended in a terminal state or at the horizon
    of that MDP (a demonstration that did neither is a prefix).
    """

    states: np.ndarray
    actions: np.ndarray
    features: list | None = None
    n_discarded: int = 0
    lengths: np.ndarray = field(init=False, repr=False)
    t: np.ndarray = field(init=False, repr=False)
    s: np.ndarray = field(init=False, repr=False)
    a: np.ndarray = field(init=False, repr=False)
    complete: np.ndarray | None = field(init=False, repr=False, default=None)

    def __post_init__(self):
        check_array("states", self.states, finite=False)  # ragged or non-numeric: say so
        check_array("actions", self.actions, finite=False)
        st, ac = np.asarray(self.states), np.asarray(self.actions)
        if st.ndim == 1:
            st, ac = st[None], np.atleast_2d(ac)
        # float indices would be a continuous trajectory (or NaN) passed by mistake
        if st.dtype.kind not in "iu" or ac.dtype.kind not in "iu":
            raise WrongTypeError("demonstration states and actions must be integer arrays")
        if st.ndim != 2 or ac.ndim != 2 or st.shape[0] != ac.shape[0] or st.shape[1] != ac.shape[1] + 1:
            raise ValueError(
                f"demonstrations must be states (N, T+1) and actions (N, T), got {st.shape} and {ac.shape}"
            )
        if ac.shape[0] == 0:
            raise ValueError("at least one demonstration is needed")
        st, ac = st.astype(np.int64), ac.astype(np.int64)
        for what, x in (("state", st), ("action", ac)):
            bad = np.argwhere(x < -1)
            if bad.size:
                i, t = bad[0]
                raise ValueError(f"{what} {x[i, t]} in demonstration {i} at step {t} is neither an index "
                                 f"nor the padding -1")
        if np.any(st[:, 0] < 0):
            raise ValueError("every demonstration needs a start state (states[:, 0] >= 0)")
        act = ac >= 0
        if np.any(act != (st[:, 1:] >= 0)):
            raise ValueError("padding mismatch: actions[:, t] must be -1 exactly when states[:, t+1] is -1")
        if np.any(act[:, 1:] & ~act[:, :-1]):
            raise ValueError("padding (-1) must only come at the end of a demonstration")
        lengths = act.sum(axis=1)
        n_discarded = check_int("n_discarded", self.n_discarded, low=0)
        features = self.features
        if features is not None:
            features = list(features)
            shapes = [np.shape(f) for f in features]
            if len(features) != len(lengths) or any(len(sh) != 2 or sh[0] != L + 1
                                                    for sh, L in zip(shapes, lengths)):
                raise ValueError(f"features must be one (length + 1, p) array per demonstration, lengths "
                                 f"{lengths.tolist()}; got shapes {shapes}")
        # the decisions in step order (stable): the objectives' sums run in this order
        i_, t_ = np.nonzero(act)
        order = np.argsort(t_, kind="stable")
        i_, t_ = i_[order], t_[order]
        for name, value in (("states", st), ("actions", ac), ("features", features), ("n_discarded", n_discarded),
                            ("lengths", lengths), ("t", t_), ("s", st[i_, t_]), ("a", ac[i_, t_])):
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.lengths)

    @property
    def n(self) -> int:
        """The number of demonstrations N."""
        return len(self.lengths)

    @property
    def last_states(self) -> np.ndarray:
        return self.states[np.arange(self.n), self.lengths]

    def check_on(self, mdp: TabularMDP) -> "Demonstrations":
        """These demonstrations, checked on ``mdp``, with ``complete`` set.

        Every state and action must be one of ``mdp``'s, no demonstration may be longer
        than its horizon, continue after a terminal state or make a transition of
        probability 0 (demonstrations recorded on another state space).
        """
        S, A = mdp.n_states, mdp.n_actions
        st, ac, N = self.states, self.actions, self.n
        bad = np.argwhere(st >= S)
        if bad.size:
            i, t = bad[0]
            raise ValueError(
                f"demonstrations leave the state space: state {st[i, t]} in demonstration {i} "
                f"at step {t} is not in [0, {S}) (use -1 only as padding)"
            )
        bad = np.argwhere(ac >= A)
        if bad.size:
            i, t = bad[0]
            raise ValueError(f"action {ac[i, t]} in demonstration {i} at step {t} is not in [0, {A})")
        lengths = self.lengths
        if mdp.horizon is not None and np.any(lengths > mdp.horizon):
            raise ValueError(f"a demonstration has {lengths.max()} steps, more than the horizon {mdp.horizon}")
        term = np.asarray(mdp.terminal, dtype=bool)
        i_, t_ = np.nonzero(ac >= 0)
        s_, a_ = st[i_, t_], ac[i_, t_]
        if np.any(term[s_]):
            j = np.flatnonzero(term[s_])[0]
            raise ValueError(
                f"demonstration {i_[j]} continues after entering terminal state {s_[j]} at step {t_[j]}"
            )
        s2 = st[i_, t_ + 1]
        p = mdp.P[s_ * A + a_, s2]
        p = (p.toarray() if hasattr(p, "toarray") else np.asarray(p)).ravel()
        if np.any(p <= 0):
            j = np.flatnonzero(p <= 0)[0]
            raise ValueError(
                f"demonstration {i_[j]} makes a transition of probability 0 under the MDP at step "
                f"{t_[j]}: s={s_[j]}, a={a_[j]} -> s'={s2[j]} (demonstrations on another state space?)"
            )
        complete = term[st[np.arange(N), lengths]] | (lengths == mdp.horizon if mdp.horizon is not None else False)
        checked = copy.copy(self)
        object.__setattr__(checked, "complete", np.asarray(complete))
        return checked

    def counts(self, S: int, A: int, discount: float = 1.0) -> np.ndarray:
        """Mean (discounted) state-action counts (S, A) per demonstration."""
        c = np.zeros((S, A))
        np.add.at(c, (self.s, self.a), discount ** self.t / self.n)
        return c

    def decisions(self):
        """(t, s, a, w) of every decision, sorted by step; w = 1/N."""
        return self.t, self.s, self.a, np.full(self.s.shape, 1.0 / self.n)
