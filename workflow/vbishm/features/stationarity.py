"""The augmented Dickey-Fuller test of a record, without statsmodels' import (0.8 s a job).

References
----------
.. [1] D. A. Dickey and W. A. Fuller, "Distribution of the estimators for autoregressive
   time series with a unit root", *J. Am. Stat. Assoc.* 74(366), 427-431, 1979.
.. [2] S. E. Said and D. A. Dickey, "Testing for unit roots in autoregressive-moving average
   models of unknown order", *Biometrika* 71(3), 599-607, 1984.
.. [3] J. G. MacKinnon, "Approximate asymptotic distribution functions for unit-root and
   cointegration tests", *J. Bus. Econ. Stat.* 12(2), 167-176, 1994.
"""

from __future__ import annotations

import math

import numpy as np

from vbishm.features.arima import FeatureError

# MacKinnon (1994) response-surface coefficients of the ADF tau statistic, constant
# only, one series (as tabulated in statsmodels.tsa.adfvalues): below TAU_STAR the
# small-p polynomial, above it the large-p one; p = Phi(poly(tau)).
_TAU_MIN, _TAU_MAX, _TAU_STAR = -18.83, 2.74, -1.61
_TAU_SMALLP = (2.1659, 1.4412, 0.038269)
_TAU_LARGEP = (1.7339, 0.93202, -0.12745, -0.010368)


def mackinnon_pvalue(tau: float) -> float:
    """Approximate p-value of the ADF statistic (regression with a constant)."""
    if tau > _TAU_MAX:
        return 1.0
    if tau < _TAU_MIN:
        return 0.0
    coef = _TAU_SMALLP if tau <= _TAU_STAR else _TAU_LARGEP
    z = sum(c * tau**i for i, c in enumerate(coef))
    return 0.5 * math.erfc(-z / math.sqrt(2))


def _adf_regression(x: np.ndarray, lag: int, rows: int) -> tuple[float, float]:
    """OLS of the last ``rows`` differences on [const, level, lag differences]: (AIC, tau)."""
    dx = np.diff(x)
    n = dx.size
    cols = [np.ones(rows), x[n - rows : n]]
    cols += [dx[n - rows - i : n - i] for i in range(1, lag + 1)]
    a = np.column_stack(cols)
    target = dx[n - rows :]
    coef, *_ = np.linalg.lstsq(a, target, rcond=None)
    resid = target - a @ coef
    ssr = float(resid @ resid)
    k = a.shape[1]
    llf = -rows / 2 * (math.log(2 * math.pi) + math.log(ssr / rows) + 1)
    aic = -2 * llf + 2 * k
    cov = ssr / (rows - k) * np.linalg.inv(a.T @ a)
    return aic, float(coef[1] / math.sqrt(cov[1, 1]))


def adf_pvalue(y: np.ndarray) -> float:
    """Augmented Dickey-Fuller p-value (constant, lag order by AIC), as the paper tests.

    Same procedure as ``statsmodels.tsa.stattools.adfuller(y, regression="c",
    autolag="AIC")`` (Schwert's maximum lag, lags compared on a common sample,
    the chosen lag refitted on all rows it allows), without statsmodels' import.
    """
    x = np.asarray(y, dtype=float)
    if not np.all(np.isfinite(x)):
        raise FeatureError(f"{int(np.count_nonzero(~np.isfinite(x)))} NaN or inf value(s): no ADF test")
    if np.ptp(x) <= 64 * np.finfo(float).eps * float(np.abs(x).max()):
        raise FeatureError("the series is constant: no ADF test")
    # the tau statistic is invariant to offset and scale; standardising keeps the
    # regression well conditioned for records in any unit
    x = (x - x.mean()) / x.std()
    nobs = x.size
    maxlag = min(int(math.ceil(12 * (nobs / 100) ** 0.25)), nobs // 2 - 2)
    if maxlag < 0:
        raise FeatureError(f"{nobs} samples are too few for the ADF test")
    common = nobs - 1 - maxlag
    aics = [_adf_regression(x, lag, common)[0] for lag in range(maxlag + 1)]
    best = int(np.argmin(aics))
    return mackinnon_pvalue(_adf_regression(x, best, nobs - 1 - best)[1])
