"""hirl.parking.run_parking_replications: every seed a full replication (issue 13)."""

import numpy as np
import pytest

from hirl.parking import (REPLICATION_KEYS, replication_seeds, run_parking_condition, run_parking_replication,
                          run_parking_replications)

# a coarse grid and a tiny learner budget: the fits take seconds, not minutes
TINY = dict(methods=("IRL", "HIRL"), observations=("FO",), svm_kernels=(), learner="tiles", steps=200,
            episodes=20, eval_every=10, eval_every_steps=100, eval_episodes=3, samples_per_cell=1, irl_horizon=80, discount=0.9,
            ends="absorbing", grid=dict(x_width=0.3, heading_bins_in_tolerance=1, speed_levels=1, y_top=-0.4))


def _word(seed, key):
    # the first 32-bit word of SeedSequence([seed, key]), written out without hirl.streams
    return int(np.random.SeedSequence([seed, key]).generate_state(1, np.uint32)[0])


def test_replication_seeds_are_the_streams_words_of_their_purposes():
    assert REPLICATION_KEYS == {"demo_seed": 1, "learner_seed": 3}
    for s in (0, 7, 2**40):
        assert replication_seeds(s) == {"demo_seed": _word(s, 1), "learner_seed": _word(s, 3)}
    a, b = replication_seeds(1), replication_seeds(2)
    assert len({a["demo_seed"], a["learner_seed"], b["demo_seed"], b["learner_seed"]}) == 4


def _same_condition(x, y):
    assert [d.states.tobytes() for d in x.demos] == [d.states.tobytes() for d in y.demos]
    assert np.array_equal(x.regions, y.regions)
    assert x.rewards.keys() == y.rewards.keys()
    for m in x.rewards:
        rx, ry = x.rewards[m], y.rewards[m]
        assert np.asarray(rx[0]).tobytes() == np.asarray(ry[0]).tobytes(), m
        assert (rx[1], rx[3]) == (ry[1], ry[3]), m
        assert (rx[2] is None and ry[2] is None) or np.array_equal(rx[2], ry[2]), m
    assert x.runs.keys() == y.runs.keys()
    for k in x.runs:
        assert x.runs[k].curve.tobytes() == y.runs[k].curve.tobytes(), k
        assert x.runs[k].weights.tobytes() == y.runs[k].weights.tobytes(), k


def test_a_replication_is_the_condition_of_its_derived_seeds_bit_for_bit_wherever_it_runs():
    """Two replications in two processes equal run_parking_condition called in this one with
    each replication's demonstration seed and its single learner seed."""
    reps = run_parking_replications([5, 6], n_jobs=2, keep_q=True, **TINY)
    assert len(reps) == 2
    for seed, rep in zip((5, 6), reps):
        s = replication_seeds(seed)
        direct = run_parking_condition(demo_seed=s["demo_seed"], seeds=[s["learner_seed"]], keep_q=True, **TINY)
        _same_condition(rep, direct)
        assert rep.runs["FO", "HIRL"].curve.shape[0] == 1  # one learner seed per replication
    # different replications: different demonstrations, so different rewards
    assert reps[0].rewards["IRL"][0].tobytes() != reps[1].rewards["IRL"][0].tobytes()
    # keep_q defaults to False through the batch, as for run_parking_sweep
    assert run_parking_replications([5], **{**TINY, "methods": ("IRL",)})[0].runs["FO", "IRL"].weights is None


def test_replication_inputs_are_checked_before_any_work():
    with pytest.raises(ValueError, match="seeds must contain at least one seed"):
        run_parking_replications([])
    with pytest.raises(ValueError, match="non-negative"):
        run_parking_replications([3, -1])
    with pytest.raises(ValueError, match="distinct"):
        run_parking_replications([3, 3])
    with pytest.raises(TypeError, match="demo_seed"):
        run_parking_replications([3], demo_seed=0)
    with pytest.raises(TypeError, match="seeds"):
        run_parking_replication(3, seeds=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        replication_seeds(-2)
    with pytest.raises(ValueError, match="n_jobs"):
        run_parking_replications([3], n_jobs=0)
