"""Damage-sensitive features: ARIMA(p, d, q) fits of acceleration records.

Two engines give the same quantities:

- ``kalman`` (default): exact Gaussian likelihood from a compiled Kalman filter
  (:mod:`vbishm._kalman`), concentrated in the mean and the innovation
  variance,
  maximised by Levenberg-Marquardt over the partial-autocorrelation transform
  of the AR and MA coefficients (stationary and invertible by construction).
  The surface is multimodal on these records, so three starts (Hannan-Rissanen,
  zeros, and a Nyquist-null MA start) are screened for ``SCREEN_ITERATIONS``
  iterations and the most likely one is taken on to convergence, the others
  following only if it fails (measured on 60 passage records: never below
  statsmodels' optimum, 1.8x faster than running every start to convergence).
- ``statsmodels``: ``statsmodels.tsa.arima.model.ARIMA(y, order, trend='c').fit()``,
  the reference.

Signs follow statsmodels and R: y_t - mu = sum phi_i (y_{t-i} - mu) + e_t +
sum theta_j e_{t-j}. For d > 0 the model is fitted to the d-times differenced
record (``const`` is then its mean, the drift), as R's ``arima`` does.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

ENGINES = ("kalman", "statsmodels")
MAX_ITERATIONS = 2000
SCREEN_ITERATIONS = 10


class FeatureError(ValueError):
    """A record cannot be fitted at all (not a convergence failure)."""


@dataclass(frozen=True)
class ArimaSpec:
    """The contract's ``features.arima`` section.

    Parameters
    ----------
    order : (int, int, int)
        (p, d, q).
    trend : str
        ``"c"``: with a constant (the process mean for d = 0).
    engine : str
        ``"kalman"`` or ``"statsmodels"``.
    """

    order: tuple[int, int, int] = (3, 0, 2)
    trend: str = "c"
    engine: str = "kalman"

    def __post_init__(self) -> None:
        from .errors import ParameterError

        order = tuple(int(v) for v in self.order)
        if (
            len(order) != 3
            or min(order) < 0
            or order[1] > 2
            or order[0] + order[2] == 0
            or max(order[0], order[2]) > 10
        ):
            raise ParameterError(
                "features.arima.order", self.order, "[p, d, q] with 0 <= p, q <= 10, p + q >= 1, d in 0..2"
            )
        object.__setattr__(self, "order", order)
        if self.trend != "c":
            raise ParameterError("features.arima.trend", self.trend, "'c' (a constant)")
        if self.engine not in ENGINES:
            raise ParameterError("features.arima.engine", self.engine, f"one of {ENGINES}")

    @property
    def terms(self) -> tuple[str, ...]:
        p, _, q = self.order
        return tuple(f"ar.L{i}" for i in range(1, p + 1)) + tuple(f"ma.L{j}" for j in range(1, q + 1))

    @property
    def n_params(self) -> int:
        """Counted in AIC/BIC as statsmodels does: coefficients, const and sigma2."""
        p, _, q = self.order
        return p + q + 2


@dataclass(frozen=True, eq=False)
class ArimaFit:
    """One fitted record.

    Attributes
    ----------
    coefficients : ndarray (p + q,)
        AR then MA coefficients.
    const : float
        Mean of the (differenced) process, record units.
    sigma2 : float
        Innovation variance, record units squared.
    loglik, aic, bic : float
        Exact Gaussian log-likelihood of the (differenced) record and criteria.
    converged : bool
    nobs : int
    message : str
        What the optimiser reported (and which start won).
    """

    coefficients: np.ndarray
    const: float
    sigma2: float
    loglik: float
    aic: float
    bic: float
    converged: bool
    nobs: int
    message: str = ""
    warnings: tuple[str, ...] = field(default=())


def check_record(y: np.ndarray, spec: ArimaSpec, label: str = "record") -> np.ndarray:
    """Validate a record before fitting; raise :class:`FeatureError` naming ``label``."""
    y = np.asarray(y, dtype=float)
    if y.ndim != 1:
        raise FeatureError(f"{label}: expected a 1-D series, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        bad = int(np.count_nonzero(~np.isfinite(y)))
        raise FeatureError(f"{label}: {bad} NaN or inf value(s) in the series")
    p, d, q = spec.order
    minimum = max(30, 10 * (p + q + 1)) + d
    if y.size < minimum:
        raise FeatureError(f"{label}: {y.size} samples are too few for ARIMA{spec.order} (need >= {minimum})")
    w = np.diff(y, n=d) if d else y
    if np.ptp(w) <= 1e-12 * max(1.0, float(np.abs(w).max())):
        raise FeatureError(f"{label}: the series is constant; no ARIMA model can be fitted")
    return y


def fit(y: np.ndarray, spec: ArimaSpec = ArimaSpec(), label: str = "record") -> ArimaFit:
    """Fit ARIMA to one record with the chosen engine (see the module docstring)."""
    y = check_record(y, spec, label)
    p, d, q = spec.order
    w = np.diff(y, n=d) if d else y
    if spec.engine == "statsmodels":
        return _fit_statsmodels(w, spec)
    return _fit_kalman(w, spec)


def _criteria(loglik: float, nobs: int, spec: ArimaSpec) -> tuple[float, float]:
    k = spec.n_params
    return -2 * loglik + 2 * k, -2 * loglik + math.log(nobs) * k


NYQUIST_NULL_MA = (1.9, 0.9025)
"""MA start with a double root at z = -0.95: the anti-alias filter leaves a spectral
null near Nyquist that pulls noise-free records' MA roots towards -1."""


def _fit_kalman(w: np.ndarray, spec: ArimaSpec) -> ArimaFit:
    from . import _kalman

    p, _, q = spec.order
    w = np.ascontiguousarray(w, dtype=float)
    hr = hannan_rissanen(w, p, q)
    starts = {"hannan_rissanen": hr, "zeros": (np.zeros(p), np.zeros(q))}
    if q == 2:
        starts["nyquist_null"] = (hr[0], np.array(NYQUIST_NULL_MA))
    # screen every start for a few iterations, then take only the most likely one on
    # to convergence: the slow tail (flat valleys, roots drifting to the unit circle)
    # is then paid once, not once per start
    runs = []
    notes = []
    for name, start in starts.items():
        x0 = _unconstrain_start(start, p, q)
        x, ll, mu, s2, conv, nit = _kalman.fit_lm(w, x0, p, q, SCREEN_ITERATIONS)
        notes.append(f"{name}: loglik {ll:.6g} after {nit} it{' (converged)' if conv else ''}")
        if np.isfinite(ll):
            runs.append((ll, conv, name, x, mu, s2))
    # take the most likely start on to convergence; should it fail there, the others
    # follow in order of likelihood, so a fit is reported unconverged only when every
    # start failed
    best = None
    for ll, conv, name, x, mu, s2 in sorted(runs, key=lambda r: r[0], reverse=True):
        if not conv:
            x, ll, mu, s2, conv, nit = _kalman.fit_lm(w, x, p, q, MAX_ITERATIONS)
            notes.append(
                f"{name} continued: loglik {ll:.6g}, "
                f"{'converged' if conv else 'not converged'} in {nit} more it"
            )
        if np.isfinite(ll) and (best is None or (conv, ll) > (best[0], best[1])):
            best = (conv, ll, name, x, mu, s2)
        if best is not None and best[0]:
            break
    # a start that converged during screening may still beat the continued one
    for ll, conv, name, x, mu, s2 in runs:
        if conv and best is not None and ll > best[1]:
            best = (True, ll, name, x, mu, s2)
    if best is None:
        return _failed(w, spec, "; ".join(notes))
    conv, ll, name, x, mu, s2 = best
    phi, theta = _kalman.constrain(x, p, q)
    aic, bic = _criteria(ll, w.size, spec)
    return ArimaFit(
        coefficients=np.concatenate([phi, theta]),
        const=float(mu),
        sigma2=float(s2),
        loglik=float(ll),
        aic=aic,
        bic=bic,
        converged=conv,
        nobs=int(w.size),
        message=f"best start: {name}; " + "; ".join(notes),
    )


def _failed(w: np.ndarray, spec: ArimaSpec, message: str) -> ArimaFit:
    p, _, q = spec.order
    return ArimaFit(
        coefficients=np.zeros(p + q),
        const=float(np.mean(w)),
        sigma2=float(np.var(w)),
        loglik=float("-inf"),
        aic=float("inf"),
        bic=float("inf"),
        converged=False,
        nobs=int(w.size),
        message=message,
    )


def _fit_statsmodels(w: np.ndarray, spec: ArimaSpec) -> ArimaFit:
    from statsmodels.tsa.arima.model import ARIMA

    p, _, q = spec.order
    caught: list[str] = []
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        try:
            res = ARIMA(w, order=(p, 0, q), trend="c").fit()
        except (np.linalg.LinAlgError, ValueError) as exc:
            caught.extend(str(r.message) for r in record)
            out = _failed(w, spec, f"statsmodels raised {type(exc).__name__}: {exc}")
            return replace(out, warnings=tuple(caught))
    caught.extend(f"{r.category.__name__}: {r.message}" for r in record)
    params = np.asarray(res.params)
    conv = bool(res.mle_retvals.get("converged", False)) if res.mle_retvals else False
    ll = float(res.llf)
    aic, bic = _criteria(ll, w.size, spec)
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
    nobs = x.size
    maxlag = min(int(math.ceil(12 * (nobs / 100) ** 0.25)), nobs // 2 - 2)
    if maxlag < 0:
        raise FeatureError(f"{nobs} samples are too few for the ADF test")
    common = nobs - 1 - maxlag
    aics = [_adf_regression(x, lag, common)[0] for lag in range(maxlag + 1)]
    best = int(np.argmin(aics))
    return mackinnon_pvalue(_adf_regression(x, best, nobs - 1 - best)[1])


def order_table(
    records: list[np.ndarray],
    max_p: int = 4,
    max_q: int = 3,
    differences: tuple[int, ...] = (0, 1),
    engine: str = "kalman",
) -> list[dict[str, float]]:
    """AIC and BIC over a (p, d, q) grid for a sample of records (the paper's trial and error).

    Returns one row per order with the median AIC/BIC over the records that
    converged, and how many did.
    """
    rows = []
    for d in differences:
        for p in range(max_p + 1):
            for q in range(max_q + 1):
                if p + q == 0:
                    continue
                spec = ArimaSpec(order=(p, d, q), engine=engine)
                fits = [fit(y, spec) for y in records]
                ok = [f for f in fits if f.converged]
                rows.append(
                    {
                        "p": p,
                        "d": d,
                        "q": q,
                        "n_records": len(fits),
                        "n_converged": len(ok),
                        "median_aic": float(np.median([f.aic for f in ok])) if ok else float("nan"),
                        "median_bic": float(np.median([f.bic for f in ok])) if ok else float("nan"),
                    }
                )
    return rows
