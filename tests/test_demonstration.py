"""The one demonstrated-episode type of the continuous domains (hirl.demonstrations.Demonstration)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hirl.demonstrations import Demonstration


def demo(T=3, d=4, **kw):
    args = dict(states=np.zeros((T + 1, d)), actions=np.arange(T) % 2, success=True)
    args.update(kw)
    return Demonstration(**args)


def test_a_valid_demonstration_keeps_its_data_and_defaults():
    d = demo(T=4, states=np.arange(15.0).reshape(5, 3), actions=np.array([0, 2, 1, 1], dtype=np.int32))
    assert len(d) == 4 and d.states.shape == (5, 3) and d.states.dtype == np.float64
    assert d.actions.dtype == np.int64 and list(d.actions) == [0, 2, 1, 1]
    assert d.success is True and d.crashed is False and d.seed is None and d.collisions is None
    assert type(demo(success=np.bool_(False)).success) is bool  # numpy flags become Python bools
    assert demo(seed=np.int64(12)).seed == 12 and type(demo(seed=np.int64(12)).seed) is int
    # float64 states and int64 actions are kept as they are, not copied: no number can move
    s, a = np.ones((3, 2)), np.array([1, 0])
    d = Demonstration(s, a, False)
    assert d.states is s and d.actions is a
    assert len(demo(T=0)) == 0  # an episode that starts at its end has one state and no action


def test_a_demonstration_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        demo().success = False


@pytest.mark.parametrize("kw, error, match", [
    (dict(states=np.zeros((3, 4))), ValueError, "one more state than actions.*3 states and 3 actions"),
    (dict(states=np.zeros(4)), ValueError, "states must be 2-D"),
    (dict(states=np.array([[0.0], [np.nan], [0.0], [1.0]])), ValueError, "states contains NaN"),
    (dict(actions=np.array([0.0, 1.0, 1.0])), TypeError, "integer action indices, got dtype float64"),
    (dict(actions=np.array([True, False, True])), TypeError, "integer action indices, got dtype bool"),
    (dict(actions=np.zeros((3, 1), dtype=int)), ValueError, "actions must be 1-D"),
    (dict(actions=np.array([0, -1, 1])), ValueError, "actions must be >= 0"),
    (dict(success=1), TypeError, "success must be a bool, got 1"),
    (dict(crashed="no"), TypeError, "crashed must be a bool"),
    (dict(crashed=True), ValueError, "cannot both succeed and crash"),
    (dict(seed=-2), ValueError, "seed must be a non-negative integer"),
    (dict(collisions=np.zeros(2, dtype=bool)), ValueError, r"one bool flag per step, shape \(3,\)"),
    (dict(collisions=np.zeros(3)), ValueError, "got dtype float64"),
])
def test_bad_demonstrations_are_refused_with_the_reason(kw, error, match):
    with pytest.raises(error, match=match):
        demo(**kw)


def test_collision_times_are_the_states_after_colliding_steps():
    d = demo(T=5, collisions=np.array([False, True, False, False, True]))
    assert list(d.collision_times) == [2, 5]
    with pytest.raises(ValueError, match="no collision record"):
        demo().collision_times


def test_every_continuous_demonstrator_returns_the_one_type():
    from hirl.envs import acrobot, pinball
    from hirl.parking import demonstrate

    a, = acrobot.demonstrations(1, seed=0)
    p, = pinball.demonstrations(1, seed=0)
    k, = demonstrate(1, seed=0)
    for d, dim in ((a, 4), (p, 4), (k, 10)):
        assert type(d) is Demonstration and d.states.shape == (len(d) + 1, dim)
    assert p.collisions is not None and a.collisions is None and k.collisions is None
    assert type(k.seed) is int and a.seed is None and p.seed is None
    assert a.success and p.success and k.success and not k.crashed
