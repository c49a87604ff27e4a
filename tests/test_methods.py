"""hirl.methods and hirl.experiments: each baseline behaves as its definition says."""

import numpy as np
import pytest

from hirl import methods as M
from hirl.domains.gridworld.expert import grid_demonstrations
from hirl.domains.gridworld.env import GridWorldEnv
from hirl.domains.gridworld.worlds import make_domain
from hirl import registry
from hirl.experiment import ExperimentSettings, GridTask, run_experiment
from hirl.experiments import QLearningSettings, run_method
from hirl.mdp import value_iteration

# A corridor: S . 0 . 1 -- both goals on the way, no noise: every step is known.
CORRIDOR = """
#######
#S.0.1#
#######
"""

# Goal 0 at the right end, goal 1 back at the left: the way back needs memory.
TWO_GOALS_BACK = """
#######
#1S..0#
#######
"""


@pytest.fixture(scope="module")
def corridor():
    env = GridWorldEnv(CORRIDOR, noise=0.0, step_reward=-0.001)
    model = env.tabular_model()
    demos = grid_demonstrations(env, 3, epsilon=0.0, rng=0, model=model)
    return env, model, demos


def test_expert_demonstrations_solve_the_task(corridor):
    env, model, demos = corridor
    # Without noise the expert walks straight right: 4 steps to goal 1.
    assert np.all(demos.lengths == 4)
    np.testing.assert_array_equal(demos.features[0][:, 1], [1, 2, 3, 4, 5])
    assert all(model.mdp.terminal[s[L]] for s, L in zip(demos.states, demos.lengths))


def test_sliding_window_state_is_current_and_previous_cell(corridor):
    env, model, _ = corridor
    prob = M.sliding_window_problem(model, window=2)
    # Reachable (world state, previous cell) pairs: start with "none", then
    # each cell with the cell it came from.
    n_obs = prob.observation.max() + 1
    assert prob.mdp.n_states >= n_obs
    # From the start, moving right twice: the observation after two steps is
    # (cell 2, previous cell 1), distinct from arriving at cell 2 from cell 3.
    P = prob.mdp.dense()
    s0 = int(np.argmax(prob.mdp.initial))
    s1 = int(np.argmax(P[s0, 3]))
    s2 = int(np.argmax(P[s1, 3]))
    s3 = int(np.argmax(P[s2, 3]))
    back = int(np.argmax(P[s3, 2]))           # step left again onto cell 2
    assert prob.observation[s2] != prob.observation[back]
    # window 1 is plain RL on the cell
    assert np.array_equal(M.sliding_window_problem(model, 1).observation, model.cell)
    with pytest.raises(ValueError, match="window must be a positive integer"):
        M.sliding_window_problem(model, 0)


def test_k_rl_pays_one_per_segment_and_cuts_bootstrapping(corridor):
    env, model, demos = corridor
    cells = [model.cell_index((1, 3)), model.cell_index((1, 5))]
    prob = M.k_rl_problem(model, cells)
    # Reward 1 exactly for the steps that enter the next sub-goal.
    P = prob.mdp.dense()
    W, A = prob.reward.shape
    entering = np.einsum("wav,v->wa", P, prob.segment.astype(float)) > prob.segment[:, None]
    np.testing.assert_allclose(prob.reward, entering.astype(float))
    assert set(np.unique(prob.segment)) <= {0, 1, 2}


def test_oracle_subgoals_are_the_true_goals(corridor):
    env, model, demos = corridor
    prob = M.oracle_problem(model, demos, env.goals)
    assert [[tuple(model.cells[c]) for c in r] for r in prob.info["subgoal_regions"]] == [[g] for g in env.goals]
    # IRL from perfect demonstrations: its reward, planned on the model, solves the task.
    V, Q, pi = value_iteration(prob.mdp.with_horizon(None, 0.9), prob.reward)
    from hirl.mdp import expected_return
    best = value_iteration(model.mdp, model.reward)[0][0] @ model.mdp.initial
    assert expected_return(prob.mdp, pi, prob.true_reward) == pytest.approx(best, abs=1e-6)


def test_tsc_endpoints_reward_is_minus_squared_distance(corridor):
    env, model, _ = corridor
    cells = [model.cell_index((1, 3)), model.cell_index((1, 5))]
    prob = M.tsc_endpoints_problem(model, cells)
    w = int(np.argmax(prob.mdp.initial))       # the start, progress 0: target (1, 3)
    assert prob.reward[w, 0] == pytest.approx(-(3 - 1) ** 2)


def test_grid_subgoals_end_with_the_demonstrations_end(corridor):
    env, model, demos = corridor
    cells = M.grid_subgoal_cells(model, demos, [np.array([1.2, 2.9]), np.array([1.0, 5.0])])
    assert [tuple(model.cells[c]) for c in cells] == [(1, 3), (1, 5)]


def test_svm_policy_copies_a_deterministic_expert(corridor):
    env, model, demos = corridor
    prob = M.svm_policy(model, demos, "linear")
    curve, _ = run_method(prob, 0, QLearningSettings(episodes=10, eval_every=5))
    best = value_iteration(model.mdp, model.reward)[0][0] @ model.mdp.initial
    np.testing.assert_allclose(curve, best)


def test_runs_are_deterministic_and_write_identical_files(tmp_path, monkeypatch):
    settings = ExperimentSettings(learner=QLearningSettings(episodes=40, eval_every=10), n_jobs=1, progress=False)
    a = run_experiment(GridTask("Two-Rooms"), ["RL", "HIRL", "K-RL"], range(2), settings)
    b = run_experiment(GridTask("Two-Rooms"), ["RL", "HIRL", "K-RL"], range(2), settings)
    for m in a.methods:
        np.testing.assert_array_equal(a.curves[m], b.curves[m])
    for d, r in (("a", a), ("b", b)):
        monkeypatch.setenv("HIRL_RESULTS_DIR", str(tmp_path / d))
        r.write("x")
    for name in ("x_curves.csv", "x_metrics.csv", "x_seeds.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


@pytest.mark.parametrize("kwargs, match", [
    ({"seeds": []}, "seeds must contain at least one seed"),
    ({"settings": "n_demos=0"}, "n_demos must be a positive integer"),
    ({"methods": ["HIRL", "magic"]}, "unknown methods"),
])
def test_bad_experiment_parameters_raise(kwargs, match):
    if kwargs.get("settings") == "n_demos=0":
        with pytest.raises(ValueError, match=match):
            ExperimentSettings(n_demos=0)
        return
    with pytest.raises(ValueError, match=match):
        run_experiment(GridTask("Maze"), **{"settings": ExperimentSettings(progress=False), **kwargs})


def test_bad_settings_raise():
    with pytest.raises(ValueError, match="episodes must be a positive integer"):
        QLearningSettings(episodes=-5)
    with pytest.raises(ValueError, match="unknown domain"):
        GridTask("Moon")


def test_more_subgoals_than_states_raise(corridor):
    env, model, demos = corridor
    with pytest.raises(ValueError, match="more sub-goals"):
        M.k_rl_problem(model, list(range(model.n_cells + 1)))


def test_regions_not_passed_in_order_by_most_demos_are_dropped(corridor):
    env, model, demos = corridor
    c = {col: model.cell_index((1, col)) for col in range(1, 6)}
    R = np.zeros((4, model.n_cells), dtype=bool)
    # The demos walk straight from (1, 1) to (1, 5).
    R[0, c[4]] = True          # passed by every demo
    R[1, c[2]] = True          # lies behind region 0: never passed after it, dropped
    R[2, c[4]] = True          # region 0 again: would need a second visit, dropped
    R[3, c[5]] = True          # the end: passed
    kept, idx = M.regions_in_demo_order(model, demos, R)
    assert idx == [0, 3]
    np.testing.assert_array_equal(kept, R[[0, 3]])
    assert M.goals_in_order(model, kept, [(1, 4), (1, 5)])
    assert not M.goals_in_order(model, kept, [(1, 5), (1, 4)])
    assert not M.goals_in_order(model, kept, [(1, 3)])


def test_a_region_containing_the_start_cannot_complete_at_t0():
    # Two-Rooms ends where it starts: a learned sequence [start region] must be neither
    # complete at t = 0 nor completed by moving inside the region; stepping into it
    # from outside completes it.
    from hirl.domains.gridworld.worlds import make_domain
    env = make_domain("Two-Rooms")
    model = env.tabular_model()
    start = model.cell_index(env.goals[-1])
    R = np.zeros((1, model.n_cells), dtype=bool)
    R[0, [start, model.cell_index((3, 4))]] = True
    prob = M.tsc_endpoints_problem(model, R)
    n = model.n_cells
    w0 = np.flatnonzero(prob.mdp.initial > 0)
    assert w0.size and np.all(prob.observation[w0] < n)          # progress 0 at the start
    P = prob.mdp.P
    succ = np.unique(P[np.ravel([w * 4 + np.arange(4) for w in w0])].nonzero()[1])
    assert np.all(prob.observation[succ] < n)                      # moving inside: still 0
    # from (2, 5), outside, the step down into the start enters the region: progress 1
    w = int(np.flatnonzero((prob.observation == model.cell_index((2, 5))))[0])
    nxt = P[[w * 4 + 1]].nonzero()[1]                              # action 1 is down
    assert any(prob.observation[v] == n + start for v in nxt)


def test_grid_stage1_marks_the_dead_end_goal_on_held_out_seeds():
    # 2D-MP-1's goal 0 is a dead end: the demonstrations arrive and turn back on the
    # same axis. With the direction of travel in stage 1 (GRID_TSC) at least 4 of 5
    # held-out seeds have 3 or more of their 5 demonstrations with a transition
    # within one cell of goal 0 (on main with windows of states: 3 of 10 dev seeds).
    from hirl.domains.gridworld.worlds import make_domain
    env = make_domain("2D-MP-1")
    model = env.tabular_model()
    goal = np.array(env.goals[0])
    good = 0
    for seed in range(1000, 1005):
        demos = grid_demonstrations(env, 5, epsilon=0.3, rng=np.random.SeedSequence([seed, 1]), model=model)
        tsc, _ = M.learned_subgoals(demos, random_state=seed)
        near = {i for i, t in tsc.transitions_ if np.abs(demos.features[i][t] - goal).max() <= 1}
        good += len(near) >= 3
    assert good >= 4, good


def test_planned_success_of_the_true_reward_on_the_world_state_is_the_optimum(corridor):
    # Known answer: planning the true reward on the world's own state (cell, progress)
    # gives the optimal policy, whose true return is the optimum of the task; planning
    # it on the cells alone in a task that needs memory cannot do better.
    from hirl.experiments import planned_success
    env, model, demos = corridor
    W = model.mdp.n_states
    full = M.LearningProblem("x", model.mdp, model.reward, model.reward, np.arange(W))
    best = value_iteration(model.mdp, model.reward)[0][0] @ model.mdp.initial
    assert planned_success(full) == pytest.approx(best, abs=1e-9)
    two = GridWorldEnv(TWO_GOALS_BACK, noise=0.0, step_reward=-0.001)
    m2 = two.tabular_model()
    best2 = value_iteration(m2.mdp, m2.reward)[0][0] @ m2.mdp.initial
    cells_only = planned_success(M.rl_problem(m2))
    assert cells_only < best2 - 0.5      # the return trip needs to remember goal 0


def test_subgoal_mode_is_validated():
    with pytest.raises(ValueError, match="subgoals must be one of"):
        GridTask("Maze", subgoals="cells")


def test_turning_points_move_a_transition_to_the_cell_where_the_path_turned():
    # Known answers on written-out paths: right to (1, 4), then back. Stage 1 marks the
    # change one or two steps late (t = 4 or 5); the turning point is step 3, (1, 4).
    from types import SimpleNamespace
    back = np.array([[1, 1], [1, 2], [1, 3], [1, 4], [1, 3], [1, 2], [1, 1]], dtype=float)
    # a right-angle turn at step 2, (1, 3): the dot product 0 is the smallest in reach
    corner = np.array([[1, 1], [1, 2], [1, 3], [2, 3], [3, 3], [4, 3]], dtype=float)
    # standing still: no step in reach has two moves, the marked step is kept
    still = np.array([[1, 1], [1, 2], [1, 2], [1, 2], [1, 2]], dtype=float)
    demos = SimpleNamespace(features=[back, corner, still])
    tsc = SimpleNamespace(window=2, transitions_=[(0, 4), (0, 5), (1, 4), (2, 3)])
    assert M.turning_points(tsc, demos) == [(0, 3), (0, 3), (1, 2), (2, 3)]


def test_region_rules_on_a_dead_end_corridor_and_their_validation():
    # One sub-goal whose transitions stage 1 marked one step after the dead end (5):
    # with "transitions" the region is the cell before it, with "turns" the dead end.
    from types import SimpleNamespace
    from hirl.segmentation import SubGoal
    env = GridWorldEnv("#######\n#S...0#\n#######", noise=0.0, step_reward=-0.001)
    model = env.tabular_model()
    demos = grid_demonstrations(env, 3, epsilon=0.0, rng=0, model=model)
    assert all(L == 4 for L in demos.lengths)
    # pretend the task goes on: the demonstrations come back one step after the goal
    back = [np.vstack([f, f[-2:-1]]) for f in demos.features]
    demos = SimpleNamespace(features=back, states=np.array([np.r_[s[:5], s[3]] for s in demos.states]),
                            lengths=np.array([5, 5, 5]), actions=demos.actions)
    g = SubGoal(mean=np.array([1.0, 4.5]), covariance=np.eye(2) * 1e-4, time=0.9, z_alpha=2.45)
    tsc = SimpleNamespace(window=2, subgoals_=[g], transitions_=[(i, 5) for i in range(3)],
                          transition_subgoal_=np.zeros(3, dtype=int))
    cell = lambda rc: model.cell_index(rc)
    R = M.grid_subgoal_regions(model, demos, tsc, rule="transitions")
    assert np.flatnonzero(R[0]).tolist() == [cell((1, 4))]
    R = M.grid_subgoal_regions(model, demos, tsc, rule="turns")
    assert np.flatnonzero(R[0]).tolist() == [cell((1, 5))]
    with pytest.raises(ValueError, match="rule"):
        M.grid_subgoal_regions(model, demos, tsc, rule="nearest")
    with pytest.raises(ValueError, match="z_alpha"):
        M.grid_subgoal_regions(model, demos, tsc, z_alpha=-1.0)


def test_planned_path_of_the_true_reward_walks_the_corridor(corridor):
    # Known answer: no noise, the optimal policy walks S -> 0 -> 1 in four steps and the
    # episode ends on goal 1.
    from hirl.experiments import planned_path
    env, model, demos = corridor
    full = M.LearningProblem("x", model.mdp, model.reward, model.reward, np.arange(model.mdp.n_states))
    path = planned_path(full)
    assert model.cells[model.cell[path]].tolist() == [[1, 1], [1, 2], [1, 3], [1, 4], [1, 5]]
    assert model.mdp.terminal[path[-1]]


def test_compare_region_rules_validates_its_rules():
    from hirl.experiments import compare_region_rules
    with pytest.raises(ValueError, match="unknown region rules"):
        compare_region_rules(["Maze"], rules=["nearest"])


def test_progress_at_goals_known_answers(corridor):
    # The demonstrations walk (1,1) -> (1,5) straight; goal 0 is (1,3), goal 1 (1,5).
    env, model, demos = corridor
    cell = model.cell_index
    true = M.single_cell_regions(model, [cell(g) for g in env.goals])
    assert M.progress_at_goals(model, demos, true) == {"advance_at_goals": 1.0, "demos_complete": 1.0}
    # A region holding goal 0 and the cell before it is entered one step early: the
    # sequence still completes, but the progress never advances at the goal.
    early = np.zeros((2, model.n_cells), dtype=bool)
    early[0, [cell((1, 2)), cell((1, 3))]] = True
    early[1, cell((1, 5))] = True
    assert M.progress_at_goals(model, demos, early) == {"advance_at_goals": 0.0, "demos_complete": 1.0}
    # Regions out of the demonstrations' order: (1,4) then (1,3) is never completed.
    wrong = M.single_cell_regions(model, [cell((1, 4)), cell((1, 3)), cell((1, 5))])
    assert M.progress_at_goals(model, demos, wrong) == {"advance_at_goals": 0.0, "demos_complete": 0.0}


def test_compare_region_rules_fits_only_the_rules_that_can_be_chosen():
    # Written-out rule: a rule gets IRL fits (a planned value) iff it is in always_fit
    # or its goals-in-order fraction reaches fit_if_in_order on every domain.
    from hirl.experiments import RULES_HEADER, compare_region_rules
    rows = compare_region_rules(["Maze"], rules=["snapped", "most turns", "true goals"], seeds=[0, 1],
                                n_jobs=1, ends=("absorbing",), fit_if_in_order=1.0, always_fit=("true goals",))
    col = {h: i for i, h in enumerate(RULES_HEADER)}
    for r in rows:
        fitted = r[col["rule"]] == "true goals" or r[col["goals_in_order"]] >= 1.0
        assert np.isnan(r[col["planned"]]) == (not fitted)
        assert np.isnan(r[col["path_skips"]]) == (not fitted)
    oracle = [r for r in rows if r[col["rule"]] == "true goals"][0]
    # The Maze has one goal, so no intermediate goal is visited: no fraction to report.
    assert np.isnan(oracle[col["advance_at_goals"]]) and oracle[col["demos_complete"]] == 1.0
    with pytest.raises(ValueError, match="fit_if_in_order"):
        compare_region_rules(["Maze"], fit_if_in_order=2.0)


def test_a_cell_region_is_shortcut_at_a_dead_end_goal_and_a_cell_action_region_is_not():
    # S between goal 1 (left end) and goal 0 (right end, a dead end). A region that holds
    # goal 0 and the cell before it advances on that cell: the progress after it holds
    # the way to the goal and the way back, and HIRL's planned policy turns back early
    # (goal 0 never collected, so goal 1 pays nothing). The (cell, action) region
    # "turn left at goal 0" is passed only by doing what the demonstrations did there:
    # the planned path visits the goal and plans the optimum, with either way of
    # valuing the end.
    from hirl.domains.gridworld.env import ACTIONS
    from hirl.experiments import planned_path, planned_success
    env = GridWorldEnv(TWO_GOALS_BACK, noise=0.0, step_reward=-0.001)
    model = env.tabular_model()
    demos = grid_demonstrations(env, 3, epsilon=0.0, rng=0, model=model)
    cell, A = model.cell_index, model.mdp.n_actions
    left = int(np.flatnonzero((ACTIONS == (0, -1)).all(axis=1))[0])
    V, _, _ = value_iteration(model.mdp, model.reward)
    optimum = float(model.mdp.initial @ V[0])
    early = np.zeros((2, model.n_cells), dtype=bool)
    early[0, [cell((1, 4)), cell((1, 5))]] = True
    early[1, cell((1, 1))] = True
    turn = np.zeros((2, model.n_cells, A + 1), dtype=bool)
    turn[0, cell((1, 5)), left] = True
    turn[1, cell((1, 1)), A] = True          # the end: entering goal 1's cell
    assert M.progress_at_goals(model, demos, early) == {"advance_at_goals": 0.0, "demos_complete": 1.0}
    assert M.progress_at_goals(model, demos, turn) == {"advance_at_goals": 1.0, "demos_complete": 1.0}
    assert M.goals_in_order(model, early, env.goals) and M.goals_in_order(model, turn, env.goals)
    for ends in ("zero", "absorbing"):
        short = M.hirl_problem(model, demos, early, ends=ends)
        cells_short = short.observation[planned_path(short)] % model.n_cells
        assert cell((1, 5)) not in cells_short and planned_success(short) < 0
        ok = M.hirl_problem(model, demos, turn, ends=ends)
        cells_ok = ok.observation[planned_path(ok)] % model.n_cells
        assert model.cells[cells_ok].tolist() == [[1, 2], [1, 3], [1, 4], [1, 5], [1, 4], [1, 3], [1, 2], [1, 1]]
        assert planned_success(ok) == pytest.approx(optimum, abs=1e-9)
    # the world sees the same regions: K-RL pays for turning left at goal 0 (progress 0)
    # and for entering (or staying in, against the wall) goal 1's cell (progress 1)
    k_rl = M.k_rl_problem(model, turn)
    w, a = np.nonzero(k_rl.reward > 0)
    obs = k_rl.observation[w]
    paid = {(int(c), int(j), int(b)) for c, j, b in zip(obs % model.n_cells, obs // model.n_cells, a)}
    stay = [int(b) for b in range(A) if tuple(ACTIONS[b]) != (0, 1)]       # all but right
    assert paid == {(cell((1, 5)), 0, left), (cell((1, 2)), 1, left)} | {(cell((1, 1)), 1, b) for b in stay}
    with pytest.raises(ValueError, match=r"\(cell, action\) sub-goal regions"):
        M.hirl_problem(model, demos, turn[:, :, :A])
    with pytest.raises(ValueError, match=r"\(cell, action\) sub-goal regions"):
        M.hirl_problem(model, demos, np.zeros((2, model.n_cells, A + 1), dtype=bool))


def test_turn_actions_rule_holds_the_cell_and_the_action_of_each_turn():
    # One sub-goal whose transitions stage 1 marked one step after the dead end (1, 5):
    # the region is the pair (dead end, the action taken there), the end region a cell.
    # (A pair is passed on the step after it, so the end cell must come later still.)
    from types import SimpleNamespace
    from hirl.domains.gridworld.env import ACTIONS
    from hirl.segmentation import SubGoal
    env = GridWorldEnv("#######\n#S...0#\n#######", noise=0.0, step_reward=-0.001)
    model = env.tabular_model()
    demos = grid_demonstrations(env, 3, epsilon=0.0, rng=0, model=model)
    A = model.mdp.n_actions
    left = int(np.flatnonzero((ACTIONS == (0, -1)).all(axis=1))[0])
    # pretend the task goes on: two steps back after the goal
    back = [np.vstack([f, f[-2:-1], f[-3:-2]]) for f in demos.features]
    actions = demos.actions.copy()
    actions[:, 4:6] = left
    demos = SimpleNamespace(features=back, states=np.array([np.r_[s[:5], s[3], s[2]] for s in demos.states]),
                            lengths=np.array([6, 6, 6]), actions=actions)
    g = SubGoal(mean=np.array([1.0, 4.5]), covariance=np.eye(2) * 1e-4, time=0.9, z_alpha=2.45)
    tsc = SimpleNamespace(window=2, subgoals_=[g], transitions_=[(i, 5) for i in range(3)],
                          transition_subgoal_=np.zeros(3, dtype=int))
    R = M.grid_subgoal_regions(model, demos, tsc, rule="turn actions")
    assert R.shape == (2, model.n_cells, A + 1)
    assert [tuple(map(int, p)) for p in np.argwhere(R[0])] == [(model.cell_index((1, 5)), left)]
    assert [tuple(map(int, p)) for p in np.argwhere(R[1])] == [(model.cell_index((1, 3)), A)]
    assert M.region_cells(R)[0].tolist() == (np.arange(model.n_cells) == model.cell_index((1, 5))).tolist()


def test_grid_registry_builds_what_the_builders_build():
    """Every registered grid method is its builder with the replication's inputs (same
    reward and transitions, bit for bit); the names are METHODS; segmentation is required
    where it is used."""
    env = make_domain("2D-MP-1")
    model = env.tabular_model()
    demos = grid_demonstrations(env, 3, epsilon=0.3, rng=np.random.SeedSequence([4, 1]), model=model)
    tsc, _ = M.learned_subgoals(demos, random_state=4)
    cells = M.grid_subgoal_regions(model, demos, tsc)
    x = M.GridInputs(model, demos, cells, env.goals, 2, 4)
    direct = {
        "RL": M.rl_problem(model), "IRL": M.irl_problem(model, demos),
        "TSC+Endpoints": M.tsc_endpoints_problem(model, cells), "HIRL": M.hirl_problem(model, demos, cells),
        "HIRL [f; v]": M.hirl_problem(model, demos, cells, features="progress"),
        "Sliding window": M.sliding_window_problem(model, 2), "K-RL": M.k_rl_problem(model, cells),
        "Oracle": M.oracle_problem(model, demos, env.goals),
    }
    assert registry.names("grid") == M.METHODS
    for m, want in direct.items():
        got = registry.build(m, x)
        assert got.method == want.method == m
        np.testing.assert_array_equal(got.reward, want.reward)
        np.testing.assert_array_equal(got.mdp.P.toarray(), want.mdp.P.toarray())
    with pytest.raises(ValueError, match=r"needs the learned sub-goals \(cells\)"):
        registry.build("HIRL", M.GridInputs(model, demos))
    with pytest.raises(ValueError, match="unknown method"):
        registry.build("HIRL++", x)
    with pytest.raises(ValueError, match="RL \\(success\\) has no grid form"):
        registry.build("RL (success)", x)
    with pytest.raises(TypeError, match="GridInputs or RewardInputs"):
        registry.build("RL", model)
