# Conda environment for Snakemake users (snakemake --use-conda). Same pins as
# envs/requirements.txt, which is what the README and CI install with pip.
name: tether
channels:
  - conda-forge
  - bioconda
dependencies:
  - python=3.11
  - numpy=2.4.6
  - scipy=1.17.1
  - numba=0.68.1
  - llvmlite=0.50.0
  - h5py=3.16.0
  - pandas=3.1.2
  - matplotlib=3.11.2
  - pyyaml=6.0.4
  - jsonschema=4.26.0
  - snakemake=9.27.1
  - pytest=9.2.0
  - pytest-xdist=3.9.0
  - execnet=2.1.2
  - mpmath=1.3.0
  - sympy=1.14.0
  - pint=0.25.3
  - threadpoolctl=3.8.0
  - pip
  - pip:
      - -e ..
