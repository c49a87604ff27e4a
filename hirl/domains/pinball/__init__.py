"""The pinball domain (Sec. VI "Pinball"), the paper's counter-example.

- :mod:`~hirl.domains.pinball.env` -- the table, the pymunk environment and the batch
  simulator (a leaf);
- :mod:`~hirl.domains.pinball.expert` -- the planner demonstrator and the collision
  bookkeeping of its demonstrations;
- :mod:`~hirl.domains.pinball.features` -- the cells and the features.
"""
