"""hirl.runner: a small sweep gives the same bytes serially, on joblib and on a dask cluster."""

import numpy as np
import pytest

from hirl import runner
from hirl.book import json_text
from hirl.irl import MaxEntIRL
from hirl.maxent_checks import random_mdp
from hirl.mdp import sample_trajectories
from hirl.runner import SCHEDULER_ENV, map_tasks, scheduler_address


def fit_task(variant, seed, *, n_demos=6, l2=0.1):
    """One (condition, seed) task: demonstrations of a random MDP's soft policy, a MaxEnt fit."""
    from hirl.irl import soft_policy

    mdp, rng = random_mdp(S=5, A=3, horizon=6, terminal=(4,), seed=seed)
    true_r = rng.normal(size=(5, 3))
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, true_r), n_demos, rng=seed + 100)
    est = MaxEntIRL(variant=variant, l2=l2).fit(mdp, np.eye(5), st, ac)
    return {"variant": variant, "seed": seed, "theta": est.theta_, "log_likelihood": est.log_likelihood_,
            "n_iter": est.n_iter_}


# conditions x seeds, the seeds out of order so that a runner returning results in the
# order they complete, or sorted by seed, would be caught
TASKS = [(v, s) for s in (3, 0, 2, 1) for v in ("causal", "trajectory")]


@pytest.fixture(scope="module")
def serial():
    return [fit_task(*t, n_demos=6) for t in TASKS]


def _same_bytes(a, b, tmp_path, name):
    pa, pb = tmp_path / f"{name}_a.json", tmp_path / f"{name}_b.json"
    pa.write_text(json_text(a))
    pb.write_text(json_text(b))
    assert pa.read_bytes() == pb.read_bytes()
    for x, y in zip(a, b):  # and the arrays themselves, bit for bit
        assert (x["theta"].dtype, x["theta"].shape) == (y["theta"].dtype, y["theta"].shape)
        assert x["theta"].tobytes() == y["theta"].tobytes()
        assert x["log_likelihood"] == y["log_likelihood"]


@pytest.mark.parametrize("n_jobs", [1, 2])
def test_joblib_gives_the_serial_results_in_task_order(serial, n_jobs, tmp_path, monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    out = map_tasks(fit_task, TASKS, common={"n_demos": 6}, n_jobs=n_jobs)
    assert [(r["variant"], r["seed"]) for r in out] == TASKS
    _same_bytes(serial, out, tmp_path, f"joblib{n_jobs}")


def test_dask_cluster_on_the_loopback_gives_the_same_bytes_as_joblib(serial, tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    local = map_tasks(fit_task, TASKS, common={"n_demos": 6}, n_jobs=2)
    # tcp on 127.0.0.1: tasks and results go through dask's serialization, as on a real cluster
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        by_argument = map_tasks(fit_task, TASKS, common={"n_demos": 6}, scheduler=address)
        monkeypatch.setenv(SCHEDULER_ENV, address)  # the route a chapter takes: make book under the variable
        by_environment = map_tasks(fit_task, [dict(variant=v, seed=s) for v, s in TASKS],
                                   common={"n_demos": 6}, n_jobs=1)
    assert [(r["variant"], r["seed"]) for r in by_argument] == TASKS
    _same_bytes(local, by_argument, tmp_path, "dask_arg")
    _same_bytes(local, by_environment, tmp_path, "dask_env")
    _same_bytes(serial, local, tmp_path, "serial")


def test_a_task_error_propagates(monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    with pytest.raises(ValueError, match="variant must be one of"):
        map_tasks(fit_task, [("causal", 0), ("nonsense", 1)], n_jobs=1)


def test_workers_with_other_versions_are_refused():
    class FakeClient:
        class scheduler:
            address = "tcp://127.0.0.1:1"

        def __init__(self, versions):
            self.versions = versions

        def run(self, fn):
            return self.versions

    mine = runner._versions()
    runner._check_workers(FakeClient({"w1": dict(mine), "w2": dict(mine)}))  # same: accepted
    other = {**mine, "numpy": "1.0.0"}
    with pytest.raises(RuntimeError, match=r"w2: numpy 1\.0\.0 \(here "):
        runner._check_workers(FakeClient({"w1": dict(mine), "w2": other}))
    with pytest.raises(RuntimeError, match="has no workers"):
        runner._check_workers(FakeClient({}))


# --- bad input, before any work -------------------------------------------------------


@pytest.mark.parametrize("address", ["http://head:8786", "head", "tcp:/head:8786", "tcp://", "head:port",
                                     "a b:8786"])
def test_unknown_address_formats_raise(address, monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    with pytest.raises(ValueError, match="scheduler address such as 'tcp://host:8786'"):
        map_tasks(fit_task, TASKS, scheduler=address)
    monkeypatch.setenv(SCHEDULER_ENV, address)
    with pytest.raises(ValueError, match=rf"\${SCHEDULER_ENV} must be a dask scheduler address"):
        map_tasks(fit_task, TASKS)


def test_addresses_that_dask_accepts_pass(monkeypatch):
    for a in ("tcp://10.0.0.5:8786", "tls://head.example:8786", "head:8786", "127.0.0.1:8786",
              "inproc://10.0.0.5/123/1", "  tcp://h:1  "):
        assert scheduler_address(a) == a.strip()
    monkeypatch.setenv(SCHEDULER_ENV, "")
    assert scheduler_address(None) is None  # empty means local
    monkeypatch.setenv(SCHEDULER_ENV, "tcp://h:8786")
    assert scheduler_address(None) == "tcp://h:8786"


@pytest.mark.parametrize("kwargs, err, match", [
    ({"n_jobs": 0}, ValueError, "n_jobs must be a positive number"),
    ({"n_jobs": -1}, ValueError, "n_jobs must be a positive number"),
    ({"n_jobs": 1.5}, ValueError, "n_jobs must be a positive number"),
    ({"n_jobs": True}, ValueError, "n_jobs must be a positive number"),
    ({"scheduler": 8786}, TypeError, "scheduler must be an address string"),
    ({"progress": 3}, TypeError, "progress must be None, a bool or a description"),
    ({"common": [("n_demos", 3)]}, TypeError, "common must be a dict"),
])
def test_bad_arguments_raise(kwargs, err, match, monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    with pytest.raises(err, match=match):
        map_tasks(fit_task, TASKS, **kwargs)


def test_bad_tasks_raise(monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    with pytest.raises(TypeError, match="task 1 must be a tuple of positional arguments or a dict"):
        map_tasks(fit_task, [("causal", 0), ["causal", 1]])
    with pytest.raises(TypeError, match="task 0: keyword arguments need string keys"):
        map_tasks(fit_task, [{1: "causal"}])
    with pytest.raises(TypeError, match="fn must be callable"):
        map_tasks("fit_task", TASKS)
    assert map_tasks(fit_task, []) == []


def test_a_progress_bar_names_the_sweep_and_changes_nothing(serial, capsys, monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    out = map_tasks(fit_task, TASKS[:2], common={"n_demos": 6}, n_jobs=1, progress="grid: seeds")
    assert "grid: seeds" in capsys.readouterr().err
    assert [r["theta"].tobytes() for r in out] == [r["theta"].tobytes() for r in serial[:2]]
