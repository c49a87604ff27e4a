"""HIRL: Hierarchical Inverse Reinforcement Learning (Krishnan et al., 2016), reproduced.

Modules are named for the paper's concepts:

- :mod:`hirl.mdp` -- tabular MDPs, value iteration, policy evaluation, sampling
- :mod:`hirl.rl` -- batched tabular Q-learning with exact evaluation
- :mod:`hirl.segmentation` -- Transition State Clustering (Algorithms 1 and 2)
- :mod:`hirl.synthetic` -- systems with known switches and sub-goals (Appendix A)
- :mod:`hirl.augment` -- the progress encoder (Algorithm 3) and augmented MDPs
- :mod:`hirl.irl` -- Maximum-Entropy IRL (causal, trajectory and 2008 forms)
- :mod:`hirl.demonstrations` -- the demonstration types every domain's expert returns
- :mod:`hirl.methods`, :mod:`hirl.experiments` -- the grid-world experiments: every
  method of the paper, seed sweeps
- :mod:`hirl.discretize`, :mod:`hirl.continuous`, :mod:`hirl.simulated_rl` -- the
  continuous domains: grids, estimated models, rollouts, learners
- :mod:`hirl.linear_q` -- linear Q-learning in the simulator over a feature map (cells, tiles, RBFs)
- :mod:`hirl.parking` -- every method on one parking setting, and the parking sweeps
- :mod:`hirl.domains` -- the paper's domains: environments, experts, cells and features
- :mod:`hirl.envs` -- their registration with gymnasium
- :mod:`hirl.claims`, :mod:`hirl.summary` -- verdicts, the ledger, Tables 1 and 2
- :mod:`hirl.composite` -- sub-tasks with stopping rules and composite tasks (Sec. VII)
- :mod:`hirl.streams` -- independent random streams for the compiled loops
- :mod:`hirl.stats`, :mod:`hirl.figures`, :mod:`hirl.book` -- intervals, plots,
  result files and their provenance (the run manifest), glue
- :mod:`hirl.validation` -- the argument checks every public function makes first
"""

__version__ = "0.1.0"
