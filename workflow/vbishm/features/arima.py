"""ARIMA(p, d, q) fits of one record: the spec, the multi-start fit and its named result.

Two engines give the same quantities:

- ``kalman`` (default): exact Gaussian likelihood from the compiled Kalman
  filter (:mod:`vbishm.features.kernel`), concentrated in the mean and the
  innovation variance, maximised by Levenberg-Marquardt over the
  partial-autocorrelation transform of the AR and MA coefficients (stationary
  and invertible by construction). The surface is multimodal on these records,
  so three starts (Hannan-Rissanen, zeros, and a Nyquist-null MA start) are
  screened for ``SCREEN_ITERATIONS`` iterations and the most likely one is
  taken on to convergence, the others following only if it fails (measured on
  60 passage records: never below statsmodels' optimum, 1.8x faster than
  running every start to convergence).
- ``statsmodels``: :mod:`vbishm.features.statsmodels_engine`, the reference.

Both fit the record standardised (its mean removed, divided by its standard
deviation) and map the result back exactly: the coefficients do not depend on
the record's units or offset, ``const`` and ``sigma2`` are in the record's units,
and ``loglik`` is the likelihood of the record itself (the standardised one
less n log(std)). So a record in metres or in nanometres, or with a large
offset, gives the same coefficients.

Signs follow statsmodels and R: y_t - mu = sum phi_i (y_{t-i} - mu) + e_t +
sum theta_j e_{t-j}. For d > 0 the model is fitted to the d-times differenced
record (``const`` is then its mean, the drift), as R's ``arima`` does.

References
----------
.. [1] G. E. P. Box, G. M. Jenkins, G. C. Reinsel and G. M. Ljung, *Time Series Analysis:
   Forecasting and Control*, 5th ed., Wiley, 2015.
.. [2] E. J. Hannan and J. Rissanen, "Recursive estimation of mixed autoregressive-moving
   average order", *Biometrika* 69(1), 81-94, 1982.
.. [3] M. A. Hasan and S. Rana, "Detecting damage in bridges using vehicle induced dynamic
   response: a time series analysis and ARIMA modeling approach" (the seed paper,
   ``../shared/seeds``): ARIMA(3,0,2) coefficients as damage features.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from vbishm.features.arima_spec import (
    ArimaFit,
    ArimaSpec,
    FeatureError,
    criteria,
    failed_fit,
    minimum_samples,
)

__all__ = ["ArimaFit", "ArimaSpec", "FeatureError", "check_record", "fit", "minimum_samples"]
"""The fit and the types of its signature (defined in :mod:`.arima_spec`, which both engines share)."""

MAX_ITERATIONS = 2000
SCREEN_ITERATIONS = 10
DEFAULT_SPEC = ArimaSpec()
"""The paper's ARIMA(3, 0, 2) with a constant, fitted by the compiled kernel."""


def check_record(y: np.ndarray, spec: ArimaSpec, label: str = "record") -> np.ndarray:
    """Validate a record before fitting; raise :class:`FeatureError` naming ``label``."""
    y = np.asarray(y, dtype=float)
    if y.ndim != 1:
        raise FeatureError(f"{label}: expected a 1-D series, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        bad = int(np.count_nonzero(~np.isfinite(y)))
        raise FeatureError(f"{label}: {bad} NaN or inf value(s) in the series")
    minimum = minimum_samples(spec.order)
    if y.size < minimum:
        raise FeatureError(f"{label}: {y.size} samples are too few for ARIMA{spec.order} (need >= {minimum})")
    w = np.diff(y, n=spec.order[1]) if spec.order[1] else y
    # relative to the record's own magnitude, at the level of rounding: a record in
    # nanometres or with a large offset is not "constant"
    if np.ptp(w) <= 64 * np.finfo(float).eps * float(np.abs(w).max()):
        raise FeatureError(f"{label}: the series is constant; no ARIMA model can be fitted")
    return y


def fit(y: np.ndarray, spec: ArimaSpec = DEFAULT_SPEC, label: str = "record") -> ArimaFit:
    """Fit ARIMA to one record with the chosen engine (see the module docstring)."""
    y = check_record(y, spec, label)
    d = spec.order[1]
    w = np.diff(y, n=d) if d else y
    loc, scale = float(np.mean(w)), float(np.std(w))
    z = (w - loc) / scale
    if spec.engine == "statsmodels":
        from vbishm.features.statsmodels_engine import fit_statsmodels

        res = fit_statsmodels(z, spec)
    else:
        res = _fit_kalman(z, spec)
    return _rescale(res, loc, scale, spec)


def _rescale(res: ArimaFit, loc: float, scale: float, spec: ArimaSpec) -> ArimaFit:
    """A fit of (w - loc) / scale as the fit of w: y = loc + scale z changes the density by 1/scale."""
    loglik = res.loglik - res.nobs * math.log(scale)
    aic, bic = criteria(loglik, res.nobs, spec)
    return replace(
        res, const=loc + scale * res.const, sigma2=scale**2 * res.sigma2, loglik=loglik, aic=aic, bic=bic
    )


NYQUIST_NULL_MA = (1.9, 0.9025)
"""MA start with a double root at z = -0.95: the anti-alias filter leaves a spectral
null near Nyquist that pulls noise-free records' MA roots towards -1."""


def _fit_kalman(w: np.ndarray, spec: ArimaSpec) -> ArimaFit:
    from vbishm.features import kernel

    p, _, q = spec.order
    w = np.ascontiguousarray(w, dtype=float)
    hr = hannan_rissanen(w, p, q)
    starts = {"hannan_rissanen": hr, "zeros": (np.zeros(p), np.zeros(q))}
    if q == 2:
        starts["nyquist_null"] = (hr[0], np.array(NYQUIST_NULL_MA))
    # screen every start for a few iterations, then take only the most likely one on
    # to convergence: the slow tail (flat valleys, roots drifting to the unit circle)
    # is then paid once, not once per start
    notes: list[str] = []
    screened: list[tuple[str, kernel.LMResult]] = []
    for name, start in starts.items():
        run = kernel.fit_lm(w, _unconstrain_start(start, p, q), p, q, SCREEN_ITERATIONS)
        notes.append(
            f"{name}: loglik {run.loglik:.6g} after {run.iterations} it{' (converged)' * run.converged}"
        )
        if np.isfinite(run.loglik):
            screened.append((name, run))
    best = _continue_best(w, p, q, screened, notes)
    if best is None:
        return failed_fit(w, spec, "; ".join(notes))
    name, run = best
    phi, theta = kernel.constrain(run.x, p, q)
    aic, bic = criteria(run.loglik, w.size, spec)
    return ArimaFit(
        coefficients=np.concatenate([phi, theta]),
        const=float(run.mu),
        sigma2=float(run.sigma2),
        loglik=float(run.loglik),
        aic=aic,
        bic=bic,
        converged=run.converged,
        nobs=int(w.size),
        message=f"best start: {name}; " + "; ".join(notes),
    )


def _continue_best(w, p, q, screened, notes):
    """The most likely screened start taken on to convergence; should it fail there, the
    others follow in order of likelihood, so a fit is reported unconverged only when every
    start failed. Returns (start name, LMResult) or None."""
    from vbishm.features import kernel

    best = None
    for name, run in sorted(screened, key=lambda r: r[1].loglik, reverse=True):
        if not run.converged:
            run = kernel.fit_lm(w, run.x, p, q, MAX_ITERATIONS)
            state = "converged" if run.converged else "not converged"
            notes.append(f"{name} continued: loglik {run.loglik:.6g}, {state} in {run.iterations} more it")
        if np.isfinite(run.loglik) and (
            best is None or (run.converged, run.loglik) > (best[1].converged, best[1].loglik)
        ):
            best = (name, run)
        if best is not None and best[1].converged:
            break
    # a start that converged during screening may still beat the continued one
    for name, run in screened:
        if run.converged and best is not None and run.loglik > best[1].loglik:
            best = (name, run)
    return best


def hannan_rissanen(w: np.ndarray, p: int, q: int) -> tuple[np.ndarray, np.ndarray]:
    """Two-stage least-squares ARMA estimate (Hannan-Rissanen), for starting values."""
    x = w - w.mean()
    n = x.size
    m = int(min(max(p + q + 1, 10 * math.log10(n)), n // 4))
    lags = np.column_stack([x[m - i - 1 : n - i - 1] for i in range(m)])
    a, *_ = np.linalg.lstsq(lags, x[m:], rcond=None)
    resid = np.zeros(n)
    resid[m:] = x[m:] - lags @ a
    k = max(p, q)
    start = m + k
    cols = [x[start - i : n - i] for i in range(1, p + 1)]
    cols += [resid[start - j : n - j] for j in range(1, q + 1)]
    if not cols or n - start <= p + q:
        return np.zeros(p), np.zeros(q)
    b, *_ = np.linalg.lstsq(np.column_stack(cols), x[start:], rcond=None)
    return b[:p], b[p:]


def _pacf_from_ar(phi: np.ndarray) -> np.ndarray:
    """Inverse of the Levinson map; |result| < 1 exactly when phi is stationary."""
    phi = np.array(phi, dtype=float)
    n = phi.size
    r = np.zeros(n)
    for k in range(n - 1, -1, -1):
        r[k] = phi[k]
        if abs(r[k]) >= 1:
            return np.full(n, np.nan)
        if k:
            phi = (phi[:k] + r[k] * phi[:k][::-1]) / (1 - r[k] ** 2)
    return r


def _unconstrain_start(start: tuple[np.ndarray, np.ndarray], p: int, q: int) -> np.ndarray:
    phi, theta = start
    out = []
    for coef in (phi, -theta):
        r = _pacf_from_ar(coef) if coef.size else coef
        if coef.size and not np.all(np.isfinite(r)):
            r = np.zeros(coef.size)
        r = np.clip(r, -0.95, 0.95)
        out.append(r / np.sqrt(1 - r**2))
    return np.concatenate(out) if out else np.zeros(p + q)
