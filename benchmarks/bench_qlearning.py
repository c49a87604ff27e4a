"""Q-learning throughput: the batched, compiled learner against a plain loop.

    .venv/bin/python benchmarks/bench_qlearning.py

Both run the same algorithm (epsilon-greedy tabular Q-learning with the authors'
settings) on the same 20x20 grid world; the peer is the textbook per-step Python
loop with numpy's Generator. Reported: tabular updates per second of each, and
their ratio, measured in one run. Exact evaluation of the greedy policy is
switched off for the measurement (one evaluation at the end), so that only the
learning updates are timed.
"""

import time

import numpy as np

from hirl.domains.gridworld.env import GridWorldEnv
from hirl.rl import q_learning

rows = cols = 20
grid = ["#" * (cols + 2)] + ["#" + "." * cols + "#" for _ in range(rows)] + ["#" * (cols + 2)]
grid[1] = "#S" + "." * (cols - 1) + "#"
grid[rows] = "#" + "." * (cols - 1) + "0#"
env = GridWorldEnv(grid, noise=0.1, step_reward=-0.001)
m = env.tabular_model()
mdp, R = m.mdp, m.reward


def plain_loop(episodes, seed):
    """The per-step Python loop: one state, one action, one update at a time."""
    rng = np.random.default_rng(seed)
    S, A = mdp.n_states, mdp.n_actions
    Q = np.zeros((S, A))
    P = mdp.P
    updates = 0
    for e in range(episodes):
        alpha = 0.1 * 101 / (100 + (e + 1) ** 1.1)
        s = int(np.argmax(mdp.initial))
        for _ in range(mdp.horizon):
            if rng.random() < 0.3:
                a = int(rng.integers(A))
            else:
                a = int(np.argmax(Q[s]))
            lo, hi = P.indptr[s * A + a], P.indptr[s * A + a + 1]
            s2 = int(rng.choice(P.indices[lo:hi], p=P.data[lo:hi]))
            target = R[s, a] + (0.0 if mdp.terminal[s2] else 0.9 * Q[s2].max())
            Q[s, a] += alpha * (target - Q[s, a])
            updates += 1
            s = s2
            if mdp.terminal[s]:
                break
    return updates


def main():
    q_learning(mdp, R, seeds=[0], episodes=2)  # compile (cached afterwards)
    n_seeds, episodes = 64, 200
    t = time.perf_counter()
    res = q_learning(mdp, R, seeds=range(n_seeds), episodes=episodes, decay_n0=100,
                     eval_every=episodes)
    t_batch = time.perf_counter() - t
    t = time.perf_counter()
    up_plain = plain_loop(20, seed=0)
    t_plain = time.perf_counter() - t
    rate_b, rate_p = res.updates / t_batch, up_plain / t_plain
    print(f"20x20 grid, {mdp.n_states} world states, epsilon 0.3, authors' decay")
    print(f"batched numba learner: {res.updates:>10d} updates in {t_batch:6.2f} s = {rate_b / 1e6:6.2f} M updates/s (one core)")
    print(f"plain Python loop:     {up_plain:>10d} updates in {t_plain:6.2f} s = {rate_p / 1e6:6.3f} M updates/s")
    print(f"ratio: {rate_b / rate_p:.0f}x")


if __name__ == "__main__":
    main()
