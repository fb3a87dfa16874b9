"""The built-in ARIMA family on the plug-in contract: what proves the contract is a real one.

The workflow's ARIMA stage (``workflow/scripts/fit_features.py``) computes the same
coefficients; this is that family as a plug-in would declare it, so that the conformance
suite checks it as it checks a user's (``tests/test_plugins.py``).
"""

from __future__ import annotations

import numpy as np

from vbishm.features.arima import ArimaSpec, fit
from vbishm.plugins.contract import Features, Records, feature_family

ARIMA_VERSION = "1"


@feature_family("arima", ARIMA_VERSION, channels=("acceleration",))
def arima_coefficients(
    records: Records, order: tuple[int, int, int] = (3, 0, 2), engine: str = "kalman"
) -> Features:
    """The ARIMA(p, d, q) coefficients of each sensor's acceleration record.

    Parameters
    ----------
    records : Records
        One passage's accelerations, m s^-2.
    order : (int, int, int)
        (p, d, q).
    engine : str
        ``kalman`` or ``statsmodels`` (:class:`vbishm.features.arima.ArimaSpec`).

    Returns
    -------
    Features
        One coefficient per AR and MA term (dimensionless) per sensor; NaN where a fit did
        not converge or the record is not finite.
    """
    spec = ArimaSpec(order=tuple(order), engine=engine)
    values = np.full((len(records.sensor_x), len(spec.terms)), np.nan)
    for s, record in enumerate(records.acceleration):
        if np.all(np.isfinite(record)):
            result = fit(record, spec)
            if result.converged:
                values[s] = result.coefficients
    return Features(tuple(spec.terms), ("1",) * len(spec.terms), values)
