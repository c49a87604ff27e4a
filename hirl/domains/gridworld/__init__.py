"""The grid worlds of the paper (Sec. VI-A, VI-D, Fig. 2 and Fig. 8).

- :mod:`~hirl.domains.gridworld.env` -- the grid world with ordered goals built from an
  ASCII map, and its exact tabular model (a leaf);
- :mod:`~hirl.domains.gridworld.worlds` -- the paper's four maps and their settings;
- :mod:`~hirl.domains.gridworld.expert` -- the noisy optimal demonstrator, planned on the
  exact tabular model.
"""
