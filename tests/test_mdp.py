"""hirl.mdp: value iteration and policy evaluation against hand-solved MDPs."""

import itertools

import numpy as np
import pytest

from hirl.mdp import (TabularMDP, expected_return, policy_evaluation, sample_trajectories,
                      value_iteration)


def chain_mdp(horizon=None, discount=1.0):
    """Two states. a=0 stays (reward 1 in state 1), a=1 moves 0->1 w.p. 0.8."""
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = 1.0
    P[0, 1] = [0.2, 0.8]
    P[1, 0, 1] = 1.0
    P[1, 1, 1] = 1.0
    R = np.array([[0.0, 0.0], [1.0, 1.0]])
    return TabularMDP.create(P, [1.0, 0.0], horizon=horizon, discount=discount), R


def test_finite_horizon_matches_hand_solution():
    mdp, R = chain_mdp(horizon=3)
    V, Q, pi = value_iteration(mdp, R)
    # From state 1 every step pays 1: V_t(1) = T - t.
    np.testing.assert_allclose(V[:, 1], [3, 2, 1, 0])
    # From state 0, moving is optimal while time is left:
    # V_2(0) = 0; V_1(0) = 0.8 * V_2(1) + 0.2 * V_2(0) = 0.8;
    # V_0(0) = 0.8 * V_1(1) + 0.2 * V_1(0) = 1.6 + 0.16 = 1.76.
    np.testing.assert_allclose(V[:, 0], [1.76, 0.8, 0.0, 0.0])
    assert pi[0, 0] == 1 and pi[1, 0] == 1
    # At the last step both actions are worth 0 from state 0: tie breaks to action 0.
    assert pi[2, 0] == 0


def test_discounted_matches_closed_form():
    g = 0.9
    mdp, R = chain_mdp(discount=g)
    V, Q, pi = value_iteration(mdp, R, tol=1e-13)
    v1 = 1 / (1 - g)
    # V(0) = g (0.8 v1 + 0.2 V(0))  =>  V(0) = 0.8 g v1 / (1 - 0.2 g)
    np.testing.assert_allclose(V, [0.8 * g * v1 / (1 - 0.2 * g), v1], rtol=1e-9)
    assert pi[0] == 1


def test_policy_evaluation_equals_brute_force_enumeration():
    rng = np.random.default_rng(0)
    S, A, T = 3, 2, 3
    P = rng.random((S, A, S))
    P /= P.sum(axis=2, keepdims=True)
    R = rng.normal(size=(S, A))
    p0 = np.array([0.5, 0.3, 0.2])
    pi = rng.random((S, A))
    pi /= pi.sum(axis=1, keepdims=True)
    mdp = TabularMDP.create(P, p0, horizon=T)
    # Enumerate every (s0, a0, s1, a1, ..., a_{T-1}) and weight its return.
    total = 0.0
    for s0 in range(S):
        for acts in itertools.product(range(A), repeat=T):
            for nxt in itertools.product(range(S), repeat=T - 1):
                states = (s0,) + nxt
                p, ret = p0[s0], 0.0
                for t in range(T):
                    p *= pi[states[t], acts[t]]
                    ret += R[states[t], acts[t]]
                    if t + 1 < T:
                        p *= P[states[t], acts[t], states[t + 1]]
                total += p * ret
    assert expected_return(mdp, pi, R) == pytest.approx(total, rel=1e-12)


def test_value_iteration_is_optimal_among_all_deterministic_policies():
    rng = np.random.default_rng(1)
    S, A = 4, 3
    P = rng.random((S, A, S))
    P /= P.sum(axis=2, keepdims=True)
    R = rng.normal(size=(S, A))
    mdp = TabularMDP.create(P, np.full(S, 1 / S), discount=0.8)
    V, _, pi = value_iteration(mdp, R, tol=1e-12)
    best = max(expected_return(mdp, np.array(p), R) for p in itertools.product(range(A), repeat=S))
    assert float(mdp.initial @ V) == pytest.approx(best, rel=1e-8)
    assert expected_return(mdp, pi, R) == pytest.approx(best, rel=1e-8)


def test_terminal_states_stop_rewards():
    mdp0, R = chain_mdp(horizon=3)
    mdp = TabularMDP.create(mdp0.dense(), [1.0, 0.0], horizon=3, terminal=[False, True])
    V, _, _ = value_iteration(mdp, R)
    # Entering state 1 ends the episode: nothing is ever earned from state 0.
    np.testing.assert_allclose(V[0, 0], 0.0)


def test_sampling_frequencies_match_transition_probabilities():
    mdp, R = chain_mdp(horizon=1)
    states, actions, lengths = sample_trajectories(mdp, np.array([1, 1]), 20000, rng=3)
    assert np.all(actions[:, 0] == 1) and np.all(lengths == 1)
    frac = np.mean(states[:, 1] == 1)
    assert abs(frac - 0.8) < 4 * np.sqrt(0.8 * 0.2 / 20000)
    again = sample_trajectories(mdp, np.array([1, 1]), 20000, rng=3)[0]
    np.testing.assert_array_equal(states, again)


@pytest.mark.parametrize(
    "P, p0, kwargs, match",
    [
        (np.full((2, 1, 2), 0.6), [1, 0], {}, "sum to 1"),
        (np.array([[[1.5, -0.5]], [[0, 1]]]), [1, 0], {}, "negative"),
        (np.ones((2, 2)), [1, 0], {}, r"shape \(S, A, S\)"),
        (np.full((2, 1, 2), np.nan), [1, 0], {}, "NaN"),
        (np.full((2, 1, 2), 0.5), [1, 0, 0], {}, "initial distribution has shape"),
        (np.full((2, 1, 2), 0.5), [0.7, 0.7], {}, "sum to 1"),
        (np.full((2, 1, 2), 0.5), [1, 0], {"horizon": 0}, "horizon"),
        (np.full((2, 1, 2), 0.5), [1, 0], {"horizon": None, "discount": 1.0}, "discount < 1"),
        (np.full((2, 1, 2), 0.5), [1, 0], {"discount": 1.5}, "discount"),
        (np.full((2, 1, 2), 0.5), [1, 0], {"terminal": [True]}, "terminal mask"),
    ],
)
def test_bad_mdps_raise_clear_errors(P, p0, kwargs, match):
    kwargs = {"horizon": 3, **kwargs}
    with pytest.raises(ValueError, match=match):
        TabularMDP.create(P, p0, **kwargs)


def test_bad_reward_and_policy_raise():
    mdp, R = chain_mdp(horizon=2)
    with pytest.raises(ValueError, match="reward has shape"):
        value_iteration(mdp, np.zeros(3))
    with pytest.raises(ValueError, match="NaN"):
        value_iteration(mdp, np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="policy actions"):
        policy_evaluation(mdp, np.array([0, 5]), R)
    with pytest.raises(ValueError, match="probability distributions"):
        policy_evaluation(mdp, np.full((2, 2), 0.7), R)
    with pytest.raises(ValueError, match="positive integer"):
        sample_trajectories(mdp, np.array([0, 0]), 0)
