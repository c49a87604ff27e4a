"""hirl.summary: tables and the ledger are computed from result files."""

import json

import pytest

from hirl import summary as S
from hirl.book import write_csv
from hirl.claims import mark_untested, record_claim


def _metrics(tmp, prefix, values):
    write_csv(f"{prefix}_metrics.csv",
              ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low", "auc_ci_high", "n_seeds"],
              [[m, mx, mx - 0.1, mx + 0.1, auc, auc - 1, auc + 1, 10] for m, (mx, auc) in values.items()])


@pytest.fixture
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    return tmp_path


def test_table_reads_our_numbers_and_flags_a_missing_domain(results):
    _metrics(results, "2dmp1", {"RL": (0.8, 100.0), "IRL": (0.1, -3.0), "TSC+Endpoints": (0.9, 50.0),
                                "HIRL": (1.5, 200.0), "Oracle": (1.9, 300.0)})
    rows = S.build_table(results, S.TABLE1)
    mp1 = {r["method"]: r for r in rows if r["domain"] == "2D-MP-1"}
    assert mp1["HIRL"]["max"] == (1.5, 1.4, 1.6) and mp1["HIRL"]["auc"] == (200.0, 199.0, 201.0)
    assert mp1["HIRL"]["paper_auc"] == 514.113 and not mp1["HIRL"]["missing"]
    acro = [r for r in rows if r["domain"] == "Acrobot"]
    assert len(acro) == 4 and all(r["missing"] and r["max"] is None for r in acro)
    assert {r["method"] for r in rows} == set(S.TABLE_METHODS)   # Oracle is not a table row


def test_repeated_printed_values_are_found():
    rep = dict(S.repeated_values())
    assert {c[0] for c in rep[299.556]} == {"2D-MP-1", "RC(FO)"}
    assert {c[0] for c in rep[514.113]} == {"2D-MP-1", "RC(FO)"}
    assert 0.861 not in rep            # two methods tying in one column is plausible


def test_ledger_lists_every_claim_and_combines_scopes(results):
    record_claim("C14", "2D-MP-1", "p", "m", {"a": True, "b": True}, "ch")
    record_claim("C14", "2D-MP-2", "p", "m", {"a": True, "b": False}, "ch")
    record_claim("C11", "Maze", "p", "m", {"a": False}, "ch")
    record_claim("C12", "Two-Rooms", "p", "m", {"a": True}, "ch")
    assert set(mark_untested()) == {f"C{i}" for i in range(1, 17)} - {"C11", "C12", "C14"}
    rows = S.ledger(results / "claims.json")
    assert [r["id"] for r in rows] == [f"C{i}" for i in range(1, 17)]
    v = {r["id"]: r["verdict"] for r in rows}
    assert v["C14"] == "partly" and v["C11"] == "not reproduced" and v["C12"] == "reproduced"
    assert v["C1"] == "not tested"
    assert S.scorecard(rows) == {"reproduced": 1, "partly": 1, "not reproduced": 1, "not tested": 13}
    # a claim recorded later replaces its placeholder
    record_claim("C1", "RC(FO)", "p", "m", {"a": True}, "ch")
    entries = json.loads((results / "claims.json").read_text())
    assert [e["verdict"] for e in entries if e["id"] == "C1"] == ["reproduced"]


def test_bad_claims_raise(results):
    with pytest.raises(ValueError, match="unknown claim"):
        record_claim("C99", "x", "p", "m", {"a": True}, "ch")
    with pytest.raises(ValueError, match="at least one checked part"):
        record_claim("C1", "x", "p", "m", {}, "ch")
