"""The parking domain (Sec. VI-B; Figs 1, 3-6).

- :mod:`~hirl.domains.parking.env` -- the simulation: the env, the vector env, the batch
  simulator, the compiled kernel and its public parameter layout (``P_*``), and
  :func:`~hirl.domains.parking.env.parking_domain` for the learners (a leaf);
- :mod:`~hirl.domains.parking.expert` -- the scripted demonstrator (Fig 3);
- :mod:`~hirl.domains.parking.features` -- the grid aligned with the parking test, its
  partially observed view, the goal.
"""
