"""The build's guarantees, on a tiny book of its own (tools/execute_chapters.py).

A typo'd parameter fails before anything runs; a chapter that fails half-way
leaves the previous complete results and rendered notebook in place, and a
half-finished run that did reach the results directory is refused by the
summary's readers, naming the stale files; SIGTERM stops the kernel and its
joblib workers.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
import execute_chapters as X  # noqa: E402

from hirl import book as B  # noqa: E402
from hirl import summary as S  # noqa: E402

HEADER = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---

# {title}

"""


def cell(code, tags=None):
    t = f":tags: [{tags}]\n\n" if tags else ""
    return f"```{{code-cell}} ipython3\n{t}{code}\n```\n\n"


CHAPTER = HEADER.format(title="A chapter") + cell("n_seeds = 2\nfail = False", "parameters") + cell(
    "from hirl.book import write_csv, write_json\n"
    "write_csv('maze_metrics.csv', ['n_seeds'], [[n_seeds]])") + cell(
    "if fail:\n    raise RuntimeError('failed half-way on purpose')") + cell(
    "write_json('maze_seeds.json', {'n_seeds': n_seeds})\nprint('finished with', n_seeds)")

WORKERS = HEADER.format(title="Workers") + cell("pid_file = ''", "parameters") + cell(
    "import os, time\nfrom joblib import Parallel, delayed\n"
    "pids = sorted(set(Parallel(n_jobs=2)(delayed(os.getpid)() for _ in range(8))))\n"
    "open(pid_file + '.tmp', 'w').write(' '.join(map(str, [os.getpid()] + pids)))\n"
    "os.replace(pid_file + '.tmp', pid_file)\ntime.sleep(600)")


@pytest.fixture()
def tiny_book(tmp_path, monkeypatch):
    (tmp_path / "book").mkdir()
    (tmp_path / "book" / "index.md").write_text("# Preface\n")
    (tmp_path / "book" / "maze.md").write_text(CHAPTER)
    (tmp_path / "book" / "workers.md").write_text(WORKERS)
    (tmp_path / "_toc.yml").write_text(
        "format: jb-book\nroot: book/index\nchapters:\n  - file: book/maze\n  - file: book/workers\n")
    (tmp_path / "_config.yml").write_text("title: tiny\n")
    (tmp_path / "references.bib").write_text("")
    monkeypatch.setattr(X, "REPO", X.REPO)  # main(--root) repoints the module; undo it afterwards
    for name in ("BUILD", "SRC", "RESULTS"):
        monkeypatch.setattr(X, name, getattr(X, name))
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER", "HIRL_RESULTS_DIR"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path / "_build" / "results"))
    yield tmp_path
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER"):
        os.environ.pop(var, None)


def test_a_typo_in_a_parameter_fails_the_run_and_lists_the_parameters(tiny_book):
    with pytest.raises(SystemExit) as exc:
        X.main(["--root", str(tiny_book), "maze", "-p", "n_seed", "3"])
    msg = str(exc.value)
    assert "has no parameter(s) ['n_seed']" in msg
    assert "n_seeds (default 2)" in msg and "fail (default False)" in msg
    assert "Nothing was executed" in msg
    assert not (tiny_book / "_build" / "results" / "manifest.json").exists()


def test_a_failing_chapter_keeps_the_previous_results_and_page(tiny_book, capsys):
    root = str(tiny_book)
    res = tiny_book / "_build" / "results"
    assert X.main(["--root", root, "maze"]) == 2  # 'workers' not executed: exit 2 is "fine"
    first = B.load_manifest(res)["runs"]["book/maze"]
    assert first["status"] == "complete" and first["parameters"] == {}
    assert first["effective_parameters"] == {"n_seeds": "2", "fail": "False"}
    assert set(first["versions"]) >= {"numpy", "python"} and first["commit"]
    files = B.load_manifest(res)["files"]
    assert {files[f]["run_id"] for f in ("maze_metrics.csv", "maze_seeds.json")} == {first["run_id"]}
    page = (tiny_book / "_build" / "src" / "book" / "maze.ipynb").read_text()
    assert "finished with 2" in page

    assert X.main(["--root", root, "maze", "-p", "fail", "True", "-p", "n_seeds", "3"]) == 1
    err = capsys.readouterr().err
    assert "failed half-way on purpose" in err
    assert f"The results of its previous run {first['run_id']} (complete) are left in place" in err
    assert "previous rendered notebook" in err
    # the previous complete run is what the results directory holds, and what renders
    assert (res / "maze_metrics.csv").read_text().splitlines() == ["n_seeds", "2"]
    assert B.load_manifest(res)["runs"]["book/maze"]["run_id"] == first["run_id"]
    assert (tiny_book / "_build" / "src" / "book" / "maze.ipynb").read_text() == page
    # and what the failed run wrote is kept aside for inspection
    aside = tiny_book / "_build" / "failed" / "book" / "maze" / "results" / "maze_metrics.csv"
    assert aside.read_text().splitlines() == ["n_seeds", "3"]
    assert "failed half-way" in (tiny_book / "_build" / "failed" / "book" / "maze.ipynb").read_text()
    B.check_current(res / "maze_metrics.csv")
    B.check_current(res / "maze_seeds.json")


def test_a_complete_run_retires_files_it_no_longer_writes(tiny_book):
    res = tiny_book / "_build" / "results"
    assert X.main(["--root", str(tiny_book), "maze"]) == 2
    B.atomic_write_text(res / "maze_old.csv", "x\n")  # as if an earlier version had written it
    m = B.load_manifest(res)
    m["files"]["maze_old.csv"] = dict(m["files"]["maze_seeds.json"], run_id="an-earlier-run")
    B.save_manifest(m, res)
    with pytest.raises(B.MixedRunsError, match=r"stale files from earlier runs: \['maze_old.csv'\]"):
        B.check_current(res / "maze_seeds.json")
    assert X.main(["--root", str(tiny_book), "maze"]) == 2
    assert not (res / "maze_old.csv").exists()
    assert (tiny_book / "_build" / "stale" / "book" / "maze" / "maze_old.csv").exists()
    B.check_current(res / "maze_seeds.json")


def test_summary_refuses_results_of_a_run_that_failed_half_way(tmp_path, monkeypatch):
    """A chapter run by hand (no guard) that dies after its first file."""
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER"):  # begin_run sets them; leave none behind
        monkeypatch.delenv(var, raising=False)
    r1 = B.begin_run("book/maze_two_rooms", {"n_seeds": 3}, tmp_path)
    B.write_csv("maze_metrics.csv", S_METRICS_HEADER, [["RL"] + [0.5] * 6 + [3]])
    B.write_json("maze_seeds.json", {"eval_episodes": [1], "curves": {"RL": [[0.5]] * 3}})
    B.finish_run("book/maze_two_rooms", r1["run_id"], ok=True, results=tmp_path)
    assert S.read_metrics(tmp_path, "maze")["RL"]["n"] == 3
    assert S.read_seed_curves(tmp_path, "maze")["curves"]["RL"].shape == (3, 1)

    B.begin_run("book/maze_two_rooms", {"n_seeds": 2}, tmp_path)
    B.write_csv("maze_metrics.csv", S_METRICS_HEADER, [["RL"] + [0.4] * 6 + [2]])
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER"):  # the chapter died; the summary runs later
        monkeypatch.delenv(var)
    with pytest.raises(B.MixedRunsError, match=r"stale files from earlier runs: \['maze_seeds.json'\]"):
        S.read_seed_curves(tmp_path, "maze")
    with pytest.raises(B.MixedRunsError, match=r"running.*maze_metrics.csv.*stale files.*maze_seeds.json"):
        S.read_metrics(tmp_path, "maze")
    monkeypatch.setenv("HIRL_ALLOW_MIXED_RUNS", "1")  # told to, it combines them
    assert S.read_metrics(tmp_path, "maze")["RL"]["n"] == 2


S_METRICS_HEADER = ["method", "max_mean", "max_ci_low", "max_ci_high", "auc_mean", "auc_ci_low",
                    "auc_ci_high", "n_seeds"]


def test_claims_carry_their_run_and_stale_ones_are_refused(tmp_path, monkeypatch):
    from hirl.claims import record_claim

    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path))
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER"):
        monkeypatch.delenv(var, raising=False)
    r1 = B.begin_run("book/maze_two_rooms", {}, tmp_path)
    e = record_claim("C1", "Maze", "p", "m", {"a": True}, chapter="Maze")
    assert e["run"] == {"run_id": r1["run_id"], "chapter": "book/maze_two_rooms"}
    B.finish_run("book/maze_two_rooms", r1["run_id"], ok=True, results=tmp_path)
    monkeypatch.delenv("HIRL_RUN_ID")
    S.ledger(tmp_path / "claims.json")
    r2 = B.begin_run("book/maze_two_rooms", {}, tmp_path)  # a rerun that no longer records C1
    B.finish_run("book/maze_two_rooms", r2["run_id"], ok=True, results=tmp_path)
    monkeypatch.delenv("HIRL_RUN_ID")
    with pytest.raises(B.MixedRunsError, match=rf"C1/Maze \(run {r1['run_id']}"):
        S.ledger(tmp_path / "claims.json")


def test_sigterm_stops_the_kernel_and_its_joblib_workers(tiny_book):
    psutil = pytest.importorskip("psutil")
    pid_file = tiny_book / "pids.txt"
    env = dict(os.environ, HIRL_RESULTS_DIR=str(tiny_book / "_build" / "results"))
    proc = subprocess.Popen([sys.executable, str(REPO / "tools" / "execute_chapters.py"), "--root",
                             str(tiny_book), "workers", "-p", "pid_file", str(pid_file)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not pid_file.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the chapter never started its workers"
            time.sleep(0.2)
        pids = [int(p) for p in pid_file.read_text().split()]
        assert len(pids) >= 2  # the kernel and at least one worker
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "SIGTERM: stopped" in err and "was interrupted" in err

    def alive(pid):
        try:
            return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    time.sleep(0.5)
    assert [p for p in pids if alive(p)] == []
    m = B.load_manifest(tiny_book / "_build" / "results")
    assert m["runs"] == {}  # restored: no run of it had completed
    assert [r["status"] for r in m["failed_runs"]] == ["failed"]


def test_make_dry_run_of_a_chapter_executes_nothing(tmp_path):
    import shutil

    if shutil.which("make") is None:
        pytest.skip("no make")
    env = dict(os.environ, HIRL_RESULTS_DIR=str(tmp_path))
    r = subprocess.run(["make", "-n", "-C", str(REPO), "chapter", "NAME=mdp", "PARAMS=-p n_seeds 2"],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "tools/execute_chapters.py --render mdp -p n_seeds 2" in r.stdout
    assert "=== executing" not in r.stdout + r.stderr  # printed only when a chapter really runs
    assert list(tmp_path.iterdir()) == []


# --- parameter profiles (tools/profiles.yml) ---------------------------------------

def test_a_profile_runs_its_chapters_with_its_parameters_and_the_command_line_wins(tiny_book):
    (tiny_book / "tools").mkdir()
    (tiny_book / "tools" / "profiles.yml").write_text("big:\n  maze:\n    n_seeds: 7\n")
    results = tiny_book / "_build" / "results"
    X.main(["--root", str(tiny_book), "maze", "--profile", "big", "--no-dependents"])
    assert json.loads((results / "maze_seeds.json").read_text())["n_seeds"] == 7
    X.main(["--root", str(tiny_book), "maze", "--profile", "big", "-p", "n_seeds", "4", "--no-dependents"])
    assert json.loads((results / "maze_seeds.json").read_text())["n_seeds"] == 4


def test_bad_profiles_fail_before_anything_runs(tiny_book):
    (tiny_book / "tools").mkdir()
    path = tiny_book / "tools" / "profiles.yml"
    for text, match in (("big:\n  maze:\n    n_seeds: 7\n", "no profile 'paper'"),
                        ("paper:\n  nowhere:\n    n_seeds: 7\n", "not in _toc.yml: \\['nowhere'\\]"),
                        ("paper:\n  maze: 7\n", "a mapping of parameters"),
                        ("paper:\n  maze:\n    n_seed: 7\n", "has no parameter\\(s\\) \\['n_seed'\\]")):
        path.write_text(text)
        with pytest.raises(SystemExit, match=match):
            X.main(["--root", str(tiny_book), "maze", "--profile", "paper", "--no-dependents"])
        assert not (tiny_book / "_build" / "results" / "manifest.json").exists()


def test_every_profile_parameter_is_its_chapters_parameter_of_the_same_type(tmp_path):
    """A chapter that renames or retypes a parameter breaks the profiles: found here, not on a cluster."""
    import ast

    import jupytext
    import papermill
    import yaml

    profiles = yaml.safe_load((REPO / "tools" / "profiles.yml").read_text())
    assert "paper" in profiles
    chapters = {Path(e).name: e for e in X.toc_files()}
    for name, chapter_params in profiles.items():
        for chapter, params in chapter_params.items():
            assert chapter in chapters, f"profile {name}: no chapter {chapter}"
            nb = tmp_path / f"{chapter}.ipynb"  # converted here, not in the build's _build/executing
            jupytext.write(jupytext.read(REPO / f"{chapters[chapter]}.md"), nb, fmt="ipynb")
            known = papermill.inspect_notebook(str(nb))
            for k, v in params.items():
                assert k in known, f"profile {name}: {chapter} has no parameter {k}"
                try:
                    d = ast.literal_eval(known[k]["default"])
                except ValueError:
                    continue  # a computed default (e.g. list(range(10))): the name is what can be checked
                ok = type(v) is type(d) or (isinstance(d, float) and type(v) is int)
                assert ok, f"profile {name}: {chapter}.{k} = {v!r}, but the default is {d!r}"
                if isinstance(d, list) and d:
                    kinds = {type(x) for x in d} | ({int} if float in {type(x) for x in d} else set())
                    assert {type(x) for x in v} <= kinds, f"profile {name}: {chapter}.{k} = {v!r} against {d!r}"
