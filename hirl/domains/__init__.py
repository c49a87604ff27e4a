"""The paper's domains, each a package of its own: ``gridworld``, ``parking``, ``acrobot``, ``pinball``.

A domain is what an experiment runs *on*, with nothing of how it is learned:

- ``env`` -- the environment (the gymnasium env, its batched or compiled simulator and,
  where a learner steps it in compiled code, its kernel with a public parameter layout);
- ``expert`` -- the demonstrator;
- ``features`` -- the domain's tabular representation: its discretizer (cells), the
  features segmentation reads, sub-goal regions where the paper names them.

:mod:`hirl.domains.compiled` holds :class:`~hirl.domains.compiled.CompiledDomain`, the one
interface between a compiled simulator and the in-simulator learners.

The layer rule (``tests/test_architecture.py`` checks it on the source): an ``env`` module
(and ``compiled``) is a leaf, importing of the package only the tools
:mod:`hirl.validation`, :mod:`hirl.streams` and :mod:`hirl.mdp` (and ``compiled``);
any other module of a domain may import, besides, :mod:`hirl.demonstrations` (the
demonstration type) and :mod:`hirl.discretize` (the discretizer its cells are), but no
learner, IRL, segmentation, experiment harness, claims or book module. A domain does not
import another domain. The experiment layer imports the domains, never the reverse.
:mod:`hirl.envs` only registers the environments with gymnasium.
"""
