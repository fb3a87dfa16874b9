"""Damage-sensitive features of a passage, one module per family and job.

- :mod:`.arima`: ARIMA fits of acceleration records (the seed paper's features);
  :mod:`.kernel` is its compiled likelihood, :mod:`.statsmodels_engine` the reference engine;
- :mod:`.stationarity`: the ADF test the paper applies before fitting;
- :mod:`.selection`: the order-selection table.
"""

from .arima import ENGINES, ArimaFit, ArimaSpec, FeatureError, check_record, fit, minimum_samples
from .selection import order_table
from .stationarity import adf_pvalue, mackinnon_pvalue

__all__ = [
    "ENGINES",
    "ArimaFit",
    "ArimaSpec",
    "FeatureError",
    "adf_pvalue",
    "check_record",
    "fit",
    "mackinnon_pvalue",
    "minimum_samples",
    "order_table",
]
