# Software of every rule, for `snakemake --sdm conda` (e.g. on a cluster). The default set-up
# (setup.sh) installs the same pins into .venv and needs no conda.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - --no-deps
      - -r ../../environment.txt
      - -e ../..
