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
    from hirl.domains.acrobot import expert as acrobot
    from hirl.domains.pinball import expert as pinball
    from hirl.domains.parking.expert import demonstrate

    a, = acrobot.demonstrations(1, seed=0)
    p, = pinball.demonstrations(1, seed=0)
    k, = demonstrate(1, seed=0)
    for d, dim in ((a, 4), (p, 4), (k, 10)):
        assert type(d) is Demonstration and d.states.shape == (len(d) + 1, dim)
    assert p.collisions is not None and a.collisions is None and k.collisions is None
    assert type(k.seed) is int and a.seed is None and p.seed is None
    assert a.success and p.success and k.success and not k.crashed


# --- the tabular batch (hirl.demonstrations.Demonstrations) ---------------------------

from hirl.demonstrations import Demonstrations  # noqa: E402


def batch():
    """Two demonstrations, of 3 and 1 actions, -1 padded."""
    return np.array([[0, 1, 2, 3], [0, 2, -1, -1]]), np.array([[1, 0, 1], [0, -1, -1]])


def test_a_batch_derives_lengths_and_the_decisions_in_step_order():
    st, ac = batch()
    d = Demonstrations(st, ac)
    assert len(d) == d.n == 2 and d.lengths.tolist() == [3, 1] and d.complete is None
    assert d.states.dtype == np.int64 and d.features is None and d.n_discarded == 0
    # every non-padded step, by a plain loop over steps then demonstrations
    want = [(t, st[i, t], ac[i, t]) for t in range(3) for i in range(2) if ac[i, t] >= 0]
    assert list(zip(d.t.tolist(), d.s.tolist(), d.a.tolist())) == want
    assert d.last_states.tolist() == [3, 2]
    c = d.counts(4, 2, discount=0.5)
    expect = np.zeros((4, 2))
    for t, s, a in want:
        expect[s, a] += 0.5 ** t / 2
    np.testing.assert_array_equal(c, expect)
    one = Demonstrations(np.array([0, 1]), np.array([1]))      # 1-D: one demonstration
    assert one.states.shape == (1, 2) and one.lengths.tolist() == [1]


@pytest.mark.parametrize("states, actions, error, match", [
    ([[0, 1, 2], [0, 1]], [[0, 0], [0]], ValueError, "rectangular"),
    (np.zeros((0, 3), dtype=int), np.zeros((0, 2), dtype=int), ValueError, "at least one demonstration"),
    (np.array([[0.0, np.nan]]), np.array([[0]]), TypeError, "must be integer arrays"),
    (np.array([[0.0, 1.0]]), np.array([[0]]), TypeError, "must be integer arrays"),
    (np.zeros((2, 3), dtype=int), np.zeros((2, 3), dtype=int), ValueError, r"states \(N, T\+1\) and actions \(N, T\)"),
    (np.zeros((2, 3), dtype=int), np.zeros((3, 2), dtype=int), ValueError, r"got \(2, 3\) and \(3, 2\)"),
    (np.array([[0, -2]]), np.array([[0]]), ValueError, "state -2 in demonstration 0 at step 1 is neither"),
    (np.array([[0, 1]]), np.array([[-3]]), ValueError, "action -3 in demonstration 0 at step 0"),
    (np.array([[-1, 1]]), np.array([[0]]), ValueError, "needs a start state"),
    (np.array([[0, 1, -1]]), np.array([[0, 0]]), ValueError, "padding mismatch"),
    (np.array([[0, -1, 1]]), np.array([[-1, 0]]), ValueError, "only come at the end"),
])
def test_bad_batches_are_refused_with_the_reason(states, actions, error, match):
    with pytest.raises(error, match=match):
        Demonstrations(states, actions)


def test_features_and_discards_are_checked():
    st, ac = batch()
    ok = Demonstrations(st, ac, [np.zeros((4, 2)), np.zeros((2, 2))], 3)
    assert ok.n_discarded == 3 and len(ok.features) == 2
    with pytest.raises(ValueError, match=r"one \(length \+ 1, p\) array per demonstration, lengths \[3, 1\]"):
        Demonstrations(st, ac, [np.zeros((4, 2)), np.zeros((3, 2))])
    with pytest.raises(ValueError, match="one .* array per demonstration"):
        Demonstrations(st, ac, [np.zeros((4, 2))])
    with pytest.raises(ValueError, match="n_discarded"):
        Demonstrations(st, ac, n_discarded=-1)


def test_check_on_an_mdp_sets_complete_and_refuses_another_state_space():
    from hirl.maxent_checks import deterministic_mdp

    mdp = deterministic_mdp()       # 0 -a0-> 1 -a1-> 3 (terminal); 0 -a1-> 2; horizon 5
    d = Demonstrations(np.array([[0, 1, 3], [0, 2, -1]]), np.array([[0, 1], [1, -1]]))
    checked = d.check_on(mdp)
    assert checked.complete.tolist() == [True, False] and d.complete is None   # a copy: d is unchanged
    assert checked.states is d.states
    with pytest.raises(ValueError, match="leave the state space: state 9"):
        Demonstrations(np.array([[0, 9]]), np.array([[0]])).check_on(mdp)
    with pytest.raises(ValueError, match=r"action 4 in demonstration 0 at step 0 is not in \[0, 2\)"):
        Demonstrations(np.array([[0, 1]]), np.array([[4]])).check_on(mdp)


def test_the_tabular_batch_is_one_type():
    """The IRL fits the batch type of hirl.demonstrations, and keeps no type of its own."""
    import hirl.irl
    import hirl.synthetic

    assert hirl.irl.Demonstrations is Demonstrations and "Demonstrations" not in hirl.irl.__all__
    assert not hasattr(hirl.synthetic, "SyntheticDemonstrations")
