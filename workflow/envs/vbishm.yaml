# For `snakemake --sdm conda`: the library's dependencies (lower bounds as in pyproject.toml).
# The project itself is not installed here: every job imports the library of the checkout
# that runs the workflow (the workflow puts it first on PYTHONPATH), so this environment
# works from any working directory and conda prefix. The compiled ARIMA kernel is the one
# `pip install -e .` built in that checkout, for its Python version; with another Python in
# this environment, use features.arima.engine: statsmodels, or build it with the compilers below.
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy>=1.26
  - scipy>=1.11
  - statsmodels>=0.14
  - xarray>=2024.1
  - netcdf4>=1.6
  - matplotlib-base>=3.8
  - pyyaml>=6
  - c-compiler
