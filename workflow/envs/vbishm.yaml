# For `snakemake --sdm conda`: the library and its dependencies, installed from this checkout.
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - pip:
      - -e ../..
