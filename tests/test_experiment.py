"""hirl.experiment.run_experiment: one runner for every experiment. A pooled result is its
replications computed alone, in the seeds' order, wherever the jobs ran; the tasks hand
each job exactly the settings given; bad input fails before any job starts."""

import numpy as np
import pytest

from hirl import continuous as HC
from hirl import parking as PK
from hirl.experiment import (ExperimentSettings, GridTask, ModelTask, ParkingConditions, ParkingTask, SimulatorTask,
                             grid_replication, run_experiment)
from hirl.experiments import QLearningSettings
from hirl.runner import SCHEDULER_ENV

LEARNER = QLearningSettings(episodes=40, eval_every=10)
METHODS = ["RL", "HIRL", "TSC+Endpoints"]


def _local(n_jobs=1, **kw):
    return ExperimentSettings(n_demos=3, learner=LEARNER, n_jobs=n_jobs, progress=False, **kw)


def _files(result, tmp_path, name, monkeypatch):
    monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path / name))
    result.write("x")
    return {f: (tmp_path / name / f).read_bytes() for f in ("x_curves.csv", "x_metrics.csv", "x_seeds.json")}


def test_a_grid_experiment_is_its_replications_alone_in_the_seeds_order(monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    res = run_experiment(GridTask("Two-Rooms"), METHODS, [4, 1], _local(n_jobs=2, planned=True))
    assert res.seeds.tolist() == [4, 1]
    for i, s in enumerate((4, 1)):
        curves, checks, info, demo = grid_replication("Two-Rooms", METHODS, s, 3, LEARNER, 2, 0.3, {},
                                                         "regions", True)
        np.testing.assert_array_equal(checks, res.eval_episodes)
        assert res.demos_info[i] == demo
        for m in METHODS:
            assert res.curves[m][i].tobytes() == curves[m].tobytes(), (s, m)
            assert res.info[m][i]["planned_success"] == info[m]["planned_success"]
    # the two seeds are different replications
    assert res.demos_info[0]["paths"] != res.demos_info[1]["paths"]


def test_the_task_options_reach_the_replications():
    # the snapped ablation hands HIRL one cell per sub-goal; the regions are larger
    kw = dict(methods=["HIRL"], seeds=[0], settings=ExperimentSettings(n_demos=5, learner=LEARNER, n_jobs=1,
                                                                       progress=False))
    regions = run_experiment(GridTask("Two-Rooms"), **kw)
    snapped = run_experiment(GridTask("Two-Rooms", subgoals="snapped"), **kw)
    assert all(size == 1 for size in snapped.demos_info[0]["region_sizes"])
    assert max(regions.demos_info[0]["region_sizes"]) > 1
    # the demonstrator's noise: without it (epsilon 0) the same seed's demonstrations are shorter
    clean = run_experiment(GridTask("Two-Rooms", demo_epsilon=0.0), ["RL"], [0], _local())
    noisy = run_experiment(GridTask("Two-Rooms"), ["RL"], [0], _local())
    assert sum(clean.demos_info[0]["lengths"]) < sum(noisy.demos_info[0]["lengths"])


def test_a_grid_experiment_on_a_loopback_dask_cluster_writes_the_same_bytes(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    task = GridTask("Two-Rooms")
    local = run_experiment(task, METHODS, range(3), _local(n_jobs=2))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        remote = run_experiment(task, METHODS, range(3), _local(scheduler=cluster.scheduler_address))
    assert _files(local, tmp_path, "local", monkeypatch) == _files(remote, tmp_path, "dask", monkeypatch)


def test_model_and_simulator_results_pool_rows_in_order():
    def rep(v):  # what model_replication returns: curves, checks, info, demonstration info
        return {"RL": np.array([v, v + 1.0])}, np.array([10, 20]), {"RL": {"v": v}}, {"n": v}

    res = HC.pool_model_replications("toy", [rep(0.0), rep(5.0)], ["RL"], [7, 3])
    assert res.curves["RL"].tolist() == [[0.0, 1.0], [5.0, 6.0]]
    assert res.seeds.tolist() == [7, 3] and res.optimum == 1.0
    assert res.info["RL"] == [{"v": 0.0}, {"v": 5.0}] and res.demos_info == [{"n": 0.0}, {"n": 5.0}]

    learner = HC.SimulatedLearner(None, episodes=20, eval_every=10, eval_episodes=1)

    def sim(v):  # what simulator_replication returns: per method, then demonstration info
        return ({"IRL": {"curve": np.array([v, 2 * v]), "steps": np.array([3, 9]), "final": 2 * v,
                         "info": {"planned": v / 10}},
                 "SVM (RBF)": {"curve": None, "steps": None, "final": v, "info": {}}}, {"n": v})

    out = HC.pool_simulator_replications("toy", learner, [sim(1.0), sim(3.0)], ["IRL", "SVM (RBF)"], [2, 5])
    assert out.curves["IRL"].tolist() == [[1.0, 2.0], [3.0, 6.0]] and out.curves["SVM (RBF)"] is None
    assert out.final["SVM (RBF)"].tolist() == [1.0, 3.0] and out.planned["IRL"].tolist() == [0.1, 0.3]
    assert out.checks.tolist() == [10, 20] and "SVM (RBF)" not in out.planned


def test_parking_conditions_hand_each_condition_the_seeds_methods_and_its_own_overrides():
    task = ParkingConditions([{}, {"n_demos": 9, "noise": 0.2, "methods": ("HIRL",)}],
                             common={"episodes": 30, "noise": 0.1})
    jobs = task.jobs(["RL", "HIRL"], np.array([3, 4]), ExperimentSettings(n_demos=2))
    assert jobs.fn is PK.run_parking_condition and jobs.common == {}
    assert jobs.args == [
        {"n_demos": 2, "episodes": 30, "noise": 0.1, "seeds": [3, 4], "methods": ("RL", "HIRL"), "keep_q": False},
        {"n_demos": 9, "episodes": 30, "noise": 0.2, "seeds": [3, 4], "methods": ("HIRL",), "keep_q": False}]
    reps = ParkingTask({"episodes": 30}, sigmas=[0.0, 0.1]).jobs(["RL", "HIRL"], np.array([5, 6]),
                                                                  ExperimentSettings(n_demos=4))
    assert reps.fn is PK.replicate_parking and reps.args == [(5,), (6,)]
    assert reps.common == {"episodes": 30, "n_demos": 4, "methods": ("RL", "HIRL"), "sigmas": (0.0, 0.1)}


def test_one_parking_condition_is_the_direct_call(monkeypatch):
    monkeypatch.delenv(SCHEDULER_ENV, raising=False)
    kw = dict(observations=("FO",), svm_kernels=(), learner="tiles", episodes=20, eval_every=10,
              eval_episodes=3)
    (cond,) = run_experiment(ParkingConditions([kw]), ["Success"], [1, 2], ExperimentSettings(n_jobs=1,
                                                                                              progress=False))
    direct = PK.run_parking_condition(methods=("Success",), seeds=[1, 2], keep_q=False, **kw)
    assert cond.runs["FO", "Success"].curve.tobytes() == direct.runs["FO", "Success"].curve.tobytes()


@pytest.mark.parametrize("call, err, match", [
    (lambda: run_experiment("Maze"), TypeError, "task must be one of"),
    (lambda: run_experiment(GridTask("Maze"), settings={"n_demos": 3}), TypeError, "ExperimentSettings"),
    (lambda: run_experiment(GridTask("Maze"), []), ValueError, "at least one method"),
    (lambda: run_experiment(GridTask("Maze"), ["HIRL", "HIRL"]), ValueError, "distinct"),
    (lambda: run_experiment(GridTask("Maze"), ["HIRL", "PPO"]), ValueError, "unknown methods"),
    (lambda: run_experiment(GridTask("Maze"), seeds=[1, -2]), ValueError, "non-negative"),
    (lambda: run_experiment(GridTask("Maze"), settings=ExperimentSettings(learner=object())), TypeError,
     "QLearningSettings"),
    (lambda: run_experiment(ParkingTask(), seeds=[3, 3]), ValueError, "seeds must be distinct"),
    (lambda: run_experiment(GridTask("Maze"), seeds=[0, 1, 0]), ValueError, "seeds must be distinct"),
    (lambda: run_experiment(ParkingTask(), settings=ExperimentSettings(learner=LEARNER)), ValueError,
     "learner's options in the condition"),
    (lambda: run_experiment(ParkingConditions([{}]), settings=ExperimentSettings(learner=LEARNER)), ValueError,
     "leave settings.learner None"),
    (lambda: ParkingTask({"seeds": [1]}), TypeError, "given by run_experiment"),
    (lambda: ParkingConditions([{}, {"seeds": [1]}]), TypeError, r"conditions\[1\]"),
    (lambda: ParkingConditions([{}], common={"methods": ("RL",)}), TypeError, "common"),
    (lambda: run_experiment(ParkingConditions([{"methods": ("RL", "IRL")}]), ["RL"]), ValueError,
     r"conditions\[0\] runs \['IRL'\]"),
    (lambda: ParkingConditions([]), ValueError, "non-empty list of dicts"),
    (lambda: ModelTask("acrobot"), TypeError, "ContinuousSetup"),
    (lambda: SimulatorTask(None), TypeError, "ContinuousSetup"),
    (lambda: GridTask("Maze", demo_epsilon=1.5), ValueError, "demo_epsilon"),
    (lambda: GridTask("Maze", window=0), ValueError, "window"),
    (lambda: ExperimentSettings(n_jobs=0), ValueError, "n_jobs"),
    (lambda: ExperimentSettings(planned=1), TypeError, "planned must be True or False"),
    (lambda: ExperimentSettings(scheduler=8786), TypeError, "scheduler must be an address"),
])
def test_bad_input_is_named_before_any_job(call, err, match):
    with pytest.raises(err, match=match):
        call()
