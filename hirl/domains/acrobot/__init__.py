"""The acrobot domain (Sec. VI "Acrobot").

- :mod:`~hirl.domains.acrobot.env` -- gymnasium's dynamics with noisy torques: the env, the
  batched and compiled simulators, the kernel's parameter layout (a leaf);
- :mod:`~hirl.domains.acrobot.expert` -- the swing-up demonstrator;
- :mod:`~hirl.domains.acrobot.features` -- the cells, the features and the authors' sub-goals.
"""
