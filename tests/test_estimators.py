"""The package's two estimators follow scikit-learn's protocol (issue 17).

``MaxEntIRL`` and ``TransitionStateClustering``: the constructor stores its parameters
and does nothing else, so ``clone`` / ``get_params`` / ``set_params`` round-trip;
``fit`` learns attributes ending in ``_``; two fits with the same parameters and data
give bit-identical attributes, compared field by field down to the arrays' bytes.
"""

import dataclasses
import inspect

import numpy as np
import pytest
from sklearn.base import clone

from hirl.irl import MaxEntIRL, soft_policy
from hirl.maxent_checks import random_mdp
from hirl.mdp import sample_trajectories
from hirl.segmentation import TransitionStateClustering
from hirl.synthetic import feedback_controllers


def _irl_data():
    mdp, rng = random_mdp(S=5, A=3, horizon=6, terminal=(4,), seed=7)
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, rng.normal(size=(5, 3))), 8, rng=1)
    return (mdp, rng.normal(size=(5, 3, 2)), st, ac)  # state-action features


def _tsc_data():
    return (feedback_controllers(3, random_state=4).demonstrations,)


# estimator, parameters other than the defaults, the data of a fit
CASES = {
    "MaxEntIRL": (MaxEntIRL, {"variant": "trajectory", "l2": 0.5, "tol": 1e-7, "max_iter": 50,
                              "theta0": np.array([0.1, -0.2])}, _irl_data),
    "TransitionStateClustering": (TransitionStateClustering, {"window": 3, "prior_weight": 2.0,
                                                              "random_state": 0}, _tsc_data),
}


def _fitted_names(est):
    return sorted(k for k in vars(est) if k.endswith("_") and not k.startswith("__"))


def assert_identical(a, b, where="estimator"):
    """Equal down to the bytes: arrays by dtype, shape and bytes, floats by their bits (NaN = NaN)."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, np.ndarray):
        assert (a.dtype, a.shape) == (b.dtype, b.shape), where
        if a.dtype == object:
            for i, (x, y) in enumerate(zip(a.ravel(), b.ravel())):
                assert_identical(x, y, f"{where}[{i}]")
        else:
            assert a.tobytes() == b.tobytes(), f"{where}: arrays differ"
    elif isinstance(a, (float, np.floating)):
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), f"{where}: {a!r} vs {b!r}"
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_identical(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_identical(x, y, f"{where}[{i}]")
    elif dataclasses.is_dataclass(a):
        assert_identical(dataclasses.asdict(a), dataclasses.asdict(b), where)
    elif hasattr(a, "__dict__") and not isinstance(a, type) and not inspect.isroutine(a):
        assert_identical(vars(a), vars(b), where)  # fitted sub-estimators, scipy results
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


@pytest.mark.parametrize("name", CASES)
def test_constructor_stores_its_parameters_only(name):
    cls, params, _ = CASES[name]
    est = cls(**params)
    names = [p for p in inspect.signature(cls).parameters]
    assert sorted(est.get_params()) == sorted(names)
    for k, v in params.items():
        assert est.get_params()[k] is v  # stored as given, not converted
    assert _fitted_names(est) == []  # no work, no learned attribute


@pytest.mark.parametrize("name", CASES)
def test_get_params_set_params_and_clone_round_trip(name):
    cls, params, _ = CASES[name]
    est = cls().set_params(**params)
    assert_identical(est.get_params(), cls(**params).get_params())
    copy = clone(est)
    assert copy is not est
    assert_identical(copy.get_params(), est.get_params())
    back = cls(**params).set_params(**cls().get_params())
    assert_identical(back.get_params(), cls().get_params())
    with pytest.raises(ValueError, match="Invalid parameter"):
        cls().set_params(no_such_parameter=1)


@pytest.mark.parametrize("name", CASES)
def test_two_fits_are_bit_identical_and_a_clone_forgets_the_fit(name):
    cls, params, data = CASES[name]
    a = cls(**params).fit(*data())
    b = clone(a).fit(*data())
    fitted = _fitted_names(a)
    assert fitted and fitted == _fitted_names(b)
    for k in fitted:
        assert_identical(getattr(a, k), getattr(b, k), f"{name}.{k}")
    assert _fitted_names(clone(a)) == []
    assert_identical(clone(a).get_params(), a.get_params())


@pytest.mark.parametrize("params, match", [
    ({"variant": "maxent"}, "variant must be one of"),
    ({"objective": "margin"}, "objective must be one of"),
    ({"ends": "forever"}, "ends must be one of"),
    ({"l2": -1.0}, "l2 must be >= 0"),
    ({"tol": 0.0}, "tol must be > 0"),
    ({"max_iter": 0}, "max_iter must be"),
])
def test_maxent_parameters_are_checked_before_the_data(params, match):
    # the MDP argument is not even an MDP: a bad parameter is named first, before any work
    with pytest.raises(ValueError, match=match):
        MaxEntIRL(**params).fit(None, None, None, None)
