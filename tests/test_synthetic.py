"""Tests of hirl.synthetic: the generators must produce the model they claim."""

import numpy as np
import pytest

from hirl.segmentation import least_squares_dynamics
from hirl.synthetic import (
    agent,
    feedback_controllers,
    lqr_gain,
    point_mass,
    switched_linear_system,
    vehicle_regimes,
    z_alpha_for,
    VEHICLE_DURATIONS,
    VEHICLE_JITTER,
)


def test_z_alpha_matches_the_papers_one_dimensional_example():
    # Appendix A: "in 1 dimension 95% quantiles are Z = 1.96".
    assert z_alpha_for(0.05, 1) == pytest.approx(1.959964, abs=1e-6)
    # In p dimensions the squared radius is the chi-square quantile.
    assert z_alpha_for(0.05, 2) ** 2 == pytest.approx(-2 * np.log(0.05))


class TestFeedbackControllers:
    def test_shapes_and_switch_bookkeeping(self):
        data = feedback_controllers(4, random_state=0)
        k = data.targets.shape[0]
        assert data.n_demonstrations == 4 and data.n_features == 2
        for x, s, r in zip(data.demonstrations, data.switch_times, data.regimes):
            assert x.ndim == 2 and x.shape[1] == 2 and r.shape == (x.shape[0],)
            assert s.shape == (k - 1,) and np.all(np.diff(s) > 0)
            # x_s is produced by controller i, x_{s+1} by controller i + 1.
            assert np.array_equal(r[s], np.arange(k - 1))
            assert np.array_equal(r[s + 1], np.arange(1, k))
            assert np.array_equal(np.flatnonzero(np.diff(r)), s)
        assert len(data.transitions()) == 4 * (k - 1)

    def test_transition_states_lie_in_their_target_regions(self):
        # Appendix A: the controller switches when x is inside rho_i, so every true
        # transition state satisfies (x - mu_i)^T Sigma_i^-1 (x - mu_i) <= z_alpha^2.
        data = feedback_controllers(6, random_state=1)
        for x, s in zip(data.demonstrations, data.switch_times):
            for i, t in enumerate(s):
                d = x[t] - data.subgoals[i]
                m2 = d @ np.linalg.solve(data.subgoal_covariances[i], d)
                assert m2 <= data.z_alpha**2
            # ... and the demonstration ends inside the last region.
            d = x[-1] - data.targets[-1]
            assert d @ d / 0.04**2 <= data.z_alpha**2

    def test_each_regime_is_the_closed_loop_linear_system(self):
        # Within regime i the data obey x_{t+1} = (A - B C_i) x_t + B C_i mu_i + w:
        # least squares on the pairs of that regime recovers the closed loop.
        A, B, C = agent()
        data = feedback_controllers(30, random_state=2)
        X = np.vstack([x[:-1][r[1:] == 1] for x, r in zip(data.demonstrations, data.regimes)])
        Y = np.vstack([x[1:][r[1:] == 1] for x, r in zip(data.demonstrations, data.regimes)])
        K, c = least_squares_dynamics(X, Y)
        assert np.allclose(K, A - B @ C, atol=0.02)
        assert np.allclose(c, B @ C @ data.targets[1], atol=0.02)
        np.testing.assert_allclose(data.matrices[1], A - B @ C)

    def test_deterministic_and_seed_dependent(self):
        a = feedback_controllers(3, random_state=7)
        b = feedback_controllers(3, random_state=7)
        c = feedback_controllers(3, random_state=8)
        assert all(np.array_equal(x, y) for x, y in zip(a.demonstrations, b.demonstrations))
        assert not np.array_equal(a.demonstrations[0][:10], c.demonstrations[0][:10])

    def test_point_mass_with_lqr_is_stable_and_reaches_4d_targets(self):
        A, B = point_mass()
        assert A.shape == (4, 4) and B.shape == (4, 2)
        C = lqr_gain(A, B)
        assert np.max(np.abs(np.linalg.eigvals(A - B @ C))) < 1
        data = feedback_controllers(
            2, A=A, B=B, gains=C, noise_std=(0.002, 0.002, 0.01, 0.01), start_std=0.0, random_state=0
        )
        assert data.n_features == 4 and all(s.size == 3 for s in data.switch_times)

    @pytest.mark.parametrize(
        "kwargs, match",
        [
            ({"n_demos": 0}, "n_demos must be a positive integer"),
            ({"n_demos": 2.5}, "n_demos must be a positive integer"),
            ({"A": np.eye(2)}, "give both A and B"),
            ({"A": np.ones((2, 3)), "B": np.ones((2, 1))}, "A must be square"),
            ({"targets": np.zeros((3, 3))}, r"targets must have shape \(k, 2\)"),
            ({"targets": [[0, np.nan]]}, "targets contain NaN"),
            ({"region_covariances": -np.eye(2)}, "positive definite"),
            ({"region_covariances": np.eye(3)}, "region_covariances must have shape"),
            ({"gains": -np.eye(2)}, "controller 0 is not stable"),
            ({"noise_std": -1.0}, "noise_std must be finite and non-negative"),
            ({"alpha": 1.5}, r"alpha must lie in \(0, 1\)"),
            ({"start": [0, 0, 0]}, "start must be a finite array"),
            ({"max_steps_per_target": 0}, "max_steps_per_target must be a positive integer"),
        ],
    )
    def test_bad_arguments(self, kwargs, match):
        kwargs = {"n_demos": 2, **kwargs}
        with pytest.raises(ValueError, match=match):
            feedback_controllers(**kwargs)

    def test_unreachable_region_raises(self):
        with pytest.raises(RuntimeError, match="did not reach its region"):
            feedback_controllers(1, region_covariances=1e-12 * np.eye(2), max_steps_per_target=50, random_state=0)


class TestSwitchedLinearSystem:
    def test_lengths_switches_and_dynamics(self):
        data = switched_linear_system(20, random_state=0)
        M = data.matrices
        lo = np.sum(np.subtract(VEHICLE_DURATIONS, VEHICLE_JITTER))
        hi = np.sum(np.add(VEHICLE_DURATIONS, VEHICLE_JITTER))
        res = []
        for x, s, r in zip(data.demonstrations, data.switch_times, data.regimes):
            assert lo + 1 <= x.shape[0] <= hi + 1
            assert np.array_equal(np.flatnonzero(np.diff(r)), s)
            # x_{t+1} = A_{r[t+1]} x_t + w_t exactly, with w of the stated std.
            res.append(x[1:] - np.einsum("tij,tj->ti", M[r[1:]], x[:-1]))
        res = np.vstack(res)
        np.testing.assert_allclose(res.std(axis=0), [0.002, 0.002, 0.005, 0.005], rtol=0.1)

    def test_turn_regimes_turn_by_their_angle(self):
        M = vehicle_regimes()
        R = np.linalg.matrix_power(M[1][2:, 2:], VEHICLE_DURATIONS[1])
        np.testing.assert_allclose(R, [[0, -1], [1, 0]], atol=1e-12)  # +90 degrees
        np.testing.assert_allclose(M[0][2:, 2:], np.eye(2))

    def test_subgoals_are_mean_switch_states_and_separable(self):
        data = switched_linear_system(10, random_state=3)
        S = np.array([[x[t] for t in s] for x, s in zip(data.demonstrations, data.switch_times)])
        np.testing.assert_allclose(data.subgoals, S.mean(axis=0))
        # The paper's separability premise: the transition states of one switch are
        # far closer to each other than to those of any other switch.
        spread = np.max(np.linalg.norm(S - S.mean(axis=0), axis=2))
        gaps = np.linalg.norm(data.subgoals[:, None] - data.subgoals[None], axis=2)
        assert spread < 0.5 * np.min(gaps[np.triu_indices(4, 1)])

    @pytest.mark.parametrize(
        "kwargs, match",
        [
            ({"n_demos": -1}, "n_demos must be a positive integer"),
            ({"durations": [10, 10]}, "default vehicle has 5 regimes"),
            ({"durations": [1.5] * 5}, "durations must be a 1-D sequence of integers"),
            ({"matrices": np.zeros((2, 4, 4)), "durations": [10, 10, 10]}, "durations has 3 entries for 2"),
            ({"matrices": np.zeros((2, 4, 3)), "durations": [10, 10]}, r"matrices must have shape \(m, p, p\)"),
            ({"jitter": 40}, "every duration must exceed its jitter"),
            ({"jitter": -1}, "jitter must be a non-negative integer"),
            ({"matrices": np.zeros((2, 3, 3)), "durations": [5, 5], "jitter": 0}, "x0 must be given"),
            ({"x0_std": [1.0, 2.0]}, r"x0_std must be a scalar or have shape \(4,\)"),
        ],
    )
    def test_bad_arguments(self, kwargs, match):
        with pytest.raises(ValueError, match=match):
            switched_linear_system(**{"n_demos": 2, **kwargs})


def test_labelled_trajectories_refuse_labels_that_do_not_fit_their_trajectories():
    """A benchmark's truth is checked against its trajectories on construction: each bad label
    below would otherwise score a segmentation against the wrong answer without a word."""
    import dataclasses

    good = switched_linear_system(n_demos=3, random_state=0)
    ok = dataclasses.replace(good)                                  # the generator's own output passes
    assert ok.n_demonstrations == 3
    T0 = good.demonstrations[0].shape[0]
    bad_regimes = [r.copy() for r in good.regimes]
    bad_regimes[1][0] = 1
    late = [s.copy() for s in good.switch_times]
    late[0][-1] = T0 - 1                                            # no next state after it
    unsorted = [s[::-1].copy() for s in good.switch_times]
    nan_demo = [d.copy() for d in good.demonstrations]
    nan_demo[2][3, 0] = np.nan
    cases = {
        "non-empty list": dict(demonstrations=[]),
        "feature dimension": dict(demonstrations=[good.demonstrations[0], good.demonstrations[1][:, :1]] +
                                  list(good.demonstrations[2:])),
        "one entry per demonstration": dict(switch_times=good.switch_times[:2]),
        "regimes\\[1\\] must start in regime 0": dict(regimes=bad_regimes),
        "switch_times\\[0\\]": dict(switch_times=late),
        "increase strictly": dict(switch_times=unsorted),
        "demonstrations\\[2\\]": dict(demonstrations=nan_demo),
        "subgoals": dict(subgoals=good.subgoals[:-1]),
        "matrices": dict(matrices=good.matrices[:, :1]),
        "step_length": dict(step_length=-1.0),
        "regimes\\[0\\]": dict(regimes=[good.regimes[0][:-1]] + list(good.regimes[1:])),
    }
    for match, change in cases.items():
        with pytest.raises(ValueError, match=match):
            dataclasses.replace(good, **change)
