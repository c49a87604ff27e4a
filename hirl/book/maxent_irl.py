"""The figures and tables of the chapter "Maximum Entropy IRL" (``book/maxent_irl.md``).

The algorithm is :mod:`hirl.irl`; the oracles it is checked against (enumeration, the
peer ``irl-maxent``, finite differences, the small MDPs) are :mod:`hirl.maxent_checks`,
shared with ``tests/test_irl.py``. This module composes both into what the chapter shows:
one function per check or table, returning data (a table as ``header`` and ``rows``, ready
for :func:`hirl.book.write_csv`), and a ``plot_*`` function per figure that draws onto
given axes. Every data function gives the same data for the same arguments (seeds included).
"""

from __future__ import annotations

import numpy as np

from ..figures import draw_grid_values
from ..irl import (MaxEntIRL, expected_state_visitation, local_features, one_hot_states, per_progress,
                   plain_features, planned_outcomes, progress_features, soft_policy)
from ..maxent_checks import (brute_force_maxent, cliff_corridor, cliff_walker, deterministic_mdp, gradient_check,
                             icy_world, peer_visitation, random_mdp, room_problem)
from ..mdp import TabularMDP, expected_return, sample_trajectories, value_iteration
from ..stats import mean_ci
from ..validation import check_int, check_real, check_seed, check_seed_block
from .two_goals import TWO_GOAL_MAP, goal_augmentation, two_goal_world

__all__ = ["GRADIENT_OBJECTIVES", "gradient_points", "plot_gradient_points", "deterministic_enumeration",
           "brute_force_table", "plot_brute_force_example", "peer_comparison", "plot_peer_comparison",
           "recovery_table", "plot_recovery", "offset_table", "offset_report", "segment_features_table",
           "segment_features_report", "xy_baseline_summary", "plot_segment_rewards", "OUTCOMES",
           "SEGMENT_FEATURES"]

#: (variant, objective) pairs whose gradient Check 1 tests: the book's default, Ziebart's
#: dual, and the exact trajectory model.
GRADIENT_OBJECTIVES = (("causal", "likelihood"), ("causal", "feature_matching"), ("trajectory", "likelihood"))


def gradient_points(first_seed: int = 0, h: float = 1e-6) -> dict:
    """Check 1: the analytic gradient of the mean log-likelihood against central finite
    differences (step ``h``) for each of :data:`GRADIENT_OBJECTIVES`.

    The case: a random stochastic MDP of 5 states, 3 actions, horizon 6 and a terminal state,
    random state-action features (6 of them) and 20 demonstrations of a random soft policy,
    so that some end at the terminal state and some at the horizon. Returns ``mdp``, ``h``,
    ``points`` (name -> (finite differences, analytic), each (6,)) and ``errors`` (name ->
    largest absolute difference).
    """
    check_real("h", h, low=0.0, low_open=True)
    mdp, rng = random_mdp(S=5, horizon=6, terminal=(4,), seed=check_seed("first_seed", first_seed))
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, rng.normal(size=(5, 3))), 20, rng=first_seed)
    F = rng.normal(size=(5, 3, 6))
    theta = rng.normal(size=6)
    points, errors = {}, {}
    for variant, objective in GRADIENT_OBJECTIVES:
        fd, g = gradient_check(mdp, F, st, ac, theta, h=h, variant=variant, objective=objective)
        points[f"{variant}, {objective}"] = (fd, g)
        errors[f"{variant}, {objective}"] = float(np.max(np.abs(fd - g)))
    return {"mdp": mdp, "h": h, "points": points, "errors": errors}


def plot_gradient_points(ax, points: dict) -> None:
    """Analytic against finite-difference gradient, one marker per objective, and the diagonal."""
    for (name, (fd, g)), m in zip(points.items(), "os^"):
        ax.plot(fd, g, m, mfc="none", label=name)
    lim = [min(min(p[0].min(), p[1].min()) for p in points.values()),
           max(max(p[0].max(), p[1].max()) for p in points.values())]
    ax.plot(lim, lim, "k-", lw=0.5)
    ax.set_xlabel("central finite difference")
    ax.set_ylabel("analytic gradient")
    ax.legend(fontsize=7)


def deterministic_enumeration(first_seed: int = 0) -> dict:
    """Check 2, deterministic dynamics: every variant's expected state visitation against the
    enumeration of every trajectory of :func:`hirl.maxent_checks.deterministic_mdp` under a
    random reward. Returns ``max_abs_error`` (over variants and states) and ``n_trajectories``."""
    det = deterministic_mdp()
    r_det = np.random.default_rng(check_seed("first_seed", first_seed)).normal(size=(4, 2))
    D_t, trajs, _ = brute_force_maxent(det, r_det)   # per-step marginals by enumeration
    D_det = D_t.sum(axis=0)
    err = max(np.abs(expected_state_visitation(det, r_det, variant=v) - D_det).max()
              for v in ("causal", "trajectory", "2008"))
    return {"max_abs_error": err, "n_trajectories": len(trajs)}


def brute_force_table(n_seeds: int, first_seed: int = 0) -> dict:
    """Check 2, stochastic dynamics: on one random 3-state, 2-action, 4-step MDP per seed,
    the expected visits of ``"trajectory"``, ``"2008"`` and ``"causal"`` against the exact
    marginal of ``P(d | s0) ~ prod P exp(R(d))`` by enumeration.

    Returns ``header``/``rows`` (one row per seed: the trajectory variant's largest absolute
    error and the 2008 and causal variants' L1 distances), the columns as lists
    ``trajectory_error``, ``gaps_2008``, ``gaps_causal``, the first seed's ``example``
    (enumeration, 2008, causal; each (3,)) and its ``shape`` (states, actions, horizon).
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    rows, gaps_2008, gaps_causal, traj_err = [], [], [], []
    for seed in range(first_seed, first_seed + n_seeds):
        m_, rng_ = random_mdp(S=3, A=2, horizon=4, terminal=(), seed=seed)
        r_ = rng_.normal(size=(3, 2))
        D_bf = brute_force_maxent(m_, r_)[0].sum(axis=0)
        D = {v: expected_state_visitation(m_, r_, variant=v) for v in ("trajectory", "2008", "causal")}
        traj_err.append(np.abs(D["trajectory"] - D_bf).max())
        gaps_2008.append(np.abs(D["2008"] - D_bf).sum())
        gaps_causal.append(np.abs(D["causal"] - D_bf).sum())
        rows.append([seed, traj_err[-1], gaps_2008[-1], gaps_causal[-1]])
        if seed == first_seed:
            example = (D_bf, D["2008"], D["causal"])
            shape = (m_.n_states, m_.n_actions, m_.horizon)
    return {"header": ["seed", "trajectory_max_abs_error", "l1_2008_vs_exact", "l1_causal_vs_exact"],
            "rows": rows, "trajectory_error": traj_err, "gaps_2008": gaps_2008, "gaps_causal": gaps_causal,
            "example": example, "shape": shape}


def plot_brute_force_example(ax, example, horizon: int) -> None:
    """Grouped bars of the expected visits of each state: enumeration, 2008, causal."""
    x = np.arange(len(example[0]))
    for i, (D_, name) in enumerate(zip(example, ["enumeration = 'trajectory'", "'2008'", "'causal'"])):
        ax.bar(x + (i - 1) * 0.27, D_, width=0.27, label=name)
    ax.set_xticks(x, [f"state {i}" for i in x])
    ax.set_ylabel(f"expected visits, $t = 0..{horizon}$")
    ax.legend(fontsize=8)


def peer_comparison(first_seed: int = 0, size: int = 5, slip: float = 0.2, discount: float = 0.9,
                    horizon: int = 200) -> dict:
    """Check 3: expected state visitation of ``irl-maxent`` and of :mod:`hirl.irl` on the peer's
    icy grid world (``size`` x ``size``, slip probability ``slip``) under one random reward.

    Two comparisons: Ziebart et al.'s 2008 algorithm (ours over ``horizon`` steps, long enough
    that no mass is left) and the causal model with discount ``discount`` (ours stationary);
    both counted undiscounted until absorption, the peer's convention. Returns ``world`` and,
    for ``"2008"`` and ``"causal"``, ``peer_<v>`` and ``ours_<v>`` (S,) and ``max_abs_diff_<v>``.
    """
    size, slip = check_int("size", size, low=2), check_real("slip", slip, low=0.0, high=1.0)
    world, P_ours, term, p0, r = icy_world(size, slip=slip, seed=check_seed("first_seed", first_seed))
    ours_2008 = expected_state_visitation(TabularMDP.create(P_ours, p0, horizon=horizon, terminal=term),
                                          r, variant="2008", discounted=False)
    ours_causal = expected_state_visitation(
        TabularMDP.create(P_ours, p0, horizon=None, discount=discount, terminal=term), r, discounted=False)
    out = {"world": world, "ours_2008": ours_2008, "ours_causal": ours_causal,
           "peer_2008": peer_visitation(world, p0, r, "2008"),
           "peer_causal": peer_visitation(world, p0, r, "causal", discount=discount)}
    for v in ("2008", "causal"):
        out[f"max_abs_diff_{v}"] = float(np.max(np.abs(out[f"ours_{v}"] - out[f"peer_{v}"])))
    return out


def plot_peer_comparison(ax, peer: dict) -> None:
    """Each state's expected visits, ``irl-maxent`` (x) against ``hirl.irl`` (y), and the diagonal."""
    ax.plot(peer["peer_2008"], peer["ours_2008"], "o", mfc="none", label="Ziebart et al. 2008")
    ax.plot(peer["peer_causal"], peer["ours_causal"], "s", mfc="none", label="causal, $\\gamma = 0.9$")
    lim = [0, max(peer["peer_2008"].max(), peer["peer_causal"].max()) * 1.05]
    ax.plot(lim, lim, "k-", lw=0.5)
    ax.set_xlabel("irl-maxent: expected visits")
    ax.set_ylabel("hirl.irl: expected visits")
    ax.legend(fontsize=8)


def recovery_table(noise: float, demonstrations, n_seeds: int, first_seed: int = 0) -> dict:
    """Check 4: fit the reward of a soft-optimal (causal) demonstrator of the known reward of
    :func:`hirl.maxent_checks.room_problem` (action noise ``noise``) from each number of
    ``demonstrations``, ``n_seeds`` demonstration sets each, and plan on the fitted reward.

    Returns ``agree`` (len(demonstrations), n_seeds): the fraction of non-terminal states where
    the fitted reward's optimal first action is the true reward's; ``regret`` (same shape): the
    true return the fitted reward's optimal policy loses against the true optimum ``best``;
    and ``header``/``rows``, one row per number of demonstrations, in the order given, with the
    mean and 95% interval of both.
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    if len(demonstrations) == 0:
        raise ValueError("demonstrations must list at least one number of demonstrations, got none")
    demonstrations = [check_int(f"demonstrations[{i}]", N, low=1) for i, N in enumerate(demonstrations)]
    room, F_room, theta_true = room_problem(noise)
    r_true = F_room @ theta_true
    _, _, pi_true = value_iteration(room, r_true)
    best = expected_return(room, pi_true, r_true)
    pi_demo = soft_policy(room, r_true)
    live = ~room.terminal
    agree = np.zeros((len(demonstrations), n_seeds))
    regret = np.zeros((len(demonstrations), n_seeds))
    for i, N in enumerate(demonstrations):
        for j, seed in enumerate(range(first_seed, first_seed + n_seeds)):
            st_r, ac_r, _ = sample_trajectories(room, pi_demo, N, rng=seed)
            est = MaxEntIRL().fit(room, F_room, st_r, ac_r)
            _, _, pi_fit = value_iteration(room, est.reward_)
            agree[i, j] = np.mean(pi_fit[0][live] == pi_true[0][live])
            regret[i, j] = best - expected_return(room, pi_fit, r_true)
    rows = []
    for i, N in enumerate(demonstrations):
        a, g = mean_ci(agree[i]), mean_ci(regret[i])
        rows.append([N, float(a.mean), float(a.low), float(a.high), float(g.mean), float(g.low), float(g.high)])
    return {"header": ["demonstrations", "policy_agreement_mean", "ci_low", "ci_high",
                       "regret_mean", "regret_ci_low", "regret_ci_high"],
            "rows": rows, "agree": agree, "regret": regret, "best": best}


def plot_recovery(axes, demonstrations, agree, regret) -> None:
    """Two panels over the number of demonstrations (log scale): agreement, regret (mean, 95%)."""
    for ax, vals, label in [(axes[0], agree, "optimal first action agrees\n(fraction of states)"),
                            (axes[1], regret, "regret of the planned policy\n(true return)")]:
        ci = mean_ci(vals, axis=1)
        ax.errorbar(demonstrations, ci.mean, yerr=[ci.mean - ci.low, ci.high - ci.mean], marker="o", capsize=3)
        ax.set_xscale("log")
        ax.set_xlabel("demonstrations")
        ax.set_ylabel(label)


#: The outcomes of a planned policy that :func:`hirl.irl.planned_outcomes` reports.
OUTCOMES = ("success", "failure", "neither")


def offset_table(offsets, n_seeds: int, *, n_cells: int, slip: float, demos: int, epsilon: float,
                 l2: float, first_seed: int = 0) -> dict:
    """The offset question on :func:`hirl.maxent_checks.cliff_corridor`: fit one reward per
    state (L2 ``l2``) with ends worth 0 (``"zero"``) and with absorbing ends (``"absorbing"``)
    to the same ``demos`` demonstrations of a walker that goes right and takes a random action
    with probability ``epsilon``, shift each fitted reward by each of ``offsets``, plan it on
    the model by value iteration and compute the optimal policy's outcomes exactly.

    Returns ``header``/``rows``: one row per (ends, shift), "zero" first, shifts in the order
    given, with the mean and 95% interval (:func:`hirl.stats.mean_ci`, over the ``n_seeds``
    demonstration sets) of each of :data:`OUTCOMES`; ``ci`` the same intervals keyed
    ``(ends, outcome, index of the shift)``; ``true_outcomes`` of the reward 1 on entering
    success; ``demo_success``, each set's fraction of successful demonstrations; ``mdp`` and
    ``success`` (the corridor and its success state, whose index is the number of cells).
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    offsets = [check_real(f"offsets[{i}]", c) for i, c in enumerate(offsets)]
    if not offsets or len(set(offsets)) != len(offsets):
        # a shift is named by its index in the glue keys and by its value in the table
        raise ValueError(f"offsets must be distinct numbers, at least one, got {offsets!r}")
    demos = check_int("demos", demos, low=1)
    cliff, c_succ, _ = cliff_corridor(n_cells=n_cells, slip=slip)
    S_c = cliff.n_states
    demonstrator = cliff_walker(S_c, epsilon)
    plan = dict(discount=cliff.discount, horizon=cliff.horizon)
    true_r = np.zeros((S_c, 3))
    true_r[:c_succ] = cliff.dense()[:c_succ, :, c_succ]            # 1 on entering success
    true_out = planned_outcomes(cliff, true_r, [c_succ], **plan)
    outcomes = {(e, c): [] for e in ("zero", "absorbing") for c in offsets}
    demo_success = []
    for seed in range(first_seed, first_seed + n_seeds):
        st_c, ac_c, L_c = sample_trajectories(cliff, demonstrator, demos, rng=seed)
        demo_success.append(np.mean(st_c[np.arange(demos), L_c] == c_succ))
        for ends in ("zero", "absorbing"):
            r_fit = MaxEntIRL(l2=l2, ends=ends).fit(cliff, one_hot_states(S_c), st_c, ac_c).reward_
            for c in offsets:
                outcomes[ends, c].append(planned_outcomes(cliff, r_fit + c, [c_succ], ends=ends, **plan))
    rows, cis = [], {}
    for (ends, c), outs in outcomes.items():
        row = [ends, c]
        for key in OUTCOMES:
            ci = mean_ci([o[key] for o in outs])
            row += [float(ci.mean), float(ci.low), float(ci.high)]
            cis[ends, key, offsets.index(c)] = ci
        rows.append(row)
    return {"header": ["ends", "shift"] + [f"{k}_{s}" for k in OUTCOMES for s in ("mean", "ci_low", "ci_high")],
            "rows": rows, "ci": cis, "true_outcomes": true_out, "demo_success": demo_success,
            "mdp": cliff, "success": c_succ}


def offset_report(table: dict, n_seeds: int) -> str:
    """:func:`offset_table` as the text the chapter prints, one line per (ends, shift)."""
    lines = [f"{'ends':10s} {'shift':>6s}  planned success / failure / still running at the horizon "
             f"(mean [95% CI], {n_seeds} sets)"]
    for ends, c, *v in table["rows"]:
        lines.append(f"{ends:10s} {c:+6.1f}  {v[0]:.3f} [{v[1]:.3f}, {v[2]:.3f}]  {v[3]:.3f} [{v[4]:.3f}, {v[5]:.3f}]"
                     f"  {v[6]:.3f} [{v[7]:.3f}, {v[8]:.3f}]")
    lines.append(f"true reward (1 on success): success {table['true_outcomes']['success']:.3f}")
    return "\n".join(lines)


#: The rewards the segment-feature comparison fits over the augmented states, by feature builder.
SEGMENT_FEATURES = {"progress [f; v]": progress_features, "local (per segment)": local_features,
                    "plain f on (x, y, j)": plain_features}


def segment_features_table(n_seeds: int, *, n_demos: int, expert_epsilon: float, l2: float, noise: float,
                           step_reward: float, first_seed: int = 0, map_text: str = TWO_GOAL_MAP) -> dict:
    """HIRL's segment features on the two-goal grid world, judged by planning.

    Per seed, ``n_demos`` demonstrations of the optimal policy that takes a random action with
    probability ``expert_epsilon``. The paper's IRL baseline fits one indicator per cell on the
    ``(x, y)`` MDP (the cells a camera sees); each of :data:`SEGMENT_FEATURES` is fitted over
    the augmented MDP of the goal cells (Algorithm 3 lifts the demonstrations). Each fitted
    reward's optimal policy (value iteration on its state space) is scored by its exact
    expected *true* return.

    Returns ``names`` (the baseline first), ``returns`` (name -> one return per seed),
    ``header``/``rows`` (one row per name: mean and 95% interval, and the optimum ``v_opt``),
    ``fitted`` (name -> the first seed's fitted reward), ``env``, ``model``, ``aug``.
    """
    n_seeds, first_seed = check_seed_block(n_seeds, first_seed)
    check_real("expert_epsilon", expert_epsilon, low=0.0, high=1.0)
    tg = two_goal_world(noise, step_reward, map_text)
    env, model, world, pi_opt, v_opt = tg["env"], tg["model"], tg["world"], tg["pi_opt"], tg["v_opt"]
    base, aug = goal_augmentation(tg)                 # base: (x, y), no terminal state
    expert = (1 - expert_epsilon) * np.eye(4)[pi_opt] + expert_epsilon / 4
    f_cells = one_hot_states(base.n_states)
    names = ["IRL on (x, y)"] + list(SEGMENT_FEATURES)
    returns = {name: [] for name in names}
    fitted = {}
    for seed in range(first_seed, first_seed + n_seeds):
        st_w, ac_w, _ = sample_trajectories(world, expert, n_demos, rng=seed)
        cells = np.where(st_w >= 0, model.cell[np.maximum(st_w, 0)], -1)   # what a camera sees
        est = MaxEntIRL(l2=l2).fit(base, f_cells, cells, ac_w)
        _, _, pi = value_iteration(base, est.reward_)
        returns["IRL on (x, y)"].append(expected_return(world, pi[:, model.cell], model.reward))
        if seed == first_seed:
            fitted["IRL on (x, y)"] = est.reward_
        st_a = aug.lift_trajectories(cells)                                # Algorithm 3 on each demo
        for name, build in SEGMENT_FEATURES.items():
            est = MaxEntIRL(l2=l2).fit(aug.mdp, build(aug, f_cells), st_a, ac_w)
            _, _, pi = value_iteration(aug.mdp, est.reward_)
            returns[name].append(expected_return(world, pi, model.reward))  # aug states = world states
            if seed == first_seed:
                fitted[name] = est.reward_
    rows = []
    for name in names:
        ci = mean_ci(returns[name])
        rows.append([name, float(ci.mean), float(ci.low), float(ci.high), v_opt])
    return {"header": ["reward", "planned_true_return_mean", "ci_low", "ci_high", "optimum"], "rows": rows,
            "names": names, "returns": returns, "fitted": fitted, "v_opt": v_opt, "env": env, "model": model,
            "aug": aug}


def segment_features_report(table: dict, n_seeds: int) -> str:
    """:func:`segment_features_table` as the text the chapter prints."""
    lines = [f"{'reward':24s} planned true return (mean [95% CI], {n_seeds} demonstration sets)"]
    lines += [f"{name:24s} {m_:.3f} [{lo:.3f}, {hi:.3f}]" for name, m_, lo, hi, _ in table["rows"]]
    lines.append(f"{'optimum':24s} {table['v_opt']:.3f}")
    return "\n".join(lines)


def xy_baseline_summary(table: dict) -> dict:
    """What the ``(x, y)`` baseline's reward does: ``top``, the (row, column) of its highest
    reward in the first set; ``goal0`` and ``both``, in how many sets its optimal policy
    collects goal 0, and both goals (each goal pays 1 and a step costs little, so an expected
    true return above 0.5 is read as collecting goal 0, one above 1.5 as collecting both)."""
    model = table["model"]
    xy_r = table["fitted"]["IRL on (x, y)"]
    ret_xy = np.array(table["returns"]["IRL on (x, y)"])
    return {"top": tuple(int(v) for v in model.cells[int(np.argmax(xy_r))]),
            "goal0": int(np.sum(ret_xy > 0.5)), "both": int(np.sum(ret_xy > 1.5))}


def plot_segment_rewards(axes, table: dict) -> None:
    """The first set's rewards on the map, one colour scale: the ``(x, y)`` baseline's, then the
    local reward of each segment (row j of :func:`hirl.irl.per_progress`), one per axis."""
    env, model = table["env"], table["model"]
    panels = [("IRL on (x, y)", table["fitted"]["IRL on (x, y)"])]
    local = per_progress(table["aug"], table["fitted"]["local (per segment)"])   # row j: segment j's
    panels += [(f"local reward, $j = {j}$", local[j]) for j in range(len(env.goals))]
    vmin = min(p[1].min() for p in panels)
    vmax = max(p[1].max() for p in panels)
    for ax, (title, values) in zip(axes, panels):
        draw_grid_values(ax, env.free, model.cells, values, cmap="magma", goals=env.goals,
                         start=env.start, vmin=vmin, vmax=vmax)
        ax.set_title(title)
