import numpy as np
import pytest

from hirl.claims import fewer_demonstrations


def _seeds(mean, n=10, spread=0.02):
    return mean + spread * np.linspace(-1, 1, n)


def test_hirl_with_fewer_demonstrations_holds_both_parts():
    hirl = {2: _seeds(0.3), 5: _seeds(0.7), 20: _seeds(0.9)}
    svm = {2: _seeds(0.1), 5: _seeds(0.2), 20: _seeds(0.6)}
    parts, text = fewer_demonstrations(hirl, svm, n_ref=5, level=0.5)
    assert list(parts.values()) == [True, True]
    assert "HIRL 5, policy learning 20" in text


def test_policy_learning_as_good_fails_both_parts():
    hirl = {5: _seeds(0.0, spread=0.0), 25: _seeds(0.0, spread=0.0)}
    svm = {5: _seeds(0.9), 25: _seeds(0.95)}
    parts, text = fewer_demonstrations(hirl, svm, n_ref=5)
    assert list(parts.values()) == [False, False]
    assert "HIRL never, policy learning 5" in text
    # reaching the level at the same count is not "fewer"
    parts, _ = fewer_demonstrations({5: _seeds(0.6)}, {5: _seeds(0.6)}, n_ref=5)
    assert list(parts.values()) == [False, False]


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="same, non-empty"):
        fewer_demonstrations({5: _seeds(0.5)}, {10: _seeds(0.5)})
    with pytest.raises(ValueError, match="n_ref = 3"):
        fewer_demonstrations({5: _seeds(0.5)}, {5: _seeds(0.5)}, n_ref=3)
    with pytest.raises(ValueError, match="level"):
        fewer_demonstrations({5: _seeds(0.5)}, {5: _seeds(0.5)}, level=0.0)


def test_a_failed_precondition_makes_the_verdict_inconclusive(tmp_path, monkeypatch):
    from hirl.claims import record_claim, verdict
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    assert verdict([True, True], [True]) == "reproduced"
    assert verdict([True, True], [True, False]) == "inconclusive"
    assert verdict([False], [False]) == "inconclusive"
    e = record_claim("C7", "pose", "p", "m", {"robust": True}, "ch",
                     preconditions={"HIRL's best success >= 0.1": False, "RL learns": True})
    assert e["verdict"] == "inconclusive"
    assert e["inconclusive_because"] == ["HIRL's best success >= 0.1"]
    e = record_claim("C7", "pose", "p", "m", {"robust": True}, "ch", preconditions={"HIRL learns": True})
    assert e["verdict"] == "reproduced" and e["inconclusive_because"] == []


def test_record_claim_names_bad_parts_and_preconditions(tmp_path, monkeypatch):
    from hirl.claims import record_claim
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    with pytest.raises(ValueError, match="parts"):
        record_claim("C7", "pose", "p", "m", {}, "ch")
    with pytest.raises(TypeError, match="preconditions"):
        record_claim("C7", "pose", "p", "m", {"a": True}, "ch", preconditions=[True])
