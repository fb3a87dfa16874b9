"""The reference ARIMA engine: statsmodels' own ``ARIMA(...).fit()``, as an :class:`ArimaFit`."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from vbishm.features.arima_spec import ArimaFit, ArimaSpec, criteria, failed_fit


def fit_statsmodels(w: np.ndarray, spec: ArimaSpec) -> ArimaFit:
    """``statsmodels.tsa.arima.model.ARIMA(w, (p, 0, q), trend='c').fit()`` on the (differenced) record.

    Its warnings are kept on the result; a ``LinAlgError`` in its stationary
    initialisation (about one record in 30 of noise-free passages) gives a
    failed fit, not a crashed job.
    """
    from statsmodels.tsa.arima.model import ARIMA

    p, _, q = spec.order
    caught: list[str] = []
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        try:
            res = ARIMA(w, order=(p, 0, q), trend="c").fit()
        except (np.linalg.LinAlgError, ValueError) as exc:
            caught.extend(str(r.message) for r in record)
            out = failed_fit(w, spec, f"statsmodels raised {type(exc).__name__}: {exc}")
            return replace(out, warnings=tuple(caught))
    caught.extend(f"{r.category.__name__}: {r.message}" for r in record)
    params = np.asarray(res.params)
    conv = bool(res.mle_retvals.get("converged", False)) if res.mle_retvals else False
    ll = float(res.llf)
    aic, bic = criteria(ll, w.size, spec)
    return ArimaFit(
        coefficients=params[1 : 1 + p + q].copy(),
        const=float(params[0]),
        sigma2=float(params[-1]),
        loglik=ll,
        aic=aic,
        bic=bic,
        converged=conv,
        nobs=int(w.size),
        message=f"statsmodels lbfgs, converged={conv}",
        warnings=tuple(caught),
    )
