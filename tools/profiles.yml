# Parameter profiles of the book: `make book PROFILE=<name>` or
# `tools/execute_chapters.py --profile <name>` runs every chapter named here with these
# parameters instead of its defaults (a chapter not named runs its defaults; `-p` on the
# command line wins over the profile for its chapter). Each name must be a parameter of
# its chapter's parameters cell, of the default's type (tests/test_execute_chapters.py).
#
# paper: what the published book cuts for time on its 2-core machine, for a user with a
# dask cluster (README, "Running the sweeps on a cluster"). The paper reports no seed
# counts, so "more seeds" is our choice: 30 replications per curve instead of 10, the
# reported seeds still disjoint from every chapter's development seeds. The sweeps get
# every demonstration count of Fig. 7 [B] the chapter's code supports and finer grids
# for Figs. 4-5, and parking_sweeps the learned rewards' ends the parking chapter chose
# on development seeds ("absorbing"; the default keeps "zero" for time).
paper:
  motion_planning:
    n_seeds: 30
  maze_two_rooms:
    n_seeds: 30
  parking:
    n_seeds: 30
  parking_sweeps:
    n_seeds: 30
    ends: absorbing
    demo_counts: [2, 5, 10, 15, 20, 30, 40]
    noises: [0.0, 0.025, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4]
    gaps: [0.6, 0.65, 0.7, 0.8, 0.9, 1.0]
  acrobot:
    n_seeds: 30
    demo_counts: [5, 10, 25]
  pinball:
    n_seeds: 30
