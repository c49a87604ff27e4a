"""Small helpers the chapters share: where results go, where they came from, timing.

Chapters write every table and figure's numbers as machine-readable files under
``_build/results/`` so that two builds can be diffed. ``make`` sets
``HIRL_RESULTS_DIR``; run by hand, a chapter writes to ``_build/results`` under
the repository root.

Every file is written atomically (a temporary file in the same directory, then
a rename), so a run killed mid-write leaves the previous complete file, never a
truncated one. And every file written through :func:`write_json` /
:func:`write_csv` gets an entry in ``manifest.json`` beside it: the chapter, the
run id, the chapter's parameters, the commit and the package versions. A *run*
is one execution of one chapter; ``tools/execute_chapters.py`` opens it
(:func:`begin_run`) and closes it as complete or failed (:func:`finish_run`).
Readers that combine several files (the summary, the preface) call
:func:`check_current` on each: it refuses a file that is not from its
chapter's latest complete run, naming the stale files, so that results of a
chapter that failed half-way cannot be mixed with those of an earlier run.

The submodules ``hirl.book.<chapter>`` hold what one chapter builds (its figures and
tables, each a tested function), so that a chapter carries the argument and the
parameters, and the package the code.
"""

from __future__ import annotations

import ast
import json
import os
import platform
import subprocess
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

from ..stats import format_ci, mean_ci

__all__ = ["results_dir", "json_text", "write_json", "write_csv", "read_json", "atomic_write_text", "ChapterTimer",
           "machine_description", "glue", "begin_run", "finish_run", "run_stamp", "check_current",
           "check_claims_current", "load_manifest", "save_manifest", "MixedRunsError", "MANIFEST", "method_key",
           "paper_rows", "claim_values", "interval", "chapter_parameters"]

MANIFEST = "manifest.json"
#: packages whose versions a result's provenance records
_VERSIONED = ("numpy", "scipy", "numba", "scikit-learn", "gymnasium", "pymunk", "papermill", "hirl")

_REPO = Path(__file__).resolve().parents[2]


def results_dir() -> Path:
    d = Path(os.environ.get("HIRL_RESULTS_DIR", _REPO / "_build" / "results"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float):
        # 17 significant digits round-trip a double exactly: equal runs give equal files.
        return float(repr(x)) if np.isfinite(x) else None
    return x


def json_text(data) -> str:
    """``data`` as the text of a results file: plain JSON types (numpy arrays and scalars
    converted, floats exact, NaN and infinities as null), sorted keys, one trailing newline.
    Equal data give equal text, so two builds' files diff cleanly."""
    return json.dumps(_plain(data), indent=1, sort_keys=True) + "\n"


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename.

    ``os.replace`` is atomic on POSIX: a reader, or a run killed at any moment,
    sees either the old complete file or the new one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def read_json(path, what: str | None = None):
    """JSON of ``path``, or a ValueError naming the file when it is not valid JSON."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{path} is not valid JSON (truncated or corrupted? {err}); "
                         f"rerun {what or 'the chapter that writes it'}") from None


def write_json(name: str, data) -> Path:
    """Write ``data`` to ``results_dir()/name`` (sorted keys, so builds diff cleanly)."""
    path = atomic_write_text(results_dir() / name, json_text(data))
    _record_file(path)
    return path


def write_csv(name: str, header: list[str], rows) -> Path:
    """Write a table as CSV; floats with 17 significant digits."""
    import csv
    import io

    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(header)
    for row in rows:
        w.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row])
    path = atomic_write_text(results_dir() / name, buf.getvalue())
    _record_file(path)
    return path


# --- provenance ----------------------------------------------------------------

class MixedRunsError(ValueError):
    """Result files of one chapter come from different runs of it."""


def load_manifest(results: Path | None = None) -> dict:
    """``manifest.json`` of the results directory: {"runs": chapter -> run, "files": name -> entry}."""
    path = Path(results or results_dir()) / MANIFEST
    if not path.exists():
        return {"runs": {}, "files": {}}
    m = read_json(path, "the chapters (make book)")
    m.setdefault("runs", {})
    m.setdefault("files", {})
    return m


def save_manifest(m: dict, results: Path | None = None) -> None:
    atomic_write_text(Path(results or results_dir()) / MANIFEST, json.dumps(m, indent=1, sort_keys=True) + "\n")


def _commit() -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=_REPO, capture_output=True, text=True,
                              timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=_REPO,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (head or "unknown") + ("+uncommitted changes" if dirty else "")


def _versions() -> dict:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def begin_run(chapter: str, parameters: dict, results: Path | None = None, effective: dict | None = None) -> dict:
    """Open a run of ``chapter`` (e.g. "book/mdp") in the manifest; returns its record.

    ``parameters`` are the ones given on the command line; ``effective`` all of
    the chapter's parameters with the values used (defaults included).

    The record is also put in the environment (``HIRL_RUN_ID``,
    ``HIRL_CHAPTER``), which the chapter's kernel inherits, so that every file
    it writes is attributed to this run.
    """
    run = {"run_id": time.strftime("%Y%m%dT%H%M%S") + "-" + uuid.uuid4().hex[:8],
           "chapter": chapter, "parameters": _plain(dict(parameters)),
           "effective_parameters": _plain(dict(effective if effective is not None else parameters)),
           "commit": _commit(),
           "versions": _versions(), "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "status": "running"}
    m = load_manifest(results)
    m["runs"][chapter] = run
    save_manifest(m, results)
    os.environ["HIRL_RUN_ID"] = run["run_id"]
    os.environ["HIRL_CHAPTER"] = chapter
    return run


def finish_run(chapter: str, run_id: str, ok: bool, results: Path | None = None) -> None:
    """Mark the run complete (``ok``) or failed in the manifest."""
    m = load_manifest(results)
    run = m["runs"].get(chapter)
    if run is None or run["run_id"] != run_id:
        raise RuntimeError(f"the manifest does not hold run {run_id} of {chapter}")
    run["status"] = "complete" if ok else "failed"
    run["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    save_manifest(m, results)


_INTERACTIVE: dict = {}


def run_stamp() -> dict:
    """{"run_id", "chapter"} of the run this process writes for.

    Outside ``tools/execute_chapters.py`` (a chapter opened in Jupyter, a test)
    there is no such run; the process then opens one of its own, chapter
    "interactive", on its first write.
    """
    rid = os.environ.get("HIRL_RUN_ID")
    if rid:
        return {"run_id": rid, "chapter": os.environ.get("HIRL_CHAPTER", "unknown")}
    d = results_dir()
    if str(d) not in _INTERACTIVE:
        run = {"run_id": "interactive-" + uuid.uuid4().hex[:8], "chapter": "interactive", "parameters": {},
               "commit": _commit(), "versions": _versions(), "status": "interactive",
               "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        m = load_manifest(d)
        m["runs"]["interactive"] = run
        save_manifest(m, d)
        _INTERACTIVE[str(d)] = run["run_id"]
    return {"run_id": _INTERACTIVE[str(d)], "chapter": "interactive"}


def _record_file(path: Path) -> None:
    d = results_dir()
    stamp = run_stamp()
    m = load_manifest(d)
    run = m["runs"].get(stamp["chapter"], {})
    entry = dict(stamp)
    for k in ("parameters", "effective_parameters", "commit", "versions", "started"):
        entry[k] = run.get(k) if run.get("run_id") == stamp["run_id"] else None
    try:
        name = str(Path(path).resolve().relative_to(d.resolve()))
    except ValueError:
        name = str(path)
    m["files"][name] = entry
    save_manifest(m, d)


def check_current(path, results: Path | None = None, allow_mixed: bool | None = None) -> dict | None:
    """Refuse a result file that does not come from its chapter's latest complete run.

    Returns the file's manifest entry (None for a file the manifest does not
    know, e.g. one written by hand). Raises :class:`MixedRunsError` naming the
    stale files of the chapter when its files come from different runs, or
    when its latest run did not complete. ``allow_mixed`` (default: the
    environment variable ``HIRL_ALLOW_MIXED_RUNS=1``) lets a reader combine
    them anyway, e.g. to look at a half-finished build on purpose.
    """
    if allow_mixed is None:
        allow_mixed = os.environ.get("HIRL_ALLOW_MIXED_RUNS") == "1"
    path = Path(path).resolve()
    if results is not None:
        d = Path(results).resolve()
    else:  # the results directory the file lies in (it may sit in a sub-directory of it)
        env = os.environ.get("HIRL_RESULTS_DIR")
        d = Path(env).resolve() if env and Path(env).resolve() in path.parents else path.parent
    m = load_manifest(d)
    try:
        name = str(path.relative_to(d))
    except ValueError:
        name = str(path)
    entry = m["files"].get(name)
    if entry is None or allow_mixed or entry["run_id"] == os.environ.get("HIRL_RUN_ID"):
        return entry  # unknown to the manifest, allowed, or written by the run now reading it
    chapter = entry["chapter"]
    latest = m["runs"].get(chapter)
    if latest is None:
        return entry
    mine = sorted(n for n, e in m["files"].items() if e["chapter"] == chapter)
    stale = [n for n in mine if m["files"][n]["run_id"] != latest["run_id"]]
    fresh = [n for n in mine if n not in stale]
    status = latest.get("status")
    if stale:
        raise MixedRunsError(
            f"{name}: the results of {chapter} come from different runs. Its latest run "
            f"{latest['run_id']} ({status}) wrote {fresh or 'none of them'}; stale files from earlier runs: {stale}. "
            f"Rerun the chapter (make chapter NAME={Path(chapter).name}), or set HIRL_ALLOW_MIXED_RUNS=1 "
            "to combine them anyway.")
    if status in ("running", "failed"):
        raise MixedRunsError(
            f"{name} comes from run {latest['run_id']} of {chapter}, which is {status} (it did not "
            f"complete); its files: {fresh or stale}. Rerun the chapter, or set HIRL_ALLOW_MIXED_RUNS=1.")
    return entry


def machine_description() -> str:
    return f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


class ChapterTimer:
    """Wall-clock time of a chapter's execution, started in its first cell."""

    def __init__(self):
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


def glue(name: str, value, display: bool = False):
    """myst-nb's ``glue`` that first turns numpy scalars into Python numbers.

    myst-nb formats a glued number from its ``text/plain`` repr, and numpy 2 writes
    ``np.float64(0.5)`` there, which the format spec ``{glue:text}`key:.2f``` cannot read.
    """
    from myst_nb import glue as _glue

    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    return _glue(name, value, display=display)


def check_claims_current(entries: list[dict], results: Path | None = None, allow_mixed: bool | None = None) -> None:
    """Refuse ledger entries recorded by an earlier run of a chapter than its latest one.

    Each entry of ``claims.json`` carries the run that recorded it
    (:func:`run_stamp`); a chapter rerun without recording a claim again would
    otherwise leave the earlier verdict standing as if current.
    """
    if allow_mixed is None:
        allow_mixed = os.environ.get("HIRL_ALLOW_MIXED_RUNS") == "1"
    if allow_mixed:
        return
    m = load_manifest(results)
    now = os.environ.get("HIRL_RUN_ID")
    stale = []
    for e in entries:
        run = e.get("run") or {}
        latest = m["runs"].get(run.get("chapter"))
        if not run or latest is None or run.get("run_id") == now:
            continue
        if run["run_id"] != latest["run_id"] or latest.get("status") in ("running", "failed"):
            stale.append(f"{e.get('id')}/{e.get('scope')} (run {run['run_id']} of {run['chapter']}, "
                         f"latest {latest['run_id']} {latest.get('status')})")
    if stale:
        raise MixedRunsError("claims.json holds entries from runs other than their chapter's latest "
                             f"complete run: {stale}. Rerun those chapters, or set HIRL_ALLOW_MIXED_RUNS=1.")


# --- what several chapters' tables and verdicts share --------------------------------


def method_key(method: str) -> str:
    """The glue names' form of a method: ``"TSC+Endpoints"`` -> ``"TSC_Endpoints"``,
    ``"RL (success)"`` -> ``"RLsuccess"``."""
    return method.replace("+", "_").replace(" ", "").replace("(", "").replace(")", "")


def paper_rows(met: dict, methods, paper: dict) -> tuple[list, dict]:
    """A paper table's rows of ``methods`` (method, Max, AUC, paper Max, paper AUC): Max and
    AUC (mean [95% CI] of ``met``, :meth:`hirl.experiments.ExperimentResult.metrics`) beside
    the paper's values (``paper``: method -> (Max, AUC); blank where the paper has no such
    method), and the glue values ``max_<method>`` and ``auc_<method>`` (:func:`method_key`)."""
    rows = [[m, format_ci(met[m]["max"]), format_ci(met[m]["auc"], 2), *paper.get(m, ("", ""))] for m in methods]
    values = {}
    for m in methods:
        values[f"max_{method_key(m)}"] = format_ci(met[m]["max"])
        values[f"auc_{method_key(m)}"] = format_ci(met[m]["auc"], 2)
    return rows, values


def claim_values(name: str, c: dict) -> dict:
    """A recorded claim's verdict (with the failed preconditions, if any), measurement and
    parts as the prose quotes them: ``<name>_verdict``, ``<name>_measured``, ``<name>_parts``."""
    why = f" (failed preconditions: {'; '.join(c['inconclusive_because'])})" if c["inconclusive_because"] else ""
    return {f"{name}_verdict": c["verdict"] + why, f"{name}_measured": c["measured"],
            f"{name}_parts": "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in c["parts"].items())}


def interval(v) -> dict:
    """A mean with its 95% interval, as the pipeline record stores it."""
    c = mean_ci(np.asarray(v, dtype=float))
    return {"mean": float(c.mean), "ci": [float(c.low), float(c.high)]}


def chapter_parameters(chapter: str, book: Path | None = None) -> dict:
    """The defaults of ``book/<chapter>.md``'s parameters cell, name -> value.

    For scripts outside the book that must use a chapter's settings (the development
    measurements under ``benchmarks/``): reading them from the cell leaves one source,
    which papermill also reads. Every assignment of the cell must be a Python literal, or
    ``dict(name=literal, ...)`` (how the chapters write their grid settings).
    """
    path = Path(book or _REPO / "book") / f"{chapter}.md"
    if not path.is_file():
        raise FileNotFoundError(f"no chapter {chapter!r}: {path} does not exist")
    import jupytext

    cells = [c for c in jupytext.read(path).cells
             if c.cell_type == "code" and "parameters" in c.metadata.get("tags", [])]
    if len(cells) != 1:
        raise ValueError(f"{path.name} must have one parameters cell, found {len(cells)}")
    out = {}
    for node in ast.parse(cells[0].source).body:
        if not (isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name)):
            raise ValueError(f"{path.name}'s parameters cell line {node.lineno}: only 'name = literal' assignments")
        value = node.value
        try:
            if (isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id == "dict"
                    and not value.args and all(k.arg is not None for k in value.keywords)):
                out[node.targets[0].id] = {k.arg: ast.literal_eval(k.value) for k in value.keywords}
            else:
                out[node.targets[0].id] = ast.literal_eval(value)
        except ValueError:
            raise ValueError(f"{path.name}'s parameter {node.targets[0].id} is not a literal") from None
    return out
