"""One way to run a sweep's tasks: on the local cores, or on a dask cluster.

A sweep is a list of independent tasks, one per (condition, seed): each draws its own
demonstrations, segments, fits and learns from its arguments alone, so its result
depends on nothing but them. :func:`map_tasks` runs such a list

- locally, in ``n_jobs`` processes through joblib (the default), or
- on a ``dask.distributed`` cluster, when given the address of its scheduler
  (``scheduler="tcp://host:8786"``) or when the environment variable
  ``HIRL_DASK_SCHEDULER`` holds one, so a user with more machines runs the same chapter
  unchanged: ``HIRL_DASK_SCHEDULER=tcp://head:8786 make book``;

and returns the results in the order of the tasks either way. Every task runs with one
BLAS thread wherever it runs, so a result does not depend on the machine's thread
settings, and a cluster whose workers carry other versions of the numerical packages
than the client is refused before any task starts: under those two conditions the
results are bit-identical on joblib and on a cluster (tests/test_runner.py). One
caveat the check cannot see: numpy chooses its SIMD kernels by the CPU's features, and
some (exp, log) can differ in the last bit between them, so workers on another CPU family
than the client's may differ there.
"""

from __future__ import annotations

import os
import platform
import re
from collections.abc import Callable, Iterable, Mapping

__all__ = ["map_tasks", "scheduler_address", "SCHEDULER_ENV", "PINNED_PACKAGES"]

#: The environment variable that names a dask scheduler to run the sweeps on.
SCHEDULER_ENV = "HIRL_DASK_SCHEDULER"

#: Packages whose versions decide the numbers: a worker must carry the client's.
PINNED_PACKAGES = ("numpy", "scipy", "numba", "scikit-learn", "gymnasium", "pymunk", "hirl")

# dask's protocols; "host:port" alone means tcp.
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ucx|ws|wss|inproc)://\S+|[A-Za-z0-9_.\-\[\]:]+:\d{1,5})$")


def scheduler_address(scheduler=None):
    """The scheduler to use: ``scheduler`` if given, else ``$HIRL_DASK_SCHEDULER``, else None (local).

    ``scheduler`` is an address string (``"tcp://10.0.0.5:8786"``, ``"tls://..."``,
    ``"host:8786"``), a ``distributed.Client`` (returned as it is), or None. An empty
    environment variable means local. Anything else raises before any work starts.
    """
    where = "the scheduler argument"
    if scheduler is None:
        scheduler = os.environ.get(SCHEDULER_ENV, "").strip() or None
        where = f"${SCHEDULER_ENV}"
        if scheduler is None:
            return None
    if isinstance(scheduler, str):
        if not _ADDRESS.match(scheduler.strip()):
            raise ValueError(f"{where} must be a dask scheduler address such as 'tcp://host:8786' or "
                             f"'host:8786', got {scheduler!r}")
        return scheduler.strip()
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - distributed is pinned in requirements.txt
        Client = ()
    if Client and isinstance(scheduler, Client):
        return scheduler
    raise TypeError(f"scheduler must be an address string, a distributed.Client or None, "
                    f"got {type(scheduler).__name__}")


def _check_tasks(tasks) -> list:
    tasks = list(tasks)
    for i, t in enumerate(tasks):
        if not isinstance(t, (tuple, Mapping)):
            raise TypeError(f"task {i} must be a tuple of positional arguments or a dict of keyword "
                            f"arguments, got {type(t).__name__}")
        if isinstance(t, Mapping) and not all(isinstance(k, str) for k in t):
            raise TypeError(f"task {i}: keyword arguments need string keys")
    return tasks


def _call(fn, task, common):
    """One task, with one BLAS thread wherever it runs (see the module docstring)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        if isinstance(task, tuple):
            return fn(*task, **common)
        return fn(**{**common, **task})


def _versions() -> dict:
    """The versions of :data:`PINNED_PACKAGES` here, and a digest of this package's source
    (its version number does not change with every commit; its code does)."""
    import hashlib
    from importlib.metadata import PackageNotFoundError, version
    from pathlib import Path

    out = {}
    for name in PINNED_PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    digest = hashlib.sha256()
    root = Path(__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
    out["hirl source"] = digest.hexdigest()[:16]
    out["python"] = platform.python_version()
    out["machine"] = platform.machine()
    return out


def _check_workers(client) -> None:
    """Refuse a cluster whose workers would compute with other package versions."""
    mine = _versions()
    theirs = client.run(_versions)
    if not theirs:
        raise RuntimeError(f"the dask cluster at {client.scheduler.address} has no workers")
    bad = [f"{w}: {p} {v.get(p)} (here {mine[p]})" for w, v in sorted(theirs.items()) for p in mine
           if v.get(p) != mine[p]]
    if bad:
        raise RuntimeError("dask workers carry other package versions than this process, so their results "
                           "would not be bit-identical: " + "; ".join(bad)
                           + " (install requirements.txt and this package on every worker)")


def _bar(progress, total):
    if not progress:
        return None
    from tqdm import tqdm  # text bars: readable in papermill's log and in a terminal

    return tqdm(total=total, desc=progress if isinstance(progress, str) else "tasks", leave=False)


def _local(fn, tasks, common, n_jobs, bar):
    from joblib import Parallel, delayed

    out = Parallel(n_jobs=n_jobs, return_as="generator")(delayed(_call)(fn, t, common) for t in tasks)
    results = []
    for r in out:
        results.append(r)
        if bar is not None:
            bar.update(1)
    return results


def _dask(fn, tasks, common, client, bar):
    from distributed import as_completed

    _check_workers(client)
    name = getattr(fn, "__name__", "task")
    # pure=False: two equal tasks are still two tasks (and their arguments are not hashed)
    futures = [client.submit(_call, fn, t, common, pure=False, key=f"{name}-{i}") for i, t in enumerate(tasks)]
    try:
        for _ in as_completed(futures, loop=client.loop):
            if bar is not None:
                bar.update(1)
        return client.gather(futures)  # in the order of the tasks; re-raises a task's error
    finally:
        client.cancel(futures)


def map_tasks(fn: Callable, tasks: Iterable, *, common: Mapping | None = None, n_jobs: int | None = None,
              scheduler=None, progress=None) -> list:
    """``[fn(*task, **common) or fn(**common, **task) for task in tasks]``, in parallel.

    ``tasks``: tuples of positional arguments or dicts of keyword arguments (a dict's
    entries override ``common``'s). ``fn``, the tasks and their results must pickle
    (``fn`` a module-level function of an installed package, so that a worker on
    another machine can import it). ``n_jobs``: local processes (None: every core);
    ignored on a cluster, whose workers decide. ``scheduler``: see
    :func:`scheduler_address`; None reads ``$HIRL_DASK_SCHEDULER``. ``progress``:
    None/False for no bar, True or a description for a text bar. Returns the results
    in the order of ``tasks``; a task's exception propagates.
    """
    if not callable(fn):
        raise TypeError(f"fn must be callable, got {type(fn).__name__}")
    tasks = _check_tasks(tasks)
    if common is None:
        common = {}
    elif not isinstance(common, Mapping) or not all(isinstance(k, str) for k in common):
        raise TypeError("common must be a dict of keyword arguments (string keys)")
    common = dict(common)
    if n_jobs is not None and (isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs < 1):
        raise ValueError(f"n_jobs must be a positive number of processes (or None for every core), got {n_jobs!r}")
    if progress is not None and not isinstance(progress, (bool, str)):
        raise TypeError(f"progress must be None, a bool or a description, got {type(progress).__name__}")
    where = scheduler_address(scheduler)
    if not tasks:
        return []
    bar = _bar(progress, len(tasks))
    try:
        if where is None:
            from joblib import cpu_count

            return _local(fn, tasks, common, cpu_count() if n_jobs is None else n_jobs, bar)
        if isinstance(where, str):
            from distributed import Client

            with Client(where, set_as_default=False) as client:
                return _dask(fn, tasks, common, client, bar)
        return _dask(fn, tasks, common, where, bar)
    finally:
        if bar is not None:
            bar.close()
