"""A state's zone from its gauges' strain-line areas, with its existence test and intervals.

The tests and intervals are each calibrated by simulating the whole procedure.

A state's mean change of the areas from the healthy baseline mean, y, is fitted at every
candidate zone by y = A k t(x_d) + B r (:mod:`.templates`: t the change of the gauges' I per
unit s', k the scale from I to the areas; r the baseline's mean areas, whose multiple B takes
up the vehicle's weight varying between passages), by generalised least squares in the
baseline's covariance of the areas scaled to the mean of n test and n_b baseline passages. The
candidate of least residual with A > 0 is the estimate, s = A / (1 + A) its severity.

Existence: the residual the best template removes beyond the nuisance term alone, against the
``1 - false_zone_rate`` quantile of the same gain in simulated healthy studies. Intervals: the
centre's is a confidence set by test inversion [1]_, every candidate whose residual exceeds the
least by no more than the ``confidence`` quantile of the same excess at the true centre in
studies simulated from the fitted zone [2]_; the severity's the percentile interval of those
studies' refitted severities at the true centre, joined over the centre's set. Every simulated
study draws its own baseline and test passages from the fitted model with the baseline's
covariance and re-estimates that covariance, so the intervals carry what a covariance
estimated from a few tens of passages costs (a Hotelling
effect of about (n_b - 1) / (n_b - p - 2) on every squared distance [3]_), each from a
covariance drawn as uncertain as the baseline's estimate of it is (the estimate's own sampling
spread, which a plug-in bootstrap leaves out and which made its severity intervals hold the
truth in 0.89 of 200 studies at 95 %), and each test
passage's noise is scaled with its areas (a gauge's noise, like the vehicle's weight, is a
fraction of its record). Where several candidates' templates are alike (a zone seen by the same
gauges in the same way: on one simple span every zone over one gauge), the centre is their
middle and the interval holds them all. The centre's
interval is no narrower than the candidates' grid (the deflection family's floor,
:func:`vbishm.detection.deflection.zone_intervals.resolution_floor`).

Candidates that no gauge sees (templates below :data:`UNSEEN` of the largest) are left out: a
zone there leaves every area as it was, and its place is not a question the gauges answer.
An established zone gets no centre where its interval's candidates lie in separate stretches
(:data:`APART`: on two spans over one pier every zone between gauges moves the areas in one
shape, so the set spans them all; its severity interval is then the union of theirs), nor where
even the best zone leaves a residual above the ``1 - false_zone_rate / 10`` quantile of what
the simulated studies from it leave (:data:`MISFIT`: a bearing's change, or several zones).

References
----------
.. [1] G. Casella and R. L. Berger, *Statistical Inference*, 2nd ed., Duxbury, 2002, sec. 9.2
   (confidence sets by inverting a test).
.. [2] B. Efron and R. J. Tibshirani, *An Introduction to the Bootstrap*, Chapman & Hall,
   1993, ch. 6 and 13 (parametric bootstrap, percentile intervals).
.. [3] N. D. Tracy, J. C. Young and R. L. Mason, "Multivariate control charts for individual
   observations", *J. Qual. Technol.* 24(2), 88-95, 1992.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbishm.detection.strain.templates import AreaTemplates

UNSEEN = 1e-3
"""A candidate whose largest template entry is below this fraction of every candidate's
largest is seen by no gauge (first-order FE round-off is about 1e-6 on one simple span)."""

ALIKE = 1e-3
"""Templates that differ by less than this fraction of their largest entry are one zone's, as the
gauges see it (on one simple span every zone over one gauge; their FE round-off is about 1e-6)."""

APART = (
    "not placed: the zones the gauges cannot tell from it lie apart (between gauges they see its "
    "size times its place, not its place); the interval spans them"
)
"""An established zone's note where its interval's candidates do not form one stretch."""

MISFIT = (
    "not placed: no one zone explains the change (the best leaves more than noise does: a bearing, "
    "or several zones)"
)
"""An established zone's note where even the best zone's residual exceeds what noise leaves."""

MISFIT_STRICTER = 10
"""The misfit test's level: a zone that does explain the change is refused its place with
probability ``false_zone_rate`` / 10 (a bearing's change leaves residuals thousands of times
the noise's: ``tests/test_strain_zones.py``)."""

DRAWS = 1000
"""Simulated studies for each threshold and interval: the 95 % point of 1000 draws is within
about +-1.4 percentage points of coverage of its true quantile (binomial)."""


@dataclass(frozen=True)
class StrainZone:
    """One state's answer.

    Attributes
    ----------
    established : bool
        The best template's gain exceeds its threshold.
    centre_m, centre_low_m, centre_high_m : float
        The fitted centre and its interval, m (NaN where not established; the centre alone NaN
        where not placed, :attr:`note`).
    severity, severity_low, severity_high : float
        The fitted fraction of EI lost, s = A / (1 + A), and its interval (NaN as the centre).
    gain, threshold : float
        The gain (a squared Mahalanobis distance) and what it must exceed.
    note : str
        Why an established zone has no centre (:data:`APART`, :data:`MISFIT`), else "".
    """

    established: bool
    centre_m: float
    centre_low_m: float
    centre_high_m: float
    severity: float
    severity_low: float
    severity_high: float
    gain: float
    threshold: float
    note: str = ""


def locate(
    baseline: np.ndarray,
    test: np.ndarray,
    templates: AreaTemplates,
    confidence: float,
    false_zone_rate: float,
    rng: np.random.Generator,
    draws: int = DRAWS,
) -> StrainZone:
    """Fit, test and bound one state's zone from the gauges' areas.

    Parameters
    ----------
    baseline : ndarray (passage, gauge)
        The healthy baseline's areas; rows with a NaN are left out.
    test : ndarray (passage, gauge)
        The state's test passages' areas; rows with a NaN are left out.
    templates : AreaTemplates
        The candidates' templates for these gauges (:func:`~.templates.area_templates`).
    confidence : float
        Coverage of each interval, e.g. 0.95.
    false_zone_rate : float
        Probability that a healthy state is given a zone.
    rng : numpy.random.Generator
        The stream it draws from (:mod:`vbishm.streams`).
    draws : int
        Simulated studies per threshold and interval.

    Raises
    ------
    ValueError
        Fewer baseline passages than gauges + 2 (their covariance is then singular).
    """
    base = baseline[np.all(np.isfinite(baseline), axis=1)]
    tst = test[np.all(np.isfinite(test), axis=1)]
    n_b, p = base.shape
    if n_b < p + 2:
        raise ValueError(f"{n_b} complete baseline passages for {p} gauges: at least {p + 2} are needed")
    if tst.shape[0] == 0:
        return _none(np.nan, np.nan)
    mean = base.mean(axis=0)
    cov = weight_and_gauges(base)
    x, t = _seen(templates, mean)
    n = tst.shape[0]
    fit = _fitter(t, mean, cov, n, n_b)
    gain, best, amp, rss, a = fit(tst.mean(axis=0) - mean)
    # the healthy state's gain in simulated studies: the threshold
    null = _simulate(rng, draws, mean, cov, np.zeros(p), n, n_b, t)
    threshold = float(np.quantile(null[0], 1 - false_zone_rate))
    if not (gain > threshold):
        return _none(gain, threshold)
    sim = _simulate(rng, draws, mean, cov, amp * t[best], n, n_b, t, best)
    if rss.min() > float(np.quantile(sim[4], 1 - false_zone_rate / MISFIT_STRICTER)):
        return StrainZone(True, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, gain, threshold, MISFIT)
    accepted = np.flatnonzero(rss - rss.min() <= float(np.quantile(sim[3], confidence)))
    # with every candidate whose template is an accepted one's: what the gauges cannot tell apart
    # (templates alike to round-off, whose residuals differ by that round-off times the signal)
    inside = np.flatnonzero(np.any([_alike(t, t[i]) for i in accepted], axis=0))
    step = float(np.min(np.diff(templates.centres))) if templates.centres.size > 1 else 0.0
    tail = (1 - confidence) / 2
    a_low, a_high = np.quantile(sim[2][np.isfinite(sim[2])], [tail, 1 - tail])
    # each accepted candidate's severity with the refits' relative spread at a fixed centre (the
    # union over the centre's set: a joint set projected [1]_)
    low = _severity(max(float(np.min(a[inside])) * a_low / amp, 0.0))
    high = _severity(float(np.max(a[inside])) * a_high / amp)
    hull = (float(x[inside].min() - step / 2), float(x[inside].max() + step / 2))
    if np.any(np.diff(x[inside]) > 1.5 * step):
        return StrainZone(True, np.nan, *hull, np.nan, low, high, gain, threshold, APART)
    centre = float(x[_alike(t, t[best])].mean())  # the middle of the candidates alike to the best
    return StrainZone(True, centre, *hull, _severity(amp), low, high, gain, threshold)


def weight_and_gauges(areas: np.ndarray) -> np.ndarray:
    """The areas' covariance as the vehicle's weight and each gauge's own noise make it: a
    passage's areas are its weight's factor 1 + b times the mean areas, plus each gauge's
    independent scatter e_g, so cov = var(b) r r' + diag(var(e_g)), r the mean areas.

    Ten numbers for nine gauges, where the sample covariance estimates 45 from a few tens of
    passages and, with p / n_b near one half, spreads its eigenvalues: its smallest, the
    directions a zone's template lies in beyond the weight's, come out too small, and intervals
    drawn from it too narrow (by about a fifth on the strain study's layout).

    Parameters
    ----------
    areas : ndarray (passage, gauge)
        The baseline's areas, every value finite.
    """
    r = areas.mean(axis=0)
    b = areas @ r / (r @ r) - 1.0  # each passage's weight factor, by least squares on r
    e = areas - np.outer(1.0 + b, r)  # = (I - P) applied to each passage, P the projection on r
    n, p = areas.shape
    # E[e_g^2] = sum_j (I - P)_gj^2 d_j: the gauges' own variances d by the method of moments
    # (the plain residual variance would leave out what the weight's fit took of each gauge)
    keep = np.eye(p) - np.outer(r, r) / (r @ r)
    d = np.linalg.solve(keep**2, np.sum(e * e, axis=0) / (n - 1))
    d = np.maximum(d, 1e-6 * np.max(np.abs(d)))
    weight = max(np.var(b, ddof=1) - r @ (d * r) / (r @ r) ** 2, 0.0)
    return weight * np.outer(r, r) + np.diag(d)


def _alike(t: np.ndarray, one: np.ndarray) -> np.ndarray:
    """Which candidates' templates are ``one`` to :data:`ALIKE` of its largest entry."""
    return np.all(np.abs(t - one) <= ALIKE * np.abs(one).max(), axis=1)


def _severity(amplitude: float) -> float:
    """s = s' / (1 + s'), the fraction of EI lost, from the amplitude s' = s / (1 - s)."""
    return float(amplitude / (1 + amplitude))


def _none(gain: float, threshold: float) -> StrainZone:
    nan = float("nan")
    return StrainZone(False, nan, nan, nan, nan, nan, nan, float(gain), float(threshold))


def _seen(templates: AreaTemplates, mean: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The candidates some gauge sees, and their templates in the areas' units (k t)."""
    healthy = templates.healthy
    k = float(healthy @ mean / (healthy @ healthy))
    size = np.max(np.abs(templates.change), axis=1)
    keep = size >= UNSEEN * size.max()
    return templates.centres[keep], k * templates.change[keep]


def _fitter(t: np.ndarray, ref: np.ndarray, cov: np.ndarray, n: int, n_b: int):
    """The fit of one mean change at every candidate, whitened by ``cov`` (1/n + 1/n_b):
    (gain, best candidate, its amplitude, every candidate's residual, every candidate's amplitude
    (0 where negative))."""
    w = np.linalg.inv(np.linalg.cholesky(cov * (1 / n + 1 / n_b)))
    wt, wr = t @ w.T, w @ ref  # (cand, gauge), (gauge,)
    # each candidate's templates off the nuisance direction
    ut = wt - np.outer(wt @ wr / (wr @ wr), wr)
    uu = np.sum(ut * ut, axis=1)

    def fit(change: np.ndarray):
        wy = w @ change
        uy = wy - (wy @ wr / (wr @ wr)) * wr
        base = uy @ uy  # the nuisance alone's residual
        a = (ut @ uy) / uu
        gained = np.where(a > 0, a * (ut @ uy), 0.0)
        rss = base - gained
        best = int(np.argmax(gained))
        return float(gained[best]), best, float(a[best]) if a[best] > 0 else 0.0, rss, np.maximum(a, 0.0)

    return fit


def _simulate(rng, draws, mean, cov, model, n, n_b, t, truth=None):
    """``draws`` studies of n_b baseline and n test passages drawn from N(mean (+ model), cov),
    each fitted with its own baseline's covariance: (gain, best, amplitude (at ``truth`` where
    given, else the best's), residual's excess at ``truth``, least residual)."""
    p = mean.size
    first = np.linalg.cholesky(cov)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(np.abs(mean) > 0, (mean + model) / mean, 1.0)  # the noise is relative
    out = np.full((5, draws), np.nan)
    for d in range(draws):
        # the covariance itself as uncertain as the baseline left it: each study's own, as the
        # baseline's estimate from n_b passages of the estimated one would be
        root = np.linalg.cholesky(weight_and_gauges(mean + rng.standard_normal((n_b, p)) @ first.T))
        base = mean + rng.standard_normal((n_b, p)) @ root.T
        test = mean + model + scale * (rng.standard_normal((n, p)) @ root.T)
        m = base.mean(axis=0)
        fit = _fitter(t, m, weight_and_gauges(base), n, n_b)
        gain, best, amp, rss, a = fit(test.mean(axis=0) - m)
        if truth is None:
            out[:, d] = gain, best, amp if gain > 0 else np.nan, np.nan, rss.min()
        else:  # the amplitude at the true centre: the refit's best may be another it cannot tell apart
            out[:, d] = gain, best, a[truth], rss[truth] - rss.min(), rss.min()
    return out
