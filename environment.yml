# For conda users: a Python 3.11 environment with the same pinned packages as
# requirements.txt (installed by pip, so both routes resolve the same versions), dask and
# distributed included: hirl.runner runs the sweeps on a dask.distributed cluster.
name: hirl
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - -e .
