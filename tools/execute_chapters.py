"""Execute the book's chapters with papermill into the build tree.

    python tools/execute_chapters.py                 # every chapter in _toc.yml
    python tools/execute_chapters.py mdp -p n_seeds 3  # one chapter, other parameters,
                                                       # then the pages that summarise it
    python tools/execute_chapters.py --profile paper   # every chapter, the paper-scale
                                                       # parameters of tools/profiles.yml

Sources are never modified: each MyST notebook ``book/X.md`` is converted to
ipynb (jupytext) and executed by papermill (with the chapter's build directory
as working directory and ``HIRL_RESULTS_DIR`` pointing at ``_build/results``)
into ``_build/executing/``; only when it completes does it replace
``_build/src/book/X.ipynb``, which Jupyter Book then renders with execution
off. The root page and the summary combine the other chapters' results, so
they run last, and after a single chapter they run again.

Trust in the results:

- A parameter the chapter's parameters cell does not define fails the run
  before anything executes, listing the chapter's parameters (papermill itself
  only warns, and a typo silently ran the defaults).
- Each execution is a *run* with an id, recorded in ``_build/results/manifest.json``
  with the chapter, its parameters, the commit and the package versions
  (:mod:`hirl.book`); every result file it writes is attributed to it.
- A chapter that fails (or is interrupted) leaves the previous complete results
  and the previous rendered notebook in place: the files it had written are
  moved to ``_build/failed/``, with its notebook and traceback, and the
  message says so. A chapter that completes retires (to ``_build/stale/``)
  the files of its earlier runs that it no longer writes.
- SIGINT and SIGTERM stop every process the build started (the kernel and its
  joblib/loky workers) before the build exits.

Each chapter's wall-clock time is recorded in ``_build/results/timings.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
BUILD = REPO / "_build"
SRC = BUILD / "src"
RESULTS = BUILD / "results"
STATIC = ["_config.yml", "_toc.yml", "references.bib"]
#: chapters that combine the others' results: rerun (in this order, the root
#: page last) after any single chapter
DEPENDENTS = ["book/summary"]


def set_root(root: Path) -> None:
    """Point the build at another book (the tests build a tiny one)."""
    global REPO, BUILD, SRC, RESULTS
    REPO = Path(root).resolve()
    BUILD = REPO / "_build"
    SRC = BUILD / "src"
    RESULTS = BUILD / "results"


def toc_files(toc_path: Path | None = None) -> list[str]:
    """Files of the toc (without extension), in reading order, root first."""
    toc = yaml.safe_load((toc_path or REPO / "_toc.yml").read_text())
    out = [toc["root"]]

    def walk(entries):
        for e in entries or []:
            if "file" in e:
                out.append(e["file"])
            walk(e.get("sections"))

    for part in toc.get("parts", []):
        walk(part.get("chapters"))
    walk(toc.get("chapters"))
    return out


def source_of(entry: str) -> Path:
    for ext in (".md", ".ipynb"):
        p = REPO / (entry + ext)
        if p.exists():
            return p
    raise FileNotFoundError(f"_toc.yml lists {entry!r} but neither {entry}.md nor {entry}.ipynb exists")


def is_notebook(path: Path) -> bool:
    """A .ipynb, or a MyST markdown file with a jupytext/kernelspec header."""
    if path.suffix == ".ipynb":
        return True
    text = path.read_text()
    return text.startswith("---") and "kernelspec:" in text.split("---", 2)[1]


def parse_params(pairs: list[list[str]]) -> dict:
    # Values are read as YAML, as papermill's own -p does: 3 -> int, 0.5 -> float.
    return {k: yaml.safe_load(v) for k, v in pairs}


class ChapterFailed(Exception):
    pass


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived; every child process has been stopped."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def stop_children(timeout: float = 5.0) -> list[int]:
    """Terminate, then kill, every descendant process (kernel, joblib/loky workers)."""
    import psutil

    me = psutil.Process()
    # The whole tree first: once the kernel dies its workers are re-parented
    # away from us and could no longer be found.
    procs = me.children(recursive=True)
    for p in procs:
        try:
            p.terminate()
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(procs, timeout=timeout)
    for p in alive:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass
    psutil.wait_procs(alive, timeout=timeout)
    return [p.pid for p in procs]


def _on_signal(signum, frame):
    # Ignore repeats while stopping the tree, then unwind through the failure path.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    pids = stop_children()
    print(f"\n{signal.Signals(signum).name}: stopped {len(pids)} child process(es) {pids}",
          file=sys.stderr, flush=True)
    raise Interrupted(signum)


def prepare(entry: str) -> Path:
    """The chapter converted to ipynb in ``_build/executing`` (its build copy is untouched)."""
    import jupytext

    src = source_of(entry)
    tmp = BUILD / "executing" / (entry + ".ipynb")
    tmp.parent.mkdir(parents=True, exist_ok=True)
    nb = jupytext.read(src)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    jupytext.write(nb, tmp, fmt="ipynb")
    return tmp


def load_profile(name: str, path: Path | None = None) -> dict:
    """Chapter name -> parameters of profile ``name`` of ``tools/profiles.yml``.

    An unknown profile, or a profile naming a chapter that is not in ``_toc.yml``, fails
    before anything runs (a profile's parameters themselves are checked per chapter by
    :func:`check_parameters`).
    """
    path = Path(path or REPO / "tools" / "profiles.yml")
    profiles = yaml.safe_load(path.read_text()) if path.is_file() else {}
    if not isinstance(profiles, dict) or name not in profiles:
        raise SystemExit(f"no profile {name!r} in {path}; profiles: {', '.join(sorted(profiles or {})) or 'none'}")
    chapters = {Path(e).name for e in toc_files()}
    out = profiles[name] or {}
    unknown = sorted(set(out) - chapters)
    if unknown:
        raise SystemExit(f"profile {name!r} names chapters that are not in _toc.yml: {unknown}")
    bad = [c for c, p in out.items() if not isinstance(p, dict) or not p]
    if bad:
        raise SystemExit(f"profile {name!r}: give each chapter a mapping of parameters, not {bad}")
    return out


def check_parameters(entry: str, nb_path: Path, params: dict) -> dict:
    """Fail on a parameter the chapter's parameters cell does not define.

    Returns every parameter of the chapter with the value this run uses (a
    default as the source text of the parameters cell).
    """
    import papermill as pm

    known = pm.inspect_notebook(str(nb_path))
    unknown = sorted(set(params) - set(known))
    if unknown:
        listing = ", ".join(f"{k} (default {v['default']})" for k, v in known.items()) or "none"
        raise SystemExit(f"{source_of(entry).relative_to(REPO)} has no parameter(s) {unknown}; "
                         f"its parameters are: {listing}. Nothing was executed.")
    return {k: params.get(k, v["default"]) for k, v in known.items()}


class ResultsGuard:
    """The results of one chapter as they were before it ran, to restore if it fails.

    Result files are replaced by rename (hirl.book.atomic_write_text), so a
    hard link to each keeps its previous content at no cost.
    """

    def __init__(self, chapter: str):
        from hirl.book import MANIFEST, load_manifest

        self.chapter = chapter
        self.keep = BUILD / "previous" / chapter
        shutil.rmtree(self.keep, ignore_errors=True)
        self.keep.mkdir(parents=True)
        m = load_manifest(RESULTS)
        # Every known result, not only this chapter's: a failing chapter may have
        # overwritten another's file of the same name.
        names = list(m["files"])
        self.saved = []
        for name in names + ["claims.json", MANIFEST, "timings.json"]:
            p = RESULTS / name
            if p.is_file():
                dst = self.keep / name
                dst.parent.mkdir(parents=True, exist_ok=True)
                try:
                    os.link(p, dst)
                except OSError:
                    shutil.copy2(p, dst)
                self.saved.append(name)
        self.previous_run = m["runs"].get(chapter)

    def restore(self, run_id: str) -> str:
        """Put the previous files back; move what the failed run wrote to ``_build/failed``."""
        from hirl.book import load_manifest, save_manifest

        m = load_manifest(RESULTS)
        written = sorted(n for n, e in m["files"].items() if e.get("run_id") == run_id)
        failed = BUILD / "failed" / self.chapter / "results"
        shutil.rmtree(failed, ignore_errors=True)
        for name in written:
            p = RESULTS / name
            if p.is_file():
                (failed / name).parent.mkdir(parents=True, exist_ok=True)
                os.replace(p, failed / name)
        for name in self.saved:
            (RESULTS / name).parent.mkdir(parents=True, exist_ok=True)
            os.replace(self.keep / name, RESULTS / name)
        shutil.rmtree(self.keep, ignore_errors=True)
        # The manifest is the previous one again; the failed run is remembered
        # beside the runs, so that it cannot pass for the chapter's latest.
        failed_run = m["runs"].get(self.chapter)
        m = load_manifest(RESULTS)
        if self.previous_run is None:
            m["runs"].pop(self.chapter, None)
        else:
            m["runs"][self.chapter] = self.previous_run
        m["files"] = {n: e for n, e in m["files"].items() if e.get("run_id") != run_id}
        m["failed_runs"] = (m.get("failed_runs", []) + [failed_run])[-20:]
        save_manifest(m, RESULTS)
        prev = self.previous_run
        was = (f"the results of its previous run {prev['run_id']} ({prev.get('status')})" if prev
               else "no earlier results (there were none)")
        moved = f"; the {len(written)} file(s) it wrote are in {failed.relative_to(REPO)}" if written else ""
        return f"{was} are left in place{moved}"

    def discard(self) -> None:
        shutil.rmtree(self.keep, ignore_errors=True)


def end_run_environment() -> None:
    """The run's kernel is gone: what this process does next is not part of the run."""
    for var in ("HIRL_RUN_ID", "HIRL_CHAPTER"):
        os.environ.pop(var, None)


def retire_stale(chapter: str, run_id: str) -> list[str]:
    """Move aside the chapter's files that its complete run ``run_id`` did not write.

    They are earlier results the chapter no longer produces (other parameters,
    a renamed table); left in place, they would make the summary refuse to mix.
    """
    from hirl.book import load_manifest, save_manifest

    m = load_manifest(RESULTS)
    stale = sorted(n for n, e in m["files"].items() if e["chapter"] == chapter and e["run_id"] != run_id)
    if not stale:
        return []
    dest = BUILD / "stale" / chapter
    for name in stale:
        p = RESULTS / name
        if p.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            os.replace(p, dest / name)
        del m["files"][name]
    save_manifest(m, RESULTS)
    print(f"{chapter}: moved {len(stale)} result file(s) its complete run no longer writes to "
          f"{dest.relative_to(REPO)}: {stale}", flush=True)
    return stale


def execute(entry: str, params: dict) -> float:
    import papermill as pm
    from hirl.book import begin_run, finish_run

    src = source_of(entry)
    out = SRC / (entry + ".ipynb")
    tmp = prepare(entry)
    effective = check_parameters(entry, tmp, params)
    print(f"\n=== executing {src.relative_to(REPO)}"
          + (f" with {params}" if params else "") + " ===", flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    guard = ResultsGuard(entry)
    run = begin_run(entry, params, RESULTS, effective=effective)
    t0 = time.perf_counter()
    try:
        pm.execute_notebook(
            str(tmp), str(tmp), parameters=params, cwd=str(out.parent),
            kernel_name="python3", progress_bar=True, log_output=True,
            request_save_on_cell_execute=False,
        )
    except (Exception, Interrupted) as err:
        end_run_environment()
        finish_run(entry, run["run_id"], ok=False, results=RESULTS)
        kept = guard.restore(run["run_id"])
        failed_nb = BUILD / "failed" / (entry + ".ipynb")
        failed_nb.parent.mkdir(parents=True, exist_ok=True)
        if tmp.exists():
            os.replace(tmp, failed_nb)
        page = ("its previous rendered notebook " + str(out.relative_to(REPO))) if out.exists() \
            else "no rendered notebook (it never completed before)"
        if isinstance(err, pm.PapermillExecutionError):
            why = (f"failed in cell {err.cell_index} (execution count {err.exec_count}): "
                   f"{err.ename}: {err.evalue}")
        elif isinstance(err, Interrupted):
            why = f"was interrupted ({err})"
        else:
            why = f"failed: {type(err).__name__}: {err}"
        print(f"\nChapter {src.relative_to(REPO)} {why}\n"
              f"Run {run['run_id']} is marked failed. {kept[0].upper() + kept[1:]}, and so is {page}. "
              f"The executed notebook with the traceback is {failed_nb.relative_to(REPO)}.",
              file=sys.stderr, flush=True)
        if isinstance(err, Interrupted):
            raise
        raise ChapterFailed(entry) from None
    end_run_environment()
    finish_run(entry, run["run_id"], ok=True, results=RESULTS)
    guard.discard()
    retire_stale(entry, run["run_id"])
    os.replace(tmp, out)
    return time.perf_counter() - t0


def copy_static(entries: list[str]) -> None:
    SRC.mkdir(parents=True, exist_ok=True)
    for name in STATIC:
        shutil.copy2(REPO / name, SRC / name)
    for entry in entries:
        src = source_of(entry)
        if not is_notebook(src):
            dst = SRC / src.relative_to(REPO)
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)


def record_timing(timings: dict) -> None:
    from hirl.book import atomic_write_text, read_json

    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / "timings.json"
    old = read_json(path) if path.exists() else {}
    old.update(timings)
    atomic_write_text(path, json.dumps(old, indent=1, sort_keys=True) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("chapter", nargs="?", help="one chapter (e.g. mdp or book/mdp); default: all")
    ap.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                    metavar=("NAME", "VALUE"), help="override a parameter of the chapter")
    ap.add_argument("--profile", default=None, metavar="NAME",
                    help="run each chapter with the parameters of this profile of tools/profiles.yml (e.g. paper)")
    ap.add_argument("--no-dependents", action="store_true",
                    help="after one chapter, do not rerun the summary and the root page")
    ap.add_argument("--render", action="store_true",
                    help="then build the HTML if every chapter has been executed (else say so, exit 0)")
    ap.add_argument("--root", default=None, help=argparse.SUPPRESS)  # another book (tests)
    args = ap.parse_args(argv)
    if args.root:
        set_root(Path(args.root))
    os.environ["HIRL_RESULTS_DIR"] = str(RESULTS)
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    os.environ.setdefault("MATPLOTLIBRC", str(REPO / "tools" / "matplotlibrc"))  # hirl.figures' style (reader)
    # Parallelism is over processes (joblib); BLAS threads on top of that
    # oversubscribe the cores and made small mixture fits ten times slower here.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    entries = toc_files()
    notebooks = [e for e in entries if is_notebook(source_of(e))]
    root = entries[0]
    combining = [e for e in DEPENDENTS if e in notebooks] + ([root] if root in notebooks else [])
    if args.chapter:
        name = args.chapter.removesuffix(".md").removesuffix(".ipynb")
        matches = [e for e in notebooks if e == name or Path(e).name == Path(name).name]
        if not matches:
            raise SystemExit(f"no chapter {args.chapter!r} in _toc.yml; chapters: "
                             + ", ".join(Path(e).name for e in notebooks))
        order = matches[:1]
        if not args.no_dependents:
            # the pages that combine every chapter's results would show stale numbers
            after = combining[combining.index(order[0]) + 1:] if order[0] in combining else combining
            order += after
    else:
        if args.parameter:
            raise SystemExit("parameters (-p) need a chapter name")
        order = [e for e in notebooks if e not in combining] + combining
    params = parse_params(args.parameter)
    profile = load_profile(args.profile) if args.profile else {}
    per_entry = {e: dict(profile.get(Path(e).name, {})) for e in order}
    per_entry[order[0]].update(params)  # the command line wins over the profile
    for entry, p in per_entry.items():  # fail before anything runs, not after the first chapter
        if p:
            check_parameters(entry, prepare(entry), p)
    copy_static(entries)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _on_signal)
    timings = {}
    t_all = time.perf_counter()
    try:
        for i, entry in enumerate(order):
            timings[entry] = round(execute(entry, per_entry[entry]), 2)
            print(f"--- {entry}: {timings[entry]:.1f} s", flush=True)
    except ChapterFailed:
        record_timing(timings)
        return 1
    except Interrupted as err:
        record_timing(timings)
        return 128 + err.signum
    if not args.chapter:
        timings["__all__"] = round(time.perf_counter() - t_all, 2)
    record_timing(timings)
    missing = [e for e in notebooks if not (SRC / (e + ".ipynb")).exists()]
    if missing:
        print("not yet executed (run `make book` for the whole book): " + ", ".join(missing))
        if args.render:  # make chapter: executing was what was asked; rendering needs them all
            print("Executed into _build/src; run make book once to render the whole book.")
            return 0
        return 2
    if args.render:
        return render()
    return 0


def render() -> int:
    """Jupyter Book over _build/src, as a child process, so that a signal stops it too."""
    import subprocess

    jb = Path(sys.executable).parent / "jupyter-book"
    cmd = [str(jb), "build", str(SRC), "--path-output", ".", "--all", "--warningiserror", "--keep-going"]
    rc = subprocess.call(cmd, cwd=REPO)
    if rc == 0:
        print(f"The book is at file://{BUILD / 'html' / 'index.html'}")
    return rc


if __name__ == "__main__":
    raise SystemExit(main())
