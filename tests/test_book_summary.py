"""The summary chapter's tables (hirl.book.summary), on result files and rows written out
here: Tables 1 and 2 against the metrics files they read, the C9 table and its quoted
values against hand-made convergence rows, the pipeline table against recorded links,
and the ledger's Markdown against recorded claims."""

from __future__ import annotations

import math

import pytest

from hirl import summary as S
from hirl.book import summary as T
from hirl.book import write_csv
from hirl.claims import faster_reward_convergence, record_claim


@pytest.fixture
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    return tmp_path


def metrics(prefix, values):
    write_csv(f"{prefix}_metrics.csv",
              ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low", "auc_ci_high", "n_seeds"],
              [[m, mx, mx - 0.1, mx + 0.1, auc, auc - 1, auc + 1, 7] for m, (mx, auc) in values.items()])


# --- Tables 1 and 2 ---------------------------------------------------------------------

def test_paper_table_puts_our_metrics_beside_the_printed_ones_and_names_missing_domains(results):
    metrics("maze", {"RL": (0.5, 10.0), "IRL": (0.25, -3.0), "TSC+Endpoints": (0.75, 2.0), "HIRL": (1.5, 200.0),
                     "Oracle": (1.9, 300.0)})
    rows, frame, missing = T.paper_table(results, S.TABLE2, digits=2)
    assert len(rows[0]) == len(T.TABLE_HEADER)
    # every (domain, method) of the table in order, the Oracle not among them
    assert [r[:2] for r in rows] == [[d, m] for d in S.TABLE2 for m in S.TABLE_METHODS]
    hirl = rows[3]
    assert hirl == ["Maze", "HIRL", *S.PAPER["Maze"]["HIRL"], 1.5, 1.4, 1.6, 200.0, 199.0, 201.0, 7]
    assert rows[4] == ["Pinball", "RL", *S.PAPER["Pinball"]["RL"], None, None, None, None, None, None, None]
    assert missing == ["Pinball"]
    assert frame.loc[("Maze", "HIRL"), "Max (ours)"] == "1.50 [1.40, 1.60]"       # digits for Max
    assert frame.loc[("Maze", "IRL"), "AUC (ours)"] == "-3.0 [-4.0, -2.0]"        # one decimal for AUC
    assert frame.loc[("Maze", "HIRL"), "AUC (paper)"] == "1.448"
    assert frame.loc[("Pinball", "HIRL"), "Max (ours)"] == "missing"


@pytest.mark.parametrize("digits", [-1, 2.5, True])
def test_paper_table_refuses_digits_that_are_not_a_count_of_decimals(results, digits):
    with pytest.raises(ValueError, match="digits"):
        T.paper_table(results, S.TABLE2, digits=digits)


def test_repeated_frame_names_every_cell_of_a_repeated_value():
    frame = T.repeated_frame(S.repeated_values())
    cells = dict(zip(frame["value"], frame["cells"]))
    assert cells[299.556] == "2D-MP-1 IRL AUC; RC(FO) IRL AUC"
    assert cells[16.270] == "Two-Rooms RL AUC; Two-Rooms IRL AUC"


# --- reward convergence (C9) --------------------------------------------------------------

def conv_row(domain, level, irl, hirl, speedup, lo, hi, informative=True, note=""):
    return {"domain": domain, "level": level, "irl_median": irl, "hirl_median": hirl, "speedup": speedup,
            "ci_low": lo, "ci_high": hi, "informative": informative, "note": note}


CONV = [conv_row("A", 0.9, 60.0, 10.0, 6.0, 4.0, 8.0),
        conv_row("B", 1.25, math.inf, 20.0, math.inf, 2.0, math.inf),
        conv_row("C", None, None, None, None, None, None, informative=False, note="IRL never learns")]


def test_convergence_rows_follow_the_header():
    rows = T.convergence_rows(CONV)
    assert [len(r) for r in rows] == [len(T.CONVERGENCE_HEADER)] * 3
    assert rows[0] == ["A", 0.9, 60.0, 10.0, 6.0, 4.0, 8.0, True, ""]
    assert rows[2][-2:] == [False, "IRL never learns"]


def test_convergence_frame_says_never_and_leaves_unmeasured_cells_empty():
    frame = T.convergence_frame(CONV)
    assert list(frame.index) == ["A", "B", "C"]
    assert frame.loc["A", "level"] == "0.900" and frame.loc["A", "IRL median episodes"] == "60"
    assert frame.loc["B", "IRL median episodes"] == "never"
    assert frame.loc["B", "speedup [95% interval]"] == (f"{S.format_speedup(math.inf)} "
                                                        f"[{S.format_speedup(2.0)}, {S.format_speedup(math.inf)}]")
    assert frame.loc["C", "speedup [95% interval]"] == "" and frame.loc["C", "level"] == ""
    assert list(frame["counts"]) == ["yes", "yes", "no"]


def test_convergence_values_quote_the_rule_the_counts_and_the_recorded_verdict(results):
    ev = faster_reward_convergence(CONV)
    claim = record_claim("C9", "all domains", measured=ev["measured"], parts=ev["parts"], chapter="summary",
                         preconditions=ev["preconditions"])
    v = T.convergence_values(CONV, ev, claim, n_boot=50)
    assert v["c9_level_pct"] == 100 * S.LEVEL_FRACTION and v["c9_n_boot"] == 50
    assert (v["c9_n_domains"], v["c9_n_informative"], v["c9_n_faster"]) == (3, 2, 2)
    assert v["c9_best"] == f"{S.format_speedup(math.inf)}x (B)"     # only an undefined (NaN) speedup is left out
    assert v["c9_not_counted"] == "C (IRL never learns)"
    assert v["c9_verdict"] == claim["verdict"] == "reproduced"
    assert v["c9_parts"].count(": yes") == 2
    # nothing informative: no best, every domain not counted
    none = [conv_row("C", None, None, None, None, None, None, informative=False, note="n")]
    ev = faster_reward_convergence(none)
    v = T.convergence_values(none, ev, {"verdict": "inconclusive", "parts": ev["parts"]}, n_boot=50)
    assert v["c9_best"] == "none" and v["c9_not_counted"] == "C (n)"
    assert v["c9_parts"].count(": no") == 2
    assert T.convergence_values([CONV[0]], faster_reward_convergence([CONV[0]]), claim, 1)["c9_not_counted"] == "none"


# --- the pipeline's links ---------------------------------------------------------------

def test_pipeline_frame_has_one_column_a_method_any_domain_recorded(results):
    S.record_pipeline("a", "A", subgoals={"mean": 0.9, "ci": [0.7, 1.0]},
                      planned_success={"true": 0.8, "HIRL": {"mean": 0.05, "ci": [0.0, 0.1]}},
                      competence={"learner": "tabular Q", "mean": 0.95}, final_success={"HIRL": 0.0})
    S.record_pipeline("b", "B", planned_success={"HIRL": 0.5, "IRL": 0.25}, final_success={"Oracle": 0.4})
    pipes = S.read_pipelines(results)
    frame = T.pipeline_frame(pipes)
    # the methods in the order first seen (the files store a domain's methods sorted by name)
    assert list(frame.columns) == ["sub-goals found", "planned: HIRL", "planned: true", "planned: IRL",
                                   "planned: Oracle", "competence", "final: HIRL", "final: true", "final: IRL",
                                   "final: Oracle", "breaks at"]
    assert frame.loc["A", "sub-goals found"] == "0.90 [0.70, 1.00]"
    assert frame.loc["B", "sub-goals found"] == "not known"
    assert frame.loc["A", "planned: HIRL"] == "0.05 [0.00, 0.10]" and frame.loc["A", "planned: IRL"] == ""
    assert frame.loc["A", "competence"] == "0.95 (tabular Q)" and frame.loc["B", "competence"] == ""
    assert list(frame["breaks at"]) == [S.first_break(p) for p in pipes] == ["HIRL reward's planned success",
                                                                            "holds"]
    v = T.pipeline_values(pipes)
    assert v["pl_breaks"] == "A: HIRL reward's planned success; B: holds" and v["pl_n_domains"] == 2
    assert v["pl_subgoal_pct"] == 100 * S.SUBGOAL_THRESHOLD and v["pl_threshold"] == S.LINK_THRESHOLD


def test_pipeline_frame_and_values_with_nothing_recorded():
    assert T.pipeline_frame([]) is None
    assert T.pipeline_values([])["pl_breaks"] == "no domain recorded yet"


# --- the claims ledger ------------------------------------------------------------------

def test_ledger_markdown_has_a_line_an_entry_and_names_failed_preconditions(results):
    record_claim("C11", "Maze", "p11", "m11", {"a": True}, "maze_two_rooms", preconditions={"IRL learns": False})
    record_claim("C12", "Two-Rooms", "p12", "m12", {"a": True}, "maze_two_rooms")
    lines = T.ledger_markdown(S.ledger(results / "claims.json")).split("\n")
    assert lines[:2] == ["| claim | paper | verdict | measured | where |", "|---|---|---|---|---|"]
    assert len(lines) == 2 + 16                    # C1..C16, each tested here once or not at all
    c11 = next(ln for ln in lines if ln.startswith("| C11 "))
    assert c11 == ('| C11 (Maze) | p11 | **inconclusive** (failed precondition: IRL learns) | m11 | '
                   '<a href="maze_two_rooms.html">maze_two_rooms</a> |')
    assert next(ln for ln in lines if ln.startswith("| C12 ")).split(" | ")[2] == "**reproduced**"
    assert next(ln for ln in lines if ln.startswith("| C1 ")).endswith("| **not tested** | no chapter covers it yet | |")
