"""Compiled exact Gaussian likelihood of an ARMA(p, q) process with unknown mean.

Kept in its own module so that only code that fits models pays numba's import.
The model (statsmodels / R signs) is

    y_t - mu = sum_i phi_i (y_{t-i} - mu) + e_t + sum_j theta_j e_{t-j},  e_t ~ N(0, sigma2),

in Harvey's state-space form with r = max(p, q + 1) states, started from the
stationary distribution. The likelihood is concentrated in mu (GLS, by running
the filter on y and on a column of ones at once) and in sigma2, so the optimiser
only sees the p + q coefficients, through the partial-autocorrelation transform
that keeps them stationary and invertible. The optimiser is Levenberg-Marquardt
on the exact likelihood written as a sum of squares, compiled with the filter,
so a fit makes no Python-level calls per iteration.
"""

from __future__ import annotations

import numpy as np
from numba import njit

LOG_2PI = float(np.log(2 * np.pi))
FTOL = 1e7 * 2.220446049250313e-16
"""Stop when an iteration reduces the cost by less than this fraction (scipy's L-BFGS-B default)."""


@njit(cache=True)
def _levinson(pacf):
    """Coefficients of a stationary AR polynomial from partial autocorrelations."""
    n = pacf.shape[0]
    phi = np.zeros(n)
    tmp = np.zeros(n)
    for k in range(n):
        for i in range(k):
            tmp[i] = phi[i] - pacf[k] * phi[k - 1 - i]
        for i in range(k):
            phi[i] = tmp[i]
        phi[k] = pacf[k]
    return phi


@njit(cache=True)
def constrain(x, p, q):
    """Unconstrained vector -> (phi, theta) with stationary AR and invertible MA parts."""
    r_ar = x[:p] / np.sqrt(1.0 + x[:p] ** 2)
    r_ma = x[p : p + q] / np.sqrt(1.0 + x[p : p + q] ** 2)
    phi = _levinson(r_ar)
    theta = -_levinson(r_ma)
    return phi, theta


@njit(cache=True)
def _solve_in_place(a, b):
    """Gaussian elimination with partial pivoting; small systems, no LAPACK call."""
    n = b.shape[0]
    for i in range(n):
        piv = i
        for k in range(i + 1, n):
            if abs(a[k, i]) > abs(a[piv, i]):
                piv = k
        if a[piv, i] == 0.0:
            return False
        if piv != i:
            for c in range(n):
                tmp = a[i, c]
                a[i, c] = a[piv, c]
                a[piv, c] = tmp
            tmp = b[i]
            b[i] = b[piv]
            b[piv] = tmp
        for k in range(i + 1, n):
            f = a[k, i] / a[i, i]
            if f != 0.0:
                for c in range(i, n):
                    a[k, c] -= f * a[i, c]
                b[k] -= f * b[i]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for c in range(i + 1, n):
            acc -= a[i, c] * b[c]
        b[i] = acc / a[i, i]
    return True


@njit(cache=True)
def _stationary_cov(phi, rv):
    """Solve P = T P T' + R R' (sigma2 = 1) for the companion-form transition T."""
    r = rv.shape[0]
    p = phi.shape[0]
    tm = np.zeros((r, r))
    for i in range(p):
        tm[i, 0] = phi[i]
    for i in range(r - 1):
        tm[i, i + 1] = 1.0
    big = np.eye(r * r)
    for i in range(r):
        for j in range(r):
            for k in range(r):
                if tm[i, k] == 0.0:
                    continue
                for m in range(r):
                    big[i * r + j, k * r + m] -= tm[i, k] * tm[j, m]
    rhs = np.empty(r * r)
    for i in range(r):
        for j in range(r):
            rhs[i * r + j] = rv[i] * rv[j]
    ok = _solve_in_place(big, rhs)
    return rhs.reshape((r, r)), ok


@njit(cache=True)
def _innovations(y, phi, theta, vy, v1, fs):
    """One filter pass storing the innovations of y and of ones and their variances."""
    p, q = phi.shape[0], theta.shape[0]
    r = max(p, q + 1)
    ph = np.zeros(r)
    ph[:p] = phi
    rv = np.zeros(r)
    rv[0] = 1.0
    for j in range(q):
        rv[j + 1] = theta[j]
    pm, ok = _stationary_cov(ph, rv)
    if not ok or not (pm[0, 0] > 0.0) or not np.isfinite(pm[0, 0]):
        return False
    pm = 0.5 * (pm + pm.T)
    ay = np.zeros(r)
    a1 = np.zeros(r)
    kg = np.zeros(r)
    tp = np.zeros((r, r))
    steady = False
    for t in range(y.shape[0]):
        f = pm[0, 0]
        if not (f > 0.0):
            return False
        vy[t] = y[t] - ay[0]
        v1[t] = 1.0 - a1[0]
        fs[t] = f
        for i in range(r):
            nxt = pm[i + 1, 0] if i + 1 < r else 0.0
            kg[i] = (ph[i] * pm[0, 0] + nxt) / f
        y0 = ay[0]
        o0 = a1[0]
        for i in range(r):
            ny = ay[i + 1] if i + 1 < r else 0.0
            n1 = a1[i + 1] if i + 1 < r else 0.0
            ay[i] = ph[i] * y0 + ny + kg[i] * vy[t]
            a1[i] = ph[i] * o0 + n1 + kg[i] * v1[t]
        if steady:
            continue
        for i in range(r):
            for j in range(r):
                nxt = pm[i + 1, j] if i + 1 < r else 0.0
                tp[i, j] = ph[i] * pm[0, j] + nxt
        change = 0.0
        for i in range(r):
            for j in range(r):
                nxt = tp[i, j + 1] if j + 1 < r else 0.0
                val = tp[i, 0] * ph[j] + nxt + rv[i] * rv[j] - kg[i] * kg[j] * f
                change = max(change, abs(val - pm[i, j]))
                pm[i, j] = val
        if change < 1e-19 * pm[0, 0]:
            steady = True
    return True


@njit(cache=True)
def _sums(vy, v1, fs):
    """(S_yy, S_y1, S_11, sum log F) of stored innovations."""
    syy = 0.0
    sy1 = 0.0
    s11 = 0.0
    slog = 0.0
    for t in range(vy.shape[0]):
        syy += vy[t] * vy[t] / fs[t]
        sy1 += vy[t] * v1[t] / fs[t]
        s11 += v1[t] * v1[t] / fs[t]
        slog += np.log(fs[t])
    return syy, sy1, s11, slog


@njit(cache=True)
def filter_arma(y, phi, theta):
    """Kalman filter on y and on ones; returns (S_yy, S_y1, S_11, sum log F, ok).

    S_ab = sum_t v^a_t v^b_t / F_t with the innovations v of y and of a column of
    ones (sigma2 = 1). ``ok`` is False when the stationary covariance is not
    positive (numerically on the boundary).
    """
    n = y.shape[0]
    vy = np.empty(n)
    v1 = np.empty(n)
    fs = np.empty(n)
    if not _innovations(y, phi, theta, vy, v1, fs):
        return 0.0, 0.0, 0.0, 0.0, False
    syy, sy1, s11, slog = _sums(vy, v1, fs)
    return syy, sy1, s11, slog, True


@njit(cache=True)
def profile_loglik(y, phi, theta):
    """Exact loglik maximised over mu and sigma2; returns (loglik, mu, sigma2, ok)."""
    syy, sy1, s11, slog, ok = filter_arma(y, phi, theta)
    if not ok or not (s11 > 0.0):
        return -np.inf, 0.0, 0.0, False
    mu = sy1 / s11
    n = y.shape[0]
    ss = syy - sy1 * sy1 / s11
    sigma2 = ss / n
    if not (sigma2 > 0.0):
        return -np.inf, mu, 0.0, False
    ll = -0.5 * n * (LOG_2PI + np.log(sigma2) + 1.0) - 0.5 * slog
    return ll, mu, sigma2, True


@njit(cache=True)
def gaussian_loglik(y, mu, phi, theta, sigma2):
    """Exact loglik at given parameters (no concentration), as statsmodels' ``loglike``."""
    syy, sy1, s11, slog, ok = filter_arma(y, phi, theta)
    if not ok:
        return -np.inf
    n = y.shape[0]
    ss = syy - 2 * mu * sy1 + mu * mu * s11
    return -0.5 * n * (LOG_2PI + np.log(sigma2)) - 0.5 * ss / sigma2 - 0.5 * slog


@njit(cache=True)
def scaled_residuals(x, y, p, q, out, vy, v1, fs):
    """Residuals whose sum of squares is the exact concentrated -2 loglik (up to a constant).

    r_t = (v^y_t - mu v^1_t) / sqrt(F_t) * (prod F)^(1 / 2n), mu by GLS (Ansley's
    device: the exact likelihood as a sum of squares). Returns ok.
    """
    phi, theta = constrain(x, p, q)
    if not _innovations(y, phi, theta, vy, v1, fs):
        return False
    n = y.shape[0]
    _, sy1, s11, slog = _sums(vy, v1, fs)
    if not (s11 > 0.0):
        return False
    mu = sy1 / s11
    scale = np.exp(slog / (2 * n))
    for t in range(n):
        out[t] = (vy[t] - mu * v1[t]) / np.sqrt(fs[t]) * scale
    return True


@njit(cache=True)
def fit_lm(y, x0, p, q, max_iter, lam0=1.0):
    """Levenberg-Marquardt on :func:`scaled_residuals` from ``x0``.

    Returns (x, loglik, mu, sigma2, converged, iterations). The Jacobian is by
    forward differences; the damping follows the usual x10 / /10 rule. A large
    initial damping (1: gradient-like first steps) keeps the path in the start's
    basin, which on these multimodal surfaces found better optima than bold
    Gauss-Newton jumps (measured on 48 passage records: never below
    statsmodels' optimum, against 2 of 48 with 1e-3).
    """
    n = y.shape[0]
    m = x0.shape[0]
    x = x0.copy()
    vy = np.empty(n)
    v1 = np.empty(n)
    fs = np.empty(n)
    r = np.empty(n)
    rt = np.empty(n)
    jac = np.empty((n, m))
    if not scaled_residuals(x, y, p, q, r, vy, v1, fs):
        return x, -np.inf, 0.0, 0.0, False, 0
    cost = np.dot(r, r)
    lam = lam0
    converged = False
    it = 0
    xt = x.copy()
    for it in range(1, max_iter + 1):
        for i in range(m):
            h = 1e-7 * max(1.0, abs(x[i]))
            xt[:] = x
            xt[i] = x[i] + h
            if not scaled_residuals(xt, y, p, q, rt, vy, v1, fs):
                xt[i] = x[i] - h
                h = -h
                if not scaled_residuals(xt, y, p, q, rt, vy, v1, fs):
                    return x, -np.inf, 0.0, 0.0, False, it
            for t in range(n):
                jac[t, i] = (rt[t] - r[t]) / h
        jtj = jac.T @ jac
        g = jac.T @ r
        gmax = 0.0
        for i in range(m):
            gmax = max(gmax, abs(g[i]) / (cost + 1e-300))
        if gmax < 1e-9:
            converged = True
            break
        improved = False
        for _ in range(30):
            a = jtj.copy()
            for i in range(m):
                a[i, i] += lam * max(jtj[i, i], 1e-12)
            step = -g.copy()
            if not _solve_in_place(a, step):
                lam *= 10.0
                continue
            for i in range(m):
                xt[i] = x[i] + step[i]
            if scaled_residuals(xt, y, p, q, rt, vy, v1, fs):
                new_cost = np.dot(rt, rt)
                if new_cost < cost:
                    rel = (cost - new_cost) / cost
                    x[:] = xt
                    r[:] = rt
                    cost = new_cost
                    lam = max(lam / 10.0, 1e-12)
                    improved = True
                    break
            lam *= 10.0
        if not improved:
            # no descent left along the damped Gauss-Newton directions: a stationary point
            converged = gmax < 1e-6
            break
        # relative reduction of the cost as L-BFGS-B's default (factr 1e7): on a boundary
        # optimum (a root on the unit circle) x drifts to infinity while the likelihood
        # has long stopped changing
        if rel < FTOL:
            converged = True
            break
    phi, theta = constrain(x, p, q)
    ll, mu, sigma2, ok = profile_loglik(y, phi, theta)
    return x, ll, mu, sigma2, converged and ok, it
