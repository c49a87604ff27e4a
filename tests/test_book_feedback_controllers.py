"""The feedback controllers chapter's tables and figures (hirl.book.feedback_controllers):
the regime table against an independent enumeration of each regime's pairs, the overlap
of a learned region on regions whose answer is known, the scores against direct calls,
and the interval table against hirl.stats.mean_ci (the region ellipse is
hirl.figures.draw_region's, tested in test_figures.py)."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from hirl.book import feedback_controllers as F  # noqa: E402
from hirl.segmentation import TransitionStateClustering  # noqa: E402
from hirl.stats import mean_ci  # noqa: E402
from hirl.synthetic import agent, evaluate_segmentation, feedback_controllers  # noqa: E402


@pytest.fixture(scope="module")
def ex():
    return F.example(3, seed=100)


def test_example_is_the_generator_and_a_fit_with_the_same_seed(ex):
    direct = feedback_controllers(3, random_state=100)
    for a, b in zip(ex["data"].demonstrations, direct.demonstrations):
        np.testing.assert_array_equal(a, b)
    tsc = TransitionStateClustering(random_state=100).fit(direct.demonstrations)
    assert ex["tsc"].transitions_ == tsc.transitions_
    # the radius: z_alpha standard deviations of the first region, in cm in the values
    assert ex["radius"] == pytest.approx(direct.z_alpha * np.sqrt(direct.subgoal_covariances[0][0, 0]))
    assert ex["values"]["radius_cm"] == pytest.approx(100 * ex["radius"])
    assert ex["values"]["T_mean"] == np.mean([len(x) for x in direct.demonstrations])


def test_regime_recovery_fits_each_regimes_own_pairs(ex):
    data = ex["data"]
    rows, values = F.regime_recovery(data)
    A, B, C = agent()
    assert [r[0] for r in rows] == list(range(1, len(data.targets) + 1))
    for i, row in enumerate(rows):
        # enumerate the pairs one step at a time: x_{t+1} produced by regime i
        pairs = [(x[t], x[t + 1]) for x, r in zip(data.demonstrations, data.regimes) for t in range(len(x) - 1)
                 if r[t + 1] == i]
        X = np.array([p[0] for p in pairs])
        Y = np.array([p[1] for p in pairs])
        assert row[1] == len(pairs)
        # an independent least squares: Y = [X, 1] W, W = [K'; c']
        W = np.linalg.lstsq(np.hstack([X, np.ones((len(X), 1))]), Y, rcond=None)[0]
        assert row[2] == pytest.approx(np.linalg.norm(W[:-1].T - (A - B @ C)), abs=1e-9)
        assert row[3] == pytest.approx(np.linalg.norm(W[-1] - B @ C @ data.targets[i]), abs=1e-9)
    assert values["max_err_A"] == max(r[2] for r in rows)
    assert values["norm_A"] == pytest.approx(np.linalg.norm(A - B @ C))
    # the closed loop is recovered, not merely fitted: small against its own norm
    assert values["max_err_A"] < 0.2 * values["norm_A"]


def region(mean, cov, z):
    """A sub-goal like TSC's: Gaussian, with its z-region as ``contains``."""
    mean, cov = np.asarray(mean, float), np.asarray(cov, float)
    P = np.linalg.inv(cov)

    def contains(X):
        e = np.atleast_2d(X) - mean
        return np.einsum("ni,ij,nj->n", e, P, e) <= z**2

    return SimpleNamespace(mean=mean, covariance=cov, z_alpha=z, contains=contains)


def test_learned_region_overlap_is_one_inside_zero_far_away_and_a_half_for_a_half_plane():
    S, z = np.diag([0.04, 0.01]), 2.0
    rng = np.random.default_rng(0)
    assert F.learned_region_overlap(region([0, 0], S, z), [0, 0], S, z, rng) == 1.0
    assert F.learned_region_overlap(region([0, 0], S / 100, z), [0, 0], S, z, rng) == 1.0
    assert F.learned_region_overlap(region([5, 0], S, z), [0, 0], S, z, rng) == 0.0
    # a thin learned region straddling the true region's edge: about half of it inside
    edge = z * np.sqrt(S[0, 0])
    half = F.learned_region_overlap(region([edge, 0], S / 1e4, z), [0, 0], S, z, rng)
    assert 0.45 < half < 0.55


def test_data_set_scores_add_distance_spread_and_overlap_to_the_segmentations_scores():
    score = F.data_set_scores(100, 3, tolerance=3)
    d = feedback_controllers(3, random_state=100)
    t = TransitionStateClustering(random_state=100).fit(d.demonstrations)
    direct = evaluate_segmentation(t, d, 3)
    assert {k: score[k] for k in direct} == pytest.approx(direct, nan_ok=True)
    if len(t.subgoals_) == len(d.subgoals):
        assert score["distance"] == pytest.approx(np.mean([np.linalg.norm(g.mean - mu)
                                                           for g, mu in zip(t.subgoals_, d.subgoals)]))
        assert 0.0 <= score["overlap"] <= 1.0 and score["spread"] > 0
    else:
        assert np.isnan([score["distance"], score["spread"], score["overlap"]]).all()


def test_interval_rows_leave_undefined_seeds_out_only_when_asked():
    scores = pd.DataFrame({"a": [1.0, 2.0, np.nan, 4.0], "b": [0.5, 0.5, 1.0, 1.0]}, index=[10, 11, 12, 13])
    rows, values = F.interval_rows(scores, ["a", "b"], "fc")
    ci = mean_ci([1.0, 2.0, 4.0])
    assert rows[0] == ["a", 3, ci.mean, ci.low, ci.high]
    assert rows[1][:3] == ["b", 4, 0.75]
    assert values["fc_a"] == ci.mean and values["fc_a_lo"] == ci.low and values["fc_b_hi"] == rows[1][4]
    assert list(values) == ["fc_a", "fc_a_lo", "fc_a_hi", "fc_b", "fc_b_lo", "fc_b_hi"]
    assert F.interval_rows(scores, ["b"], "pm", n_seeds=4)[0][0][:2] == ["b", 4]
    with pytest.raises(ValueError, match="NaN"):     # every seed counts: an undefined one is an error
        F.interval_rows(scores, ["a"], "pm", n_seeds=4)
    with pytest.raises(ValueError, match=r"no column\(s\) \['overlap'\]"):
        F.interval_rows(scores, ["a", "overlap"], "fc")
