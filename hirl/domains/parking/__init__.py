"""The parking domain (Sec. VI-B; Figs 1, 3-6).

- :mod:`~hirl.domains.parking.env` -- the simulation (env, vector env, batch simulator, the
  compiled kernel and its parameter layout; a leaf).
"""
