"""MaxEnt IRL fit time: hirl.irl against the independent package irl-maxent.

    .venv/bin/python benchmarks/bench_irl.py [--peer-budget SECONDS]

Both fit the same reward model to the same demonstrations on the same grid worlds and
must reach the same answer; reported is the wall-clock time per fit and their ratio,
measured in one run, from 10x10 up to the size where the peer's projected time exceeds
the budget (default 600 s per fit), and ours beyond. The table is printed; a plot of
how both grow and a CSV are written to ``_build/benchmarks/``.

The problem, chosen so that both implementations compute exactly the same model:

* an open n x n room of ``hirl.domains.gridworld.env.GridWorldEnv`` without action noise (deterministic
  dynamics, where Ziebart et al.'s 2008 algorithm, which irl-maxent implements, and
  the maximum causal entropy model that hirl fits by default coincide), start in the
  top-left corner, the goal in the bottom-right corner is terminal;
* features: one indicator per band of Manhattan distance to the goal (8 bands), zero on
  the goal; every demonstration crosses every band, so the maximum-likelihood reward
  is finite and unique without a penalty;
* 100 demonstrations sampled from the MaxEnt policy of a known reward in those
  features (-2.5 per step plus N(0, 0.4) per band);
* irl-maxent's backward pass runs 2S steps from Z = 1 at the terminal state and keeps
  collecting the terminal's reward; the terminal gets feature 0 and transitions of
  total weight 1 (1/A per action), so that Z stays 1 there: entering it ends the
  episode, as in hirl. hirl uses the horizon T = 2S to match.
* both start from theta = -2.5. irl-maxent uses its plain gradient ascent ``Sga`` with
  learning rate 0.1 (the largest of 0.3, 0.1, 0.03 that did not overflow on 10x10) and
  its default stopping rule (largest parameter change below eps = 1e-5); hirl uses
  L-BFGS-B to a gradient of 1e-8.

The ratio per fit mixes two things, the cost of one gradient (a backward and a forward
pass: sparse, compiled and exact-shortcut here, dense in irl-maxent) and the number of
gradients each optimizer needs; the column "/eval" gives the first alone (time per
gradient evaluation of the peer over ours).

Agreement is checked on the fitted parameters (largest absolute difference) and on
the expected state visitation of the two fitted rewards. hirl's time is the median of
three fits (it is short); the peer's is one fit.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np

from hirl.augment import grid_cell_mdp
from hirl.domains.gridworld.env import GridWorldEnv
from hirl.irl import MaxEntIRL, expected_state_visitation, soft_policy
from hirl.mdp import TabularMDP, sample_trajectories

SIZES = [10, 15, 20, 25, 30, 40, 50]
N_DEMOS = 100
N_BANDS = 8
THETA0 = -2.5
PEER_LR = 0.1
PEER_EPS = 1e-5
OUT = Path(__file__).resolve().parent.parent / "_build" / "benchmarks"


def problem(n: int, seed: int = 0):
    grid = ["#" * (n + 2)] + ["#" + "." * n + "#" for _ in range(n)] + ["#" * (n + 2)]
    grid[1] = "#S" + "." * (n - 1) + "#"
    grid[n] = "#" + "." * (n - 1) + "0#"
    env = GridWorldEnv(grid, noise=0.0)
    model = env.tabular_model()
    S = model.n_cells
    goal = model.cell_index(env.goals[0])
    base = grid_cell_mdp(model)
    term = np.zeros(S, dtype=bool)
    term[goal] = True
    mdp = TabularMDP.create(base.P, base.initial, horizon=2 * S, terminal=term, n_actions=4)
    dist = np.abs(model.cells - np.array(env.goals[0])).sum(axis=1)
    band = np.minimum((dist - 1) * N_BANDS // (dist.max()), N_BANDS - 1)
    F = np.zeros((S, N_BANDS))
    F[np.arange(S), band] = 1.0
    F[goal] = 0.0
    theta_true = THETA0 + np.random.default_rng(seed).normal(0.0, 0.4, N_BANDS)
    st, ac, L = sample_trajectories(mdp, soft_policy(mdp, F @ theta_true), N_DEMOS, rng=seed)
    ended = term[st[np.arange(N_DEMOS), L]]
    return mdp, F, goal, st[ended], ac[ended], L[ended]


def fit_hirl(mdp, F, st, ac):
    est = MaxEntIRL(variant="causal", tol=1e-8, theta0=np.full(F.shape[1], THETA0))
    return est.fit(mdp, F, st, ac)


def fit_peer(mdp, F, goal, st, ac, L):
    import irl_maxent.maxent as M
    import irl_maxent.optimizer as O
    from irl_maxent.trajectory import Trajectory

    S, A = mdp.n_states, mdp.n_actions
    Pp = np.transpose(mdp.dense(), (0, 2, 1)).copy()  # irl-maxent: [from, to, action]
    Pp[goal] = 0.0
    Pp[goal, goal, :] = 1.0 / A
    trajs = [Trajectory([(int(st[i, t]), int(ac[i, t]), int(st[i, t + 1])) for t in range(L[i])])
             for i in range(len(L))]
    steps = [0]

    class CountingSga(O.Sga):
        def step(self, grad, *args, **kwargs):
            steps[0] += 1
            super().step(grad)

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = M.irl(Pp, F, [goal], trajs, CountingSga(lr=PEER_LR), lambda d: np.full(d, THETA0),
                  eps=PEER_EPS)
    elapsed = time.perf_counter() - t0
    # one feature per band: read theta back from the reward of any state in the band
    theta = np.array([r[np.flatnonzero(F[:, j])[0]] for j in range(F.shape[1])])
    return theta, elapsed, steps[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer-budget", type=float, default=600.0,
                    help="largest projected peer time per fit to attempt, in seconds")
    args = ap.parse_args()
    mdp, F, _, st, ac, _ = problem(5)
    fit_hirl(mdp, F, st, ac)  # compile the kernels (cached afterwards)
    rows = []
    last_peer = None
    print(f"{'grid':>6} {'S':>5} {'T':>5} {'demos':>5} | {'hirl s':>8} {'evals':>5} | "
          f"{'peer s':>9} {'steps':>6} | {'ratio':>6} {'/eval':>6} | {'max |dtheta|':>12} {'max |dD|':>9}")
    for n in SIZES:
        mdp, F, goal, st, ac, L = problem(n)
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            est = fit_hirl(mdp, F, st, ac)
            times.append(time.perf_counter() - t0)
        t_hirl = float(np.median(times))
        row = dict(n=n, S=mdp.n_states, T=mdp.horizon, demos=len(L), hirl_s=t_hirl,
                   hirl_evals=est.n_evals_, peer_s=np.nan, peer_steps=0, ratio=np.nan,
                   ratio_per_eval=np.nan,
                   dtheta=np.nan, dD=np.nan, peer_note="")
        projected = None if last_peer is None else last_peer[1] * (mdp.n_states / last_peer[0]) ** 3
        if projected is None or projected <= args.peer_budget:
            theta_p, t_peer, steps = fit_peer(mdp, F, goal, st, ac, L)
            D_h = expected_state_visitation(mdp, F @ est.theta_)
            D_p = expected_state_visitation(mdp, F @ theta_p)
            row.update(peer_s=t_peer, peer_steps=steps, ratio=t_peer / t_hirl,
                       ratio_per_eval=(t_peer / steps) / (t_hirl / est.n_evals_),
                       dtheta=float(np.max(np.abs(theta_p - est.theta_))),
                       dD=float(np.max(np.abs(D_h - D_p))))
            last_peer = (mdp.n_states, t_peer)
        else:
            row["peer_note"] = f"not run (projected {projected:.0f} s)"
        rows.append(row)
        peer = (f"{row['peer_s']:9.2f} {row['peer_steps']:6d} | {row['ratio']:5.1f}x "
                f"{row['ratio_per_eval']:5.1f}x | "
                f"{row['dtheta']:12.2e} {row['dD']:9.2e}") if row["peer_steps"] else \
            f"{row['peer_note']:>40}"
        print(f"{n:>3}x{n:<2} {row['S']:5d} {row['T']:5d} {row['demos']:5d} | {t_hirl:8.3f} "
              f"{est.n_evals_:5d} | {peer}", flush=True)

    OUT.mkdir(parents=True, exist_ok=True)
    import csv

    with open(OUT / "bench_irl.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    S = np.array([r["S"] for r in rows])
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.loglog(S, [r["hirl_s"] for r in rows], "o-", label="hirl.irl (sparse, L-BFGS-B)")
    ok = np.array([r["peer_steps"] > 0 for r in rows])
    ax.loglog(S[ok], np.array([r["peer_s"] for r in rows])[ok], "s-", label="irl-maxent (dense, gradient ascent)")
    ax.set_xlabel("states S (n x n grid, horizon 2S)")
    ax.set_ylabel("seconds per fit")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "bench_irl.png", dpi=120)
    agree = all(r["dtheta"] < 1e-2 for r in rows if r["peer_steps"])
    print(f"answers agree (max |dtheta| < 1e-2 wherever both ran): {agree}")
    r20 = [r for r in rows if r["n"] == 20 and r["peer_steps"]]
    if r20:
        print(f"ratio at 20x20: {r20[0]['ratio']:.1f}x per fit, {r20[0]['ratio_per_eval']:.1f}x per gradient")
    print(f"plot: {OUT / 'bench_irl.png'}; table: {OUT / 'bench_irl.csv'}")


if __name__ == "__main__":
    main()
