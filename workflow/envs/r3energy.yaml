# The software of every rule (used with `snakemake --use-conda`; the default run uses the
# environment the package was installed into, see README.md).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
