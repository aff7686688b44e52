# The environment every rule runs in under `snakemake --use-conda`: Python and the project
# itself with its pipeline extra (the same set `pip install -e '.[pipeline]'` gives).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..[pipeline]
