"""Parking's MaxEnt fits, profiled: where an evaluation's time goes, and the reachable-set pass against the full one.

    PYTHONPATH=$PWD python benchmarks/bench_irl_fit.py [--demo-seed 1] [--repeats 5]

The problems are the parking chapter's (``book/parking.md`` parameters: its grid, 8
samples per cell, horizon 80, discount 0.9, ends "absorbing", 5 demonstrations), for
demonstration seed ``--demo-seed`` (default 1, a development seed: never 0, the
chapter's, nor the held-out learner seeds). ``hirl.parking.run_parking_condition``
builds them (IRL and HIRL only, no learner); the inputs and results of its two
``MaxEntIRL.fit`` calls are recorded as they run, so what is timed is the chapter's
fit and nothing else.

Reported per fit (IRL: the model's states; HIRL: (state, progress)):

* sizes: S, A, nnz(P), T, the number of parameters, the decisions of the demonstrations;
* the L-BFGS-B iterations and objective evaluations, and the fit's wall time;
* one evaluation split into its parts (minimum over ``--repeats``): the reward from theta
  and the gradient's pull-back through the features, folding the absorbing ends in and
  the chain rule out, the backward pass, the demonstrations' log-policy, the forward pass;
* the backward pass on every state (the arithmetic of the previous version) against the
  pass on the states the forward pass can reach (``hirl.irl._needed_states``), timed
  alternately in one run, and the share of state-steps that the sets hold;
* whether the backward recursion's exact fixed-point shortcut fires (``t_s >= 0``) at
  theta = 0 and at the fitted theta, for the full pass.

The two passes give the same value and gradient bit for bit (``tests/test_irl.py``); the
ratio is the speed-up of an evaluation, and a fit does the same evaluations with either.
The parts are CPU times of this process (the code is single-threaded, and the machine is
shared: wall times under load say little); the fit's time is wall-clock. A CSV is
written to ``_build/benchmarks/irl_fit.csv``.

Measured (demonstration seed 1, load 4-7 on 2 cores; CPU ms per evaluation, min of 5;
"bw" the backward pass; "share" the needed state-steps):

  fit    S      nnz(P)    T   d      iterations  evaluations  all states     needed        share
  IRL    13442  218545    80  13442  52          59           217 (bw 122)   175 (bw 80)   56.5 %
  HIRL   67210  1092725   80  67202  49          55           1090 (bw 699)  772 (bw 386)  40.2 %

An evaluation is x1.24 (IRL) and x1.41 (HIRL) faster, its backward pass x1.5 and x1.8;
the forward pass (91 and 367 ms) already skipped the states without mass. Features,
folding and the demonstrations' log-policy are under 2 %. The exact fixed-point shortcut
never fires at discount 0.9 and T = 80 (t_s = -1 at theta 0 and fitted). So a fit costs
about 59 x 175 ms = 10 s (IRL, was 13 s) and 55 x 772 ms = 42 s (HIRL, was 60 s) of CPU;
the fit also skips the re-evaluation at the optimum it did before. Keeping the backward
pass's Q for the forward pass (155 MB for HIRL) was tried on the same problems (seed 0's
inputs) and dropped: writing it cost more (HIRL backward 289 -> 697 ms) than reading it
saved (forward 385 -> 370 ms).

``--study`` (approximate, not adopted; ``_build/benchmarks/irl_fit_tolerance.csv``): the
criterion, fixed before the run, is a reward within relative L2 distance 1e-3 of the
default fit's on every development seed 1-5. gtol 3e-4 meets it on all 10 fits (worst
4.6e-4, IRL seed 4) with 65 % (IRL) and 67 % (HIRL) of the evaluations on average;
gtol 1e-3 fails it (IRL seed 4: 1.3e-3); gtol 1e-4 needs 77 % and 74 %.

``--cost`` (``_build/benchmarks/irl_fit_replication_cost.json``): the reward side of one
replication (demonstrations, TSC, TSC+Endpoints, the IRL and HIRL fits; the model shared)
for seeds 1-3 took 240 s per replication in one process and 457 s for all three in two
(152 s each), at load 7-8 from other work: about 4.6x the CPU estimate above, so only the
ratio (x1.6 from a second process under that load) carries over.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import hirl.continuous as HC
import hirl.irl as I
from hirl.domains.parking.features import parking_discretizer
from hirl.parking import run_parking_condition


GRID = dict(x_width=0.2, heading_bins_in_tolerance=1, speed_levels=3, y_top=-0.4)  # book/parking.md
SAMPLES_PER_CELL = 8
HORIZON = 80
DISCOUNT = 0.9
ENDS = "absorbing"
N_DEMOS = 5
OUT = Path(__file__).resolve().parent.parent / "_build" / "benchmarks"


def chapter_fits(demo_seed: int):
    """The chapter's IRL and HIRL fits for ``demo_seed``: their ``MaxEntIRL.fit`` inputs,
    the fitted estimators and the fits' wall times, recorded while
    ``hirl.parking.run_parking_condition`` builds the two rewards (no learner runs)."""
    calls = []

    class Recording(I.MaxEntIRL):
        def fit(self, mdp, features, states, actions):
            t0 = time.perf_counter()
            super().fit(mdp, features, states, actions)
            calls.append(dict(params=self.get_params(), mdp=mdp, F=features, states=states, actions=actions,
                              est=self, fit_s=time.perf_counter() - t0))
            return self

    real, HC.MaxEntIRL = HC.MaxEntIRL, Recording
    try:
        run_parking_condition(n_demos=N_DEMOS, demo_seed=demo_seed, seeds=[0], episodes=1, eval_every=1,
                              methods=("IRL", "HIRL"), observations=(), svm_kernels=(), grid=GRID,
                              samples_per_cell=SAMPLES_PER_CELL, irl_horizon=HORIZON, discount=DISCOUNT,
                              ends=ENDS, eval_episodes=1)
    finally:
        HC.MaxEntIRL = real
    return dict(zip(("IRL", "HIRL"), calls))


def profile(call, repeats: int) -> dict:
    p = call["params"]
    mdp, est, fit_s = call["mdp"], call["est"], call["fit_s"]
    prob = I._Problem(mdp, p["variant"], p["ends"], p["failure_states"])
    feats = I._Features(call["F"], prob.S, prob.A)
    demos = I.Demonstrations.from_arrays(mdp, call["states"], call["actions"])
    src = I._sources(prob, demos, p["objective"])
    t0 = time.process_time()
    needed = I._needed_states(prob, src)
    needed_s = time.process_time() - t0
    full = I._all_states(prob)
    dt, ds, da, w = demos.decisions()
    emp = demos.counts(prob.S, prob.A)
    parts = {k: [] for k in ("features", "fold", "backward (all states)", "forward (all states)",
                             "backward (needed)", "forward (needed)", "demo log-policy")}
    theta = est.theta_
    for _ in range(repeats):
        t0 = time.process_time()
        r_raw = feats.reward(theta)
        t1 = time.process_time()
        r = prob.fold(r_raw)
        t2 = time.process_time()
        rhos = []
        for name, sets in (("all states", None), ("needed", needed)):  # alternately: the same load
            tb = time.process_time()
            sv, _ = I._backward(prob, r, needed=sets)
            tf = time.process_time()
            rhos.append(I._forward(sv, src)[0])
            parts[f"backward ({name})"].append(tf - tb)
            parts[f"forward ({name})"].append(time.process_time() - tf)
        assert rhos[0].tobytes() == rhos[1].tobytes()  # the two are the same numbers
        t3 = time.process_time()
        I._demo_log_policy(*prob.kernel_args, r, prob.g, prob.mode, sv.V, dt, ds, da, w)
        t5 = time.process_time()
        g_r = prob.unfold_grad(emp - rhos[1], r_raw)
        t6 = time.process_time()
        feats.pull_back(g_r)
        t7 = time.process_time()
        parts["features"].append((t1 - t0) + (t7 - t6))
        parts["fold"].append((t2 - t1) + (t6 - t5))
        parts["demo log-policy"].append(t5 - t3)
    best = {k: min(v) for k, v in parts.items()}
    shortcut = {}
    for name, th in (("theta0", np.zeros(feats.d)), ("fitted", theta)):
        V = np.zeros((prob.T + 1, prob.S))
        shortcut[name] = int(I._backward_kernel(*prob.kernel_args, prob.fold(feats.reward(th)), prob.g, prob.T,
                                                prob.mode, V, *full))
    others = best["features"] + best["fold"] + best["demo log-policy"]
    return dict(S=prob.S, A=prob.A, nnz=prob.P.nnz, T=prob.T, d=feats.d, decisions=int(dt.size),
                n_iter=est.n_iter_, n_evals=est.n_evals_, fit_s=fit_s,
                needed_share=float(needed[1][:-1].sum() / (prob.T * prob.S)), needed_s=needed_s,
                eval_all_s=others + best["backward (all states)"] + best["forward (all states)"],
                eval_needed_s=others + best["backward (needed)"] + best["forward (needed)"],
                shortcut_theta0=shortcut["theta0"], shortcut_fitted=shortcut["fitted"],
                **{f"{k} [s]": v for k, v in best.items()})


# --- the approximate speed-up studied (not adopted): a looser L-BFGS-B tolerance ---------------

#: fixed before any study ran: a looser tolerance is acceptable if, on every development
#: demonstration seed, the reward it stops at is within this relative L2 distance of the
#: default fit's (``MaxEntIRL`` tol 1e-6), over every state of the model
REWARD_CRITERION = 1e-3
GTOLS = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6)


def tolerance_study(demo_seed: int, model) -> list[dict]:
    """Where a looser ``gtol`` would have stopped each of the chapter's two fits.

    L-BFGS-B's iterates do not depend on ``gtol`` until it stops (the first accepted
    iterate whose largest gradient component is at most ``gtol``; the ``ftol`` of 1e-12
    never stops these fits first), so one default fit, with every evaluation and iterate
    recorded, gives the stop of every looser tolerance exactly: its iterations,
    evaluations and the relative change of its reward from the default fit's."""
    evals, iterates = [], []
    real = I.minimize

    def recording(fun, x0, jac, method, options):
        def f(theta):
            v, g = fun(theta)
            evals.append((theta.copy(), float(np.max(np.abs(g)))))
            return v, g

        return real(f, x0, jac=jac, method=method, options=options, callback=lambda xk: iterates.append(xk.copy()))

    rows, fits = [], []

    class Recording(I.MaxEntIRL):
        def fit(self, mdp, features, states, actions):
            evals.clear()
            iterates.clear()
            t0 = time.perf_counter()
            super().fit(mdp, features, states, actions)
            fits.append((features, list(evals), list(iterates), self, time.perf_counter() - t0))
            return self

    real_est = HC.MaxEntIRL
    I.minimize, HC.MaxEntIRL = recording, Recording
    try:
        cond = run_parking_condition(n_demos=N_DEMOS, demo_seed=demo_seed, seeds=[0], episodes=1, eval_every=1,
                                     methods=("IRL", "HIRL"), observations=(), svm_kernels=(), grid=GRID,
                                     samples_per_cell=SAMPLES_PER_CELL, irl_horizon=HORIZON, discount=DISCOUNT,
                                     ends=ENDS, eval_episodes=1, model=model)
    finally:
        I.minimize, HC.MaxEntIRL = real, real_est
    for method, (F, ev, its, est, fit_s) in zip(("IRL", "HIRL"), fits):
        feats = I._Features(F, F.shape[0], 1)
        r_final = feats.reward(est.theta_)[:, 0]
        eval_of = {th.tobytes(): (i, gmax) for i, (th, gmax) in enumerate(ev)}
        for gtol in GTOLS:
            stop = next((k for k, x in enumerate(its) if eval_of[x.tobytes()][1] <= gtol), len(its) - 1)
            x = its[stop]
            rel = float(np.linalg.norm(feats.reward(x)[:, 0] - r_final) / np.linalg.norm(r_final))
            rows.append(dict(method=method, demo_seed=demo_seed, gtol=gtol, n_iter=stop + 1,
                             n_evals=eval_of[x.tobytes()][0] + 1, default_n_iter=est.n_iter_,
                             default_n_evals=est.n_evals_, relative_reward_change=rel,
                             meets_criterion=bool(rel <= REWARD_CRITERION), default_fit_s=fit_s,
                             fit_s_from_condition=cond.fit_seconds[method]))
    return rows


# --- what a full replication of parking costs ---------------------------------------------------


def replication_cost(demo_seeds, model, n_jobs: int) -> dict:
    """Wall time of the reward side of one replication per demonstration seed: the
    demonstrations, TSC, TSC+Endpoints and the IRL and HIRL fits (the shared model is
    given; no learner runs), ``n_jobs`` replications at a time through ``map_tasks``."""
    from hirl.runner import map_tasks

    common = dict(n_demos=N_DEMOS, seeds=[0], episodes=1, eval_every=1, methods=("IRL", "TSC+Endpoints", "HIRL"),
                  observations=(), svm_kernels=(), grid=GRID, samples_per_cell=SAMPLES_PER_CELL,
                  irl_horizon=HORIZON, discount=DISCOUNT, ends=ENDS, eval_episodes=1, model=model)
    t0 = time.perf_counter()
    conds = map_tasks(run_parking_condition, [dict(demo_seed=int(d)) for d in demo_seeds], common=common,
                      n_jobs=n_jobs)
    wall = time.perf_counter() - t0
    return dict(n_jobs=n_jobs, demo_seeds=list(map(int, demo_seeds)), wall_s=wall,
                per_replication_s=wall * n_jobs / len(demo_seeds) if n_jobs > 1 else wall / len(demo_seeds),
                fits=[{k: round(v, 1) for k, v in c.fit_seconds.items()} for c in conds])


def _load():
    import os

    return os.getloadavg()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demo-seed", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--study", action="store_true",
                    help="the looser-tolerance study on development demonstration seeds 1-5 instead of the profile")
    ap.add_argument("--cost", action="store_true",
                    help="the reward side of one replication, seeds 1-3, in 1 and in 2 processes")
    args = ap.parse_args()
    if args.demo_seed == 0 or 100 <= args.demo_seed <= 109:
        raise SystemExit("use a development demonstration seed: 0 is the chapter's, 100-109 the held-out learner seeds")
    OUT.mkdir(parents=True, exist_ok=True)
    if args.study or args.cost:
        from hirl.discretize import estimate_model
        from hirl.domains.parking.env import ParkingSimulator

        model = estimate_model(ParkingSimulator(), parking_discretizer(**GRID), samples_per_cell=SAMPLES_PER_CELL,
                               seed=0)
    if args.study:
        rows = []
        for d in (1, 2, 3, 4, 5):
            rows += tolerance_study(d, model)
            print(f"demo seed {d} done (load {_load():.1f})", flush=True)
        with open(OUT / "irl_fit_tolerance.csv", "w", newline="") as f:
            wr = csv.DictWriter(f, fieldnames=list(rows[0]))
            wr.writeheader()
            wr.writerows(rows)
        for r in rows:
            print(f"{r['method']:5s} seed {r['demo_seed']} gtol {r['gtol']:.0e}: {r['n_iter']:3d}/{r['default_n_iter']} "
                  f"iterations, {r['n_evals']:3d}/{r['default_n_evals']} evaluations, reward change "
                  f"{r['relative_reward_change']:.2e} {'ok' if r['meets_criterion'] else 'FAILS'}")
        print(f"\nwritten {OUT / 'irl_fit_tolerance.csv'}")
        return
    if args.cost:
        out = []
        for n_jobs in (1, 2):
            load = _load()
            c = replication_cost((1, 2, 3), model, n_jobs)
            c["load_before"] = load
            out.append(c)
            print(c, flush=True)
        import json

        (OUT / "irl_fit_replication_cost.json").write_text(json.dumps(out, indent=1))
        print(f"written {OUT / 'irl_fit_replication_cost.json'}")
        return
    rows = []
    for method, call in chapter_fits(args.demo_seed).items():
        row = {"method": method, "demo_seed": args.demo_seed, **profile(call, args.repeats)}
        rows.append(row)
        print(f"\n{method}: S={row['S']} A={row['A']} nnz={row['nnz']} T={row['T']} d={row['d']} "
              f"decisions={row['decisions']}")
        print(f"  L-BFGS-B: {row['n_iter']} iterations, {row['n_evals']} evaluations; fit {row['fit_s']:.1f} s")
        print(f"  exact shortcut (full pass): t_s = {row['shortcut_theta0']} at theta 0, "
              f"{row['shortcut_fitted']} fitted (-1: never fires)")
        print(f"  needed state-steps {row['needed_share']:.1%}, found in {1e3 * row['needed_s']:.0f} ms")
        for k in ("features", "fold", "backward (all states)", "forward (all states)", "backward (needed)",
                  "forward (needed)", "demo log-policy"):
            print(f"  {k:24s} {1e3 * row[k + ' [s]']:8.1f} ms")
        print(f"  evaluation: {1e3 * row['eval_all_s']:.0f} ms on all states, {1e3 * row['eval_needed_s']:.0f} ms "
              f"on the needed ones: x{row['eval_all_s'] / row['eval_needed_s']:.2f}; backward "
              f"x{row['backward (all states) [s]'] / row['backward (needed) [s]']:.2f}, forward "
              f"x{row['forward (all states) [s]'] / row['forward (needed) [s]']:.2f}")
    with open(OUT / "irl_fit.csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    print(f"\nwritten {OUT / 'irl_fit.csv'}")


if __name__ == "__main__":
    main()
