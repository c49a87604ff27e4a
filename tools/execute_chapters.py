"""Execute the book's chapters with papermill into the build tree.

    python tools/execute_chapters.py                 # every chapter in _toc.yml
    python tools/execute_chapters.py mdp -p n_seeds 3  # one chapter, other parameters

Sources are never modified: each MyST notebook ``book/X.md`` is converted to
``_build/src/book/X.ipynb`` (jupytext), executed there in place by papermill
(with the chapter's directory as working directory and ``HIRL_RESULTS_DIR``
pointing at ``_build/results``), and Jupyter Book then renders ``_build/src``
with execution off. The root page summarises the other chapters' results, so
it runs last. A failing chapter stops the build, naming the chapter and the
cell. Each chapter's wall-clock time is recorded in
``_build/results/timings.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
BUILD = REPO / "_build"
SRC = BUILD / "src"
RESULTS = BUILD / "results"
STATIC = ["_config.yml", "_toc.yml", "references.bib"]


def toc_files(toc_path: Path = REPO / "_toc.yml") -> list[str]:
    """Files of the toc (without extension), in reading order, root first."""
    toc = yaml.safe_load(toc_path.read_text())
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


def execute(entry: str, params: dict) -> float:
    import jupytext
    import papermill as pm

    src = source_of(entry)
    out = SRC / (entry + ".ipynb")
    out.parent.mkdir(parents=True, exist_ok=True)
    nb = jupytext.read(src)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    jupytext.write(nb, out, fmt="ipynb")
    print(f"\n=== executing {src.relative_to(REPO)}"
          + (f" with {params}" if params else "") + " ===", flush=True)
    t0 = time.perf_counter()
    try:
        pm.execute_notebook(
            str(out), str(out), parameters=params, cwd=str(out.parent),
            kernel_name="python3", progress_bar=True, log_output=True,
            request_save_on_cell_execute=False,
        )
    except pm.PapermillExecutionError as err:
        print(f"\nChapter {src.relative_to(REPO)} failed in cell {err.cell_index} "
              f"(execution count {err.exec_count}): {err.ename}: {err.evalue}\n"
              f"The executed notebook with the traceback is {out.relative_to(REPO)}.",
              file=sys.stderr, flush=True)
        raise SystemExit(1)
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
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / "timings.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    old.update(timings)
    path.write_text(json.dumps(old, indent=1, sort_keys=True) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("chapter", nargs="?", help="one chapter (e.g. mdp or book/mdp); default: all")
    ap.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                    metavar=("NAME", "VALUE"), help="override a parameter of the chapter")
    args = ap.parse_args(argv)
    os.environ["HIRL_RESULTS_DIR"] = str(RESULTS)
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    os.environ.setdefault("MATPLOTLIBRC", str(REPO / "tools" / "matplotlibrc"))  # hirl.figures' style (reader)
    # Parallelism is over processes (joblib); BLAS threads on top of that
    # oversubscribe the cores and made small mixture fits ten times slower here.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    entries = toc_files()
    notebooks = [e for e in entries if is_notebook(source_of(e))]
    copy_static(entries)
    if args.chapter:
        name = args.chapter.removesuffix(".md").removesuffix(".ipynb")
        matches = [e for e in notebooks if e == name or Path(e).name == Path(name).name]
        if not matches:
            raise SystemExit(f"no chapter {args.chapter!r} in _toc.yml; chapters: "
                             + ", ".join(Path(e).name for e in notebooks))
        order = matches[:1]
    else:
        if args.parameter:
            raise SystemExit("parameters (-p) need a chapter name")
        root = entries[0]
        order = [e for e in notebooks if e != root] + ([root] if root in notebooks else [])
    params = parse_params(args.parameter)
    timings = {}
    t_all = time.perf_counter()
    for entry in order:
        timings[entry] = round(execute(entry, params), 2)
        print(f"--- {entry}: {timings[entry]:.1f} s", flush=True)
    if not args.chapter:
        timings["__all__"] = round(time.perf_counter() - t_all, 2)
    record_timing(timings)
    missing = [e for e in notebooks if not (SRC / (e + ".ipynb")).exists()]
    if missing:
        print("not yet executed (run `make book` for the whole book): " + ", ".join(missing))
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
