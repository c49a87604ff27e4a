"""The book's structure: every toc entry exists, notebooks carry no outputs and
start with a parameters cell, and no chapter is left out of the toc; and the table and
verdict helpers that several chapters share (hirl.book)."""

import json
import sys
from pathlib import Path

import jupytext
import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
from execute_chapters import is_notebook, source_of, toc_files  # noqa: E402

ENTRIES = toc_files()


def test_every_toc_entry_exists():
    for e in ENTRIES:
        assert source_of(e).exists()


@pytest.mark.parametrize("entry", [e for e in ENTRIES if is_notebook(source_of(e))])
def test_notebook_has_no_outputs_and_starts_with_parameters(entry):
    path = source_of(entry)
    if path.suffix == ".ipynb":
        raw = json.loads(path.read_text())
        assert all(not c.get("outputs") and not c.get("execution_count") for c in raw["cells"]), \
            f"{path} carries outputs"
    nb = jupytext.read(path)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path} has no code cell"
    assert "parameters" in code[0].metadata.get("tags", []), \
        f"the first code cell of {path} must be tagged 'parameters'"


def test_no_chapter_missing_from_toc():
    listed = {source_of(e).resolve() for e in ENTRIES}
    chapters = {p.resolve() for p in (REPO / "book").glob("*") if p.suffix in (".md", ".ipynb")}
    assert chapters - listed == set(), f"not in _toc.yml: {sorted(chapters - listed)}"


def test_non_notebook_pages_have_no_code_cells():
    for e in ENTRIES:
        p = source_of(e)
        if not is_notebook(p):
            assert "{code-cell}" not in p.read_text(), f"{p} has code cells but no kernelspec"


def test_json_text_is_plain_exact_and_sorted():
    import numpy as np

    from hirl.book import json_text

    x = 0.1 + 0.2  # not 0.3: the text must carry every bit
    data = {"b": np.array([1.5, np.nan]), "a": (np.int64(3), np.float64(x), float("inf")), 2: np.bool_(True)}
    text = json_text(data)
    assert text == ('{\n "2": true,\n "a": [\n  3,\n  0.30000000000000004,\n  null\n ],\n'
                    ' "b": [\n  1.5,\n  null\n ]\n}\n')
    assert json.loads(text)["a"][1] == x
    assert json_text(dict(reversed(list(data.items())))) == text  # key order does not matter


# --- what several chapters' tables and verdicts share (hirl.book) ----------------------

def test_claim_values_name_failed_preconditions():
    from hirl.book import claim_values

    c = {"verdict": "inconclusive", "measured": "m", "parts": {"a": True, "b": False},
         "inconclusive_because": ["the learner is competent"]}
    v = claim_values("c13", c)
    assert v == {"c13_verdict": "inconclusive (failed preconditions: the learner is competent)",
                 "c13_measured": "m", "c13_parts": "a: yes; b: no"}
    assert claim_values("c8", {**c, "inconclusive_because": []})["c8_verdict"] == "inconclusive"


def test_method_key_and_interval():
    import numpy as np

    from hirl.book import interval, method_key
    from hirl.stats import mean_ci

    methods = ["RL", "RL (success)", "IRL", "TSC+Endpoints", "HIRL"]
    assert [method_key(m) for m in methods] == ["RL", "RLsuccess", "IRL", "TSC_Endpoints", "HIRL"]
    i = interval([1.0, 2.0, 3.0])
    c = mean_ci(np.array([1.0, 2.0, 3.0]))
    assert i == {"mean": 2.0, "ci": [float(c.low), float(c.high)]} and i["ci"][0] < 2.0 < i["ci"][1]


def test_paper_rows_put_each_method_beside_the_papers_values():
    import numpy as np

    from hirl.book import paper_rows
    from hirl.stats import format_ci, mean_ci

    met = {m: {"max": mean_ci(np.array(v)), "auc": mean_ci(10 * np.array(v))}
           for m, v in {"HIRL": [0.5, 0.7, 0.9], "RL (success)": [0.1, 0.2, 0.3]}.items()}
    rows, values = paper_rows(met, ["HIRL", "RL (success)"], {"HIRL": (0.722, 8.331)})
    assert rows == [["HIRL", format_ci(met["HIRL"]["max"]), format_ci(met["HIRL"]["auc"], 2), 0.722, 8.331],
                    ["RL (success)", format_ci(met["RL (success)"]["max"]), format_ci(met["RL (success)"]["auc"], 2),
                     "", ""]]                                   # blank: the paper has no such method
    assert values == {"max_HIRL": rows[0][1], "auc_HIRL": rows[0][2],
                      "max_RLsuccess": rows[1][1], "auc_RLsuccess": rows[1][2]}


HEADER = ("---\njupytext:\n  text_representation:\n    extension: .md\n    format_name: myst\nkernelspec:\n"
          "  display_name: Python 3\n  language: python\n  name: python3\n---\n\n")


def _chapter(tmp_path, cells):
    body = "".join(f"```{{code-cell}} ipython3\n{tags}\n{src}\n```\n\n" for tags, src in cells)
    (tmp_path / "toy.md").write_text(HEADER + "# Toy\n\n" + body)
    return tmp_path


def test_chapter_parameters_are_the_literals_of_the_parameters_cell(tmp_path):
    from hirl.book import chapter_parameters

    book = _chapter(tmp_path, [(":tags: [parameters]\n", "n = 3   # seeds\nbins = [(8, 8), (10, 10)]\nrate = 0.5\n"
                                                          "grid = dict(x=0.2, levels=3)"),
                               ("", "x = n + 1")])
    assert chapter_parameters("toy", book) == {"n": 3, "bins": [(8, 8), (10, 10)], "rate": 0.5,
                                               "grid": {"x": 0.2, "levels": 3}}
    # the parking development measurements read the chapter's cells and learner from here
    k = chapter_parameters("parking")
    assert k["grid"] == {"x_width": 0.2, "heading_bins_in_tolerance": 1, "speed_levels": 3, "y_top": -0.4}
    # the pinball development measurement reads the chapter's grid settings from here
    p = chapter_parameters("pinball")
    assert p["candidate_bins"][0] == (8, 8, 3, 3) and p["discount"] == 0.99 and p["dev_seeds"] == [0]


def test_chapter_parameters_refuse_what_is_not_one_cell_of_literals(tmp_path):
    from hirl.book import chapter_parameters

    with pytest.raises(FileNotFoundError, match="no chapter 'nope'"):
        chapter_parameters("nope", tmp_path)
    with pytest.raises(ValueError, match="parameter n is not a literal"):
        chapter_parameters("toy", _chapter(tmp_path, [(":tags: [parameters]\n", "n = len([1])")]))
    with pytest.raises(ValueError, match="parameter g is not a literal"):
        chapter_parameters("toy", _chapter(tmp_path, [(":tags: [parameters]\n", "g = dict(x=len([1]))")]))
    with pytest.raises(ValueError, match="one parameters cell, found 2"):
        chapter_parameters("toy", _chapter(tmp_path, [(":tags: [parameters]\n", "n = 1")] * 2))
    with pytest.raises(ValueError, match="only 'name = literal'"):
        chapter_parameters("toy", _chapter(tmp_path, [(":tags: [parameters]\n", "import os")]))
