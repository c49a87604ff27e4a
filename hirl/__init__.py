"""HIRL: Hierarchical Inverse Reinforcement Learning (Krishnan et al., 2016), reproduced.

Modules are named for the paper's concepts:

- :mod:`hirl.mdp` -- tabular MDPs, value iteration, policy evaluation, sampling
- :mod:`hirl.rl` -- batched tabular Q-learning with exact evaluation
- :mod:`hirl.envs` -- the paper's domains as gymnasium environments
- :mod:`hirl.stats` -- confidence intervals over seeds
- :mod:`hirl.book` -- helpers the chapters share (results files, timing)
"""

__version__ = "0.1.0"
